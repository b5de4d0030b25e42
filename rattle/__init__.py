"""rattle: gear-rattle models of automotive manual transmissions.

A reproduction of W. Zhao's 2002 PhD dissertation on gear rattle in automotive
transmissions (U. Maryland); full reference in ``book/references.md``.  Units and signs: see
:mod:`rattle.conventions`.  Data flow, one way::

    transmission (TOML) -> components (excitation, clutch, mesh, contact)
      -> models (baseline, rattle pair, full) -> solvers (ODE with events, exact, FET)
        -> Solution -> indices / modes -> plots, ledger rows

The names below are the public API; submodules hold the details.
"""

from rattle.baseline import build_baseline, driving_gear_motion, natural_frequencies, simulate_baseline
from rattle.clutch import ClutchDamper
from rattle.contact import BacklashContact
from rattle.errors import ParameterError, RattleError, SolverError
from rattle.excitation import EngineTorque
from rattle.full import build_full, simulate_decoupled, simulate_four_dof, simulate_full
from rattle.indices import combine_rss, e1, e2, e3, e4, impact_statistics
from rattle.mesh import MeshStiffness, pair_mesh_stiffness
from rattle.modes import classify_by_period, classify_rattle_mode
from rattle.pair import HarmonicDrive, PiecewiseLinearDrive, RattlePair, solve_pair, thesis_drive, thesis_pair
from rattle.result import ContactEvent, Solution
from rattle.solvers.exact import perturbation_growth, solve_pair_exact
from rattle.solvers.fet import BacklashOscillator, LinearSystem, solve_fet, solve_fet_periodic, solve_pair_fet
from rattle.transmission import Transmission, load_transmission

__all__ = [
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
    "Solution",
    "SolverError",
    "Transmission",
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
    "solve_fet",
    "solve_fet_periodic",
    "solve_pair",
    "solve_pair_exact",
    "solve_pair_fet",
    "thesis_drive",
    "thesis_pair",
]
__version__ = "0.1.0"
