"""Transmission description: loading, derived geometry, speed roles and validation (rattle.transmission)."""

from __future__ import annotations

import copy
import math
import shutil
from pathlib import Path

import pytest

from rattle.errors import ParameterError
from rattle.transmission.load import (
    default_transmission_path,
    load_transmission,
    read_transmission_dict,
    transmission_from_dict,
)
from rattle.transmission.spec import pair_geometry

DEG = math.pi / 180.0

#: parameters.md §4.3, as printed: (eps_alpha, eps_beta, eps, r_b,in [mm], r_b,out [mm], C_a, kbar [N/m]).
DOSSIER_43 = {
    1: (1.27, 1.54, 2.81, 14.16, 50.10, -13.5, 2.44e8),
    2: (1.30, 1.26, 2.56, 20.65, 43.72, -13.9, 2.39e8),
    3: (1.30, 1.37, 2.67, 27.23, 37.03, -13.6, 2.31e8),
    4: (1.37, 1.17, 2.54, 31.77, 32.83, -14.6, 2.31e8),
    5: (1.27, 1.25, 2.52, 35.36, 28.73, -13.2, 1.94e8),
}


@pytest.fixture(scope="module")
def tr():
    return load_transmission()


@pytest.fixture()
def raw():
    return read_transmission_dict()


def test_default_file_loads_with_five_pairs_and_three_synchronizers(tr):
    assert default_transmission_path().name == "nt350.toml"
    assert tr.n_speeds == 5
    assert [p.id for p in tr.pairs] == [1, 2, 3, 4, 5]
    assert {s.name: (s.shaft, s.pairs) for s in tr.synchronizers} == {
        "1-2": ("output", (1, 2)), "3-4": ("input", (3, 4)), "5": ("input", (5,))}
    assert tr.engine_inertia == pytest.approx(0.12)
    assert tr.clutch.beta3 == pytest.approx(-13.0 * DEG)
    assert tr.pair(2).backlash == pytest.approx(1.25e-4)


def test_every_value_in_the_shipped_file_carries_a_source_tag():
    tags = ("[T]", "[T-ocr]", "[R]", "[P-v]", "[P-m]", "[A]")
    for line in default_transmission_path().read_text(encoding="utf-8").splitlines():
        s = line.strip()
        if not s or s.startswith("#") or s.startswith("["):
            continue
        key = s.split("=")[0].strip()
        if key in ("schema_version", "name", "description", "id"):
            continue
        assert any(t in s for t in tags), f"value without a source tag: {s}"


@pytest.mark.parametrize("pid", [1, 2, 3, 4, 5])
def test_recomputed_geometry_matches_dossier_table(tr, pid):
    ea, eb, e, rb1, rb2, ca, kbar = DOSSIER_43[pid]
    p = tr.pair(pid)
    g = p.geometry
    assert g.eps_alpha == pytest.approx(ea, abs=0.01)
    assert g.eps_beta == pytest.approx(eb, abs=0.01)
    assert g.eps == pytest.approx(e, abs=0.01)
    assert g.base_radius_input * 1e3 == pytest.approx(rb1, abs=0.01)
    assert g.base_radius_output * 1e3 == pytest.approx(rb2, abs=0.01)
    assert p.cai_coefficient == pytest.approx(ca, abs=0.06)
    assert p.laden_stiffness == pytest.approx(kbar, rel=0.01)
    assert g.centre_distance == pytest.approx(0.070, rel=1e-5)


def test_geometry_by_an_independent_route():
    # pair 1 via normal-plane quantities: p_bt = p_bn / cos(beta_b), p_bn = pi m_n cos(alpha_n),
    # and tan(alpha_t) from sin(beta_b) = sin(beta) cos(alpha_n)
    z1, z2, mn, b, an = 13, 46, 2.0e-3, 18.0e-3, 20.0 * DEG
    beta = math.acos((z1 + z2) * mn / (2 * 0.070))
    g = pair_geometry(z1, z2, mn, beta, b, an)
    bb = math.asin(math.sin(beta) * math.cos(an))
    pbt = math.pi * mn * math.cos(an) / math.cos(bb)
    assert g.base_pitch == pytest.approx(pbt, rel=1e-12)
    db1 = z1 * pbt / math.pi  # base diameter = z p_bt / pi
    assert g.base_radius_input == pytest.approx(db1 / 2, rel=1e-12)
    # overlap ratio from the axial pitch p_x = pi m_n / sin(beta)
    assert g.eps_beta == pytest.approx(b / (math.pi * mn / math.sin(beta)), rel=1e-12)
    # line of action length g_alpha by tangent lengths, pressure angle at the pitch circle
    ra1, ra2 = g.pitch_radius_input + mn, g.pitch_radius_output + mn
    rb1, rb2 = g.base_radius_input, g.base_radius_output
    path = math.sqrt(ra1**2 - rb1**2) + math.sqrt(ra2**2 - rb2**2) - (rb1 + rb2) * math.tan(g.transverse_pressure_angle)
    assert g.eps_alpha == pytest.approx(path / pbt, rel=1e-12)


def test_every_pair_exceeds_contact_ratio_two_and_a_half(tr):
    # Zhao (2002), §4.4: all NT350 pairs have eps > 2.5
    assert all(p.eps > 2.5 for p in tr.pairs)


def test_gear_ratios_near_the_published_chart(tr):
    chart = {1: 3.54, 2: 2.13, 3: 1.36, 4: 1.03, 5: 0.81}  # parameters.md §4.1 [P-m]
    for pid, i in chart.items():
        assert tr.pair(pid).ratio == pytest.approx(i, rel=0.01)
        assert tr.speed(pid).ratio == pytest.approx(tr.pair(pid).ratio, rel=1e-12)


@pytest.mark.parametrize("speed", [1, 2, 3, 4, 5])
def test_speed_roles(tr, speed):
    cfg = tr.speed(speed)
    assert cfg.laden.pair == speed and cfg.laden.driving == "input"
    assert [r.pair for r in cfg.unladen] == [p for p in range(1, 6) if p != speed]
    for r in cfg.unladen:
        # 1st/2nd float on the output shaft, driven by input pinions; 3rd-5th float on the input shaft
        if r.pair in (1, 2):
            assert (r.driving, r.driven) == ("input", "output")
        else:
            assert (r.driving, r.driven) == ("output", "input")
        p = tr.pair(r.pair)
        assert r.driven_inertia == p.inertia(p.loose)
        assert r.effective_mass == pytest.approx(p.inertia(p.loose) / p.base_radius(p.loose) ** 2)
    assert cfg.synchronizer == {1: "1-2", 2: "1-2", 3: "3-4", 4: "3-4", 5: "5"}[speed]


def test_effective_masses_match_dossier(tr):
    # parameters.md §4.3: 2nd driven gear 0.55 kg, 3rd loose 0.20 kg, 5th loose 0.30 kg
    cfg = tr.speed(1)
    assert cfg.role(2).effective_mass == pytest.approx(0.55, abs=0.01)
    assert cfg.role(3).effective_mass == pytest.approx(0.20, abs=0.01)
    assert cfg.role(5).effective_mass == pytest.approx(0.30, abs=0.01)


def test_stations_segments_and_whole_shaft_stiffness(tr):
    g = tr.shear_modulus
    for shaft, d, length, k_dossier in (("input", 0.025, 0.25, 1.2e4), ("output", 0.030, 0.20, 3.2e4)):
        st = tr.stations(shaft)
        assert st[-1].position - st[0].position == pytest.approx(length)
        segs = tr.segments(shaft)
        assert len(segs) == len(st) - 1
        for s in segs:
            assert s.stiffness == pytest.approx(g * math.pi * d**4 / (32 * s.length), rel=1e-12)
        k_series = 1.0 / sum(1.0 / s.stiffness for s in segs)
        assert k_series == pytest.approx(k_dossier, rel=0.03)  # parameters.md §5.5
    names = [s.name for s in tr.stations("input")]
    assert names[0] == "input/clutch" and "input/sync 3-4" in names
    assert tr.stations("output")[0].name == "output/final drive"


def test_driveline_inertia_at_output_matches_dossier(tr):
    dl = tr.driveline
    assert dl.vehicle_inertia_at_wheels == pytest.approx(111.6, abs=0.1)
    assert not dl.include_vehicle and dl.inertia_at_output == pytest.approx(0.02 / 3.55**2, rel=1e-9)
    veh = load_transmission(configuration="vehicle").driveline
    assert veh.include_vehicle and veh.inertia_at_output == pytest.approx((0.02 + 111.6) / 3.55**2, rel=1e-3)


def test_configurations_of_the_shipped_file():
    tr, veh = load_transmission(), load_transmission(configuration="vehicle")
    assert (tr.configuration, tr.excitation.initial_state) == ("thesis", "windup")
    assert (veh.configuration, veh.excitation.initial_state) == ("vehicle", "equilibrium")
    assert load_transmission(configuration="thesis") == tr
    with pytest.raises(ParameterError, match="configuration"):
        load_transmission(configuration="truck")


def test_components_from_the_lead_modules(tr):
    cl = tr.clutch_damper()
    assert (cl.k1, cl.k2, cl.k3, cl.k4) == (900.0, 30.0, 450.0, 5000.0)
    assert cl.beta1 == pytest.approx(3 * DEG)
    tau = tr.engine_torque()
    assert float(tau.torque(math.pi / (2 * 38.8))) == pytest.approx(190.0)


def test_a_copied_and_edited_file_loads(tmp_path: Path):
    dst = tmp_path / "mine.toml"
    shutil.copy(default_transmission_path(), dst)
    text = dst.read_text(encoding="utf-8").replace("backlash = 1.25e-4", "backlash = 1.0e-4")
    dst.write_text(text, encoding="utf-8")
    tr2 = load_transmission(dst)
    assert tr2.pair(3).backlash == pytest.approx(1.0e-4)
    assert tr2.source == str(dst)


def test_replace_pair_changes_only_the_named_fields(tr):
    t2 = tr.replace_pair(2, backlash=0.0, unladen_stiffness=1e10)
    assert t2.pair(2).backlash == 0.0 and t2.pair(2).unladen_stiffness == 1e10
    assert t2.pair(3) == tr.pair(3)
    with pytest.raises(ParameterError):
        tr.replace_pair(2, helix_angle=0.1)
    with pytest.raises(ParameterError):
        tr.replace_pair(2, backlash=-1.0)


# ----------------------------------------------------------------------------------- malformed input
def _set(path: str, value):
    """Mutator: set a dotted path (list indices as integers) in the raw dict; value None deletes it."""

    def f(d):
        keys = [int(k) if k.isdigit() else k for k in path.split(".")]
        node = d
        for k in keys[:-1]:
            node = node[k]
        if value is None:
            del node[keys[-1]]
        else:
            node[keys[-1]] = value
        return d

    return f


def _many(*fs):
    def f(d):
        for g in fs:
            d = g(d)
        return d

    return f


NAN = float("nan")
MISSING = "<missing>"

BAD = [
    # (id, mutator, expected parameter name, expected value shown, fragment of the allowed range)
    ("negative inertia", _set("engine.inertia", -0.1), "engine.inertia", -0.1, "> 0"),
    ("zero inertia", _set("engine.inertia", 0.0), "engine.inertia", 0.0, "> 0"),
    ("NaN inertia", _set("shafts.input.inertia", NAN), "shafts.input.inertia", NAN, "> 0"),
    ("string for a number", _set("clutch.hub_inertia", "2e-3"), "clutch.hub_inertia", "2e-3", "> 0"),
    ("missing field", _set("clutch.k1", None), "clutch.k1", MISSING, "required"),
    ("missing table", _set("engine", None), "engine", MISSING, "required"),
    ("typo key", _set("engine.inertai", 0.12), "engine.inertai", 0.12, "inertia"),
    ("unknown table", _set("engin", {"inertia": 0.12}), "engin", {"inertia": 0.12}, "known key"),
    ("clutch breakpoints out of order", _set("clutch.beta3_deg", -2.0), "clutch.beta3_deg", -2.0, "beta2"),
    ("drive breakpoint negative", _set("clutch.beta1_deg", -3.0), "clutch.beta1_deg", -3.0, "(0, 45]"),
    ("negative backlash", _set("rattle.backlash", -1e-5), "rattle.backlash", -1e-5, "[0, 0.001]"),
    ("negative per-pair backlash", _set("pairs.1.backlash", -1e-6), "pairs[1].backlash", -1e-6, "[0, 0.001]"),
    ("negative drag", _set("rattle.drag_torque", -0.1), "rattle.drag_torque", -0.1, "[0, 100]"),
    ("helix angle out of range", _set("pairs.0.helix_angle_deg", 50.0), "pairs[0].helix_angle_deg", 50.0,
     "[0, 45)"),
    ("helix angle off the centre distance", _set("pairs.0.helix_angle_deg", 30.0), "pairs[0].helix_angle_deg",
     30.0, "centre_distance_mm"),
    ("loose member not input/output", _set("pairs.2.loose", "middle"), "pairs[2].loose", "middle",
     "'input', 'output'"),
    ("non-integer teeth", _set("pairs.1.teeth_input", 12.5), "pairs[1].teeth_input", 12.5, "integer"),
    ("too few teeth", _set("pairs.1.teeth_input", 3), "pairs[1].teeth_input", 3, "integer in 6..400"),
    ("zero face width", _set("pairs.3.face_width_mm", 0.0), "pairs[3].face_width_mm", 0.0, "(0, 200]"),
    ("contact ratio below one", _many(_set("gearbox.addendum_coefficient", 0.5), _set("pairs.0.face_width_mm", 2.0)),
     "pairs[0].contact_ratio", None, ">= 1"),
    ("loose gear without inertia", _set("pairs.0.inertia_output", 0.0), "pairs[0].inertia_output", 0.0, "> 0"),
    ("synchroniser on the wrong shaft", _set("synchronizers.0.shaft", "input"), "synchronizers[0].shaft", "input",
     "'output'"),
    ("pair locked twice", _set("synchronizers.2.pairs", [4]), "synchronizers[2].pairs", [4], "already locked"),
    ("unknown damping model", _set("damping.model", "viscous"), "damping.model", "viscous", "'modal', 'rayleigh'"),
    ("damping ratio >= 1", _set("damping.ratio", 1.0), "damping.ratio", 1.0, "[0, 1)"),
    ("unknown normalisation", _set("mesh.normalization", "C"), "mesh.normalization", "C", "'A', 'B'"),
    ("negative mean stiffness", _set("mesh.mean_stiffness", -1.0), "mesh.mean_stiffness", -1.0, "iso6336"),
    ("frequency count mismatch", _set("excitation.frequencies", [38.8, 77.6]), "excitation.frequencies",
     [38.8, 77.6], "one frequency per amplitude"),
    ("zero frequency", _set("excitation.frequencies", [0.0]), "excitation.frequencies[0]", 0.0, "> 0"),
    ("unknown road load", _set("driveline.road_load", "uphill"), "driveline.road_load", "uphill", "'cruise'"),
    ("integer for a boolean", _set("driveline.include_vehicle", 1), "driveline.include_vehicle", 1, "true or false"),
    ("coincident stations", _set("pairs.4.position_mm", 155.0), "synchronizers[1].position_mm", 155.0, "distinct"),
    ("future schema", _set("schema_version", 2), "schema_version", 2, "integer in 1..1"),
    ("zero elements per segment", _set("shafts.elements_per_segment", 0), "shafts.elements_per_segment", 0,
     "integer in 1..20"),
    ("pairs out of order", _set("pairs.1.id", 3), "pairs[1].id", 3, "2"),
]


@pytest.mark.parametrize(("mutate", "name", "value", "allowed"), [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_malformed_description_raises_parameter_error(raw, mutate, name, value, allowed):
    data = mutate(copy.deepcopy(raw))
    with pytest.raises(ParameterError) as info:
        transmission_from_dict(data)
    err = info.value
    msg = str(err)
    assert err.name == name
    assert repr(err.name) in msg
    if value is not None:
        if isinstance(value, float) and math.isnan(value):
            assert "nan" in msg
        else:
            assert repr(value) in msg
    assert allowed in err.allowed and allowed in msg


BAD_ARGS = [
    ("speed 6", lambda t: t.speed(6), "speed", "1..5"),
    ("speed 0", lambda t: t.speed(0), "speed", "1..5"),
    ("speed as text", lambda t: t.speed("1"), "speed", "1..5"),
    ("speed as bool", lambda t: t.speed(True), "speed", "1..5"),
    ("pair 9", lambda t: t.pair(9), "pair", "1..5"),
    ("member name", lambda t: t.pair(1).base_radius("left"), "member", "'input', 'output'"),
    ("role of the laden pair list", lambda t: t.speed(1).role(7), "pair", "[1, 2, 3, 4, 5]"),
    ("missing file", lambda t: load_transmission("/nonexistent/gearbox.toml"), "path", "existing TOML"),
]


@pytest.mark.parametrize(("call", "name", "allowed"), [b[1:] for b in BAD_ARGS], ids=[b[0] for b in BAD_ARGS])
def test_bad_arguments_raise_parameter_error(tr, call, name, allowed):
    with pytest.raises(ParameterError) as info:
        call(tr)
    assert info.value.name == name
    assert allowed in str(info.value)


def test_invalid_toml_syntax(tmp_path: Path):
    p = tmp_path / "broken.toml"
    p.write_text("[engine\ninertia = 0.1\n", encoding="utf-8")
    with pytest.raises(ParameterError) as info:
        load_transmission(p)
    assert info.value.name == "path" and "valid TOML" in str(info.value)
