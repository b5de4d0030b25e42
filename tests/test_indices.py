"""Rattle indices E1–E4, driven-gear motion and impact statistics (Zhao 2002, §4.5, eqs 4.6–4.11).

Every expected value below is derived by hand in the comments (closed forms for
sinusoids, forward-difference sinc factors, hand-counted event lists); none is
produced by the code under test.
"""

import math

import numpy as np
import pytest

from rattle.analysis.impacts import driven_gear_acceleration, driven_gear_velocity, impact_statistics
from rattle.analysis.indices import (
    combine_rss,
    detect_pulse,
    e1,
    e2,
    e3,
    e4,
    excitation_period,
    forward_difference,
    mean_square,
    peak_to_peak,
    window_acceleration,
)
from rattle.errors import ParameterError
from rattle.solution import ContactEvent, Solution

T = 0.2  # excitation period [s]
W = 2.0 * math.pi / T  # [rad/s]


def sinc(x: float) -> float:
    return math.sin(x) / x


# --------------------------------------------------------------------------- E1


def test_e1_pure_sinusoids_closed_form():
    # v_g = 2 sin(3ωt), v_f = 0.5 sin(ωt): a_g = 6ω cos(3ωt), a_f = 0.5ω cos(ωt);
    # over whole periods <cos²> = 1/2, so E1 = (6ω)² / (0.5ω)² = 144.
    t = np.linspace(0.0, 3 * T, 30001)
    vg, vf = 2.0 * np.sin(3 * W * t), 0.5 * np.sin(W * t)
    assert e1(t, vg, t, vf, period=T, n_periods=3) == pytest.approx(144.0, rel=1e-5)
    assert e1(t, vg, t, vf, period=T, n_periods=3, form="rms") == pytest.approx(12.0, rel=1e-5)
    # supplied accelerations (the "EOM" route): the trapezoid rule of a periodic integrand on its own uniform
    # grid is exact; resampling by linear interpolation costs O((3ωh)²) ~ 1e-6
    ag, af = 6 * W * np.cos(3 * W * t), 0.5 * W * np.cos(W * t)
    assert e1(t, ag, t, af, period=T, n_periods=3, kind="acceleration", method="native") == pytest.approx(
        144.0, rel=1e-10
    )
    assert e1(t, ag, t, af, period=T, n_periods=3, kind="acceleration", method="uniform") == pytest.approx(
        144.0, rel=1e-5
    )


def test_mean_square_single_sinusoid_value():
    # v = 3 sin(ωt) -> <a²> = (3ω)²/2 with ω = 10π rad/s
    t = np.linspace(0.0, 2 * T, 40001)
    assert mean_square(t, 3.0 * np.sin(W * t), period=T, n_periods=2) == pytest.approx(9 * W**2 / 2, rel=1e-6)


def test_thesis_forward_difference_on_uniform_grid_is_the_sinc_formula():
    # On a uniform grid of step h, the forward difference of A sin(Ωt) is
    #   (A/h)[sin(Ω(t+h)) - sin(Ωt)] = A Ω sinc(Ωh/2) cos(Ω(t + h/2)),
    # and the plain mean of cos² over N equally spaced phases per period is exactly 1/2 (N > 6 here),
    # so E1_fd = 144 · sinc²(3ωh/2) / sinc²(ωh/2).
    for n_per in (50, 200, 800):
        h = T / n_per
        t = np.arange(2 * n_per + 1) * h
        vg, vf = 2.0 * np.sin(3 * W * t), 0.5 * np.sin(W * t)
        got = e1(t, vg, t, vf, period=T, n_periods=2, method="thesis")
        expected = 144.0 * sinc(3 * W * h / 2) ** 2 / sinc(W * h / 2) ** 2
        assert got == pytest.approx(expected, rel=1e-10)


def test_forward_difference_and_uniform_converge_as_grid_is_refined():
    # On a uniform native grid both estimates see the same piecewise-linear velocity, so both tend to 144
    # at second order (sinc²(3x)/sinc²(x) = 1 - 8x²/3 + ..., x = ωh/2): refining 4x cuts each error ~16x,
    # and their difference goes to zero.
    err_fd, err_un, gaps = [], [], []
    for n_per in (50, 200, 800):
        t = np.linspace(0.0, 2 * T, 2 * n_per + 1)
        vg, vf = 2.0 * np.sin(3 * W * t), 0.5 * np.sin(W * t)
        fd = e1(t, vg, t, vf, period=T, n_periods=2, method="thesis")
        un = e1(t, vg, t, vf, period=T, n_periods=2, method="uniform")
        err_fd.append(abs(fd - 144.0))
        err_un.append(abs(un - 144.0))
        gaps.append(abs(fd - un))
    assert err_fd[0] / err_fd[1] == pytest.approx(16.0, rel=0.05)
    assert err_fd[1] / err_fd[2] == pytest.approx(16.0, rel=0.05)
    assert err_un[0] / err_un[1] > 12.0 and err_un[1] / err_un[2] > 12.0
    assert gaps[0] > gaps[1] > gaps[2]
    assert gaps[2] / 144.0 < 1e-5
    assert err_fd[2] / 144.0 < 1e-4


def _clustered_grid(n1: int, n2: int, n_periods: int) -> np.ndarray:
    """n1 samples in [-T/8, T/8) and n2 in [T/8, 7T/8) of every period, plus the end point."""
    pieces = []
    for p in range(n_periods):
        base = p * T - T / 8
        pieces.append(base + np.arange(n1) * (T / 4) / n1)
        pieces.append(base + T / 4 + np.arange(n2) * (3 * T / 4) / n2)
    pieces.append([n_periods * T - T / 8])
    return np.concatenate(pieces)


def test_thesis_plain_mean_depends_on_a_nonuniform_grid():
    # Driven gear v = A sin(ωt) sampled 3x more densely in [-T/8, T/8) (where cos² is large) with the same
    # number of samples in both parts.  Mean of cos²(ωt) over [-T/8, T/8) is 1/2 + 1/π and over the rest
    # 1/2 - 1/(3π); the plain sample mean weights both halves equally: 1/2 + 1/(3π) instead of 1/2.
    # The flywheel sin(ωt) is on a fine uniform grid, so E1_thesis -> A² (1 + 2/(3π)), E1_true = A².
    A = 1.7
    tg = _clustered_grid(4000, 4000, 2)
    tf = np.linspace(-T / 8, 2 * T - T / 8, 16001)
    vg, vf = A * np.sin(W * tg), np.sin(W * tf)
    thesis = e1(tg, vg, tf, vf, period=T, n_periods=2, method="thesis")
    native = e1(tg, vg, tf, vf, period=T, n_periods=2, method="native")
    uniform = e1(tg, vg, tf, vf, period=T, n_periods=2, method="uniform")
    assert thesis == pytest.approx(A**2 * (1 + 2 / (3 * math.pi)), rel=1e-4)
    assert native == pytest.approx(A**2, rel=1e-4)
    assert uniform == pytest.approx(A**2, rel=1e-4)
    assert thesis / native == pytest.approx(1.2122, abs=1e-3)  # a 21 % bias from the grid alone
    # refining the same clustered grid does not remove the bias: it depends on the density ratio, not on h
    tg4 = _clustered_grid(16000, 16000, 2)
    thesis4 = e1(tg4, A * np.sin(W * tg4), tf, vf, period=T, n_periods=2, method="thesis")
    assert thesis4 == pytest.approx(A**2 * (1 + 2 / (3 * math.pi)), rel=1e-4)


def test_window_selection_t_start_and_default_last_periods():
    # v = t² on [0, 3T] -> a = 2t; mean of (2t)² over [T, 2T] is 4 (T² + T·2T + 4T²)/3 = 28T²/3
    t = np.linspace(0.0, 3 * T, 30001)
    v = t**2
    ms = mean_square(t, v, period=T, t_start=T, n_periods=1, method="native")
    assert ms == pytest.approx(28 * T**2 / 3, rel=1e-6)
    # default: the last period [2T, 3T]: 4 (4T² + 6T² + 9T²)/3 = 76T²/3
    assert mean_square(t, v, period=T, method="native") == pytest.approx(76 * T**2 / 3, rel=1e-6)
    ta, a = window_acceleration(t, v, period=T, t_start=T, method="thesis")
    assert ta[0] == pytest.approx(T) and ta[-1] < 2 * T
    assert a == pytest.approx(2 * ta + (ta[1] - ta[0]), rel=1e-9)  # forward difference of t² = 2t + h


def test_excitation_period():
    assert excitation_period(38.8) == pytest.approx(2 * math.pi / 38.8, rel=1e-15)
    with pytest.raises(ParameterError):
        excitation_period(0.0)


# --------------------------------------------------------------------------- E2


def test_e2_known_signals():
    # accelerations 3 + 2 sin(ωt) (pp 4) vs cos(ωt) (pp 2): E2 = 2 (grid holds the extrema t = T/4, 3T/4)
    t = np.linspace(0.0, T, 4001)
    assert e2(t, 3 + 2 * np.sin(W * t), t, np.cos(W * t), period=T, kind="acceleration") == pytest.approx(2.0, rel=1e-9)
    # velocities 2 sin(3ωt), 0.5 sin(ωt): pp 2·6ω and 2·0.5ω -> E2 = 12
    t = np.linspace(0.0, T, 20001)
    got = e2(t, 2 * np.sin(3 * W * t), t, 0.5 * np.sin(W * t), period=T)
    assert got == pytest.approx(12.0, rel=1e-4)
    # square waves ±5 vs ±1: E2 = 10 / 2 = 5
    sq = np.where(np.sin(W * t) >= 0, 1.0, -1.0)
    assert e2(t, 5 * sq, t, sq, period=T, kind="acceleration", method="thesis") == pytest.approx(5.0)
    assert peak_to_peak(t, 5 * sq, period=T, kind="acceleration", method="thesis") == pytest.approx(10.0)


# --------------------------------------------------------------------------- E3, E4


def test_e3_weighted_and_unweighted():
    # a1 = 4 cos(ωt), a2 = 10 sin(2ωt), I = (0.5, 0.2) kg·m²:
    # E3 = (0.5·4)²/2 + (0.2·10)²/2 = 2 + 2 = 4 (N·m)²; unweighted (16 + 100)/2 = 58 rad²/s⁴
    t1 = np.linspace(0.0, 2 * T, 801)
    t2 = np.linspace(0.0, 2 * T, 1203)
    sig = [(t1, 4 * np.cos(W * t1)), (t2, 10 * np.sin(2 * W * t2))]
    assert e3(sig, inertias=[0.5, 0.2], period=T, n_periods=2, kind="acceleration", method="native") == (
        pytest.approx(4.0, rel=1e-10)
    )
    assert e3(sig, period=T, n_periods=2, kind="acceleration", method="native") == pytest.approx(58.0, rel=1e-10)


def _triangle(t: np.ndarray, t0: float, peak: float, half_base: float) -> np.ndarray:
    return peak * np.maximum(0.0, 1.0 - np.abs(t - t0) / half_base)


def test_e4_triangular_pulses():
    # triangle of height P and half-base w: full width at half maximum = w exactly (samples hit the apex
    # and the half-level points).  E4 = (I1 P1)² w1 + (I2 P2)² w2 = (0.1·300)²·0.01 + (0.2·(-500))²·0.02
    #      = 9 + 200 = 209
    t = np.linspace(0.0, T, 2001)  # step 1e-4 s
    a1 = _triangle(t, 0.05, 300.0, 0.01)
    a2 = _triangle(t, 0.12, -500.0, 0.02)
    sig = [(t, a1), (t, a2)]
    got = e4(sig, inertias=[0.1, 0.2], period=T, kind="acceleration", method="native")
    assert got == pytest.approx(209.0, rel=1e-9)
    # unweighted: 300²·0.01 + 500²·0.02 = 900 + 5000
    assert e4(sig, period=T, kind="acceleration", method="native") == pytest.approx(5900.0, rel=1e-9)


def test_detect_pulse_first_vs_max_and_truncation():
    t = np.linspace(0.0, 1.0, 1001)
    a = _triangle(t, 0.2, 0.6, 0.05) + _triangle(t, 0.6, -1.0, 0.1)
    big = detect_pulse(t, a)
    assert (big.t_peak, big.peak) == pytest.approx((0.6, -1.0))
    assert big.duration == pytest.approx(0.1, rel=1e-9)
    first = detect_pulse(t, a, which="first", threshold=0.5)
    assert (first.t_peak, first.peak, first.duration) == pytest.approx((0.2, 0.6, 0.05), rel=1e-9)
    # a first pulse below the threshold is skipped
    assert detect_pulse(t, a, which="first", threshold=0.7).t_peak == pytest.approx(0.6)
    # a pulse at the edge is cut there: triangle centred at 0 -> half-max width 0.05 on the right only
    edge = detect_pulse(t, _triangle(t, 0.0, 2.0, 0.1))
    assert (edge.t_begin, edge.t_end) == pytest.approx((0.0, 0.05))
    # level = 0.25 on a triangle: width 2·(1-0.25)·w = 1.5 w
    assert detect_pulse(t, _triangle(t, 0.5, 1.0, 0.1), level=0.25).duration == pytest.approx(0.15, rel=1e-9)


# --------------------------------------------------------------------------- RSS


def test_combine_rss():
    assert combine_rss([0.3, 0.4]) == pytest.approx(0.5)
    assert combine_rss([1.0, 2.0, 2.0]) == pytest.approx(3.0)
    assert combine_rss([0.8741]) == pytest.approx(0.8741)
    assert combine_rss(np.array([0.0, 0.0])) == 0.0
    for bad in ([], [0.1, -0.2], [0.1, float("nan")], [[0.1, 0.2]]):
        with pytest.raises(ParameterError):
            combine_rss(bad)


# --------------------------------------------------------------------------- driven-gear motion


def test_forward_difference_by_hand():
    tl, d = forward_difference([0.0, 0.5, 2.0], [1.0, 2.0, -1.0])
    assert tl == pytest.approx([0.0, 0.5])
    assert d == pytest.approx([2.0, -2.0])


def _pair_solution(t: np.ndarray, Q: float, Om: float) -> Solution:
    q = Q * np.sin(Om * t)
    qd = Q * Om * np.cos(Om * t)
    return Solution(t=t, y=np.column_stack([q, qd]), extras={"q_ddot": -Q * Om**2 * np.sin(Om * t)})


def test_driven_gear_acceleration_sign_convention():
    # q = r1 θ1 - r2 θ2  =>  θ2'' = (r1 θ1'' - q'')/r2.  Take θ1'' = α cos(ωt), q = Q sin(Ωt):
    # θ2'' = (r1 α cos(ωt) + Q Ω² sin(Ωt)) / r2.
    r1, r2, alpha, Q, Om = 0.03, 0.045, 300.0, 1e-4, 400.0
    t = np.linspace(0.0, 0.05, 5001)
    sol = _pair_solution(t, Q, Om)
    expected = (r1 * alpha * np.cos(W * t) + Q * Om**2 * np.sin(Om * t)) / r2
    drive = lambda tt: alpha * np.cos(W * tt)  # noqa: E731
    tt, a2 = driven_gear_acceleration(sol, drive, r_driving=r1, r_driven=r2, q_ddot="q_ddot")
    assert tt == pytest.approx(t)
    assert a2 == pytest.approx(expected, rel=1e-12, abs=1e-9)
    _, a2b = driven_gear_acceleration(
        sol, alpha * np.cos(W * t), r_driving=r1, r_driven=r2, q_ddot=sol.extras["q_ddot"]
    )
    assert a2b == pytest.approx(expected, rel=1e-12, abs=1e-9)
    # forward differences of q' (step h = 1e-5 s): error O(Ω² h · QΩ) relative to QΩ²/r2 ~ Ωh/2 = 2e-3
    tl, a2fd = driven_gear_acceleration(sol, drive, r_driving=r1, r_driven=r2)
    assert tl.size == t.size - 1
    scale = Q * Om**2 / r2
    assert np.max(np.abs(a2fd - expected[:-1])) < 3e-3 * scale


def test_driven_gear_rigid_follow_and_velocity():
    # q constant -> the driven gear follows rigidly: θ2'' = (r1/r2) θ1'', θ2' = (r1/r2) θ1'
    t = np.linspace(0.0, 1.0, 11)
    sol = Solution(t=t, y=np.column_stack([np.full(11, 2e-4), np.zeros(11)]))
    a1 = 5.0 + t
    _, a2 = driven_gear_acceleration(sol, a1, r_driving=0.02, r_driven=0.05)
    assert a2 == pytest.approx(0.4 * a1[:-1])
    _, w2 = driven_gear_velocity(sol, 10.0 + t, r_driving=0.02, r_driven=0.05)
    assert w2 == pytest.approx(0.4 * (10.0 + t))
    # driven gear held (θ2 = 0): q' = r1 θ1' -> θ2' = 0
    sol0 = Solution(t=t, y=np.column_stack([0.02 * t, np.full(11, 0.02 * 3.0)]))
    assert driven_gear_velocity(sol0, np.full(11, 3.0), r_driving=0.02, r_driven=0.05)[1] == pytest.approx(0.0)


def test_driven_gear_bad_inputs():
    t = np.linspace(0.0, 1.0, 11)
    sol = Solution(t=t, y=np.zeros((11, 2)))
    with pytest.raises(ParameterError) as exc:
        driven_gear_acceleration(sol, np.zeros(10), r_driving=0.02, r_driven=0.05)
    assert exc.value.name == "driving_acceleration"
    with pytest.raises(ParameterError):
        driven_gear_acceleration(sol, np.zeros(11), r_driving=0.0, r_driven=0.05)
    with pytest.raises(ParameterError):
        driven_gear_acceleration(sol, np.zeros(11), r_driving=0.02, r_driven=0.05, q_ddot="missing")
    with pytest.raises(ParameterError):
        driven_gear_velocity(Solution(t=t, y=np.zeros(11)), np.zeros(11), r_driving=0.02, r_driven=0.05)
    with pytest.raises(ParameterError):
        driven_gear_velocity(sol, np.full(11, np.nan), r_driving=0.02, r_driven=0.05)


# --------------------------------------------------------------------------- impact statistics


def _events():
    # drive [0.10, 0.15], coast [0.40, 0.42], coast [0.50, 0.52], drive [0.80, 0.90]
    return [
        ContactEvent(0.10, 1, True, 0.01),
        ContactEvent(0.15, 1, False, -0.005),
        ContactEvent(0.40, -1, True, -0.02),
        ContactEvent(0.42, -1, False, 0.004),
        ContactEvent(0.50, -1, True, -0.01),
        ContactEvent(0.52, -1, False, 0.003),
        ContactEvent(0.80, 1, True, 0.03),
        ContactEvent(0.90, 1, False, -0.01),
    ]


def test_impact_statistics_hand_counted():
    s = impact_statistics(_events(), t_span=(0.0, 1.0))
    assert (s.n_impacts, s.drive.n, s.coast.n) == (4, 2, 2)
    # |v| = 0.01, 0.02, 0.01, 0.03: mean 0.0175, max 0.03, rms sqrt(15e-4/4)
    assert s.total.mean == pytest.approx(0.0175)
    assert s.total.max == pytest.approx(0.03)
    assert s.total.rms == pytest.approx(math.sqrt(15e-4 / 4))
    assert (s.drive.mean, s.coast.mean) == pytest.approx((0.02, 0.015))
    assert s.impact_rate == pytest.approx(4.0)
    assert s.n_crossings == 2  # D -> C at 0.40, C -> D at 0.80
    # flights 0.15->0.40, 0.42->0.50, 0.52->0.80
    assert s.n_free_flights == 3
    assert s.mean_free_flight == pytest.approx((0.25 + 0.08 + 0.28) / 3)
    assert s.time_fraction == pytest.approx({"drive": 0.15, "free": 0.81, "coast": 0.04})
    assert s.max_penetration is None


def test_impact_statistics_window_clipping():
    # window (0.3, 1.0): region at 0.3 is free; impacts C 0.40, C 0.50, D 0.80; flights 0.08 and 0.28
    s = impact_statistics(_events(), t_span=(0.3, 1.0))
    assert (s.n_impacts, s.drive.n, s.coast.n, s.n_crossings) == (3, 1, 2, 1)
    assert s.mean_free_flight == pytest.approx(0.18)
    assert s.impact_rate == pytest.approx(3 / 0.7)
    assert s.time_fraction == pytest.approx({"drive": 0.1 / 0.7, "free": 0.56 / 0.7, "coast": 0.04 / 0.7})
    # a window inside one contact: [0.82, 0.88] is all drive, no impact
    s2 = impact_statistics(_events(), t_span=(0.82, 0.88))
    assert s2.n_impacts == 0 and s2.total.mean is None and s2.mean_free_flight is None
    assert s2.time_fraction == pytest.approx({"drive": 1.0, "free": 0.0, "coast": 0.0})


def test_impact_statistics_initial_region_and_solution():
    # starts in drive contact: first event is an exit at 0.05
    ev = [ContactEvent(0.05, 1, False, -0.01), ContactEvent(0.25, 1, True, 0.02)]
    s = impact_statistics(ev, t_span=(0.0, 0.5))
    assert s.time_fraction == pytest.approx({"drive": 0.6, "free": 0.4, "coast": 0.0})
    assert s.mean_free_flight == pytest.approx(0.2)
    # no events: region from q(t0) and b; penetration from q
    t = np.linspace(0.0, 1.0, 101)
    q = 1.5e-4 + 1e-5 * np.sin(2 * np.pi * t)
    sol = Solution(t=t, y=np.column_stack([q, np.zeros_like(t)]))
    s = impact_statistics(sol, b=1.25e-4)
    assert s.time_fraction == pytest.approx({"drive": 1.0, "free": 0.0, "coast": 0.0})
    assert s.max_penetration["drive"] == pytest.approx(2.5e-5 + 1e-5, rel=1e-9)
    assert s.max_penetration["coast"] == 0.0
    # no events and nothing to infer the region from
    assert impact_statistics(sol).time_fraction is None
    assert impact_statistics([], t_span=(0.0, 1.0), initial_region=0).time_fraction == pytest.approx(
        {"drive": 0.0, "free": 1.0, "coast": 0.0}
    )


def test_impact_statistics_bad_inputs():
    with pytest.raises(ParameterError, match="t_span"):
        impact_statistics(_events())
    with pytest.raises(ParameterError):
        impact_statistics(_events(), t_span=(1.0, 1.0))
    with pytest.raises(ParameterError):  # entry on the coast side while in drive contact
        impact_statistics([ContactEvent(0.1, 1, True, 0.01), ContactEvent(0.2, -1, True, -0.01)], t_span=(0, 1))
    with pytest.raises(ParameterError):  # exit from the wrong side
        impact_statistics([ContactEvent(0.1, 1, True, 0.01), ContactEvent(0.2, -1, False, 0.0)], t_span=(0, 1))
    with pytest.raises(ParameterError):  # out of order
        impact_statistics([ContactEvent(0.3, 1, True, 0.01), ContactEvent(0.2, 1, False, 0.0)], t_span=(0, 1))
    with pytest.raises(ParameterError):  # side 0 is not a contact side
        impact_statistics([ContactEvent(0.3, 0, True, 0.01)], t_span=(0, 1))
    with pytest.raises(ParameterError):
        impact_statistics([], t_span=(0, 1), initial_region=2)


# --------------------------------------------------------------------------- bad inputs for the indices


def _ok():
    t = np.linspace(0.0, 2 * T, 201)
    return t, np.sin(W * t)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"period": 0.0}, "period"),
        ({"period": -T}, "period"),
        ({"period": float("nan")}, "period"),
        ({"period": T, "n_periods": 3}, "n_periods"),  # window longer than the data
        ({"period": 3 * T}, "n_periods"),  # data shorter than one period
        ({"period": T, "n_periods": 0}, "n_periods"),
        ({"period": T, "n_periods": 1.5}, "n_periods"),
        ({"period": T, "t_start": 1.5 * T}, "t_start"),
        ({"period": T, "t_start": -0.01}, "t_start"),
        ({"period": T, "method": "ode15s"}, "method"),
        ({"period": T, "kind": "jerk"}, "kind"),
        ({"period": T, "samples_per_period": 4}, "samples_per_period"),
    ],
)
def test_bad_window_and_options(kwargs, name):
    t, v = _ok()
    with pytest.raises(ParameterError) as exc:
        e1(t, v, t, v, **kwargs)
    assert exc.value.name == name


def test_bad_arrays():
    t, v = _ok()
    with pytest.raises(ParameterError) as exc:  # non-increasing time
        mean_square(np.r_[t[:5], t[4], t[6:]], v, period=T)
    assert exc.value.name == "t[5]"
    with pytest.raises(ParameterError) as exc:  # mismatched lengths
        e1(t, v[:-1], t, v, period=T)
    assert exc.value.name == "x_g"
    vn = v.copy()
    vn[7] = np.nan
    with pytest.raises(ParameterError) as exc:
        e1(t, v, t, vn, period=T)
    assert exc.value.name == "x_f[7]"
    with pytest.raises(ParameterError):
        mean_square([0.0], [1.0], period=T)
    with pytest.raises(ParameterError):
        mean_square(t, ["a"] * t.size, period=T)
    with pytest.raises(ParameterError) as exc:  # zero reference
        e1(t, v, t, np.zeros_like(t), period=T)
    assert exc.value.name == "x_f"
    with pytest.raises(ParameterError):
        e2(t, v, t, np.ones_like(t), period=T, kind="acceleration")
    with pytest.raises(ParameterError):
        e1(t, v, t, v, period=T, form="db")
    with pytest.raises(ParameterError):
        e3([], period=T)
    with pytest.raises(ParameterError):
        e3([(t, v)], inertias=[1.0, 2.0], period=T)
    with pytest.raises(ParameterError):
        e3([(t, v)], inertias=[-1.0], period=T)
    with pytest.raises(ParameterError):
        detect_pulse(t, np.zeros_like(t))
    with pytest.raises(ParameterError):
        detect_pulse(t, v, level=1.0)
    with pytest.raises(ParameterError):
        detect_pulse(t, v, which="last")
