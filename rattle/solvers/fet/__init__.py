"""Finite Element in Time (Zhao 2002, ch. 3): the thesis's mixed form and cG(k), for linear systems and
the SDOF with backlash; IVP marches (elements aligned on the contact switches, or the thesis's fixed
mesh with piecewise integration), periodic solves (global Newton or shooting) and Floquet multipliers.

``systems`` (the problems), ``engine`` (element matrices, Newton, marches, monodromy), ``solve`` (the
entry points), ``symbolic`` (the sympy derivation of the element) and ``floquet`` (saltation, monodromy).
"""

from rattle.solvers.fet.solve import element_matrices, solve_fet, solve_fet_periodic, solve_pair_fet
from rattle.solvers.fet.systems import FORMS, MESHES, BacklashOscillator, LinearSystem

__all__ = [
    "FORMS",
    "MESHES",
    "BacklashOscillator",
    "LinearSystem",
    "element_matrices",
    "solve_fet",
    "solve_fet_periodic",
    "solve_pair_fet",
]
