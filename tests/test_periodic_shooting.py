"""Robust periodic solves: every frequency of the issue, coexisting orbits by guesses, errors, FET multipliers."""

from __future__ import annotations

import numpy as np
import pytest

from rattle import ParameterError, SolverError, solve_fet_periodic
from rattle.analysis.periodic import find_periodic_orbit, kahraman_singh, make_orbit

OMEGAS = np.round(np.arange(0.70, 1.3001, 0.02), 2)


@pytest.mark.parametrize("amplitude", [0.02, 0.1])
def test_default_start_finds_an_orbit_at_every_frequency(amplitude):
    for w in OMEGAS:
        orb = find_periodic_orbit(kahraman_singh(amplitude=amplitude, frequency=float(w)))
        assert orb.residual < 1e-10
        assert np.all(np.isfinite(orb.multipliers))


def test_linear_limit_no_impact_amplitude_is_the_closed_form():
    z = 0.05
    for w in (0.5, 0.7, 1.3, 1.6):
        orb = find_periodic_orbit(kahraman_singh(zeta=z, amplitude=0.02, frequency=w))
        assert orb.regime == "no_impact"
        assert abs(orb.amplitude - 0.02 / np.hypot(1 - w * w, 2 * z * w)) < 1e-12
        assert abs(orb.x_mean - 1.1) < 1e-12


def test_zero_backlash_is_the_linear_oscillator():
    p = kahraman_singh(amplitude=0.3, frequency=0.95, half_backlash=0.0).replace(mean_force=0.0)
    orb = find_periodic_orbit(p)
    assert orb.regime == "linear"
    assert abs(orb.amplitude - 0.3 / np.hypot(1 - 0.95**2, 0.1 * 0.95)) < 1e-12
    mu = np.exp((-0.05 + 1j * np.sqrt(1 - 0.05**2)) * p.period)
    assert np.abs(np.sort_complex(orb.multipliers) - np.sort_complex([mu, mu.conjugate()])).max() < 1e-12


def test_coexisting_orbits_through_guesses():
    p = kahraman_singh(amplitude=0.02, frequency=0.85)
    found = []
    for guess in ([1.04, 0.07], [0.86, -0.05], [1.2, 0.0]):  # near the three coexisting orbits at Ω = 0.85
        orb = find_periodic_orbit(p, guess=guess, use_march=False)
        if not any(np.abs(orb.z0 - o.z0).max() < 1e-8 for o in found):
            found.append(orb)
    assert len(found) >= 2
    assert {o.regime for o in found} >= {"no_impact", "single_sided"}


def test_unstable_orbit_by_newton_from_a_guess_on_the_branch():
    from rattle.analysis.periodic import continue_orbits

    br = continue_orbits(kahraman_singh(amplitude=0.02, frequency=0.8), bounds=(0.78, 0.93), analyse=False)
    orbs = br.orbits_at(0.85)
    assert len(orbs) == 3 and sum(not o.stable for o in orbs) == 1
    unstable = next(o for o in orbs if not o.stable)
    again = find_periodic_orbit(unstable.problem, guess=unstable.z0 + np.array([1e-3, -1e-3]), use_march=False)
    assert np.abs(again.z0 - unstable.z0).max() < 1e-9 and again.spectral_radius > 1.0


def test_failure_is_a_solver_error_with_residual_history():
    p = kahraman_singh(amplitude=0.02, frequency=0.9)
    with pytest.raises(SolverError) as exc:
        find_periodic_orbit(p, guess=[50.0, 30.0], use_march=False, max_iter=1)
    d = exc.value.diagnostics
    assert d["attempts"] and isinstance(d["residual_history"], list) and d["residual_history"]
    with pytest.raises(ParameterError):
        find_periodic_orbit(p, guess=[np.nan, 0.0])
    with pytest.raises(ParameterError):
        find_periodic_orbit(p, n_periods=0)


def test_multipliers_agree_with_the_package_fet_shooting():
    p = kahraman_singh(amplitude=0.02, frequency=1.0)
    orb = find_periodic_orbit(p)
    fet = solve_fet_periodic(p.to_oscillator(), p.period, method="shooting", order=4, h=0.3, y_guess=orb.z0)
    assert np.abs(fet.y[0] - orb.z0).max() < 1e-9
    mu = np.sort_complex(fet.stats["floquet_multipliers"])
    assert np.abs(mu - np.sort_complex(orb.multipliers)).max() < 1e-8


def test_make_orbit_metrics_are_consistent():
    orb = find_periodic_orbit(kahraman_singh(amplitude=0.1, frequency=1.0))
    _, y = orb.sample(4000)
    assert abs(y[:, 0].max() - orb.x_max) < 1e-6 and abs(y[:, 0].min() - orb.x_min) < 1e-6
    assert abs(np.sqrt(np.mean(y[:, 0] ** 2)) - orb.x_rms) < 1e-9
    assert make_orbit(orb.problem, orb.z0).residual < 1e-10
