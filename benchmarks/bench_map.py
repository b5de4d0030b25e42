"""Benchmark: cases per second of a rattle map, batch kernel vs explore() per case vs SciPy LSODA per case.

The cases are those of a map of the shipped transmission (thesis configuration), speed 1, every unladen
pair, engine speed 800…4000 rpm × torque amplitude 0…80 N·m × drag 0…0.2 N·m (:func:`rattle.analysis.maps.map_cases`).
Each case is the explorer's model: the rigid baseline's frequency response drives the pair's rattle SDOF
from a centred start for 2 + 6 excitation periods; E1, impacts and mode over the last 6
(:mod:`rattle.analysis.explorer`).  Measured in the same run:

* ``batch``: :func:`rattle.analysis.maps.evaluate_batch` with ``method="batch"`` (one compiled pass per
  pair: the exact solver's switch loop and general march, E1 integrated over the closed-form segments,
  impacts and the mode rule), all cases;
* ``explore``: the same function with ``method="explore"`` (:func:`rattle.analysis.explorer.explore` case
  by case, E1 on 1024 uniform samples per period) on every ``k``-th case;
* ``scipy``: the same SDOF solved by ``solve_ivp`` LSODA with located, restarted switches
  (:func:`rattle.solvers.ode.solve_pair_ode` through the decoupled pipeline, rtol 1e-8) and the same E1 on
  1024 samples per period, on a few cases.

Accuracy.  Impacts and modes of batch and explore are the same (same switches).  E1: explore's sampled E1
carries a sampling error; the batch's is exact for the closed form.  Printed: the batch-vs-explore E1
difference at 1024 samples per period (that sampling error), and on a few cases against explore at 65536
samples per period (where the sampling error is ~1e-3, so the difference shows the batch's accuracy is at
least that), and the LSODA E1 against the batch's.  ``--scale`` also times a map of about 100,000 cases
(all five speeds, 41 engine speeds × 11 amplitudes × 11 drags), in this process and on a local
``ProcessPoolExecutor`` of 2 workers.  One process, shared 2-core machine; the numba compile (first run
of a checkout only) is done before timing.  Run ``.venv/bin/python benchmarks/bench_map.py [--every 20]
[--scipy 6] [--scale]``; results go to ``benchmarks/results/bench_map.json``.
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


def _time_rows(fn):
    w = time.perf_counter()
    rows = fn()
    return rows, time.perf_counter() - w


def _scale_run(tr, workers: int) -> dict:
    """The ~100,000-case map, in this process (workers 0) or on a process pool."""
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor

    grid = MapGrid(speeds=(1, 2, 3, 4, 5), engine_speed_rpm="800:4000:41", torque_amplitude="0:80:11",
                   drag_torque="0:0.2:11")
    n = len(map_cases(tr, grid))
    if workers:
        with ProcessPoolExecutor(workers, mp_context=mp.get_context("spawn")) as ex:
            list(ex.map(_warm, range(workers)))  # start the workers and load the compiled kernels first
            rmap, wall = _time_rows(lambda: maps.rattle_map(tr, grid, executor=ex, batch_size=1024))
    else:
        rmap, wall = _time_rows(lambda: maps.rattle_map(tr, grid, batch_size=1024))
    failed = sum(r["status"] != "ok" for r in rmap.rows)
    return {"n_cases": n, "workers": workers, "wall_s": wall, "cases_per_s": n / wall, "failed": failed}


def _warm(_i: int) -> int:
    tr = load_transmission()
    evaluate_batch(tr, map_cases(tr, MapGrid(speeds=(1,), engine_speed_rpm="2000", torque_amplitude="40",
                                             drag_torque="0")))
    return 0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--engine-speeds", type=int, default=33, help="engine speeds 800..4000 rpm")
    ap.add_argument("--amplitudes", type=int, default=9, help="torque amplitudes 0..80 N·m")
    ap.add_argument("--drags", type=int, default=5, help="drag torques 0..0.2 N·m")
    ap.add_argument("--every", type=int, default=20, help="explore() on every k-th case")
    ap.add_argument("--scipy", type=int, default=6, help="number of LSODA cases")
    ap.add_argument("--fine", type=int, default=12, help="cases compared with explore() at 65536 samples/period")
    ap.add_argument("--scale", action="store_true", help="also time the ~100,000-case map (1 and 2 workers)")
    ap.add_argument("--out", type=Path, default=REPO / "benchmarks" / "results" / "bench_map.json")
    args = ap.parse_args()
    tr = load_transmission()
    grid = MapGrid(speeds=(1,), engine_speed_rpm=f"800:4000:{args.engine_speeds}",
                   torque_amplitude=f"0:80:{args.amplitudes}", drag_torque=f"0:0.2:{args.drags}")
    cases = map_cases(tr, grid)
    evaluate_batch(tr, cases[:3])  # numba compile / cache load outside the timing

    kernel = {"s": 0.0, "entries": 0}
    real_kernel = batch_mod.bk.drive_window_batch

    def timed_kernel(*a):
        w = time.perf_counter()
        out = real_kernel(*a)
        kernel["s"] += time.perf_counter() - w
        kernel["entries"] += int(out[3][-1])
        return out

    batch_mod.bk.drive_window_batch = timed_kernel
    rows_b, t_batch = _time_rows(lambda: evaluate_batch(tr, cases, method="batch"))
    batch_mod.bk.drive_window_batch = real_kernel
    sub = cases[:: args.every]
    rows_e, t_expl = _time_rows(lambda: evaluate_batch(tr, sub, method="explore"))
    driven = [c for c in sub if c.torque_amplitude > 0]
    sc = driven[:: max(1, len(driven) // max(args.scipy, 1))][: args.scipy]
    sc_res, t_sc = _time_rows(lambda: [scipy_case(tr, c) for c in sc])

    rb_sub = rows_b[:: args.every]
    rel = [abs(a["e1"] - b["e1"]) / b["e1"] for a, b in zip(rb_sub, rows_e, strict=True) if b["e1"] > 0]
    same_imp = all(a["impacts_per_period"] == b["impacts_per_period"] and a["mode"] == b["mode"]
                   for a, b in zip(rb_sub, rows_e, strict=True))
    impacting = [i for i, r in enumerate(rb_sub) if r["impacts_per_period"] > 0][:: 3][: args.fine]
    fine = evaluate_batch(tr, [sub[i] for i in impacting], method="explore", samples_per_period=65536)
    rel_fine = [abs(rb_sub[i]["e1"] - f["e1"]) / f["e1"] for i, f in zip(impacting, fine, strict=True) if f["e1"] > 0]
    exact_sc = [rows_b[cases.index(c)] for c in sc]
    sc_rel = [abs(v - r["e1"]) / r["e1"] for (v, _), r in zip(sc_res, exact_sc, strict=True) if r["e1"] > 0]
    cps = {"batch": len(cases) / t_batch, "explore": len(sub) / t_expl, "scipy_lsoda": len(sc) / t_sc}
    res = {
        "machine": platform.platform(), "python": platform.python_version(), "compiled": batch_mod.COMPILED,
        "n_cases": len(cases), "n_explore": len(sub), "n_scipy": len(sc), "cases_per_s": cps,
        "us_per_case": {k: 1e6 / v for k, v in cps.items()},
        "ratio_batch_over_explore": cps["batch"] / cps["explore"],
        "ratio_batch_over_scipy": cps["batch"] / cps["scipy_lsoda"],
        "e1_batch_vs_explore_1024": {"max_rel": max(rel, default=0.0), "median_rel": float(np.median(rel))},
        "e1_batch_vs_explore_65536": {"n": len(rel_fine), "max_rel": max(rel_fine, default=0.0),
                                      "median_rel": float(np.median(rel_fine)) if rel_fine else 0.0},
        "impacts_and_modes_equal": bool(same_imp),
        "max_rel_e1_lsoda_vs_batch": max(sc_rel, default=0.0),
        "failed": sum(r["status"] != "ok" for r in rows_b),
        "batch_breakdown_s": {"total": t_batch, "compiled_kernel": kernel["s"],
                              "python_setup_and_rows": t_batch - kernel["s"]},
        "contact_entries_per_case": kernel["entries"] / len(cases),
        "kernel_us_per_case": 1e6 * kernel["s"] / len(cases),
    }
    print(f"rattle map benchmark, speed 1 of {tr.name}: {len(cases)} cases (numba: {batch_mod.COMPILED})")
    for k, v in cps.items():
        print(f"  {k:12s} {v:9.1f} cases/s  ({1e6 / v:8.1f} µs per case)")
    print(f"  ratio batch / explore {res['ratio_batch_over_explore']:.1f}x   batch / LSODA "
          f"{res['ratio_batch_over_scipy']:.1f}x")
    print(f"  batch {t_batch:.2f} s: compiled kernel {kernel['s']:.2f} s ({res['kernel_us_per_case']:.1f} µs per case, "
          f"{res['contact_entries_per_case']:.1f} contact entries, i.e. about twice as many switches, per case), "
          f"Python setup, frequency responses and rows {t_batch - kernel['s']:.2f} s")
    print(f"  impacts and modes of batch and explore equal on {len(sub)} cases: {same_imp}")
    print(f"  E1, batch vs explore at 1024 samples/period: max {res['e1_batch_vs_explore_1024']['max_rel']:.2e}, "
          f"median {res['e1_batch_vs_explore_1024']['median_rel']:.2e} (explore's sampling error)")
    fine_r = res["e1_batch_vs_explore_65536"]
    print(f"  E1, batch vs explore at 65536 samples/period on {len(rel_fine)} cases: max "
          f"{fine_r['max_rel']:.2e}, median {fine_r['median_rel']:.2e}")
    print(f"  E1, LSODA (rtol 1e-8, 1024 samples/period) vs batch: max {res['max_rel_e1_lsoda_vs_batch']:.2e}")
    if args.scale:
        res["scale"] = [_scale_run(tr, 0), _scale_run(tr, 2)]
        for r in res["scale"]:
            print(f"  map of {r['n_cases']} cases, {r['workers'] or 'no'} worker processes: {r['wall_s']:.1f} s "
                  f"({r['cases_per_s']:.0f} cases/s, {r['failed']} failed)")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(res, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
