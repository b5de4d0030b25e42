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
costs accuracy and many rejected steps (the naive baseline lives in
``benchmarks/bench_pair.py``).  Here the pair is a one-gap system of the event-restart
integrator :func:`rattle.solvers.piecewise.integrate_piecewise` (shared with the full
model): every region is integrated with its own *smooth* right-hand side (and analytic
Jacobian for the implicit methods), each switch is located on the dense output to ~4 ε
in time, the state is snapped onto the boundary ``q = ±b`` (inward velocity clipped at
0) and the integration restarts in the new region.  No step ever crosses a
discontinuity.

Missed switches.  Two crossings inside one step (a short excursion across a
boundary and back) show no sign change at the step ends.  Two measures close that
hole:

1. ``max_step`` is capped at ``contact_step_fraction`` (default 1/8) of the
   contact period ``2π/ω_n`` in contact, and in free flight at the same
   fraction of the shortest drive period and of the gap-crossing time
   ``sqrt(4b / max|u|)``, so a step is always short compared with the fastest
   motion of its region and holds at most one extremum of ``q``;
2. every extremum of ``q`` (``q' = 0``) is located; an excursion across a boundary
   and back inside one step must contain such an extremum *beyond* the boundary,
   and then the first crossing is found on the dense output of that step and the
   integration restarts there (``stats["n_recovered"]``).

Failure (the SciPy solver fails or produces non-finite values, or the restart loop
makes no progress) raises :class:`rattle.errors.SolverError` with diagnostics.
"""


from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from rattle._validate import check_choice, check_positive, check_range, check_t_eval
from rattle.components.contact import flank_region
from rattle.components.drives import as_drive
from rattle.conventions import COAST, DRIVE, FREE
from rattle.errors import ParameterError
from rattle.models.pair import RattlePair, RattleProblem
from rattle.perturb import perturb_state
from rattle.solution import Solution
from rattle.solvers.base import contract_extras, contract_stats, sample
from rattle.solvers.piecewise import IMPLICIT, integrate_piecewise

#: SciPy methods supported by :func:`solve_pair_ode`.
ODE_METHODS = ("LSODA", "Radau", "BDF", "DOP853", "RK45")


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


class _PairSystem:
    """The rattle SDOF as a one-gap system of :func:`rattle.solvers.piecewise.integrate_piecewise`.

    State ``y = (q [m], q' [m/s])``; the gap is ``q`` itself.  One smooth right-hand side per region
    (and the constant Jacobian of the region for the implicit methods); at a switch the state is put
    exactly on the flank ``q = ±b`` with the inward velocity clipped at 0.
    """

    def __init__(self, pair: RattlePair, u: Callable[[float], float], method: str):
        self.b = np.array([pair.half_backlash])
        b, c, inv_m = pair.half_backlash, pair.damping, 1.0 / pair.effective_mass
        self._bb = b
        if pair.time_varying:
            kfun = pair.stiffness

            def k_of(t: float) -> float:
                return float(kfun(t))
        else:
            k_const = float(pair.stiffness)

        def rhs_for(region: int) -> Callable[[float, np.ndarray], list[float]]:
            if region == FREE:
                return lambda t, y: [y[1], u(t)]
            off = region * b
            if pair.time_varying:
                return lambda t, y: [y[1], u(t) - (k_of(t) * (y[0] - off) + c * y[1]) * inv_m]
            kc = k_const
            return lambda t, y: [y[1], u(t) - (kc * (y[0] - off) + c * y[1]) * inv_m]

        def jac_for(region: int) -> Any:
            if method not in IMPLICIT:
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

        self._rhs = {r: rhs_for(r) for r in (DRIVE, FREE, COAST)}
        self._jac = {r: jac_for(r) for r in (DRIVE, FREE, COAST)}

    def fun(self, regime: tuple[int, ...]) -> Callable[[float, np.ndarray], list[float]]:
        return self._rhs[regime[0]]

    def jac(self, regime: tuple[int, ...]) -> Any:
        return self._jac[regime[0]]

    def gaps(self, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return y[:1], y[1:2]

    def restart(self, y: np.ndarray, j: int, side: int, new: int) -> np.ndarray:
        v = float(y[1])
        inward = new * v if new != FREE else -side * v
        return np.array([side * self._bb, 0.0 if inward < 0.0 else v])


def solve_ode(
    problem: RattleProblem,
    *,
    method: str = "LSODA",
    t_eval: ArrayLike | None = None,
    rtol: float = 1e-8,
    atol: float | Sequence[float] | None = None,
    max_step: float | None = None,
    contact_step_fraction: float = 0.125,
    max_switches: int = 1_000_000,
) -> Solution:
    """Integrate a :class:`~rattle.models.pair.RattleProblem` with SciPy, restarting at every contact switch.

    The SciPy methods of :func:`rattle.solvers.solve` (see the module notes and the contract in
    :mod:`rattle.solvers.base`).

    Parameters
    ----------
    problem : RattleProblem
        Pair, drive ``θ1''(t)`` [rad/s²], span [s] and initial state.  If the drive has
        ``breakpoints(t0, t1)`` (as :class:`rattle.components.drives.PiecewiseLinearDrive`), the
        integration also restarts at those kinks; ``max_frequency`` [rad/s] sets the free-flight step cap.
    method : str, optional
        One of :data:`ODE_METHODS`.
    t_eval : array_like, optional
        Output times [s], sorted, inside the span; by default the accepted steps of every region and
        every switch.
    rtol : float, optional
        Relative tolerance [-], in ``[1e-13, 1e-2]``.
    atol : float or (float, float), optional
        Absolute tolerance on ``(q [m], q' [m/s])``; default :func:`default_atol`.
    max_step : float, optional
        Upper bound on the step [s]; always further capped (see the module notes).
    contact_step_fraction : float, optional
        Step cap as a fraction of the contact period ``2π/ω_n`` (and of the shortest drive period in
        free flight) [-], in ``(0, 1]``.
    max_switches : int, optional
        Safety limit on the number of switches [-].

    Returns
    -------
    Solution
        ``t`` [s], ``y = (q [m], q' [m/s])``, ``extras`` ``force`` [N], ``drive`` excitation ``u``
        [m/s²], ``driving_acceleration`` ``θ1''`` [rad/s²], ``region`` (+1/0/-1), the contact events,
        and ``stats`` (``n_switches``, ``n_segments``, ``method``, ``wall_time`` [s], ``nfev``, ``njev``,
        ``nlu``, ``n_steps``, ``n_recovered``, ``n_restarts``).

    Raises
    ------
    ParameterError
        Not a RattleProblem, or a bad ``method``, ``t_eval``, tolerance, step cap, switch limit or
        stiffness (a time-varying ``k(t)`` must be finite and > 0 on ``t_span``).
    SolverError
        SciPy reported failure, or the restart loop stopped making progress.
    """
    wall0 = time.perf_counter()
    if not isinstance(problem, RattleProblem):
        raise ParameterError("problem", problem, "a RattleProblem")
    pair, drive = problem.pair, as_drive(problem.drive)
    check_choice("method", method, ODE_METHODS)
    t0, t1 = problem.t_span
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
    if isinstance(max_switches, bool) or not isinstance(max_switches, int) or max_switches < 1:
        raise ParameterError("max_switches", max_switches, "an int >= 1")
    if pair.time_varying:  # a sampled check: a stiffness that is not positive makes the contact unstable
        ts = np.linspace(t0, t1, 2001)
        k_s = sample(pair.stiffness_at, ts)
        if not (np.all(np.isfinite(k_s)) and np.all(k_s > 0.0)):
            i = int(np.argmax(~(np.isfinite(k_s) & (k_s > 0.0))))
            raise ParameterError("pair.stiffness", f"k({ts[i]:.6g} s) = {k_s[i]!r}", "> 0 N/m and finite on t_span")
    q0, v0 = (float(x) for x in perturb_state(problem.y0, pair.state_scale))

    b = pair.half_backlash
    drive_s = _scalar_drive(drive)
    r1 = pair.base_radius_driving
    a_drag = pair.drag_acceleration

    def u(t: float) -> float:
        return r1 * drive_s(t) + a_drag

    user_cap = np.inf if max_step is None else max_step
    cap_contact = min(user_cap, frac * 2.0 * math.pi / pair.natural_frequency)
    w_drive = float(getattr(drive, "max_frequency", 0.0) or 0.0)
    cap_free = min(user_cap, frac * 2.0 * math.pi / w_drive) if w_drive > 0 else user_cap
    u_max = _excitation_bound(pair, drive, t0, t1)
    if b > 0.0 and u_max > 0.0:  # time to cross the whole gap from rest under the largest excitation
        cap_free = min(cap_free, frac * math.sqrt(4.0 * b / u_max))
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

    # initial region, and the flank the state starts on (if any)
    start = None
    # b = 0, the linear limit: the law k q + c q' acts at every q, nothing to switch (as the full model)
    region = DRIVE if b == 0.0 else flank_region(q0, b)
    if region is None:  # on a boundary
        side = DRIVE if q0 > 0 or (q0 == 0 and (v0 > 0 or (v0 == 0 and u(t0) >= 0))) else COAST
        q0 = side * b
        region = classify_boundary(side, v0, t0)
        start = (0, side if region == FREE else region)

    res = integrate_piecewise(
        _PairSystem(pair, u, method),
        (t0, t1),
        np.array([q0, v0]),
        (region,),
        method=method,
        rtol=rtol,
        atol=atol_arr,
        t_eval=te,
        max_step=lambda reg: cap_contact if reg[0] != FREE else cap_free,
        breakpoints=breaks,
        start=start,
        tracked=(b > 0.0,),
        max_switches=max_switches,
        max_zero_segments=20,
    )
    extras = contract_extras(pair, drive, res.t, res.y, res.regime[:, 0])
    stats = contract_stats(res.stats, method, len(res.events), res.stats["n_segments"], wall0)
    return Solution(res.t, res.y, tuple(res.events), solver=method, stats=stats, extras=extras)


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

    A thin wrapper of :func:`solve_ode` (and so of :func:`rattle.solvers.solve` with a SciPy method).

    Parameters
    ----------
    pair : RattlePair
        The gear pair.
    driving_acceleration : callable
        ``θ1''(t)`` [rad/s²] of the driving gear (see :func:`solve_ode` for breakpoints and
        ``max_frequency``).
    t_span : (float, float)
        Start and end time [s].
    y0 : (float, float), optional
        Initial ``(q [m], q' [m/s])``.
    method : str, optional
        One of :data:`ODE_METHODS`.
    rtol, atol, t_eval, max_step, contact_step_fraction, max_switches : optional
        As in :func:`solve_ode`.
    locate_switches : bool, optional
        Must be True: integrating the non-smooth right-hand side straight through the switches
        is the benchmark baseline of ``benchmarks/bench_pair.py`` (``solve_naive``), not a solver.

    Returns
    -------
    Solution
        As :func:`solve_ode`.

    Raises
    ------
    ParameterError, SolverError
        As :func:`solve_ode` (and ``pair`` not a RattlePair, or ``locate_switches`` not True).
    """
    if not isinstance(pair, RattlePair):
        raise ParameterError("pair", pair, "a RattlePair")
    as_drive(driving_acceleration)
    if locate_switches is not True:
        raise ParameterError(
            "locate_switches", locate_switches, "True (the naive run is benchmarks/bench_pair.py's solve_naive)"
        )
    return solve_ode(
        RattleProblem(pair, driving_acceleration, t_span, y0),
        method=method,
        t_eval=t_eval,
        rtol=rtol,
        atol=atol,
        max_step=max_step,
        contact_step_fraction=contact_step_fraction,
        max_switches=max_switches,
    )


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
