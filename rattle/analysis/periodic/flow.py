"""Exact flow of the piecewise-linear oscillator and its state-transition matrix, segment by segment.

Inside region ``r`` the equation ``m x'' + C_r x' + K_r x = F0_r + F_a cos(Ω t + φ)`` has the closed-form
solution ``z(t) = E(t - t_a) (z_a - p(t_a)) + p(t)``: a particular part ``p`` (constant, ramp or parabola
plus one harmonic) and the matrix exponential ``E(τ) = exp(A_r τ) = e^{sτ} [cosh(qτ) I + sinh(qτ)/q (A_r - s I)]``
with ``s = -C_r/(2m)`` and ``q² = s² - K_r/m`` (trigonometric for ``q² < 0``, ``τ`` for ``q² = 0``).

Switches ``x = ±b`` are located by :mod:`.segments` (grid scan of ``x, x', x''`` and Brent's method);
a tangential touch (grazing) does not switch.  At a switch the state is put exactly on the boundary and the
state-transition matrix is multiplied by the saltation matrix ``S = I + (F⁺ - F⁻) nᵀ / (nᵀ F⁻)`` with
``n = (1, 0)``, i.e. ``[[1, 0], [(a⁺ - a⁻)/x', 1]] = [[1, 0], [-c_c (|r⁺| - |r⁻|)/m, 1]]``: ``∓c_c/m`` on
entering/leaving contact for contact-only damping (the rattle pair), ``I`` when the force is continuous
(Kahraman-Singh: global damping).

Units: those of the :class:`~rattle.analysis.periodic.problem.PWLProblem` (SI for a gear pair; nondimensional for KS).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from rattle.components.contact import state_region
from rattle.errors import SolverError
from rattle.perturb import perturb_state
from rattle.solution import ContactEvent

from .problem import PWLProblem
from .segments import Segment, next_switch, regions, transition

__all__ = ["FlowResult", "initial_region", "integrate", "march", "period_map"]


def initial_region(problem: PWLProblem, x: float, v: float, t: float = 0.0) -> int:
    """Region of the state ``(x, v)`` at ``t``; on a boundary by the sign of ``v`` (of ``x''`` if ``v = 0``)."""
    b = problem.half_backlash
    if b == 0.0:
        return 1
    region = state_region(x, v, b)
    if region is None and v == 0.0:  # at rest on a flank: the acceleration decides
        side = 1 if x > 0.0 else -1
        region = state_region(x, float(problem.acceleration(t, x, v, side)), b)
    return 0 if region is None else region


@dataclass
class FlowResult:
    """One integration of the exact flow from ``t0`` to ``t1``.

    Attributes
    ----------
    z : ndarray, shape (2,)
        Final state ``(x, x')`` [m, m/s].
    monodromy : ndarray, shape (2, 2)
        State-transition matrix ``∂z(t1)/∂z(t0)`` including saltation matrices (``None`` if not asked).
    events : list of rattle.ContactEvent
        Switches in time order (``side`` ±1, ``entered`` True for an impact, ``velocity`` [m/s]).
    segments : list of (t_a, region, x_a, v_a, t_b)
        The pieces of the trajectory (for dense output).
    near_misses : list of (t, g, level)
        Local extrema of ``x`` that approached a boundary ``level`` without crossing it, ``g >= 0`` its
        distance [m] (a grazing has ``g = 0``).
    trace_integral : float
        ``∫ tr(∂F/∂z) dt = -Σ C_r τ_r / m`` [-] (Liouville: ``det monodromy = exp(trace_integral)``).
    """

    z: np.ndarray
    monodromy: np.ndarray | None
    events: list[ContactEvent] = field(default_factory=list)
    segments: list[tuple[float, int, float, float, float]] = field(default_factory=list)
    near_misses: list[tuple[float, float, float]] = field(default_factory=list)
    trace_integral: float = 0.0


def integrate(problem: PWLProblem, z0: np.ndarray, t0: float, t1: float, *, monodromy: bool = True,
              max_switches: int = 100_000) -> FlowResult:
    """Exact response from ``z0 = (x, x')`` at ``t0`` to ``t1`` [s] with the state-transition matrix.

    Parameters
    ----------
    problem : PWLProblem
        The model.
    z0 : ndarray, shape (2,)
        Initial state [m, m/s].
    t0, t1 : float
        Start and end times [s], ``t1 >= t0``.
    monodromy : bool
        Also accumulate ``∂z(t1)/∂z(t0)`` (with saltation).
    max_switches : int
        Safety limit; more switches raise :class:`rattle.SolverError`.

    Returns
    -------
    FlowResult
    """
    regs = regions(problem)
    b = problem.half_backlash
    x, v = float(z0[0]), float(z0[1])
    region = initial_region(problem, x, v, t0)
    t = float(t0)
    phi = np.eye(2) if monodromy else None
    out = FlowResult(z=np.empty(2), monodromy=None)
    xtol = 1e-15 / problem.reference_frequency
    cc_m = problem.contact_damping / problem.mass
    trace = 0.0
    while True:
        R = regs[region]
        try:
            seg = Segment(R, t, x, v)
            sw = next_switch(seg, t1 - t, xtol, out.near_misses)
            tau = (t1 - t) if sw is None else sw[0]
            x_new, v_new = seg.at(tau)
        except (ValueError, ArithmeticError) as exc:  # a non-finite state or a lost bracket: no garbage out
            raise SolverError(f"exact flow failed at t = {t:g}: {exc}", {"t": t, "z": [x, v]}) from exc
        if phi is not None:
            phi = transition(R, tau) @ phi
        trace += 2.0 * R.s * tau
        out.segments.append((t, region, x, v, t + tau))
        if sw is None:
            x, v, t = x_new, v_new, t1
            break
        _, level, nxt = sw
        x, v, t = level, v_new, t + tau
        if phi is not None and cc_m != 0.0:
            phi = np.array([[1.0, 0.0], [-cc_m * (abs(nxt) - abs(region)), 1.0]]) @ phi
        side = nxt if nxt != 0 else region
        out.events.append(ContactEvent(t=t, side=side, entered=nxt != 0, velocity=v))
        if len(out.events) > max_switches:
            raise SolverError(f"more than {max_switches} contact switches on [{t0:g}, {t1:g}]",
                              {"t": t, "z": [x, v], "half_backlash": b})
        region = nxt
        if t >= t1:
            break
    if not (math.isfinite(x) and math.isfinite(v)) or (phi is not None and not np.all(np.isfinite(phi))):
        raise SolverError("exact flow produced a non-finite state (unbounded response)", {"t": t, "z": [x, v]})
    out.z = np.array([x, v])
    out.monodromy = phi
    out.trace_integral = trace
    return out


def period_map(problem: PWLProblem, z0: np.ndarray, n_periods: int = 1, t0: float = 0.0,
               monodromy: bool = True) -> FlowResult:
    """The stroboscopic map over ``n_periods`` excitation periods ``[t0, t0 + n T]`` (see :func:`integrate`)."""
    return integrate(problem, np.asarray(z0, dtype=float), t0, t0 + n_periods * problem.period, monodromy=monodromy)


def march(problem: PWLProblem, z0: np.ndarray, n_max: int, *, n_periods: int = 1, tol: float = 0.0,
          n_min: int = 0, t0: float = 0.0) -> tuple[np.ndarray, int, list[float]]:
    """March the stroboscopic map until ``|P(z) - z|`` (scaled by the state scale) is below ``tol``.

    Parameters
    ----------
    problem : PWLProblem
        The model.
    z0 : ndarray, shape (2,)
        Start state at ``t0`` [m, m/s] (perturbed once by :func:`rattle.perturb.perturb_state`, a no-op
        unless ``RATTLE_PERTURB`` is set).
    n_max : int
        Maximum number of maps (each ``n_periods`` excitation periods).
    n_periods : int
        Periods per map (``N`` of a period-``N`` orbit).
    tol : float
        Stop when the scaled change of the state over one map is below this [-]; 0 marches ``n_max``.
    n_min : int
        Do at least this many maps.
    t0 : float
        Phase of the section [s].

    Returns
    -------
    (z, n, history)
        Final state, number of maps done, scaled change per map.
    """
    sc = problem.state_scale
    z = perturb_state(z0, sc)  # RATTLE_PERTURB (off by default): marching is where round-off can decide
    hist: list[float] = []
    n = 0
    while n < n_max:
        z_new = period_map(problem, z, n_periods, t0, monodromy=False).z
        n += 1
        hist.append(float(np.max(np.abs(z_new - z) / sc)))
        z = z_new
        if n >= n_min and hist[-1] < tol:
            break
    return z, n, hist
