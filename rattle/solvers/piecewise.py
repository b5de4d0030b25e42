"""One event-restart integrator for piecewise-smooth systems with backlash gaps (SDOF and full model).

The system has ``n`` gaps ``q_j(y)`` [m] with half backlashes ``b_j`` [m]; each gap is in a region
``r_j`` (+1 drive side ``q_j > b_j``, 0 free ``|q_j| <= b_j``, -1 coast side ``q_j < -b_j``), and the
right-hand side is smooth inside every *regime* ``(r_1, ..., r_n)``.  Protocol (:class:`GapSystem`):
``b`` (array of ``b_j``), ``fun(regime)`` and ``jac(regime)`` (the smooth right-hand side of the regime
and its Jacobian or None), ``gaps(y) -> (q, q')`` (arrays of length ``n``), and optionally
``restart(y, j, side, new) -> y`` (the state to restart from after gap ``j`` switched on flank
``side`` to region ``new``; default: unchanged).  :class:`rattle.models.full.FullDynamics` and the
rattle SDOF of :mod:`rattle.solvers.ode` implement it.

Method.  Every regime is integrated by a SciPy ``OdeSolver`` (``LSODA``, ``Radau``, ``BDF``, ``DOP853``,
``RK45``) stepped here, with its own smooth right-hand side, so that no step crosses a discontinuity.
After every step:

1. *Switches.*  The signed distance ``h = σ q_j + β`` (> 0 inside) to each boundary of each tracked
   gap is checked for a sign change between the step ends (SciPy's rule for a terminal event of
   direction -1: ``h_old >= 0 >= h_new``); the crossing is located by Brent's method on the step's
   dense output to 4 ε (as ``solve_ivp`` does) and the earliest one ends the segment.  On the
   boundary the state restarted from, ``h`` is replaced by ``(h - h_s)/(t - t_s)`` (its slope
   ``σ q_j'`` at ``t_s``): it starts with the sign of the entry velocity, so neither a round-off
   start just outside (``h_s ≈ ±1e-15`` m when the gap is a difference of metre-sized ``r θ``) nor a
   lift-off inside the first step can be missed or found at ``t_s``.
2. *Missed excursions.*  Two crossings inside one step (a brief touch and back) leave no sign change.
   A non-terminal event on ``q_j' = 0`` locates every extremum of each gap; an excursion must hold an
   extremum *beyond* the boundary, and if one is found the first crossing before it is located on the
   dense output (``stats["n_recovered"]``).  This relies on at most one extremum per step, which the
   callers' step caps (``max_step``, per regime) provide.
3. *Robust location.*  If the dense output does not bracket a crossing that the step ends show
   (the interpolant at the step start misses the boundary by round-off), the crossing is placed at the
   step end with the smaller ``|h|`` instead of letting Brent's ``ValueError`` escape; a non-finite
   value raises :class:`rattle.errors.SolverError` with the time, regime and gaps.

At a switch of gap ``j`` on flank ``s``: from free it enters contact on ``s`` (an impact); from contact
it goes free (``b_j > 0``) or, with ``b_j = 0``, straight to contact on ``-s`` (two events at one
instant).  Drive breakpoints (kinks of a piecewise-linear drive) end a segment too.  A run of near-zero
segments (chattering that event location cannot resolve) or too many switches raises ``SolverError``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
from numpy.typing import ArrayLike
from scipy.integrate import BDF, DOP853, LSODA, RK45, Radau
from scipy.optimize import brentq

from rattle.conventions import COAST, DRIVE, FREE
from rattle.errors import RattleError, SolverError
from rattle.solution import ContactEvent

#: SciPy ``OdeSolver`` classes by method name.
SCIPY_SOLVERS = {"LSODA": LSODA, "Radau": Radau, "BDF": BDF, "DOP853": DOP853, "RK45": RK45}


#: Methods that take an analytic Jacobian.
IMPLICIT = ("LSODA", "Radau", "BDF")


_EPS = float(np.finfo(float).eps)


_NUMERICAL = (ArithmeticError, ValueError, RuntimeError, np.linalg.LinAlgError)


class GapSystem(Protocol):
    """A piecewise-smooth first-order system with backlash gaps (see the module notes)."""

    b: np.ndarray

    def fun(self, regime: tuple[int, ...]) -> Callable[[float, np.ndarray], Any]: ...

    def jac(self, regime: tuple[int, ...]) -> Any: ...

    def gaps(self, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]: ...


@dataclass
class PiecewiseResult:
    """Output of :func:`integrate_piecewise`.

    Attributes
    ----------
    t : ndarray, shape (n_t,)
        Output times [s].
    y : ndarray, shape (n_t, n_state)
        States.
    regime : ndarray of int, shape (n_t, n_gaps)
        Region of every gap at each sample (at a switch instant: the region before it).
    events : list of ContactEvent
        Every switch in time order, ``pair`` from ``labels``.
    event_gaps : list of int
        Gap index of each event.
    stats : dict
        ``nfev``, ``njev``, ``nlu``, ``n_steps``, ``n_segments``, ``n_restarts``, ``n_recovered``,
        ``n_switches``.
    """

    t: np.ndarray
    y: np.ndarray
    regime: np.ndarray
    events: list[ContactEvent]
    event_gaps: list[int]
    stats: dict[str, Any] = field(default_factory=dict)


def boundaries(regime: Sequence[int], b: Sequence[float],
               tracked: Sequence[int]) -> list[tuple[int, float, float, int]]:
    """Boundaries ``(gap, σ, β, side)`` of a regime: inside where ``σ q_gap + β > 0``, on flank ``side``."""
    out = []
    for j in tracked:
        r = regime[j]
        if r == FREE:
            out.append((j, -1.0, b[j], DRIVE))  # q = +b
            out.append((j, 1.0, b[j], COAST))  # q = -b
        else:
            out.append((j, float(r), -b[j], r))
    return out


def _event_functions(bnds: list[tuple[int, float, float, int]], k_start: int, t_seg: float,
                     h_s: float) -> Callable[[int, float, Any, Any], float]:
    """``g(k, t, q, q')``: the event function of boundary ``k`` (divided on the restart boundary ``k_start``)."""

    def g_of(k: int, tt: float, qq: Any, dd: Any) -> float:
        j, sig, beta, _ = bnds[k]
        h = sig * qq[j] + beta
        if k == k_start:
            dt = tt - t_seg
            return (h - h_s) / dt if dt > 0.0 else sig * dd[j]
        return h

    return g_of


def locate_root(f: Callable[[float], float], a: float, b: float, where: dict[str, Any] | None = None) -> float:
    """Root of ``f`` on ``[a, b]`` by Brent's method (xtol = rtol = 4 ε, as ``solve_ivp``), never a raw error.

    When ``f(a)`` and ``f(b)`` have the same sign (a crossing the step ends show but the dense output
    misses by round-off), the end with the smaller ``|f|`` is returned.

    Raises
    ------
    SolverError
        ``f`` is not finite at an end, or Brent's method did not converge (``where`` is added to the
        diagnostics).
    """
    try:
        root = float(brentq(f, a, b, xtol=4 * _EPS, rtol=4 * _EPS))
    except RattleError:
        raise
    except _NUMERICAL as exc:
        try:
            fa, fb = float(f(a)), float(f(b))
        except _NUMERICAL:
            fa = fb = math.nan
        diag = {"t": a, "t_end": b, "f": (fa, fb), **(where or {})}
        if not (math.isfinite(fa) and math.isfinite(fb)):
            raise SolverError("event location: non-finite event function on the step", diag) from exc
        if fa * fb > 0.0:  # not bracketed on the dense output: the crossing is at an end (round-off)
            return a if abs(fa) <= abs(fb) else b
        raise SolverError(f"event location failed: {type(exc).__name__}: {exc}", diag) from exc
    if not a <= root <= b:  # NaN on the dense output inside the step
        raise SolverError("event location: no finite root on the step", {"t": a, "t_end": b, **(where or {})})
    return root


def integrate_piecewise(
    system: GapSystem,
    t_span: tuple[float, float],
    y0: ArrayLike,
    regime0: Sequence[int],
    *,
    method: str = "LSODA",
    rtol: float = 1e-8,
    atol: Any = 1e-10,
    t_eval: np.ndarray | None = None,
    max_step: float | Callable[[tuple[int, ...]], float] = math.inf,
    breakpoints: ArrayLike = (),
    start: tuple[int, int] | None = None,
    tracked: Sequence[bool] | None = None,
    labels: Sequence[Any] | None = None,
    max_switches: int = 1_000_000,
    max_zero_segments: int = 20,
) -> PiecewiseResult:
    """Integrate a gap system regime by regime, restarting at every contact switch (see the module notes).

    Parameters
    ----------
    system : GapSystem
        The model.
    t_span : (float, float)
        Start and end time [s], ``t1 > t0`` (checked by the caller).
    y0 : array_like
        Initial state.
    regime0 : sequence of int
        Initial region of every gap.
    method : str, optional
        One of :data:`SCIPY_SOLVERS`.
    rtol, atol : optional
        Tolerances passed to the SciPy solver.
    t_eval : ndarray, optional
        Sorted output times inside ``t_span`` [s]; default: every step end and every switch.
    max_step : float or callable, optional
        Step cap [s], or ``regime -> cap``.
    breakpoints : array_like, optional
        Times [s] at which the right-hand side is not smooth: segments end there too.
    start : (int, int), optional
        ``(gap, side)`` when ``y0`` lies on the flank ``side`` of that gap (the restart rule of item 1
        of the module notes applies from ``t0``).
    tracked : sequence of bool, optional
        Gaps whose switches are located (default all; the full model leaves out ``b = 0``, whose
        law is linear).
    labels : sequence, optional
        ``ContactEvent.pair`` of each gap (default None).
    max_switches : int, optional
        Cap on the number of switches [-].
    max_zero_segments : int, optional
        Consecutive segments shorter than ``8 ε·max(1, |t|)`` tolerated [-].

    Returns
    -------
    PiecewiseResult

    Raises
    ------
    SolverError
        The SciPy solver failed or produced non-finite values, an event could not be located, the
        switches chatter, or there are more than ``max_switches``.
    """
    t0, t1 = float(t_span[0]), float(t_span[1])
    cls = SCIPY_SOLVERS[method]
    b = np.asarray(system.b, dtype=float).reshape(-1)
    bl = b.tolist()
    n_gaps = b.size
    track = [bool(x) for x in (np.ones(n_gaps, bool) if tracked is None else tracked)]
    tracked_idx = [j for j in range(n_gaps) if track[j]]
    labs = [None] * n_gaps if labels is None else list(labels)
    restart = getattr(system, "restart", None)
    cap_of = max_step if callable(max_step) else (lambda reg, c=float(max_step): c)
    brk = np.sort(np.asarray(breakpoints, dtype=float).reshape(-1))
    brk = brk[(brk > t0) & (brk < t1)]
    gaps = system.gaps
    te = t_eval
    ie = 0  # next t_eval index to output

    t, y = t0, np.asarray(y0, dtype=float)
    reg = [int(r) for r in regime0]
    out_t: list[np.ndarray] = []
    out_y: list[np.ndarray] = []
    out_r: list[np.ndarray] = []
    events: list[ContactEvent] = []
    ev_gaps: list[int] = []
    stats = {"nfev": 0, "njev": 0, "nlu": 0, "n_steps": 0, "n_segments": 0, "n_recovered": 0}
    stuck = 0
    first = True

    def where(tt: float, yy: np.ndarray) -> dict[str, Any]:
        try:
            qq, dd = gaps(yy)
            gq, gd = np.asarray(qq, dtype=float).tolist(), np.asarray(dd, dtype=float).tolist()
        except _NUMERICAL:
            gq = gd = None
        return {"t": tt, "regime": tuple(reg), "gaps": gq, "gap_rates": gd, "method": method,
                "n_switches": len(events), "stats": dict(stats)}

    while True:
        nb = brk[brk > t]
        t_bound = float(nb[0]) if nb.size else t1
        rt = tuple(reg)
        bnds = boundaries(rt, bl, tracked_idx)
        k_start = -1
        if start is not None:
            for k, (j, _sig, _beta, side) in enumerate(bnds):
                if j == start[0] and side == start[1]:
                    k_start = k
        t_seg = t
        q, dq = gaps(y)
        h_s = 0.0
        if k_start >= 0:
            j, sig, beta, _ = bnds[k_start]
            h_s = sig * float(q[j]) + beta

        g_of = _event_functions(bnds, k_start, t_seg, h_s)
        g_old = [g_of(k, t, q, dq) for k in range(len(bnds))]
        x_old = [dq[j] for j in tracked_idx]
        cap = float(cap_of(rt))
        opts: dict[str, Any] = {"rtol": rtol, "atol": atol}
        if math.isfinite(cap):
            opts["max_step"] = cap
        if method in IMPLICIT:
            jac = system.jac(rt)
            if jac is not None:
                opts["jac"] = jac
        try:
            solver = cls(system.fun(rt), t, y, t_bound, **opts)
        except RattleError:
            raise
        except _NUMERICAL as exc:
            raise SolverError(f"{method} could not start: {type(exc).__name__}: {exc}", where(t, y)) from exc

        seg_t: list[float] = [t]
        seg_y: list[np.ndarray] = [y]
        ev_t: list[np.ndarray] = []
        ev_y: list[np.ndarray] = []
        hit = -1
        n_int = 0
        while True:
            try:
                solver.step()
            except RattleError:
                raise
            except _NUMERICAL as exc:
                raise SolverError(f"{method} raised {type(exc).__name__}: {exc}", where(solver.t, y)) from exc
            if solver.status == "failed":
                raise SolverError(f"{method} failed after t = {solver.t:.9g} s: step size too small",
                                  where(solver.t, y))
            t_old, t_new, y_new = solver.t_old, solver.t, solver.y
            if not np.all(np.isfinite(y_new)):
                raise SolverError(f"{method} produced non-finite values after t = {t_old:.9g} s", where(t_old, y))
            n_int += 1
            q, dq = gaps(y_new)
            dense = None
            t_end = math.inf
            for k in range(len(bnds)):
                g_new = g_of(k, t_new, q, dq)
                if g_old[k] >= 0.0 and g_new <= 0.0:
                    if dense is None:
                        dense = solver.dense_output()

                    def fk(s: float, k: int = k, dense: Any = dense, g_of: Any = g_of) -> float:
                        qq, dd = gaps(dense(s))
                        return g_of(k, s, qq, dd)

                    root = locate_root(fk, t_old, t_new, {"regime": rt, "gap": bnds[k][0], "side": bnds[k][3],
                                                          "gaps_at_step_end": np.asarray(q).tolist()})
                    if root < t_end:
                        t_end, hit = root, k
                g_old[k] = g_new
            ext = []
            for i, j in enumerate(tracked_idx):
                xa, xb = x_old[i], dq[j]
                if (xa <= 0.0 and xb >= 0.0) or (xa >= 0.0 and xb <= 0.0):
                    if dense is None:
                        dense = solver.dense_output()

                    def fx(s: float, j: int = j, dense: Any = dense) -> float:
                        return gaps(dense(s))[1][j]

                    root = locate_root(fx, t_old, t_new, {"regime": rt, "extremum_of_gap": j,
                                                          "gaps_at_step_end": np.asarray(q).tolist()})
                    if root < t_end:
                        ext.append((root, j))
                x_old[i] = xb
            for t_x, j in sorted(ext):  # an extremum beyond a boundary: a missed excursion
                q_x = gaps(dense(t_x))[0][j]
                viol = [k for k, bd in enumerate(bnds) if bd[0] == j
                        and bd[1] * q_x + bd[2] - (h_s if k == k_start else 0.0) < 0.0]
                if viol:
                    k = viol[0]

                    def fr(s: float, k: int = k, dense: Any = dense, g_of: Any = g_of) -> float:
                        qq, dd = gaps(dense(s))
                        return g_of(k, s, qq, dd)

                    tc = t_old if fr(t_old) <= 0.0 else locate_root(fr, t_old, t_x,
                                                                     {"regime": rt, "recovery_of_gap": j})
                    if tc < t_end:
                        t_end, hit = tc, k
                        stats["n_recovered"] += 1
                    break
            done = hit >= 0 or solver.status == "finished"
            if not done:
                seg_t.append(t_new)
                seg_y.append(y_new)
                if te is not None:
                    ie_new = int(np.searchsorted(te, t_new, side="right"))
                    if ie_new > ie:
                        if dense is None:
                            dense = solver.dense_output()
                        ev_t.append(te[ie:ie_new])
                        ev_y.append(np.asarray(dense(te[ie:ie_new]), dtype=float).T)
                        ie = ie_new
                continue
            if hit < 0:
                t_end = t_bound
            if dense is None:
                dense = solver.dense_output()
            y_end = np.asarray(dense(t_end), dtype=float)
            while seg_t and seg_t[-1] >= t_end:  # rows at or after the end (a root at the step start)
                seg_t.pop()
                seg_y.pop()
            seg_t.append(t_end)
            seg_y.append(y_end)
            if te is not None:
                ie_new = int(np.searchsorted(te, t_end, side="right"))
                if ie_new > ie:
                    ev_t.append(te[ie:ie_new])
                    ev_y.append(np.asarray(dense(te[ie:ie_new]), dtype=float).T)
                    ie = ie_new
            break

        stats["n_segments"] += 1
        stats["nfev"] += int(solver.nfev)
        stats["njev"] += int(solver.njev)
        stats["nlu"] += int(solver.nlu)
        stats["n_steps"] += n_int
        if te is None:
            st_, sy_ = np.asarray(seg_t), np.vstack(seg_y)
            if not first:  # the restart point is the previous segment's last row
                st_, sy_ = st_[1:], sy_[1:]
        elif ev_t:
            st_, sy_ = np.concatenate(ev_t), np.vstack(ev_y)
        else:
            st_, sy_ = np.empty(0), np.empty((0, y.size))
        out_t.append(st_)
        out_y.append(sy_)
        out_r.append(np.tile(np.asarray(rt, dtype=int), (st_.size, 1)))
        first = False

        if hit < 0:
            if t_end >= t1:
                break
            t, y, start = t_end, y_end, None  # a drive breakpoint: same regime, smooth again
            continue

        # ---- contact switch of gap j on flank `side`
        j, _sig, _beta, side = bnds[hit]
        _, dq_e = gaps(y_end)
        v = float(dq_e[j])
        if reg[j] == FREE:
            new = side
            events.append(ContactEvent(t_end, side, True, v, labs[j]))
            ev_gaps.append(j)
        else:
            new = FREE if bl[j] > 0.0 else -side
            events.append(ContactEvent(t_end, side, False, v, labs[j]))
            ev_gaps.append(j)
            if new != FREE:
                events.append(ContactEvent(t_end, new, True, v, labs[j]))
                ev_gaps.append(j)
        stuck = stuck + 1 if t_end - t <= 8 * _EPS * max(1.0, abs(t_end)) else 0
        if stuck > max_zero_segments:
            raise SolverError(
                "contact restart loop makes no progress (chattering or grazing that the event location "
                "cannot resolve); try a tighter rtol",
                {**where(t_end, y_end), "gap": j, "side": side},
            )
        if len(events) > max_switches:
            raise SolverError(f"more than max_switches = {max_switches} contact switches", where(t_end, y_end))
        y_next = y_end if restart is None else np.asarray(restart(y_end, j, side, new), dtype=float)
        reg[j] = new
        start = (j, side if new == FREE else new)
        t, y = t_end, y_next
        if t >= t1:
            break

    t_all = np.concatenate(out_t)
    y_all = np.vstack(out_y)
    r_all = np.vstack(out_r).astype(int) if out_r else np.empty((0, n_gaps), int)
    if te is None and t_all.size:  # zero-length segments repeat a time: keep the first occurrence
        keep = np.concatenate(([True], np.diff(t_all) > 0))
        t_all, y_all, r_all = t_all[keep], y_all[keep], r_all[keep]
    stats["n_restarts"] = stats["n_segments"] - 1
    stats["n_switches"] = len(events)
    return PiecewiseResult(t_all, y_all, r_all, events, ev_gaps, stats)
