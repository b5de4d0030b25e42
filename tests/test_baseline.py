"""Baseline laden model: assembly, modes, statics, rigid vs flexible, mesh models, energy (rattle.models.baseline)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from rattle.errors import ParameterError
from rattle.models.baseline import (
    PiecewiseLinearLaw,
    build_baseline,
    modal_analysis,
    natural_frequencies,
    static_equilibrium,
)
from rattle.simulation.baseline import driving_gear_motion, energy_terms, simulate_baseline
from rattle.solution import Solution
from rattle.transmission.load import load_transmission, read_transmission_dict, transmission_from_dict

DEG = math.pi / 180.0
OMEGA_EXC = 38.8  # eq 4.12 [rad/s]


@pytest.fixture(scope="module")
def tr():
    return load_transmission()


@pytest.fixture(scope="module")
def raw():
    return read_transmission_dict()


@pytest.fixture(scope="module")
def rigid(tr):
    return build_baseline(tr, 1)


@pytest.fixture(scope="module")
def tr_vehicle():
    """The sensitivity configuration: the vehicle lumped on the output shaft, start in steady cruise."""
    return load_transmission(configuration="vehicle")


def _hand_inertias_speed1(tr, raw):
    """Rigid 3-DOF inertias of speed 1 lumped by hand from the raw file values (eq 2.19)."""
    p = {d["id"]: d for d in raw["pairs"]}
    rb = {i: (tr.pair(i).base_radius("input"), tr.pair(i).base_radius("output")) for i in p}
    i_in = (raw["clutch"]["hub_inertia"] + raw["shafts"]["input"]["inertia"]
            + p[1]["inertia_input"] + p[2]["inertia_input"]  # fixed pinions 1, 2
            + p[2]["inertia_output"] * (rb[2][0] / rb[2][1]) ** 2)  # loose 2nd gear, driven by its pinion
    dl = raw["driveline"]
    j_veh = (dl["vehicle_mass"] * dl["tyre_radius"] ** 2 + 4 * dl["wheel_inertia"]) if tr.driveline.include_vehicle \
        else 0.0
    i_out = (raw["shafts"]["output"]["inertia"]
             + sum(p[i]["inertia_output"] for i in (3, 4, 5))  # fixed 3rd-5th gears
             + p[1]["inertia_output"]  # laden 1st gear, locked by the 1-2 synchroniser
             + sum(p[i]["inertia_input"] * (rb[i][1] / rb[i][0]) ** 2 for i in (3, 4, 5))  # loose 3rd-5th
             + (dl["differential_inertia"] + j_veh) / dl["final_drive_ratio"] ** 2)
    return raw["engine"]["inertia"], i_in, i_out


def test_rigid_dofs_and_lumped_inertias_by_hand(tr, tr_vehicle, raw, rigid):
    assert rigid.dof_names == ("engine", "input", "output")
    np.testing.assert_allclose(np.diag(rigid.M), _hand_inertias_speed1(tr, raw), rtol=1e-12)
    veh = build_baseline(tr_vehicle, 1)
    np.testing.assert_allclose(np.diag(veh.M), _hand_inertias_speed1(tr_vehicle, raw), rtol=1e-12)
    assert veh.M[2, 2] > 100 * rigid.M[2, 2]  # the vehicle dominates the output shaft
    assert [d.pair for d in rigid.drivers] == [2, 3, 4, 5]
    assert rigid.driver(2).dof_name == "input" and rigid.driver(3).dof_name == "output"
    assert rigid.driver(2).rb_driving == pytest.approx(tr.pair(2).base_radius("input"))
    np.testing.assert_allclose(rigid.K @ rigid.rigid_mode, 0.0, atol=1e-9)


def test_two_dof_modal_closed_form():
    i1, i2, k = 0.12, 3.2e-3, 900.0
    w, phi = modal_analysis(np.diag([i1, i2]), k * np.array([[1.0, -1.0], [-1.0, 1.0]]))
    assert w[0] == 0.0
    assert w[1] == pytest.approx(math.sqrt(k * (1 / i1 + 1 / i2)), rel=1e-12)
    np.testing.assert_allclose(phi.T @ np.diag([i1, i2]) @ phi, np.eye(2), atol=1e-12)


def test_three_dof_modes_of_the_rigid_baseline_closed_form(tr, raw, rigid):
    i1, i2, i3 = _hand_inertias_speed1(tr, raw)
    rb_in, rb_out = tr.pair(1).base_radius("input"), tr.pair(1).base_radius("output")
    i3r = i3 * (rb_in / rb_out) ** 2  # output reflected to the input shaft
    ka = raw["clutch"]["k1"]  # the operating point (150 N·m) sits on the drive stage
    kb = tr.pair(1).laden_stiffness * rb_in**2  # linear mesh stiffness as torsional, eq 2.9 remark
    a = i1 * i2 * i3r
    b = ka * i3r * (i1 + i2) + kb * i1 * (i2 + i3r)
    c = ka * kb * (i1 + i2 + i3r)
    x = np.sort(np.roots([a, -b, c]).real)
    w, _ = natural_frequencies(rigid)
    np.testing.assert_allclose(w, [0.0, *np.sqrt(x)], rtol=1e-9)
    # thesis configuration: the clutch mode (flywheel against the gearbox) far above the 38.8 rad/s excitation
    assert w[1] == pytest.approx(498.0, rel=0.01) and w[1] > 10 * 38.8


def test_the_vehicle_puts_a_flywheel_antiresonance_next_to_the_excitation(tr_vehicle, raw):
    """Sensitivity configuration: 0, 93, 3.9e3 rad/s, and an anti-resonance sqrt(k1 / J_gearbox) near 38.8."""
    veh = build_baseline(tr_vehicle, 1)
    w, _ = natural_frequencies(veh)
    assert w[1] == pytest.approx(93.0, abs=1.0) and w[2] == pytest.approx(3.9e3, rel=0.02)
    _i1, i2, i3 = _hand_inertias_speed1(tr_vehicle, raw)
    rb_in, rb_out = tr_vehicle.pair(1).base_radius("input"), tr_vehicle.pair(1).base_radius("output")
    w_anti = math.sqrt(raw["clutch"]["k1"] / (i2 + i3 * (rb_in / rb_out) ** 2))
    assert w_anti == pytest.approx(35.6, abs=0.5)


def test_static_windup_hand_computation(tr, raw, rigid):
    cl = raw["clutch"]
    tau_m = raw["excitation"]["mean_torque"]
    b1 = cl["beta1_deg"] * DEG
    hand = b1 + (tau_m - cl["k2"] * b1) / cl["k1"]  # drive stage of eq 2.13 solved for tau_cl = tau_m
    st = static_equilibrium(rigid)
    assert st["windup"] == pytest.approx(hand, rel=1e-9)
    assert math.degrees(st["windup"]) == pytest.approx(12.45, abs=0.01)  # dossier §5.2: "about 12.5 deg"
    assert st["clutch_torque"] == pytest.approx(tau_m, rel=1e-9)
    rb_in, rb_out = tr.pair(1).base_radius("input"), tr.pair(1).base_radius("output")
    assert st["mesh_force"] == pytest.approx(tau_m / rb_in, rel=1e-9)  # the laden mesh carries it all
    assert st["road_load"] == pytest.approx(tau_m * rb_out / rb_in, rel=1e-12)  # steady cruise
    assert st["mean_acceleration"] == 0.0
    flex = build_baseline(tr, 1, shafts="flexible", n_modes=3)
    assert flex.static_windup == pytest.approx(hand, rel=1e-9)


def test_no_road_load_accelerates_the_chain(raw):
    d = read_transmission_dict()
    d["driveline"]["road_load"] = "none"
    m = build_baseline(transmission_from_dict(d), 1)
    assert m.mean_acceleration == pytest.approx(150.0 / float(m.rigid_mode @ m.M @ m.rigid_mode), rel=1e-12)


@pytest.mark.parametrize("model", ["modal", "rayleigh"])
def test_proportional_damping_ratios(model):
    d = read_transmission_dict()
    d["damping"]["model"] = model
    m = build_baseline(transmission_from_dict(d), 1, shafts="flexible", n_modes=None)
    w, phi = natural_frequencies(m)
    modal_c = phi.T @ m.C @ phi
    zeta = np.diag(modal_c)[1:] / (2 * w[1:])
    if model == "modal":  # every elastic mode at the ratio, the rigid-body rotation undamped
        np.testing.assert_allclose(zeta, 0.05, rtol=1e-8)
        np.testing.assert_allclose(m.C @ m.rigid_mode, 0.0, atol=1e-9 * np.max(np.abs(m.C)))
        np.testing.assert_allclose(modal_c - np.diag(np.diag(modal_c)), 0.0, atol=1e-8 * np.max(modal_c))
    else:  # alpha M + beta K fitted to the first two elastic modes; the mass part brakes the rotation
        np.testing.assert_allclose(zeta[:2], 0.05, rtol=1e-8)
        assert zeta[2] > 0.05
        assert m.rigid_mode @ m.C @ m.rigid_mode > 0.0


def test_clutch_helper_reproduces_the_damper(tr):
    cl = tr.clutch_damper()
    law = PiecewiseLinearLaw(cl)
    d = np.linspace(-25 * DEG, 25 * DEG, 2001)
    np.testing.assert_allclose([law.value(x) for x in d], cl.torque(d), rtol=1e-12, atol=1e-12)
    for x in (-20 * DEG, -8 * DEG, 0.01, 12.4 * DEG):
        assert law.energy(x) == pytest.approx(quad(lambda u: float(cl.torque(u)), 0.0, x, points=[
            cl.beta3, cl.beta2, cl.beta1])[0], rel=1e-10)


def test_flexible_model_has_29_dofs_and_the_reduction_keeps_the_low_modes(tr):
    full = build_baseline(tr, 1, shafts="flexible", n_modes=None)
    red = build_baseline(tr, 1, shafts="flexible", n_modes=3)
    assert len(full.dof_names) == 29  # Zhao (2002), §4.2
    assert red.coordinate_names[:5] == ("engine", "input/clutch", "mode 1", "mode 2", "mode 3")
    wf, _ = natural_frequencies(full)
    wr, _ = natural_frequencies(red, reduced=True)
    np.testing.assert_allclose(wr[:4], wf[:4], rtol=2e-3)
    assert red.driver(2).dof_name == "input/pair 2" and red.driver(3).dof_name == "output/pair 3"


def test_the_fourth_flexible_mode_is_far_above_the_third_with_the_vehicle(tr, tr_vehicle):
    """Zhao (2002), §4.2, keeps 3 modes because the 4th is far above the 3rd: so with the vehicle at the output
    (its shaft segment then twists against a near-fixed end); without it the 4th is only ~1.2x the 3rd (the
    chapter on the NT350 reports both)."""
    wv, _ = natural_frequencies(build_baseline(tr_vehicle, 1, shafts="flexible", n_modes=None))
    wt, _ = natural_frequencies(build_baseline(tr, 1, shafts="flexible", n_modes=None))
    assert wv[3] > 3 * wv[2]
    assert wt[3] < 2 * wt[2]


def _steady(sol: Solution, model, pair: int, periods: float = 2.0):
    d = model.driver(pair)
    t = sol.t
    sel = t >= t[-1] - periods * 2 * math.pi / OMEGA_EXC
    om = sol.y[sel, model.n_dof + d.dof]
    al = sol.extras["alpha"][sel, d.dof]
    return float(np.ptp(om)), float(np.sqrt(np.mean((al - al.mean()) ** 2)))


def test_rigid_and_flexible_baselines_are_close_at_speed_1(tr, rigid):
    """Zhao (2002) Figs 4.1/4.2: rigid (3 DOF) and flexible (29 DOF, 3 modes) responses fairly close.

    Tolerance: the driving-gear speed fluctuation and acceleration RMS of every unladen pair, in steady
    state (last two excitation periods of 3 s), agree within 12 %.  The 3-mode reduction itself is checked
    against the unreduced 29-DOF model within 1 % (speed) and 2 % (acceleration) over the third excitation
    period from the same start; measured: 6e-7.  (The unreduced model is stiff: 3 s of it take ~5 min, and
    started from the reduced model's state it first rings at its high modes, so the check runs both from
    the common start.)
    """
    te = np.linspace(0.0, 3.0, 6001)
    sr = simulate_baseline(rigid, (0.0, 3.0), t_eval=te)
    flex3 = build_baseline(tr, 1, shafts="flexible", n_modes=3)
    sf = simulate_baseline(flex3, (0.0, 3.0), t_eval=te)
    t_red = 3 * 2 * math.pi / OMEGA_EXC  # three excitation periods
    te_red = te[te <= t_red]
    flex_all = build_baseline(tr, 1, shafts="flexible", n_modes=None)
    sa = simulate_baseline(flex_all, (0.0, t_red), t_eval=te_red)
    s3 = simulate_baseline(flex3, (0.0, t_red), t_eval=te_red)
    for pair in (2, 3, 4, 5):
        pp_r, rms_r = _steady(sr, rigid, pair)
        pp_f, rms_f = _steady(sf, flex3, pair)
        pp_a, rms_a = _steady(sa, flex_all, pair, periods=1.0)
        pp_3, rms_3 = _steady(s3, flex3, pair, periods=1.0)
        assert pp_f == pytest.approx(pp_r, rel=0.12)
        assert rms_f == pytest.approx(rms_r, rel=0.12)
        assert pp_a == pytest.approx(pp_3, rel=0.01)
        assert rms_a == pytest.approx(rms_3, rel=0.02)


def test_constant_and_time_varying_mesh_baselines_nearly_identical(tr, rigid):
    """Zhao (2002) Figs 4.5/4.6: constant vs time-varying laden stiffness, baseline "almost the same".

    Tolerance: output-shaft angle within 1e-4 rad of each other over 1 s and its speed fluctuation within
    1 %; the input-shaft speed fluctuation (which sees the mesh ripple directly) within 10 %.
    """
    te = np.linspace(0.0, 1.0, 4001)
    sc = simulate_baseline(rigid, (0.0, 1.0), t_eval=te, method="LSODA")
    tv = build_baseline(tr, 1, mesh="time-varying")
    st = simulate_baseline(tv, (0.0, 1.0), t_eval=te, method="LSODA")
    n = rigid.n_dof
    # the output shaft turns ~2.2 rad from rest in 1 s: the angles differ by < 1e-4 of that
    travel = np.ptp(sc.y[:, 2])
    assert travel > 1.0 and np.max(np.abs(sc.y[:, 2] - st.y[:, 2])) < 1e-4 * travel
    sel = te >= 0.5
    assert np.ptp(st.y[sel, n + 2]) == pytest.approx(np.ptp(sc.y[sel, n + 2]), rel=0.01)
    assert np.ptp(st.y[sel, n + 1]) == pytest.approx(np.ptp(sc.y[sel, n + 1]), rel=0.10)
    k = st.extras["mesh_stiffness"]
    assert np.ptp(k) / np.mean(k) == pytest.approx(0.20, abs=0.03)  # pair 1 ripple (parameters.md §2.5)


@pytest.mark.parametrize("shafts", ["rigid", "flexible"])
def test_energy_balance(tr, shafts):
    m = build_baseline(tr, 1, shafts=shafts, n_modes=3)
    te = np.linspace(0.0, 0.3, 30001)
    sol = simulate_baseline(m, (0.0, 0.3), t_eval=te, rtol=1e-10)
    e = energy_terms(m, sol)
    scale = float(np.max(np.abs(e["input"])))
    assert scale > 10.0  # the engine does work (J)
    assert np.max(np.abs(e["residual"])) < 1e-5 * scale
    assert e["dissipated"][-1] > 0.0


def test_momentum_balance_in_cruise(rigid):
    # d/dt (r^T M theta') = tau(t) - tau_m in steady cruise (modal damping spares the rigid-body mode)
    te = np.linspace(0.0, 0.5, 501)
    sol = simulate_baseline(rigid, (0.0, 0.5), t_eval=te, rtol=1e-10)
    n = rigid.n_dof
    p = sol.y[:, n:] @ rigid.M @ rigid.rigid_mode
    expected = p[0] + 40.0 / OMEGA_EXC * (1.0 - np.cos(OMEGA_EXC * te))
    np.testing.assert_allclose(p, expected, rtol=0, atol=1e-6 * np.max(np.abs(p)))


def test_simulation_result_and_driving_gear_motion(rigid):
    te = np.linspace(0.0, 0.2, 2001)
    sol = simulate_baseline(rigid, (0.0, 0.2), t_eval=te)
    assert isinstance(sol, Solution) and sol.y.shape == (te.size, 6) and sol.solver == "Radau"
    np.testing.assert_allclose(sol.y[0], rigid.initial_state(), atol=1e-9)  # RATTLE_PERTURB: 1e-12
    assert np.all(sol.y[0, rigid.n_dof:] == 0.0) or np.abs(sol.y[0, rigid.n_dof:]).max() < 1e-9  # at rest, wound up
    np.testing.assert_allclose(sol.extras["clutch_windup"][0], rigid.static_windup)
    g = driving_gear_motion(sol, rigid, 2)
    np.testing.assert_array_equal(g.omega, sol.y[:, 3 + 1])
    assert g.rb_driven == pytest.approx(rigid.driver(2).rb_driven)
    # accelerations from the EOM agree with differentiated speeds
    dv = np.gradient(g.omega, te)
    np.testing.assert_allclose(dv[5:-5], g.alpha[5:-5], atol=2e-3 * np.max(np.abs(g.alpha)))
    tm = te[:-1] + 0.5 * np.diff(te)
    np.testing.assert_allclose(g.velocity(tm), np.interp(tm, te, g.omega), atol=1e-3)
    assert float(g.angle(te[7])) == pytest.approx(g.theta[7])
    f = g.excitation(te)
    np.testing.assert_allclose(f, g.effective_mass * g.rb_driving * g.alpha, rtol=1e-12)


def test_rest_initial_state_and_methods_agree(rigid):
    te = np.linspace(0.0, 0.1, 201)
    a = simulate_baseline(rigid, (0.0, 0.1), t_eval=te, initial="rest", method="Radau", rtol=1e-9)
    b = simulate_baseline(rigid, (0.0, 0.1), t_eval=te, initial="rest", method="LSODA", rtol=1e-9)
    assert np.abs(a.y[0]).max() < 1e-9  # at rest (up to the optional 1e-12 perturbation, rattle.perturb)
    np.testing.assert_allclose(a.y, b.y, atol=1e-5 * np.max(np.abs(a.y)))


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda t, m: build_baseline(t, 6), "speed"),
        (lambda t, m: build_baseline(t, 1, shafts="bendy"), "shafts"),
        (lambda t, m: build_baseline(t, 1, shafts="flexible", n_modes=0), "n_modes"),
        (lambda t, m: build_baseline(t, 1, mesh="cai"), "mesh"),
        (lambda t, m: build_baseline("nt350", 1), "transmission"),
        (lambda t, m: simulate_baseline(m, (1.0, 0.0)), "t_span"),
        (lambda t, m: simulate_baseline(m, (0.0, 1.0), method="Euler"), "method"),
        (lambda t, m: simulate_baseline(m, (0.0, 1.0), rtol=-1.0), "rtol"),
        (lambda t, m: simulate_baseline(m, (0.0, 1.0), t_eval=[0.5, 0.2]), "t_eval"),
        (lambda t, m: simulate_baseline(m, (0.0, 1.0), initial="moving"), "initial"),
        (lambda t, m: simulate_baseline(m, (0.0, 1.0), y0=np.zeros(3)), "y0"),
        (lambda t, m: m.driver(1), "pair"),
    ],
)
def test_bad_arguments(tr, rigid, call, name):
    with pytest.raises(ParameterError) as info:
        call(tr, rigid)
    assert info.value.name == name
