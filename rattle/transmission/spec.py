"""Transmission description: load, validate and query a five-speed manual gearbox.

Involute helical geometry of one gear pair (zero profile shift, standard rack;
ISO 21771 notation), with normal module ``m_n``, normal pressure angle
``alpha_n``, helix angle ``beta``, face width ``b`` and tooth numbers ``z_1``
(input-shaft member) and ``z_2`` (output-shaft member):

.. math::

    m_t = \\frac{m_n}{\\cos\\beta},\\quad
    \\tan\\alpha_t = \\frac{\\tan\\alpha_n}{\\cos\\beta},\\quad
    r_i = \\frac{z_i m_t}{2},\\quad r_{b,i} = r_i\\cos\\alpha_t,\\quad
    r_{a,i} = r_i + h_a^* m_n,

.. math::

    \\varepsilon_\\alpha = \\frac{\\sqrt{r_{a1}^2-r_{b1}^2}+\\sqrt{r_{a2}^2-r_{b2}^2}-a\\sin\\alpha_t}
                                 {\\pi m_t\\cos\\alpha_t},\\qquad
    \\varepsilon_\\beta = \\frac{b\\sin\\beta}{\\pi m_n},\\qquad
    \\varepsilon = \\varepsilon_\\alpha + \\varepsilon_\\beta ,

with ``a = r_1 + r_2`` the centre distance.  Zhao (2002), §4.4, states that all
five NT350 pairs have ``epsilon > 2.5``; the reconstructed set of
``book/parameters.md#gear-pairs-and-meshes`` satisfies it.

Which member drives and which floats (Zhao 2002, §2.2.1 and §4.6.2;
book/parameters.md#gear-pairs-and-meshes): in speed ``n`` the synchroniser locks the loose member of pair ``n`` to
its shaft, so pair ``n`` is *laden* and its input-shaft member drives.  Every
other pair is *unladen*: its fixed member (on whichever shaft) drives and its
loose member floats on the other shaft through the backlash.

A description is a TOML file (see ``rattle/data/nt350.toml`` for the schema,
annotated value by value).  :func:`load_transmission` reads and validates it
into frozen dataclasses; every malformed entry raises
:class:`~rattle.errors.ParameterError` naming the dotted key, the value and
what is allowed.
"""


from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from rattle._validate import check_int
from rattle.components.clutch import ClutchDamper
from rattle.errors import ParameterError
from rattle.transmission.checks import PAIR_FIELD_RANGES, check_real_in, range_text

__all__ = [
    "CENTRE_DISTANCE_RTOL",
    "INITIAL_STATES",
    "SHAFTS",
    "ClutchSpec",
    "DampingSpec",
    "DrivelineSpec",
    "ExcitationSpec",
    "GearPair",
    "MeshRole",
    "MeshSpec",
    "PairGeometry",
    "Segment",
    "ShaftSpec",
    "SpeedConfig",
    "Station",
    "Synchronizer",
    "Transmission",
    "pair_geometry",
]

#: How a simulation starts (``excitation.initial_state``): ``"equilibrium"``: the static operating point (clutch
#: wound up to carry the mean torque, meshes preloaded), every member turning at the mean engine speed;
#: ``"windup"``: the same static shape at rest (Zhao 2002, §4.6: the system starts at rest, with the mean
#: torque reacted); ``"rest"``: everything zero.
INITIAL_STATES = ("equilibrium", "windup", "rest")

#: The two shafts of a two-shaft transaxle; a pair member is named by the shaft it sits on.
SHAFTS = ("input", "output")


#: Relative tolerance on the centre distance implied by (z, m_n, beta) against gearbox.centre_distance_mm.
CENTRE_DISTANCE_RTOL = 1.0e-3


# ------------------------------------------------------------------------------------------------ dataclasses
@dataclass(frozen=True)
class ClutchSpec(ClutchDamper):
    """Clutch hub inertia and the four-stage damper of Zhao (2002), eq 2.13.

    A :class:`~rattle.components.clutch.ClutchDamper` (which holds and checks the stage stiffnesses and
    breakpoints) that also carries the hub inertia.

    Attributes
    ----------
    k1, k2, k3, k4 : float
        Drive, idle, coast and coast-stop stage stiffnesses [N·m/rad].
    beta1, beta2, beta3 : float
        Stage breakpoints [rad], ``beta1 > 0 > beta2 > beta3``.
    hub_inertia : float
        Clutch disc and hub (transmission side) [kg·m²]; keyword-only.
    """

    hub_inertia: float = field(kw_only=True)

    def damper(self) -> ClutchDamper:
        """The damper alone, as a :class:`rattle.components.clutch.ClutchDamper`."""
        return ClutchDamper(self.k1, self.k2, self.k3, self.k4, self.beta1, self.beta2, self.beta3)


@dataclass(frozen=True)
class ShaftSpec:
    """One shaft: bare inertia, diameter and the axial position of its end station.

    Attributes
    ----------
    name : str
        ``"input"`` or ``"output"``.
    inertia : float
        Bare shaft (plus integral features) [kg·m²], distributed along the stations' span.
    diameter : float
        Default diameter of every segment [m].
    end_position : float
        Axial station of the clutch hub (input) or of the final-drive pinion (output) [m].
    segment_diameters : tuple of float or None
        Per-segment diameters [m] of a stepped shaft (length = number of segments), or None.
    """

    name: str
    inertia: float
    diameter: float
    end_position: float
    segment_diameters: tuple[float, ...] | None = None


@dataclass(frozen=True)
class Station:
    """A point of a shaft where something is attached (clutch, gear, synchroniser, final drive).

    Attributes
    ----------
    shaft : str
        ``"input"`` or ``"output"``.
    name : str
        Unique label, e.g. ``"input/pair 2"``, ``"output/final drive"``.
    position : float
        Axial position [m].
    kind : str
        ``"clutch"``, ``"pair"``, ``"synchronizer"`` or ``"final drive"``.
    ref : int or str or None
        Pair id (kind ``"pair"``) or synchroniser name.
    """

    shaft: str
    name: str
    position: float
    kind: str
    ref: int | str | None = None


@dataclass(frozen=True)
class Segment:
    """Shaft segment between two consecutive stations.

    Attributes
    ----------
    shaft : str
        Shaft name.
    left, right : str
        Names of the bounding stations.
    length : float
        Segment length [m].
    diameter : float
        Diameter [m].
    stiffness : float
        Torsional stiffness ``G pi d^4 / (32 L)`` [N·m/rad].
    """

    shaft: str
    left: str
    right: str
    length: float
    diameter: float
    stiffness: float


@dataclass(frozen=True)
class PairGeometry:
    """Derived involute geometry of one helical pair (SI units; see the module docstring).

    Attributes
    ----------
    transverse_module : float
        ``m_t`` [m].
    transverse_pressure_angle : float
        ``alpha_t`` [rad].
    base_helix_angle : float
        ``beta_b = asin(sin beta cos alpha_n)`` [rad].
    pitch_radius_input, pitch_radius_output : float
        Reference radii [m].
    base_radius_input, base_radius_output : float
        Base radii [m] (lever arms along the line of action).
    tip_radius_input, tip_radius_output : float
        Tip radii [m].
    base_pitch : float
        Transverse base pitch ``p_bt = pi m_t cos alpha_t`` [m].
    centre_distance : float
        Reference centre distance ``r_1 + r_2`` [m].
    eps_alpha, eps_beta, eps : float
        Transverse, overlap and total contact ratio [-].
    total_depth : float
        Tooth depth ``H = (h_a* + h_f*) m_n`` [m].
    virtual_teeth_input, virtual_teeth_output : float
        ``z_n = z / (cos^2 beta_b cos beta)`` [-] (ISO 6336-1).
    """

    transverse_module: float
    transverse_pressure_angle: float
    base_helix_angle: float
    pitch_radius_input: float
    pitch_radius_output: float
    base_radius_input: float
    base_radius_output: float
    tip_radius_input: float
    tip_radius_output: float
    base_pitch: float
    centre_distance: float
    eps_alpha: float
    eps_beta: float
    eps: float
    total_depth: float
    virtual_teeth_input: float
    virtual_teeth_output: float


def pair_geometry(
    z1: int, z2: int, normal_module: float, helix_angle: float, face_width: float,
    normal_pressure_angle: float, addendum_coefficient: float = 1.0, dedendum_coefficient: float = 1.25,
) -> PairGeometry:
    """Involute geometry of a zero-shift helical pair (formulas in the module docstring).

    Parameters
    ----------
    z1, z2 : int
        Teeth of the input-shaft and output-shaft members [-].
    normal_module : float
        ``m_n`` [m].
    helix_angle : float
        ``beta`` [rad].
    face_width : float
        ``b`` [m].
    normal_pressure_angle : float
        ``alpha_n`` [rad].
    addendum_coefficient, dedendum_coefficient : float
        ``h_a*``, ``h_f*`` [-].

    Returns
    -------
    PairGeometry
    """
    cb = math.cos(helix_angle)
    mt = normal_module / cb
    at = math.atan(math.tan(normal_pressure_angle) / cb)
    r1, r2 = z1 * mt / 2.0, z2 * mt / 2.0
    rb1, rb2 = r1 * math.cos(at), r2 * math.cos(at)
    ra1, ra2 = r1 + addendum_coefficient * normal_module, r2 + addendum_coefficient * normal_module
    pbt = math.pi * mt * math.cos(at)
    a = r1 + r2
    g1, g2 = math.sqrt(ra1**2 - rb1**2), math.sqrt(ra2**2 - rb2**2)
    ea = (g1 + g2 - a * math.sin(at)) / pbt
    eb = face_width * math.sin(helix_angle) / (math.pi * normal_module)
    bb = math.asin(math.sin(helix_angle) * math.cos(normal_pressure_angle))
    zfac = math.cos(bb) ** 2 * cb
    return PairGeometry(
        transverse_module=mt, transverse_pressure_angle=at, base_helix_angle=bb,
        pitch_radius_input=r1, pitch_radius_output=r2, base_radius_input=rb1, base_radius_output=rb2,
        tip_radius_input=ra1, tip_radius_output=ra2, base_pitch=pbt, centre_distance=a,
        eps_alpha=ea, eps_beta=eb, eps=ea + eb,
        total_depth=(addendum_coefficient + dedendum_coefficient) * normal_module,
        virtual_teeth_input=z1 / zfac, virtual_teeth_output=z2 / zfac,
    )


@dataclass(frozen=True)
class GearPair:
    """One constant-mesh speed-gear pair.

    Attributes
    ----------
    id : int
        Pair number = the speed it transmits (1..n).
    teeth_input, teeth_output : int
        Teeth of the member on the input / output shaft [-].
    normal_module : float
        [m].
    helix_angle : float
        [rad].
    normal_pressure_angle : float
        [rad].
    face_width : float
        [m].
    position : float
        Axial station on both shafts [m].
    loose : str
        Shaft whose member floats (``"input"`` or ``"output"``); the other member is fixed.
    inertia_input, inertia_output : float
        Member inertias [kg·m²] (a fixed member may be 0 when it is counted in the shaft inertia).
    backlash : float
        Half of the circumferential free play along the line of action ``b`` [m].
    drag_torque : float
        Drag on the loose member when it floats ``tau_d >= 0`` [N·m].
    laden_stiffness, unladen_stiffness : float
        Mean mesh stiffness along the line of action when laden / rattling [N/m].
    geometry : PairGeometry
        Derived geometry.
    cai_coefficient : float
        Cai's ``C_a`` (Zhao 2002, eq 4.2) [-].
    """

    id: int
    teeth_input: int
    teeth_output: int
    normal_module: float
    helix_angle: float
    normal_pressure_angle: float
    face_width: float
    position: float
    loose: str
    inertia_input: float
    inertia_output: float
    backlash: float
    drag_torque: float
    laden_stiffness: float
    unladen_stiffness: float
    geometry: PairGeometry
    cai_coefficient: float

    @property
    def fixed(self) -> str:
        """Shaft whose member is fixed to it."""
        return "input" if self.loose == "output" else "output"

    @property
    def ratio(self) -> float:
        """Speed ratio input/output ``z_out / z_in`` [-] when the pair is laden."""
        return self.teeth_output / self.teeth_input

    def teeth(self, member: str) -> int:
        """Teeth of the member on shaft ``member``."""
        return self.teeth_input if _member(member) == "input" else self.teeth_output

    def base_radius(self, member: str) -> float:
        """Base radius [m] of the member on shaft ``member``."""
        g = self.geometry
        return g.base_radius_input if _member(member) == "input" else g.base_radius_output

    def inertia(self, member: str) -> float:
        """Inertia [kg·m²] of the member on shaft ``member``."""
        return self.inertia_input if _member(member) == "input" else self.inertia_output

    @property
    def eps(self) -> float:
        """Total contact ratio [-]."""
        return self.geometry.eps


def _member(member: str) -> str:
    if member not in SHAFTS:
        raise ParameterError("member", member, "one of 'input', 'output'")
    return member


@dataclass(frozen=True)
class Synchronizer:
    """A synchroniser: the shaft it sits on, the pairs it locks, its station and inertia [kg·m²]."""

    name: str
    shaft: str
    pairs: tuple[int, ...]
    position: float
    inertia: float


@dataclass(frozen=True)
class DrivelineSpec:
    """Final drive and vehicle, lumped at the output shaft (Zhao 2002, §2.2.2).

    Attributes
    ----------
    final_drive_ratio : float
        ``i_fd`` [-].
    differential_inertia : float
        Differential + ring gear at the differential [kg·m²].
    include_vehicle : bool
        Whether the vehicle inertia is lumped at the output shaft.
    vehicle_mass : float
        [kg].
    tyre_radius : float
        Rolling radius [m].
    wheel_inertia : float
        Per wheel [kg·m²] (four wheels).
    road_load : str or float
        ``"cruise"``, ``"none"`` or a torque at the output shaft [N·m].
    """

    final_drive_ratio: float
    differential_inertia: float
    include_vehicle: bool
    vehicle_mass: float
    tyre_radius: float
    wheel_inertia: float
    road_load: str | float

    @property
    def vehicle_inertia_at_wheels(self) -> float:
        """``M r^2 + 4 J_w`` [kg·m²]."""
        return self.vehicle_mass * self.tyre_radius**2 + 4.0 * self.wheel_inertia

    @property
    def inertia_at_output(self) -> float:
        """Everything downstream of the output shaft, reflected to it by ``1/i_fd^2`` [kg·m²]."""
        j = self.differential_inertia + (self.vehicle_inertia_at_wheels if self.include_vehicle else 0.0)
        return j / self.final_drive_ratio**2


@dataclass(frozen=True)
class ExcitationSpec:
    """Engine torque ``tau_m + sum A_j sin(omega_j t + phi_j)`` and the mean engine speed.

    Attributes
    ----------
    mean_torque : float
        [N·m].
    amplitudes, frequencies, phases : tuple of float
        [N·m], [rad/s], [rad].
    mean_engine_speed : float
        Mean crank speed ``Omega_0`` [rad/s] (initial cruise speed; sets the mesh period ``t_z``).
    firing_order : float
        Excitation order of the engine: firing pulses per crank revolution [-] (2 for a four-stroke
        in-line four, the default); the firing frequency is ``firing_order`` times the crank speed.
    initial_state : {"equilibrium", "windup", "rest"}
        How simulations start by default (see :data:`INITIAL_STATES`).
    """

    mean_torque: float
    amplitudes: tuple[float, ...]
    frequencies: tuple[float, ...]
    phases: tuple[float, ...]
    mean_engine_speed: float
    firing_order: float = 2.0
    initial_state: str = "equilibrium"

    def firing_frequency(self, crank_speed_rpm: float) -> float:
        """Firing (excitation) frequency [rad/s] at a crank speed [rpm]: ``order · 2π · rpm / 60``."""
        return self.firing_order * 2.0 * math.pi * float(crank_speed_rpm) / 60.0

    def crank_speed_rpm(self, frequency: float) -> float:
        """Crank speed [rpm] whose firing frequency is ``frequency`` [rad/s]."""
        return 60.0 * float(frequency) / (2.0 * math.pi * self.firing_order)

    def engine_torque(self) -> Any:
        """The excitation as a :class:`rattle.components.excitation.EngineTorque`."""
        from rattle.components.excitation import EngineTorque

        return EngineTorque(self.mean_torque, self.amplitudes, self.frequencies, self.phases)


@dataclass(frozen=True)
class DampingSpec:
    """Proportional damping of the baseline: ``model`` in {"modal", "rayleigh"} and ``ratio`` [-]."""

    model: str
    ratio: float


@dataclass(frozen=True)
class MeshSpec:
    """Mesh-stiffness options.

    Attributes
    ----------
    mean_stiffness, unladen_mean_stiffness : str or float
        ``"iso6336"`` or a value [N/m].
    damping_ratio : float
        Contact damping ratio of an unladen pair [-].
    normalization : str
        Cai tooth-pair normalisation, ``"A"`` or ``"B"`` (book/parameters.md#gear-pairs-and-meshes).
    iso_CM, iso_CR, iso_CB : float
        ISO 6336-1 correction factors [-].
    """

    mean_stiffness: str | float
    unladen_mean_stiffness: str | float
    damping_ratio: float
    normalization: str
    iso_CM: float
    iso_CR: float
    iso_CB: float


@dataclass(frozen=True)
class MeshRole:
    """The role of one pair in one speed.

    Attributes
    ----------
    pair : int
        Pair id.
    laden : bool
        True for the power-transmitting pair of the speed.
    driving : str
        Shaft of the driving member (laden: ``"input"``; unladen: the fixed member's shaft).
    driven : str
        Shaft of the driven member (for an unladen pair it floats on that shaft).
    rb_driving, rb_driven : float
        Base radii [m].
    driven_inertia : float
        Inertia of the driven member [kg·m²].
    teeth_driving : int
        Teeth of the driving member (mesh period ``2 pi / (z Omega)``).
    """

    pair: int
    laden: bool
    driving: str
    driven: str
    rb_driving: float
    rb_driven: float
    driven_inertia: float
    teeth_driving: int

    @property
    def floats(self) -> bool:
        """True when the driven member floats (unladen pair)."""
        return not self.laden

    @property
    def effective_mass(self) -> float:
        """``m_e = I_driven / r_b,driven^2`` [kg] (rattle SDOF, eq 2.10)."""
        return self.driven_inertia / self.rb_driven**2

    @property
    def reflection(self) -> float:
        """Inertia reflection factor ``(r_b,driving / r_b,driven)^2`` [-] (eq 2.19)."""
        return (self.rb_driving / self.rb_driven) ** 2


@dataclass(frozen=True)
class SpeedConfig:
    """Which pair is laden in a speed, and the role of every unladen pair.

    Attributes
    ----------
    speed : int
        Engaged speed.
    synchronizer : str
        Name of the synchroniser that locks the laden pair.
    laden : MeshRole
        The laden pair.
    unladen : tuple of MeshRole
        The unladen pairs, by id.
    """

    speed: int
    synchronizer: str
    laden: MeshRole
    unladen: tuple[MeshRole, ...]

    @property
    def ratio(self) -> float:
        """Gearbox ratio (input speed / output speed) ``r_b,out / r_b,in`` of the laden pair [-]."""
        return self.laden.rb_driven / self.laden.rb_driving

    def role(self, pair: int) -> MeshRole:
        """Role of pair ``pair`` in this speed."""
        for r in (self.laden, *self.unladen):
            if r.pair == pair:
                return r
        ids = [self.laden.pair, *(r.pair for r in self.unladen)]
        raise ParameterError("pair", pair, f"one of {sorted(ids)}")


@dataclass(frozen=True)
class Transmission:
    """A validated transmission description (all values SI).

    Attributes
    ----------
    name, description : str
        Labels.
    source : str
        Where it was loaded from.
    configuration : str
        Which configuration of the file (its own, or a named variant, see
        :func:`rattle.transmission.load_transmission`).
    engine_inertia : float
        Engine + flywheel [kg·m²].
    clutch : ClutchSpec
    input_shaft, output_shaft : ShaftSpec
    shear_modulus : float
        [Pa].
    elements_per_segment : int
        Shaft elements between consecutive stations in the flexible model.
    centre_distance : float
        [m].
    normal_pressure_angle : float
        [rad].
    addendum_coefficient, dedendum_coefficient : float
        [-].
    pairs : tuple of GearPair
        Ordered by id.
    synchronizers : tuple of Synchronizer
    driveline : DrivelineSpec
    excitation : ExcitationSpec
    damping : DampingSpec
    mesh : MeshSpec
    """

    name: str
    description: str
    source: str
    configuration: str
    engine_inertia: float
    clutch: ClutchSpec
    input_shaft: ShaftSpec
    output_shaft: ShaftSpec
    shear_modulus: float
    elements_per_segment: int
    centre_distance: float
    normal_pressure_angle: float
    addendum_coefficient: float
    dedendum_coefficient: float
    pairs: tuple[GearPair, ...]
    synchronizers: tuple[Synchronizer, ...]
    driveline: DrivelineSpec
    excitation: ExcitationSpec
    damping: DampingSpec
    mesh: MeshSpec

    # ------------------------------------------------------------------------------------------- lookups
    @property
    def n_speeds(self) -> int:
        """Number of forward speeds (= number of pairs)."""
        return len(self.pairs)

    def check_speed(self, speed: Any) -> int:
        """Return ``speed`` as an int if it is an integer (Python or numpy) in ``1..n_speeds``, else raise."""
        return check_int("speed", speed, 1, self.n_speeds)

    def pair(self, pair_id: Any) -> GearPair:
        """The pair with id ``pair_id`` (an integer, Python or numpy, in 1..n)."""
        return self.pairs[check_int("pair", pair_id, 1, self.n_speeds) - 1]

    def shaft(self, name: str) -> ShaftSpec:
        """``input_shaft`` or ``output_shaft`` by name."""
        return self.input_shaft if _member(name) == "input" else self.output_shaft

    def synchronizer_of(self, pair_id: int) -> Synchronizer:
        """The synchroniser that locks pair ``pair_id``."""
        for s in self.synchronizers:
            if pair_id in s.pairs:
                return s
        raise ParameterError("pair", pair_id, "a pair locked by some synchroniser")  # unreachable after validation

    def speed(self, n: Any) -> SpeedConfig:
        """Which pair is laden in speed ``n`` and, for each unladen pair, who drives and who floats.

        Parameters
        ----------
        n : int
            Speed, 1..n_speeds.

        Returns
        -------
        SpeedConfig
            The laden pair is driven by its input-shaft member; each unladen pair is driven by its
            fixed member and its loose member floats (Zhao 2002, §4.6.2; book/parameters.md#gear-pairs-and-meshes).
        """
        n = self.check_speed(n)
        laden_pair = self.pair(n)
        laden = MeshRole(
            pair=n, laden=True, driving="input", driven="output",
            rb_driving=laden_pair.base_radius("input"), rb_driven=laden_pair.base_radius("output"),
            driven_inertia=laden_pair.inertia("output"), teeth_driving=laden_pair.teeth("input"),
        )
        unladen = []
        for p in self.pairs:
            if p.id == n:
                continue
            unladen.append(MeshRole(
                pair=p.id, laden=False, driving=p.fixed, driven=p.loose,
                rb_driving=p.base_radius(p.fixed), rb_driven=p.base_radius(p.loose),
                driven_inertia=p.inertia(p.loose), teeth_driving=p.teeth(p.fixed),
            ))
        return SpeedConfig(speed=n, synchronizer=self.synchronizer_of(n).name, laden=laden, unladen=tuple(unladen))

    # ------------------------------------------------------------------------------------ shaft layout
    def stations(self, shaft: str) -> tuple[Station, ...]:
        """Attachment stations of ``shaft``, sorted by axial position.

        The input shaft carries the clutch hub, every pair's input member and the input-shaft
        synchronisers; the output shaft carries the final-drive pinion (where the driveline is
        lumped), every pair's output member and the output-shaft synchronisers.
        """
        spec = self.shaft(shaft)
        first = Station(shaft, f"{shaft}/clutch" if shaft == "input" else f"{shaft}/final drive",
                        spec.end_position, "clutch" if shaft == "input" else "final drive")
        st = [first]
        st += [Station(shaft, f"{shaft}/pair {p.id}", p.position, "pair", p.id) for p in self.pairs]
        st += [Station(shaft, f"{shaft}/sync {s.name}", s.position, "synchronizer", s.name)
               for s in self.synchronizers if s.shaft == shaft]
        return tuple(sorted(st, key=lambda s: s.position))

    def segments(self, shaft: str) -> tuple[Segment, ...]:
        """Shaft segments between consecutive stations with ``k = G pi d^4 / (32 L)`` [N·m/rad]."""
        spec = self.shaft(shaft)
        st = self.stations(shaft)
        out = []
        for i in range(len(st) - 1):
            d = spec.diameter if spec.segment_diameters is None else spec.segment_diameters[i]
            length = st[i + 1].position - st[i].position
            k = self.shear_modulus * math.pi * d**4 / (32.0 * length)
            out.append(Segment(shaft, st[i].name, st[i + 1].name, length, d, k))
        return tuple(out)

    # ----------------------------------------------------------------------------------- components
    def engine_torque(self) -> Any:
        """The excitation as a :class:`rattle.components.excitation.EngineTorque`."""
        return self.excitation.engine_torque()

    def clutch_damper(self) -> Any:
        """The clutch damper as a :class:`rattle.components.clutch.ClutchDamper`."""
        return self.clutch.damper()

    def replace_pair(self, pair_id: int, **changes: Any) -> Transmission:
        """A copy with pair ``pair_id``'s fields changed (e.g. ``backlash=...``), re-validated.

        Only fields that do not alter the geometry are accepted here: ``backlash``, ``drag_torque``,
        ``laden_stiffness``, ``unladen_stiffness``, ``inertia_input``, ``inertia_output``.
        """
        import dataclasses

        p = self.pair(pair_id)
        for k, v in changes.items():
            if k not in PAIR_FIELD_RANGES:
                raise ParameterError(k, v, "one of " + ", ".join(PAIR_FIELD_RANGES))
            lo, hi, lo_open, hi_open, unit = PAIR_FIELD_RANGES[k]
            lo_open = lo_open or k == f"inertia_{p.loose}"  # a loose member needs an inertia > 0
            check_real_in(f"pairs[{p.id - 1}].{k}", v, range_text(lo, hi, lo_open, hi_open, unit), lo, hi,
                          lo_open, hi_open)
        newp = dataclasses.replace(p, **{k: float(v) for k, v in changes.items()})
        pairs = tuple(newp if q.id == pair_id else q for q in self.pairs)
        return dataclasses.replace(self, pairs=pairs)

