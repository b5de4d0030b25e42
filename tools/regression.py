"""Compare a book build's results with the baselines in ``tests/baselines``; regenerate them.

Layout
------
``<results>/<notebook>/numbers.json`` and ``*.png`` come from a build
(``tools/book.py``).  Baselines mirror them in ``tests/baselines/<notebook>/``.
``tests/baselines/tolerances.toml`` states, per notebook, a tolerance for
every quantity (by dotted key, glob patterns allowed) and an image-RMS
tolerance for every figure::

    [ch2_excitation_and_clutch.numbers]
    "engine.*" = { rtol = 1e-9, atol = 1e-12 }
    [ch2_excitation_and_clutch.figures]
    "fig2_2_engine_torque" = 2.0

A quantity or figure with no stated tolerance is an error, not a pass.

Usage
-----
    python tools/regression.py update [--results DIR]   # copy results to baselines, print what moved
    python tools/regression.py check  [--results DIR]   # print differences, exit 1 on failure
"""

from __future__ import annotations

import argparse
import fnmatch
import json
import shutil
import sys
import tomllib
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
BASELINES = REPO / "tests" / "baselines"
DEFAULT_RESULTS = REPO / "_build" / "ci" / "_build" / "results"


def flatten(obj, prefix: str = "") -> dict[str, object]:
    """Flatten nested dicts to dotted keys; lists stay values."""
    out: dict[str, object] = {}
    if isinstance(obj, dict):
        for k, v in obj.items():
            out.update(flatten(v, f"{prefix}{k}."))
    else:
        out[prefix[:-1]] = obj
    return out


def load_tolerances(path: Path = BASELINES / "tolerances.toml") -> dict:
    """The per-notebook tolerance tables."""
    return tomllib.loads(path.read_text()) if path.exists() else {}


def tolerance_for(key: str, table: dict) -> dict | float | None:
    """The first pattern of ``table`` matching ``key`` (exact keys win over patterns)."""
    if key in table:
        return table[key]
    for pattern, tol in table.items():
        if fnmatch.fnmatchcase(key, pattern):
            return tol
    return None


def _close(a, b, rtol: float, atol: float) -> bool:
    if isinstance(a, list) or isinstance(b, list):
        if not (isinstance(a, list) and isinstance(b, list)) or len(a) != len(b):
            return False
        return all(_close(x, y, rtol, atol) for x, y in zip(a, b, strict=True))
    if isinstance(a, bool | str) or isinstance(b, bool | str):
        return a == b
    return abs(float(a) - float(b)) <= atol + rtol * abs(float(b))


#: JSON files of a results directory that are not regression quantities.
NOT_COMPARED = ("ledger.json", "timings.json", "timing.json")


def regression_files(directory: Path) -> list[Path]:
    """``numbers.json`` and the named tables (``<table>.json``) of a results or baseline directory."""
    return sorted(p for p in Path(directory).glob("*.json") if p.name not in NOT_COMPARED)


def load_quantities(directory: Path) -> dict[str, object]:
    """All regression quantities of a directory, flattened; a table's keys are prefixed ``<table>.``."""
    out: dict[str, object] = {}
    for path in regression_files(directory):
        prefix = "" if path.name == "numbers.json" else f"{path.stem}."
        out.update(flatten(json.loads(path.read_text()), prefix))
    return out


def compare_numbers(notebook: str, results: Path, tolerances: dict) -> list[str]:
    """Differences between a notebook's quantities and its baseline (empty list: all within tolerance)."""
    got_path = results / notebook / "numbers.json"
    ref_path = BASELINES / notebook / "numbers.json"
    if not got_path.exists():
        return [f"{notebook}: no numbers.json in {results / notebook} (did the notebook call report.write()?)"]
    if not ref_path.exists():
        return [f"{notebook}: no baseline {ref_path}; run `make baselines`"]
    got = load_quantities(results / notebook)
    ref = load_quantities(BASELINES / notebook)
    table = tolerances.get(notebook, {}).get("numbers", {})
    problems = []
    for key in sorted(set(got) | set(ref)):
        if key not in ref:
            problems.append(f"{notebook}: new quantity {key} = {got[key]!r} has no baseline")
            continue
        if key not in got:
            problems.append(f"{notebook}: quantity {key} disappeared (baseline {ref[key]!r})")
            continue
        tol = tolerance_for(key, table)
        if not isinstance(tol, dict):
            problems.append(f"{notebook}: no tolerance stated for quantity {key} in tests/baselines/tolerances.toml")
            continue
        rtol, atol = float(tol.get("rtol", 0.0)), float(tol.get("atol", 0.0))
        if not _close(got[key], ref[key], rtol, atol):
            problems.append(f"{notebook}: {key} = {got[key]!r}, baseline {ref[key]!r} (rtol={rtol:g}, atol={atol:g})")
    return problems


def compare_figures(notebook: str, results: Path, tolerances: dict) -> list[str]:
    """Image-RMS differences between the notebook's PNG figures and their baselines."""
    from matplotlib.testing.compare import compare_images

    table = tolerances.get(notebook, {}).get("figures", {})
    got = {p.stem: p for p in (results / notebook).glob("*.png")}
    ref = {p.stem: p for p in (BASELINES / notebook).glob("*.png")}
    problems = []
    for name in sorted(set(got) | set(ref)):
        if name not in ref:
            problems.append(f"{notebook}: new figure {name}.png has no baseline")
            continue
        if name not in got:
            problems.append(f"{notebook}: figure {name}.png was not produced")
            continue
        tol = tolerance_for(name, table)
        if not isinstance(tol, int | float):
            problems.append(f"{notebook}: no RMS tolerance stated for figure {name} in tests/baselines/tolerances.toml")
            continue
        diff = compare_images(str(ref[name]), str(got[name]), tol=float(tol), in_decorator=True)
        if diff is not None:
            problems.append(
                f"{notebook}: figure {name}.png differs: RMS {diff['rms']:.2f} > {tol} (diff image {diff['diff']})"
            )
    return problems


def update(results: Path, notebooks: list[str]) -> None:
    """Copy results into the baselines and print every quantity that moved."""
    for nb in notebooks:
        src, dst = results / nb, BASELINES / nb
        if not (src / "numbers.json").exists():
            raise SystemExit(f"no results for {nb} in {src}: build first (make book-ci)")
        old = load_quantities(dst) if dst.exists() else {}
        new = load_quantities(src)
        dst.mkdir(parents=True, exist_ok=True)
        moved = [k for k in sorted(set(old) | set(new)) if old.get(k) != new.get(k)]
        for k in moved:
            print(f"{nb}: {k}: {old.get(k, '<new>')!r} -> {new.get(k, '<removed>')!r}")
        for p in [*dst.glob("*.png"), *regression_files(dst)]:
            p.unlink()
        for p in [*src.glob("*.png"), *regression_files(src)]:
            shutil.copy2(p, dst / p.name)
        print(f"{nb}: {len(moved)} quantities moved; {len(list(src.glob('*.png')))} figures copied")


def main(argv: list[str] | None = None) -> int:
    sys.path.insert(0, str(REPO))
    from tools.book import toc_notebooks

    parser = argparse.ArgumentParser(description="papermill regression baselines")
    parser.add_argument("action", choices=("update", "check"))
    parser.add_argument("--results", type=Path, default=DEFAULT_RESULTS)
    args = parser.parse_args(argv)
    notebooks = [Path(n).name for n in toc_notebooks()]
    if args.action == "update":
        update(args.results, notebooks)
        return 0
    tolerances = load_tolerances()
    problems = [p for nb in notebooks for p in compare_numbers(nb, args.results, tolerances)
                + compare_figures(nb, args.results, tolerances)]
    print("\n".join(problems) if problems else "all quantities and figures within tolerance")
    return 1 if problems else 0


if __name__ == "__main__":
    raise SystemExit(main())
