"""Full coupled model against the decoupled model: wall time for 1 s of speed 1, measured in the same run.

Zhao (2002), §2.5.2, says the decoupled model turns hours of computing into minutes.  This script
times, best of N, ``rattle.simulate_full`` and ``rattle.simulate_decoupled`` (baseline with the
unladen gears lumped, then one rattle SDOF per unladen pair) over the same 1 s from the static
operating point, for rigid and flexible (3-mode) shafts and for the 4-DOF model of Fig 2.11, and
prints the ratio full / decoupled with the contact-switch counts.  The full model runs on the shared
event-restart integrator (:mod:`rattle.solvers.piecewise`); its restarts, right-hand-side calls and
recovered excursions (switches hidden inside one step) are printed too.

Usage::

    .venv/bin/python benchmarks/bench_models.py [--quick] [--repeat N]
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:  # this checkout's rattle, not an installed one
    sys.path.insert(0, str(REPO))

from rattle import load_transmission, simulate_decoupled, simulate_four_dof, simulate_full  # noqa: E402

RESULTS = Path(__file__).resolve().parent / "results"


def best_of(fn, repeat: int):
    """(best wall time [s], last result) over ``repeat`` calls."""
    best, out = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="0.2 s instead of 1 s, one repeat")
    parser.add_argument("--repeat", type=int, default=2)
    args = parser.parse_args(argv)
    horizon = 0.2 if args.quick else 1.0
    repeat = 1 if args.quick else args.repeat
    tr = load_transmission()
    span = (0.0, horizon)
    cases = {
        "rigid, all unladen pairs": (
            lambda: simulate_full(tr, 1, t_span=span, shafts="rigid"),
            lambda: simulate_decoupled(tr, 1, t_span=span, shafts="rigid"),
        ),
        "flexible (3 modes), all unladen pairs": (
            lambda: simulate_full(tr, 1, t_span=span, shafts="flexible", n_modes=3),
            lambda: simulate_decoupled(tr, 1, t_span=span, shafts="flexible", n_modes=3),
        ),
        "4-DOF model of Fig 2.11": (
            lambda: simulate_four_dof(tr, "full", t_span=span),
            lambda: simulate_four_dof(tr, "decoupled", t_span=span),
        ),
    }
    rows = []
    print(f"speed 1, {horizon:g} s simulated, best of {repeat}")
    print(f"{'model':40s} {'full [s]':>9s} {'decoupled [s]':>14s} {'full/dec':>9s} {'switches f/d':>13s}")
    for name, (full_fn, dec_fn) in cases.items():
        t_full, sol_full = best_of(full_fn, repeat)
        t_dec, sol_dec = best_of(dec_fn, repeat)
        st = sol_full.stats
        row = {"model": name, "horizon_s": horizon, "full_s": t_full, "decoupled_s": t_dec,
               "ratio_full_over_decoupled": t_full / t_dec,
               "switches_full": sol_full.n_switches, "switches_decoupled": sol_dec.n_switches,
               "full_segments": st.get("n_segments"), "full_nfev": st.get("nfev"),
               "full_recovered": st.get("n_recovered")}
        rows.append(row)
        print(f"{name:40s} {t_full:9.2f} {t_dec:14.2f} {t_full / t_dec:9.2f} "
              f"{sol_full.n_switches:>6d}/{sol_dec.n_switches:<6d}  (full: {st.get('n_segments')} segments, "
              f"{st.get('nfev')} nfev, {st.get('n_recovered')} recovered)")
    verdict = all(r["ratio_full_over_decoupled"] > 10 for r in rows)
    print("thesis claim 'hours to minutes' (ratio >> 10):", "REPRODUCED" if verdict else "NOT REPRODUCED",
          "- see the decoupling chapter for why")
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "bench_models.json").write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
