"""The model and its exact flow: input checks, the package's exact solver, DOP853, monodromy, Liouville."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from rattle import HarmonicDrive, ParameterError, RattlePair, solve_pair_exact, thesis_drive, thesis_pair
from rattle.analysis.periodic import PWLProblem, integrate, kahraman_singh, period_map

ND_PAIR = RattlePair(1.0, 1.0, 1.0, stiffness=1.0, half_backlash=1.0, damping_coefficient=0.2)
ND_DRIVE = HarmonicDrive([0.2], [0.5], phases=[math.pi / 2], offset=0.05)


@pytest.mark.parametrize(("field", "value"), [("mass", 0.0), ("damping", -1.0), ("contact_stiffness", 0.0),
                                              ("half_backlash", -0.1), ("amplitude", -1.0), ("frequency", 0.0),
                                              ("mean_force", math.nan), ("frequency", "fast")])
def test_bad_input_raises_parameter_error(field, value):
    with pytest.raises(ParameterError):
        PWLProblem(**{field: value})


def test_undamped_resonance_of_a_region_is_rejected():
    with pytest.raises(ParameterError):
        PWLProblem(contact_stiffness=4.0, amplitude=0.1, frequency=2.0)


def test_from_pair_reproduces_the_package_excitation():
    p = PWLProblem.from_pair(ND_PAIR, ND_DRIVE)
    t = np.linspace(0.0, 20.0, 7)
    me, rb1 = ND_PAIR.effective_mass, ND_PAIR.base_radius_driving
    expected = me * (rb1 * ND_DRIVE(t) + ND_PAIR.drag_acceleration)
    assert np.allclose(p.forcing(t), expected, atol=1e-15)
    assert p.contact_damping == ND_PAIR.damping and p.damping == 0.0 and p.stiffness == 0.0
    with pytest.raises(ParameterError):
        PWLProblem.from_pair(ND_PAIR, HarmonicDrive([1.0, 2.0], [1.0, 2.0]))


@pytest.mark.parametrize(("pair", "drive", "span"), [(ND_PAIR, ND_DRIVE, (0.0, 80.0)),
                                                     (thesis_pair(), thesis_drive(), (0.0, 0.3))])
def test_flow_matches_rattle_exact_solver(pair, drive, span):
    p = PWLProblem.from_pair(pair, drive)
    ours = integrate(p, np.zeros(2), *span, monodromy=False)
    ref = solve_pair_exact(pair, drive, span)
    assert len(ours.events) == ref.n_switches
    assert max(abs(a.t - b.t) for a, b in zip(ours.events, ref.events, strict=True)) < 1e-9 * (span[1] - span[0])
    assert [(a.side, a.entered) for a in ours.events] == [(b.side, b.entered) for b in ref.events]
    assert np.all(np.abs(ours.z - ref.y[-1]) / p.state_scale < 1e-8)


def test_flow_matches_dop853_for_kahraman_singh():
    p = kahraman_singh(amplitude=0.1, frequency=0.9)
    sol = solve_ivp(lambda t, z: [z[1], p.acceleration(t, z[0], z[1])], (0.0, 60.0), [0.0, 0.0], method="DOP853",
                    rtol=1e-12, atol=1e-13)
    assert np.abs(integrate(p, np.zeros(2), 0.0, 60.0).z - sol.y[:, -1]).max() < 1e-8


def _fd_monodromy(p, z, n=1, d=1e-6):
    return np.column_stack([(period_map(p, z + d * e, n, monodromy=False).z
                             - period_map(p, z - d * e, n, monodromy=False).z) / (2 * d) for e in np.eye(2)])


@pytest.mark.parametrize("problem", [kahraman_singh(amplitude=0.1, frequency=0.9),
                                     PWLProblem.from_pair(ND_PAIR, ND_DRIVE)])
def test_monodromy_with_saltation_equals_finite_differences_and_liouville(problem):
    z = np.array([0.3, 0.1])
    res = period_map(problem, z, 2)
    assert len(res.events) >= 2
    assert np.abs(res.monodromy - _fd_monodromy(problem, z, 2)).max() < 1e-7
    assert abs(np.linalg.det(res.monodromy) / math.exp(res.trace_integral) - 1.0) < 1e-12


def test_liouville_closed_forms():
    ks = kahraman_singh(amplitude=0.02, frequency=1.1)
    res = period_map(ks, np.array([1.1, 0.0]), 3)
    assert abs(np.linalg.det(res.monodromy) - math.exp(-0.1 * 3 * ks.period)) < 1e-13  # global damping 2ζ
    rp = PWLProblem.from_pair(ND_PAIR, ND_DRIVE)  # contact-only damping: exp(-c/m · time in contact)
    res = period_map(rp, np.array([0.0, 0.0]), 4)
    t_contact = sum(tb - ta for ta, r, _, _, tb in res.segments if r != 0)
    assert abs(np.linalg.det(res.monodromy) - math.exp(-0.2 * t_contact)) < 1e-13


# ----------------------------------------------------------------------------------------- forcing law
def _law(c: float):
    """``F_a = c Ω²`` (an unbalance-like force), zero phase."""
    return lambda w: (c * w * w, 0.0)


def _no_impact_amplitude(c: float, w: np.ndarray, zeta: float = 0.05) -> np.ndarray:
    """Closed form of the in-contact (no-impact) KS response amplitude under ``F_a = c Ω²``."""
    return c * w**2 / np.sqrt((1.0 - w**2) ** 2 + (2.0 * zeta * w) ** 2)


def test_forcing_law_reproduces_the_fixed_amplitude_problem_at_each_frequency():
    from rattle.analysis.periodic import find_periodic_orbit

    c = 0.05
    base = kahraman_singh(amplitude=0.0)
    for w in (0.6, 0.85, 1.2):  # the last two impact: F_a = c Ω² is then large enough
        law = base.replace(forcing_law=_law(c), frequency=w)
        fixed = kahraman_singh(amplitude=c * w * w, frequency=w)
        assert law.amplitude == pytest.approx(c * w * w, rel=1e-15) and law.phase == 0.0
        o_law, o_fix = find_periodic_orbit(law), find_periodic_orbit(fixed)
        assert np.max(np.abs(o_law.z0 - o_fix.z0)) < 1e-9
        assert np.allclose(o_law.multipliers, o_fix.multipliers, atol=1e-9)


def test_forcing_law_is_followed_by_continuation_and_harmonic_balance():
    from rattle.analysis.periodic import continue_harmonic_balance, continue_orbits

    c = 0.02  # no impact on [0.5, 0.8]: c Ω² / |D(Ω)| < F_m = 0.1 there
    p = kahraman_singh(amplitude=0.0, frequency=0.5).replace(forcing_law=_law(c))
    br = continue_orbits(p, "frequency", (0.5, 0.8), analyse=False)
    assert br.values[-1] == pytest.approx(0.8) and all(r == "no_impact" for r in br.regimes)
    amp = 0.5 * (br.x_max - br.x_min)
    assert np.max(np.abs(amp - _no_impact_amplitude(c, br.values))) < 1e-9
    assert np.max(np.abs(0.5 * (br.x_max + br.x_min) - 1.1)) < 1e-9  # mean b + F_m
    hb = continue_harmonic_balance(p, 1, (0.5, 0.8))
    hb_amp = np.hypot(hb.coefficients[:, 1], hb.coefficients[:, 2])
    assert hb.frequencies[-1] == pytest.approx(0.8)
    assert np.max(np.abs(hb_amp - _no_impact_amplitude(c, hb.frequencies))) < 1e-9


@pytest.mark.parametrize("law", [42.0, lambda w: -1.0, lambda w: (-0.1, 0.0), lambda w: (0.1, 0.0, 1.0)])
def test_bad_forcing_law_raises_parameter_error(law):
    with pytest.raises(ParameterError):
        kahraman_singh(frequency=0.9).replace(forcing_law=law)


def test_amplitude_cannot_be_continued_under_a_forcing_law():
    p = kahraman_singh(frequency=0.9).replace(forcing_law=_law(0.1))
    with pytest.raises(ParameterError):
        p.with_parameter("amplitude", 0.2)
