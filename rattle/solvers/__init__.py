"""Solvers: integrate a model.  ``exact`` (piecewise closed form of the rattle SDOF), ``ode`` (SciPy with
located contact switches and restarts), ``fet`` (Finite Element in Time) and ``pair_methods``
(``solve_pair``: one call for the rattle SDOF with any method).
"""
