"""Periodic rattle: exact periodic orbits, continuation through folds, Floquet stability, bifurcations, HB.

For the harmonically forced piecewise-linear backlash oscillator
``m x'' + c x' + k x + f_c(x, x') = F_m + F_a cos(Ω t + φ)`` (Kahraman & Singh 1990; the rattle SDOF of
:class:`rattle.RattlePair`, Zhao 2002 eq 2.10), see :mod:`~rattle.analysis.periodic.problem`:

* :mod:`.flow` - the exact flow and its state-transition matrix (closed form per region, switches
  by bracketed root finding, saltation matrices);
* :mod:`~rattle.analysis.periodic.shooting` - robust periodic solves (march into the basin, damped Newton, fallbacks);
* :mod:`.continuation` / :mod:`.branch` - pseudo-arclength continuation of orbits in any
  parameter, with Floquet multipliers;
* :mod:`~rattle.analysis.periodic.bifurcations` - folds, period doubling (+ branch switching), grazing, impact changes;
* :mod:`~rattle.analysis.periodic.frf` - frequency responses by continuation and by marching sweeps, jumps;
* :mod:`~rattle.analysis.periodic.harmonic_balance` - HB with AFT, its continuation, comparison with shooting.
"""

from .bifurcations import SPECIAL_KINDS, SpecialPoint, analyse, switch_period_doubling
from .branch import Branch, join_branches
from .flow import FlowResult, integrate, march, period_map
from .frf import FrequencyResponse, Jump, SweepResult, frequency_response, marching_sweep
from .harmonic_balance import (
    HBBranch,
    HBSolution,
    continue_harmonic_balance,
    hb_error,
    solve_harmonic_balance,
)
from .orbit import REGIMES, Orbit, make_orbit
from .problem import CONTINUATION_PARAMETERS, PWLProblem, kahraman_singh
from .shooting import find_periodic_orbit, newton_periodic
from .tracing import continue_orbits

__all__ = [
    "CONTINUATION_PARAMETERS",
    "REGIMES",
    "SPECIAL_KINDS",
    "Branch",
    "FlowResult",
    "FrequencyResponse",
    "HBBranch",
    "HBSolution",
    "Jump",
    "Orbit",
    "PWLProblem",
    "SpecialPoint",
    "SweepResult",
    "analyse",
    "continue_harmonic_balance",
    "continue_orbits",
    "find_periodic_orbit",
    "frequency_response",
    "hb_error",
    "integrate",
    "join_branches",
    "kahraman_singh",
    "make_orbit",
    "march",
    "marching_sweep",
    "newton_periodic",
    "period_map",
    "solve_harmonic_balance",
    "switch_period_doubling",
]
