"""Backlash contact law (Zhao 2002, eq 2.11 in our sign): regions, force, derivatives, validation."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from rattle.components.contact import BacklashContact
from rattle.errors import ParameterError

K, C, B = 2.0e8, 1.0e3, 1.25e-4


@pytest.fixture
def law() -> BacklashContact:
    return BacklashContact(stiffness=K, damping=C, half_backlash=B)


def test_region_labels_scalar_and_vector(law: BacklashContact) -> None:
    assert law.region(2e-4) == 1
    assert law.region(-2e-4) == -1
    assert law.region(0.0) == 0
    assert law.region(B) == 0 and law.region(-B) == 0  # the boundary belongs to free flight
    q = np.array([-3e-4, -B, -1e-5, 0.0, 1e-5, B, 3e-4])
    np.testing.assert_array_equal(law.region(q), [-1, 0, 0, 0, 0, 0, 1])


def test_force_by_hand(law: BacklashContact) -> None:
    # drive side: k (q - b) + c q'
    assert law.force(2e-4, 0.01) == pytest.approx(K * (2e-4 - B) + C * 0.01, rel=1e-15)
    # coast side: k (q + b) + c q'
    assert law.force(-2e-4, -0.02) == pytest.approx(K * (-2e-4 + B) + C * -0.02, rel=1e-15)
    # free flight: no force and no damping
    assert law.force(1e-4, 5.0) == 0.0


def test_force_is_odd(law: BacklashContact) -> None:
    rng = np.random.default_rng(1)
    q = rng.uniform(-5e-4, 5e-4, 200)
    v = rng.uniform(-0.1, 0.1, 200)
    np.testing.assert_allclose(law.force(-q, -v), -law.force(q, v), rtol=0, atol=1e-9)


def test_force_time_varying_stiffness(law: BacklashContact) -> None:
    k = np.array([1e8, 2e8, 3e8])
    q = np.array([2e-4, 2e-4, -2e-4])
    f = law.force(q, np.zeros(3), k)
    np.testing.assert_allclose(f, [1e8 * 7.5e-5, 2e8 * 7.5e-5, -3e8 * 7.5e-5], rtol=1e-14)
    with pytest.raises(ParameterError) as err:
        law.force(2e-4, 0.0, k=-1.0)
    assert err.value.name == "k"


def test_derivatives_match_finite_differences(law: BacklashContact) -> None:
    for q in (2e-4, -2.5e-4, 0.5e-4):
        for v in (-0.01, 0.02):
            h = 1e-10
            dq = (law.force(q + h, v) - law.force(q - h, v)) / (2 * h)
            dv = (law.force(q, v + 1e-6) - law.force(q, v - 1e-6)) / 2e-6
            assert law.dforce_dq(q) == pytest.approx(dq, rel=1e-6, abs=1e-3)
            assert law.dforce_dqdot(q) == pytest.approx(dv, rel=1e-6, abs=1e-9)
    np.testing.assert_array_equal(law.dforce_dq(np.array([0.0, 3e-4])), [0.0, K])


def test_region_force_matches_force_inside_regions(law: BacklashContact) -> None:
    assert law.region_force(1, 3e-4, 0.01) == pytest.approx(law.force(3e-4, 0.01))
    assert law.region_force(-1, -3e-4, 0.01) == pytest.approx(law.force(-3e-4, 0.01))
    assert law.region_force(0, 3e-4, 0.01) == 0.0


def test_zero_backlash_is_linear() -> None:
    lin = BacklashContact(K, C, 0.0)
    q = np.linspace(-1e-4, 1e-4, 11)
    np.testing.assert_allclose(lin.force(q, 0.3 * np.ones_like(q)), K * q + C * 0.3 * (q != 0), rtol=1e-14)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"stiffness": 0.0, "damping": C, "half_backlash": B}, "stiffness"),
        ({"stiffness": -1.0, "damping": C, "half_backlash": B}, "stiffness"),
        ({"stiffness": math.nan, "damping": C, "half_backlash": B}, "stiffness"),
        ({"stiffness": K, "damping": -1.0, "half_backlash": B}, "damping"),
        ({"stiffness": K, "damping": C, "half_backlash": -1e-6}, "half_backlash"),
        ({"stiffness": K, "damping": C, "half_backlash": math.inf}, "half_backlash"),
        ({"stiffness": "1e8", "damping": C, "half_backlash": B}, "stiffness"),
    ],
)
def test_bad_parameters_raise_parameter_error(kwargs: dict, name: str) -> None:
    with pytest.raises(ParameterError) as err:
        BacklashContact(**kwargs)
    assert err.value.name == name


def test_frozen(law: BacklashContact) -> None:
    with pytest.raises(dataclasses.FrozenInstanceError):
        law.stiffness = 1.0  # type: ignore[misc]
