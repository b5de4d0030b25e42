"""The transmission description: a five-speed manual gearbox read from TOML, validated, in SI units.

``spec`` holds the frozen dataclasses (shafts, stations, gear pairs, synchronisers, driveline,
excitation, damping, mesh, the per-speed roles) and :class:`Transmission`; ``load`` reads and checks a
file or dict (every key checked, unknown keys refused); ``mesh_of`` builds a pair's mesh stiffness.
"""

from rattle.transmission import spec
from rattle.transmission.load import (
    apply_configuration,
    default_transmission_path,
    load_transmission,
    read_transmission_dict,
    transmission_from_dict,
)
from rattle.transmission.mesh_of import pair_mesh_stiffness
from rattle.transmission.spec import *  # noqa: F403  (its __all__: the dataclasses, constants, pair_geometry)

__all__ = [
    *spec.__all__,
    "apply_configuration",
    "default_transmission_path",
    "load_transmission",
    "pair_mesh_stiffness",
    "read_transmission_dict",
    "transmission_from_dict",
]
