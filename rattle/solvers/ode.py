"""SciPy integrators for the rattle SDOF with located and restarted contact switches.

Governing equation (Zhao 2002, §2.4.2, eq 2.10/2.11 in the sign of :mod:`rattle.conventions`):

.. math::

    \\ddot q = u(t) - f_n(t, q, \\dot q) / m_e, \\qquad
    u(t) = r_{b,1}\\ddot\\theta_1(t) + \\tau_d/(r_{b,2} m_e),

with ``f_n`` piecewise linear in ``(q, q')`` (drive side ``q > b``, free
``|q| <= b``, coast side ``q < -b``).

Method
------
The right-hand side is discontinuous in its derivative (and, with contact-only
damping, in value) at ``|q| = b``.  Integrating straight across such a switch
costs accuracy and many rejected steps.  Here every region is integrated with
its own *smooth* right-hand side (and analytic Jacobian for the implicit
methods); the region's boundaries are *terminal* events of
:func:`scipy.integrate.solve_ivp`, located by SciPy's Brent solver on the dense
output to ~4 ε in time; the state is snapped onto the boundary and the
integration is restarted in the new region.  No step therefore ever crosses a
discontinuity.

Missed switches.  SciPy detects an event only by a sign change of the event
function between two consecutive steps, so *two* crossings inside one step (a
short excursion across a boundary and back) are invisible (SciPy's documented
caveat).  Two measures close that hole:

1. ``max_step`` is capped at ``contact_step_fraction`` (default 1/8) of the
   contact period ``2π/ω_n`` in contact, and in free flight at the same
   fraction of the shortest drive period and of the gap-crossing time
   ``sqrt(4b / max|u|)``, so a step is always short compared with the fastest
   motion of its region and holds at most one extremum of ``q`` (two extrema
   in one step, a minimum and a maximum, would hide both the boundary crossings
   and the velocity sign change);
2. a non-terminal event on ``q' = 0`` records every extremum of ``q``.  An
   excursion across a boundary and back inside one step must contain such an
   extremum *beyond* the boundary, and because of (1) that extremum is a single
   sign change of ``q'`` that SciPy does detect.  If an extremum lies outside
   the current region, the first crossing is found by Brent's method on the
   dense output of that step, the later output is discarded, and the
   integration restarts there.  ``stats["n_recovered"]`` counts these.

Failure (``status < 0`` from SciPy, or a restart loop that makes no progress)
raises :class:`rattle.errors.SolverError` with diagnostics.
"""


from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from rattle._validate import check_choice, check_positive, check_range, check_t_eval, check_t_span, check_y0
from rattle.components.drives import as_drive
from rattle.conventions import COAST, DRIVE, FREE
from rattle.errors import ParameterError, SolverError
from rattle.models.pair import RattlePair
from rattle.perturb import perturb_state
from rattle.solution import ContactEvent, Solution

#: SciPy methods supported by :func:`solve_pair_ode`.
ODE_METHODS = ("LSODA", "Radau", "BDF", "DOP853", "RK45")


_IMPLICIT = ("LSODA", "Radau", "BDF")


_EPS = np.finfo(float).eps


def default_atol(pair: RattlePair, rtol: float) -> np.ndarray:
    """Default absolute tolerances ``rtol · (L, L ω_n)`` on ``(q [m], q' [m/s])``.

    Parameters
    ----------
    pair : RattlePair
        The gear pair; ``L = b`` [m], or 1e-6 m when ``b = 0``.
    rtol : float
        Relative tolerance [-].

    Returns
    -------
    ndarray, shape (2,)
        Absolute tolerances [m, m/s].
    """
    length = pair.half_backlash if pair.half_backlash > 0 else 1e-6
    return rtol * np.array([length, length * pair.natural_frequency])


def _scalar_drive(drive: Callable[[Any], Any]) -> Callable[[float], float]:
    fast = getattr(drive, "scalar", None)
    if callable(fast):
        return fast()
    return lambda t: float(drive(t))


def _inside(region: int, b: float) -> list[tuple[float, float]]:
    """Boundaries of a region as ``(sig, beta)``, inside where ``sig q + beta > 0``."""
    if region == FREE:
        return [(-1.0, b), (1.0, b)]  # upper q = b, lower q = -b
    return [(float(region), -b)]


def _boundary_side(region: int, index: int) -> int:
    """Which side (+1 / -1) boundary ``index`` of ``region`` lies on."""
    if region == FREE:
        return DRIVE if index == 0 else COAST
    return region


def solve_pair_ode(
    pair: RattlePair,
    driving_acceleration: Callable[[Any], Any],
    t_span: tuple[float, float],
    y0: tuple[float, float] = (0.0, 0.0),
    method: str = "LSODA",
    rtol: float = 1e-8,
    atol: float | Sequence[float] | None = None,
    t_eval: ArrayLike | None = None,
    max_step: float | None = None,
    *,
    contact_step_fraction: float = 0.125,
    locate_switches: bool = True,
    max_switches: int = 1_000_000,
) -> Solution:
    """Integrate the rattle SDOF with SciPy, locating and restarting at every contact switch.

    Parameters
    ----------
    pair : RattlePair
        The gear pair.
    driving_acceleration : callable
        ``θ1''(t)`` [rad/s²] of the driving gear.  If it has ``breakpoints(t0, t1)``
        (as :class:`rattle.components.drives.PiecewiseLinearDrive`), the integration also
        restarts at those kinks; ``max_frequency`` [rad/s] sets the free-flight
        step cap.
    t_span : (float, float)
        Start and end time [s].
    y0 : (float, float), optional
        Initial ``(q [m], q' [m/s])``.
    method : str, optional
        One of :data:`ODE_METHODS`.
    rtol : float, optional
        Relative tolerance [-], in ``[1e-13, 1e-2]``.
    atol : float or (float, float), optional
        Absolute tolerance on ``(q [m], q' [m/s])``; default :func:`default_atol`.
    t_eval : array_like, optional
        Output times [s]; by default the accepted steps of every region.
    max_step : float, optional
        Upper bound on the step [s]; always further capped (see the module notes).
    contact_step_fraction : float, optional
        Step cap as a fraction of the contact period ``2π/ω_n`` (and of the
        shortest drive period in free flight) [-], in ``(0, 1]``.
    locate_switches : bool, optional
        True (default): region-wise smooth right-hand sides with event restarts.
        False: integrate the non-smooth right-hand side straight through (the
        naive use of ``solve_ivp``, kept only as a benchmark baseline); switches
        are then merely recorded by non-terminal events, and no step cap is imposed
        beyond ``max_step``.
    max_switches : int, optional
        Safety limit on the number of restarts [-].

    Returns
    -------
    Solution
        ``t`` [s], ``y = (q [m], q' [m/s])``, ``extras["force"]`` [N],
        ``extras["drive"]`` excitation ``u`` [m/s²], ``extras["driving_acceleration"]``
        ``θ1''`` [rad/s²], ``extras["region"]`` (+1/0/-1), the contact events, and
        ``stats`` (``nfev``, ``njev``, ``nlu``, ``n_steps``, ``n_segments``,
        ``n_recovered``, ``wall_time`` [s]).

    Raises
    ------
    ParameterError
        Bad input.
    SolverError
        SciPy reported failure, or the restart loop stopped making progress.
    """
    wall0 = time.perf_counter()
    if not isinstance(pair, RattlePair):
        raise ParameterError("pair", pair, "a RattlePair")
    drive = as_drive(driving_acceleration)
    check_choice("method", method, ODE_METHODS)
    t0, t1 = check_t_span(t_span)
    q0, v0 = check_y0(y0)
    te = check_t_eval(t_eval, t0, t1)
    rtol = check_range("rtol", rtol, 1e-13, 1e-2)
    if atol is None:
        atol_arr = default_atol(pair, rtol)
    else:
        atol_arr = np.atleast_1d(np.asarray(atol, dtype=float))
        if atol_arr.size not in (1, 2) or not np.all(np.isfinite(atol_arr)) or np.any(atol_arr <= 0):
            raise ParameterError("atol", atol, "a positive float or a pair of positive floats [m, m/s]")
        atol_arr = np.broadcast_to(atol_arr, (2,)).copy()
    if max_step is not None:
        max_step = check_positive("max_step", max_step, "s")
    frac = check_range("contact_step_fraction", contact_step_fraction, 0.0, 1.0, lo_open=True)
    q0, v0 = (float(x) for x in perturb_state((q0, v0), pair.state_scale))

    m = pair.effective_mass
    b = pair.half_backlash
    c = pair.damping
    inv_m = 1.0 / m
    drive_s = _scalar_drive(drive)
    r1 = pair.base_radius_driving
    a_drag = pair.drag_acceleration

    def u(t: float) -> float:
        return r1 * drive_s(t) + a_drag

    if pair.time_varying:
        kfun = pair.stiffness

        def k_of(t: float) -> float:
            return float(kfun(t))
    else:
        k_const = float(pair.stiffness)

        def k_of(t: float) -> float:
            return k_const

    user_cap = np.inf if max_step is None else max_step
    cap_contact = min(user_cap, frac * 2.0 * math.pi / pair.natural_frequency)
    w_drive = float(getattr(drive, "max_frequency", 0.0) or 0.0)
    cap_free = min(user_cap, frac * 2.0 * math.pi / w_drive) if w_drive > 0 else user_cap
    u_max = _excitation_bound(pair, drive, t0, t1)
    if b > 0.0 and u_max > 0.0:  # time to cross the whole gap from rest under the largest excitation
        cap_free = min(cap_free, frac * math.sqrt(4.0 * b / u_max))
    common = {"rtol": rtol, "atol": atol_arr}

    if not locate_switches:
        return _solve_naive(pair, drive, u, k_of, method, (t0, t1), (q0, v0), te, common, user_cap, wall0)

    # ------------------------------------------------------------ region models
    def rhs_for(region: int) -> Callable[[float, np.ndarray], list[float]]:
        if region == FREE:
            return lambda t, y: [y[1], u(t)]
        off = region * b
        if pair.time_varying:
            return lambda t, y: [y[1], u(t) - (k_of(t) * (y[0] - off) + c * y[1]) * inv_m]
        kc = k_const
        return lambda t, y: [y[1], u(t) - (kc * (y[0] - off) + c * y[1]) * inv_m]

    def jac_for(region: int) -> Any:
        if method not in _IMPLICIT:
            return None
        if region == FREE:
            jf = np.array([[0.0, 1.0], [0.0, 0.0]])
        elif not pair.time_varying:
            jf = np.array([[0.0, 1.0], [-k_const * inv_m, -c * inv_m]])
        else:
            return lambda t, y: np.array([[0.0, 1.0], [-k_of(t) * inv_m, -c * inv_m]])
        if method == "LSODA":  # LSODA needs a callable
            return lambda t, y: jf
        return jf

    rhs = {r: rhs_for(r) for r in (DRIVE, FREE, COAST)}
    jacs = {r: jac_for(r) for r in (DRIVE, FREE, COAST)}
    breaks = np.asarray(getattr(drive, "breakpoints", lambda a, z: np.empty(0))(t0, t1), dtype=float)

    def classify_boundary(side: int, v: float, t: float) -> int:
        """Region entered from the point ``q = side·b`` with velocity ``v``."""
        w = side * v
        if w == 0.0:
            w = side * u(t)
        if w > 0.0:
            return side
        if b > 0.0:
            return FREE
        return -side if w < 0.0 else FREE

    # initial region
    if q0 > b:
        region, start_idx = DRIVE, None
    elif q0 < -b:
        region, start_idx = COAST, None
    elif abs(q0) < b:
        region, start_idx = FREE, None
    else:  # on a boundary
        side = DRIVE if q0 > 0 or (q0 == 0 and (v0 > 0 or (v0 == 0 and u(t0) >= 0))) else COAST
        q0 = side * b
        region = classify_boundary(side, v0, t0)
        start_idx = _start_index(region, side)

    t_cur, y_cur = t0, np.array([q0, v0])
    out_t: list[np.ndarray] = []
    out_y: list[np.ndarray] = []
    out_r: list[np.ndarray] = []
    events: list[ContactEvent] = []
    stats = {"nfev": 0, "njev": 0, "nlu": 0, "n_steps": 0, "n_segments": 0, "n_recovered": 0}
    stuck = 0

    while True:
        nb = breaks[breaks > t_cur]
        t_bound = float(nb[0]) if nb.size else t1
        bnds = _inside(region, b)
        evs: list[Callable[[float, np.ndarray], float]] = []
        for i, (sig, beta) in enumerate(bnds):
            evs.append(_boundary_event(sig, beta, t_cur if i == start_idx else None))
        ext = _extremum_event()
        evs.append(ext)
        cap = cap_contact if region != FREE else cap_free
        kwargs: dict[str, Any] = dict(common)
        if np.isfinite(cap):
            kwargs["max_step"] = cap
        jac = jacs[region]
        if jac is not None:
            kwargs["jac"] = jac
        try:
            sol = solve_ivp(
                rhs[region],
                (t_cur, t_bound),
                y_cur,
                method=method,
                dense_output=True,
                events=evs,
                **kwargs,
            )
        except (ValueError, RuntimeError, ZeroDivisionError) as exc:
            raise SolverError(
                f"solve_ivp({method}) raised {type(exc).__name__}: {exc}",
                {"t": t_cur, "y": y_cur.tolist(), "region": region},
            ) from exc
        stats["n_segments"] += 1
        stats["nfev"] += int(sol.nfev)
        stats["njev"] += int(sol.njev)
        stats["nlu"] += int(sol.nlu)
        stats["n_steps"] += max(len(sol.sol.ts) - 1, 0) if sol.sol is not None else 0
        if sol.status < 0:
            raise SolverError(
                f"solve_ivp({method}) failed at t = {sol.t[-1] if sol.t.size else t_cur:.9g} s: {sol.message}",
                {"t": t_cur, "y": y_cur.tolist(), "region": region, "message": sol.message, "stats": stats},
            )

        if not np.all(np.isfinite(sol.y)):
            raise SolverError(
                f"solve_ivp({method}) produced non-finite values after t = {t_cur:.9g} s",
                {"t": t_cur, "y": y_cur.tolist(), "region": region, "stats": stats},
            )
        # ---- where did this segment end?
        t_end, hit = t_bound, None
        if sol.status == 1:
            best = np.inf
            for i in range(len(bnds)):
                if sol.t_events[i].size and sol.t_events[i][0] < best:
                    best, hit = float(sol.t_events[i][0]), i
            t_end = best
        # ---- a missed excursion hidden inside one step? (extremum outside the region)
        n_b = len(bnds)
        for te_x, ye_x in zip(sol.t_events[n_b], sol.y_events[n_b], strict=True):
            if te_x >= t_end:
                break
            viol = [i for i, (sig, beta) in enumerate(bnds) if sig * ye_x[0] + beta < 0.0]
            if viol:
                i = viol[0]
                tc = _locate_in_step(sol.sol, bnds[i], float(te_x), t_cur, start_idx == i)
                if tc < t_end:
                    t_end, hit = tc, i
                    stats["n_recovered"] += 1
                break

        y_end = np.asarray(sol.sol(t_end), dtype=float)
        if te is None:
            keep = sol.t < t_end
            seg_t, seg_y = sol.t[keep], sol.y[:, keep].T
            if out_t:  # drop the duplicated restart point
                seg_t, seg_y = seg_t[1:], seg_y[1:]
            seg_t = np.append(seg_t, t_end)
            seg_y = np.vstack([seg_y, y_end[None, :]])
        else:
            last = hit is None and t_end >= t1
            sel = (te >= t_cur) & ((te <= t_end) if last else (te < t_end))
            seg_t = te[sel]
            seg_y = np.asarray(sol.sol(seg_t), dtype=float).T if seg_t.size else np.empty((0, 2))
        out_t.append(seg_t)
        out_y.append(seg_y)
        out_r.append(np.full(seg_t.size, region, dtype=int))

        if hit is None:
            if t_end >= t1:
                break
            # drive breakpoint: same region, restart with a smooth drive again
            t_cur, y_cur = t_end, y_end
            start_idx = None
            continue

        # ---- contact switch
        side = _boundary_side(region, hit)
        q_b = side * b
        v_b = float(y_end[1])
        if region == FREE:
            new_region = side
            events.append(ContactEvent(t_end, side, True, v_b))
        else:
            new_region = FREE if b > 0.0 else -side
            events.append(ContactEvent(t_end, side, False, v_b))
            if new_region != FREE:
                events.append(ContactEvent(t_end, new_region, True, v_b))
        # inward velocity in the new region may not be negative (clip round-off)
        entry_side = side if new_region == FREE else new_region
        inward = (entry_side * v_b) if new_region != FREE else (-side * v_b)
        if inward < 0.0:
            v_b = 0.0
        stuck = stuck + 1 if t_end - t_cur <= 8 * _EPS * max(1.0, abs(t_end)) else 0
        if stuck > 20 or len(events) > max_switches:
            raise SolverError(
                "contact restart loop makes no progress (chattering or grazing that the event "
                "location cannot resolve); try a tighter rtol",
                {"t": t_end, "y": [q_b, v_b], "region": region, "n_events": len(events), "stats": stats},
            )
        region = new_region
        start_idx = _start_index(region, entry_side if region != FREE else side)
        t_cur, y_cur = t_end, np.array([q_b, v_b])

    t_all = np.concatenate(out_t) if out_t else np.empty(0)
    y_all = np.vstack(out_y) if out_y else np.empty((0, 2))
    r_all = np.concatenate(out_r) if out_r else np.empty(0, int)
    if te is None and t_all.size:  # zero-length segments repeat a time: keep the first occurrence
        keep = np.concatenate(([True], np.diff(t_all) > 0))
        t_all, y_all, r_all = t_all[keep], y_all[keep], r_all[keep]
    extras = _extras(pair, drive, u, t_all, y_all, r_all)
    stats["n_restarts"] = stats["n_segments"] - 1
    stats["wall_time"] = time.perf_counter() - wall0
    return Solution(t_all, y_all, tuple(events), solver=method, stats=stats, extras=extras)


def _excitation_bound(pair: RattlePair, drive: Callable[[Any], Any], t0: float, t1: float) -> float:
    """Upper bound (or, for a plain callable, a sampled estimate) of ``|u(t)|`` on ``[t0, t1]`` [m/s²]."""
    amps = getattr(drive, "amplitudes", None)
    if amps is not None and hasattr(drive, "pieces"):
        poly = max((max(abs(c0), abs(c0 + c1 * (tb - ta))) for ta, tb, c0, c1 in drive.pieces(t0, t1)), default=0.0)
        acc = poly + float(np.sum(np.abs(amps)))
    else:
        ts = np.linspace(t0, t1, 2001)
        try:
            vals = np.asarray(drive(ts), dtype=float) * np.ones_like(ts)
        except (TypeError, ValueError):  # a scalar-only callable
            vals = np.array([float(drive(t)) for t in ts])
        vals = np.abs(vals[np.isfinite(vals)])
        acc = float(vals.max()) if vals.size else 0.0
    return pair.base_radius_driving * acc + abs(pair.drag_acceleration)


def _start_index(region: int, side: int) -> int:
    """Index of the boundary (of ``region``) that lies on ``side``."""
    if region == FREE:
        return 0 if side == DRIVE else 1
    return 0


def _boundary_event(sig: float, beta: float, t_start: float | None) -> Callable[[float, np.ndarray], float]:
    """Terminal event ``sig q + beta`` (> 0 inside), divided by ``t - t_start`` if we start on it."""
    if t_start is None:

        def ev(t: float, y: np.ndarray) -> float:
            return sig * y[0] + beta
    else:

        def ev(t: float, y: np.ndarray) -> float:
            dt = t - t_start
            if dt > 0.0:
                return (sig * y[0] + beta) / dt
            return sig * y[1]

    ev.terminal = True  # type: ignore[attr-defined]
    ev.direction = -1  # type: ignore[attr-defined]
    return ev


def _extremum_event() -> Callable[[float, np.ndarray], float]:
    def ev(t: float, y: np.ndarray) -> float:
        return y[1]

    ev.terminal = False  # type: ignore[attr-defined]
    ev.direction = 0  # type: ignore[attr-defined]
    return ev


def _locate_in_step(dense: Any, bnd: tuple[float, float], t_x: float, t_start: float, on_start: bool) -> float:
    """First crossing of boundary ``bnd`` inside the step that holds the extremum at ``t_x``."""
    sig, beta = bnd
    steps = np.asarray(dense.ts)
    j = int(np.searchsorted(steps, t_x, side="left"))
    t_left = float(steps[max(j - 1, 0)])

    def h(t: float) -> float:
        y = dense(t)
        val = sig * y[0] + beta
        if on_start:
            dt = t - t_start
            return val / dt if dt > 0 else sig * y[1]
        return val

    if h(t_left) <= 0.0:
        return t_left
    try:
        return float(brentq(h, t_left, t_x, xtol=4 * _EPS, rtol=4 * _EPS))
    except ValueError as exc:  # pragma: no cover - h(t_x) < 0 by construction
        raise SolverError("could not bracket a missed contact switch", {"t_left": t_left, "t_x": t_x}) from exc


def _extras(
    pair: RattlePair,
    drive: Callable[[Any], Any],
    u: Callable[[float], float],
    t: np.ndarray,
    y: np.ndarray,
    r: np.ndarray,
) -> dict[str, np.ndarray]:
    a = np.asarray(drive(t), dtype=float) * np.ones_like(t)
    uu = pair.base_radius_driving * a + pair.drag_acceleration
    if t.size == 0:
        return {"force": np.empty(0), "drive": uu, "driving_acceleration": a, "region": r}
    k = np.asarray(pair.stiffness_at(t), dtype=float) * np.ones_like(t)
    f = np.where(r == FREE, 0.0, k * (y[:, 0] - r * pair.half_backlash) + pair.damping * y[:, 1])
    return {"force": f, "drive": uu, "driving_acceleration": a, "region": r}


def _solve_naive(
    pair: RattlePair,
    drive: Callable[[Any], Any],
    u: Callable[[float], float],
    k_of: Callable[[float], float],
    method: str,
    t_span: tuple[float, float],
    y0: tuple[float, float],
    te: np.ndarray | None,
    common: dict[str, Any],
    max_step: float,
    wall0: float,
) -> Solution:
    """Non-smooth right-hand side integrated straight through (benchmark baseline)."""
    b, c, inv_m = pair.half_backlash, pair.damping, 1.0 / pair.effective_mass

    def fun(t: float, y: np.ndarray) -> list[float]:
        q, v = y[0], y[1]
        if q > b:
            f = k_of(t) * (q - b) + c * v
        elif q < -b:
            f = k_of(t) * (q + b) + c * v
        else:
            f = 0.0
        return [v, u(t) - f * inv_m]

    def jac(t: float, y: np.ndarray) -> np.ndarray:
        if abs(y[0]) > b:
            return np.array([[0.0, 1.0], [-k_of(t) * inv_m, -c * inv_m]])
        return np.array([[0.0, 1.0], [0.0, 0.0]])

    def ev_up(t: float, y: np.ndarray) -> float:
        return y[0] - b

    def ev_low(t: float, y: np.ndarray) -> float:
        return y[0] + b

    kwargs: dict[str, Any] = dict(common)
    if np.isfinite(max_step):
        kwargs["max_step"] = max_step
    if method in _IMPLICIT:
        kwargs["jac"] = jac
    sol = solve_ivp(fun, t_span, list(y0), method=method, t_eval=te, events=[ev_up, ev_low], **kwargs)
    if sol.status < 0 or not np.all(np.isfinite(sol.y)):
        raise SolverError(f"solve_ivp({method}) failed: {sol.message}", {"message": sol.message})
    evs = []
    for side, idx in ((DRIVE, 0), (COAST, 1)):
        for tt, yy in zip(sol.t_events[idx], sol.y_events[idx], strict=True):
            v = float(yy[1])
            evs.append(ContactEvent(float(tt), side, side * v > 0, v))
    evs.sort(key=lambda e: e.t)
    y = sol.y.T
    r = np.where(y[:, 0] > b, DRIVE, np.where(y[:, 0] < -b, COAST, FREE))
    extras = _extras(pair, drive, u, sol.t, y, r)
    stats = {
        "nfev": int(sol.nfev),
        "njev": int(sol.njev),
        "nlu": int(sol.nlu),
        "n_segments": 1,
        "n_restarts": 0,
        "wall_time": time.perf_counter() - wall0,
    }
    return Solution(sol.t, y, tuple(evs), solver=method + "-naive", stats=stats, extras=extras)

