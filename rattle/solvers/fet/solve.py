"""Finite elements in time (FET) for ``M q'' + C q' + K q + g(t, q, q') = f(t)`` (Zhao 2002, §3.3).

Two consistent formulations, orders ``k = 1..4`` (Lagrange elements on equispaced nodes):

``form="thesis"``
    The thesis's mixed form made consistent (``A12 = +∫NᵀṄ dt``, damping on q̇,
    reaction momentum ``p̂`` at the element ends).  After condensation of ``p`` it is the
    primal form of Hamilton's law of varying action (see :mod:`rattle.solvers.fet.symbolic`)::

        ∫(δq̇ᵀM q̇ − δqᵀC q̇ − δqᵀK q − δqᵀg + δqᵀf) dt = [δqᵀ p̂]

    The state carried from element to element is ``(q, p̂)``; an IVP step solves the
    first ``k`` rows for the ``k`` new nodal values and the last row gives ``p̂`` at the
    right end.  Nodal order ``2k``; symplectic for ``C = 0``; only conditionally stable
    (``ωh`` below about 3.1 for k = 2, 3; √12 for k = 1).  This is the reproduction path.

``form="cg"``
    The continuous-Galerkin mixed form cG(k): ``q_h`` and ``v_h = M⁻¹p_h`` continuous
    ``P_k``, tests discontinuous ``P_{k-1}`` (shifted Legendre)::

        ∫ψᵀ(q̇_h − v_h) dt = 0,    ∫ψᵀ(M v̇_h + C v_h + K q_h + g − f) dt = 0

    Nodal order ``2k``, A-stable, and it conserves the energy of an undamped linear
    system (it is Gauss-Legendre collocation).  The recommended solver.

Meshes: ``mesh="aligned"`` ends an element exactly on every contact switch of the
backlash law (the switch is located inside the element, the element is cut there and
the march restarts in the new contact state), which keeps every element linear and the
order ``2k``; ``mesh="fixed"`` is the thesis's algorithm: a given mesh, Newton on each
element with the backlash load and its Jacobian integrated piecewise over the contact
sub-intervals (eqs 3.30-3.43), which limits the order to about 3.

Periodic steady states: :func:`solve_fet_periodic` assembles all elements of one
period with periodic boundary conditions and solves the sparse system by Newton
(``method="global"``, fixed mesh, eq 3.27), or shoots with the aligned march and the
monodromy (``method="shooting"``).  Floquet multipliers come from the product of the
element transfer matrices, with saltation matrices at the switches of the aligned
march; on the fixed mesh the Jacobian includes the event-time term that eq 3.41 omits,
so the transfer matrices are the exact derivatives of the discrete map.

Units: SI throughout (see :mod:`rattle.conventions`); ``y = (q [m], q' [m/s])`` for
the rattle SDOF, ``(q_1..q_n, q'_1..q'_n)`` for an ``n``-DOF linear system.

References
----------
Zhao, W. (2002), PhD thesis, U. Maryland, §3.3, eqs 3.2-3.43.
Hulme, B. L. (1972), Math. Comp. 26:415-426 (cG(k): nodal order 2k, A-stable).
Leine, R. I., Nijmeijer, H. (2004), Springer (saltation matrices).
"""


from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from rattle._validate import check_choice, check_count, check_int, check_positive, check_real, check_t_eval
from rattle.components.contact import BacklashContact
from rattle.components.drives import as_drive
from rattle.errors import ParameterError, SolverError
from rattle.models.pair import RattlePair, RattleProblem
from rattle.perturb import perturb_state
from rattle.solution import ContactEvent, Solution
from rattle.solvers.base import contract_extras, contract_stats, region_before, regions_from_events
from rattle.solvers.fet.engine import Engine
from rattle.solvers.fet.floquet import multipliers
from rattle.solvers.fet.symbolic import check_order
from rattle.solvers.fet.systems import FORMS, MESHES, BacklashOscillator, LinearSystem, Problem


# ============================================================================ checks
def _check_form(form: Any) -> str:
    return check_choice("form", form, FORMS)


def _check_span(t_span: Any) -> tuple[float, float]:
    try:
        t0, t1 = t_span
    except (TypeError, ValueError):
        raise ParameterError("t_span", t_span, "a pair (t0, t1) [s] with t1 > t0") from None
    t0, t1 = check_real("t_span[0]", t0, "s"), check_real("t_span[1]", t1, "s")
    if not t1 > t0:
        raise ParameterError("t_span", t_span, "t1 > t0 [s]")
    return t0, t1


def _check_y0(y0: Any, n: int) -> np.ndarray:
    try:
        y = np.array(y0, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ParameterError("y0", y0, f"{2 * n} finite numbers (q [m] then q' [m/s])") from None
    if y.size != 2 * n or not np.all(np.isfinite(y)):
        raise ParameterError("y0", y0, f"{2 * n} finite numbers (q [m] then q' [m/s])")
    return y


def _check_mesh(nodes: Any, t0: float | None = None, t1: float | None = None) -> np.ndarray:
    try:
        x = np.array(nodes, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ParameterError("nodes", nodes, "a 1-D array of element end times [s]") from None
    if x.size < 2 or not np.all(np.isfinite(x)) or np.any(np.diff(x) <= 0.0):
        raise ParameterError("nodes", nodes, "at least 2 finite, strictly increasing element end times [s]")
    if t0 is not None and (not math.isclose(x[0], t0, rel_tol=0, abs_tol=1e-12 * max(1, abs(t0)))
                           or not math.isclose(x[-1], t1, rel_tol=0, abs_tol=1e-12 * max(1, abs(t1)))):
        raise ParameterError("nodes", nodes, f"first node {t0:g} s and last node {t1:g} s (the time span)")
    return x


#: Largest number of elements a FET call may march or assemble (an element costs tens of µs in Python).
MAX_FET_ELEMENTS = 1_000_000


def _uniform_nodes(t0: float, t1: float, h: float | None, n_elements: int | None) -> np.ndarray:
    if n_elements is not None:
        if isinstance(n_elements, bool) or not isinstance(n_elements, int | np.integer) or n_elements < 1:
            raise ParameterError("n_elements", n_elements, "an integer >= 1")
        check_count("n_elements", n_elements, int(n_elements), MAX_FET_ELEMENTS, "elements")
        return np.linspace(t0, t1, int(n_elements) + 1)
    if h is None:
        raise ParameterError("h", h, "> 0 s (or give n_elements)")
    h = check_positive("h", h, "s")
    check_count("h", h, (t1 - t0) / h, MAX_FET_ELEMENTS, "elements", "an element length in s?")
    ne = max(1, math.ceil((t1 - t0) / h - 1e-9))
    return np.linspace(t0, t1, ne + 1)


#: Largest stable ``ω h`` of the thesis's mixed form with end momentum from the reaction (measured: a
#: unit-amplitude undamped oscillator stays bounded over 400 elements below these; √12 exactly for k = 1).
THESIS_STABILITY_LIMIT = {1: 2.0 * math.sqrt(3.0), 2: 3.1, 3: 3.1, 4: 6.2}


def _check_thesis_stability(prob: Problem, form: str, order: int, h: float, h_free: float | None = None) -> None:
    """Refuse an element length beyond the thesis form's conditional stability (it returns garbage there)."""
    if form != "thesis":
        return
    lim = THESIS_STABILITY_LIMIT[order]

    def w_max(k: np.ndarray) -> float:  # highest natural frequency [rad/s] of a stiffness
        return float(np.sqrt(np.max(np.abs(np.linalg.eigvals(prob.Minv @ k))))) if np.any(k) else 0.0

    w_free = w_max(prob.K0)
    w_contact = w_max(prob.K0 + prob.kc * np.eye(prob.n)) if prob.backlash else w_free
    for name, hh, w in (("h", h, w_contact), ("h_free", h if h_free is None else h_free, w_free)):
        if w * hh > lim:
            raise ParameterError(name, hh, f"<= {lim / w:.4g} s: the thesis form of order {order} is stable for "
                                           f"ω h <= {lim:.3g} (ω = {w:.4g} rad/s here); or use form='cg'")


# ============================================================================== API
def element_matrices(system: LinearSystem | BacklashOscillator, form: str, order: int, h: float, t: float = 0.0,
                     region: int = 0) -> dict[str, np.ndarray]:
    """The numeric element matrices the solver uses (for checks against :mod:`rattle.solvers.fet.symbolic`).

    Parameters
    ----------
    system : LinearSystem or BacklashOscillator
        The model.
    form : {"thesis", "cg"}
        Formulation.
    order : int
        Element order 1..4.
    h : float
        Element length [s].
    t : float, optional
        Element start [s] (matters for a time-varying mesh stiffness).
    region : int, optional
        Contact region (+1, 0, -1) whose linear law is used (backlash systems).

    Returns
    -------
    dict
        ``E`` (thesis: the condensed element matrix ``A_e``; cg: the 2k×2(k+1) block
        matrix) and ``W`` (load weights).
    """
    form = _check_form(form)
    order = check_order(order)
    h = check_positive("h", h, "s")
    eng = Engine(Problem(system), form, order)
    E, W = eng.matrices(int(region), float(t), h)
    return {"E": E, "W": W}


def _solution_from_march(eng: Engine, res: dict, solver: str, stats: dict, dense: bool = False) -> Solution:
    p = eng.p
    ts, ys = res["t"], res["y"]
    Y = np.array([eng.to_qv(y) for y in ys])
    if dense and res.get("dense") and res["dense"][0]:
        dt = np.concatenate([ts, *res["dense"][0]])
        dy = np.vstack([Y, *res["dense"][1]])
        order_ = np.argsort(dt, kind="stable")
        ts, Y = dt[order_], dy[order_]
    extras = {}
    if p.backlash:
        law = BacklashContact(p.kc, p.c, p.b)
        k = p.kt(ts) if p.kfun is not None else None
        extras["force"] = np.asarray(law.force(Y[:, 0], Y[:, 1], k), dtype=float).reshape(-1)
    return Solution(t=ts, y=Y, events=tuple(res["events"]), solver=solver, stats=stats, extras=extras)


def solve_fet(
    system: LinearSystem | BacklashOscillator,
    t_span: tuple[float, float],
    y0: ArrayLike,
    *,
    form: str = "cg",
    order: int = 3,
    h: float | None = None,
    h_free: float | None = None,
    n_elements: int | None = None,
    nodes: ArrayLike | None = None,
    mesh: str = "aligned",
    jacobian: str = "consistent",
    newton_tol: float = 1e-13,
    max_elements: int = 5_000_000,
    dense: bool = False,
    momentum: str = "reaction",
    stops: ArrayLike | None = None,
) -> Solution:
    """Initial-value problem by marching time finite elements, element by element.

    Parameters
    ----------
    system : LinearSystem or BacklashOscillator
        The model.
    t_span : (float, float)
        Start and end time [s].
    y0 : array_like, shape (2n,)
        Initial ``(q [m], q' [m/s])``.
    form : {"cg", "thesis"}, optional
        cG(k) mixed form (default) or the thesis's form made consistent.
    order : int, optional
        Element order ``k`` in 1..4 (nodal order 2k).
    h : float, optional
        Element length [s]; for a backlash system with ``mesh="aligned"`` the length of
        contact elements.
    h_free : float, optional
        Length of free-flight elements [s] (aligned mesh); defaults to ``h``.
    n_elements : int, optional
        Number of equal elements instead of ``h`` (fixed mesh, or linear systems).
    nodes : array_like, optional
        Explicit element end times [s] of a fixed mesh (first = t0, last = t1).
    mesh : {"aligned", "fixed"}, optional
        Elements aligned on contact switches (default) or the thesis's fixed mesh with
        piecewise integration of the backlash load.
    jacobian : {"consistent", "thesis"}, optional
        Fixed mesh only: include the event-time term of the exact Jacobian (default) or
        use eq 3.41 as printed (quasi-Newton).
    newton_tol : float, optional
        Relative Newton step tolerance (fixed mesh) [-].
    max_elements : int, optional
        Safety cap on the number of elements.
    dense : bool, optional
        Also return the interior Lagrange nodes (lower accuracy than the element ends).
    momentum : {"reaction", "condensed"}, optional
        ``form="thesis"`` only: the momentum handed to the next element is the reaction
        ``p̂`` of the last element row (consistent, order 2k), or the condensed field
        ``M q̇_h`` at the element end, a literal reading of the boundary term of eq 3.19
        (kept to show that it loses the order).
    stops : array_like, optional
        Aligned mesh: times [s] at which an element must end, so that they appear in the
        output (e.g. period boundaries for a stroboscopic map).

    Returns
    -------
    Solution
        Element end times ``t`` [s], ``y = (q, q')`` there (for ``form="thesis"`` the
        velocity is the reaction momentum over the mass, which has the nodal order 2k),
        the contact switches as events, ``extras["force"]`` [N] for backlash systems and
        ``stats`` (``n_elements``, ``n_switches``, ``n_newton``, ``wall_time`` ...).

    Raises
    ------
    ParameterError
        Bad order, non-positive ``h``, bad mesh, bad form or span.
    SolverError
        Newton failed on a fixed-mesh element (``diagnostics["residual_history"]``), or a
        contact switch could not be located.

    Examples
    --------
    >>> sys1 = LinearSystem(1.0, 0.0, 1.0)
    >>> sol = solve_fet(sys1, (0.0, np.pi), [1.0, 0.0], order=3, h=0.1)
    >>> round(float(sol.y[-1, 0]), 8)
    -1.0
    """
    form = _check_form(form)
    order = check_order(order)
    mesh = check_choice("mesh", mesh, MESHES)
    jacobian = check_choice("jacobian", jacobian, ("consistent", "thesis"))
    t0, t1 = _check_span(t_span)
    prob = Problem(system)
    y = perturb_state(_check_y0(y0, prob.n), prob.state_scale())
    eng = Engine(prob, form, order)
    momentum = check_choice("momentum", momentum, ("reaction", "condensed"))
    if momentum == "condensed" and form != "thesis":
        raise ParameterError("momentum", momentum, "'reaction' for the cg form (its momentum is a trial field)")
    eng.condensed_momentum = momentum == "condensed"
    if stops is not None:
        st = np.sort(np.array(stops, dtype=float).reshape(-1))
        if not np.all(np.isfinite(st)):
            raise ParameterError("stops", stops, "finite times [s]")
        eng.stops = st[(st > t0) & (st < t1)]
    tic = time.perf_counter()
    yi = eng.from_qv(y)
    if mesh == "aligned" and nodes is None:
        if h is None and n_elements is not None:
            h = (t1 - t0) / (_uniform_nodes(t0, t1, None, n_elements).size - 1)
        if h is None:
            raise ParameterError("h", h, "> 0 s (or give n_elements)")
        h = check_positive("h", h, "s")
        hf = check_positive("h_free", h_free, "s") if h_free is not None else h
        check_count("h", h, (t1 - t0) / min(h, hf), MAX_FET_ELEMENTS, "elements", "an element length in s?")
        _check_thesis_stability(prob, form, order, h, hf)
        res = eng.march_aligned(t0, t1, yi, h, hf, max_elements=max_elements, dense=dense)
        stats = {"n_elements": res["n_elements"], "n_cut": res["n_cut"], "n_switches": len(res["events"]),
                 "n_newton": 0, "form": form, "order": order, "mesh": "aligned"}
    else:
        if h_free is not None:
            raise ParameterError("h_free", h_free, "None on a fixed mesh (one element length)")
        nd = _check_mesh(nodes, t0, t1) if nodes is not None else _uniform_nodes(t0, t1, h, n_elements)
        _check_thesis_stability(prob, form, order, float(np.max(np.diff(nd))))
        check_positive("newton_tol", newton_tol)
        res = eng.march_fixed(nd, yi, jacobian, newton_tol)
        stats = {"n_elements": nd.size - 1, "n_switches": len(res["events"]), "n_newton": res["n_newton"],
                 "n_nonlinear_elements": res["n_nonlinear"], "form": form, "order": order, "mesh": "fixed",
                 "jacobian": jacobian}
    stats["wall_time"] = time.perf_counter() - tic
    return _solution_from_march(eng, res, f"FET-{form}({order})-{stats['mesh']}", stats, dense=dense)


def solve_fet_periodic(
    system: LinearSystem | BacklashOscillator,
    period: float,
    *,
    form: str = "cg",
    order: int = 3,
    h: float | None = None,
    h_free: float | None = None,
    n_elements: int | None = None,
    method: str = "global",
    y_guess: ArrayLike | Callable[[np.ndarray], np.ndarray] | Solution | None = None,
    t0: float = 0.0,
    jacobian: str = "consistent",
    tol: float = 1e-12,
    max_iter: int = 30,
    saltation: bool = True,
    settle_periods: int = 60,
) -> Solution:
    """Periodic steady state of a ``period``-periodic forcing, with its Floquet multipliers.

    Parameters
    ----------
    system : LinearSystem or BacklashOscillator
        The model (its forcing must have period ``period``).
    period : float
        Period ``T`` [s].
    form : {"cg", "thesis"}, optional
        Formulation.
    order : int, optional
        Element order 1..4.
    h, n_elements : optional
        Element length [s] or number of elements over the period (global method: fixed
        mesh; shooting: contact-element length as in :func:`solve_fet`).
    h_free : float, optional
        Free-flight element length [s] (shooting with aligned elements).
    method : {"global", "shooting"}, optional
        ``"global"``: all elements assembled with periodic BCs, sparse Newton (eq 3.27),
        fixed mesh with piecewise backlash integration; ``"shooting"``: Newton on the
        initial state with the aligned march and its monodromy (with saltation).
    y_guess : optional
        Initial guess: a state ``(q, q')`` at ``t0`` (shooting or global), a callable
        ``y(t)`` returning (m, 2n), or a :class:`Solution` (interpolated).  Default zero.
        Shooting usually converges from rest; the global Newton of a backlash system
        needs a guess in the basin of the orbit (from zero, free flight alone makes the
        assembled Jacobian singular), e.g. a shooting or marching solution.
    t0 : float, optional
        Start of the period [s].
    jacobian : {"consistent", "thesis"}, optional
        Global method: exact Jacobian (with event-time terms) or eq 3.41 as printed.
    tol : float, optional
        Relative Newton step tolerance [-].
    max_iter : int, optional
        Newton iteration cap.
    saltation : bool, optional
        Shooting only: apply the saltation matrices at the switches (default).  ``False``
        omits them, which is wrong where the force jumps (kept to show the effect).
    settle_periods : int, optional
        Shooting without ``y_guess``: at most this many periods marched from rest before Newton [-].

    Returns
    -------
    Solution
        One period of nodes (last = first + T), events, and in ``stats``:
        ``monodromy`` (2n×2n, in the state ``(q, q')``), ``floquet_multipliers``
        (complex, sorted by modulus), ``newton_iterations``, ``residual_history``.

    Raises
    ------
    ParameterError
        Bad input.
    SolverError
        No orbit found: Newton did not converge, or its matrix ``Φ − I`` is singular (a multiplier at 1:
        an undamped resonance, a fold, or a neutral free flight); ``diagnostics["residual_history"]``.

    Notes
    -----
    Shooting is globalised: without ``y_guess`` the state is first marched from rest over up to
    ``settle_periods`` periods (until the stroboscopic state stops moving), then Newton's step on
    ``P(y) − y = 0`` with the monodromy (saltation included) is damped by a backtracking line search on the
    scaled residual; a singular or ill-conditioned ``Φ − I`` (condition number above 1e12) stops it with a
    SolverError, never a raw ``LinAlgError`` or a diverged "orbit".

    Examples
    --------
    >>> sys1 = LinearSystem(1.0, 0.1, 1.0, forcing=lambda t: np.cos(t))
    >>> sol = solve_fet_periodic(sys1, 2 * np.pi, order=3, n_elements=20)
    >>> round(float(np.abs(sol.stats["floquet_multipliers"]).max()), 6)  # exp(-0.05 · 2π)
    0.730403
    """
    form = _check_form(form)
    order = check_order(order)
    method = check_choice("method", method, ("global", "shooting"))
    jacobian = check_choice("jacobian", jacobian, ("consistent", "thesis"))
    T = check_positive("period", period, "s")
    t0 = check_real("t0", t0, "s")
    tol = check_positive("tol", tol)
    if isinstance(max_iter, bool) or not isinstance(max_iter, int) or max_iter < 1:
        raise ParameterError("max_iter", max_iter, "an integer >= 1")
    settle_periods = check_int("settle_periods", settle_periods, 0, 100_000)
    prob = Problem(system)
    n = prob.n
    eng = Engine(prob, form, order)
    eng.saltation = bool(saltation)
    tic = time.perf_counter()
    if method == "shooting":
        if n_elements is not None and h is None:
            h = T / int(n_elements)
        if h is None:
            raise ParameterError("h", h, "> 0 s (or give n_elements)")
        h = check_positive("h", h, "s")
        hf = check_positive("h_free", h_free, "s") if h_free is not None else h
        check_count("h", h, T / min(h, hf), MAX_FET_ELEMENTS, "elements per period", "an element length in s?")
        y = perturb_state(_guess_state(y_guess, t0, n), prob.state_scale())
        yi = eng.from_qv(y)
        settle = 0
        if y_guess is None:  # march into the basin of an orbit before Newton (a start at rest may be far)
            yi, settle = _march_into_basin(eng, t0, T, yi, h, hf, n_max=settle_periods)
        try:
            res, its, hist = _damped_shooting(eng, t0, T, yi, h, hf, tol, max_iter, n)
        except SolverError as err:
            if settle or settle_periods == 0 or "lower the residual" not in str(err):
                raise
            # the guess is outside Newton's basin: march into it from there, then shoot again
            yi, settle = _march_into_basin(eng, t0, T, yi, h, hf, n_max=settle_periods)
            res, its, hist = _damped_shooting(eng, t0, T, yi, h, hf, tol, max_iter, n)
        Phi = res["monodromy"]
        stats = {"newton_iterations": its, "residual_history": hist, "n_elements": res["n_elements"],
                 "n_switches": len(res["events"]), "mesh": "aligned", "settle_periods": settle}
    else:
        if h_free is not None:
            raise ParameterError("h_free", h_free, "None for the global method (fixed mesh)")
        nodes = _uniform_nodes(t0, t0 + T, h, n_elements)
        ne = nodes.size - 1
        if ne * order < 2:
            raise ParameterError("n_elements", n_elements, "at least 2 nodes over the period")
        # initial guess on all nodes
        tn = np.concatenate([nodes[e] + (nodes[e + 1] - nodes[e]) * eng.ref["nodes"][:-1] for e in range(ne)])
        Yg = _guess_nodes(y_guess, tn, n, t0, T)
        X0 = Yg[:, :n].ravel() if form == "thesis" else Yg.ravel()
        X, Js, maps, info = eng.periodic_global(nodes, X0, jacobian, tol, max_iter)
        Phi_i = np.eye(2 * n)
        ys = []
        events = []
        for e in range(ne):
            Phi_i = eng.element_transfer(nodes[e], nodes[e + 1] - nodes[e], Js[e]) @ Phi_i
        # node states (q, internal velocity/momentum) at element ends
        for e in range(ne):
            Z = X[maps[e]]
            R, _, sw = eng.residual(nodes[e], nodes[e + 1] - nodes[e], Z, jacobian)
            if form == "thesis":
                if e == 0:
                    ys.append(np.concatenate([Z[:n], -R[:n]]))
                ys.append(np.concatenate([Z[order * n:(order + 1) * n], R[order * n:(order + 1) * n]]))
            else:
                if e == 0:
                    ys.append(np.concatenate([Z[eng.q_idx[0]], Z[eng.v_idx[0]]]))
                ys.append(np.concatenate([Z[eng.q_idx[order]], Z[eng.v_idx[order]]]))
            hh = nodes[e + 1] - nodes[e]
            for xi, is_lower, side in sw:
                if form == "thesis":
                    v = float(eng.dN_at(np.array([xi]))[0] @ Z[: eng.nn]) / hh
                else:
                    v = float(eng.N_at(np.array([xi]))[0] @ Z[eng.v_idx[:, 0]])
                events.append(ContactEvent(t=nodes[e] + xi * hh, side=int(side), entered=bool(is_lower), velocity=v))
        res = {"t": nodes, "y": np.array(ys), "events": sorted(events, key=lambda ev: ev.t)}
        Phi = Phi_i
        stats = {"newton_iterations": info["newton_iterations"], "residual_history": info["residual_history"],
                 "step_history": info["step_history"], "n_elements": ne, "n_switches": len(events), "mesh": "fixed",
                 "jacobian": jacobian}
    if form == "thesis":  # monodromy in (q, p) -> (q, q')
        Sc = np.block([[np.eye(n), np.zeros((n, n))], [np.zeros((n, n)), prob.Minv]])
        Phi = Sc @ Phi @ np.linalg.inv(Sc)
    stats.update({"monodromy": Phi, "floquet_multipliers": multipliers(Phi), "form": form, "order": order,
                  "method": method, "period": T, "wall_time": time.perf_counter() - tic})
    return _solution_from_march(eng, res, f"FET-{form}({order})-periodic-{method}", stats)


#: Condition number of ``Φ − I`` above which shooting stops: no isolated orbit (multiplier at 1).
MAX_SHOOTING_CONDITION = 1e12
#: Smallest singular value of ``Φ − I`` (relative to ``max(1, |Φ|)``) below which a Floquet multiplier sits at 1:
#: an undamped resonance (measured 4e-9 for x'' + x = cos t over 2π; a damping ratio of 0.05 gives 0.27).
MIN_SHOOTING_SINGULAR_VALUE = 1e-6


def _march_into_basin(eng: Engine, t0: float, T: float, yi: np.ndarray, h: float, hf: float,
                      n_max: int) -> tuple[np.ndarray, int]:
    """March whole periods until the stroboscopic state moves by < 1e-6 of its size (at most ``n_max``)."""
    k = 0
    for k in range(1, max(int(n_max), 0) + 1):
        res = eng.march_aligned(t0, t0 + T, yi, h, hf)
        y_new = res["y"][-1]
        if not np.all(np.isfinite(y_new)):
            raise SolverError("FET shooting: the transient march diverged", {"periods": k})
        size = np.abs(res["y"]).max(axis=0)
        change = np.max(np.abs(y_new - yi) / np.maximum(size, max(1e-3 * float(size.max()), 1e-300)))
        yi = y_new
        if change < 1e-6:
            break
    return yi, k


def _damped_shooting(eng: Engine, t0: float, T: float, yi: np.ndarray, h: float, hf: float, tol: float,
                     max_iter: int, n: int) -> tuple[dict, int, list[float]]:
    """Newton on ``P(y) − y`` with a backtracking line search and a singularity check."""

    def period(z: np.ndarray) -> tuple[dict, np.ndarray, float]:
        res = eng.march_aligned(t0, t0 + T, z, h, hf, monodromy=True)
        r = res["y"][-1] - z
        size = np.abs(res["y"]).max(axis=0)  # per component, floored: a static orbit has no speed scale
        scale = np.maximum(size, max(1e-3 * float(size.max()), 1e-300))
        norm = float(np.max(np.abs(r) / scale))
        return res, r, norm if math.isfinite(norm) else math.inf

    hist: list[float] = []
    res, r, norm = period(yi)
    for its in range(1, max_iter + 1):
        hist.append(norm)
        if norm <= tol:
            return res, its, hist
        J = res["monodromy"] - np.eye(2 * n)
        if np.all(np.isfinite(J)):
            sv = np.linalg.svd(J, compute_uv=False)
            cond = float(sv[0] / sv[-1]) if sv[-1] > 0.0 else math.inf
            near_one = sv[-1] < MIN_SHOOTING_SINGULAR_VALUE * max(1.0, float(np.abs(res["monodromy"]).max()))
        else:
            cond, near_one = math.inf, True
        if near_one or not cond < MAX_SHOOTING_CONDITION:
            raise SolverError("FET shooting: no isolated periodic orbit (Φ − I is singular: a Floquet multiplier "
                              "at 1, e.g. an undamped resonance or a fold)",
                              {"residual_history": hist, "condition": cond, "t0": t0, "period": T})
        dz = np.linalg.solve(J, -r)
        lam = 1.0
        while True:  # backtracking: accept the first step that lowers the residual
            cand, r_c, n_c = period(yi + lam * dz)
            if n_c < (1.0 - 1e-4 * lam) * norm or lam < 1e-4:
                break
            lam *= 0.5
        if not n_c < norm:
            raise SolverError("FET shooting: the damped Newton step does not lower the residual",
                              {"residual_history": [*hist, n_c], "t0": t0, "period": T})
        yi, res, r, norm = yi + lam * dz, cand, r_c, n_c
    raise SolverError("FET shooting: no periodic orbit found (Newton did not converge)",
                      {"residual_history": [*hist, norm]})


def _guess_state(y_guess: Any, t0: float, n: int) -> np.ndarray:
    if y_guess is None:
        return np.zeros(2 * n)
    if isinstance(y_guess, Solution):
        return np.array([np.interp(t0, y_guess.t, y_guess.y[:, j]) for j in range(2 * n)])
    if callable(y_guess):
        return _check_y0(np.asarray(y_guess(np.array([t0])), dtype=float).reshape(-1), n)
    return _check_y0(y_guess, n)


def _guess_nodes(y_guess: Any, tn: np.ndarray, n: int, t0: float, T: float) -> np.ndarray:
    if y_guess is None:
        return np.zeros((tn.size, 2 * n))
    if isinstance(y_guess, Solution):
        tt = t0 + np.mod(y_guess.t - t0, T)
        o = np.argsort(tt)
        return np.column_stack([np.interp(tn, tt[o], y_guess.y[o, j], period=T) for j in range(2 * n)])
    if callable(y_guess):
        Y = np.asarray(y_guess(tn), dtype=float)
        if Y.shape != (tn.size, 2 * n):
            raise ParameterError("y_guess", y_guess, f"a callable returning shape (m, {2 * n})")
        return Y
    y = _check_y0(y_guess, n)
    return np.tile(y, (tn.size, 1))


def solve_pair_fet(
    pair: Any,
    driving_acceleration: Callable[[Any], Any],
    t_span: tuple[float, float],
    y0: tuple[float, float] = (0.0, 0.0),
    *,
    form: str = "cg",
    order: int = 4,
    h: float | None = None,
    h_free: float | None = None,
    mesh: str = "aligned",
    t_eval: ArrayLike | None = None,
    **kwargs: Any,
) -> Solution:
    """FET solution of the rattle SDOF of one unladen pair (eq 2.10/2.11), same call as ``solve_pair``.

    The method ``"fet"`` of :func:`rattle.solvers.solve` (contract of :mod:`rattle.solvers.base`).

    Parameters
    ----------
    pair : RattlePair
        The gear pair.
    driving_acceleration : callable
        ``θ1''(t)`` [rad/s²].
    t_span : (float, float)
        Start and end time [s].
    y0 : (float, float), optional
        Initial ``(q [m], q' [m/s])``.
    form, order, mesh : optional
        As in :func:`solve_fet`.
    h : float, optional
        Contact element length [s]; default ``0.8/ω_n`` (order-4 nodal error about 1e-8 of b).
    h_free : float, optional
        Free-flight element length [s]; default a 60th of the shortest drive period
        (or ``50 h`` when the drive has no frequency).  Ignored on a fixed mesh.
    t_eval : array_like, optional
        Output times [s], sorted, inside ``t_span``: elements end exactly there (``stops`` of the
        aligned mesh; added to the nodes of a fixed mesh), so the output has the nodal accuracy.
        Default: every element end.
    **kwargs
        Passed to :func:`solve_fet`.

    Returns
    -------
    Solution
        Element ends (or ``t_eval``) ``t`` [s], ``y = (q, q')``, the switches, ``extras`` ``force`` [N]
        (law of the labelled region), ``drive`` ``u`` [m/s²], ``driving_acceleration`` [rad/s²],
        ``region`` (+1/0/-1, from the switches), ``stats`` (``n_switches``, ``n_segments`` (contact-region
        stretches), ``n_elements``, ``method`` "fet", ``wall_time`` [s] ...).

    Raises
    ------
    ParameterError
        Bad input.
    SolverError
        The FET march failed (see :func:`solve_fet`).
    """
    wall0 = time.perf_counter()
    if not isinstance(pair, RattlePair):
        raise ParameterError("pair", pair, "a RattlePair")
    as_drive(driving_acceleration)
    prob = RattleProblem(pair, driving_acceleration, t_span, y0)
    t0, t1 = prob.t_span
    te = check_t_eval(t_eval, t0, t1)
    osc = BacklashOscillator.from_pair(pair, driving_acceleration)
    if h is None:
        h = 0.8 / pair.natural_frequency
    if mesh == "aligned" and h_free is None:
        wmax = float(getattr(driving_acceleration, "max_frequency", 0.0) or 0.0)
        h_free = 2 * math.pi / wmax / 60 if wmax > 0 else 50 * h
    if mesh == "fixed":
        h_free = None
    if te is not None:
        if mesh == "fixed":
            base = kwargs.pop("nodes", None)
            base = _check_mesh(base, t0, t1) if base is not None else _uniform_nodes(
                t0, t1, h, kwargs.pop("n_elements", None))
            kwargs["nodes"] = np.unique(np.concatenate([base, te]))
        else:
            extra = kwargs.pop("stops", None)
            kwargs["stops"] = te if extra is None else np.concatenate([te, np.asarray(extra, dtype=float).ravel()])
    sol = solve_fet(osc, prob.t_span, prob.y0, form=form, order=order, h=h, h_free=h_free, mesh=mesh, **kwargs)
    t, y = sol.t, sol.y
    if te is not None:
        idx = np.minimum(np.searchsorted(t, te, side="left"), t.size - 1)
        if not np.array_equal(t[idx], te):
            raise SolverError("FET: an output time is not an element end", {"t": float(te[np.argmax(t[idx] != te)])})
        t, y = te, y[idx]
    events = sol.events
    region = regions_from_events(t, events, region_before(events, float(sol.y[0, 0]), float(sol.y[0, 1]),
                                                          pair.half_backlash))
    extras = contract_extras(pair, driving_acceleration, t, y, region)
    n_seg = 1 + len({e.t for e in events})
    stats = contract_stats(dict(sol.stats), "fet", len(events), n_seg, wall0)
    return Solution(t=t, y=y, events=events, solver=sol.solver, stats=stats, extras=extras)
