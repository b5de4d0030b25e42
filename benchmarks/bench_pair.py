"""Benchmark: exact piecewise rattle solver vs SciPy integrators on the speed-1, pair-2 case.

Model: ``m_e q'' + f_n(q, q') = m_e r_b1 θ1''(t)`` (Zhao 2002, eq 2.10/2.11), the
reconstructed NT350 pair 2 (parameters.md §4.3: I = 1.05e-3 kg·m², r_b = 20.65 /
43.72 mm, k = 2.39e8 N/m, ζ = 0.05, b = 1.25e-4 m, no drag), driven by
``θ1'' = 325 sin(38.8 t)`` rad/s² (rigid-driveline estimate, see
:data:`rattle.pair.THESIS_DRIVE_AMPLITUDE`), from rest.

Every solver is timed in the same run (best of N wall-clock) and its error is
``max |q − q_exact| / b`` on a uniform output grid.  Ratios are reported against
SciPy LSODA and Radau at ``rtol = 1e-6``, in two flavours: the plain call with
the non-smooth right-hand side ("naive"), and the event-restart driver of
:mod:`rattle.solvers.ode` ("+events"); the target check uses the *faster* of
the two so that it is not flattered.

Run ``.venv/bin/python benchmarks/bench_pair.py [--quick]``; results go to
``benchmarks/results/bench_pair.json``.
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

from rattle.pair import THESIS_DRIVE_FREQUENCY, thesis_drive, thesis_pair  # noqa: E402
from rattle.solvers.exact import solve_pair_exact  # noqa: E402
from rattle.solvers.ode import solve_pair_ode  # noqa: E402

TARGET_LSODA = 50.0  # exact must be at least this many times faster than SciPy LSODA (rtol 1e-6)
TARGET_RADAU = 1000.0  # ... and than SciPy Radau (rtol 1e-6)
ACCURATE = 1e-6  # "accurate" means max |q - q_exact| <= ACCURATE * b


def _best_of(fn: Callable[[], Any], repeats: int) -> tuple[float, Any]:
    best, out = math.inf, None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def run_benchmark(
    n_periods: float = 2.0,
    repeats: int = 3,
    include_radau: bool = True,
    rtols: Sequence[float] = (1e-6, 1e-8, 1e-10, 1e-12),
    n_out: int = 2001,
) -> dict[str, Any]:
    """Time the exact solver and SciPy solvers on the speed-1 pair-2 case.

    Parameters
    ----------
    n_periods : float, optional
        Horizon in excitation periods ``2π/38.8`` s [-].
    repeats : int, optional
        Best-of-N repetitions for each SciPy run [-] (the exact solver uses ``max(5, N)``).
    include_radau : bool, optional
        Also time Radau (slow).
    rtols : sequence of float, optional
        Relative tolerances for the event-restart LSODA and DOP853 runs [-].
    n_out : int, optional
        Number of uniform output times [-].

    Returns
    -------
    dict
        ``horizon_s``, ``runs`` (name, time_s [s], error_over_b [-], n_switches, nfev),
        ``ratios`` and ``targets`` (measured ratio, target, met).
    """
    pair, drive = thesis_pair(), thesis_drive()
    b = pair.half_backlash
    horizon = n_periods * 2.0 * math.pi / THESIS_DRIVE_FREQUENCY
    t_eval = np.linspace(0.0, horizon, n_out)
    span = (0.0, horizon)

    t_ex, ref = _best_of(lambda: solve_pair_exact(pair, drive, span, t_eval=t_eval), max(5, repeats))
    runs: list[dict[str, Any]] = [
        {"name": "exact", "rtol": None, "time_s": t_ex, "error_over_b": 0.0, "n_switches": ref.n_switches, "nfev": 0}
    ]

    def add(name: str, method: str, rtol: float, locate: bool) -> None:
        dt, sol = _best_of(
            lambda: solve_pair_ode(pair, drive, span, method=method, rtol=rtol, t_eval=t_eval, locate_switches=locate),
            repeats,
        )
        err = float(np.max(np.abs(sol.y[:, 0] - ref.y[:, 0])) / b)
        runs.append(
            {
                "name": name,
                "rtol": rtol,
                "time_s": dt,
                "error_over_b": err,
                "n_switches": sol.n_switches,
                "nfev": int(sol.stats.get("nfev", 0)),
            }
        )

    add("LSODA naive", "LSODA", 1e-6, False)
    for rtol in rtols:
        add("LSODA+events", "LSODA", rtol, True)
    for rtol in rtols:
        add("DOP853+events", "DOP853", rtol, True)
    if include_radau:
        add("Radau naive", "Radau", 1e-6, False)
        add("Radau+events", "Radau", 1e-6, True)
        add("Radau+events", "Radau", 1e-10, True)

    def find(name: str, rtol: float) -> dict[str, Any] | None:
        return next((r for r in runs if r["name"] == name and r["rtol"] == rtol), None)

    ratios: dict[str, float] = {}
    for key in ("LSODA naive", "LSODA+events", "Radau naive", "Radau+events"):
        r = find(key, 1e-6)
        if r is not None:
            ratios[f"{key} rtol=1e-6 / exact"] = r["time_s"] / t_ex
    accurate = [r for r in runs[1:] if r["error_over_b"] <= ACCURATE]
    fastest_ode = min(accurate, key=lambda r: r["time_s"]) if accurate else None
    if fastest_ode is not None:
        ratios["fastest accurate SciPy run / exact"] = fastest_ode["time_s"] / t_ex

    targets = {}
    lsoda = [r for r in (find("LSODA naive", 1e-6), find("LSODA+events", 1e-6)) if r is not None]
    if lsoda:
        ratio = min(r["time_s"] for r in lsoda) / t_ex
        targets["vs LSODA rtol=1e-6 (faster variant)"] = {
            "ratio": ratio,
            "target": TARGET_LSODA,
            "met": ratio >= TARGET_LSODA,
        }
    radau = [r for r in (find("Radau naive", 1e-6), find("Radau+events", 1e-6)) if r is not None]
    if radau:
        ratio = min(r["time_s"] for r in radau) / t_ex
        targets["vs Radau rtol=1e-6 (faster variant)"] = {
            "ratio": ratio,
            "target": TARGET_RADAU,
            "met": ratio >= TARGET_RADAU,
        }

    return {
        "case": "speed-1 pair-2, theta'' = 325 sin(38.8 t) rad/s^2, from rest, b = 1.25e-4 m, zeta = 0.05",
        "horizon_s": horizon,
        "n_periods": n_periods,
        "n_out": n_out,
        "repeats": repeats,
        "accuracy_threshold_over_b": ACCURATE,
        "fastest_accurate_scipy": None
        if fastest_ode is None
        else f"{fastest_ode['name']} rtol={fastest_ode['rtol']:g}",
        "runs": runs,
        "ratios": ratios,
        "targets": targets,
        "machine": {
            "python": platform.python_version(),
            "platform": platform.platform(),
            "processor": platform.machine(),
        },
    }


def _print(res: dict[str, Any]) -> None:
    print(f"case: {res['case']}")
    print(
        f"horizon: {res['horizon_s']:.4f} s ({res['n_periods']:g} drive periods), {res['n_out']} output times, "
        f"best of {res['repeats']}"
    )
    print(f"{'solver':<16}{'rtol':>8}{'time [ms]':>12}{'max|dq|/b':>12}{'switches':>10}{'nfev':>9}")
    for r in res["runs"]:
        rt = "-" if r["rtol"] is None else f"{r['rtol']:.0e}"
        row = f"{r['name']:<16}{rt:>8}{r['time_s'] * 1e3:>12.2f}{r['error_over_b']:>12.2e}"
        print(f"{row}{r['n_switches']:>10d}{r['nfev']:>9d}")
    print(f"fastest SciPy run with error <= {res['accuracy_threshold_over_b']:g}·b: {res['fastest_accurate_scipy']}")
    for k, v in res["ratios"].items():
        print(f"ratio {k}: {v:.1f}x")
    for k, v in res["targets"].items():
        verdict = "MET" if v["met"] else "NOT MET"
        print(f"target {k}: measured {v['ratio']:.1f}x, target >= {v['target']:g}x -> {verdict}")


def main(argv: Sequence[str] | None = None) -> int:
    """Command-line entry point; returns the exit status."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="short horizon, one repetition, no Radau at 1e-10")
    ap.add_argument("--periods", type=float, default=None, help="horizon in drive periods (default 2; quick 0.5)")
    ap.add_argument("--out", type=Path, default=REPO / "benchmarks" / "results" / "bench_pair.json")
    args = ap.parse_args(argv)
    if args.quick:
        res = run_benchmark(n_periods=args.periods or 0.5, repeats=1, rtols=(1e-6, 1e-10))
    else:
        res = run_benchmark(n_periods=args.periods or 2.0)
    _print(res)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(res, indent=2) + "\n")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
