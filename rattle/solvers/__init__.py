"""Solvers: integrate a model.

One entry point for the rattle SDOF: :func:`solve` ``(problem, method="exact", *, t_eval=None, **options)``
with the registry :data:`METHODS` (``"exact"``, ``"LSODA"``, ``"Radau"``, ``"BDF"``, ``"DOP853"``,
``"RK45"``, ``"fet"``) and the contract every method honours (:mod:`rattle.solvers.base`).  Modules:
``exact`` (piecewise closed form of the rattle SDOF, its fast loop in ``_exact_kernel`` and its segment
model in ``exact_model``), ``piecewise`` (the one event-restart integrator of piecewise-smooth systems
with backlash gaps, for the SDOF and the full model), ``ode`` (the SDOF on it), ``fet`` (Finite Element
in Time) and ``pair_methods`` (:func:`solve`, :data:`METHODS` and the older :func:`solve_pair`).
"""

from rattle.models.pair import RattleProblem
from rattle.solvers.pair_methods import METHODS, solve, solve_pair

__all__ = ["METHODS", "RattleProblem", "solve", "solve_pair"]
