"""Continuation of periodic orbits in one parameter, with the special points of the branch found and refined."""

from __future__ import annotations

import time

import numpy as np

from rattle.errors import ParameterError

from ._checks import as_int, choice, interval
from .bifurcations import analyse as analyse_branch
from .branch import Branch, OrbitResidual, branch_from_points
from .continuation import pseudo_arclength
from .orbit import Orbit
from .problem import CONTINUATION_PARAMETERS, PWLProblem
from .shooting import find_periodic_orbit

__all__ = ["continue_orbits"]


def continue_orbits(problem: PWLProblem, parameter: str = "frequency", bounds: tuple[float, float] | None = None, *,
                    start: Orbit | None = None, n_periods: int = 1, t0: float = 0.0, direction: int = 1,
                    h0: float = 0.01, h_max: float = 0.05, h_min: float = 1e-7, max_points: int = 2000,
                    tol: float = 1e-11, analyse: bool = True, max_angle: float = 0.3) -> Branch:
    """Pseudo-arclength continuation of period-``N`` orbits in ``parameter``, with stability and special points.

    Parameters
    ----------
    problem : PWLProblem
        The model; the start is at its current value of ``parameter``.
    parameter : str
        One of :data:`rattle.analysis.periodic.problem.CONTINUATION_PARAMETERS` (default ``"frequency"`` Ω [rad/s]; also
        ``"amplitude"`` F_a [N], ``"mean_force"`` F_m [N] (drag), ``"half_backlash"`` b [m], ...).
    bounds : (float, float), optional
        Parameter interval; the branch ends on its edges.  Default: ``[0.5 λ0, 2 λ0]`` (or ``[-1, 1]``).
    start : Orbit, optional
        A converged orbit to start from (e.g. an unstable or coexisting one); by default
        :func:`~rattle.analysis.periodic.shooting.find_periodic_orbit` from rest.
    n_periods : int
        ``N`` (period in excitation periods).
    t0 : float
        Section time [s].
    direction : {1, -1}
        Initial direction of the parameter.
    h0, h_max, h_min : float
        Arclength steps in scaled units (state over ``(L, L ω_ref)``, parameter over its start value).
    max_points : int
        Cap on the number of points.
    tol : float
        Corrector tolerance [-].
    analyse : bool
        Detect and refine special points (folds, period doubling, grazing, impact changes).
    max_angle : float
        Largest tangent turn per step [rad].

    Returns
    -------
    Branch

    Raises
    ------
    ParameterError
        Bad input.
    SolverError
        No start orbit, or the start is not a solution.
    """
    tic = time.perf_counter()
    if not isinstance(problem, PWLProblem):
        raise ParameterError("problem", problem, "a rattle.analysis.periodic.PWLProblem")
    choice("parameter", parameter, CONTINUATION_PARAMETERS)
    n_periods = as_int("n_periods", n_periods)
    direction = choice("direction", direction, (1, -1))
    lam0 = float(getattr(problem, parameter))
    if bounds is None:
        bounds = (0.5 * lam0, 2.0 * lam0) if lam0 > 0 else (lam0 - 1.0, lam0 + 1.0)
    lo, hi = interval("bounds", bounds)
    if start is None:
        start = find_periodic_orbit(problem, n_periods=n_periods, t0=t0)
    elif not isinstance(start, Orbit):
        raise ParameterError("start", start, "a rattle.analysis.periodic.Orbit (or None)")
    if start.n_periods != n_periods:
        raise ParameterError("start", start, f"an orbit with n_periods = {n_periods}")
    base = start.problem
    lam0 = float(getattr(base, parameter))
    if not lo <= lam0 <= hi:
        raise ParameterError("bounds", bounds, f"an interval containing the start value {lam0:g}")
    ps = abs(lam0) if lam0 != 0.0 else max(abs(lo), abs(hi), 1.0)
    fun = OrbitResidual(base, parameter, n_periods, t0, ps)
    u0 = fun.scale(start.z0, lam0)
    dvec = np.array([0.0, 0.0, float(direction)])
    pts, status = pseudo_arclength(fun, u0, dvec, h0=h0, h_min=h_min, h_max=h_max, max_points=max_points,
                                   bounds=(lo / ps, hi / ps), tol=tol, max_angle=max_angle)
    br = branch_from_points(fun, pts, status)
    if analyse:
        br.special_points = analyse_branch(br)
    br.wall_time = time.perf_counter() - tic
    return br
