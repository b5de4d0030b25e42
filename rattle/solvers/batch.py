"""Many exact rattle-SDOF solves in one call: the exact solver's switch loop run over a whole batch.

:func:`solve_exact_batch` takes a batch of :class:`~rattle.models.pair.RattleProblem` (constant
stiffness, a :class:`~rattle.components.drives.HarmonicDrive` with at most one harmonic: the canonical
case of the explorer and the rattle maps) and returns for each the same :class:`~rattle.solution.Solution`
as :func:`rattle.solvers.exact.solve_exact`.

How.  The per-case constants (the closed-form model of
:func:`rattle.solvers.exact_model.build_exact_model`) are packed into one parameter row per case, and one
driver loop (``_drive_batch``) calls the exact solver's own fast switch loop,
``rattle.solvers._exact_kernel.loop_fast``, case after case, into shared segment and event buffers; with
numba the driver is compiled with the loop, so the whole batch runs without returning to Python.  There
is no second switch loop here: the switches are those of ``solve_exact``'s fast path, bit for bit.
Whenever the fast loop needs Python for a case (a segment without a fast certificate goes to the general
march, a switch with zero velocity needs the drive, too many switches, no progress) the driver stops that
case and it is solved by :func:`~rattle.solvers.exact.solve_exact` itself, which resumes from the
same loop; so a batch changes the cost, never the answer.  Cases outside the fast loop's scope (a start on
a boundary, zero backlash, a drive with more than one harmonic) go to ``solve_exact`` directly.  The
dense output at each case's ``t_eval`` is :func:`rattle.solvers.exact_model.exact_solution`, the one
``solve_exact`` uses.

Without numba, or with ``NUMBA_DISABLE_JIT=1``, the driver and the loop are the same plain Python
functions on numpy arrays (``COMPILED`` is False), with the same results and a higher cost per case.
A failing case is returned as its :class:`~rattle.errors.RattleError` in place of a Solution: the other
cases of the batch are never lost.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from rattle._validate import check_t_eval
from rattle.components.drives import HarmonicDrive
from rattle.errors import ParameterError, RattleError
from rattle.models.pair import RattlePair, RattleProblem
from rattle.perturb import perturb_state
from rattle.solution import Solution
from rattle.solvers import _exact_kernel as kern
from rattle.solvers.exact import kernel_inputs, solve_exact
from rattle.solvers.exact_model import build_exact_model, exact_solution

__all__ = ["COMPILED", "BatchStats", "solve_exact_batch"]

#: True when the batch driver (and the switch loop it calls) is compiled by numba.
COMPILED = kern.COMPILED

_N_PAR = 14


@kern.njit(cache=True)
def _drive_batch(par, st0, seg_cap, ev_cap):  # pragma: no cover - compiled (covered uncompiled in the tests)
    """Run :func:`rattle.solvers._exact_kernel.loop_fast` for every row of ``par``/``st0``.

    Returns ``(status, seg_off, ev_off, segs, ev)``: the loop's final status of each case (0 done;
    anything else: the case needs Python and has no output here), the offsets of each case's rows in
    the shared segment ``(t, region, c0, c1, c2, c3)`` and event ``(t, side, entered, velocity)`` buffers.
    """
    n = par.shape[0]
    status = np.zeros(n, np.int64)
    seg_off = np.zeros(n + 1, np.int64)
    ev_off = np.zeros(n + 1, np.int64)
    segs = np.empty((max(seg_cap, 64), 6))
    ev = np.empty((max(ev_cap, 128), 4))
    st = np.empty(st0.shape[1])
    for i in range(n):
        for j in range(st0.shape[1]):
            st[j] = st0[i, j]
        s0, e0 = seg_off[i], ev_off[i]
        while True:
            s = kern.loop_fast(par[i], st, segs[s0:], ev[e0:])
            if s != 6:
                break
            # output full: grow the shared buffers and resume (the state counts rows from s0, e0)
            new_s = np.empty((2 * segs.shape[0], 6))
            new_s[: segs.shape[0]] = segs
            segs = new_s
            new_e = np.empty((2 * ev.shape[0], 4))
            new_e[: ev.shape[0]] = ev
            ev = new_e
        status[i] = s
        if s == 0:
            seg_off[i + 1] = s0 + int(st[7])
            ev_off[i + 1] = e0 + int(st[6])
        else:
            seg_off[i + 1] = s0
            ev_off[i + 1] = e0
    return status, seg_off, ev_off, segs, ev


@dataclass(frozen=True)
class BatchStats:
    """How a batch was solved.

    Attributes
    ----------
    n_cases : int
        Cases in the batch.
    n_kernel : int
        Cases solved entirely in the batch driver.
    n_fallback : int
        Cases solved by :func:`~rattle.solvers.exact.solve_exact` (the fast loop needed Python, or the
        case is outside its scope).
    n_failed : int
        Cases returned as an error.
    compiled : bool
        Whether the driver ran compiled.
    wall_loop, wall_total : float
        Time in the driver and in the whole call [s].
    """

    n_cases: int
    n_kernel: int
    n_fallback: int
    n_failed: int
    compiled: bool
    wall_loop: float
    wall_total: float


def _fast_row(problem: RattleProblem, max_switches: int) -> tuple[list[float], list[float], object] | None:
    """Parameter and start-state rows of the fast loop for one problem, or None if it is out of scope."""
    pair, drive = problem.pair, problem.drive
    if not isinstance(pair, RattlePair) or pair.time_varying or not isinstance(drive, HarmonicDrive):
        return None
    mod = build_exact_model(pair, drive)
    if len(mod.harm) > 1 or mod.b <= 0.0:
        return None
    q0, v0 = (float(x) for x in perturb_state(problem.y0, pair.state_scale))
    b = mod.b
    if abs(q0) == b:  # a start on a boundary: the region needs the drive (solve_exact decides)
        return None
    region = 0 if abs(q0) < b else (1 if q0 > b else -1)
    t0, t1 = problem.t_span
    a_c = pair.base_radius_driving * drive.offset + pair.drag_acceleration
    par, st = kernel_inputs(kern, mod, t0, t1, region, None, q0, v0, a_c, max_switches)
    return par, st, mod


def solve_exact_batch(
    problems: Sequence[RattleProblem],
    t_evals: Sequence[ArrayLike | None] | None = None,
    *,
    max_switches: int = 10_000_000,
    with_stats: bool = False,
) -> list[Solution | RattleError] | tuple[list[Solution | RattleError], BatchStats]:
    """Solve a batch of rattle-SDOF problems exactly (``solve_exact`` for each, at a lower cost).

    Parameters
    ----------
    problems : sequence of RattleProblem
        The problems (any drive :func:`~rattle.solvers.exact.solve_exact` accepts; the harmonic drives
        with at most one harmonic run in the batch driver).
    t_evals : sequence of array_like or None, optional
        Output times of each problem [s] (as ``t_eval`` of ``solve_exact``); default the switch grids.
    max_switches : int
        Safety limit on the contact switches of each case [-].
    with_stats : bool
        Also return a :class:`BatchStats`.

    Returns
    -------
    list of Solution or RattleError
        One per problem, in order: the Solution ``solve_exact`` returns (same switches, same dense
        output), or the error it raises for that case.

    Examples
    --------
    >>> from rattle.models.pair import thesis_drive, thesis_pair
    >>> probs = [RattleProblem(thesis_pair(), thesis_drive(), (0.0, t1)) for t1 in (0.05, 0.1)]
    >>> sols = solve_exact_batch(probs)
    >>> [s.n_switches == solve_exact(p).n_switches for s, p in zip(sols, probs)]
    [True, True]
    """
    w0 = time.perf_counter()
    probs = list(problems)
    n = len(probs)
    tes = [None] * n if t_evals is None else list(t_evals)
    if len(tes) != n:
        raise ParameterError("t_evals", f"{len(tes)} entries", f"one per problem ({n})")
    if isinstance(max_switches, bool) or not isinstance(max_switches, int) or max_switches < 1:
        raise ParameterError("max_switches", max_switches, "an int >= 1")
    out: list[Solution | RattleError | None] = [None] * n
    fast_idx, pars, sts, mods = [], [], [], []
    for i, p in enumerate(probs):
        try:
            if not isinstance(p, RattleProblem):
                raise ParameterError(f"problems[{i}]", type(p).__name__, "a RattleProblem")
            tes[i] = check_t_eval(tes[i], *p.t_span)
            row = _fast_row(p, max_switches)
        except RattleError as exc:
            out[i] = exc
            continue
        if row is not None:
            fast_idx.append(i)
            pars.append(row[0])
            sts.append(row[1])
            mods.append(row[2])
    w_loop = 0.0
    status = np.zeros(0, np.int64)
    if fast_idx:
        wl = time.perf_counter()
        status, seg_off, ev_off, segs, ev = _drive_batch(np.array(pars), np.array(sts), 64 * len(fast_idx),
                                                         128 * len(fast_idx))
        w_loop = time.perf_counter() - wl
        for k, i in enumerate(fast_idx):
            if status[k] != 0:
                continue
            p = probs[i]
            a, b_ = int(seg_off[k]), int(seg_off[k + 1])
            arr = segs[a:b_]
            evk = ev[int(ev_off[k]):int(ev_off[k + 1])]
            ev_raw = list(zip(evk[:, 0].tolist(), evk[:, 1].astype(int).tolist(), (evk[:, 2] != 0.0).tolist(),
                              evk[:, 3].tolist(), strict=True))
            try:
                out[i] = exact_solution(p.pair, p.drive, mods[k], arr[:, 0], arr[:, 1].astype(int), arr[:, 2:],
                                        ev_raw, p.t_span[1], tes[i], time.perf_counter())
            except RattleError as exc:
                out[i] = exc
    n_fallback = 0
    for i, p in enumerate(probs):
        if out[i] is None:
            n_fallback += 1
            try:
                out[i] = solve_exact(p, t_eval=tes[i], max_switches=max_switches)
            except RattleError as exc:
                out[i] = exc
    result: list[Solution | RattleError] = [o for o in out if o is not None]
    if not with_stats:
        return result
    n_failed = sum(1 for o in result if isinstance(o, RattleError))
    stats = BatchStats(n, int(np.count_nonzero(status == 0)), n_fallback, n_failed, COMPILED, w_loop,
                       time.perf_counter() - w0)
    return result, stats
