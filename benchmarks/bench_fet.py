"""Benchmark: finite elements in time (FET) vs SciPy Radau, BDF, LSODA, DOP853 on the thesis rattle case.

Model: ``m_e q'' + f_n(q, q') = m_e r_b1 θ1''(t)`` (Zhao 2002, eq 2.10/2.11), the speed-1, pair-2
unladen pair (I = 1.05e-3 kg·m², r_b = 20.65 / 43.72 mm, k = 2.39e8 N/m, ζ = 0.05, b = 1.25e-4 m,
no drag) driven by a harmonic driving-gear acceleration at 38.8 rad/s
(:func:`rattle.models.pair.thesis_drive`), from rest, over two drive periods.

Error of a run = max over its own output times of ``max(|q − q_ex|/b, |q' − q'_ex|/(b ω_n))`` against
:func:`rattle.solvers.exact.solve_pair_exact` (nondimensional).  Each method is run over a sweep of
settings; for each error level (1e-4, 1e-6, 1e-8) the table reports the cheapest setting that reaches
it (best-of-N wall-clock, all in the same run).  SciPy methods use the event-restart driver
:mod:`rattle.solvers.ode` (region-wise smooth right-hand side, switches located and restarted).

FET variants: cG(k) and the thesis form with elements aligned on the switches
(:func:`rattle.solvers.fet.solve.solve_pair_fet`), and the thesis algorithm proper (fixed mesh, Newton with
the backlash load integrated piecewise over sub-intervals).  Targets: aligned FET at least 10× faster
than Radau at 1e-6; the thesis reported FET about 10 % faster than MATLAB's ode15s (≈ BDF here).

A second part times periodic steady states: direct FET solves (shooting with aligned elements; the
assembled fixed-mesh system with sparse Newton) against marching from rest until the state at the
period boundaries has settled to 1e-8.

Run ``.venv/bin/python benchmarks/bench_fet.py [--quick]``; results go to
``benchmarks/results/bench_fet.json``.
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

from rattle.components.drives import HarmonicDrive  # noqa: E402
from rattle.models.pair import RattlePair, thesis_drive, thesis_pair  # noqa: E402
from rattle.solvers.exact import solve_pair_exact  # noqa: E402
from rattle.solvers.fet.solve import solve_fet, solve_fet_periodic, solve_pair_fet  # noqa: E402
from rattle.solvers.fet.systems import BacklashOscillator  # noqa: E402
from rattle.solvers.ode import solve_pair_ode  # noqa: E402

LEVELS = (1e-4, 1e-6, 1e-8)
TARGET_RADAU = 10.0  # aligned FET at least this many times faster than Radau at 1e-6
THESIS_CLAIM = 1.10  # thesis: FET about 10 % faster than ode15s


def _best_of(fn: Callable[[], Any], repeats: int) -> tuple[float, Any]:
    best, out = math.inf, None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def _error(sol, pair, drive, span) -> float:
    ex = solve_pair_exact(pair, drive, span, (0.0, 0.0), t_eval=sol.t)
    b, wn = pair.half_backlash, pair.natural_frequency
    return float(max(np.abs(sol.y[:, 0] - ex.y[:, 0]).max() / b, np.abs(sol.y[:, 1] - ex.y[:, 1]).max() / (b * wn)))


def _methods(pair, drive, span, quick: bool):
    """(name, family, list of (setting label, callable))."""
    wn = pair.natural_frequency
    T = 2 * math.pi / drive.max_frequency
    hc = (1.6, 1.2, 0.8, 0.6, 0.4, 0.3, 0.2) if not quick else (1.2, 0.6, 0.3)
    out = []
    for form, k in (("cg", 4), ("cg", 3), ("thesis", 4)):
        out.append((f"FET {form}({k}) aligned", "fet", [
            (f"h*wn={c}", lambda c=c, form=form, k=k: solve_pair_fet(pair, drive, span, form=form, order=k,
                                                                     h=c / wn, h_free=T / 60)) for c in hc]))
    hf = (0.8, 0.4, 0.2, 0.1, 0.05) if not quick else (0.8, 0.4)
    out.append(("FET thesis(3) fixed mesh", "fet-fixed", [
        (f"h*wn={c}", lambda c=c: solve_pair_fet(pair, drive, span, form="thesis", order=3, h=c / wn,
                                                 mesh="fixed")) for c in hf]))
    rt = (1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12) if not quick else (1e-6, 1e-8, 1e-10)
    for meth in ("Radau", "BDF", "LSODA", "DOP853"):
        out.append((f"{meth}+events", "ode", [
            (f"rtol={r:g}", lambda r=r, meth=meth: solve_pair_ode(pair, drive, span, method=meth, rtol=r))
            for r in rt]))
    return out


def run_accuracy(n_periods: float, repeats: int, quick: bool) -> dict[str, Any]:
    pair, drive = thesis_pair(), thesis_drive()
    T = 2 * math.pi / drive.max_frequency
    span = (0.0, n_periods * T)
    ex = solve_pair_exact(pair, drive, span)
    rows = []
    for name, family, settings in _methods(pair, drive, span, quick):
        for label, fn in settings:
            try:
                dt, sol = _best_of(fn, repeats)
                err = _error(sol, pair, drive, span)
                rows.append({"method": name, "family": family, "setting": label, "time_s": dt, "error": err,
                             "switches": sol.n_switches, "switches_exact": ex.n_switches})
            except Exception as exc:  # a failed setting is a row, not a crash
                rows.append({"method": name, "family": family, "setting": label, "time_s": None,
                             "error": None, "failure": f"{type(exc).__name__}: {exc}"})
            if quick and rows[-1]["error"] is not None and rows[-1]["error"] < min(LEVELS) / 10:
                break
    table: dict[str, dict[str, Any]] = {}
    for name in dict.fromkeys(r["method"] for r in rows):
        table[name] = {}
        mine = [r for r in rows if r["method"] == name and r["error"] is not None
                and r["switches"] == r["switches_exact"]]
        for lev in LEVELS:
            ok = [r for r in mine if r["error"] <= lev]
            best = min(ok, key=lambda r: r["time_s"]) if ok else None
            table[name][f"{lev:g}"] = None if best is None else {"time_s": best["time_s"], "setting": best["setting"],
                                                               "error": best["error"]}
    return {"case": {"pair": "thesis_pair()", "drive": repr(drive), "t_span_s": list(span),
                     "switches": ex.n_switches, "natural_frequency_rad_s": pair.natural_frequency},
            "rows": rows, "table": table}


def run_periodic(repeats: int, quick: bool) -> dict[str, Any]:
    out: dict[str, Any] = {}
    # (a) nondimensional stable double-sided rattle orbit (b = 1, ω_n = 1, contact-only ζ = 0.1)
    pair = RattlePair(1.0, 1.0, 1.0, stiffness=1.0, half_backlash=1.0, damping_coefficient=0.2)
    drive = HarmonicDrive([0.2], [0.5], phases=[math.pi / 2], offset=0.05)
    osc = BacklashOscillator.from_pair(pair, drive)
    T = 2 * math.pi / 0.5
    t_sh, per = _best_of(lambda: solve_fet_periodic(osc, T, form="cg", order=4, h=0.3, method="shooting",
                                                    y_guess=[0.0, 0.0]), repeats)
    y_star = per.y[0]

    def march_to_steady():
        y, n = np.zeros(2), 0
        while n < 400:
            sol = solve_fet(osc, (n * T, (n + 1) * T), y, form="cg", order=4, h=0.3)
            n += 1
            y_new = sol.y[-1]
            if np.abs(y_new - y).max() < 1e-8:
                return n, y_new
            y = y_new
        return n, y

    t_m, (n_per, y_m) = _best_of(march_to_steady, repeats)
    t_gl, glob = _best_of(lambda: solve_fet_periodic(osc, T, form="thesis", order=3, n_elements=200,
                                                     method="global", y_guess=per), repeats)
    out["nondimensional_stable"] = {
        "multipliers_abs": np.abs(per.stats["floquet_multipliers"]).tolist(), "switches": per.n_switches,
        "shooting_time_s": t_sh, "shooting_iterations": per.stats["newton_iterations"],
        "march_time_s": t_m, "march_periods": n_per, "march_vs_direct_difference": float(np.abs(y_m - y_star).max()),
        "global_fixed_time_s": t_gl, "global_vs_shooting_difference": float(np.abs(glob.y[0] - y_star).max()),
        "ratio_march_over_shooting": t_m / t_sh,
    }
    # (b) the thesis case itself: the period-1 orbit
    pair, drive = thesis_pair(), thesis_drive()
    osc = BacklashOscillator.from_pair(pair, drive)
    T = 2 * math.pi / drive.max_frequency
    wn = pair.natural_frequency
    t_th, per = _best_of(lambda: solve_fet_periodic(osc, T, form="cg", order=4, h=0.8 / wn, h_free=T / 60,
                                                    method="shooting", max_iter=40), 1 if quick else repeats)
    mu = per.stats["floquet_multipliers"]
    out["thesis_case"] = {"shooting_time_s": t_th, "iterations": per.stats["newton_iterations"],
                          "switches": per.n_switches, "multipliers_abs": np.abs(mu).tolist(),
                          "stable": bool(np.abs(mu).max() < 1.0)}
    return out


def _fmt(cell):
    return "—" if cell is None else f"{1e3 * cell['time_s']:.1f}"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="half a period, one repetition, fewer settings")
    args = ap.parse_args(argv)
    quick = args.quick
    repeats = 1 if quick else 3
    tic = time.perf_counter()
    from rattle.solvers.fet.symbolic import reference_matrices

    for k in (1, 2, 3, 4):  # generate the symbolic element matrices once, outside every timing
        reference_matrices(k)
    acc = run_accuracy(0.5 if quick else 2.0, repeats, quick)
    per = run_periodic(repeats, quick)
    table = acc["table"]
    print(f"Thesis rattle case, {acc['case']['t_span_s'][1]:.3f} s, {acc['case']['switches']} switches; "
          f"time [ms] of the cheapest run reaching each nondimensional error (best of {repeats}):")
    print(f"{'method':28s}" + "".join(f"{'<=' + format(lv, 'g'):>12s}" for lv in LEVELS) + "   settings")
    for name, cells in table.items():
        sets = ", ".join(("—" if c is None else c["setting"]) for c in cells.values())
        print(f"{name:28s}" + "".join(f"{_fmt(c):>12s}" for c in cells.values()) + f"   {sets}")
    fails = [r for r in acc["rows"] if r.get("failure")]
    for r in fails:
        print(f"  failed: {r['method']} {r['setting']}: {r['failure'][:100]}")

    aligned = [n for n in table if "aligned" in n]
    ratios: dict[str, Any] = {}
    for lev in LEVELS:
        key = f"{lev:g}"
        fets = [table[n][key]["time_s"] for n in aligned if table[n][key] is not None]
        best_fet = min(fets) if fets else None
        for ref in ("Radau+events", "BDF+events", "LSODA+events", "DOP853+events"):
            cell = table[ref][key]
            ratios[f"{ref}/aligned FET @{key}"] = (cell["time_s"] / best_fet) if (cell and best_fet) else None
        thesis_cell = table["FET thesis(3) fixed mesh"][key]
        bdf = table["BDF+events"][key]
        ratios[f"BDF+events/thesis fixed FET @{key}"] = (bdf["time_s"] / thesis_cell["time_s"]
                                                        if (bdf and thesis_cell) else None)
    print("\nRatios (same run; > 1 means FET faster):")
    for k, v in ratios.items():
        print(f"  {k:40s} {'—' if v is None else f'{v:8.2f}x'}")
    r6 = ratios["Radau+events/aligned FET @1e-06"]
    met = r6 is not None and r6 >= TARGET_RADAU
    print(f"Target aligned FET >= {TARGET_RADAU:g}x faster than Radau at 1e-6: "
          f"{'MET' if met else 'NOT MET'} ({'—' if r6 is None else f'{r6:.1f}x'})")
    common = [f"{lv:g}" for lv in LEVELS if ratios[f"BDF+events/thesis fixed FET @{lv:g}"] is not None]
    th_level = common[-1] if common else None
    th = ratios[f"BDF+events/thesis fixed FET @{th_level}"] if th_level else None
    ratios["thesis_claim_level"] = th_level
    print(f"Thesis claim 'FET ~10 % faster than ode15s' (thesis fixed-mesh FET vs BDF, finest common level "
          f"{th_level}): {'—' if th is None else f'{th:.2f}x'} (claim {THESIS_CLAIM:.2f}x)")
    nd = per["nondimensional_stable"]
    print(f"\nPeriodic steady state, nondimensional stable orbit (|mu| = {max(nd['multipliers_abs']):.3f}, "
          f"{nd['switches']} switches per period):")
    print(f"  direct cG(4) shooting from rest : {1e3 * nd['shooting_time_s']:8.1f} ms "
          f"({nd['shooting_iterations']} Newton)")
    print(f"  assembled thesis(3) fixed mesh  : {1e3 * nd['global_fixed_time_s']:8.1f} ms "
          f"(differs from shooting by {nd['global_vs_shooting_difference']:.1e})")
    print(f"  marching from rest to 1e-8      : {1e3 * nd['march_time_s']:8.1f} ms ({nd['march_periods']} periods; "
          f"differs from direct by {nd['march_vs_direct_difference']:.1e})")
    print(f"  ratio marching / direct         : {nd['ratio_march_over_shooting']:8.1f}x")
    tc = per["thesis_case"]
    print(f"Thesis case period-1 orbit: shooting {1e3 * tc['shooting_time_s']:.0f} ms, {tc['iterations']} Newton, "
          f"{tc['switches']} switches, |mu| = {', '.join(f'{m:.3g}' for m in tc['multipliers_abs'])} -> "
          f"{'stable' if tc['stable'] else 'UNSTABLE: marching cannot converge to it; only a direct solve finds it'}")
    total = time.perf_counter() - tic
    print(f"\nTotal benchmark time {total:.1f} s")
    result = {"accuracy": acc, "ratios": ratios, "target_radau_met": met, "periodic": per, "quick": quick,
              "repeats": repeats, "total_time_s": total, "python": platform.python_version(),
              "numpy": np.__version__, "machine": platform.machine()}
    out = REPO / "benchmarks" / "results" / "bench_fet.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=1, default=float))
    print(f"wrote {out.relative_to(REPO)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
