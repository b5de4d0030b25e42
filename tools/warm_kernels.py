"""Compile the package's numba kernels once, into numba's on-disk cache (part of ``make env``).

Every compiled kernel (``rattle.solvers._exact_kernel``, ``rattle.solvers._batch_kernel``, the batch
driver of ``rattle.solvers.batch`` and ``rattle.analysis._modes_kernel``) is declared ``cache=True``: the
first process that calls it compiles it (several seconds per entry point) and writes the machine code next
to the source, where every later process loads it.  Without this step that first process is whichever test
or notebook comes first, and in a fresh clone several of them compile the same kernels at the same time.
This script calls each entry point on a small case, with the argument types the package uses, and prints
the time it took.  Without numba (or with ``NUMBA_DISABLE_JIT=1``) it does nothing.

    python tools/warm_kernels.py
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))


def warm() -> None:
    """Call every compiled entry point once (compiling it, or loading it from the cache)."""
    import numpy as np

    from rattle.analysis import maps
    from rattle.analysis.modes import classify_impacts_batch
    from rattle.models.pair import RattleProblem, thesis_drive, thesis_pair
    from rattle.solvers import batch
    from rattle.solvers.exact import solve_exact
    from rattle.transmission.load import load_transmission

    problem = RattleProblem(thesis_pair(), thesis_drive(), (0.0, 0.2))
    solve_exact(problem)  # the fast loop (events only)
    solve_exact(problem, t_eval=np.linspace(0.0, 0.2, 101))  # and with dense output
    batch.solve_exact_batch([problem, problem])
    batch.window_statistics_batch([problem], [(0.1, 0.2)])
    tr = load_transmission()
    grid = maps.MapGrid(speeds=(1,), engine_speed_rpm=(800.0, 2000.0), torque_amplitude=(20.0,), drag_torque=(0.0,))
    maps.rattle_map(tr, grid, settle_periods=1, n_periods=1)
    classify_impacts_batch(np.array([[0.01, 1.0], [0.02, -1.0]]), np.array([0, 2]), periods=np.array([0.01]),
                           t_spans=np.array([[0.0, 0.03]]))


def main() -> int:
    if os.environ.get("NUMBA_DISABLE_JIT", "0") not in ("", "0"):
        print("[warm_kernels] NUMBA_DISABLE_JIT is set: nothing to compile")
        return 0
    t0 = time.perf_counter()
    warm()
    print(f"[warm_kernels] compiled kernels ready in {time.perf_counter() - t0:.1f} s (numba's cache, next to "
          "the sources)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
