"""Build the executable book: execute every notebook with papermill, generate the ledger, run Sphinx.

Usage
-----
    python tools/book.py [--mode full|ci] [--root DIR] [--jobs N] [--perturb EPS --seed S]
    python tools/book.py --mode ci --results-only DIR [--perturb EPS --seed S]   # notebooks only

Steps
-----
1. Vendor MathJax / require.js / the ipywidgets embed manager (npm packages,
   git-ignored) so pages render without network.
2. Execute each notebook listed in ``_toc.yml`` with papermill, with the
   parameters ``mode`` and ``output_dir``, each in a fresh kernel, on ``--jobs``
   worker processes side by side; each notebook writes its key numbers
   (``numbers.json``), its ledger rows (``ledger.json``) and its figures (PNG)
   to ``<root>/_build/results/<notebook>/``.  Any cell error aborts the build.
3. Stage the book sources in ``<root>/_build/stage`` with the executed
   notebooks and the reproduction ledger generated from the JSON results.
4. Put each chapter's "ours vs Zhao (2002)" box under its title and the book-wide summary in the
   introduction (from the chapters' ledger rows); write the ledger page and the API page
   (``tools/api_page.py``) into the stage.
5. ``jupyter-book build -W -n --keep-going`` on the stage: any Sphinx warning
   (including a notebook cell writing to stderr) fails the build.

The HTML lands in ``<root>/_build/html`` (``index.html`` redirects to the
introduction).  ``--mode full`` (default) runs the thesis-length settings;
``--mode ci`` runs each notebook's cheap setting (the test suite uses it).  ``--perturb EPS --seed S``
sets ``RATTLE_PERTURB`` and ``RATTLE_PERTURB_SEED`` for the kernels (:mod:`rattle.perturb`); the build
records them in ``<root>/_build/build.json``.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
import traceback
from pathlib import Path

import nbformat
import yaml

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from rattle.thesis import ledger  # noqa: E402
from tools import api_page  # noqa: E402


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


def kernel_env(extra: dict[str, str] | None = None) -> dict[str, str]:
    """Environment for kernels: the repo on PYTHONPATH and no MPLBACKEND (it would drop every figure).

    ``extra`` adds variables (e.g. ``RATTLE_PERTURB``, see :mod:`rattle.perturb`).
    """
    env = dict(os.environ)
    env.pop("MPLBACKEND", None)
    env["PYTHONPATH"] = str(REPO) + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    env.setdefault("PYDEVD_DISABLE_FILE_VALIDATION", "1")
    env.update(extra or {})
    return env


#: A Unix-domain socket path may not exceed 107 bytes (``sun_path``); kernel endpoints therefore live in a
#: short private directory, never under the checkout (whose path can be of any length).
MAX_SOCKET_DIR = 60


def short_private_dir(prefix: str = "rk-") -> Path:
    """A new private (mode 700) directory with a short path for kernel sockets; the caller removes it.

    Uses the system temporary directory unless its path is too long for the socket names (then ``/tmp``).
    """
    base = Path(tempfile.gettempdir())
    if len(str(base)) > MAX_SOCKET_DIR - 12 or not os.access(base, os.W_OK):
        base = Path("/tmp")
    return Path(tempfile.mkdtemp(prefix=prefix, dir=base))


def execute_notebook(name: str, mode: str, results: Path, stage: Path | None, timeout: int = 900) -> float:
    """Execute ``<name>.ipynb`` with papermill; return the wall time [s].

    Results (numbers, tables, ledger rows, figures) go to ``results/<notebook>/``; the executed notebook
    goes to the stage (``stage=None``: results only, as for the perturbed regression runs).  The kernel
    talks over IPC sockets in a short private temporary directory: concurrent builds cannot race for TCP
    ports (a TCP port race was seen to hang a kernel), and the checkout's path length does not matter.
    ``timeout`` is per cell [s].  The kernel inherits this process's environment (see :func:`kernel_env`).
    """
    import papermill as pm
    from jupyter_client.manager import KernelManager

    sockets = short_private_dir()

    class IPCKernelManager(KernelManager):
        def __init__(self, **kwargs):
            kwargs.setdefault("transport", "ipc")
            kwargs.setdefault("ip", str(sockets / "k"))
            super().__init__(**kwargs)

    src = REPO / f"{name}.ipynb"
    out_dir = results / Path(name).name
    if out_dir.exists():
        shutil.rmtree(out_dir)
    out_dir.mkdir(parents=True)
    dst = (stage / f"{name}.ipynb") if stage is not None else (sockets / "executed.ipynb")
    dst.parent.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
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
        elapsed = time.perf_counter() - t0
        if stage is not None:
            nb = nbformat.read(dst, as_version=4)
            for cell in nb.cells:  # the book shows the committed defaults, not papermill's injected cell
                tags = cell.metadata.get("tags", [])
                if "injected-parameters" in tags and "remove-cell" not in tags:
                    cell.metadata["tags"] = [*tags, "remove-cell"]
            nbformat.write(nb, dst)
    finally:
        shutil.rmtree(sockets, ignore_errors=True)
    (out_dir / "timing.json").write_text(json.dumps({"notebook": name, "mode": mode, "seconds": elapsed}))
    return elapsed


#: Notebooks started first, longest first (measured in the book's setting), so that the longest one does not
#: start late and hold up the build; the others follow in the order of the table of contents.
LONGEST_FIRST = ("notebooks/ch2_decoupling", "notebooks/periodic_rattle", "notebooks/ch4_nt350")


def execution_order(names: list[str]) -> list[str]:
    """``names`` with :data:`LONGEST_FIRST` in front (stable otherwise)."""
    rank = {n: i for i, n in enumerate(LONGEST_FIRST)}
    return sorted(names, key=lambda n: rank.get(n, len(rank)))


def _worker_init(env: dict[str, str]) -> None:
    """Give a worker process (and so the kernels it starts) the build's kernel environment."""
    os.environ.clear()
    os.environ.update(env)


def _execute_task(name: str, mode: str, results: Path, stage: Path | None) -> tuple[str, float | None, str]:
    """One notebook in a worker process: ``(name, seconds, "")``, or ``(name, None, report)`` on failure."""
    output = io.StringIO()
    try:
        with contextlib.redirect_stdout(output), contextlib.redirect_stderr(output):
            return name, execute_notebook(name, mode, results, stage), ""
    except Exception:  # any failure is reported with its output; the worker takes the next notebook
        return name, None, output.getvalue()[-3000:] + traceback.format_exc()[-6000:]


def execute_notebooks(names: list[str], mode: str, results: Path, stage: Path | None, jobs: int = 1,
                      extra_env: dict[str, str] | None = None, quiet: bool = False) -> dict[str, float]:
    """Execute notebooks on ``jobs`` worker processes, longest first; return wall times [s].

    The workers (``spawn``ed, so with nothing of this process's state) carry the kernels' environment
    (``extra_env``, see :func:`kernel_env`) without touching this process's, and each executes
    notebooks one after the other, each in a fresh kernel, while the others run side by side.  A worker
    per build slot, not per notebook: a worker's start-up (papermill, nbformat) costs ~3 CPU-s.  Any
    failure raises ``SystemExit`` with that notebook's output, after the others have finished.
    """
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor, as_completed
    from concurrent.futures.process import BrokenProcessPool

    order = execution_order(list(names))
    n_workers = max(1, min(jobs, len(order)))
    if not quiet:
        print(f"[book] executing {len(order)} notebooks (mode={mode}) on {n_workers} worker processes ...",
              flush=True)
    timings: dict[str, float] = {}
    failures = []
    with ProcessPoolExecutor(max_workers=n_workers, mp_context=mp.get_context("spawn"), initializer=_worker_init,
                             initargs=(kernel_env(extra_env),)) as pool:
        futures = {pool.submit(_execute_task, name, mode, results, stage): name for name in order}
        for future in as_completed(futures):
            try:
                name, seconds, report = future.result()
            except BrokenProcessPool as exc:
                name, seconds, report = futures[future], None, f"the worker process died: {exc}"
            if seconds is None:
                failures.append(f"[book] {name}.ipynb failed:\n{report}")
                continue
            timings[name] = seconds
            if not quiet:
                print(f"[book]   {name} done in {seconds:.1f} s", flush=True)
    if failures:
        raise SystemExit("\n".join(failures))
    return {n: timings[n] for n in names}


def stage_sources(stage: Path) -> None:
    """Copy the book's markdown pages and configuration into the stage (execution switched off there)."""
    shutil.copy2(REPO / "_toc.yml", stage / "_toc.yml")
    config = yaml.safe_load((REPO / "_config.yml").read_text())
    config.setdefault("execute", {})["execute_notebooks"] = "off"  # executed above by papermill
    (stage / "_config.yml").write_text(yaml.safe_dump(config, sort_keys=False))
    shutil.copytree(REPO / "book", stage / "book", dirs_exist_ok=True)


#: Ledger items whose rows the introduction's summary lists: where the configuration decides the verdict.
HEADLINE_ITEMS = ("Fig 2.13/2.14", "Table 2.1", "Fig 5.4", "Fig 5.6-5.10")
#: The line of ``book/intro.md`` that the book-wide summary replaces (a MyST comment: invisible unstaged).
SUMMARY_MARKER = "% results summary: generated at build"


def inject_results(stage: Path, results: Path, notebooks: list[str]) -> None:
    """Put each chapter's "ours vs Zhao (2002)" box under its title, and the book-wide summary in the
    introduction, all generated from the rows the notebooks computed (``results/<notebook>/ledger.json``)."""
    for name in notebooks:
        box = ledger.render_chapter_box(ledger.read_notebook_rows(results / Path(name).name))
        if not box:
            continue
        path = stage / f"{name}.ipynb"
        nb = nbformat.read(path, as_version=4)
        first = next(c for c in nb.cells if c.cell_type == "markdown")
        lines = first.source.splitlines()
        at = next((i for i, line in enumerate(lines) if line.startswith("# ")), -1) + 1
        first.source = "\n".join([*lines[:at], "", box, *lines[at:]])
        nbformat.write(nb, path)
    intro = stage / "book" / "intro.md"
    text = intro.read_text()
    if SUMMARY_MARKER not in text:
        raise SystemExit(f"[book] {intro.name} has no line {SUMMARY_MARKER!r} for the results summary")
    intro.write_text(text.replace(SUMMARY_MARKER, ledger.render_summary(results, HEADLINE_ITEMS)))


def perturbation_env(size: float | None, seed: int) -> dict[str, str]:
    """The kernels' ``RATTLE_PERTURB``/``RATTLE_PERTURB_SEED`` for a relative size (``None``: none set)."""
    return {} if size is None else {"RATTLE_PERTURB": repr(size), "RATTLE_PERTURB_SEED": str(seed)}


def build(mode: str = "full", root: Path = REPO, jobs: int = 1, extra_env: dict[str, str] | None = None) -> Path:
    """Run every step; return the path of ``index.html``. Raises on any failure.

    ``extra_env`` goes to the notebooks' kernels (e.g. :func:`perturbation_env`) and into ``build.json``.
    """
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
    timings = execute_notebooks(toc_notebooks(), mode, results, stage, jobs=jobs, extra_env=extra_env)
    inject_results(stage, results, toc_notebooks())
    (stage / "book" / "ledger.md").write_text(ledger.render_page(results))
    (stage / "book" / "api.md").write_text(api_page.render())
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
        json.dumps({"mode": mode, "seconds": time.perf_counter() - t0, "notebooks": timings, "warnings": n_warn,
                    "kernel_env": dict(extra_env or {})})
    )
    index = html / "index.html"
    print(f"[book] built in {time.perf_counter() - t0:.1f} s, 0 warnings; open {index}")
    return index


def default_jobs() -> int:
    """Notebooks executed side by side: one per core, at most 2 (the notebooks' own timings stay fair)."""
    return max(1, min(2, os.cpu_count() or 1))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mode", choices=("full", "ci"), default="full", help="notebook setting (default: full)")
    parser.add_argument("--root", type=Path, default=REPO, help="output root; HTML goes to ROOT/_build/html")
    parser.add_argument("--jobs", type=int, default=default_jobs(), help="notebooks executed side by side")
    parser.add_argument("--results-only", type=Path, metavar="DIR",
                        help="execute the notebooks into DIR/<notebook>/ only (no Sphinx, no stage)")
    parser.add_argument("--perturb", type=float, default=None, metavar="EPS",
                        help="set RATTLE_PERTURB=EPS for the kernels (rattle.perturb)")
    parser.add_argument("--seed", type=int, default=1, help="with --perturb: RATTLE_PERTURB_SEED")
    args = parser.parse_args(argv)
    if args.results_only is not None:
        # no pages: the regression PNGs only (rattle.thesis.chapter)
        extra = {"RATTLE_PAGE_FIGURES": "0"} | perturbation_env(args.perturb, args.seed)
        out = args.results_only.resolve()
        execute_notebooks(toc_notebooks(), args.mode, out, None, jobs=args.jobs, extra_env=extra)
        print(f"[book] results in {out}")
        return 0
    build(args.mode, args.root.resolve(), jobs=args.jobs, extra_env=perturbation_env(args.perturb, args.seed))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
