"""rattle: gear-rattle models of automotive manual transmissions.

A reproduction of W. Zhao's 2002 PhD dissertation on gear rattle in automotive
transmissions (U. Maryland); full reference in ``book/references.md``.  Units and signs: see
:mod:`rattle.conventions`.  The folders are the layers of the data flow, lowest first; a module
imports only from its own layer or lower ones (``tests/test_layers.py`` enforces it)::

    conventions, errors, perturb, solution   base: units and signs, exceptions, the one result type
    _docs                                    base: shared docstring fragments (filled by a decorator)
    components/    physics laws and drive signals: excitation, clutch, mesh, contact, drives
    transmission/  the validated gearbox description (TOML -> Transmission), mesh stiffness of a pair
    models/        equations of motion, no integration: baseline, rattle pair (RattleProblem), full
    solvers/       integrate a model: solve(problem, method) over METHODS (exact, FET, SciPy ODE);
                   one piecewise integrator with certified contact switches for every model
    simulation/    pipelines: baseline -> driving-gear motion -> decoupled SDOFs; full; four-DOF
    analysis/      what a solution means: impacts, indices E1-E4, modes, sweeps, maps, periodic orbits
    viz/           figure functions, the explorer and the dashboard
    thesis/        the reproduction layer: each chapter's studies and figures, the ledger

The names below are the public API; submodules hold the details.
"""

from rattle._version import __version__
from rattle.analysis.impacts import impact_statistics
from rattle.analysis.indices import combine_rss, e1, e2, e3, e4
from rattle.analysis.modes import classify_by_period, classify_rattle_mode
from rattle.analysis.sensitivity import perturbation_growth
from rattle.components.clutch import ClutchDamper
from rattle.components.contact import BacklashContact
from rattle.components.drives import HarmonicDrive, PiecewiseLinearDrive
from rattle.components.excitation import EngineTorque
from rattle.components.mesh import MeshStiffness
from rattle.errors import ParameterError, RattleError, SolverError
from rattle.models.baseline import build_baseline, natural_frequencies
from rattle.models.full import build_full
from rattle.models.pair import RattlePair, RattleProblem, thesis_drive, thesis_pair
from rattle.simulation.baseline import driving_gear_motion, simulate_baseline
from rattle.simulation.decoupled import simulate_decoupled
from rattle.simulation.four_dof import simulate_four_dof
from rattle.simulation.full import simulate_full
from rattle.solution import ContactEvent, Solution
from rattle.solvers.exact import solve_pair_exact
from rattle.solvers.fet.solve import solve_fet, solve_fet_periodic, solve_pair_fet
from rattle.solvers.fet.systems import BacklashOscillator, LinearSystem
from rattle.solvers.pair_methods import METHODS, solve, solve_pair
from rattle.transmission.load import load_transmission
from rattle.transmission.mesh_of import pair_mesh_stiffness
from rattle.transmission.spec import Transmission

__all__ = [
    "METHODS",
    "BacklashContact",
    "BacklashOscillator",
    "ClutchDamper",
    "ContactEvent",
    "EngineTorque",
    "HarmonicDrive",
    "LinearSystem",
    "MeshStiffness",
    "ParameterError",
    "PiecewiseLinearDrive",
    "RattleError",
    "RattlePair",
    "RattleProblem",
    "Solution",
    "SolverError",
    "Transmission",
    "__version__",
    "build_baseline",
    "build_full",
    "classify_by_period",
    "classify_rattle_mode",
    "combine_rss",
    "driving_gear_motion",
    "e1",
    "e2",
    "e3",
    "e4",
    "impact_statistics",
    "load_transmission",
    "natural_frequencies",
    "pair_mesh_stiffness",
    "perturbation_growth",
    "simulate_baseline",
    "simulate_decoupled",
    "simulate_four_dof",
    "simulate_full",
    "solve",
    "solve_fet",
    "solve_fet_periodic",
    "solve_pair",
    "solve_pair_exact",
    "solve_pair_fet",
    "thesis_drive",
    "thesis_pair",
]
