"""Exact piecewise solver: textbook closed forms, impact physics, symmetry, sensitivity, bad input.

Reference values are written out here from textbook formulas (the linear damped
oscillator under harmonic forcing, e.g. Meirovitch, *Elements of Vibration
Analysis*, ch. 3; shared/spec/fet.md §3.1), never taken from the code under test.
The thesis-like case is also checked against an independent integration (DOP853
at rtol 1e-12 with event restarts), the fast path (``search="auto"``) against
the general certified march (``search="march"``) switch by switch, and the fast loop
(the kernel of ``rattle/solvers/_exact_kernel.py``, compiled or as plain Python) against
stored values of the code before it became the only fast loop
(``tests/reference/exact_fast_path.npz``).
"""

from __future__ import annotations

import importlib.util
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from closed_forms import linear_response
from scipy.integrate import simpson

import rattle.solvers.exact as exact_mod
from rattle.analysis.sensitivity import perturbation_growth
from rattle.components.drives import HarmonicDrive, PiecewiseLinearDrive
from rattle.errors import ParameterError, SolverError
from rattle.models.pair import RattlePair, thesis_drive, thesis_pair
from rattle.perturb import suspended
from rattle.solvers.exact import solve_pair_exact
from rattle.solvers.exact_model import build_exact_model
from rattle.solvers.ode import solve_pair_ode

T_DRIVE = 2 * math.pi / 38.8  # one period of the speed-1 excitation [s]


def pair_b(b: float, drag: float = 0.0) -> RattlePair:
    return thesis_pair(drag_torque=drag, half_backlash=b)


# ------------------------------------------------------------------ linear cases
def test_zero_backlash_is_the_textbook_linear_oscillator() -> None:
    p = pair_b(0.0, drag=0.02)
    m, c, k = p.effective_mass, p.damping, p.stiffness
    w = 0.6 * p.natural_frequency
    amp = 1.35e5  # rad/s² -> response ~1e-5 m
    drive = HarmonicDrive([amp], [w], [math.pi / 2])  # cos(w t)
    t = np.linspace(0, 0.012, 3001)
    y0 = (2e-6, -0.01)
    sol = solve_pair_exact(p, drive, (0.0, 0.012), y0, t_eval=t)
    x, v = linear_response(m, c, k, 0.02 / p.base_radius_driven, m * p.base_radius_driving * amp, w, *y0, t)
    scale = np.max(np.abs(x))
    np.testing.assert_allclose(sol.y[:, 0], x, rtol=0, atol=1e-11 * scale)
    np.testing.assert_allclose(sol.y[:, 1], v, rtol=0, atol=1e-11 * np.max(np.abs(v)))
    # with b = 0 the law k q + c q' holds on both sides of q = 0: nothing switches (as in the full model)
    assert sol.n_switches == 0 and set(sol.extras["region"].tolist()) == {1}
    np.testing.assert_allclose(sol.extras["force"], k * sol.y[:, 0] + c * sol.y[:, 1], rtol=1e-9, atol=1e-9)


def test_persistent_contact_matches_textbook() -> None:
    """Large drag holds the pair on the drive flank: q - b is the linear oscillator."""
    tau_d = 50.0  # N·m -> static deflection 4.8e-6 m
    p = pair_b(1.25e-4, drag=tau_d)
    m, c, k, b = p.effective_mass, p.damping, p.stiffness, p.half_backlash
    amp, w = 2.0e4, 38.8  # quasi-static ripple of ~1e-6 m
    drive = HarmonicDrive([amp], [w], [math.pi / 2])
    delta = tau_d / (p.base_radius_driven * k)
    y0 = (b + delta + 1e-7, 0.0)
    t = np.linspace(0, 0.2, 2001)
    sol = solve_pair_exact(p, drive, (0.0, 0.2), y0, t_eval=t)
    q0, v0 = sol.y[0]  # the state the solver started from (RATTLE_PERTURB may have moved it)
    x, v = linear_response(m, c, k, tau_d / p.base_radius_driven, m * p.base_radius_driving * amp, w, q0 - b, v0, t)
    assert sol.n_switches == 0
    assert np.all(sol.extras["region"] == 1)
    np.testing.assert_allclose(sol.y[:, 0] - b, x, rtol=0, atol=1e-12 * np.max(np.abs(x)))
    np.testing.assert_allclose(sol.y[:, 1], v, rtol=0, atol=1e-10 * np.max(np.abs(v)))


def test_free_flight_is_the_double_integral_of_the_drive() -> None:
    p = pair_b(1.0)  # gap never closed
    a, w, off = 300.0, 38.8, 20.0
    drive = HarmonicDrive([a], [w], offset=off)
    t = np.linspace(0, 0.3, 301)
    q0, v0 = 1e-3, -2e-3
    sol = solve_pair_exact(p, drive, (0.0, 0.3), (q0, v0), t_eval=t)
    q0, v0 = sol.y[0]  # the state the solver started from (RATTLE_PERTURB may have moved it)
    r1 = p.base_radius_driving
    q = q0 + v0 * t + r1 * (off * t**2 / 2 + a * (t / w - np.sin(w * t) / w**2))
    v = v0 + r1 * (off * t + a * (1 - np.cos(w * t)) / w)
    assert sol.n_switches == 0
    np.testing.assert_allclose(sol.y[:, 0], q, rtol=1e-12, atol=1e-16)
    np.testing.assert_allclose(sol.y[:, 1], v, rtol=1e-12, atol=1e-16)


def test_backlash_to_zero_recovers_the_linear_oscillator() -> None:
    w, amp = 0.6 * 2.0859e4, 1.35e5
    drive = HarmonicDrive([amp], [w], [math.pi / 2])
    t = np.linspace(0, 0.006, 1501)
    ref = pair_b(0.0)
    x, _ = linear_response(
        ref.effective_mass,
        ref.damping,
        ref.stiffness,
        0.0,
        ref.effective_mass * ref.base_radius_driving * amp,
        w,
        0,
        0,
        t,
    )
    errs = []
    for b in (1e-9, 1e-10, 1e-11):
        sol = solve_pair_exact(pair_b(b), drive, (0.0, 0.006), (0.0, 0.0), t_eval=t)
        errs.append(np.max(np.abs(sol.y[:, 0] - x)))
    # the error is first order in b: a factor ~10 per decade, and small against the response
    assert errs[0] / errs[1] > 5 and errs[1] / errs[2] > 5
    assert errs[2] < 1e-5 * np.max(np.abs(x))


def test_single_impact_restitution_is_exp_of_minus_zeta_pi() -> None:
    """Unforced impact: contact lasts π/ω_d and returns the velocity times e^{-ζπ/√(1-ζ²)}."""
    p = thesis_pair()
    zeta, wn = p.zeta, p.natural_frequency
    wd = wn * math.sqrt(1 - zeta**2)
    drive = HarmonicDrive([0.0], [1.0])
    v0 = 0.01
    sol = solve_pair_exact(p, drive, (0.0, 0.05), (0.0, v0))
    q0, v0 = sol.y[0]  # the state the solver started from (RATTLE_PERTURB may have moved it)
    e_in, e_out = sol.events[0], sol.events[1]
    assert (e_in.side, e_in.entered, e_out.side, e_out.entered) == (1, True, 1, False)
    assert e_in.t == pytest.approx((p.half_backlash - q0) / v0, rel=1e-14)
    assert e_out.t - e_in.t == pytest.approx(math.pi / wd, rel=1e-12)
    assert -e_out.velocity / v0 == pytest.approx(math.exp(-zeta * math.pi / math.sqrt(1 - zeta**2)), rel=1e-12)
    assert sol.n_switches == 4  # then it flies across the 2b gap (~29 ms) and hits the coast flank once
    assert sol.events[2].t == pytest.approx(e_out.t + 2 * p.half_backlash / -e_out.velocity, rel=1e-12)


# --------------------------------------------------------------- thesis-like case
@pytest.fixture(scope="module")
def thesis_run():
    t = np.linspace(0.0, T_DRIVE, 4001)
    return solve_pair_exact(thesis_pair(), thesis_drive(), (0.0, T_DRIVE), (0.0, 0.0), t_eval=t)


def test_thesis_case_is_double_sided_rattle(thesis_run) -> None:
    sol = thesis_run
    sides = {e.side for e in sol.events}
    assert sides == {1, -1}  # drive and coast impacts (parameters.md §8 item 5)
    assert 20 < sol.n_switches < 200
    assert sol.events[0].side == 1 and sol.events[0].entered  # first, the driving gear catches up
    # |q| bounded by about the backlash plus a small contact deflection (thesis Figs 5.1-5.3)
    assert np.max(np.abs(sol.y[:, 0])) < 1.1 * 1.25e-4


def test_events_alternate_and_regions_are_consistent(thesis_run) -> None:
    sol, b = thesis_run, 1.25e-4
    times = np.array([e.t for e in sol.events])
    assert np.all(np.diff(times) > 0)
    for e_in, e_out in zip(sol.events[::2], sol.events[1::2], strict=False):
        assert e_in.entered and not e_out.entered and e_in.side == e_out.side
        assert e_in.side * e_in.velocity > 0 > e_out.side * e_out.velocity
    q, reg = sol.y[:, 0], sol.extras["region"]
    assert np.all(np.abs(q[reg == 0]) <= b * (1 + 1e-12))
    assert np.all(reg[reg != 0] * q[reg != 0] >= b * (1 - 1e-12))
    p = thesis_pair()
    f = np.where(reg == 0, 0.0, p.stiffness * (q - reg * b) + p.damping * sol.y[:, 1])
    np.testing.assert_allclose(sol.extras["force"], f, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(sol.extras["driving_acceleration"], thesis_drive()(sol.t), rtol=1e-14)


def test_default_output_is_the_switch_grid() -> None:
    sol = solve_pair_exact(thesis_pair(), thesis_drive(), (0.0, 0.05))
    ev_t = [e.t for e in sol.events]
    np.testing.assert_array_equal(sol.t, [0.0, *ev_t, 0.05])
    np.testing.assert_allclose(np.abs(sol.y[1:-1, 0]), 1.25e-4, rtol=1e-15)


def test_energy_balance_across_one_contact(thesis_run) -> None:
    """½m v_in² − ½m v_out² = ∫c q'² dt − ∫m u q' dt over one contact (tolerance 1e-9·KE_in)."""
    p = thesis_pair()
    m, c = p.effective_mass, p.damping
    ev = thesis_run.events
    for k in (0, 10):  # an early and a later impact
        e_in, e_out = ev[k], ev[k + 1]
        assert e_in.entered and not e_out.entered
        t = np.linspace(e_in.t, e_out.t, 4001)
        sol = solve_pair_exact(p, thesis_drive(), (0.0, T_DRIVE), (0.0, 0.0), t_eval=t)
        v, u = sol.y[:, 1], sol.extras["drive"]
        ke_in, ke_out = 0.5 * m * e_in.velocity**2, 0.5 * m * e_out.velocity**2
        dissipated = simpson(c * v**2, x=t)
        work = simpson(m * u * v, x=t)
        assert dissipated > 0 and ke_out < ke_in
        assert ke_in - ke_out == pytest.approx(dissipated - work, abs=1e-9 * ke_in)
        # the forcing term matters at this accuracy (it is not negligible)
        assert abs(work) > 1e-6 * ke_in


def test_mirror_symmetry_exact() -> None:
    # a symmetry of the solver's arithmetic, checked at round-off: both runs must start from exactly
    # mirrored states, so the optional initial-state perturbation (rattle.perturb) is off here
    with suspended():
        _mirror_symmetry_exact()


def _mirror_symmetry_exact() -> None:
    p = thesis_pair(drag_torque=0.02)
    drive = thesis_drive()
    t = np.linspace(0.0, T_DRIVE, 2001)
    y0 = (3e-5, 0.004)
    a = solve_pair_exact(p, drive, (0.0, T_DRIVE), y0, t_eval=t)
    m = solve_pair_exact(p.mirrored(), drive.scaled(-1.0), (0.0, T_DRIVE), (-y0[0], -y0[1]), t_eval=t)
    np.testing.assert_allclose(m.y, -a.y, rtol=0, atol=1e-12 * 1.25e-4)
    assert len(a.events) == len(m.events)
    for ea, em in zip(a.events, m.events, strict=True):
        assert em.side == -ea.side and em.entered == ea.entered
        assert em.t == pytest.approx(ea.t, abs=1e-15)
        assert em.velocity == pytest.approx(-ea.velocity, abs=1e-15)


def test_constant_piecewise_drive_equals_offset_harmonic_drive() -> None:
    p = thesis_pair()
    pl = PiecewiseLinearDrive([0.0, 0.01, 0.02, 0.05], [400.0, 400.0, 400.0, 400.0])
    hd = HarmonicDrive([0.0], [1.0], offset=400.0)
    t = np.linspace(0, 0.05, 501)
    a = solve_pair_exact(p, pl, (0.0, 0.05), t_eval=t)
    b = solve_pair_exact(p, hd, (0.0, 0.05), t_eval=t)
    assert a.n_switches == b.n_switches > 0
    np.testing.assert_allclose(a.y[:, 0], b.y[:, 0], rtol=0, atol=1e-12 * 1.25e-4)


def test_piecewise_linear_ramp_in_free_flight_is_a_cubic() -> None:
    p = pair_b(1.0)
    drive = PiecewiseLinearDrive([0.0, 0.1, 0.2], [0.0, 1000.0, 0.0])
    t = np.linspace(0, 0.2, 201)
    sol = solve_pair_exact(p, drive, (0.0, 0.2), t_eval=t)
    q0, v0 = sol.y[0]  # (0, 0) unless RATTLE_PERTURB moved it
    r1, s = p.base_radius_driving, 1e4  # slope [rad/s³]
    up = r1 * s * t**3 / 6
    down = r1 * (s * t**3 / 6 - 2 * s * np.clip(t - 0.1, 0, None) ** 3 / 6)
    expect = q0 + v0 * t + np.where(t <= 0.1, up, down)
    np.testing.assert_allclose(sol.y[:, 0], expect, rtol=1e-12, atol=1e-16)


# ------------------------------------------------- independent reference and fast path
def test_exact_agrees_with_an_independent_high_accuracy_integration() -> None:
    """Two drive periods from rest: DOP853 at rtol 1e-12 with event restarts agrees within 1e-6·b.

    Over two periods an initial error grows about 150-fold (see the sensitivity tests), so the
    integrator's ~1e-12 relative error stays far inside the bound; the switch sequences agree too.
    """
    b = 1.25e-4
    t = np.linspace(0.0, 2 * T_DRIVE, 2001)
    ex = solve_pair_exact(thesis_pair(), thesis_drive(), (0.0, 2 * T_DRIVE), t_eval=t)
    ref = solve_pair_ode(thesis_pair(), thesis_drive(), (0.0, 2 * T_DRIVE), method="DOP853", rtol=1e-12, t_eval=t)
    assert np.max(np.abs(ex.y[:, 0] - ref.y[:, 0])) <= 1e-6 * b
    assert [(e.side, e.entered) for e in ex.events] == [(e.side, e.entered) for e in ref.events]
    for ea, eb in zip(ex.events, ref.events, strict=True):
        assert ea.t == pytest.approx(eb.t, abs=1e-9)
        assert ea.velocity == pytest.approx(eb.velocity, rel=1e-5, abs=1e-9)


def _fast_cases():
    rng = np.random.default_rng(7)
    yield thesis_pair(), thesis_drive(), (0.0, 3 * T_DRIVE), (0.0, 0.0)
    yield thesis_pair(drag_torque=0.02), thesis_drive(), (0.0, T_DRIVE), (3e-5, 0.004)
    yield thesis_pair(), thesis_drive(4000.0), (0.0, T_DRIVE), (0.0, 0.0)
    yield thesis_pair(damping_ratio=0.0), thesis_drive(), (0.0, T_DRIVE), (0.0, 0.0)
    yield (
        thesis_pair(half_backlash=0.0, drag_torque=0.02),
        HarmonicDrive([1.35e5], [12515.0], [1.57]),
        (0, 0.006),
        (
            2e-6,
            -0.01,
        ),
    )
    for _ in range(12):  # random damping, drag, amplitude, frequency, offset and start
        pair = thesis_pair(damping_ratio=rng.uniform(0.0, 0.8), drag_torque=rng.uniform(-0.1, 0.1))
        w = rng.choice([38.8, rng.uniform(5.0, 500.0), rng.uniform(0.05, 2.0) * pair.natural_frequency])
        amp = 10 ** rng.uniform(1.0, 4.0) * max(1.0, (w / 1000.0) ** 2)
        drive = HarmonicDrive([amp], [w], [rng.uniform(0, 6.3)], offset=rng.uniform(-100.0, 100.0))
        y0 = (rng.uniform(-1.3e-4, 1.3e-4), rng.uniform(-0.03, 0.03))
        yield pair, drive, (0.0, 0.1), y0


def test_fast_path_agrees_with_the_general_march_switch_by_switch() -> None:
    """From every switch state of the fast path, the certified general march finds the same next switch.

    This local check is immune to the sensitive dependence of the rattle on round-off; it also
    compares the fast path with ``search="march"`` over the first switches.
    """
    checked = 0
    for pair, drive, span, y0 in _fast_cases():
        b = pair.half_backlash
        fast = solve_pair_exact(pair, drive, span, y0)
        march = solve_pair_exact(pair, drive, span, y0, search="march")
        assert all(span[0] <= e.t <= span[1] for e in fast.events)
        n = min(len(fast.events), len(march.events), 20)  # before round-off differences can grow
        assert [(e.side, e.entered) for e in fast.events[:n]] == [(e.side, e.entered) for e in march.events[:n]]
        for ea, eb in zip(fast.events[:n], march.events[:n], strict=True):
            assert ea.t == pytest.approx(eb.t, rel=1e-9, abs=1e-15)
        mod = build_exact_model(pair, drive)
        a_c = pair.base_radius_driving * drive.offset + pair.drag_acceleration
        for e, nxt in zip(fast.events, fast.events[1:], strict=False):
            if nxt.t == e.t:  # an exit and an entry at one instant (b = 0)
                continue
            left = span[1] - e.t
            if e.entered:  # contact on e.side from the boundary
                v0 = e.velocity if e.side * e.velocity >= 0 else 0.0
                tau, hit, _, _, _ = exact_mod._march_contact(mod, e.side, e.t, 0.0, v0, a_c, 0.0, left, True)
                side = e.side
                assert hit
            else:  # free flight from the boundary
                v0 = e.velocity if -e.side * e.velocity >= 0 else 0.0
                start = 0 if e.side == 1 else 1
                tau, hit, _, _ = exact_mod._march_free(mod, e.t, e.side * b, v0, a_c, 0.0, left, start)
                assert hit is not None
                side = 1 if hit == 0 else -1
            assert side == nxt.side
            assert e.t + tau == pytest.approx(nxt.t, rel=1e-9, abs=1e-15)
            checked += 1
    assert checked > 500


def test_fast_path_needs_the_general_march_rarely(monkeypatch) -> None:
    """On the thesis case almost every switch is certified by the fast path itself."""
    calls = {"free": 0, "contact": 0}
    march_free, march_contact = exact_mod._march_free, exact_mod._march_contact

    def count_free(*a):
        calls["free"] += 1
        return march_free(*a)

    def count_contact(*a):
        calls["contact"] += 1
        return march_contact(*a)

    monkeypatch.setattr(exact_mod, "_march_free", count_free)
    monkeypatch.setattr(exact_mod, "_march_contact", count_contact)
    sol = solve_pair_exact(thesis_pair(), thesis_drive(), (0.0, 5 * T_DRIVE))
    n_free = n_contact = sol.n_switches // 2
    assert calls["contact"] == 0  # measured: every contact exit certified
    assert calls["free"] <= 0.2 * n_free  # measured: ~11% of the flights (turning back near a flank)
    assert n_contact > 80


REFERENCE = Path(__file__).resolve().parent / "reference" / "exact_fast_path.npz"


def _reference_cases():
    yield from _fast_cases()
    yield thesis_pair(), thesis_drive(), (0.0, 40 * T_DRIVE), (0.0, 0.0)  # grows the output arrays


def _assert_same_switches(sol, events: np.ndarray, n_segments: int) -> None:
    got = np.array([(e.t, e.side, e.entered, e.velocity) for e in sol.events], dtype=float).reshape(-1, 4)
    assert got.shape == events.shape
    np.testing.assert_array_equal(got[:, 1:3], events[:, 1:3])  # sides and entries
    assert np.all(np.abs(got[:, 0] - events[:, 0]) <= 4 * np.spacing(np.abs(events[:, 0]) + 1e-300))
    np.testing.assert_allclose(got[:, 3], events[:, 3], rtol=1e-9, atol=1e-15)
    assert sol.stats["n_segments"] == n_segments


@pytest.mark.parametrize("accelerate", [True, False])
def test_fast_loop_reproduces_the_stored_values_of_the_previous_code(accelerate: bool) -> None:
    """The fast loop gives the switches of the code before the refactor, which book numbers rest on.

    ``tests/reference/exact_fast_path.npz`` was generated from commit ea88390 *before* the pure-Python
    ``_loop_fast`` was deleted and the kernel became the only fast loop: for every case of
    :func:`_fast_cases` and a 40-period thesis run (1254 switches), the events ``(t, side, entered,
    velocity)``, the segment count and the end state, with the perturbation off; there the numba kernel and
    ``_loop_fast`` agreed bit for bit, and the kernel (compiled, and as plain Python with
    ``accelerate=False`` or ``NUMBA_DISABLE_JIT=1``) still does on the machine that generated them.  The
    tolerance, 4 ulp of the switch time and 1e-9 of the velocity, is the one the kernel was held to
    against ``_loop_fast``; on a chaotic 40-period run any last-bit change exceeds it within a few periods.
    """
    ref = np.load(REFERENCE)
    with suspended():
        for i, (pair, drive, span, y0) in enumerate(_reference_cases()):
            if pair.half_backlash == 0.0:  # b = 0 is now the linear limit (no switches), tested separately
                continue
            sol = solve_pair_exact(pair, drive, span, y0, accelerate=accelerate)
            _assert_same_switches(sol, ref[f"c{i}_events"], int(ref[f"c{i}_n_segments"]))
            b = max(pair.half_backlash, 1e-6)
            scale = np.array([b, b * pair.natural_frequency])  # [m, m/s]
            assert np.all(np.abs(sol.y[-1] - ref[f"c{i}_y_end"]) <= 1e-9 * np.abs(ref[f"c{i}_y_end"]) + 1e-12 * scale)
    assert i == 17


def test_compiled_kernel_agrees_with_its_plain_python_function() -> None:
    """numba's compiled loop and the same function interpreted give the same switches, to round-off."""
    pytest.importorskip("numba")
    if not exact_mod._kernel().COMPILED:
        pytest.skip("numba JIT disabled here: both runs would be the plain Python function")
    for pair, drive, span, y0 in _reference_cases():
        fast = solve_pair_exact(pair, drive, span, y0, accelerate=True)
        ref = solve_pair_exact(pair, drive, span, y0, accelerate=False)
        assert [(e.side, e.entered) for e in fast.events] == [(e.side, e.entered) for e in ref.events]
        assert all(type(e.side) is int and type(e.entered) is bool for e in fast.events + ref.events)
        for ea, eb in zip(fast.events, ref.events, strict=True):
            assert abs(ea.t - eb.t) <= 4 * np.spacing(abs(eb.t) + 1e-300)
            assert ea.velocity == pytest.approx(eb.velocity, rel=1e-9, abs=1e-15)
        assert fast.stats["n_segments"] == ref.stats["n_segments"]
        np.testing.assert_array_equal(fast.t, ref.t)
        b = max(pair.half_backlash, 1e-6)
        assert np.max(np.abs(fast.y[:, 0] - ref.y[:, 0])) <= 1e-12 * b
        np.testing.assert_array_equal(fast.extras["region"], ref.extras["region"])
    for acc in (True, False):
        with pytest.raises(SolverError):
            solve_pair_exact(thesis_pair(), thesis_drive(), (0.0, T_DRIVE), max_switches=5, accelerate=acc)


def test_without_numba_the_kernel_runs_as_plain_python(monkeypatch) -> None:
    """The fallback: the kernel module imports without numba and its loop is a plain Python function."""
    import builtins
    import importlib

    real_import = builtins.__import__

    def no_numba(name, *args, **kwargs):
        if name == "numba" or name.startswith("numba."):
            raise ImportError("no numba here")
        return real_import(name, *args, **kwargs)

    import sys

    def fresh(name):
        spec = importlib.util.find_spec(name)
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        return mod

    monkeypatch.setattr(builtins, "__import__", no_numba)
    jit = fresh("rattle._jit")  # the optional compiler, imported where numba is missing
    monkeypatch.setitem(sys.modules, "rattle._jit", jit)
    kern = fresh("rattle.solvers._exact_kernel")
    monkeypatch.setattr(builtins, "__import__", real_import)
    assert not jit.is_compiled(kern.loop_fast)
    assert not kern.COMPILED and kern.PY_LOOP is kern.loop_fast
    monkeypatch.setattr(exact_mod, "_KERNEL", [kern])
    ref = np.load(REFERENCE)
    pair, drive, span, y0 = next(iter(_fast_cases()))
    with suspended():
        sol = solve_pair_exact(pair, drive, span, y0)
    _assert_same_switches(sol, ref["c0_events"], int(ref["c0_n_segments"]))


def test_events_are_genuine_contact_events() -> None:
    """The fast event construction gives the same frozen objects as the ContactEvent constructor."""
    from dataclasses import FrozenInstanceError

    from rattle.solution import ContactEvent

    sol = solve_pair_exact(thesis_pair(), thesis_drive(), (0.0, T_DRIVE))
    rebuilt = [ContactEvent(e.t, e.side, e.entered, e.velocity) for e in sol.events]
    assert list(sol.events) == rebuilt
    assert [hash(e) for e in sol.events] == [hash(e) for e in rebuilt]
    assert all(type(e) is ContactEvent and e.pair is None for e in sol.events)
    with pytest.raises(FrozenInstanceError):
        sol.events[0].t = 0.0  # type: ignore[misc]


# ------------------------------------------------------------------ sensitivity
def test_perturbation_growth_of_the_thesis_case() -> None:
    g = perturbation_growth(thesis_pair(), thesis_drive(), (0.0, 2 * T_DRIVE), delta=1e-12, n_samples=2001)
    at = lambda n: g.growth[np.searchsorted(g.t, n * T_DRIVE) - 1]  # noqa: E731
    assert np.all(np.diff(g.growth) >= 0)  # running maximum
    assert 1.0 <= at(0.5) < 10.0
    assert 3.0 < at(1.0) < 1e3  # measured ≈ 7 after one drive period
    assert at(2.0) > 5 * at(1.0)  # and ≈ 150 after two: sensitive dependence
    assert g.horizon(at(1.0) * 1.0001) >= T_DRIVE * 0.99


def test_large_drive_amplitude_is_contracting() -> None:
    """At 4000 rad/s² the rattle settles on a stable cycle: perturbations do not grow."""
    g = perturbation_growth(thesis_pair(), thesis_drive(4000.0), (0.0, 3 * T_DRIVE), n_samples=1501)
    assert g.growth[-1] < 10.0
    assert g.switches[0] == g.switches[1] == g.switches[2]


# -------------------------------------------------------------------- bad input
def test_exact_rejects_what_it_cannot_solve() -> None:
    with pytest.raises(ParameterError) as err:
        solve_pair_exact(thesis_pair(), lambda t: 0.0 * t, (0.0, 0.01))  # type: ignore[arg-type]
    assert err.value.name == "drive"
    tv = RattlePair(
        1e-3, 0.02, 0.04, stiffness=lambda t: 2e8, reference_stiffness=2e8, half_backlash=1e-4, damping_ratio=0.05
    )
    with pytest.raises(ParameterError) as err:
        solve_pair_exact(tv, thesis_drive(), (0.0, 0.01))
    assert err.value.name == "pair.stiffness"
    with pytest.raises(ParameterError) as err:
        solve_pair_exact(thesis_pair(damping_ratio=1.2), thesis_drive(), (0.0, 0.01))
    assert err.value.name == "pair.damping_ratio"
    undamped = thesis_pair(damping_ratio=0.0)
    with pytest.raises(ParameterError) as err:
        solve_pair_exact(undamped, HarmonicDrive([1.0], [undamped.natural_frequency]), (0.0, 0.01))
    assert err.value.name == "drive.frequencies"
    with pytest.raises(ParameterError) as err:
        solve_pair_exact(thesis_pair(), thesis_drive(), (0.0, 0.01), max_switches=0)
    assert err.value.name == "max_switches"
    with pytest.raises(ParameterError) as err:
        solve_pair_exact(thesis_pair(), thesis_drive(), (0.0, 0.01), search="newton")
    assert err.value.name == "search"
    with pytest.raises(ParameterError) as err:
        perturbation_growth(thesis_pair(), thesis_drive(), (0.0, 0.01), delta=-1.0)
    assert err.value.name == "delta"


@pytest.mark.parametrize("kw", [{}, {"accelerate": False}, {"search": "march"}])
def test_zero_backlash_at_rest_is_the_linear_limit_not_a_hang(kw: dict) -> None:
    """``b = 0`` at rest under a drive that vanishes at t0 used to loop for ever (the region flipped between
    the flanks on round-off).  The linear limit is solved instead: the same answer as a tiny backlash."""
    sol = solve_pair_exact(pair_b(0.0), thesis_drive(), (0.0, 0.05), (0.0, 0.0), **kw)
    tiny = solve_pair_exact(pair_b(1e-12), thesis_drive(), (0.0, 0.05), (0.0, 0.0), t_eval=sol.t, **kw)
    assert sol.n_switches == 0
    np.testing.assert_allclose(sol.y[:, 0], tiny.y[:, 0], rtol=0, atol=1e-3 * np.abs(sol.y[:, 0]).max())


def test_a_round_off_flip_flop_is_a_solver_error_not_a_hang(monkeypatch) -> None:
    """No progress (segments no longer than the start kick, 50 in a row) is a SolverError with the state."""
    p, d = pair_b(1e-30), thesis_drive()  # a gap below the round-off of q: the region flips on round-off
    with suspended(), pytest.raises(SolverError) as err:
        solve_pair_exact(p, d, (0.0, 0.05), (0.0, 0.0), search="march")
    assert "no progress" in str(err.value)


def test_too_many_switches_is_a_solver_error() -> None:
    with pytest.raises(SolverError) as err:
        solve_pair_exact(thesis_pair(), thesis_drive(), (0.0, T_DRIVE), max_switches=5)
    assert "t" in err.value.diagnostics


# ------------------------------------------------------------- benchmark smoke
def test_benchmark_smoke(tmp_path: Path) -> None:
    """The benchmark's function runs at a tiny size (the full run is benchmarks/bench_pair.py)."""
    path = Path(__file__).resolve().parents[1] / "benchmarks" / "bench_pair.py"
    spec = importlib.util.spec_from_file_location("bench_pair", path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules["bench_pair"] = mod
    spec.loader.exec_module(mod)
    res = mod.run_benchmark(n_periods=0.25, repeats=1, include_radau=False, rtols=(1e-6,))
    names = {r["name"] for r in res["runs"]}
    assert "exact" in names and any(n.startswith("LSODA") for n in names)
    exact = next(r for r in res["runs"] if r["name"] == "exact")
    assert exact["error_over_b"] == 0.0 and exact["time_s"] > 0
