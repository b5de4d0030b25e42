"""Simulation of the full coupled model (every unladen pair with its backlash inside the torsional
model, Zhao 2002, eq 2.12) with located contact switches and restarts.

The model (:class:`rattle.models.full.FullDynamics`) is a gap system of the one event-restart integrator
:func:`rattle.solvers.piecewise.integrate_piecewise` shared with the rattle SDOF: one smooth law per
contact regime, every switch of every pair with ``b > 0`` located on the dense output, the restart
boundary guarded against round-off (the gap ``r θ_d - r ψ`` is a difference of metre-sized values), missed
excursions recovered from the extrema of the gaps, and a failed bracket never escaping as a raw error.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from rattle.conventions import COAST, DRIVE, FREE
from rattle.errors import ParameterError
from rattle.models.full import FullDynamics, FullModel, build_full
from rattle.perturb import mechanical_scale, perturb_state
from rattle.simulation.baseline import chain_potential, check_output_times, check_solver_args, energy_balance
from rattle.solution import Solution
from rattle.solvers.piecewise import IMPLICIT, PiecewiseResult, integrate_piecewise
from rattle.transmission.spec import Transmission

#: Methods that get the analytic Jacobian of the current contact regime.
IMPLICIT_METHODS = IMPLICIT


#: Consecutive zero-length segments tolerated before declaring contact chattering.
MAX_ZERO_SEGMENTS = 50


def initial_regime(q: np.ndarray, b: np.ndarray) -> tuple[int, ...]:
    """Contact region of every pair from its gap ``q`` [m] and half backlash ``b`` [m].

    ``b = 0`` gives +1 (the linear law ``k q + c q'`` everywhere: one region, no switches).
    """
    reg = []
    for qj, bj in zip(q, b, strict=True):
        if bj == 0.0:
            reg.append(DRIVE)  # linear law k q + c q' everywhere: one region, no switches
        else:
            reg.append(DRIVE if qj > bj else COAST if qj < -bj else FREE)
    return tuple(reg)


def _integrate(sys: Any, y0: np.ndarray, reg0: tuple[int, ...], t0: float, t1: float, t_eval: np.ndarray | None,
               method: str, rtol: float, atol: Any, max_step: float, max_events: int,
               labels: Any = None) -> PiecewiseResult:
    b = np.asarray(sys.b, dtype=float)
    return integrate_piecewise(sys, (t0, t1), y0, reg0, method=method, rtol=rtol, atol=atol, t_eval=t_eval,
                               max_step=max_step, tracked=b > 0.0, labels=labels, max_switches=max_events,
                               max_zero_segments=MAX_ZERO_SEGMENTS)


def integrate_contacts(
    sys: Any,
    y0: np.ndarray,
    reg0: tuple[int, ...],
    t0: float,
    t1: float,
    t_eval: np.ndarray | None,
    method: str,
    rtol: float,
    atol: Any,
    max_step: float,
    max_events: int,
) -> dict[str, Any]:
    """Integrate region by region, restarting at every contact switch: the old dictionary interface.

    A thin adapter of :func:`rattle.solvers.piecewise.integrate_piecewise` for a gap system ``sys``
    (``b``, ``fun(regime)``, ``jac(regime)``, ``gaps(y)``; pairs with ``b = 0`` are not tracked).

    Returns
    -------
    dict
        ``t`` [s], ``y``, ``regime`` (float, +1/0/-1 per gap), ``events`` (ContactEvent, ``pair`` from
        ``sys.pair_ids`` when it has them), ``event_pairs`` (gap index of each event), ``n_segments``,
        ``nlu`` and ``stats`` (all counters of the integrator).
    """
    res = _integrate(sys, np.asarray(y0, dtype=float), reg0, t0, t1, t_eval, method, rtol, atol, max_step,
                     max_events, getattr(sys, "pair_ids", None))
    return {"t": res.t, "y": res.y, "regime": res.regime.astype(float), "events": res.events,
            "event_pairs": res.event_gaps, "n_segments": res.stats["n_segments"], "nlu": res.stats["nlu"],
            "stats": res.stats}


def check_common(max_step: float, max_events: int) -> None:
    if isinstance(max_step, bool) or not isinstance(max_step, int | float) or not max_step > 0:
        raise ParameterError("max_step", max_step, "a real > 0 s (inf allowed)")
    if isinstance(max_events, bool) or not isinstance(max_events, int) or max_events < 1:
        raise ParameterError("max_events", max_events, "an integer >= 1")


# ------------------------------------------------------------------------------------------ simulate
def simulate_full_model(
    model: FullModel,
    t_span: tuple[float, float],
    t_eval: ArrayLike | None = None,
    method: str = "LSODA",
    rtol: float = 1e-7,
    atol: float | None = None,
    max_step: float = 1e-4,
    initial: str | None = None,
    q0: ArrayLike | None = None,
    y0: ArrayLike | None = None,
    max_events: int = 1_000_000,
) -> Solution:
    """Integrate a :class:`FullModel` with contact events and restarts.

    Parameters
    ----------
    model : FullModel
        From :func:`build_full`.
    t_span : (float, float)
        [s].
    t_eval : array_like, optional
        Output times [s]; default every solver step (and every switch).
    method : {"LSODA", "Radau", "BDF", "RK45", "DOP853"}
        ``solve_ivp`` method; the implicit ones get the analytic Jacobian of the current contact
        region.  LSODA (default) was fastest here: about 4x Radau, whose per-step overhead dominates
        with the short steps that contacts force.
    rtol : float
        Relative tolerance.
    atol : float, optional
        Absolute tolerance; default 1e-10 rad (angles), 1e-8 rad/s (speeds).
    max_step : float
        Largest step [s]; keeps a step shorter than a contact (~3e-4 s), so that an excursion hidden
        inside one step shows as an extremum of its gap beyond the flank and is recovered.
    initial : {"equilibrium", "windup", "rest"}, optional
        Initial state (:meth:`FullModel.initial_state`); default the transmission's
        ``excitation.initial_state``.
    q0 : float or array_like, optional
        Initial gaps [m] (default: :meth:`FullModel.static_gap`, except 0 for ``"rest"``).
    y0 : array_like, optional
        Physical initial state ``[theta, psi, theta', psi']`` (overrides ``initial``/``q0``).
    max_events : int
        Safety cap on the number of contact switches.

    Returns
    -------
    Solution
        ``y = [theta, psi, theta', psi']`` physical [rad, rad/s]; ``events`` = every contact switch of
        every pair, time-ordered, each with ``ContactEvent.pair`` its pair id (also in
        ``stats["event_pairs"]``); ``stats`` also ``n_switches``, ``n_segments``, ``n_recovered``; ``extras``:
        ``alpha`` (accelerations from the EOM) [rad/s²], ``q`` [m], ``dq`` [m/s], ``contact_force`` [N],
        ``regime`` (+1 drive, 0 free, -1 coast), ``engine_torque``, ``clutch_windup``, ``clutch_torque``,
        ``mesh_force`` (laden, [N]).
    """
    if not isinstance(model, FullModel):
        raise ParameterError("model", type(model).__name__, "a FullModel from build_full")
    t0, t1 = check_solver_args(t_span, method, rtol, atol)
    te = check_output_times(t_eval, t0, t1)
    check_common(max_step, max_events)
    sys = FullDynamics(model)
    base = model.baseline
    nb, p, N = base.n_dof, sys.p, sys.N
    if y0 is None:
        y_phys = model.initial_state(initial, q0)
    else:
        y_phys = np.asarray(y0, dtype=float)
        if y_phys.shape != (2 * (nb + p),) or not np.all(np.isfinite(y_phys)):
            raise ParameterError("y0", f"array of shape {y_phys.shape}", f"finite, shape ({2 * (nb + p)},)")
    y_phys = perturb_state(y_phys, mechanical_scale(y_phys, nb + p))
    x0 = np.concatenate([base.to_coordinates(y_phys[:nb]), y_phys[nb:nb + p]])
    v0 = np.concatenate([base.to_coordinates(y_phys[nb + p:2 * nb + p]), y_phys[2 * nb + p:]])
    yx = np.concatenate([x0, v0])
    q_init, _ = sys.gaps(yx)
    reg0 = initial_regime(q_init, sys.b)
    atol_v = np.concatenate([np.full(N, 1e-10), np.full(N, 1e-8)]) if atol is None else atol
    start = time.perf_counter()
    res = _integrate(sys, yx, reg0, t0, t1, te, method, rtol, atol_v, max_step, max_events, model.pairs)
    wall = time.perf_counter() - start
    return _full_solution(model, sys, res, method, wall)


def _full_solution(model: FullModel, sys: FullDynamics, res: PiecewiseResult, method: str, wall: float) -> Solution:
    base = model.baseline
    T = base.basis
    m, N = sys.m, sys.N
    t, y, regime = res.t, res.y, res.regime.astype(float)
    x, v = y[:, :N], y[:, N:]
    acc = sys.accel_many(t, x, v, regime)
    theta = np.hstack([x[:, :m] @ T.T, x[:, m:]])
    omega = np.hstack([v[:, :m] @ T.T, v[:, m:]])
    alpha = np.hstack([acc[:, :m] @ T.T, acc[:, m:]])
    q, dq = x @ sys.H.T, v @ sys.H.T
    force = np.zeros_like(q)
    for j, law in enumerate(model.contacts):
        for side in (DRIVE, COAST):
            sel = regime[:, j] == side
            force[sel, j] = law.stiffness * (q[sel, j] - side * law.half_backlash) + law.damping * dq[sel, j]
    windup = theta[:, base.engine_dof] - theta[:, base.hub_dof]
    qm = theta[:, :base.n_dof] @ base.mesh_vector
    if base.laden.variation is not None:
        kk = np.asarray(base.laden.variation.at_angle(theta[:, base.laden.dof_driving]), dtype=float)
    else:
        kk = np.full(t.shape, base.laden.stiffness)
    extras = {
        "alpha": alpha,
        "q": q,
        "dq": dq,
        "contact_force": force,
        "regime": regime,
        "engine_torque": base.engine_torque.torque(t),
        "clutch_windup": windup,
        "clutch_torque": np.asarray(base.clutch.torque(windup), dtype=float),
        "mesh_force": kk * qm,
    }
    pairs = model.pairs
    events = tuple(res.events)  # in time order, each with ContactEvent.pair = its pair id
    ev_pairs = tuple(pairs[j] for j in res.event_gaps)
    st = res.stats
    stats = {"nfev": sys.nfev, "njev": sys.njev, "nlu": st["nlu"], "n_steps": st["n_steps"],
             "n_segments": st["n_segments"], "n_recovered": st["n_recovered"], "n_switches": len(events),
             "n_events": len(events), "event_pairs": ev_pairs, "wall_time": wall, "method": method,
             "pairs": pairs, "dof_names": model.dof_names}
    return Solution(t=t, y=np.hstack([theta, omega]), events=events, solver=method, stats=stats, extras=extras)


def simulate_full(
    transmission: Transmission,
    speed: int,
    pairs: tuple[int, ...] | None = None,
    t_span: tuple[float, float] = (0.0, 1.0),
    t_eval: ArrayLike | None = None,
    shafts: str = "rigid",
    n_modes: int | None = 3,
    mesh: str = "constant",
    **kwargs: Any,
) -> Solution:
    """Build and integrate the full coupled model of one speed (see :func:`simulate_full_model`).

    Parameters
    ----------
    transmission, speed, pairs, shafts, n_modes, mesh
        The model, as in :func:`build_full` (``pairs``: the unladen pairs with their own DOF, default all).
    t_span : (float, float)
        [s].
    t_eval : array_like, optional
        Output times [s].
    **kwargs
        Passed to :func:`simulate_full_model` (``method``, ``rtol``, ``atol``, ``max_step``, ``initial``,
        ``q0``, ``y0``, ``max_events``).

    Returns
    -------
    Solution

    Examples
    --------
    >>> from rattle.transmission import load_transmission
    >>> sol = simulate_full(load_transmission(), 1, pairs=(2,), t_span=(0.0, 0.02))
    >>> sol.y.shape[1]   # (3 baseline + 1 loose) angles and speeds
    8
    """
    model = build_full(transmission, speed, pairs, shafts, n_modes, mesh)
    return simulate_full_model(model, t_span, t_eval, **kwargs)


def full_energy(model: FullModel, solution: Solution) -> dict[str, np.ndarray]:
    """Energy bookkeeping of a full-model run (see :func:`rattle.simulation.baseline.energy_terms`).

    Potential energy includes the contact springs ``k (|q| - b)^2 / 2`` while in contact.

    Parameters
    ----------
    model : FullModel
    solution : Solution
        From :func:`simulate_full_model` on ``model``.

    Returns
    -------
    dict of ndarray, shape (n_t,)
        ``kinetic``, ``potential``, cumulative ``input``, ``load_work``, ``dissipated`` (baseline damping
        plus contact damping) and ``residual`` [J].
    """
    base = model.baseline
    nb, n = base.n_dof, model.n_dof
    th, om = solution.y[:, :n], solution.y[:, n:2 * n]
    kin = 0.5 * np.einsum("ti,ij,tj->t", om, model.M, om)
    pot = chain_potential(base, th[:, :nb])
    q, dq, reg = solution.extras["q"], solution.extras["dq"], solution.extras["regime"]
    p_contact = np.zeros_like(kin)
    for j, c in enumerate(model.contacts):
        on = reg[:, j] != FREE
        pot = pot + np.where(on, 0.5 * c.stiffness * (q[:, j] - reg[:, j] * c.half_backlash) ** 2, 0.0)
        p_contact = p_contact + np.where(on, c.damping * dq[:, j] ** 2, 0.0)
    load = np.concatenate([base.load, [-g.drag_torque for g in model.gears]])
    p_in = base.engine_torque.torque(solution.t) * om[:, base.engine_dof]
    p_load = om @ load
    p_diss = np.einsum("ti,ij,tj->t", om[:, :nb], base.C, om[:, :nb]) + p_contact
    return energy_balance(solution.t, kin, pot, p_in, p_load, p_diss)

