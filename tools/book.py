"""Build the executable book: execute every notebook with papermill, generate the ledger, run Sphinx.

Usage
-----
    python tools/book.py [--mode full|ci] [--root DIR]

Steps
-----
1. Vendor MathJax / require.js / the ipywidgets embed manager (npm packages,
   git-ignored) so pages render without network.
2. Execute each notebook listed in ``_toc.yml`` with papermill, with the
   parameters ``mode`` and ``output_dir``; each notebook writes its key numbers
   (``numbers.json``), its ledger rows (``ledger.json``) and its figures (PNG)
   to ``<root>/_build/results/<notebook>/``.  Any cell error aborts the build.
3. Stage the book sources in ``<root>/_build/stage`` with the executed
   notebooks and the reproduction ledger generated from the JSON results.
4. ``jupyter-book build -W -n --keep-going`` on the stage: any Sphinx warning
   (including a notebook cell writing to stderr) fails the build.

The HTML lands in ``<root>/_build/html`` (``index.html`` redirects to the
introduction).  ``--mode full`` (default) runs the thesis-length settings;
``--mode ci`` runs each notebook's cheap setting (the test suite uses it).
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import nbformat
import yaml

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from rattle import ledger  # noqa: E402


def toc_files(repo: Path = REPO) -> list[str]:
    """Every ``file:`` entry of ``_toc.yml`` (root first), without suffix."""
    toc = yaml.safe_load((repo / "_toc.yml").read_text())
    files = [toc["root"]]

    def walk(node):
        if isinstance(node, dict):
            if "file" in node:
                files.append(node["file"])
            for value in node.values():
                walk(value)
        elif isinstance(node, list):
            for item in node:
                walk(item)

    walk({k: v for k, v in toc.items() if k != "root"})
    return files


def toc_notebooks(repo: Path = REPO) -> list[str]:
    """The ``_toc.yml`` entries that are notebooks (``.ipynb`` exists)."""
    return [f for f in toc_files(repo) if (repo / f"{f}.ipynb").exists()]


def kernel_env() -> dict[str, str]:
    """Environment for kernels: the repo on PYTHONPATH and no MPLBACKEND (it would drop every figure)."""
    env = dict(os.environ)
    env.pop("MPLBACKEND", None)
    env["PYTHONPATH"] = str(REPO) + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    env.setdefault("PYDEVD_DISABLE_FILE_VALIDATION", "1")
    return env


def execute_notebook(name: str, mode: str, results: Path, stage: Path, timeout: int = 900) -> float:
    """Execute ``<name>.ipynb`` with papermill into the stage; return the wall time [s].

    The kernel talks over IPC sockets rather than TCP: concurrent builds on one machine cannot race for
    the same ports (a TCP port race was seen to hang a kernel), and no unencrypted-TCP warning is printed.
    ``timeout`` is per cell [s].
    """
    import papermill as pm
    from jupyter_client.manager import KernelManager

    class IPCKernelManager(KernelManager):
        def __init__(self, **kwargs):
            kwargs.setdefault("transport", "ipc")
            kwargs.setdefault("ip", str(stage / f".kernel-{Path(name).name}"))
            super().__init__(**kwargs)

    src = REPO / f"{name}.ipynb"
    out_dir = results / Path(name).name
    if out_dir.exists():
        shutil.rmtree(out_dir)
    out_dir.mkdir(parents=True)
    dst = stage / f"{name}.ipynb"
    dst.parent.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    saved = dict(os.environ)
    os.environ.clear()
    os.environ.update(kernel_env())
    try:
        pm.execute_notebook(
            str(src),
            str(dst),
            parameters={"mode": mode, "output_dir": str(out_dir)},
            cwd=str(src.parent),
            kernel_name="python3",
            execution_timeout=timeout,
            progress_bar=False,
            log_output=False,
            kernel_manager_class=IPCKernelManager,
        )
    finally:
        os.environ.clear()
        os.environ.update(saved)
    elapsed = time.perf_counter() - t0
    nb = nbformat.read(dst, as_version=4)
    for cell in nb.cells:  # the book shows the committed defaults, not papermill's injected cell
        tags = cell.metadata.get("tags", [])
        if "injected-parameters" in tags and "remove-cell" not in tags:
            cell.metadata["tags"] = [*tags, "remove-cell"]
    nbformat.write(nb, dst)
    (out_dir / "timing.json").write_text(json.dumps({"notebook": name, "mode": mode, "seconds": elapsed}))
    return elapsed


def stage_sources(stage: Path) -> None:
    """Copy the book's markdown pages and configuration into the stage (execution switched off there)."""
    shutil.copy2(REPO / "_toc.yml", stage / "_toc.yml")
    config = yaml.safe_load((REPO / "_config.yml").read_text())
    config.setdefault("execute", {})["execute_notebooks"] = "off"  # executed above by papermill
    (stage / "_config.yml").write_text(yaml.safe_dump(config, sort_keys=False))
    shutil.copytree(REPO / "book", stage / "book", dirs_exist_ok=True)


def build(mode: str = "full", root: Path = REPO) -> Path:
    """Run every step; return the path of ``index.html``. Raises on any failure."""
    from tools.vendor_assets import vendor_assets

    build_dir = root / "_build"
    stage, results, html = build_dir / "stage", build_dir / "results", build_dir / "html"
    for d in (stage, results, html, build_dir / "jupyter_execute", build_dir / ".doctrees"):
        if d.exists():
            shutil.rmtree(d)
    stage.mkdir(parents=True)
    t0 = time.perf_counter()
    vendor_assets(REPO / "book" / "_static" / "vendor")
    stage_sources(stage)
    timings = {}
    for name in toc_notebooks():
        print(f"[book] executing {name}.ipynb (mode={mode}) ...", flush=True)
        timings[name] = execute_notebook(name, mode, results, stage)
        print(f"[book]   done in {timings[name]:.1f} s", flush=True)
    (stage / "book" / "ledger.md").write_text(ledger.render_page(results))
    print("[book] running jupyter-book (Sphinx, -W -n --keep-going) ...", flush=True)
    log = build_dir / "sphinx.log"
    cmd = [str(Path(sys.executable).parent / "jupyter-book"), "build", str(stage), "--path-output", str(root),
           "-W", "-n", "--keep-going"]
    proc = subprocess.run(cmd, env=kernel_env(), capture_output=True, text=True)
    log.write_text(proc.stdout + proc.stderr)
    # jupyter-book writes <path-output>/_build/html
    if proc.returncode != 0:
        print(proc.stdout[-6000:], proc.stderr[-6000:], sep="\n")
        raise SystemExit(f"[book] Sphinx build failed (rc={proc.returncode}); full log: {log}")
    log_lines = (proc.stdout + proc.stderr).splitlines()
    n_warn = sum(1 for line in log_lines if "WARNING" in line and "IPKernelApp" not in line)
    if n_warn:
        raise SystemExit(f"[book] {n_warn} warning(s) in the Sphinx log {log}")
    (build_dir / "build.json").write_text(
        json.dumps({"mode": mode, "seconds": time.perf_counter() - t0, "notebooks": timings, "warnings": n_warn})
    )
    index = html / "index.html"
    print(f"[book] built in {time.perf_counter() - t0:.1f} s, 0 warnings; open {index}")
    return index


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mode", choices=("full", "ci"), default="full", help="notebook setting (default: full)")
    parser.add_argument("--root", type=Path, default=REPO, help="output root; HTML goes to ROOT/_build/html")
    args = parser.parse_args(argv)
    build(args.mode, args.root.resolve())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
