"""Portable papermill regression: baselines, measured spread, and tolerances by class.

Rattle is chaotic (an initial perturbation grows ~18-fold per excitation period), so a notebook's
numbers fall into three classes, and ``tests/baselines/tolerances.toml`` gives every quantity one
(dotted key, glob patterns allowed, exact keys win, then patterns in file order)::

    [ch2_decoupling.numbers]
    "four_dof.I*" = { class = "deterministic", rtol = 1e-12, atol = 0 }
    "table2_1.*.e1_*" = { class = "statistical", rtol = 1e-9 }
    "explorer_default.mode" = { class = "categorical" }

deterministic
    computed where perturbation growth stays far below the tolerance (linear models, closed forms,
    horizons shorter than the sensitivity horizon).  Compared with the stated ``rtol``/``atol``
    against the unperturbed baseline; ``make baselines`` checks that the perturbed runs moved it by
    at most a tenth of that tolerance.
statistical
    averages over chaotic windows.  The reference is the mean of the ``N_RUNS`` baseline runs (one
    unperturbed, the others with ``RATTLE_PERTURB=1e-12`` and seeds 1..N_RUNS-1) and the tolerance is
    ``K * s + (atol + rtol |mean|)``, ``s`` the measured standard deviation over those runs and ``K``
    the two-sided prediction-interval factor of a new run for a false-alarm rate of
    ``FALSE_ALARM`` per quantity (Student t with ``N_RUNS - 1`` degrees of freedom): ``K = 8.36``
    for 8 runs.  ``rtol``/``atol`` are a round-off floor only (a quantity that no perturbed run moved).
categorical
    labels (rattle modes, rankings, counts used as labels): compared exactly, and allowed only where
    every perturbed run gave the same value; ``make baselines`` fails on an unstable one (report it as
    counts or shares instead).

Figures (``[<notebook>.figures]``) are either ``{ class = "pixel", rms = 2.0 }`` (image RMS against
the baseline; only for figures that no perturbed run changes by more than a quarter of ``rms``) or
``{ class = "summary", by = ["rattle.*", ...] }``: a figure of a chaotic window, compared through the
regression quantities matched by ``by`` (which must exist), and here only checked to be produced
with the baseline's pixel size.

Files
-----
``<results>/<notebook>/numbers.json`` (+ named tables ``<table>.json``) and ``*.png`` come from a
build (``tools/book.py``).  ``tests/baselines/<notebook>/`` mirrors them, plus ``spread.json``: per
quantity the mean, standard deviation, minimum and maximum over the baseline runs (and the distinct
values of a label), per figure the largest RMS of a perturbed run against the unperturbed one.

Usage
-----
    python tools/regression.py update --results DIR --perturbed DIR1 DIR2 ...   # new baselines + spread
    python tools/regression.py check  [--results DIR]   # print differences, exit 1 on failure
    python tools/regression.py propose --results DIR --perturbed DIR1 ...  # TOML classes for new keys
"""

from __future__ import annotations

import argparse
import fnmatch
import json
import math
import shutil
import sys
import tomllib
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
BASELINES = REPO / "tests" / "baselines"
DEFAULT_RESULTS = REPO / "_build" / "ci" / "_build" / "results"

#: Baseline runs: one unperturbed and N_RUNS - 1 with RATTLE_PERTURB=PERTURBATION, seeds 1..N_RUNS-1.
N_RUNS = 8
PERTURBATION = 1e-12
#: False-alarm probability per statistical quantity and check.
FALSE_ALARM = 1e-4
#: A deterministic quantity may move by at most this share of its tolerance in the perturbed runs.
DETERMINISTIC_MARGIN = 0.1
#: A pixel-compared figure may move by at most this share of its RMS tolerance in the perturbed runs.
PIXEL_MARGIN = 0.25
CLASSES = ("deterministic", "statistical", "categorical")
FIGURE_CLASSES = ("pixel", "summary")
SPREAD_FILE = "spread.json"


def prediction_factor(n_runs: int = N_RUNS, false_alarm: float = FALSE_ALARM) -> float:
    """``K``: a new run lies within ``mean ± K s`` with probability ``1 - false_alarm`` (normal spread)."""
    from scipy.stats import t

    return float(t.ppf(1.0 - false_alarm / 2.0, n_runs - 1) * math.sqrt(1.0 + 1.0 / n_runs))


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


#: JSON files of a results directory that are not regression quantities.
NOT_COMPARED = ("ledger.json", "timings.json", "timing.json", "perturbation.json", SPREAD_FILE)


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


def _is_label(v: object) -> bool:
    return isinstance(v, bool | str) or v is None


def _elements(v: object) -> list[object]:
    """A quantity as a flat list of scalars (a scalar is a list of one)."""
    if isinstance(v, list):
        return [x for item in v for x in _elements(item)]
    return [v]


def _same_shape(a: object, b: object) -> bool:
    if isinstance(a, list) or isinstance(b, list):
        return isinstance(a, list) and isinstance(b, list) and len(a) == len(b) and all(
            _same_shape(x, y) for x, y in zip(a, b, strict=True))
    return True


# ------------------------------------------------------------------------------------------ spread
def measure_spread(runs: list[dict[str, object]]) -> dict[str, dict]:
    """Per quantity over the runs: numbers -> mean/std/min/max (lists elementwise); labels -> values.

    ``runs[0]`` is the unperturbed run; a quantity missing from, or shaped differently in, any run is
    recorded with ``"unstable": true``.
    """
    out: dict[str, dict] = {}
    for key, ref in runs[0].items():
        vals = [r.get(key) for r in runs]
        if any(v is None and ref is not None for v in vals) or not all(_same_shape(ref, v) for v in vals):
            out[key] = {"unstable": True, "values": [repr(v) for v in vals]}
            continue
        cols = [_elements(v) for v in vals]
        if any(_is_label(x) for x in cols[0]):
            distinct = sorted({json.dumps(v, sort_keys=True) for v in vals})
            out[key] = {"values": [json.loads(d) for d in distinct]}
            continue
        arr = [[float(x) for x in c] for c in cols]
        n = len(arr)
        means, stds, lo, hi = [], [], [], []
        for j in range(len(arr[0])):
            xs = [a[j] for a in arr]
            m = sum(xs) / n
            means.append(m)
            stds.append(math.sqrt(sum((x - m) ** 2 for x in xs) / (n - 1)) if n > 1 else 0.0)
            lo.append(min(xs))
            hi.append(max(xs))
        scalar = not isinstance(ref, list)
        out[key] = {"n": n, "mean": means[0] if scalar else means, "std": stds[0] if scalar else stds,
                    "min": lo[0] if scalar else lo, "max": hi[0] if scalar else hi}
    return out


def moved(spread: dict) -> bool:
    """True when the runs behind one :func:`measure_spread` entry differ: a number moved, a label flipped,
    or the quantity changed its shape."""
    if spread.get("unstable"):
        return True
    if "values" in spread:
        return len(spread["values"]) > 1
    return any(lo != hi for lo, hi in zip(_elements(spread["min"]), _elements(spread["max"]), strict=True))


def figure_spread(base: Path, perturbed: list[Path]) -> dict[str, float]:
    """Largest image RMS of each perturbed run's figures against the unperturbed run's."""
    from matplotlib.testing.compare import compare_images

    out: dict[str, float] = {}
    for fig in sorted(base.glob("*.png")):
        worst = 0.0
        for run in perturbed:
            other = run / fig.name
            if not other.exists():
                worst = math.inf
                continue
            diff = compare_images(str(fig), str(other), tol=0.0, in_decorator=True)
            worst = max(worst, 0.0 if diff is None else float(diff["rms"]))
        out[fig.stem] = worst
    return out


# ------------------------------------------------------------------------------------------ checks
def _within(got: object, ref: object, rtol: float, atol: float) -> bool:
    g, r = _elements(got), _elements(ref)
    if len(g) != len(r):
        return False
    for a, b in zip(g, r, strict=True):
        if _is_label(a) or _is_label(b):
            if a != b:
                return False
        elif abs(float(a) - float(b)) > atol + rtol * abs(float(b)):
            return False
    return True


def _within_spread(got: object, spread: dict, k: float, rtol: float, atol: float) -> bool:
    g = _elements(got)
    means, stds = _elements(spread["mean"]), _elements(spread["std"])
    if len(g) != len(means) or any(_is_label(x) for x in g):
        return False
    return all(abs(float(x) - m) <= k * s + atol + rtol * abs(m) for x, m, s in zip(g, means, stds, strict=True))


def _class_of(key: str, table: dict) -> tuple[str | None, dict]:
    tol = tolerance_for(key, table)
    if not isinstance(tol, dict):
        return None, {}
    return tol.get("class"), tol


def compare_numbers(notebook: str, results: Path, tolerances: dict, baselines: Path | None = None) -> list[str]:
    """Differences between a notebook's quantities and its baseline (empty list: all within tolerance)."""
    base_dir = (baselines or BASELINES) / notebook
    got_dir = results / notebook
    if not (got_dir / "numbers.json").exists():
        return [f"{notebook}: no numbers.json in {got_dir} (did the notebook call report.write()?)"]
    if not (base_dir / "numbers.json").exists():
        return [f"{notebook}: no baseline {base_dir / 'numbers.json'}; run `make baselines`"]
    got, ref = load_quantities(got_dir), load_quantities(base_dir)
    spread_path = base_dir / SPREAD_FILE
    spread = json.loads(spread_path.read_text())["numbers"] if spread_path.exists() else {}
    table = tolerances.get(notebook, {}).get("numbers", {})
    k = prediction_factor()
    problems = []
    for key in sorted(set(got) | set(ref)):
        if key not in ref:
            problems.append(f"{notebook}: new quantity {key} = {got[key]!r} has no baseline")
            continue
        if key not in got:
            problems.append(f"{notebook}: quantity {key} disappeared (baseline {ref[key]!r})")
            continue
        cls, tol = _class_of(key, table)
        rtol, atol = float(tol.get("rtol", 0.0)), float(tol.get("atol", 0.0))
        if cls not in CLASSES:
            problems.append(f"{notebook}: no tolerance class stated for quantity {key} in "
                            "tests/baselines/tolerances.toml")
        elif cls == "deterministic":
            if not _within(got[key], ref[key], rtol, atol):
                problems.append(f"{notebook}: {key} = {got[key]!r}, baseline {ref[key]!r} "
                                f"(deterministic: rtol={rtol:g}, atol={atol:g})")
        elif cls == "categorical":
            if got[key] != ref[key]:
                problems.append(f"{notebook}: {key} = {got[key]!r}, baseline {ref[key]!r} (categorical)")
        else:
            sp = spread.get(key)
            if sp is None or "mean" not in sp:
                problems.append(f"{notebook}: statistical quantity {key} has no measured spread; "
                                "run `make baselines`")
            elif not _within_spread(got[key], sp, k, rtol, atol):
                problems.append(f"{notebook}: {key} = {got[key]!r}, mean of the baseline runs {sp['mean']!r} "
                                f"± {k:.2f} × s = {sp['std']!r} (statistical, floor rtol={rtol:g}, atol={atol:g})")
    return problems


def compare_figures(notebook: str, results: Path, tolerances: dict, baselines: Path | None = None) -> list[str]:
    """Pixel-class figures by image RMS; summary-class figures by their existence and pixel size."""
    from matplotlib.image import imread
    from matplotlib.testing.compare import compare_images

    base_dir = (baselines or BASELINES) / notebook
    table = tolerances.get(notebook, {}).get("figures", {})
    got = {p.stem: p for p in (results / notebook).glob("*.png")}
    ref = {p.stem: p for p in base_dir.glob("*.png")}
    problems = []
    quantities = list(load_quantities(base_dir)) if (base_dir / "numbers.json").exists() else []
    for name in sorted(set(got) | set(ref)):
        if name not in ref:
            problems.append(f"{notebook}: new figure {name}.png has no baseline")
            continue
        if name not in got:
            problems.append(f"{notebook}: figure {name}.png was not produced")
            continue
        tol = tolerance_for(name, table)
        cls = tol.get("class") if isinstance(tol, dict) else None
        if cls == "pixel":
            rms = float(tol["rms"])
            diff = compare_images(str(ref[name]), str(got[name]), tol=rms, in_decorator=True)
            if diff is not None:
                problems.append(f"{notebook}: figure {name}.png differs: RMS {diff['rms']:.2f} > {rms} "
                                f"(diff image {diff['diff']})")
        elif cls == "summary":
            patterns = list(tol.get("by", []))
            covered = [p for p in patterns if any(fnmatch.fnmatchcase(q, p) for q in quantities)]
            if not patterns or len(covered) != len(patterns):
                problems.append(f"{notebook}: summary figure {name} names quantities {patterns} that are not "
                                "all regression quantities")
            if imread(str(got[name])).shape != imread(str(ref[name])).shape:
                problems.append(f"{notebook}: figure {name}.png changed its pixel size")
        else:
            problems.append(f"{notebook}: no figure class (pixel or summary) stated for {name} in "
                            "tests/baselines/tolerances.toml")
    return problems


def check_classes(notebook: str, spread: dict, figures: dict[str, float], tolerances: dict) -> list[str]:
    """Classifications that the measured spread contradicts (run by ``update``)."""
    table = tolerances.get(notebook, {}).get("numbers", {})
    problems = []
    for key, sp in sorted(spread.items()):
        cls, tol = _class_of(key, table)
        if sp.get("unstable"):
            problems.append(f"{notebook}: {key} changes shape or disappears under perturbation: {sp['values']}")
        elif cls is None:
            problems.append(f"{notebook}: no tolerance class stated for quantity {key}")
        elif cls == "categorical" and len(sp.get("values", [])) > 1:
            problems.append(f"{notebook}: categorical {key} is not stable under perturbation "
                            f"(values {sp['values']}); report it as counts or shares")
        elif cls == "deterministic" and "mean" in sp:
            rtol, atol = float(tol.get("rtol", 0.0)), float(tol.get("atol", 0.0))
            for lo, hi in zip(_elements(sp["min"]), _elements(sp["max"]), strict=True):
                ref = max(abs(lo), abs(hi))
                if hi - lo > DETERMINISTIC_MARGIN * (atol + rtol * ref):
                    problems.append(f"{notebook}: deterministic {key} moved by {hi - lo:.3g} under perturbation "
                                    f"(> {DETERMINISTIC_MARGIN} × its tolerance): class it statistical")
                    break
        elif cls == "statistical" and "values" in sp:
            problems.append(f"{notebook}: statistical {key} is a label; class it categorical")
    fig_table = tolerances.get(notebook, {}).get("figures", {})
    for name, rms in sorted(figures.items()):
        tol = tolerance_for(name, fig_table)
        if isinstance(tol, dict) and tol.get("class") == "pixel" and rms > PIXEL_MARGIN * float(tol["rms"]):
            problems.append(f"{notebook}: pixel figure {name} moved by RMS {rms:.2f} under perturbation "
                            f"(> {PIXEL_MARGIN} × {tol['rms']}): compare it through a summary")
    return problems


# ------------------------------------------------------------------------------------------ update
def update(results: Path, perturbed: list[Path], notebooks: list[str], tolerances: dict) -> int:
    """Copy results into the baselines with their measured spread; print what moved and what is misclassed."""
    if len(perturbed) + 1 != N_RUNS:
        raise SystemExit(f"need {N_RUNS - 1} perturbed runs, got {len(perturbed)}")
    problems = []
    for nb in notebooks:
        src, dst = results / nb, BASELINES / nb
        if not (src / "numbers.json").exists():
            raise SystemExit(f"no results for {nb} in {src}: build first (make book-ci)")
        old = load_quantities(dst) if dst.exists() else {}
        new = load_quantities(src)
        runs = [new] + [load_quantities(p / nb) for p in perturbed]
        spread = measure_spread(runs)
        figs = figure_spread(src, [p / nb for p in perturbed])
        problems += check_classes(nb, spread, figs, tolerances)
        dst.mkdir(parents=True, exist_ok=True)
        moved = [k for k in sorted(set(old) | set(new)) if old.get(k) != new.get(k)]
        for k in moved:
            print(f"{nb}: {k}: {old.get(k, '<new>')!r} -> {new.get(k, '<removed>')!r}")
        for p in [*dst.glob("*.png"), *regression_files(dst)]:
            p.unlink()
        for p in [*src.glob("*.png"), *regression_files(src)]:
            shutil.copy2(p, dst / p.name)
        meta = {"runs": N_RUNS, "perturbation": PERTURBATION, "seeds": list(range(1, N_RUNS)),
                "false_alarm": FALSE_ALARM, "k": prediction_factor()}
        (dst / SPREAD_FILE).write_text(json.dumps({"meta": meta, "numbers": spread, "figures": figs}, indent=1))
        print(f"{nb}: {len(moved)} quantities moved; {len(list(src.glob('*.png')))} figures copied")
    for p in problems:
        print("CLASS:", p)
    return 1 if problems else 0


def propose(results: Path, perturbed: list[Path], notebooks: list[str], tolerances: dict) -> str:
    """TOML entries for the quantities and figures that ``tolerances.toml`` does not cover yet, classed by
    their measured spread: a starting point to review, never applied automatically.

    A number the perturbed runs do not move is *deterministic* (rtol 1e-9); one they move is *statistical*
    (tolerance K·s from the spread, with a round-off floor rtol 1e-6); a label all runs agree on is
    *categorical*; a label that flips is listed as a comment (report it as a count or share instead).
    Figures the runs do not move by more than 0.5 RMS are *pixel* (rms 2), the others *summary*.
    """
    out = []
    for nb in notebooks:
        table = tolerances.get(nb, {}).get("numbers", {})
        runs = [load_quantities(results / nb)] + [load_quantities(p / nb) for p in perturbed]
        spread = measure_spread(runs)
        lines = []
        for key, sp in sorted(spread.items()):
            if _class_of(key, table)[0] is not None:
                continue
            if sp.get("unstable"):
                lines.append(f"# {key}: changes shape under perturbation: {sp['values']}")
            elif "values" in sp:
                lines.append(f'"{key}" = {{ class = "categorical" }}' if len(sp["values"]) == 1
                             else f"# {key}: a label that flips under perturbation: {sp['values']}")
            elif not moved(sp):
                lines.append(f'"{key}" = {{ class = "deterministic", rtol = 1e-9, atol = 1e-12 }}')
            else:
                lines.append(f'"{key}" = {{ class = "statistical", rtol = 1e-6, atol = 1e-12 }}')
        if lines:
            out += [f"[{nb}.numbers]", *lines, ""]
        fig_table = tolerances.get(nb, {}).get("figures", {})
        figs = figure_spread(results / nb, [p / nb for p in perturbed]) if perturbed else {}
        flines = [f'"{name}" = {{ class = "pixel", rms = 2.0 }}' if rms <= 0.5
                  else f'"{name}" = {{ class = "summary", by = [] }}  # moved by RMS {rms:.2f}'
                  for name, rms in sorted(figs.items()) if tolerance_for(name, fig_table) is None]
        if flines:
            out += [f"[{nb}.figures]", *flines, ""]
    return "\n".join(out)


def class_counts(tolerances: dict, notebooks: list[str], baselines: Path | None = None) -> dict[str, int]:
    """How many regression quantities and figures fall in each class (for the notes and the README)."""
    counts = dict.fromkeys((*CLASSES, "unclassified", *FIGURE_CLASSES), 0)
    for nb in notebooks:
        d = (baselines or BASELINES) / nb
        table = tolerances.get(nb, {}).get("numbers", {})
        for key in load_quantities(d):
            cls, _ = _class_of(key, table)
            counts[cls if cls in CLASSES else "unclassified"] += 1
        for fig in d.glob("*.png"):
            tol = tolerance_for(fig.stem, tolerances.get(nb, {}).get("figures", {}))
            if isinstance(tol, dict) and tol.get("class") in FIGURE_CLASSES:
                counts[tol["class"]] += 1
    return counts


def main(argv: list[str] | None = None) -> int:
    sys.path.insert(0, str(REPO))
    from tools.book import toc_notebooks

    parser = argparse.ArgumentParser(description="papermill regression baselines")
    parser.add_argument("action", choices=("update", "check", "classes", "propose"))
    parser.add_argument("--results", type=Path, default=DEFAULT_RESULTS)
    parser.add_argument("--perturbed", type=Path, nargs="*", default=[], help="results of the perturbed runs")
    args = parser.parse_args(argv)
    notebooks = [Path(n).name for n in toc_notebooks()]
    tolerances = load_tolerances()
    if args.action == "update":
        return update(args.results, args.perturbed, notebooks, tolerances)
    if args.action == "propose":
        print(propose(args.results, args.perturbed, notebooks, tolerances))
        return 0
    if args.action == "classes":
        print(json.dumps(class_counts(tolerances, notebooks)))
        return 0
    problems = [p for nb in notebooks for p in compare_numbers(nb, args.results, tolerances)
                + compare_figures(nb, args.results, tolerances)]
    print("\n".join(problems) if problems else "all quantities and figures within tolerance")
    return 1 if problems else 0


if __name__ == "__main__":
    raise SystemExit(main())
