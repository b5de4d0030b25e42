"""Multi-stage clutch damper (Zhao 2002, eq 2.13)."""

import math

import numpy as np
import pytest

from rattle.components.clutch import ClutchDamper
from rattle.errors import ParameterError

DEG = math.pi / 180.0


def test_reconstructed_values_by_hand():
    cl = ClutchDamper.reconstructed()
    # coast transition at -13 deg: K2*beta2 + K3*(beta3 - beta2) = 30*(-3°) + 450*(-10°)
    expected = 30.0 * (-3 * DEG) + 450.0 * (-10 * DEG)
    assert float(cl.torque(-13 * DEG)) == pytest.approx(expected, rel=1e-12)
    assert expected == pytest.approx(-80.11, abs=0.01)
    # drive operating point for 150 N·m: beta1 + (150 - K2*beta1)/K1 = 12.449 deg
    assert math.degrees(cl.windup(150.0)) == pytest.approx(3 + (150 - 30 * 3 * DEG) / 900 / DEG, rel=1e-12)


def test_continuous_at_every_breakpoint():
    cl = ClutchDamper.reconstructed()
    for beta in cl.breakpoints:
        left, right = cl.torque(beta - 1e-12), cl.torque(beta + 1e-12)
        assert abs(float(left - right)) < 1e-8


@pytest.mark.parametrize(("delta_deg", "k"), [(10.0, 900.0), (1.0, 30.0), (-8.0, 450.0), (-20.0, 5000.0)])
def test_stage_slopes(delta_deg, k):
    cl = ClutchDamper.reconstructed()
    d = delta_deg * DEG
    slope = float(cl.torque(d + 1e-6) - cl.torque(d - 1e-6)) / 2e-6
    assert slope == pytest.approx(k, rel=1e-6)
    assert float(cl.stiffness(d)) == k


def test_windup_inverts_torque():
    cl = ClutchDamper.reconstructed()
    for tq in np.linspace(-300.0, 300.0, 61):
        assert float(cl.torque(cl.windup(tq))) == pytest.approx(tq, abs=1e-9)


@pytest.mark.parametrize(
    ("field", "value"),
    [("k1", -1.0), ("k2", 0.0), ("k4", float("inf")), ("beta1", -0.01), ("beta2", 0.02), ("beta3", -0.01)],
)
def test_bad_input_names_parameter(field, value):
    kw = dict(k1=900.0, k2=30.0, k3=450.0, k4=5000.0, beta1=3 * DEG, beta2=-3 * DEG, beta3=-13 * DEG)
    kw[field] = value
    with pytest.raises(ParameterError) as err:
        ClutchDamper(**kw)
    assert err.value.name == field and repr(value) in str(err.value)
