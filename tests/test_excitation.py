"""Engine excitation (Zhao 2002, eq 4.12)."""

import math

import numpy as np
import pytest

from rattle.components.excitation import EngineTorque
from rattle.errors import ParameterError


def test_thesis_values_by_hand():
    tau = EngineTorque.thesis()
    t = np.array([0.0, math.pi / (2 * 38.8), math.pi / 38.8, 3 * math.pi / (2 * 38.8)])
    np.testing.assert_allclose(tau.torque(t), [150.0, 190.0, 150.0, 110.0], atol=1e-12)
    assert tau.period == pytest.approx(2 * math.pi / 38.8)
    # four-stroke I4: two firing pulses per revolution -> one revolution is two periods
    assert tau.revolution_period() == pytest.approx(2 * tau.period)
    assert tau.relative_fluctuation == pytest.approx(40 / 150)


def test_derivative_matches_finite_difference():
    tau = EngineTorque(mean=20.0, amplitudes=(5.0, 2.0), frequencies=(100.0, 200.0), phases=(0.3, -1.0))
    t = np.linspace(0.0, 0.2, 101)
    h = 1e-6
    fd = (tau.torque(t + h) - tau.torque(t - h)) / (2 * h)
    np.testing.assert_allclose(tau.derivative(t), fd, rtol=1e-6, atol=1e-5)


def test_mean_over_period_is_mean_torque():
    tau = EngineTorque.thesis()
    t = np.linspace(0.0, tau.period, 20001)
    assert np.trapezoid(tau.torque(t), t) / tau.period == pytest.approx(150.0, rel=1e-9)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"mean": float("nan")}, "mean"),
        ({"mean": 1.0, "amplitudes": (-1.0,), "frequencies": (1.0,)}, "amplitudes[0]"),
        ({"mean": 1.0, "amplitudes": (1.0,), "frequencies": (0.0,)}, "frequencies[0]"),
        ({"mean": 1.0, "amplitudes": (1.0, 2.0), "frequencies": (1.0,)}, "frequencies"),
        ({"mean": 1.0, "amplitudes": (1.0,), "frequencies": (1.0,), "phases": (0.0, 1.0)}, "phases"),
        ({"mean": "150"}, "mean"),
    ],
)
def test_bad_input_names_parameter(kwargs, name):
    with pytest.raises(ParameterError) as err:
        EngineTorque(**kwargs)
    assert err.value.name == name
    assert name in str(err.value)
