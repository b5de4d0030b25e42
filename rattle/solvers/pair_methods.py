"""One entry point for the rattle SDOF, :func:`solve`, with the method registry :data:`METHODS`.

``solve(problem, method="exact", *, t_eval=None, **options)`` integrates a
:class:`~rattle.models.pair.RattleProblem` with any registered method, in the manner of SciPy's
``solve_ivp(..., method=...)`` (its ``METHODS``) or diffrax's ``diffeqsolve(..., solver)``: the
method is looked up by name, its options are passed on, and whatever it is, the result honours the
contract of :mod:`rattle.solvers.base` (one :class:`~rattle.solution.Solution` layout, the same
errors).  :func:`solve_pair` is the older call with the pair, drive, span and state as separate
arguments (now a thin wrapper of :func:`solve`).
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Sequence
from functools import partial
from typing import Any

from numpy.typing import ArrayLike

from rattle._validate import check_choice, check_t_eval
from rattle.components.drives import as_drive
from rattle.errors import ParameterError
from rattle.models.pair import RattlePair, RattleProblem
from rattle.solution import Solution
from rattle.solvers.base import numerical_errors
from rattle.solvers.exact import solve_exact
from rattle.solvers.fet.solve import solve_pair_fet
from rattle.solvers.ode import ODE_METHODS, solve_ode


def _fet(problem: RattleProblem, *, t_eval: ArrayLike | None = None, **options: Any) -> Solution:
    """Method ``"fet"``: :func:`rattle.solvers.fet.solve.solve_pair_fet` (cG(4) on aligned elements by default)."""
    return solve_pair_fet(problem.pair, problem.drive, problem.t_span, problem.y0, t_eval=t_eval, **options)


#: The method registry of :func:`solve`: name -> ``impl(problem, *, t_eval=None, **options) -> Solution``.
#: ``"exact"``: piecewise closed form (:func:`rattle.solvers.exact.solve_exact`; options ``max_switches``,
#: ``search``, ``accelerate``); the SciPy methods with located, restarted switches
#: (:func:`rattle.solvers.ode.solve_ode`; options ``rtol``, ``atol``, ``max_step``,
#: ``contact_step_fraction``, ``max_switches``); ``"fet"``: finite elements in time
#: (:func:`rattle.solvers.fet.solve.solve_pair_fet`; options ``form``, ``order``, ``h``, ``h_free``,
#: ``mesh`` and those of :func:`rattle.solvers.fet.solve.solve_fet`).
METHODS: dict[str, Callable[..., Solution]] = {
    "exact": solve_exact,
    **{m: partial(solve_ode, method=m) for m in ODE_METHODS},
    "fet": _fet,
}


#: Methods accepted by :func:`solve_pair`: the exact piecewise solver and SciPy's integrators.
SOLVER_METHODS = ("exact", "LSODA", "Radau", "BDF", "DOP853", "RK45")


_FET_OPTIONS = ("form", "order", "h", "h_free", "mesh", "n_elements", "nodes", "jacobian", "newton_tol",
                "max_elements", "dense", "momentum", "stops")


#: The built-in implementations, which check ``t_eval`` themselves (``solve`` checks it for any other).
_CHECKS_T_EVAL = frozenset(METHODS.values())


_OPTIONS: dict[Any, tuple[str, ...] | None] = {}


def _options_of(impl: Callable[..., Solution]) -> tuple[str, ...] | None:
    """Keyword options ``impl`` accepts (None: any), cached per implementation."""
    if impl in _OPTIONS:
        return _OPTIONS[impl]
    if impl is _fet:
        out: tuple[str, ...] | None = _FET_OPTIONS
    else:
        try:
            params = list(inspect.signature(impl).parameters.values())
        except (TypeError, ValueError):
            params = []
        if not params or any(p.kind is p.VAR_KEYWORD for p in params):
            out = None
        else:
            out = tuple(p.name for p in params if p.kind is p.KEYWORD_ONLY and p.name not in ("t_eval", "method"))
    _OPTIONS[impl] = out
    return out


def solve(problem: RattleProblem, method: str = "exact", *, t_eval: ArrayLike | None = None,
          **options: Any) -> Solution:
    """Integrate a rattle-pair problem with any registered method.

    Parameters
    ----------
    problem : RattleProblem
        Pair, drive ``θ1''(t)`` [rad/s²], ``t_span`` [s] and ``y0 = (q [m], q' [m/s])``.
    method : str, optional
        A name in :data:`METHODS`: ``"exact"`` (default; a
        :class:`~rattle.components.drives.HarmonicDrive` or
        :class:`~rattle.components.drives.PiecewiseLinearDrive` and constant stiffness), ``"LSODA"``,
        ``"Radau"``, ``"BDF"``, ``"DOP853"``, ``"RK45"`` or ``"fet"``.
    t_eval : array_like, optional
        Output times [s], sorted, inside ``t_span``; default the method's own grid (which holds every
        switch time).
    **options
        Options of the method (listed at :data:`METHODS`).

    Returns
    -------
    Solution
        As specified by the contract of :mod:`rattle.solvers.base`: ``t`` [s], ``y = (q, q')``, the
        switches as :class:`~rattle.solution.ContactEvent`, ``stats`` (``n_switches``, ``n_segments``,
        ``wall_time`` [s], ``method`` and work counters) and ``extras`` (``force`` [N], ``drive``
        [m/s²], ``region``).

    Raises
    ------
    ParameterError
        Not a RattleProblem, an unknown method or option, a bad ``t_eval`` or a bad option value.
    SolverError
        The method failed numerically (diagnostics attached); never a raw SciPy/numpy error.

    Examples
    --------
    >>> from rattle.models.pair import RattleProblem, thesis_drive, thesis_pair
    >>> prob = RattleProblem(thesis_pair(), thesis_drive(), (0.0, 0.02))
    >>> sol = solve(prob, "exact")
    >>> sol.events[0].side, sol.events[0].entered, sol.stats["method"]
    (1, True, 'exact')
    >>> solve(prob, "LSODA", rtol=1e-10).n_switches == sol.n_switches
    True
    """
    if not isinstance(problem, RattleProblem):
        raise ParameterError("problem", problem, "a rattle.models.pair.RattleProblem")
    impl = METHODS.get(method) if isinstance(method, str) else None
    if impl is None:
        raise ParameterError("method", method, "one of " + ", ".join(repr(m) for m in METHODS))
    allowed = _options_of(impl)
    if allowed is not None:
        for name, value in options.items():
            if name not in allowed:
                raise ParameterError(name, value, f"an option of method {method!r}: one of {', '.join(allowed)}")
    if impl not in _CHECKS_T_EVAL:
        t_eval = check_t_eval(t_eval, *problem.t_span)
    with numerical_errors(method, {"t_span": problem.t_span}):
        return impl(problem, t_eval=t_eval, **options)


def solve_pair(
    pair: RattlePair,
    driving_acceleration: Callable[[Any], Any],
    t_span: tuple[float, float],
    y0: tuple[float, float] = (0.0, 0.0),
    method: str = "LSODA",
    rtol: float = 1e-8,
    atol: float | Sequence[float] | None = None,
    t_eval: ArrayLike | None = None,
    max_step: float | None = None,
) -> Solution:
    """Integrate the rattle SDOF of one unladen pair (eq 2.10/2.11) over ``t_span``.

    A thin wrapper of :func:`solve` (``RattleProblem(pair, driving_acceleration, t_span, y0)``).

    Parameters
    ----------
    pair : RattlePair
        The gear pair.
    driving_acceleration : callable
        ``θ1''(t)`` of the driving gear [rad/s²]; a :class:`HarmonicDrive` or
        :class:`PiecewiseLinearDrive` is also understood by ``method="exact"``.
    t_span : (float, float)
        Start and end time [s], ``t1 > t0``.
    y0 : (float, float), optional
        Initial ``(q [m], q' [m/s])``; the default ``(0, 0)`` is centred in the
        backlash at rest relative to the driving gear.
    method : str, optional
        One of :data:`METHODS`: ``"exact"`` (piecewise closed form, constant stiffness, drive objects
        only), a SciPy method ``"LSODA"``, ``"Radau"``, ``"BDF"``, ``"DOP853"``, ``"RK45"`` with located,
        restarted contact switches (:mod:`rattle.solvers.ode`), or ``"fet"`` (Finite Element in Time,
        elements aligned on the switches, :func:`rattle.solvers.fet.solve_pair_fet`).
    rtol : float, optional
        Relative tolerance [-] (SciPy methods).
    atol : float or (float, float), optional
        Absolute tolerance on ``(q [m], q' [m/s])`` (SciPy methods); by default
        ``rtol · (L, L ω_n)`` with ``L = b`` (or 1e-6 m when ``b = 0``).
    t_eval : array_like, optional
        Output times [s], sorted, inside ``t_span``.  By default the SciPy methods
        return their steps and the exact solver returns the switch times.
    max_step : float, optional
        Upper bound on the step [s] (SciPy methods); it is further capped at a
        fraction of the contact period so that no contact switch is missed.

    Returns
    -------
    Solution
        ``t`` [s], ``y = (q [m], q' [m/s])``, ``extras["force"]`` contact force [N],
        ``extras["drive"]`` excitation ``u(t)`` [m/s²], ``extras["region"]``, and every contact
        switch as a :class:`~rattle.solution.ContactEvent` (contract of :mod:`rattle.solvers.base`).

    Raises
    ------
    ParameterError
        Bad input (the message names the parameter).
    SolverError
        The integrator failed or a contact switch could not be located.

    Examples
    --------
    >>> from rattle import HarmonicDrive, RattlePair
    >>> pair = RattlePair(1.05e-3, 20.65e-3, 43.72e-3, stiffness=2.39e8, half_backlash=1.25e-4,
    ...                   damping_ratio=0.05)
    >>> drive = HarmonicDrive([325.0], [38.8])
    >>> sol = solve_pair(pair, drive, (0.0, 0.02), method="exact")
    >>> sol.events[0].side, sol.events[0].entered
    (1, True)
    """
    if not isinstance(pair, RattlePair):
        raise ParameterError("pair", pair, "a RattlePair")
    check_choice("method", method, tuple(METHODS))
    as_drive(driving_acceleration)
    problem = RattleProblem(pair, driving_acceleration, t_span, y0)
    if method in ("exact", "fet"):  # the tolerances and step cap concern the SciPy methods only
        return solve(problem, method, t_eval=t_eval)
    return solve(problem, method, t_eval=t_eval, rtol=rtol, atol=atol, max_step=max_step)
