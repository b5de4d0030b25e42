"""``solve_pair``: one call for the rattle SDOF with any method (exact piecewise or SciPy)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from numpy.typing import ArrayLike

from rattle._validate import check_choice
from rattle.errors import ParameterError
from rattle.models.pair import RattlePair
from rattle.solution import Solution

#: Methods accepted by :func:`solve_pair`: the exact piecewise solver and SciPy's integrators.
SOLVER_METHODS = ("exact", "LSODA", "Radau", "BDF", "DOP853", "RK45")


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
        ``"exact"`` (piecewise closed form, constant stiffness, drive objects only)
        or a SciPy method ``"LSODA"``, ``"Radau"``, ``"BDF"``, ``"DOP853"``, ``"RK45"``
        with located, restarted contact switches (:mod:`rattle.solvers.ode`).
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
        ``extras["drive"]`` excitation ``u(t)`` [m/s²], and every contact switch as
        a :class:`~rattle.solution.ContactEvent`.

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
    check_choice("method", method, SOLVER_METHODS)
    if method == "exact":
        from rattle.solvers.exact import solve_pair_exact

        return solve_pair_exact(pair, driving_acceleration, t_span, y0, t_eval=t_eval)
    from rattle.solvers.ode import solve_pair_ode

    return solve_pair_ode(
        pair,
        driving_acceleration,
        t_span,
        y0,
        method=method,
        rtol=rtol,
        atol=atol,
        t_eval=t_eval,
        max_step=max_step,
    )

