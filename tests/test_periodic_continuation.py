"""Continuation through folds, Floquet multipliers on branches, folds / period doubling / grazing refined."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rattle import ParameterError
from rattle.analysis.periodic import continue_orbits, find_periodic_orbit, kahraman_singh, switch_period_doubling

# grazing of the no-impact KS orbit: amplitude F_a/sqrt((1-Ω²)² + (2ζΩ)²) equal to F_m (closed form)
_Y = np.roots([1.0, -1.99, 0.96])  # Ω² for F_a = 0.02, F_m = 0.1, ζ = 0.05
GRAZE_EXACT = np.sort(np.sqrt(_Y))


@pytest.fixture(scope="module")
def branch_002():
    return continue_orbits(kahraman_singh(amplitude=0.02, frequency=0.7), bounds=(0.7, 1.3))


def test_branch_passes_both_folds_with_a_multiplier_at_plus_one(branch_002):
    br = branch_002
    folds = br.points("fold")
    assert len(folds) == 2 and all(f.refined for f in folds)
    assert {f.details["parameter_extremum"] for f in folds} == {"max", "min"}
    for f in folds:
        assert np.min(np.abs(f.multipliers - 1.0)) < 1e-8
        assert f.orbit.residual < 1e-10
    w = sorted(f.value for f in folds)
    assert abs(w[0] - 0.797990) < 2e-6 and abs(w[1] - 0.909334) < 2e-6
    # stability changes exactly at the folds: the middle part is unstable
    st = br.stable
    assert st[0] and st[-1] and not st.all()


def test_grazing_points_equal_the_closed_form(branch_002):
    gr = branch_002.points("grazing")
    assert len(gr) == 2
    assert np.abs(np.sort([g.value for g in gr]) - GRAZE_EXACT).max() < 1e-9
    for g in gr:
        assert g.details["boundary"] == 1.0 and g.orbit.graze_margin < 1e-6
        assert {g.details["impacts_before"], g.details["impacts_after"]} == {(0, 0), (1, 0)}
    assert len(branch_002.points("impact_change")) == 2


def test_liouville_and_unit_circle_along_the_branch(branch_002):
    for o in branch_002.orbits:
        assert abs(np.linalg.det(o.monodromy) - math.exp(-0.1 * o.period)) < 1e-12
        assert o.stable == (o.spectral_radius < 1.0)


def test_coexisting_orbits_from_the_branch(branch_002):
    orbs = branch_002.orbits_at(0.85)
    assert len(orbs) == 3
    assert sorted(o.stable for o in orbs) == [False, True, True]
    assert all(o.residual < 1e-10 for o in orbs)


def test_mean_force_continuation_grazes_at_the_closed_form():
    br = continue_orbits(kahraman_singh(amplitude=0.02, frequency=1.0), "mean_force", (0.05, 0.4))
    g = br.points("grazing")
    assert len(g) == 1 and abs(g[0].value - 0.2) < 1e-9  # F_m = F_a / (2ζ) at Ω = 1


def test_fold_in_amplitude_is_a_fold_in_frequency():
    br = continue_orbits(kahraman_singh(amplitude=0.01, frequency=0.9), "amplitude", (0.01, 0.03), h_max=0.1)
    fa = [f for f in br.points("fold") if f.refined]
    assert fa
    f = fa[0]
    p = f.orbit.problem.replace(frequency=0.895)
    start = find_periodic_orbit(p, guess=f.orbit.z0, use_march=False)
    fw = continue_orbits(p, bounds=(0.89, 0.905), start=start, direction=1).points("fold")
    fw += continue_orbits(p, bounds=(0.89, 0.905), start=start, direction=-1).points("fold")
    assert min(abs(x.value - 0.9) for x in fw) < 1e-6


def test_period_doubling_and_switch_to_the_period_two_branch():
    p = kahraman_singh(amplitude=0.1, frequency=0.42)
    br = continue_orbits(p, bounds=(0.39, 0.42), direction=-1)
    pd = br.points("period_doubling")
    assert len(pd) == 1 and abs(pd[0].value - 0.400057) < 1e-5
    assert np.min(np.abs(pd[0].multipliers + 1.0)) < 1e-8
    b2 = switch_period_doubling(br, pd[0], bounds=(0.39, 0.42), max_points=15)
    assert b2.n_periods == 2 and len(b2) > 3
    assert all(o.info["minimal"] == 2 for o in b2.orbits)
    assert b2.values.max() <= pd[0].value + 1e-6  # born at the PD point, on its low side
    near = b2.orbits[int(np.argmax(b2.values))]
    assert np.min(np.abs(near.multipliers - 1.0)) < 0.1  # the period-2 map has a multiplier +1 at the PD


def test_bad_continuation_input():
    p = kahraman_singh()
    with pytest.raises(ParameterError):
        continue_orbits(p, "colour")
    with pytest.raises(ParameterError):
        continue_orbits(p, bounds=(1.2, 1.1))
    with pytest.raises(ParameterError):
        continue_orbits(p, bounds=(1.1, 1.3))
