"""Simulation of the baseline (laden) torsional model with a stiff SciPy solver, and what the rattle
SDOFs need from it: the motion of each driving gear (Zhao 2002, §2.3, §4.2)."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from numbers import Real
from typing import Any

import numpy as np
from numpy.typing import ArrayLike
from scipy.integrate import cumulative_trapezoid, solve_ivp
from scipy.interpolate import CubicHermiteSpline, CubicSpline

from rattle._validate import MAX_SAMPLES, check_choice, check_count, check_positive
from rattle.errors import ParameterError, SolverError
from rattle.models.baseline import BaselineDynamics, BaselineModel, PiecewiseLinearLaw
from rattle.perturb import mechanical_scale, perturb_state
from rattle.solution import Solution

#: Solvers accepted by :func:`simulate_baseline` and :mod:`rattle.simulation.full` (SciPy ``solve_ivp`` names).
METHODS = ("LSODA", "Radau", "BDF", "RK45", "DOP853")


@dataclass(frozen=True, eq=False)
class DrivingGearMotion:
    """Motion of the driving member of one unladen pair: the input of its rattle SDOF.

    Attributes
    ----------
    pair : int
        Pair id.
    dof_name : str
        Baseline DOF of the driving station.
    t : ndarray, shape (n_t,)
        Times [s].
    theta, omega, alpha : ndarray, shape (n_t,)
        Angle [rad], speed [rad/s], acceleration [rad/s²] (from the equations of motion).
    rb_driving, rb_driven : float
        Base radii [m].
    driven_inertia : float
        Loose-gear inertia [kg·m²].
    backlash, drag_torque, stiffness, damping : float
        ``b`` [m], ``tau_d`` [N·m], mean stiffness [N/m], contact damping [N·s/m].
    teeth_driving : int
        Teeth of the driving member.
    """

    pair: int
    dof_name: str
    t: np.ndarray
    theta: np.ndarray
    omega: np.ndarray
    alpha: np.ndarray
    rb_driving: float
    rb_driven: float
    driven_inertia: float
    backlash: float
    drag_torque: float
    stiffness: float
    damping: float
    teeth_driving: int

    def __post_init__(self) -> None:
        object.__setattr__(self, "_angle", CubicHermiteSpline(self.t, self.theta, self.omega))
        object.__setattr__(self, "_speed", CubicHermiteSpline(self.t, self.omega, self.alpha))
        object.__setattr__(self, "_accel", CubicSpline(self.t, self.alpha))

    def angle(self, t: ArrayLike) -> np.ndarray:
        """Driving angle [rad] at ``t`` [s] (cubic Hermite in angle and speed)."""
        return self._angle(t)  # type: ignore[attr-defined]

    def velocity(self, t: ArrayLike) -> np.ndarray:
        """Driving speed [rad/s] at ``t`` [s] (cubic Hermite in speed and acceleration)."""
        return self._speed(t)  # type: ignore[attr-defined]

    def acceleration(self, t: ArrayLike) -> np.ndarray:
        """Driving acceleration [rad/s²] at ``t`` [s] (cubic spline of the EOM values)."""
        return self._accel(t)  # type: ignore[attr-defined]

    @property
    def effective_mass(self) -> float:
        """``m_e = I_driven / r_b,driven^2`` [kg]."""
        return self.driven_inertia / self.rb_driven**2

    def excitation(self, t: ArrayLike) -> np.ndarray:
        """Right-hand side of the rattle SDOF ``m_e r_b,driving theta'' + tau_d / r_b,driven`` [N]."""
        return self.effective_mass * self.rb_driving * self.acceleration(t) + self.drag_torque / self.rb_driven


def check_solver_args(t_span: Any, method: str, rtol: float, atol: float | None) -> tuple[float, float]:
    try:
        t0, t1 = (float(x) for x in t_span)
    except (TypeError, ValueError):
        raise ParameterError("t_span", t_span, "a pair (t0, t1) of reals [s] with t1 > t0") from None
    if not (math.isfinite(t0) and math.isfinite(t1) and t1 > t0):
        raise ParameterError("t_span", t_span, "a pair (t0, t1) of reals [s] with t1 > t0")
    check_choice("method", method, METHODS)
    check_positive("rtol", rtol)
    if atol is not None:
        check_positive("atol", atol)
    return t0, t1


def check_max_step(max_step: Any) -> float:
    """``max_step`` as a float > 0 s (``inf`` allowed), else ParameterError."""
    if isinstance(max_step, bool) or not isinstance(max_step, Real) or not float(max_step) > 0.0:
        raise ParameterError("max_step", max_step, "a real > 0 s (inf allowed)")
    return float(max_step)


def check_output_times(t_eval: ArrayLike | None, t0: float, t1: float) -> np.ndarray | None:
    """Output times: a non-empty, strictly increasing array within ``[t0, t1]``, at most MAX_SAMPLES long."""
    if t_eval is None:
        return None
    check_count("t_eval", f"{np.size(t_eval)} times", np.size(t_eval), MAX_SAMPLES, "output times")
    te = np.asarray(t_eval, dtype=float)
    if te.ndim != 1 or te.size == 0 or not np.all(np.isfinite(te)) or np.any(np.diff(te) <= 0) \
            or te[0] < t0 or te[-1] > t1:
        raise ParameterError("t_eval", f"array of shape {te.shape}",
                             f"a non-empty increasing 1-D array within t_span [{t0:g}, {t1:g}] s")
    return te


def simulate_baseline(
    model: BaselineModel,
    t_span: tuple[float, float],
    t_eval: ArrayLike | None = None,
    method: str = "Radau",
    rtol: float = 1e-8,
    atol: float | None = None,
    initial: str | None = None,
    y0: ArrayLike | None = None,
    max_step: float = math.inf,
) -> Solution:
    """Integrate the baseline with a stiff SciPy solver.

    Parameters
    ----------
    model : BaselineModel
        From :func:`build_baseline`.
    t_span : (float, float)
        Start and end times [s].
    t_eval : array_like, optional
        Output times [s]; default the solver's steps.
    method : {"Radau", "LSODA", "BDF", "RK45", "DOP853"}
        ``solve_ivp`` method (analytic Jacobian supplied to the implicit ones).  Radau is the default:
        BDF's higher orders are poorly stable for the lightly damped modes (tens of times slower
        here) and LSODA is slower on the reduced flexible model.
    rtol : float
        Relative tolerance.
    atol : float, optional
        Absolute tolerance on ``[z, z']`` [rad, rad/s]; default ``1e-10`` (angles) and ``1e-8`` (speeds).
    initial : {"equilibrium", "windup", "rest"}, optional
        Initial state (see :meth:`BaselineModel.initial_state`; default the transmission's
        ``excitation.initial_state``); ignored if ``y0`` given.
    y0 : array_like, shape (2 n_dof,), optional
        Physical initial state ``[theta, theta']`` [rad, rad/s] (projected on the basis when reduced).
    max_step : float
        Largest step [s].

    Returns
    -------
    Solution
        ``y = [theta, theta']`` physical, shape (n_t, 2 n_dof).  ``extras``: ``alpha`` (n_t, n_dof)
        accelerations from the equations of motion [rad/s²]; ``engine_torque`` [N·m];
        ``clutch_windup`` [rad]; ``clutch_torque`` [N·m]; ``mesh_deflection`` [m] and ``mesh_force`` [N]
        of the laden pair; ``mesh_stiffness`` [N/m]; when reduced also ``z``, ``dz``.

    Raises
    ------
    SolverError
        If the integration fails.
    """
    if not isinstance(model, BaselineModel):
        raise ParameterError("model", type(model).__name__, "a BaselineModel from build_baseline")
    t0, t1 = check_solver_args(t_span, method, rtol, atol)
    te = check_output_times(t_eval, t0, t1)
    max_step = check_max_step(max_step)
    dyn = BaselineDynamics(model)
    m = dyn.m
    n = model.n_dof
    if y0 is None:
        y_phys = model.initial_state(initial)
    else:
        y_phys = np.asarray(y0, dtype=float)
        if y_phys.shape != (2 * n,) or not np.all(np.isfinite(y_phys)):
            raise ParameterError("y0", f"array of shape {y_phys.shape}", f"finite, shape ({2 * n},)")
    y_phys = perturb_state(y_phys, mechanical_scale(y_phys, n))
    yz = np.concatenate([model.to_coordinates(y_phys[:n]), model.to_coordinates(y_phys[n:])])
    if atol is None:
        atol_v = np.concatenate([np.full(m, 1e-10), np.full(m, 1e-8)])
    else:
        atol_v = atol
    start = time.perf_counter()
    jac = dyn.jac if method in ("LSODA", "Radau", "BDF") else None
    sol = solve_ivp(dyn.fun, (t0, t1), yz, method=method, t_eval=te, jac=jac, rtol=rtol, atol=atol_v,
                    max_step=max_step)
    wall = time.perf_counter() - start
    if sol.status < 0:
        raise SolverError(f"baseline integration failed: {sol.message}",
                          {"t": float(sol.t[-1]) if sol.t.size else t0, "method": method})
    return _baseline_solution(model, dyn, sol.t, sol.y.T, method,
                              {"nfev": int(sol.nfev), "njev": int(sol.njev), "nlu": int(sol.nlu),
                               "n_steps": int(sol.t.size), "wall_time": wall, "message": sol.message})


def _baseline_solution(model: BaselineModel, dyn: BaselineDynamics, t: np.ndarray, yz: np.ndarray, method: str,
                       stats: dict[str, Any]) -> Solution:
    m = dyn.m
    T = model.basis
    z, v = yz[:, :m], yz[:, m:]
    acc = dyn.accel_many(t, z, v)
    theta, omega, alpha = z @ T.T, v @ T.T, acc @ T.T
    windup = theta[:, model.engine_dof] - theta[:, model.hub_dof]
    q = theta @ model.mesh_vector
    if model.laden.variation is not None:
        kk = np.asarray(model.laden.variation.at_angle(theta[:, model.laden.dof_driving]), dtype=float)
    else:
        kk = np.full(t.shape, model.laden.stiffness)
    extras = {
        "alpha": alpha,
        "engine_torque": model.engine_torque.torque(t),
        "clutch_windup": windup,
        "clutch_torque": np.asarray(model.clutch.torque(windup), dtype=float),
        "mesh_deflection": q,
        "mesh_stiffness": kk,
        "mesh_force": kk * q,
    }
    if model.reduced:
        extras["z"] = z
        extras["dz"] = v
    stats = dict(stats)
    stats["coordinates"] = model.coordinate_names
    return Solution(t=t, y=np.hstack([theta, omega]), solver=method, stats=stats, extras=extras)


def driving_gear_motion(solution: Solution, model: BaselineModel, pair: int) -> DrivingGearMotion:
    """Driving-member motion of an unladen pair from a baseline solution (input of its rattle SDOF).

    Parameters
    ----------
    solution : Solution
        From :func:`simulate_baseline` on ``model`` (use a fine, uniform ``t_eval``).
    model : BaselineModel
        The model that produced it.
    pair : int
        An unladen pair of the model's speed.

    Returns
    -------
    DrivingGearMotion
        Arrays ``theta`` [rad], ``omega`` [rad/s], ``alpha`` [rad/s²] at ``solution.t`` plus
        interpolating callables ``angle(t)``, ``velocity(t)``, ``acceleration(t)``, and the pair data.
    """
    d = model.driver(pair)
    n = model.n_dof
    if solution.y.shape[1] < 2 * n or "alpha" not in solution.extras:
        raise ParameterError("solution", f"y of shape {solution.y.shape}",
                             f"a simulate_baseline result of this model ({2 * n} state columns and 'alpha')")
    if solution.t.size < 4:
        raise ParameterError("solution.t", solution.t.size, ">= 4 output times (use t_eval)")
    return DrivingGearMotion(
        pair=d.pair, dof_name=d.dof_name, t=solution.t, theta=solution.y[:, d.dof], omega=solution.y[:, n + d.dof],
        alpha=solution.extras["alpha"][:, d.dof], rb_driving=d.rb_driving, rb_driven=d.rb_driven,
        driven_inertia=d.driven_inertia, backlash=d.backlash, drag_torque=d.drag_torque, stiffness=d.stiffness,
        damping=d.damping, teeth_driving=d.teeth_driving,
    )


def energy_terms(model: BaselineModel, solution: Solution) -> dict[str, np.ndarray]:
    """Energy bookkeeping of a baseline run (constant laden mesh is exactly conservative).

    ``kinetic + potential - (kinetic + potential)(t0) = input - dissipated + load_work`` up to the
    quadrature error of the sampled powers (trapezoid on ``solution.t``).

    Parameters
    ----------
    model : BaselineModel
    solution : Solution
        From :func:`simulate_baseline` on ``model``.

    Returns
    -------
    dict of ndarray, shape (n_t,)
        ``kinetic``, ``potential`` (shafts, mesh at its mean stiffness, clutch) [J]; cumulative
        ``input`` (engine), ``load_work`` (road load and drag, negative), ``dissipated`` [J];
        ``residual`` [J] (zero for an exact solution); with a time-varying mesh the
        parametric work of ``k(phi) - kbar`` is in ``parametric`` and in the balance.
    """
    n = model.n_dof
    th, om = solution.y[:, :n], solution.y[:, n:2 * n]
    kin = 0.5 * np.einsum("ti,ij,tj->t", om, model.M, om)
    pot = chain_potential(model, th)
    p_in = model.engine_torque.torque(solution.t) * om[:, model.engine_dof]
    p_load = om @ model.load
    p_diss = np.einsum("ti,ij,tj->t", om, model.C, om)
    p_par = None
    if model.laden.variation is not None:
        g = model.mesh_vector
        q, dq = th @ g, om @ g
        dk = np.asarray(model.laden.variation.at_angle(th[:, model.laden.dof_driving])) - model.laden.stiffness
        p_par = -dk * q * dq
    return energy_balance(solution.t, kin, pot, p_in, p_load, p_diss, p_par)


def chain_potential(model: BaselineModel, theta: np.ndarray) -> np.ndarray:
    """Potential energy [J] of the baseline's springs at the angles ``theta`` [rad], shape (n_t, n_dof):
    shafts and the laden mesh at its mean stiffness (``θᵀKθ/2``) plus the clutch damper's wind-up energy."""
    law = PiecewiseLinearLaw(model.clutch)
    pot = 0.5 * np.einsum("ti,ij,tj->t", theta, model.K, theta)
    windup = theta[:, model.engine_dof] - theta[:, model.hub_dof]
    return pot + np.array([law.energy(float(d)) for d in windup])


def energy_balance(t: np.ndarray, kinetic: np.ndarray, potential: np.ndarray, p_in: np.ndarray,
                   p_load: np.ndarray, p_diss: np.ndarray, p_parametric: np.ndarray | None = None,
                   ) -> dict[str, np.ndarray]:
    """The energy balance of a run from its energies [J] and powers [W] sampled at ``t`` [s].

    Returns ``kinetic``, ``potential`` and the cumulative (trapezoid) ``input``, ``load_work``,
    ``dissipated`` and, when ``p_parametric`` is given, ``parametric`` [J], with ``residual =
    ΔE - input - load_work + dissipated - parametric`` [J] (zero for an exact solution).
    """
    out = {
        "kinetic": kinetic,
        "potential": potential,
        "input": cumulative_trapezoid(p_in, t, initial=0.0),
        "load_work": cumulative_trapezoid(p_load, t, initial=0.0),
        "dissipated": cumulative_trapezoid(p_diss, t, initial=0.0),
    }
    par = np.zeros_like(kinetic)
    if p_parametric is not None:
        par = cumulative_trapezoid(p_parametric, t, initial=0.0)
        out["parametric"] = par
    e = kinetic + potential
    out["residual"] = e - e[0] - out["input"] - out["load_work"] + out["dissipated"] - par
    return out

