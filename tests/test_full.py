"""Full coupled model with backlash, the 4-DOF model of Fig 2.11 and its decoupled variant."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from rattle.conventions import COAST, DRIVE, FREE
from rattle.errors import ParameterError
from rattle.models.baseline import build_baseline
from rattle.models.full import build_full
from rattle.simulation.baseline import simulate_baseline
from rattle.simulation.decoupled import simulate_decoupled
from rattle.simulation.four_dof import simulate_four_dof
from rattle.simulation.full import full_energy, simulate_full, simulate_full_model
from rattle.solution import ContactEvent, Solution
from rattle.transmission.load import load_transmission, read_transmission_dict, transmission_from_dict

OMEGA_EXC = 38.8


@pytest.fixture(scope="module")
def tr():
    return load_transmission()


@pytest.fixture(scope="module")
def short_run(tr):
    """Speed 1, all four unladen pairs with their own DOF, 0.2 s, output at every step and switch."""
    model = build_full(tr, 1)
    return model, simulate_full_model(model, (0.0, 0.2))


def test_model_layout(tr):
    m = build_full(tr, 1)
    assert m.pairs == (2, 3, 4, 5)
    assert m.dof_names == ("engine", "input", "output", "loose 2", "loose 3", "loose 4", "loose 5")
    # the loose gears are not lumped: the baseline inertia is the lumped one minus their reflections
    lumped = build_baseline(tr, 1)
    refl = {2: 1, 3: 2, 4: 2, 5: 2}
    dm = np.diag(lumped.M) - np.diag(m.baseline.M)
    expected = np.zeros(3)
    for g in m.gears:
        expected[refl[g.pair]] += g.driven_inertia * g.ratio**2
    np.testing.assert_allclose(dm, expected, rtol=1e-12, atol=1e-15)
    # eq 2.19 preserves the rigid-body kinetic energy: r^T M r is the same lumped or with loose DOFs
    assert m.rigid_mode @ m.M @ m.rigid_mode == pytest.approx(
        lumped.rigid_mode @ lumped.M @ lumped.rigid_mode, rel=1e-12)


def test_short_speed1_run_has_contact_events(short_run):
    model, sol = short_run
    assert isinstance(sol, Solution) and sol.t[-1] == pytest.approx(0.2)
    assert sol.events and all(isinstance(e, ContactEvent) for e in sol.events)
    pairs = sol.stats["event_pairs"]
    assert len(pairs) == len(sol.events)
    assert set(pairs) == {2, 3, 4, 5}  # every unladen pair rattles at speed 1 (Zhao 2002, §4.6.2)
    times = [e.t for e in sol.events]
    assert times == sorted(times)
    q, b = sol.extras["q"], np.array([g.backlash for g in model.gears])
    for e, pid in zip(sol.events, pairs, strict=True):
        j = model.pairs.index(pid)
        i = int(np.argmin(np.abs(sol.t - e.t)))
        assert sol.t[i] == pytest.approx(e.t, abs=1e-12)
        assert q[i, j] == pytest.approx(e.side * b[j], abs=1e-9 * b[j])  # located on the contact boundary
        if e.entered:  # an impact moves into the flank
            assert e.side * e.velocity > 0
    # region labels are consistent with q
    reg = sol.extras["regime"]
    tol = 1e-9 * b
    assert np.all(q[reg == DRIVE] >= (b - tol)[np.nonzero(reg == DRIVE)[1]])
    assert np.all(q[reg == COAST] <= (-b + tol)[np.nonzero(reg == COAST)[1]])
    assert np.all(np.abs(q[reg == FREE]) <= (b + tol)[np.nonzero(reg == FREE)[1]])
    f = sol.extras["contact_force"]
    assert np.all(f[reg == FREE] == 0.0)
    assert 10.0 < np.max(np.abs(f)) < 1e4  # tens to hundreds of N (thesis Figs 2.17, 4.11-4.14)


def test_events_carry_their_pair(short_run):
    """Every switch of pair p has ContactEvent.pair = p (also listed in stats["event_pairs"])."""
    model, sol = short_run
    assert [e.pair for e in sol.events] == list(sol.stats["event_pairs"])
    assert set(sol.stats["event_pairs"]) <= set(model.pairs)
    assert sol.stats["n_switches"] == sol.stats["n_events"] == len(sol.events)
    assert sol.stats["method"] == "LSODA" and sol.stats["n_segments"] == len(sol.events) + 1
    assert sol.stats["n_recovered"] >= 0


def test_short_horizon_agrees_across_integrators(tr):
    """Over 30 ms (before the chaos of the coupled rattle amplifies tolerance-level differences: by 60 ms the
    three disagree on the number of impacts) the one event-restart integrator gives the same switches with
    LSODA, DOP853 and Radau at tight tolerances (measured: within 8e-9 s)."""
    model = build_full(tr, 1, pairs=(2, 3))
    runs = [simulate_full_model(model, (0.0, 0.03), method=m, rtol=1e-10) for m in ("LSODA", "DOP853", "Radau")]
    ref = runs[1]
    assert ref.n_switches >= 4
    for sol in runs:
        assert [(e.pair, e.side, e.entered) for e in sol.events] == [(e.pair, e.side, e.entered) for e in ref.events]
        for a, b in zip(sol.events, ref.events, strict=True):
            assert a.t == pytest.approx(b.t, abs=1e-7)


def test_integrate_contacts_adapter_keeps_its_dictionary(tr):
    """The old interface (kept for other modules) is a thin adapter of the shared integrator."""
    from rattle.models.full import FullDynamics
    from rattle.simulation.full import initial_regime, integrate_contacts

    model = build_full(tr, 1, pairs=(2,))
    sys_ = FullDynamics(model)
    y = model.initial_state()
    nb, p = model.baseline.n_dof, 1
    x0 = np.concatenate([model.baseline.to_coordinates(y[:nb]), y[nb:nb + p]])
    v0 = np.concatenate([model.baseline.to_coordinates(y[nb + p:2 * nb + p]), y[2 * nb + p:]])
    yx = np.concatenate([x0, v0])
    reg0 = initial_regime(sys_.gaps(yx)[0], sys_.b)
    atol = np.concatenate([np.full(sys_.N, 1e-10), np.full(sys_.N, 1e-8)])
    out = integrate_contacts(sys_, yx, reg0, 0.0, 0.05, None, "LSODA", 1e-7, atol, 1e-4, 1000)
    assert set(out) >= {"t", "y", "regime", "events", "event_pairs", "n_segments", "nlu"}
    assert out["y"].shape == (out["t"].size, yx.size) and out["regime"].shape == (out["t"].size, 1)
    assert out["events"] and all(e.pair == 2 for e in out["events"]) and set(out["event_pairs"]) == {0}
    assert out["n_segments"] == len(out["events"]) + 1


def test_alternating_entries_and_exits_per_pair(short_run):
    model, sol = short_run
    for pid in model.pairs:
        ev = [e for e, p in zip(sol.events, sol.stats["event_pairs"], strict=True) if p == pid]
        for a, b in itertools.pairwise(ev):
            assert a.entered != b.entered
            if a.entered:
                assert b.side == a.side  # leave the flank that was hit


def test_generalised_momentum_balance_through_impacts(short_run):
    # contact forces are internal: d/dt (r^T M theta') = tau(t) - tau_m in cruise (no drag)
    model, sol = short_run
    n = model.n_dof
    p = sol.y[:, n:] @ model.M @ model.rigid_mode
    expected = p[0] + 40.0 / OMEGA_EXC * (1.0 - np.cos(OMEGA_EXC * sol.t))
    np.testing.assert_allclose(p, expected, rtol=0, atol=1e-6 * np.max(np.abs(p)))


def test_energy_is_conserved_through_impacts_without_damping():
    d = read_transmission_dict()
    d["damping"]["ratio"] = 0.0
    d["mesh"]["damping_ratio"] = 0.0
    d["excitation"]["mean_torque"] = 0.0
    d["excitation"]["amplitudes"] = [0.0]
    d["driveline"]["road_load"] = "none"
    t2 = transmission_from_dict(d)
    model = build_full(t2, 1, pairs=(2, 3))
    y0 = np.zeros(2 * model.n_dof)
    y0[model.n_dof] = 30.0  # engine spinning, everything else at rest: the clutch winds up, gears rattle
    sol = simulate_full_model(model, (0.0, 0.05), initial="rest", y0=y0, rtol=1e-10)
    assert sol.n_switches >= 4
    e = full_energy(model, sol)
    total = e["kinetic"] + e["potential"]
    assert total[0] == pytest.approx(0.5 * 0.12 * 30.0**2)
    np.testing.assert_allclose(total, total[0], rtol=2e-6)
    assert np.all(e["dissipated"] == 0.0)


def test_damped_energy_balance(short_run):
    model, _ = short_run
    te = np.linspace(0.0, 0.08, 80001)
    s2 = simulate_full_model(model, (0.0, 0.08), t_eval=te, rtol=1e-9)
    assert s2.n_switches >= 4
    e = full_energy(model, s2)
    assert e["dissipated"][-1] > 0.0
    assert np.max(np.abs(e["residual"])) < 2e-4 * np.max(np.abs(e["input"]))


@pytest.mark.parametrize("shafts", ["rigid", "flexible"])
def test_zero_backlash_stiff_mesh_reduces_to_the_lumped_baseline(tr, shafts):
    """With b -> 0 and a very stiff unladen mesh the loose gears ride with their drivers (eq 2.19)."""
    t2 = tr
    for pid in (2, 3, 4, 5):
        t2 = t2.replace_pair(pid, backlash=0.0, unladen_stiffness=1.0e11)  # compliance error ~ m_e a / k
    te = np.linspace(0.0, 0.2, 401)
    full = build_full(t2, 1, shafts=shafts, n_modes=2)
    sf = simulate_full_model(full, (0.0, 0.2), t_eval=te, max_step=np.inf, rtol=1e-9)
    assert sf.n_switches == 0  # a zero-backlash law is linear: nothing to switch
    base = build_baseline(t2, 1, shafts=shafts, n_modes=2)
    sb = simulate_baseline(base, (0.0, 0.2), t_eval=te, rtol=1e-9)
    nb, n = base.n_dof, full.n_dof
    om_b, om_f = sb.y[:, nb:], sf.y[:, n:n + nb]
    scale = np.max(np.ptp(om_b, axis=0))
    assert np.max(np.abs(om_f - om_b)) < 2e-3 * scale
    # angles: relative to their oscillation about the rigid drift (a/ω² ≈ 0.2 rad here); measured 7.6e-6 of it in
    # the thesis configuration and 6e-6 with the vehicle, independent of rtol (1e-9..1e-11) and of k (1e10..1e11)
    drift = sb.y[:, :nb] - np.outer(te, sb.y[:, nb:].mean(axis=0)) - sb.y[0, :nb]
    osc = np.max(np.ptp(drift, axis=0))
    assert np.max(np.abs(sf.y[:, :nb] - sb.y[:, :nb])) < 1e-4 * osc
    for j, g in enumerate(full.gears):  # loose speed = ratio x driving speed
        ref = g.ratio * sf.y[:, n + g.dof]  # from rest the speeds pass through 0: relative to their range
        np.testing.assert_allclose(sf.y[:, n + nb + j], ref, rtol=1e-4, atol=1e-4 * np.ptp(ref))


def test_four_dof_full_and_decoupled(tr):
    te = np.linspace(0.0, 0.2, 2001)
    full = simulate_four_dof(tr, "full", (0.0, 0.2), t_eval=te)
    dec = simulate_four_dof(tr, "decoupled", (0.0, 0.2), t_eval=te)
    assert full.y.shape == dec.y.shape == (te.size, 8)  # theta_1..4 then speeds, Fig 2.11 numbering
    assert full.stats["dof_names"] == dec.stats["dof_names"] == ("engine", "input", "output", "loose 2")
    assert full.impacts and dec.impacts
    # same first impact: before it the loose gear flies freely and only its inertia differs
    assert dec.impacts[0].t == pytest.approx(full.impacts[0].t, abs=2e-4)
    assert dec.impacts[0].side == full.impacts[0].side
    # driving-gear displacement and speed nearly identical (Figs 2.13/2.14)
    assert np.max(np.abs(full.y[:, 1] - dec.y[:, 1])) < 1e-3
    assert np.max(np.abs(full.y[:, 5] - dec.y[:, 5])) < 0.05 * np.ptp(dec.y[:, 5])
    # the decoupled rattle response satisfies its own SDOF geometry: q = r_b,d theta_2 - r_b,g theta_4
    m = build_full(tr, 1, pairs=(2,))
    g = m.gears[0]
    np.testing.assert_allclose(dec.extras["q"][:, 0], g.rb_driving * dec.y[:, 1] - g.rb_driven * dec.y[:, 3],
                               atol=1e-12)


def test_decoupled_all_pairs_runs(tr):
    te = np.linspace(0.0, 0.1, 1001)
    sol = simulate_decoupled(tr, 1, t_span=(0.0, 0.1), t_eval=te)
    assert sol.y.shape == (te.size, 2 * 7)
    assert set(sol.stats["event_pairs"]) <= {2, 3, 4, 5} and sol.events
    assert sol.stats["baseline_wall_time"] > 0 and sol.stats["sdof_wall_time"] > 0


def test_time_varying_laden_mesh_in_the_full_model(tr):
    sol = simulate_full(tr, 1, pairs=(2,), t_span=(0.0, 0.06), mesh="time-varying")
    k = sol.extras["mesh_force"] / np.maximum(np.abs(sol.extras["mesh_force"]), 1e-300)
    assert np.all(k > 0)  # the laden mesh stays loaded on its drive flank
    assert sol.events


def test_flexible_full_model_short_run(tr):
    sol = simulate_full(tr, 1, pairs=(2,), t_span=(0.0, 0.05), shafts="flexible", n_modes=2)
    assert sol.y.shape[1] == 2 * (29 + 1)
    assert sol.events


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda t: build_full(t, 1, pairs=(1,)), "pairs"),
        (lambda t: build_full(t, 1, pairs=(2, 2)), "pairs"),
        (lambda t: build_full(t, 7), "speed"),
        (lambda t: simulate_four_dof(t, "half"), "variant"),
        (lambda t: simulate_full(t, 1, t_span=(0.0, 0.01), max_step=0.0), "max_step"),
        (lambda t: simulate_full(t, 1, t_span=(0.0, 0.01), method="Euler"), "method"),
        (lambda t: simulate_full(t, 1, t_span=(0.0, 0.01), q0=[np.nan] * 4), "q0"),
        (lambda t: simulate_decoupled(t, 1, t_span=(0.0, 0.01), sample_dt=-1.0), "sample_dt"),
        (lambda t: simulate_full_model("model", (0.0, 1.0)), "model"),
    ],
)
def test_bad_arguments(tr, call, name):
    with pytest.raises(ParameterError) as info:
        call(tr)
    assert info.value.name == name
