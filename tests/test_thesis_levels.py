"""The thesis-level readings (rattle/data/thesis_levels.toml) are well formed and sit on their OCR lines."""

from __future__ import annotations

import tomllib
from collections import Counter
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
LEVELS = tomllib.loads((REPO / "rattle" / "data" / "thesis_levels.toml").read_text(encoding="utf-8"))["level"]
ITEMS = {i["id"] for i in tomllib.loads((REPO / "rattle" / "data" / "ledger_items.toml").read_text())["item"]}
OCR = REPO.parent / "shared" / "thesis" / "zhao2002.txt"
KINDS = {"printed": ("value",), "tick": ("value",), "axis": ("lo", "hi"), "claim": ("text",)}


def test_every_reading_is_well_formed_and_every_item_has_one():
    keys = Counter((lv["item"], lv["key"]) for lv in LEVELS)
    assert [k for k, n in keys.items() if n > 1] == []
    for lv in LEVELS:
        assert lv["item"] in ITEMS, lv["item"]
        assert lv["kind"] in KINDS, lv
        assert all(f in lv for f in KINDS[lv["kind"]]), lv
        assert lv["confidence"] in ("high", "medium", "low") and len(lv["ocr_text"]) <= 80
    assert {lv["item"] for lv in LEVELS} == ITEMS


@pytest.mark.skipif(not OCR.is_file(), reason="the thesis OCR text is not part of the repository")
def test_every_reading_sits_on_its_ocr_line():
    lines = OCR.read_text(encoding="utf-8", errors="replace").splitlines()
    bad = [f"{lv['item']}:{lv['key']} line {lv['ocr_line']}" for lv in LEVELS
           if not (1 <= lv["ocr_line"] <= len(lines) and lv["ocr_text"] in lines[lv["ocr_line"] - 1])]
    assert bad == []


# ----------------------------------------------------------------------------- studies of the thesis levels
import math  # noqa: E402

import numpy as np  # noqa: E402

from rattle.errors import ParameterError  # noqa: E402
from rattle.models.baseline import build_baseline  # noqa: E402
from rattle.thesis import levels, nt350, parametric  # noqa: E402
from rattle.transmission import load_transmission  # noqa: E402


def _chain_inertia(tr) -> float:
    """Inertia of the rigid speed-1 chain seen from the input [kg·m²]: the rigid-body mode of K, scaled to 1 at
    the input, in the quadratic form of M (independent of the studies under test)."""
    model = build_baseline(tr, 1, shafts="rigid")
    w, v = np.linalg.eigh(model.K_linear)
    mode = v[:, int(np.argmin(np.abs(w)))]
    mode = mode / mode[model.dof_names.index("input")]
    return float(mode @ model.M @ mode)


def test_thesis_level_reads_the_data_file_and_rejects_unknown_keys():
    lv = levels.thesis_level("Fig 4.11-4.14", "fc_max_p5")
    assert (lv["value"], lv["unit"], lv["ocr_line"]) == (4.0, "N", 3015)
    with pytest.raises(ParameterError):
        levels.thesis_level("Fig 4.11-4.14", "no such key")


def test_stiffness_for_inverts_a_power_law_and_rejects_bad_input():
    ks = [1e6, 1e7, 1e8]
    assert levels.stiffness_for(30.0, ks, [3.0 * (k / 1e6) ** 0.5 for k in ks]) == pytest.approx(1e8, rel=1e-9)
    with pytest.raises(ParameterError):
        levels.stiffness_for(1.0, ks, [1.0, -1.0, 2.0])


def test_rotation_from_rest_is_the_drift_of_the_chain_inertia():
    # from rest with the mean reacted, J theta'' = tau_a sin(wt): theta(t) = tau_a/(J w) (t - sin(wt)/w)
    tr = load_transmission()
    rot = nt350.pinion_rotations(tr, 1.0, times=(1.0,))
    j, w = _chain_inertia(tr), 38.8
    expected = 40.0 / (j * w) * (1.0 - math.sin(w) / w)
    assert rot["numbers"]["2"]["theta_1s_rad"] == pytest.approx(expected, rel=0.03)
    assert rot["numbers"]["2"]["omega_min_rad_s"] > -1.0  # starts at rest and never runs backwards by much


def test_baseline_drive_is_the_torque_over_the_chain_inertia():
    tr = load_transmission()
    pair, drive = nt350.baseline_drive(tr)
    assert float(np.max(drive.amplitudes)) == pytest.approx(40.0 / _chain_inertia(tr), rel=0.03)
    assert pair.half_backlash == pytest.approx(1.25e-4)


def test_drag_that_ends_impacts_is_the_drag_that_holds_the_gear_on_its_pinion():
    # the loose gear never leaves the drive flank once the drag exceeds I_g (r_b,d / r_b,g) a_d
    tr = load_transmission()
    pair, drive = nt350.baseline_drive(tr)
    holding = pair.driven_inertia * pair.base_radius_driving / pair.base_radius_driven * float(np.max(drive.amplitudes))
    rec = levels.drag_modes(tr, settle_periods=4, n_periods=6, bisection_steps=10)
    assert rec["modes"][0] in ("double-sided", "irregular") and rec["modes"][-1] == "no impact"
    assert rec["no_impact_drag"] == pytest.approx(holding, rel=0.02)


def test_contact_stiffness_study_follows_the_square_root_law_of_linear_impacts():
    st = levels.contact_stiffness_study([1e6, 1e8], pairs=(2,), settle_periods=4, n_periods=6,
                                        samples_per_period=1024)
    e1, force = st["pairs"]["2"]["e1"], st["pairs"]["2"]["max_force_N"]
    assert e1[1] > e1[0] and force[1] > force[0]
    assert 0.3 < st["slopes"]["2"]["e1"] < 0.7 and 0.3 < st["slopes"]["2"]["max_force"] < 0.7


def test_five_drag_modes_match_the_thesis_only_without_the_vehicle():
    settings = {"thesis": parametric.explorer_setting(4, 6, 1024),
                "vehicle": parametric.explorer_setting(4, 6, 1024, load_transmission(configuration="vehicle"))}
    five = parametric.five_drags(settings, bisection_steps=6)
    thesis, vehicle = five["records"]["thesis"]["modes"], five["records"]["vehicle"]["modes"]
    assert [parametric._rattles(m) for m in thesis] == list(parametric.THESIS_MODES)
    assert vehicle[1:] == ["no impact"] * 4
