"""rattle: gear-rattle models of automotive manual transmissions.

A reproduction of W. Zhao (2002), *Modeling and Analysis of Gear Rattle in
Automotive Transmissions* (U. Maryland).  Units and signs: see
:mod:`rattle.conventions`.
"""

from rattle.errors import ParameterError, RattleError, SolverError
from rattle.result import ContactEvent, Solution

__all__ = ["ContactEvent", "ParameterError", "RattleError", "Solution", "SolverError"]
__version__ = "0.1.0"
