"""Benchmark: redraw time of the decoupling explorer (speed 1, pair 2) over random slider settings.

Each redraw is the fast path of :mod:`rattle.analysis.explorer`, the decoupled pipeline's harmonic route
(:mod:`rattle.simulation.decoupled`): the steady frequency response of the rigid speed-1 baseline at its
cruise operating point (driving-gear and flywheel accelerations as pure sines), the exact piecewise
solution of the pair-2 rattle SDOF for 2 + 6 excitation periods, E1 and the impact statistics over
the last 6 periods, and the redraw of one reused three-panel Agg figure to PNG (blitted: cached frames,
redrawn curves; see :class:`rattle.viz.explorer.ExplorerView`).  ``compute`` times
:func:`rattle.analysis.explorer.explore` alone, ``total`` adds the redraw.

The settings are drawn uniformly over the slider ranges (:data:`rattle.analysis.explorer.SLIDERS`: drag
torque, backlash, torque amplitude, excitation frequency, contact damping ratio) with a fixed seed.
Target: every redraw <= 200 ms on the 2-core machine (shared, so the maximum is noisy).

Run ``.venv/bin/python benchmarks/bench_explorer.py [--n 50] [--seed 0]``; results go to
``benchmarks/results/bench_explorer.json``.
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

from rattle.analysis.explorer import build_explorer, random_settings  # noqa: E402
from rattle.viz.explorer import ExplorerView, time_redraws  # noqa: E402

TARGET_MS = 200.0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=50, help="number of random slider settings")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=REPO / "benchmarks" / "results" / "bench_explorer.json")
    args = ap.parse_args()
    model = build_explorer()
    times = time_redraws(model, random_settings(args.n, args.seed), ExplorerView())
    res = {"machine": platform.platform(), "python": platform.python_version(), "n": args.n, "seed": args.seed,
           "target_ms": TARGET_MS}
    print(f"explorer redraws, {args.n} random settings (seed {args.seed}):")
    for key in ("compute", "total"):
        ms = 1e3 * times[key]
        res[key] = {"median_ms": float(np.median(ms)), "max_ms": float(ms.max()), "p90_ms": float(np.quantile(ms, 0.9))}
        ok = ms.max() <= TARGET_MS
        res[key]["max_within_target"] = bool(ok)
        print(f"  {key:8s} median {np.median(ms):7.1f} ms   p90 {np.quantile(ms, 0.9):7.1f} ms   max {ms.max():7.1f} ms"
              f"   max <= {TARGET_MS:.0f} ms: {'yes' if ok else 'NO'}")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(res, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
