"""Benchmark: cases per second of a rattle map, batch kernel vs explore() per case vs SciPy LSODA per case.

The cases are those of a map of the shipped transmission (thesis configuration), speed 1, every unladen
pair, engine speed 800…4000 rpm × torque amplitude 0…80 N·m × drag 0…0.2 N·m (:func:`rattle.analysis.maps.map_cases`).
Each case is the explorer's model: the rigid baseline's frequency response drives the pair's rattle SDOF
from a centred start for 2 + 6 excitation periods, E1 on 1024 uniform samples per period, impacts and mode
over the last 6 (:mod:`rattle.analysis.explorer`).  Measured in the same run:

* ``batch``: :func:`rattle.analysis.maps.evaluate_batch` with ``method="batch"`` (one
  :func:`rattle.solvers.batch.solve_exact_batch` per pair: the exact solver's switch loop over the whole batch,
  compiled with numba), all cases;
* ``explore``: the same function with ``method="explore"`` (:func:`rattle.analysis.explorer.explore` case
  by case) on every ``k``-th case;
* ``scipy``: the same SDOF solved by ``solve_ivp`` LSODA with located, restarted switches
  (:func:`rattle.solvers.ode.solve_pair_ode` through the decoupled pipeline, rtol 1e-8) and the same E1, on a
  few cases.

Equal accuracy: the batch rows equal the explore rows (checked here on the subset: max relative E1
difference and impact counts); the LSODA E1 differs from the exact one by its own integration error
(printed).  One process, shared 2-core machine; the numba compile (first run of a checkout only) is done
before timing.  Run ``.venv/bin/python benchmarks/bench_map.py [--amplitudes 9] [--every 20] [--scipy 6]``;
results go to ``benchmarks/results/bench_map.json``.
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

from rattle.analysis import maps  # noqa: E402
from rattle.analysis.explorer import build_explorer  # noqa: E402
from rattle.analysis.impacts import driven_gear_acceleration, impact_statistics  # noqa: E402
from rattle.analysis.indices import e1  # noqa: E402
from rattle.analysis.maps import MapGrid, evaluate_batch, map_cases  # noqa: E402
from rattle.models.pair import RattlePair  # noqa: E402
from rattle.simulation.decoupled import decoupled_baseline  # noqa: E402
from rattle.solvers import batch as batch_mod  # noqa: E402
from rattle.transmission import load_transmission  # noqa: E402


def scipy_case(tr, case, spp: int = 1024, settle: int = 2, n_per: int = 6) -> tuple[float, float]:
    """One case with the SDOF solved by LSODA (+ located switches, rtol 1e-8): (E1, impacts per period)."""
    mdl = build_explorer(tr, case.speed, case.pair)
    d = mdl.driver
    pair = RattlePair(d.driven_inertia, d.rb_driving, d.rb_driven, d.stiffness, case.backlash,
                      damping_ratio=case.damping_ratio, drag_torque=case.drag_torque)
    period = 2.0 * math.pi / case.excitation_frequency
    t0, t1 = settle * period, (settle + n_per) * period
    t = np.linspace(t0, t1, n_per * spp + 1)
    stage = decoupled_baseline(mdl.baseline, (0.0, t1), "harmonic", amplitudes=[case.torque_amplitude],
                               frequencies=[case.excitation_frequency], phases=[0.0])
    pr = stage.solve_pair(mdl.pair, "LSODA", (0.0, 0.0), t, rattle_pair=pair, rtol=1e-8)
    _, a_g = driven_gear_acceleration(pr.solution, pr.driving_acceleration, r_driving=d.rb_driving,
                                      r_driven=d.rb_driven, q_ddot=pr.relative_acceleration)
    a_f = stage.response.acceleration(mdl.baseline.engine_dof, t)
    val = e1(t, a_g, t, a_f, period=period, t_start=t0, n_periods=n_per, kind="acceleration", method="uniform",
             samples_per_period=spp) if case.torque_amplitude > 0 else 0.0
    return float(val), impact_statistics(pr.solution.events, t_span=(t0, t1)).n_impacts / n_per


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--engine-speeds", type=int, default=33, help="engine speeds 800..4000 rpm")
    ap.add_argument("--amplitudes", type=int, default=9, help="torque amplitudes 0..80 N·m")
    ap.add_argument("--drags", type=int, default=5, help="drag torques 0..0.2 N·m")
    ap.add_argument("--every", type=int, default=20, help="explore() on every k-th case")
    ap.add_argument("--scipy", type=int, default=6, help="number of LSODA cases")
    ap.add_argument("--out", type=Path, default=REPO / "benchmarks" / "results" / "bench_map.json")
    args = ap.parse_args()
    tr = load_transmission()
    grid = MapGrid(speeds=(1,), engine_speed_rpm=f"800:4000:{args.engine_speeds}",
                   torque_amplitude=f"0:80:{args.amplitudes}", drag_torque=f"0:0.2:{args.drags}")
    cases = map_cases(tr, grid)
    evaluate_batch(tr, cases[:3])  # numba compile / cache load outside the timing

    stats: list = []
    real = maps.solve_exact_batch

    def counted(problems, t_evals):
        sols, st = real(problems, t_evals, with_stats=True)
        stats.append(st)
        return sols

    maps.solve_exact_batch = counted
    w = time.perf_counter()
    rows_b = evaluate_batch(tr, cases, method="batch")
    t_batch = time.perf_counter() - w
    maps.solve_exact_batch = real
    sub = cases[:: args.every]
    w = time.perf_counter()
    rows_e = evaluate_batch(tr, sub, method="explore")
    t_expl = time.perf_counter() - w
    driven = [c for c in sub if c.torque_amplitude > 0]
    sc = driven[:: max(1, len(driven) // max(args.scipy, 1))][: args.scipy]
    w = time.perf_counter()
    sc_res = [scipy_case(tr, c) for c in sc]
    t_sc = time.perf_counter() - w

    rb_sub = rows_b[:: args.every]
    rel = [abs(a["e1"] - b["e1"]) / b["e1"] for a, b in zip(rb_sub, rows_e, strict=True) if b["e1"] > 0]
    same_imp = all(a["impacts_per_period"] == b["impacts_per_period"] and a["mode"] == b["mode"]
                   for a, b in zip(rb_sub, rows_e, strict=True))
    exact_sc = [rows_b[cases.index(c)] for c in sc]
    sc_rel = [abs(v - r["e1"]) / r["e1"] for (v, _), r in zip(sc_res, exact_sc, strict=True) if r["e1"] > 0]
    cps = {"batch": len(cases) / t_batch, "explore": len(sub) / t_expl, "scipy_lsoda": len(sc) / t_sc}
    n_kernel = sum(s.n_kernel for s in stats)
    n_fb = sum(s.n_fallback for s in stats)
    solve_s = sum(s.wall_total for s in stats)
    loop_s = sum(s.wall_loop for s in stats)
    res = {
        "machine": platform.platform(), "python": platform.python_version(), "compiled": batch_mod.COMPILED,
        "n_cases": len(cases), "n_explore": len(sub), "n_scipy": len(sc), "cases_per_s": cps,
        "ratio_batch_over_explore": cps["batch"] / cps["explore"],
        "ratio_batch_over_scipy": cps["batch"] / cps["scipy_lsoda"],
        "max_rel_e1_batch_vs_explore": max(rel, default=0.0), "impacts_and_modes_equal": bool(same_imp),
        "max_rel_e1_lsoda_vs_exact": max(sc_rel, default=0.0),
        "batch_breakdown_s": {"total": t_batch, "solve_exact_batch": solve_s, "compiled_loop": loop_s,
                              "setup_and_indices": t_batch - solve_s},
        "cases_in_kernel": n_kernel, "cases_to_solve_exact": n_fb,
        "failed": sum(r["status"] != "ok" for r in rows_b),
    }
    print(f"rattle map benchmark, speed 1 of {tr.name}: {len(cases)} cases (numba: {batch_mod.COMPILED})")
    for k, v in cps.items():
        print(f"  {k:12s} {v:9.1f} cases/s")
    print(f"  ratio batch / explore {res['ratio_batch_over_explore']:.1f}x   batch / LSODA "
          f"{res['ratio_batch_over_scipy']:.1f}x")
    print(f"  batch vs explore on {len(sub)} cases: max |dE1|/E1 = {res['max_rel_e1_batch_vs_explore']:.2e}, "
          f"impacts and modes equal: {same_imp}; LSODA vs exact max |dE1|/E1 = {res['max_rel_e1_lsoda_vs_exact']:.2e}")
    print(f"  batch time {t_batch:.2f} s: solve_exact_batch {solve_s:.2f} s (compiled loop {loop_s:.3f} s; "
          f"{n_kernel} cases in the kernel, {n_fb} to solve_exact), setup + dense output + indices "
          f"{t_batch - solve_s:.2f} s")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(res, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
