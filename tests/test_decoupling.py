"""Decoupled versus full model: the pipeline (rattle.simulation.decoupled) and the study (rattle.thesis.decoupling):
eq 2.19 lumping, Table 2.1 plumbing, hit back, SDOF methods and drives of the one decoupled pipeline."""

from __future__ import annotations

import math

import numpy as np
import pytest

import rattle.thesis.decoupling as dcp
from rattle.components.drives import PiecewiseLinearDrive
from rattle.errors import ParameterError
from rattle.models.baseline import build_baseline
from rattle.models.full import build_full
from rattle.simulation.baseline import simulate_baseline
from rattle.simulation.decoupled import (
    THESIS_PAIRS,
    check_study_pair,
    decoupled_baseline,
    simulate_decoupled,
    solve_decoupled,
)
from rattle.simulation.drives import SampledDrive, harmonic_response
from rattle.solution import ContactEvent, Solution
from rattle.thesis.decoupling import (
    compare_speed,
    four_dof_study,
    hit_back,
    lumped_inertia,
    peak_force_per_impact_speed,
    table_2_1,
)
from rattle.transmission.load import load_transmission


@pytest.fixture(scope="module")
def tr():
    return load_transmission()


def test_lumped_inertia_is_eq_2_19_by_hand(tr):
    """I22 + I44 (r_b12/r_b22)^2 from the data file's numbers, computed here by hand.

    Input-shaft DOF of the rigid speed-1 model: clutch hub 2.0e-3 + bare shaft 9.55e-4 + fixed 2nd pinion
    4.5e-5 (the 1st pinion is integral, 0) = 3.0e-3 kg m^2.  Pair 2 members share m_t and alpha_t, so
    r_b12 / r_b22 = z_in / z_out = 17 / 36; loose 2nd gear I44 = 1.05e-3 kg m^2.
    """
    li = lumped_inertia(tr, 1, 2)
    i22 = 2.0e-3 + 9.55e-4 + 4.5e-5
    assert li.dof_name == "input"
    assert li.station_full == pytest.approx(i22, rel=1e-12)
    assert li.ratio == pytest.approx(17.0 / 36.0, rel=1e-12)
    assert li.reflected == pytest.approx(1.05e-3 * (17.0 / 36.0) ** 2, rel=1e-12)
    assert li.lumped == pytest.approx(i22 + 1.05e-3 * (17.0 / 36.0) ** 2, rel=1e-12)


def test_lumped_inertia_speed3_pair1_by_hand(tr):
    """Speed 3: the loose 3rd gear (1.45e-4) is locked onto the input shaft and the loose 2nd gear stays lumped
    there (1.05e-3 (17/36)^2); pair 1, the one set free: 13/46 teeth, I = 1.95e-3 kg m^2."""
    li = lumped_inertia(tr, 3, 1)
    i_in = 2.0e-3 + 9.55e-4 + 4.5e-5 + 1.45e-4 + 1.05e-3 * (17.0 / 36.0) ** 2
    assert li.station_full == pytest.approx(i_in, rel=1e-12)
    assert li.lumped - li.station_full == pytest.approx(1.95e-3 * (13.0 / 46.0) ** 2, rel=1e-12)


def test_thesis_pairs():
    assert THESIS_PAIRS == {1: 2, 2: 1, 3: 1, 4: 1, 5: 1}


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda t: check_study_pair(t, 7), "speed"),
        (lambda t: check_study_pair(t, 0, 2), "speed"),
        (lambda t: check_study_pair(t, 1, 1), "pair"),  # pair 1 is laden in speed 1
        (lambda t: check_study_pair(t, 3, 3), "pair"),
        (lambda t: check_study_pair(t, 2, "1"), "pair"),
        (lambda t: lumped_inertia(t, 6), "speed"),
        (lambda t: compare_speed(t, 2, pair=2), "pair"),
        (lambda t: compare_speed(t, 1, n_periods=1), "n_periods"),
        (lambda t: compare_speed(t, 1, settle_periods=-1), "settle_periods"),
        (lambda t: table_2_1(t, speeds=[1, 6]), "speed"),
        (lambda t: table_2_1(t, speeds=[]), "speeds"),
        (lambda t: table_2_1(t, speeds=[4], pairs={4: 4}), "pair"),
        (lambda t: harmonic_response(build_baseline(t, 1), [40.0], [-1.0]), "frequencies"),
        (lambda t: four_dof_study(t, t_end=0.1, settle=0.2), "settle"),
    ],
)
def test_bad_inputs_name_the_parameter(tr, call, name):
    with pytest.raises(ParameterError) as info:
        call(tr)
    assert info.value.name == name


def test_table_2_1_uses_the_thesis_pair_of_every_speed(tr, monkeypatch):
    calls = []

    def fake(transmission, speed, pair, *args, **kwargs):
        calls.append((speed, pair))
        return ("row", speed, pair)

    monkeypatch.setattr(dcp, "compare_speed", fake)
    tab = table_2_1(tr)
    assert calls == [(1, 2), (2, 1), (3, 1), (4, 1), (5, 1)]
    assert len(tab.rows) == 5
    table_2_1(tr, speeds=[2], pairs={2: 3})
    assert calls[-1] == (2, 3)


@pytest.fixture(scope="module")
def short_speed1(tr):
    return compare_speed(tr, 1, settle_periods=0, n_periods=2, samples_per_period=4096,
                         exact_samples_per_period=2048, free_pairs="all")


def test_a_vehicle_variant_at_fewer_speeds_shows_dashes_and_says_so(short_speed1):
    """The cheap setting runs the vehicle configuration at speed 1 only: its other cells are dashes, not errors."""
    import dataclasses

    import matplotlib.pyplot as plt

    from rattle.thesis.decoupling import Table21
    from rattle.thesis.decoupling_page import table_2_1_discussion, table_2_1_markdown
    from rattle.thesis.figures_decoupling import plot_table_2_1

    two = Table21((short_speed1, dataclasses.replace(short_speed1, speed=2)))
    one = Table21((short_speed1,))
    tabs = {"reported": two, "all": two, "vehicle": one}
    first, _ = table_2_1_markdown(tabs, settle_periods=0, n_periods=2)
    speed2 = next(line for line in first.splitlines() if line.startswith("| 2, "))
    assert speed2.rstrip(" |").endswith("— | —")
    assert "speed 1 only" in first
    assert "this setting runs speed 1 only" in table_2_1_discussion(tabs, "ci", 2)
    fig, _ = plot_table_2_1(two, {"vehicle config": one})  # the marker sits at speed 1's position
    marker_x = [line.get_xdata()[0] for line in fig.axes[0].lines if len(line.get_xdata()) == 1]
    assert marker_x and all(x < 1.0 for x in marker_x)
    plt.close(fig)


def test_reuse_takes_over_the_decoupled_results(tr, short_speed1):
    """The thesis structure (one free pair) reusing the all-pairs run: same decoupled numbers, own full model."""
    r = compare_speed(tr, 1, settle_periods=0, n_periods=2, samples_per_period=4096, exact_samples_per_period=2048,
                      reuse=short_speed1)
    assert r.pairs == (2,)
    for key in ("decoupled", "decoupled_exact", "decoupled_harmonic"):
        assert r.value(key) == short_speed1.value(key)
    assert set(r.e1["full"]["uniform"]) == {2}
    assert r.value("full") != short_speed1.value("full")  # the other loose gears' impacts act on the shafts
    # speed 1: no other unladen gear is lumped on the input-shaft station, so x is the same in both structures
    li = lumped_inertia(tr, 1, 2)
    assert r.inertia_ratio == pytest.approx(li.reflected / li.station_full, rel=1e-12)
    assert short_speed1.inertia_ratio == pytest.approx(r.inertia_ratio, rel=1e-12)
    with pytest.raises(ParameterError) as info:
        compare_speed(tr, 1, settle_periods=1, n_periods=2, reuse=short_speed1)
    assert info.value.name == "reuse"
    with pytest.raises(ParameterError) as info:
        compare_speed(tr, 1, free_pairs="some")
    assert info.value.name == "free_pairs"


def test_compare_speed_structure(short_speed1):
    r = short_speed1
    assert r.speed == 1 and r.pair == 2 and r.pairs == (2, 3, 4, 5)
    assert r.window == pytest.approx((0.0, 2 * 2 * math.pi / 38.8))
    for model, methods in dcp.STUDY_MODELS.items():
        for m in methods:
            assert set(r.e1[model][m]) == {2, 3, 4, 5}
            assert all(math.isfinite(v) and v > 0 for v in r.e1[model][m].values())
        assert len(r.per_period[model]) == 2
    # every model rattles at speed 1 (impacts in the window)
    assert all(r.impacts[k][2]["impacts_per_period"] > 0 for k in dcp.STUDY_MODELS)
    assert r.rss("full") >= r.value("full")
    assert r.ratio() == pytest.approx(r.value("decoupled") / r.value("full"))
    assert 0.0 < r.inertia_ratio < 0.2
    assert all(v > 0 for v in r.wall.values())
    row = dcp.Table21((r,)).to_json()["speed1"]
    assert row["pair"] == 2 and row["thesis_ratio"] == 1.1059
    assert row["ratio_uniform"] == pytest.approx(r.ratio())


def test_harmonic_response_is_the_steady_state_of_the_baseline(tr):
    """The frequency response of the linearised rigid baseline equals a long simulation after the transient.

    The clutch stays in its drive stage at the cruise point, so the steady state is exactly linear; the
    transient decays as exp(-0.05 * 93 t), < 1e-6 after 3 s.  Tolerance 1e-4 of the amplitude (Radau at
    rtol 1e-8 plus the EOM acceleration).
    """
    for speed in (1, 4):
        base = build_baseline(tr, speed)
        hr = harmonic_response(base)
        assert hr.linear
        te = np.linspace(3.0, 3.0 + 2 * math.pi / 38.8, 801)
        sol = simulate_baseline(base, (0.0, te[-1]), t_eval=np.concatenate([[0.0], te]))
        for dof in range(base.n_dof):
            a_sim = sol.extras["alpha"][1:, dof]
            a_h = hr.acceleration(dof, te)
            amp = hr.acceleration_drive(dof).amplitudes[0]
            assert np.max(np.abs(a_sim - a_h)) < 1e-4 * amp
        assert hr.mean_square_acceleration(0) == pytest.approx(np.mean(hr.acceleration(0, te[:-1]) ** 2), rel=1e-6)


def test_harmonic_response_flags_a_clutch_stage_change(tr):
    base = build_baseline(tr, 1)
    assert harmonic_response(base, [40.0], [38.8]).linear
    # thesis configuration: 38.8 rad/s is far below the clutch mode (498 rad/s), the wind-up hardly moves
    assert harmonic_response(base, [150.0], [38.8]).linear
    # with the vehicle (clutch mode 93 rad/s) it does so already at 38.8 rad/s
    veh = build_baseline(load_transmission(configuration="vehicle"), 1)
    assert not harmonic_response(veh, [150.0], [38.8]).linear


def test_hit_back_of_synthetic_signals():
    t = np.linspace(0.0, 1.0, 1001)
    a_dec = 10.0 * np.sin(2 * np.pi * t)
    spike = np.zeros_like(t)
    spike[500] = 300.0
    y = np.zeros((t.size, 2))
    dec = Solution(t, y, extras={"alpha": a_dec[:, None]})
    full = Solution(t, y, extras={"alpha": (a_dec + spike)[:, None]})
    hb = hit_back(full, dec, dof=0, n_dof=1)
    assert hb.max_alpha_diff == pytest.approx(300.0)
    assert hb.max_alpha_dec == pytest.approx(10.0, rel=1e-5)
    assert hb.max_ratio == pytest.approx(30.0, rel=1e-5)
    assert hb.rms_ratio == pytest.approx(300.0 / math.sqrt(1001) / (10.0 / math.sqrt(2)), rel=2e-3)
    with pytest.raises(ParameterError):
        hit_back(full, Solution(t[:-1], y[:-1], extras={"alpha": a_dec[:-1, None]}), 0, 1)


def test_peak_force_per_impact_speed_synthetic():
    t = np.linspace(0.0, 1.0, 101)
    f = np.zeros((t.size, 1))
    f[10:21, 0] = 50.0 * np.sin(np.pi * (t[10:21] - 0.1) / 0.1)
    f[60:71, 0] = -20.0 * np.sin(np.pi * (t[60:71] - 0.6) / 0.1)
    ev = (ContactEvent(0.1, 1, True, 0.5), ContactEvent(0.2, 1, False, -0.4),
          ContactEvent(0.6, -1, True, -0.25), ContactEvent(0.7, -1, False, 0.2), ContactEvent(0.9, 1, True, 1.0))
    sol = Solution(t, np.zeros((t.size, 2)), events=ev, extras={"contact_force": f})
    np.testing.assert_allclose(peak_force_per_impact_speed(sol), [50.0 / 0.5, 20.0 / 0.25], rtol=1e-12)


def test_sampled_drive():
    t = np.linspace(0.0, 0.2, 2001)
    d = SampledDrive(t, 300.0 * np.sin(38.8 * t))
    ts = np.array([0.0, 0.0123, 0.1, 0.19999])
    np.testing.assert_allclose(d(ts), 300.0 * np.sin(38.8 * ts), atol=1e-6)
    f = d.scalar()
    np.testing.assert_allclose([f(x) for x in ts], d(ts), rtol=1e-12, atol=1e-9)
    with pytest.raises(ParameterError) as info:
        SampledDrive(t**2, t)
    assert info.value.name == "t"


def test_four_dof_study_short(tr):
    st = four_dof_study(tr, t_end=0.12, dt=1e-4, settle=0.06)
    assert st.full.stats["dof_names"] == st.DOF_NAMES
    # angles alike (Figs 2.13/2.14): under 1/6000 of the thesis's 0-6 rad angle axis
    assert st.hit_back.max_theta_diff < 1e-3
    assert st.hit_back.max_alpha_diff > st.hit_back.max_alpha_dec  # impacts jolt the light input shaft
    assert st.gear.pair == 2 and st.gear.rb_driving == pytest.approx(st.inertia.ratio * st.gear.rb_driven)


# ------------------------------------------------------------------------------ the one decoupled pipeline
@pytest.fixture(scope="module")
def sampled_stage(tr):
    """Stage 1, sampled: the lumped speed-1 baseline over 0.3 s, EOM acceleration every 1e-4 s."""
    return decoupled_baseline(build_baseline(tr, 1), (0.0, 0.3), "sampled")


@pytest.fixture(scope="module")
def first_impacts_stage(tr):
    """Stage 1, sampled, over 0.1 s: the first four impacts of pairs 2 and 3 fall before 0.06 s."""
    return decoupled_baseline(build_baseline(tr, 1), (0.0, 0.1), "sampled")


def test_pipeline_exact_and_lsoda_agree_over_the_first_impacts(first_impacts_stage):
    """One sampled drive, two SDOF methods: the first impacts (an insensitive horizon) coincide.

    With the same piecewise-linear samples both solve the same SDOF, so the gap is LSODA's error: at its
    default tolerance (rtol 1e-8, atol 1e-8 (b, b w_n)) below 1e-5 s in time and 2e-4 in impact speed over
    the first four impacts (measured 2e-6 s, 6e-5), and a hundred times smaller at rtol 1e-10.  The
    ODE default, a cubic spline of the same samples, differs from them by ~1e-6 relative only.
    """
    exact = solve_decoupled(first_impacts_stage, pairs=(2, 3), method="exact")
    assert all(isinstance(p.drive, PiecewiseLinearDrive) and p.solution.solver == "exact" for p in exact.pairs)
    runs = [(solve_decoupled(first_impacts_stage, pairs=(2, 3), method="LSODA", interpolation="linear"), 1e-5, 2e-4),
            (solve_decoupled(first_impacts_stage, pairs=(2, 3), method="LSODA", interpolation="linear", rtol=1e-10),
             1e-7, 2e-6),
            (solve_decoupled(first_impacts_stage, pairs=(2, 3), method="LSODA"), 1e-5, 2e-4)]
    assert isinstance(runs[-1][0][2].drive, SampledDrive)
    for ode, tol_t, tol_v in runs:
        assert ode.pair_ids == exact.pair_ids == (2, 3)
        for p in (2, 3):
            ex, od = exact[p].solution.impacts[:4], ode[p].solution.impacts[:4]
            assert len(ex) == len(od) == 4
            for a, b in zip(ex, od, strict=True):
                assert a.side == b.side
                assert abs(a.t - b.t) < tol_t
                assert abs(a.velocity - b.velocity) < tol_v * abs(a.velocity)


def test_sampled_and_harmonic_drives_agree_for_the_linear_baseline(tr):
    """Started on its steady cycle, the linear rigid baseline is its frequency response: same drive, same rattle.

    The clutch stays in one stage at the cruise point, so the harmonic response is exact; the sampled
    drive differs from it by Radau's error (rtol 1e-8) and the piecewise-linear interpolation of the 1e-4 s
    samples, ``(h omega)^2 / 8 = 1.9e-6`` of the amplitude.  The SDOFs driven by the two then part by less
    than 1e-6 s and 1e-5 in impact speed over the first four impacts (measured 6e-8 s, 2e-6).
    """
    base = build_baseline(tr, 1)
    hs = decoupled_baseline(base, (0.0, 0.3), "harmonic")
    assert hs.response.linear and hs.solution is None
    ss = decoupled_baseline(base, (0.0, 0.3), "sampled", y0=hs.response.steady_state(0.0))
    t = np.linspace(0.0, 0.3, 3001)
    for g in base.drivers:
        amp = hs.acceleration_drive(g.pair).amplitudes[0]
        ms, mh = ss.motion(g.pair), hs.motion(g.pair)
        assert np.max(np.abs(ms.acceleration(t) - mh.acceleration(t))) < 1e-6 * amp
        assert np.max(np.abs(ss.acceleration_drive(g.pair)(t) - hs.acceleration_drive(g.pair)(t))) < 4e-6 * amp
        assert np.max(np.abs(ms.velocity(t) - mh.velocity(t))) < 1e-6
        assert np.max(np.abs(ms.angle(t) - mh.angle(t))) < 1e-7
    rs, rh = solve_decoupled(ss, pairs=(2, 3)), solve_decoupled(hs, pairs=(2, 3))
    for p in (2, 3):
        ex, hx = rs[p].solution.impacts[:4], rh[p].solution.impacts[:4]
        assert len(ex) == len(hx) == 4
        for a, b in zip(ex, hx, strict=True):
            assert a.side == b.side and abs(a.t - b.t) < 1e-6 and abs(a.velocity - b.velocity) < 1e-5 * abs(a.velocity)


def test_simulate_decoupled_is_the_pipeline_laid_out(tr):
    """Its loose-gear columns are the pipeline's SDOF (exact method here) through q = r_b,d theta_d - r_b,g psi."""
    te = np.linspace(0.0, 0.05, 501)
    sol = simulate_decoupled(tr, 1, (2, 3), (0.0, 0.05), te, method="exact", sample_dt=1e-4)
    stage = decoupled_baseline(build_baseline(tr, 1), (0.0, 0.05), "sampled", sample_dt=1e-4, t_eval=te, rtol=1e-7)
    gaps = build_full(tr, 1, (2, 3)).static_gap()
    for j, p in enumerate((2, 3)):
        pr = stage.solve_pair(p, "exact", (float(gaps[j]), 0.0), te)
        g = pr.gear
        np.testing.assert_array_equal(sol.extras["q"][:, j], pr.solution.y[:, 0])
        np.testing.assert_array_equal(sol.extras["contact_force"][:, j], pr.force)
        psi = (g.rb_driving * sol.y[:, g.dof] - pr.solution.y[:, 0]) / g.rb_driven
        np.testing.assert_allclose(sol.y[:, 3 + j], psi, rtol=1e-14, atol=0)
    assert sol.stats["event_pairs"] and set(sol.stats["event_pairs"]) <= {2, 3}


def test_decoupled_module_has_no_ode_loop_of_its_own():
    """The SDOFs go through solve_pair: nothing of the full model's integration loop is imported."""
    import ast
    from pathlib import Path

    import rattle.simulation.decoupled as mod

    tree = ast.parse(Path(mod.__file__).read_text())
    modules = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
    assert "rattle.simulation.full" not in modules and "scipy.integrate" not in modules
    assert not hasattr(dcp, "DECOUPLED_SOLVERS")


def test_pipeline_bad_inputs(tr, sampled_stage):
    base = build_baseline(tr, 1)
    for call, name in (
        (lambda: decoupled_baseline(base, (0.0, 0.1), "spline"), "drive"),
        (lambda: decoupled_baseline(base, (0.0, 0.1), sample_dt=0.0), "sample_dt"),
        (lambda: sampled_stage.solve_pair(2, "Euler"), "method"),
        (lambda: sampled_stage.solve_pair(2, interpolation="quintic"), "interpolation"),
        (lambda: sampled_stage.solve_pair(1), "pair"),
        (lambda: solve_decoupled(base), "t_span"),
        (lambda: solve_decoupled(sampled_stage, drive="harmonic"), "drive"),
        (lambda: solve_decoupled(sampled_stage, pairs=(2, 2)), "pairs"),
    ):
        with pytest.raises(ParameterError) as info:
            call()
        assert info.value.name == name


# ------------------------------------------------------------------- thesis levels of Figs 2.13/2.14
def test_harmonic_acceleration_bound_closed_form():
    from rattle.thesis.levels import harmonic_acceleration_bound

    # speed 5 + 15 sin(38.8 t) spans -10..20 rad/s; its acceleration amplitude is 15 * 38.8
    assert harmonic_acceleration_bound(-10.0, 20.0, 38.8) == pytest.approx(15.0 * 38.8, rel=1e-15)
    for args, name in (((1.0, 1.0, 38.8), "speed_hi"), ((0.0, 1.0, 0.0), "frequency")):
        with pytest.raises(ParameterError) as info:
            harmonic_acceleration_bound(*args)
        assert info.value.name == name


def test_rotation_from_the_windup_start_is_the_rigid_chain_closed_form(tr):
    """Thesis configuration: from rest with the mean torque reacted, J theta'' = tau_a sin(wt) gives
    theta(t) = tau_a / (J w) (t - sin(wt) / w); J is the chain inertia seen at the engine (r^T M r)."""
    from rattle.thesis.levels import start_transient

    base = build_baseline(tr, 1)
    r = base.rigid_mode
    j = float(r @ base.M @ r)
    tau_a, w = 40.0, 38.8  # nt350.toml: excitation amplitude [N m] and frequency [rad/s]
    assert tr.excitation.amplitudes == (tau_a,) and tr.excitation.frequencies == (w,)
    st = start_transient(tr, "windup", t_end=0.5, dt=1e-4)
    t = 0.5
    assert st["rotation"] == pytest.approx(tau_a / (j * w) * (t - math.sin(w * t) / w), rel=0.01)
    # the speed swings between 0 and 2 tau_a / (J w) (the clutch mode adds a small ripple)
    assert st["omega_range"][0] == pytest.approx(0.0, abs=0.05 * 2 * tau_a / (j * w))
    assert st["omega_range"][1] == pytest.approx(2 * tau_a / (j * w), rel=0.05)


def test_pinion_speed_inside_fig_2_13_axis_only_in_the_thesis_configuration(tr):
    """Zhao (2002) Fig 2.13: pinion speed ticks -10..20 rad/s, so a steady acceleration at 38.8 rad/s of at most
    38.8 * 15 = 582 rad/s^2.  The thesis configuration stays inside; the vehicle configuration cruises above it."""
    from rattle.thesis.levels import harmonic_acceleration_bound, start_transient, thesis_level

    lo = thesis_level("Fig 2.13/2.14", "omega1_min_dec")["value"]
    hi = thesis_level("Fig 2.13/2.14", "omega1_max_dec")["value"]
    assert (lo, hi) == (-10.0, 20.0)
    st = start_transient(tr, "windup", t_end=0.5, dt=1e-4)
    assert lo <= st["omega_range"][0] and st["omega_range"][1] <= hi
    assert st["steady_alpha"] <= harmonic_acceleration_bound(lo, hi, 38.8)
    veh = load_transmission(configuration="vehicle")
    sv = start_transient(veh, veh.excitation.initial_state, t_end=0.5, dt=1e-4)
    assert sv["omega_range"][1] > hi


def test_table_2_1_passes_its_full_model_tolerance_on():
    tr = load_transmission()
    with pytest.raises(ParameterError) as info:  # checked by compare_speed before anything is solved
        dcp.table_2_1(tr, speeds=(1,), settle_periods=0, n_periods=2, rtol=0.0)
    assert info.value.name == "rtol"
