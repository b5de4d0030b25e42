"""Cai tooth-pair stiffness, synthesized mesh stiffness and calibration (rattle.components.mesh)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rattle.components.mesh import MeshStiffness, cai_coefficient, iso6336_mean_stiffness, tooth_pair_stiffness
from rattle.errors import ParameterError
from rattle.transmission.load import load_transmission
from rattle.transmission.mesh_of import pair_mesh_stiffness

DEG = math.pi / 180.0


def _thesis_like(eps: float, eps_alpha: float, beta_deg: float, normalization: str = "B") -> MeshStiffness:
    # the two cases of Zhao (2002) Figs 4.3/4.4 as reconstructed in parameters.md §2.5 (b/H = 3.2)
    ca = 0.322 * (beta_deg - 5.0) + 0.23 * 3.2 - 23.26
    return MeshStiffness(eps=eps, eps_alpha=eps_alpha, ca=ca, kp=1.0, teeth=20, normalization=normalization)


LOW = (1.88, 1.55, 7.9)
HIGH = (2.79, 1.50, 32.4)


@pytest.fixture(scope="module")
def tr():
    return load_transmission()


def test_cai_coefficient_eq_4_2():
    # 0.322 (beta - 5) + 0.23 b/H - 23.26, beta in degrees
    assert cai_coefficient(32.557 * DEG, 18e-3, 4.5e-3) == pytest.approx(0.322 * 27.557 + 0.23 * 4 - 23.26)
    assert cai_coefficient(5.0 * DEG, 1.0, 1.0) == pytest.approx(0.23 - 23.26)


def test_tooth_pair_shape():
    m = _thesis_like(*HIGH)
    s = np.linspace(-0.5, m.eps + 0.5, 2001)
    k = m.tooth_pair(s)
    assert np.all(k[(s < 0) | (s > m.eps)] == 0.0)
    assert m.tooth_pair(m.eps / 2) == pytest.approx(1.0)  # k_p at mid-contact
    inside = (s >= 0) & (s <= m.eps)
    np.testing.assert_allclose(m.tooth_pair(s[inside]), m.tooth_pair(m.eps - s[inside]), rtol=1e-12)
    # contact starts and ends near zero stiffness: exp(C_a (8/9)^3) for normalisation B
    assert float(m.tooth_pair(0.0)) == pytest.approx(math.exp(m.ca * (1 / 1.125) ** 3), rel=1e-12)
    low = _thesis_like(*LOW)
    assert float(low.tooth_pair(0.0)) == pytest.approx(3e-7, rel=0.2)  # parameters.md §2.5
    assert float(m.tooth_pair(0.0)) == pytest.approx(7e-5, rel=0.1)
    # the functional and the class agree
    np.testing.assert_allclose(tooth_pair_stiffness(s, m.eps, m.eps_alpha, m.ca), k)


@pytest.mark.parametrize("case", [LOW, HIGH])
@pytest.mark.parametrize("norm", ["A", "B"])
def test_mean_by_quadrature_of_the_synthesis_equals_the_identity(case, norm):
    m = _thesis_like(*case, normalization=norm)
    # independent route: average the synthesized K over one period on a fine periodic grid
    s = (np.arange(200_000) + 0.5) / 200_000
    k_mean_numeric = float(np.mean(m.at_phase(s)))
    assert k_mean_numeric == pytest.approx(m.mean, rel=1e-6)


def test_period_is_t_z_in_time_and_two_pi_over_z_in_angle():
    m = _thesis_like(*HIGH)
    omega = 19.4  # [rad/s]
    tz = m.mesh_period(omega)
    assert tz == pytest.approx(2 * math.pi / (m.teeth * omega))
    # staggered samples: K jumps by k(0) ~ 1e-4 k_p where a tooth pair enters, so avoid sampling exactly there
    t = (np.arange(3000) + 0.37) * (3 * tz / 3000)
    np.testing.assert_allclose(m.at_time(t + tz, omega), m.at_time(t, omega), rtol=1e-9)
    # not periodic over half a mesh period (it is a genuine t_z-periodic function)
    assert np.max(np.abs(m.at_time(t + tz / 2, omega) - m.at_time(t, omega))) > 0.01 * m.mean
    phi = omega * t
    np.testing.assert_allclose(m.at_angle(phi), m.at_time(t, omega), rtol=1e-9)
    np.testing.assert_allclose(m.at_angle(phi + 2 * math.pi / m.teeth), m.at_angle(phi), rtol=1e-9)


@pytest.mark.parametrize("case", [LOW, HIGH, (2.56, 1.30, 31.6), (1.0, 1.0, 0.0), (3.0, 1.4, 30.0)])
def test_tooth_pairs_in_contact_between_floor_and_ceil(case):
    m = _thesis_like(*case)
    s = (np.arange(100_000) + 0.5) / 100_000
    n = m.pairs_in_contact(s)
    assert n.min() >= math.floor(m.eps) and n.max() <= math.ceil(m.eps)
    # on average exactly eps pairs are engaged (each spends eps base pitches in contact)
    assert float(np.mean(n)) == pytest.approx(m.eps, abs=1e-4)


def test_ripple_larger_at_low_contact_ratio():
    # Zhao (2002) Figs 4.3/4.4: eps = 1.88 fluctuates much more than eps = 2.79
    low, high = _thesis_like(*LOW), _thesis_like(*HIGH)
    assert low.ripple() == pytest.approx(1.17, abs=0.02)  # parameters.md §2.5
    assert high.ripple() == pytest.approx(0.19, abs=0.02)
    assert low.ripple() > 3 * high.ripple()
    assert low.mean == pytest.approx(0.68, abs=0.01) and high.mean == pytest.approx(1.17, abs=0.01)


def test_normalisation_a_contradicts_the_thesis_figures():
    # parameters.md §2.3: with normalisation A the low-eps pair ripples *less*, against Figs 4.3/4.4
    assert _thesis_like(*LOW, "A").ripple() < _thesis_like(*HIGH, "A").ripple()


def test_reconstructed_pairs(tr):
    # parameters.md §2.5 (normalisation B, k_p = 1): Kbar/k_p and ripple
    expected = {1: (1.19, 0.20), 2: (1.07, 0.09), 3: (1.13, 0.16), 4: (1.04, 0.05), 5: (1.07, 0.10)}
    for p in tr.pairs:
        assert p.eps > 2.5
        m = MeshStiffness(p.geometry.eps, p.geometry.eps_alpha, p.cai_coefficient)
        assert m.mean == pytest.approx(expected[p.id][0], abs=0.01)
        assert m.ripple() == pytest.approx(expected[p.id][1], abs=0.01)
        assert m.ripple() < 0.25  # "with eps > 2.5 the ripple barely matters" (§4.4)


def test_calibration_hits_the_target_mean(tr):
    p = tr.pair(2)
    m = pair_mesh_stiffness(p)
    assert m.mean == pytest.approx(p.laden_stiffness, rel=1e-10)
    assert m.teeth == p.teeth_input
    m2 = pair_mesh_stiffness(p, 1.0e8, member="output", normalization="A")
    assert m2.mean == pytest.approx(1.0e8, rel=1e-10) and m2.teeth == p.teeth_output
    # calibration only scales: the shape (ripple) is unchanged
    assert m.calibrated(3e8).ripple() == pytest.approx(m.ripple(), rel=1e-12)


def test_iso6336_mean_stiffness_by_hand():
    # pair 1 of parameters.md §4.3: c_gamma_alpha ~ 13.6 N/(mm·µm), kbar = 2.44e8 N/m
    zn1, zn2, beta, ea, b = 20.72, 73.33, 32.557 * DEG, 1.268, 18e-3
    q = 0.04723 + 0.15551 / zn1 + 0.25791 / zn2
    c = 0.8 * 1.0 * 0.975 * math.cos(beta) / q
    assert c * (0.75 * ea + 0.25) == pytest.approx(13.6, abs=0.1)
    assert iso6336_mean_stiffness(zn1, zn2, beta, ea, b) == pytest.approx(c * (0.75 * ea + 0.25) * 18 * 1e6)


def test_scalar_fast_path_matches_the_array_path(tr):
    for p in tr.pairs:
        for norm in ("A", "B"):
            m = pair_mesh_stiffness(p, normalization=norm)
            phi = np.linspace(-2.0, 7.0, 997)
            np.testing.assert_allclose([m.angle_scalar(x) for x in phi], m.at_angle(phi), rtol=1e-13)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"eps": 0.9, "eps_alpha": 0.9, "ca": -13.0}, "eps"),
        ({"eps": 2.5, "eps_alpha": 1.3, "ca": 1.0}, "ca"),
        ({"eps": 2.5, "eps_alpha": 1.3, "ca": -13.0, "normalization": "C"}, "normalization"),
        ({"eps": 2.5, "eps_alpha": 1.3, "ca": -13.0, "kp": 0.0}, "kp"),
        ({"eps": 2.5, "eps_alpha": 1.3, "ca": -13.0, "teeth": 0}, "teeth"),
        ({"eps": float("nan"), "eps_alpha": 1.3, "ca": -13.0}, "eps"),
    ],
)
def test_bad_mesh_arguments(kwargs, name):
    with pytest.raises(ParameterError) as info:
        MeshStiffness(**kwargs)
    assert info.value.name == name


def test_bad_calibration_arguments(tr):
    m = _thesis_like(*HIGH)
    with pytest.raises(ParameterError):
        m.calibrated(-1.0)
    with pytest.raises(ParameterError):
        m.mesh_period(0.0)
    with pytest.raises(ParameterError):
        pair_mesh_stiffness(tr.pair(1), "loaded")
