"""Many exact rattle-SDOF solves in one call, entirely in the compiled switch loop.

:func:`solve_exact_batch` takes a batch of :class:`~rattle.models.pair.RattleProblem` (constant
stiffness, a :class:`~rattle.components.drives.HarmonicDrive` with at most one harmonic: the canonical
case of the explorer and the rattle maps) and returns for each the same :class:`~rattle.solution.Solution`
as :func:`rattle.solvers.exact.solve_exact`.  :func:`window_statistics_batch` solves the same problems but
returns, instead of dense output, what a rattle map needs: integrals of the contact acceleration over a
time window in closed form, its peak, and the contact entries.

How.  The per-case constants (the closed-form model of
:func:`rattle.solvers.exact_model.build_exact_model`) are packed into one parameter row per case, and one
driver loop calls ``rattle.solvers._batch_kernel.run_case`` case after case: the exact solver's fast
switch loop (``rattle.solvers._exact_kernel.loop_fast``), and, where a segment has no fast certificate,
the exact solver's general certified march, ported to the same kernel with the same arithmetic.  With
numba the whole batch runs compiled, without returning to Python; the switches are those of
``solve_exact``, bit for bit on the comparison cases of ``tests/test_batch.py``.  Cases outside the
kernel's scope (a start on a boundary, zero backlash, a drive with more than one harmonic) go to
``solve_exact`` in :func:`solve_exact_batch`, and are refused by :func:`window_statistics_batch`.

Without numba, or with ``NUMBA_DISABLE_JIT=1``, the driver and the loop are the same plain Python
functions on numpy arrays (``COMPILED`` is False), with the same results and a higher cost per case.
A failing case is returned as its :class:`~rattle.errors.RattleError` in place of a result: the other
cases of the batch are never lost.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from rattle._validate import check_t_eval
from rattle.components.drives import HarmonicDrive
from rattle.errors import ParameterError, RattleError, SolverError
from rattle.models.pair import RattlePair, RattleProblem
from rattle.perturb import perturb_state, perturbation_size
from rattle.solution import Solution
from rattle.solvers import _batch_kernel as bk
from rattle.solvers import _exact_kernel as kern
from rattle.solvers.exact import MAX_GRAZINGS, kernel_inputs, solve_exact
from rattle.solvers.exact_model import build_exact_model, exact_solution

__all__ = ["COMPILED", "BatchStats", "WindowBatch", "WindowStatistics", "harmonic_rows", "solve_exact_batch",
           "window_statistics", "window_statistics_batch", "window_statistics_rows"]

#: True when the batch driver (and the switch loop it calls) is compiled by numba.
COMPILED = kern.COMPILED



@kern.njit(cache=True)
def _drive_batch(par, st0, seg_cap, ev_cap):  # pragma: no cover - compiled (covered uncompiled in the tests)
    """Run ``rattle.solvers._batch_kernel.run_case`` for every row of ``par``/``st0``.

    Returns ``(status, n_march, seg_off, ev_off, segs, ev)``: the final status of each case (0 done;
    anything else: an error status, the case has no output here), the segments the general march solved
    in it plus its switches decided by the drive, and the offsets of each case's rows in the shared
    segment ``(t, region, c0, c1, c2, c3)`` and event ``(t, side, entered, velocity)`` buffers.
    """
    n = par.shape[0]
    status = np.zeros(n, np.int64)
    n_march = np.zeros(n, np.int64)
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
            s = bk.run_case(par[i], st, segs[s0:], ev[e0:])
            if s != 6:
                break
            # output full: grow the shared buffers and resume (the state counts rows from s0, e0)
            segs, ev = bk.doubled(segs), bk.doubled(ev)
        status[i] = s
        n_march[i] = int(st[bk.N_STATE - 2]) + int(st[bk.N_STATE - 1])
        if s == 0:
            seg_off[i + 1] = s0 + int(st[7])
            ev_off[i + 1] = e0 + int(st[6])
        else:
            seg_off[i + 1] = s0
            ev_off[i + 1] = e0
    return status, n_march, seg_off, ev_off, segs, ev


@dataclass(frozen=True)
class BatchStats:
    """How a batch was solved.

    Attributes
    ----------
    n_cases : int
        Cases in the batch.
    n_kernel : int
        Cases solved entirely in the batch driver.
    n_marched : int
        Of these, cases in which the general march solved at least one segment or the drive decided a
        switch at zero velocity (the steps that needed Python before the kernel did them).
    n_fallback : int
        Cases solved by :func:`~rattle.solvers.exact.solve_exact` (outside the kernel's scope).
    n_failed : int
        Cases returned as an error.
    compiled : bool
        Whether the driver ran compiled.
    wall_loop, wall_total : float
        Time in the driver and in the whole call [s].
    """

    n_cases: int
    n_kernel: int
    n_marched: int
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
    return [*par, mod.gsum, mod.mp], [*st, 0.0, 0.0], mod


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
    status = n_march = np.zeros(0, np.int64)
    if fast_idx:
        wl = time.perf_counter()
        status, n_march, seg_off, ev_off, segs, ev = _drive_batch(np.array(pars), np.array(sts), 64 * len(fast_idx),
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
    ok = status == 0
    n_marched = int(np.count_nonzero(ok & (n_march > 0)))
    stats = BatchStats(n, int(np.count_nonzero(ok)), n_marched, n_fallback, n_failed, COMPILED, w_loop,
                       time.perf_counter() - w0)
    return result, stats


@dataclass(frozen=True)
class WindowStatistics:
    """What one case of :func:`window_statistics_batch` leaves: functionals of its contact force.

    ``g(t) = f_n(t)/m_e`` is the contact force per effective mass [m/s²] (0 in free flight), so the
    relative acceleration is ``q'' = u(t) - g(t)``.

    Attributes
    ----------
    window : tuple of float
        ``(t_a, t_b)`` [s].
    integral : float
        ``∫ g dt`` over the window [m/s].
    integral_square : float
        ``∫ g² dt`` over the window [m²/s³], in closed form segment by segment.
    peak : float
        ``max |g|`` in the window [m/s²] (each contact piece sampled at ``n_peak`` points per period of
        the contact oscillation, at least ``n_peak`` per piece, refined by a parabola through the largest).
    n_drive, n_coast : int
        Contact entries on the drive (+1) and coast (-1) flank with ``t_a <= t <= t_b``.
    entry_times : ndarray
        Every contact entry of the run [s], in time order.
    entry_sides : ndarray of int
        Its flank (+1 drive, -1 coast).
    """

    window: tuple[float, float]
    integral: float
    integral_square: float
    peak: float
    n_drive: int
    n_coast: int
    entry_times: np.ndarray
    entry_sides: np.ndarray


@dataclass(frozen=True)
class WindowBatch:
    """:func:`window_statistics_batch`'s results as arrays (the fields of :class:`WindowStatistics` per case).

    Attributes
    ----------
    errors : list of RattleError or None
        Per case: None (solved) or its error; the arrays of a failed case hold zeros.
    integral, integral_square, peak : ndarray, shape (n,)
        ``∫g dt`` [m/s], ``∫g² dt`` [m²/s³], ``max|g|`` [m/s²] over each case's window.
    n_drive, n_coast : ndarray of int, shape (n,)
        Contact entries in the window on each flank.
    entries : ndarray, shape (m, 2)
        Every contact entry ``(t [s], side ±1)`` of every case, case after case, each in time order.
    offsets : ndarray of int, shape (n + 1,)
        Case ``i`` owns ``entries[offsets[i]:offsets[i + 1]]``.
    """

    errors: list[RattleError | None]
    integral: np.ndarray
    integral_square: np.ndarray
    peak: np.ndarray
    n_drive: np.ndarray
    n_coast: np.ndarray
    entries: np.ndarray
    offsets: np.ndarray

    def case(self, i: int, window: tuple[float, float]) -> WindowStatistics | RattleError:
        """Case ``i`` as a :class:`WindowStatistics` (or its error)."""
        err = self.errors[i]
        if err is not None:
            return err
        e = self.entries[int(self.offsets[i]):int(self.offsets[i + 1])]
        return WindowStatistics((float(window[0]), float(window[1])), float(self.integral[i]),
                                float(self.integral_square[i]), float(self.peak[i]), int(self.n_drive[i]),
                                int(self.n_coast[i]), e[:, 0].copy(), e[:, 1].astype(int))


def harmonic_rows(
    driven_inertia: float,
    base_radius_driving: float,
    base_radius_driven: float,
    stiffness: float,
    half_backlash: ArrayLike,
    damping_ratio: ArrayLike,
    drag_torque: ArrayLike,
    amplitude: ArrayLike,
    frequency: ArrayLike,
    phase: ArrayLike,
    t_end: ArrayLike,
    *,
    offset: ArrayLike = 0.0,
    max_switches: int = 10_000_000,
) -> tuple[np.ndarray, np.ndarray, list[RattleError | None]]:
    """The batch kernel's parameter and start rows of many cases of one gear pair, without per-case objects.

    Case ``i`` is ``RattleProblem(RattlePair(driven_inertia, base_radius_driving, base_radius_driven,
    stiffness, half_backlash[i], damping_ratio=damping_ratio[i], drag_torque=drag_torque[i]),
    HarmonicDrive([amplitude[i]], [frequency[i]], [phase[i]], offset[i]), (0, t_end[i]))`` from a centred
    start at rest; the rows are those :func:`solve_exact_batch` builds for it (the same formulas of
    :func:`~rattle.solvers.exact_model.build_exact_model` in the same order, so the same floating-point
    numbers, checked in ``tests/test_batch.py``), evaluated on arrays.

    Parameters
    ----------
    driven_inertia, base_radius_driving, base_radius_driven, stiffness : float
        The pair's ``I_2`` [kg·m²], ``r_b1``, ``r_b2`` [m] and mesh stiffness [N/m] (validated by the caller,
        e.g. a :class:`~rattle.models.pair.RattlePair`).
    half_backlash, damping_ratio, drag_torque : array_like, shape (n,)
        ``b`` [m] (> 0), ``ζ`` [-] (< 1), ``τ_d`` [N·m] per case (broadcast).
    amplitude, frequency, phase, offset : array_like, shape (n,)
        The driving gear's acceleration ``offset + amplitude sin(frequency t + phase)`` [rad/s², rad/s, rad].
    t_end : array_like, shape (n,)
        End of each case's span [s] (from ``t = 0``).
    max_switches : int
        Safety limit on the contact switches of each case [-].

    Returns
    -------
    par, st : ndarray
        Rows for ``rattle.solvers._batch_kernel`` (one per case; the rows of a failed case are filler).
    errors : list of RattleError or None
        A case the exact solver refuses (overdamped contact, an undamped resonance, zero backlash).
    """
    m = driven_inertia / base_radius_driven**2
    r1, k = float(base_radius_driving), float(stiffness)
    arrs = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (half_backlash, damping_ratio, drag_torque,
                                                                       amplitude, frequency, phase, offset, t_end)))
    b, zeta, tau_d, amp, w, ph, off, t1 = (np.atleast_1d(x).astype(float) for x in arrs)
    n = b.size
    c = 2.0 * zeta * math.sqrt(k * m)
    sigma = c / (2.0 * m)
    wn2 = k / m
    overdamped = sigma * sigma >= wn2
    wd = np.sqrt(np.where(overdamped, 1.0, wn2 - sigma * sigma))
    g = r1 * amp
    harm = g != 0.0
    den_re, den_im = wn2 - w * w, 2.0 * sigma * w
    resonant = harm & (np.hypot(den_re, den_im) <= 1e-12 * wn2)
    # h = 1/den as CPython divides complex numbers (Smith's algorithm), so the same bits as build_exact_model
    re_big = np.abs(den_re) >= np.abs(den_im)
    safe_re = np.where(den_re == 0.0, 1.0, den_re)
    safe_im = np.where(den_im == 0.0, 1.0, den_im)
    ratio = np.where(re_big, den_im / safe_re, den_re / safe_im)
    denom = np.where(re_big, den_re + den_im * ratio, den_re * ratio + den_im)
    denom = np.where(denom == 0.0, 1.0, denom)
    h_re = np.where(re_big, (1.0 + 0.0 * ratio) / denom, (ratio + 0.0) / denom)
    h_im = np.where(re_big, (0.0 - 1.0 * ratio) / denom, (0.0 * ratio - 1.0) / denom)
    ghr, ghi = g * h_re, g * h_im
    mp = np.abs(g) * np.hypot(h_re, h_im) * w * w
    t_fast = 1.0 / np.where(harm, np.maximum(math.sqrt(wn2), w), math.sqrt(wn2))
    a_c = r1 * off + tau_d / (base_radius_driven * m)
    par = np.empty((n, bk.N_PAR))
    cols = (b, sigma, wd, np.full(n, wn2), np.where(harm, g, 0.0), np.where(harm, w, 1.0), np.where(harm, ph, 0.0),
            np.where(harm, ghr, 0.0), np.where(harm, ghi, 0.0), a_c, np.zeros(n), t1, t_fast,
            np.full(n, float(max_switches)), np.full(n, float(MAX_GRAZINGS)), np.where(harm, np.abs(g), 0.0),
            np.where(harm, mp, 0.0))
    for j, col in enumerate(cols):
        par[:, j] = col
    st = np.zeros((n, bk.N_STATE))
    st[:, 2] = -1.0
    if perturbation_size() != 0.0:
        for i in range(n):
            scale = (b[i] if b[i] > 0.0 else 1e-6), 0.0
            q0, v0 = perturb_state((0.0, 0.0), scale)
            st[i, 3], st[i, 4] = q0, v0
            st[i, 1] = 0.0 if abs(q0) < b[i] else (1.0 if q0 > b[i] else -1.0)
    errors: list[RattleError | None] = [None] * n
    for i in np.flatnonzero(overdamped | resonant | ~(b > 0.0) | (np.abs(st[:, 3]) == b)):
        if overdamped[i]:
            errors[i] = ParameterError("pair.damping_ratio", float(zeta[i]),
                                       "< 1 (the exact solver handles underdamped contact only)")
        elif resonant[i]:
            errors[i] = ParameterError("drive.frequencies", float(w[i]),
                                       "not equal to the undamped contact natural frequency")
        else:
            errors[i] = ParameterError("half_backlash", float(b[i]), "> 0 m, the start off the flanks (batch kernel)")
    return par, st, errors


_STATUS_MESSAGES = {
    4: "more than max_switches contact switches",
    5: "switch sequence makes no progress (grazing that cannot be resolved)",
    bk.MARCH_FAILED: "switch search did not converge",
}


def window_statistics_rows(par: np.ndarray, st: np.ndarray, windows: ArrayLike, *, n_peak: int = 32,
                           errors: Sequence[RattleError | None] | None = None) -> WindowBatch:
    """:func:`window_statistics` from the kernel's rows (e.g. :func:`harmonic_rows`); cases with an error
    in ``errors`` are not run."""
    n = par.shape[0]
    win = np.asarray(windows, dtype=float).reshape(n, 2)
    if isinstance(n_peak, bool) or not isinstance(n_peak, int) or n_peak < 2:
        raise ParameterError("n_peak", n_peak, "an int >= 2")
    errs: list[RattleError | None] = [None] * n if errors is None else list(errors)
    bad = ~((par[:, 10] <= win[:, 0]) & (win[:, 0] < win[:, 1]) & (win[:, 1] <= par[:, 11]))
    for i in np.flatnonzero(bad):
        if errs[i] is None:
            errs[i] = ParameterError(f"windows[{i}]", tuple(win[i]), "t0 <= t_a < t_b <= t1 inside the span [s]")
    run = np.array([e is None for e in errs], dtype=bool)
    ix = np.flatnonzero(run)
    mom = np.zeros((n, 3))
    cnt = np.zeros((n, 2), np.int64)
    sizes = np.zeros(n, np.int64)
    entries = np.zeros((0, 2))
    if ix.size:
        status, mk, ck, ent_off, entries = bk.drive_window_batch(np.ascontiguousarray(par[ix]),
                                                                 np.ascontiguousarray(st[ix]),
                                                                 np.ascontiguousarray(win[ix]), n_peak, 256, 128)
        mom[ix], cnt[ix], sizes[ix] = mk, ck, np.diff(ent_off)
        for k in np.flatnonzero(status != 0):
            i = int(ix[k])
            msg = _STATUS_MESSAGES.get(int(status[k]), f"batch kernel status {int(status[k])}")
            errs[i] = SolverError(msg, {"case": i})
    offsets = np.concatenate(([0], np.cumsum(sizes)))
    return WindowBatch(errs, mom[:, 0], mom[:, 1], mom[:, 2], cnt[:, 0], cnt[:, 1], entries, offsets)


def window_statistics(
    problems: Sequence[RattleProblem],
    windows: Sequence[tuple[float, float]],
    *,
    n_peak: int = 32,
    max_switches: int = 10_000_000,
) -> WindowBatch:
    """Solve a batch of rattle-SDOF problems exactly and reduce each over a time window, all compiled.

    The switches are those of :func:`~rattle.solvers.exact.solve_exact`; no dense output is made.  The
    integrals of the contact acceleration ``g = f_n/m_e`` are exact integrals of the closed-form segments
    (sums of exponential integrals), so they carry no sampling error, unlike a mean over samples of the
    dense output.  :func:`window_statistics_batch` gives the same per case as objects.

    Parameters
    ----------
    problems : sequence of RattleProblem
        Constant stiffness, half backlash > 0, a :class:`~rattle.components.drives.HarmonicDrive` with
        at most one harmonic, an initial state off the flanks.
    windows : sequence of (float, float)
        ``(t_a, t_b)`` per problem [s], inside its ``t_span``.
    n_peak : int
        Points per contact-oscillation period ``2π/ω_d`` of the peak search (>= 2).
    max_switches : int
        Safety limit on the contact switches of each case [-].

    Returns
    -------
    WindowBatch
        A case that fails (bad input, out of scope, a solver failure) has its error in ``errors``; the
        others are unaffected.
    """
    probs = list(problems)
    n = len(probs)
    wins = list(windows)
    if len(wins) != n:
        raise ParameterError("windows", f"{len(wins)} entries", f"one per problem ({n})")
    if isinstance(max_switches, bool) or not isinstance(max_switches, int) or max_switches < 1:
        raise ParameterError("max_switches", max_switches, "an int >= 1")
    errors: list[RattleError | None] = [None] * n
    par = np.zeros((n, bk.N_PAR))
    st = np.zeros((n, bk.N_STATE))
    win = np.zeros((n, 2))
    for i, (p, w) in enumerate(zip(probs, wins, strict=True)):
        try:
            if not isinstance(p, RattleProblem):
                raise ParameterError(f"problems[{i}]", type(p).__name__, "a RattleProblem")
            try:
                win[i] = [float(x) for x in w]
            except (TypeError, ValueError):
                raise ParameterError(f"windows[{i}]", w, "(t_a, t_b) [s]") from None
            row = _fast_row(p, max_switches)
            if row is None:
                raise ParameterError(f"problems[{i}]", "out of the batch kernel's scope",
                                     "a RattlePair of constant stiffness, half backlash > 0, a HarmonicDrive "
                                     "with at most one harmonic and a start off the flanks")
        except RattleError as exc:
            errors[i] = exc
            continue
        par[i], st[i] = row[0], row[1]
    return window_statistics_rows(par, st, win, n_peak=n_peak, errors=errors)


def window_statistics_batch(
    problems: Sequence[RattleProblem],
    windows: Sequence[tuple[float, float]],
    *,
    n_peak: int = 32,
    max_switches: int = 10_000_000,
) -> list[WindowStatistics | RattleError]:
    """:func:`window_statistics` case by case: a :class:`WindowStatistics` or the case's error.

    Examples
    --------
    >>> from rattle.models.pair import thesis_drive, thesis_pair
    >>> p = RattleProblem(thesis_pair(), thesis_drive(), (0.0, 0.5))
    >>> (w,) = window_statistics_batch([p], [(0.25, 0.5)])
    >>> w.n_drive + w.n_coast == sum(1 for e in solve_exact(p).events if e.entered and 0.25 <= e.t <= 0.5)
    True
    """
    res = window_statistics(problems, windows, n_peak=n_peak, max_switches=max_switches)
    return [res.case(i, w) for i, w in enumerate(windows)]
