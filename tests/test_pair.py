"""Rattle pair model, drives and the solve_pair front end: derived values and input validation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rattle.components.drives import HarmonicDrive, PiecewiseLinearDrive
from rattle.errors import ParameterError
from rattle.models.pair import RattlePair, thesis_drive, thesis_pair
from rattle.solvers.pair_methods import SOLVER_METHODS, solve_pair

I2, R1, R2, K, B = 1.05e-3, 20.65e-3, 43.72e-3, 2.39e8, 1.25e-4


def make(**kw) -> RattlePair:
    args = {
        "driven_inertia": I2,
        "base_radius_driving": R1,
        "base_radius_driven": R2,
        "stiffness": K,
        "half_backlash": B,
        "damping_ratio": 0.05,
    }
    args.update(kw)
    return RattlePair(**args)


def test_derived_values_by_hand() -> None:
    p = make()
    me = 1.05e-3 / 43.72e-3**2  # 0.549325 kg
    assert p.effective_mass == pytest.approx(me, rel=1e-14)
    assert p.effective_mass == pytest.approx(0.5493, abs=1e-4)
    assert p.natural_frequency == pytest.approx(math.sqrt(2.39e8 / me), rel=1e-14)
    assert p.natural_frequency == pytest.approx(2.086e4, rel=1e-3)  # parameters.md §4.3: ≈ 2.1e4 rad/s
    assert p.damping == pytest.approx(2 * 0.05 * math.sqrt(2.39e8 * me), rel=1e-14)
    assert 670 < p.damping < 1150  # parameters.md §4.3 range
    assert p.zeta == pytest.approx(0.05, rel=1e-14)
    assert p.drag_acceleration == 0.0
    assert make(drag_torque=0.1).drag_acceleration == pytest.approx(0.1 / (R2 * me), rel=1e-14)


def test_damping_coefficient_variant_and_contact_law() -> None:
    p = make(damping_ratio=None, damping_coefficient=800.0)
    assert p.damping == 800.0
    assert p.zeta == pytest.approx(800.0 / (2 * math.sqrt(K * p.effective_mass)))
    law = p.contact
    assert (law.stiffness, law.damping, law.half_backlash) == (K, 800.0, B)


def test_excitation_formula() -> None:
    p = make(drag_torque=0.05)
    drive = HarmonicDrive([300.0], [38.8], [0.3], offset=10.0)
    t = np.linspace(0, 0.2, 7)
    expected = R1 * (10.0 + 300.0 * np.sin(38.8 * t + 0.3)) + 0.05 / (R2 * p.effective_mass)
    np.testing.assert_allclose(p.excitation(drive, t), expected, rtol=1e-14)


def test_time_varying_stiffness_needs_reference() -> None:
    with pytest.raises(ParameterError) as err:
        make(stiffness=lambda t: 2e8 + 0 * t)
    assert err.value.name == "reference_stiffness"
    p = make(stiffness=lambda t: 2e8 * (1 + 0.1 * np.sin(t)), reference_stiffness=2e8)
    assert p.time_varying
    assert p.natural_frequency == pytest.approx(math.sqrt(2e8 / p.effective_mass))
    assert p.stiffness_at(0.0) == pytest.approx(2e8)


@pytest.mark.parametrize(
    ("kw", "name"),
    [
        ({"driven_inertia": -1e-3}, "driven_inertia"),
        ({"driven_inertia": 0.0}, "driven_inertia"),
        ({"driven_inertia": math.nan}, "driven_inertia"),
        ({"base_radius_driving": 0.0}, "base_radius_driving"),
        ({"base_radius_driven": -0.01}, "base_radius_driven"),
        ({"stiffness": 0.0}, "stiffness"),
        ({"stiffness": math.inf}, "stiffness"),
        ({"half_backlash": -1e-6}, "half_backlash"),
        ({"half_backlash": math.nan}, "half_backlash"),
        ({"damping_ratio": -0.1}, "damping_ratio"),
        ({"damping_ratio": None}, "damping_ratio"),  # neither ratio nor coefficient
        ({"damping_coefficient": 10.0}, "damping_ratio"),  # both given
        ({"damping_ratio": None, "damping_coefficient": -1.0}, "damping_coefficient"),
        ({"drag_torque": math.nan}, "drag_torque"),
        ({"reference_stiffness": 0.0}, "reference_stiffness"),
    ],
)
def test_bad_pair_raises(kw: dict, name: str) -> None:
    with pytest.raises(ParameterError) as err:
        make(**kw)
    assert err.value.name == name


def test_harmonic_drive_call_and_scaled() -> None:
    d = HarmonicDrive([100.0, 20.0], [10.0, 30.0], [0.0, 1.0], offset=5.0)
    t = np.linspace(0, 1, 11)
    ref = 5.0 + 100 * np.sin(10 * t) + 20 * np.sin(30 * t + 1.0)
    np.testing.assert_allclose(d(t), ref, rtol=1e-14)
    assert isinstance(d(0.1), float)
    assert d.scalar()(0.37) == pytest.approx(float(d(0.37)), rel=1e-15)
    np.testing.assert_allclose(d.scaled(-1.0)(t), -ref, rtol=1e-14)
    assert d.max_frequency == 30.0
    assert d.breakpoints(0, 1).size == 0


@pytest.mark.parametrize(
    ("kw", "name"),
    [
        ({"amplitudes": [1.0], "frequencies": [0.0]}, "frequencies"),
        ({"amplitudes": [1.0], "frequencies": [-3.0]}, "frequencies"),
        ({"amplitudes": [1.0, 2.0], "frequencies": [3.0]}, "frequencies"),
        ({"amplitudes": [math.nan], "frequencies": [3.0]}, "amplitudes"),
        ({"amplitudes": [1.0], "frequencies": [3.0], "phases": [0.0, 1.0]}, "phases"),
        ({"amplitudes": [1.0], "frequencies": [3.0], "offset": math.inf}, "offset"),
    ],
)
def test_bad_harmonic_drive(kw: dict, name: str) -> None:
    with pytest.raises(ParameterError) as err:
        HarmonicDrive(**kw)
    assert err.value.name == name


def test_piecewise_linear_drive() -> None:
    d = PiecewiseLinearDrive([0.0, 0.01, 0.03], [0.0, 500.0, -500.0])
    assert d(0.005) == pytest.approx(250.0)
    assert d(0.02) == pytest.approx(0.0, abs=1e-10)
    assert d(-1.0) == 0.0 and d(1.0) == -500.0  # held outside the knots
    np.testing.assert_array_equal(d.breakpoints(0.0, 0.05), [0.01, 0.03])
    # the polynomial pieces reproduce the interpolant
    for ta, tb, c0, c1 in d.pieces(-0.01, 0.05):
        for t in np.linspace(ta, tb, 5):
            assert c0 + c1 * (t - ta) == pytest.approx(float(d(t)), abs=1e-9)
    with pytest.raises(ParameterError) as err:
        PiecewiseLinearDrive([0.0, 0.0], [1.0, 2.0])
    assert err.value.name == "times"
    with pytest.raises(ParameterError) as err:
        PiecewiseLinearDrive([0.0, 1.0], [1.0])
    assert err.value.name == "values"


def test_thesis_case_constructors() -> None:
    p = thesis_pair()
    assert (p.driven_inertia, p.base_radius_driven, p.base_radius_driving, p.stiffness) == (1.05e-3, R2, R1, K)
    d = thesis_drive()
    assert d.frequencies[0] == 38.8
    assert d.amplitudes[0] == pytest.approx(40.0 / 0.123)
    assert p.mirrored().drag_torque == -p.drag_torque


_COMMON_BAD = [
    ({"method": "ode45"}, "method"),
    ({"t_span": (1.0, 0.0)}, "t_span"),
    ({"t_span": (0.0, 0.0)}, "t_span"),
    ({"t_span": (0.0, math.nan)}, "t_span[1]"),
    ({"t_span": 5.0}, "t_span"),
    ({"y0": (math.nan, 0.0)}, "y0[0]"),
    ({"y0": (0.0,)}, "y0"),
    ({"t_eval": [0.0, 2.0]}, "t_eval"),
    ({"t_eval": [0.01, 0.0]}, "t_eval"),
]
_TOLERANCE_BAD = [({"rtol": 0.5}, "rtol"), ({"atol": -1.0}, "atol"), ({"max_step": 0.0}, "max_step")]


@pytest.mark.parametrize(
    ("method", "kw", "name"),
    [("LSODA", kw, n) for kw, n in _COMMON_BAD + _TOLERANCE_BAD] + [("exact", kw, n) for kw, n in _COMMON_BAD],
)
def test_bad_solve_arguments(method: str, kw: dict, name: str) -> None:
    args = {"t_span": (0.0, 0.01), "method": method}
    args.update(kw)
    with pytest.raises(ParameterError) as err:
        solve_pair(thesis_pair(), thesis_drive(), **args)
    assert err.value.name == name


def test_bad_pair_or_drive_arguments() -> None:
    with pytest.raises(ParameterError) as err:
        solve_pair("pair", thesis_drive(), (0.0, 0.01))  # type: ignore[arg-type]
    assert err.value.name == "pair"
    with pytest.raises(ParameterError) as err:
        solve_pair(thesis_pair(), 300.0, (0.0, 0.01))  # type: ignore[arg-type]
    assert err.value.name == "driving_acceleration"
    with pytest.raises(ParameterError) as err:  # the exact solver needs a drive object
        solve_pair(thesis_pair(), lambda t: 300.0 * np.sin(38.8 * t), (0.0, 0.01), method="exact")
    assert err.value.name == "drive"


def test_solver_methods_list() -> None:
    assert SOLVER_METHODS[0] == "exact"
    assert set(SOLVER_METHODS) == {"exact", "LSODA", "Radau", "BDF", "DOP853", "RK45"}


@pytest.mark.parametrize(
    ("kw", "name"),
    [
        ({"pair": "thesis"}, "pair"),
        ({"drive": 325.0}, "drive"),
        ({"t_span": (0.1, 0.0)}, "t_span"),
        ({"t_span": (0.0, math.inf)}, "t_span[1]"),
        ({"t_span": 1.0}, "t_span"),
        ({"y0": (0.0,)}, "y0"),
        ({"y0": (0.0, math.nan)}, "y0[1]"),
    ],
)
def test_bad_problem_raises(kw: dict, name: str) -> None:
    from rattle.models.pair import RattleProblem

    args = {"pair": thesis_pair(), "drive": thesis_drive(), "t_span": (0.0, 0.01)}
    args.update(kw)
    with pytest.raises(ParameterError) as err:
        RattleProblem(**args)
    assert err.value.name == name


def test_problem_fields_are_normalised() -> None:
    from dataclasses import FrozenInstanceError

    from rattle.models.pair import RattleProblem

    prob = RattleProblem(thesis_pair(), thesis_drive(), [0, 1], np.array([1e-5, 0]))
    assert prob.t_span == (0.0, 1.0) and prob.y0 == (1e-5, 0.0)
    assert all(type(x) is float for x in (*prob.t_span, *prob.y0))
    assert prob.excitation(0.0) == pytest.approx(0.0, abs=1e-12)
    with pytest.raises(FrozenInstanceError):
        prob.t_span = (0.0, 2.0)  # type: ignore[misc]
