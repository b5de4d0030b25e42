"""Frequency responses (continuation vs marching sweeps) and harmonic balance vs shooting."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from rattle import HarmonicDrive, ParameterError, RattlePair, SolverError
from rattle.analysis.periodic import (
    PWLProblem,
    continue_harmonic_balance,
    find_periodic_orbit,
    frequency_response,
    hb_error,
    kahraman_singh,
    marching_sweep,
    period_map,
    solve_harmonic_balance,
)
from rattle.viz.periodic import plot_frequency_response


@pytest.fixture(scope="module")
def frf_002():
    return frequency_response(kahraman_singh(amplitude=0.02), (0.7, 1.3), n_probe=3)


def test_frf_marks_one_up_and_one_down_jump(frf_002):
    kinds = sorted(d for _, d in frf_002.jumps)
    assert kinds == ["down", "up"]
    assert len(frf_002.branches) == 1


@pytest.mark.parametrize(("direction", "grid"), [("up", np.arange(0.88, 0.94, 0.01)),
                                                 ("down", np.arange(0.76, 0.84, 0.01))])
def test_fold_frequency_equals_marching_jump_within_the_sweep_step(frf_002, direction, grid):
    fold = next(p.value for p, d in frf_002.jumps if d == direction)
    z0 = frf_002.branches[0].orbits_at(grid[0] if direction == "up" else grid[-1])
    z0 = min(z0, key=lambda o: o.amplitude if direction == "up" else -o.amplitude).z0  # start on the right branch
    sw = marching_sweep(kahraman_singh(amplitude=0.02), grid, direction=direction, z0=z0)
    assert len(sw.jumps) == 1
    lo, hi = sorted(sw.jumps[0].bracket)
    assert lo <= fold <= hi and hi - lo <= 0.0100001


def test_marching_jump_refined_by_bisection_agrees_to_1e_5(frf_002):
    fold = next(p.value for p, d in frf_002.jumps if d == "up")
    br = frf_002.branches[0]
    z0 = min(br.orbits_at(0.9), key=lambda o: o.amplitude).z0
    sw = marching_sweep(kahraman_singh(amplitude=0.02), [0.90, 0.92], z0=z0, refine=True, refine_tol=1e-4)
    lo, hi = sorted(sw.jumps[0].bracket)
    assert sw.jumps[0].refined and hi - lo <= 1e-4 and lo - 1e-6 <= fold <= hi + 1e-6


def test_rattle_pair_frequency_response_and_saltation_multipliers():
    pair = RattlePair(1.0, 1.0, 1.0, stiffness=1.0, half_backlash=1.0, damping_coefficient=0.2)
    p = PWLProblem.from_pair(pair, HarmonicDrive([0.05], [0.5], phases=[math.pi / 2], offset=0.05))
    frf = frequency_response(p, (1.2, 1.6), n_probe=0)
    br = frf.branches[0]
    assert len(br) > 5 and {"single_sided", "no_impact"} <= set(br.regimes)
    assert len(br.points("grazing")) == 1
    o = next(o for o in br.orbits if o.n_impacts > 0)
    d = 1e-6
    fd = np.column_stack([(period_map(o.problem, o.z0 + d * e, monodromy=False).z
                           - period_map(o.problem, o.z0 - d * e, monodromy=False).z) / (2 * d) for e in np.eye(2)])
    assert np.abs(fd - o.monodromy).max() < 1e-7
    assert np.abs(o.monodromy - np.eye(2)).max() > 0.0


def test_plot_frequency_response(frf_002, tmp_path):
    import matplotlib.pyplot as plt

    ax = plot_frequency_response(frf_002, title="KS")
    ax.figure.savefig(tmp_path / "frf.png")
    plt.close(ax.figure)
    assert (tmp_path / "frf.png").stat().st_size > 1000


def test_hb_exact_for_a_no_impact_orbit():
    p = kahraman_singh(amplitude=0.02, frequency=0.7)
    orb = find_periodic_orbit(p)
    for H in (1, 4, 16):
        assert hb_error(solve_harmonic_balance(p, H), orb) < 1e-12


def test_hb_converges_to_shooting_on_an_impacting_orbit():
    p = kahraman_singh(amplitude=0.02, frequency=1.0)
    orb = find_periodic_orbit(p)
    assert orb.regime == "single_sided"
    errs = [hb_error(solve_harmonic_balance(p, H), orb) for H in (1, 2, 4, 8, 16, 32)]
    assert all(b < a for a, b in itertools.pairwise(errs))
    assert errs[0] > 1e-3 and errs[-1] < 1e-6
    slope = np.polyfit(np.log([4, 8, 16, 32]), np.log(errs[2:]), 1)[0]
    assert -4.0 < slope < -1.5  # algebraic, not spectral: the contact force has kinks


def test_hb_continuation_folds_approach_the_shooting_folds(frf_002):
    exact = sorted(p.value for p, _ in frf_002.jumps)
    hb8 = continue_harmonic_balance(kahraman_singh(amplitude=0.02), 8, (0.7, 1.3))
    assert len(hb8.folds) == 2
    assert np.abs(np.sort(hb8.folds) - exact).max() < 1e-4


def test_hb_bad_input():
    p = kahraman_singh()
    with pytest.raises(ParameterError):
        solve_harmonic_balance(p, 0)
    with pytest.raises(ParameterError):
        solve_harmonic_balance(p, 3, guess=[1.0, 2.0])
    with pytest.raises(SolverError):
        solve_harmonic_balance(p.replace(amplitude=0.1, frequency=0.5), 24, max_iter=1)
