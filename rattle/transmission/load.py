"""Reading a transmission description (TOML or dict): every key checked, unknown keys refused, values
converted to SI and validated with their allowed ranges."""

from __future__ import annotations

import copy
import itertools
import math
import tomllib
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import Any

from rattle.components.mesh import cai_coefficient, iso6336_mean_stiffness
from rattle.errors import ParameterError
from rattle.transmission.checks import DEG, MM, PAIR_FIELD_RANGES, Table, check_real_in, stiffness_choice
from rattle.transmission.spec import (
    CENTRE_DISTANCE_RTOL,
    INITIAL_STATES,
    SHAFTS,
    ClutchSpec,
    DampingSpec,
    DrivelineSpec,
    ExcitationSpec,
    GearPair,
    MeshSpec,
    ShaftSpec,
    Station,
    Synchronizer,
    Transmission,
    pair_geometry,
)


# ---------------------------------------------------------------------------------------------- loading
def default_transmission_path() -> Path:
    """Path of the shipped reconstructed NT350-like description."""
    return Path(str(resources.files("rattle") / "data" / "nt350.toml"))


def _check_path(path: Any) -> Path:
    """``path`` as a Path to an existing regular file, or ParameterError naming ``path``."""
    if path is None:
        return default_transmission_path()
    if not isinstance(path, str | Path):
        raise ParameterError("path", path, "a file name (str or pathlib.Path) of a TOML description, not "
                                           f"a {type(path).__name__}")
    p = Path(path)
    if p.is_dir():
        raise ParameterError("path", str(p), "a TOML file, not a directory")
    if not p.is_file():
        raise ParameterError("path", str(p), "an existing TOML file")
    return p


def read_transmission_dict(path: str | Path | None = None) -> dict[str, Any]:
    """The raw TOML content of a description (default: the shipped file) as a dict.

    Raises
    ------
    ParameterError
        ``path`` is not a file name, is missing or a directory, cannot be read, is not UTF-8 text or not
        valid TOML.
    """
    p = _check_path(path)
    try:
        text = p.read_bytes().decode("utf-8")
        return tomllib.loads(text)
    except UnicodeDecodeError as exc:
        raise ParameterError("path", str(p), f"a UTF-8 text file (byte {exc.start} is not UTF-8)") from None
    except OSError as exc:
        raise ParameterError("path", str(p), f"a readable file ({exc.strerror})") from None
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError("path", str(p), f"a valid TOML file ({exc})") from None


def load_transmission(path: str | Path | None = None, configuration: str | None = None) -> Transmission:
    """Load and validate a transmission description.

    Parameters
    ----------
    path : str or Path, optional
        TOML file; default the shipped reconstructed NT350-like set (``rattle/data/nt350.toml``).
    configuration : str, optional
        A named variant of the file (its ``[configurations.<name>]`` table of overrides); default the
        file's own configuration.  The shipped file is the thesis configuration (``"thesis"``: no vehicle
        inertia, the mean torque reacted at the output, start at rest with the clutch wound up) and has
        the sensitivity configuration ``"vehicle"`` (the vehicle lumped on the output shaft, start in
        steady cruise).

    Returns
    -------
    Transmission
        Frozen, validated, SI units, with derived gear geometry.

    Raises
    ------
    ParameterError
        For a missing file, bad TOML, a missing, mistyped, unknown or out-of-range entry.  The
        parameter is named by its dotted TOML key; entries of an array of tables by their 0-based
        position in the file, e.g. ``pairs[1].helix_angle_deg`` is the second ``[[pairs]]`` table.

    Examples
    --------
    >>> tr = load_transmission()
    >>> tr.speed(1).laden.pair, [r.pair for r in tr.speed(1).unladen]
    (1, [2, 3, 4, 5])
    """
    p = _check_path(path)
    return transmission_from_dict(read_transmission_dict(p), source=str(p), configuration=configuration)


def apply_configuration(data: Mapping[str, Any], configuration: str | None) -> tuple[dict[str, Any], str]:
    """The description with a named configuration's overrides applied, and the configuration's name.

    A description may hold, besides its own configuration (named by the top-level key ``configuration``,
    default ``"default"``), named variants in ``[configurations.<name>]`` tables, each a set of dotted keys
    with the values that replace the file's, e.g. ``"driveline.include_vehicle" = true``.

    Raises
    ------
    ParameterError
        An unknown configuration, or an override of a key the file does not have.
    """
    if not isinstance(data, Mapping):
        raise ParameterError("data", type(data).__name__, "a mapping (the TOML tables)")
    out = copy.deepcopy(dict(data))
    variants = out.pop("configurations", {})
    own = out.pop("configuration", "default")
    if not isinstance(variants, Mapping) or not all(isinstance(v, Mapping) for v in variants.values()):
        raise ParameterError("configurations", variants, "tables [configurations.<name>] of dotted keys")
    if configuration is None or configuration == own:
        return out, str(own)
    if configuration not in variants:
        raise ParameterError("configuration", configuration, f"one of {[own, *variants]}")
    for dotted, value in variants[configuration].items():
        parts = str(dotted).split(".")
        node = out
        for part in parts[:-1]:
            node = node.get(part) if isinstance(node, Mapping) else None
            if not isinstance(node, dict):
                break
        if not isinstance(node, dict) or parts[-1] not in node:
            raise ParameterError(f"configurations.{configuration}.{dotted}", value,
                                 "an override of a key the description has")
        node[parts[-1]] = value
    return out, str(configuration)


def transmission_from_dict(data: Mapping[str, Any], source: str = "<dict>",
                           configuration: str | None = None) -> Transmission:
    """Validate a description given as a (TOML-shaped) mapping; see :func:`load_transmission`."""
    data, config_name = apply_configuration(data, configuration)
    root = Table(data, "")
    root.integer("schema_version", 1, 1)
    name = root.string("name")
    description = root.string("description", default="")

    eng = root.table("engine")
    engine_inertia = eng.real("inertia", "kg·m²", lo=0.0, lo_open=True)
    eng.done()

    cl = root.table("clutch")
    values = dict(
        hub_inertia=cl.real("hub_inertia", "kg·m²", lo=0.0, lo_open=True),
        k1=cl.real("k1", "N·m/rad", lo=0.0, lo_open=True),
        k2=cl.real("k2", "N·m/rad", lo=0.0, lo_open=True),
        k3=cl.real("k3", "N·m/rad", lo=0.0, lo_open=True),
        k4=cl.real("k4", "N·m/rad", lo=0.0, lo_open=True),
        beta1=cl.real("beta1_deg", "deg", lo=0.0, hi=45.0, lo_open=True) * DEG,
        beta2=cl.real("beta2_deg", "deg", lo=-45.0, hi=0.0, hi_open=True) * DEG,
        beta3=cl.real("beta3_deg", "deg", lo=-90.0, hi=0.0, hi_open=True) * DEG,
    )
    if not values["beta3"] < values["beta2"]:  # before ClutchSpec checks it: name the file's key
        raise ParameterError(cl.name("beta3_deg"), cl.data["beta3_deg"],
                             f"< clutch.beta2_deg = {cl.data['beta2_deg']} deg")
    clutch = ClutchSpec(**values)
    cl.done()

    gb = root.table("gearbox")
    centre_distance = gb.real("centre_distance_mm", "mm", lo=0.0, lo_open=True) * MM
    alpha_n = gb.real("normal_pressure_angle_deg", "deg", lo=10.0, hi=30.0) * DEG
    ha = gb.real("addendum_coefficient", "-", lo=0.5, hi=1.5)
    hf = gb.real("dedendum_coefficient", "-", lo=1.0, hi=2.0)
    gb.done()

    sh = root.table("shafts")
    shear_modulus = sh.real("shear_modulus_GPa", "GPa", lo=0.0, lo_open=True) * 1e9
    eps_seg = sh.integer("elements_per_segment", 1, 20)
    shafts: dict[str, ShaftSpec] = {}
    for sname, endkey in (("input", "clutch_position_mm"), ("output", "final_drive_position_mm")):
        t = sh.table(sname)
        segd = t.raw("segment_diameters_mm", "an array of reals > 0 mm", None)
        segd_t = None
        if segd is not None:
            segd_t = tuple(d * MM for d in t.real_list("segment_diameters_mm", "mm", lo=0.0, lo_open=True))
        shafts[sname] = ShaftSpec(
            name=sname,
            inertia=t.real("inertia", "kg·m²", lo=0.0, lo_open=True),
            diameter=t.real("diameter_mm", "mm", lo=0.0, lo_open=True) * MM,
            end_position=t.real(endkey, "mm") * MM,
            segment_diameters=segd_t,
        )
        t.done()
    sh.done()

    mt = root.table("mesh")
    mesh = MeshSpec(
        mean_stiffness=stiffness_choice(mt, "mean_stiffness"),
        unladen_mean_stiffness=stiffness_choice(mt, "unladen_mean_stiffness"),
        damping_ratio=mt.real("damping_ratio", "-", lo=0.0, hi=1.0, hi_open=True),
        normalization=mt.string("normalization", ("A", "B"), default="B"),
        iso_CM=mt.real("iso_CM", "-", lo=0.0, hi=2.0, lo_open=True, default=0.8),
        iso_CR=mt.real("iso_CR", "-", lo=0.0, hi=2.0, lo_open=True, default=1.0),
        iso_CB=mt.real("iso_CB", "-", lo=0.0, hi=2.0, lo_open=True, default=0.975),
    )
    mt.done()

    rt = root.table("rattle")
    backlash0 = rt.real("backlash", "m", lo=0.0, hi=1e-3)
    drag0 = rt.real("drag_torque", "N·m", lo=0.0, hi=100.0)
    rt.done()

    pairs: list[GearPair] = []
    for i, t in enumerate(root.tables("pairs")):
        pid = t.integer("id", 1)
        if pid != i + 1:
            raise ParameterError(t.name("id"), pid, f"{i + 1} (pairs numbered 1..n in file order)")
        z1 = t.integer("teeth_input", 6, 400)
        z2 = t.integer("teeth_output", 6, 400)
        mn = t.real("normal_module_mm", "mm", lo=0.1, hi=20.0) * MM
        beta = t.real("helix_angle_deg", "deg", lo=0.0, hi=45.0, hi_open=True) * DEG
        bw = t.real("face_width_mm", "mm", lo=0.0, hi=200.0, lo_open=True) * MM
        pos = t.real("position_mm", "mm") * MM
        loose = t.string("loose", SHAFTS)
        inertia = {}
        for m in SHAFTS:
            if m == loose:
                inertia[m] = t.real(f"inertia_{m}", "kg·m² (loose member)", lo=0.0, lo_open=True)
            else:
                inertia[m] = t.real(f"inertia_{m}", "kg·m²", lo=0.0)
        lo_b, hi_b, _, _, unit_b = PAIR_FIELD_RANGES["backlash"]
        lo_d, hi_d, _, _, unit_d = PAIR_FIELD_RANGES["drag_torque"]
        backlash = t.real("backlash", unit_b, lo=lo_b, hi=hi_b, default=backlash0)
        drag = t.real("drag_torque", unit_d, lo=lo_d, hi=hi_d, default=drag0)
        t.done()
        geo = pair_geometry(z1, z2, mn, beta, bw, alpha_n, ha, hf)
        if abs(geo.centre_distance - centre_distance) > CENTRE_DISTANCE_RTOL * centre_distance:
            a_mm = geo.centre_distance / MM
            cos_ok = (z1 + z2) * mn / (2.0 * centre_distance)
            hint = f"helix angle {math.degrees(math.acos(cos_ok)):.3f} deg" if cos_ok < 1 else "fewer teeth"
            raise ParameterError(
                t.name("helix_angle_deg"), t.data["helix_angle_deg"],
                f"a value giving (z_in + z_out) m_n / (2 cos beta) = gearbox.centre_distance_mm "
                f"{centre_distance / MM:g} mm within {CENTRE_DISTANCE_RTOL:g} (got {a_mm:.3f} mm; try {hint})",
            )
        path_len = geo.centre_distance * math.sin(geo.transverse_pressure_angle)
        for m, ra, rb in (("input", geo.tip_radius_input, geo.base_radius_input),
                          ("output", geo.tip_radius_output, geo.base_radius_output)):
            if math.sqrt(ra**2 - rb**2) > path_len:
                raise ParameterError(
                    t.name(f"teeth_{m}"), z1 if m == "input" else z2,
                    "tooth numbers without involute interference (the tip of the "
                    f"{m} member must not reach beyond the mating base circle's tangency point)",
                )
        if not geo.eps >= 1.0:
            raise ParameterError(t.name("contact_ratio"), round(geo.eps, 4),
                                 ">= 1 (total contact ratio eps_alpha + eps_beta; raise face width or addendum)")
        ca = cai_coefficient(beta, bw, geo.total_depth)
        if not ca < 0.0:
            raise ParameterError(t.name("face_width_mm"), t.data["face_width_mm"],
                                 f"a value giving Cai's C_a < 0 (eq 4.2; got {ca:.3g}); reduce b/H or the helix angle")
        k_iso = iso6336_mean_stiffness(
            z_n1=geo.virtual_teeth_input, z_n2=geo.virtual_teeth_output, helix_angle=beta,
            eps_alpha=geo.eps_alpha, face_width=bw, c_m=mesh.iso_CM, c_r=mesh.iso_CR, c_b=mesh.iso_CB,
        )
        kl = k_iso if mesh.mean_stiffness == "iso6336" else float(mesh.mean_stiffness)
        ku = k_iso if mesh.unladen_mean_stiffness == "iso6336" else float(mesh.unladen_mean_stiffness)
        pairs.append(GearPair(
            id=pid, teeth_input=z1, teeth_output=z2, normal_module=mn, helix_angle=beta,
            normal_pressure_angle=alpha_n, face_width=bw, position=pos, loose=loose,
            inertia_input=inertia["input"], inertia_output=inertia["output"], backlash=backlash,
            drag_torque=drag, laden_stiffness=kl, unladen_stiffness=ku, geometry=geo, cai_coefficient=ca,
        ))

    syncs: list[Synchronizer] = []
    owner: dict[int, str] = {}
    for t in root.tables("synchronizers"):
        sname = t.string("name")
        sshaft = t.string("shaft", SHAFTS)
        raw_pairs = t.raw("pairs", f"an array of 1 or 2 pair ids in 1..{len(pairs)}")
        if (not isinstance(raw_pairs, list) or not 1 <= len(raw_pairs) <= 2
                or not all(isinstance(x, int) and not isinstance(x, bool) and 1 <= x <= len(pairs)
                           for x in raw_pairs)):
            raise ParameterError(t.name("pairs"), raw_pairs, f"an array of 1 or 2 pair ids in 1..{len(pairs)}")
        for pid in raw_pairs:
            if pid in owner:
                raise ParameterError(t.name("pairs"), raw_pairs,
                                     f"pairs not already locked by synchroniser {owner[pid]!r}")
            if pairs[pid - 1].loose != sshaft:
                raise ParameterError(t.name("shaft"), sshaft,
                                     f"{pairs[pid - 1].loose!r} (pair {pid} floats on that shaft)")
            owner[pid] = sname
        syncs.append(Synchronizer(
            name=sname, shaft=sshaft, pairs=tuple(raw_pairs),
            position=t.real("position_mm", "mm") * MM,
            inertia=t.real("inertia", "kg·m²", lo=0.0),
        ))
        t.done()
    names = [s.name for s in syncs]
    if len(set(names)) != len(names):
        raise ParameterError("synchronizers.name", names, "unique names")
    missing = [p.id for p in pairs if p.id not in owner]
    if missing:
        raise ParameterError("synchronizers.pairs", missing, "every pair locked by exactly one synchroniser")

    dl = root.table("driveline")
    rl_allowed = "'cruise', 'none' or a real torque at the output shaft [N·m]"
    rl = dl.raw("road_load", rl_allowed, "cruise")
    if isinstance(rl, str):
        if rl not in ("cruise", "none"):
            raise ParameterError(dl.name("road_load"), rl, rl_allowed)
    else:
        rl = check_real_in(dl.name("road_load"), rl, rl_allowed, None, None, False, False)
    driveline = DrivelineSpec(
        final_drive_ratio=dl.real("final_drive_ratio", "-", lo=0.0, lo_open=True),
        differential_inertia=dl.real("differential_inertia", "kg·m²", lo=0.0),
        include_vehicle=dl.boolean("include_vehicle"),
        vehicle_mass=dl.real("vehicle_mass", "kg", lo=0.0, lo_open=True),
        tyre_radius=dl.real("tyre_radius", "m", lo=0.0, lo_open=True),
        wheel_inertia=dl.real("wheel_inertia", "kg·m²", lo=0.0),
        road_load=rl,
    )
    dl.done()

    ex = root.table("excitation")
    amps = ex.real_list("amplitudes", "N·m", lo=0.0)
    freqs = ex.real_list("frequencies", "rad/s", lo=0.0, lo_open=True)
    phases = ex.real_list("phases", "rad", default=[0.0] * len(amps))
    if len(freqs) != len(amps):
        raise ParameterError(ex.name("frequencies"), list(freqs), f"one frequency per amplitude ({len(amps)})")
    if len(phases) != len(amps):
        raise ParameterError(ex.name("phases"), list(phases), f"one phase per amplitude ({len(amps)})")
    excitation = ExcitationSpec(
        mean_torque=ex.real("mean_torque", "N·m"),
        amplitudes=amps, frequencies=freqs, phases=phases,
        mean_engine_speed=ex.real("mean_engine_speed", "rad/s", lo=0.0),
        firing_order=ex.real("firing_order", "-", lo=0.0, lo_open=True, hi=24.0, default=2.0),
        initial_state=ex.string("initial_state", INITIAL_STATES, default="equilibrium"),
    )
    ex.done()

    dp = root.table("damping")
    damping = DampingSpec(model=dp.string("model", ("modal", "rayleigh")),
                          ratio=dp.real("ratio", "-", lo=0.0, hi=1.0, hi_open=True))
    dp.done()
    root.done()

    tr = Transmission(
        name=name, description=description, source=source, configuration=config_name,
        engine_inertia=engine_inertia, clutch=clutch,
        input_shaft=shafts["input"], output_shaft=shafts["output"], shear_modulus=shear_modulus,
        elements_per_segment=eps_seg, centre_distance=centre_distance, normal_pressure_angle=alpha_n,
        addendum_coefficient=ha, dedendum_coefficient=hf, pairs=tuple(pairs), synchronizers=tuple(syncs),
        driveline=driveline, excitation=excitation, damping=damping, mesh=mesh,
    )
    for s in SHAFTS:
        st = tr.stations(s)
        pos = [x.position for x in st]
        for a_, b_ in itertools.pairwise(st):
            if not b_.position > a_.position:
                raise ParameterError(_station_key(tr, b_), b_.position / MM,
                                     f"an axial position [mm] distinct from that of {_station_key(tr, a_)} "
                                     f"({a_.position / MM:g} mm) on the {s} shaft")
        spec = tr.shaft(s)
        if spec.segment_diameters is not None and len(spec.segment_diameters) != len(pos) - 1:
            raise ParameterError(f"shafts.{s}.segment_diameters_mm", [d / MM for d in spec.segment_diameters],
                                 f"{len(pos) - 1} diameters (one per segment between the {len(pos)} stations)")
    return tr


def _station_key(tr: Transmission, st: Station) -> str:
    """The TOML key that sets a station's position (for error messages)."""
    if st.kind == "clutch":
        return "shafts.input.clutch_position_mm"
    if st.kind == "final drive":
        return "shafts.output.final_drive_position_mm"
    if st.kind == "pair":
        return f"pairs[{int(st.ref) - 1}].position_mm"
    idx = [s.name for s in tr.synchronizers].index(st.ref)
    return f"synchronizers[{idx}].position_mm"

