"""Event-restart SciPy integrators vs the exact piecewise solution and textbook closed forms.

Test horizon for the thesis-like case.  With ``θ1'' = 325 sin(38.8 t)`` rad/s²
(the rigid-driveline estimate :data:`rattle.models.pair.THESIS_DRIVE_AMPLITUDE`) the
rattle is sensitive to its initial state: an initial error of 1e-12 m grows by
a factor of about 7 over one drive period, 150 over two and 1e6 over five
(:func:`rattle.analysis.sensitivity.perturbation_growth`, checked in test_exact.py).
Over one period a solver error of order 1e-12 m therefore stays ~1e-11 m, well
inside the 1e-6·b = 1.25e-10 m agreement required here, while the exact
solution's own round-off (~1e-18 m) is not amplified beyond 1e-16 m.  Longer
horizons would test the chaos, not the solvers.
"""

from __future__ import annotations

import importlib.util
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from closed_forms import linear_response

from rattle.components.drives import HarmonicDrive, PiecewiseLinearDrive
from rattle.errors import ParameterError, SolverError
from rattle.models.pair import thesis_drive, thesis_pair
from rattle.perturb import suspended
from rattle.solvers.exact import solve_pair_exact
from rattle.solvers.ode import solve_pair_ode
from rattle.solvers.pair_methods import SOLVER_METHODS, solve_pair

ALL_SOLVERS = SOLVER_METHODS  # ("exact", "LSODA", "Radau", "BDF", "DOP853", "RK45")
B = 1.25e-4
T_DRIVE = 2 * math.pi / 38.8


# --------------------------------------------------------------- every solver
# budget on nfev (or on segments for the exact solver) for the first 25 ms from rest
NFEV_BUDGET = {"exact": 40, "LSODA": 4000, "Radau": 12000, "BDF": 8000, "DOP853": 5000, "RK45": 5000}


@pytest.fixture(scope="module")
def early_exact():
    t = np.linspace(0.0, 0.025, 501)
    return solve_pair_exact(thesis_pair(), thesis_drive(), (0.0, 0.025), t_eval=t)


@pytest.mark.parametrize("method", ALL_SOLVERS)
def test_every_solver_succeeds_within_budget(method: str, early_exact) -> None:
    t = early_exact.t
    sol = solve_pair(thesis_pair(), thesis_drive(), (0.0, 0.025), method=method, rtol=1e-8, t_eval=t)
    assert sol.solver == method
    np.testing.assert_array_equal(sol.t, t)
    assert np.all(np.isfinite(sol.y))
    assert sol.n_switches == early_exact.n_switches == 4  # two drive-side impacts in 25 ms
    used = sol.stats["n_segments"] if method == "exact" else sol.stats["nfev"]
    assert used <= NFEV_BUDGET[method], f"{method}: {used} > {NFEV_BUDGET[method]}"
    assert np.max(np.abs(sol.y[:, 0] - early_exact.y[:, 0])) < 1e-3 * B
    for ea, eb in zip(sol.events, early_exact.events, strict=True):
        assert (ea.side, ea.entered) == (eb.side, eb.entered)
        assert ea.t == pytest.approx(eb.t, abs=1e-6)


# ------------------------------------------------------------ thesis-like case
@pytest.fixture(scope="module")
def thesis_exact():
    t = np.linspace(0.0, T_DRIVE, 2001)
    return solve_pair_exact(thesis_pair(), thesis_drive(), (0.0, T_DRIVE), t_eval=t)


@pytest.mark.parametrize(("method", "rtol"), [("LSODA", 1e-12), ("Radau", 1e-10)])
def test_thesis_case_ode_agrees_with_exact(method: str, rtol: float, thesis_exact) -> None:
    """One drive period from rest: agreement within 1e-6·b and the same switch sequence."""
    ex = thesis_exact
    sol = solve_pair_ode(thesis_pair(), thesis_drive(), (0.0, T_DRIVE), method=method, rtol=rtol, t_eval=ex.t)
    assert sol.n_switches == ex.n_switches
    assert np.max(np.abs(sol.y[:, 0] - ex.y[:, 0])) <= 1e-6 * B
    for ea, eb in zip(sol.events, ex.events, strict=True):
        assert (ea.side, ea.entered) == (eb.side, eb.entered)
        assert ea.t == pytest.approx(eb.t, abs=1e-8)
        assert ea.velocity == pytest.approx(eb.velocity, rel=1e-5, abs=1e-9)


def bench_pair():
    """``benchmarks/bench_pair.py`` as a module (its ``solve_naive`` is the naive baseline)."""
    path = Path(__file__).resolve().parents[1] / "benchmarks" / "bench_pair.py"
    spec = importlib.util.spec_from_file_location("bench_pair", path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules["bench_pair"] = mod
    spec.loader.exec_module(mod)
    return mod


def test_naive_integration_is_worse_than_event_restart(thesis_exact) -> None:
    """At rtol 1e-6, integrating the non-smooth right-hand side straight through is far less accurate.

    The naive run is the benchmark's baseline (``benchmarks/bench_pair.py``, ``solve_naive``); the package
    no longer offers it (``locate_switches=False`` is rejected).
    """
    ex = thesis_exact
    kw = {"method": "LSODA", "rtol": 1e-6, "t_eval": ex.t}
    naive = bench_pair().solve_naive(thesis_pair(), thesis_drive(), (0.0, T_DRIVE), **kw)
    ev = solve_pair_ode(thesis_pair(), thesis_drive(), (0.0, T_DRIVE), **kw)
    err_naive = np.max(np.abs(naive.y[:, 0] - ex.y[:, 0]))
    err_ev = np.max(np.abs(ev.y[:, 0] - ex.y[:, 0]))
    assert err_ev < 0.1 * err_naive  # measured: 2.4e-3·b against 0.22·b
    assert ev.n_switches == ex.n_switches
    assert naive.solver == "LSODA-naive"


# ----------------------------------------------------------- textbook checks
@pytest.mark.parametrize("method", ["LSODA", "Radau", "DOP853"])
def test_zero_backlash_matches_textbook(method: str) -> None:
    p = thesis_pair(half_backlash=0.0, drag_torque=0.02)
    w, amp = 0.6 * p.natural_frequency, 1.35e5
    drive = HarmonicDrive([amp], [w], [math.pi / 2])
    t = np.linspace(0, 0.006, 1201)
    y0 = (2e-6, -0.01)
    sol = solve_pair_ode(p, drive, (0.0, 0.006), y0, method=method, rtol=1e-10, atol=(1e-17, 1e-13), t_eval=t)
    x, _ = linear_response(
        p.effective_mass,
        p.damping,
        p.stiffness,
        0.02 / p.base_radius_driven,
        p.effective_mass * p.base_radius_driving * amp,
        w,
        *y0,
        t,
    )
    assert np.max(np.abs(sol.y[:, 0] - x)) < 1e-7 * np.max(np.abs(x))


def test_persistent_contact_matches_textbook_ode() -> None:
    tau_d, amp = 50.0, 2.0e4
    p = thesis_pair(drag_torque=tau_d)
    delta = tau_d / (p.base_radius_driven * p.stiffness)
    y0 = (B + delta + 1e-7, 0.0)
    drive = HarmonicDrive([amp], [38.8], [math.pi / 2])
    t = np.linspace(0, 0.1, 501)
    sol = solve_pair_ode(p, drive, (0.0, 0.1), y0, method="LSODA", rtol=1e-10, t_eval=t)
    x, _ = linear_response(
        p.effective_mass,
        p.damping,
        p.stiffness,
        tau_d / p.base_radius_driven,
        p.effective_mass * p.base_radius_driving * amp,
        38.8,
        y0[0] - B,
        0.0,
        t,
    )
    assert sol.n_switches == 0
    assert np.max(np.abs(sol.y[:, 0] - B - x)) < 1e-6 * np.max(np.abs(x))


# ------------------------------------------------------------------ physics
@pytest.mark.parametrize("method", ["LSODA", "DOP853"])
def test_mirror_symmetry_ode(method: str) -> None:
    # both runs must start from exactly mirrored states: the optional perturbation (rattle.perturb) is off
    with suspended():
        _mirror_symmetry_ode(method)


def _mirror_symmetry_ode(method: str) -> None:
    p = thesis_pair(drag_torque=0.02)
    t = np.linspace(0.0, 0.5 * T_DRIVE, 801)
    kw = {"method": method, "rtol": 1e-10, "t_eval": t}
    a = solve_pair_ode(p, thesis_drive(), (0.0, 0.5 * T_DRIVE), (3e-5, 0.004), **kw)
    m = solve_pair_ode(p.mirrored(), thesis_drive().scaled(-1.0), (0.0, 0.5 * T_DRIVE), (-3e-5, -0.004), **kw)
    np.testing.assert_allclose(m.y[:, 0], -a.y[:, 0], rtol=0, atol=1e-9 * B)
    assert [(-e.side, e.entered) for e in a.events] == [(e.side, e.entered) for e in m.events]


def test_energy_balance_across_one_contact_ode(thesis_exact) -> None:
    """Same identity as in test_exact.py, on the LSODA solution (tolerance 1e-5·KE_in)."""
    from scipy.integrate import simpson

    p = thesis_pair()
    e_in, e_out = thesis_exact.events[2], thesis_exact.events[3]
    t = np.linspace(e_in.t, e_out.t, 2001)
    sol = solve_pair_ode(p, thesis_drive(), (0.0, e_out.t + 1e-4), method="LSODA", rtol=1e-11, t_eval=t)
    ev = [e for e in sol.events if e.t >= e_in.t - 1e-9][:2]
    m, c, v, u = p.effective_mass, p.damping, sol.y[:, 1], sol.extras["drive"]
    lhs = 0.5 * m * (ev[0].velocity ** 2 - ev[1].velocity ** 2)
    rhs = simpson(c * v**2, x=t) - simpson(m * u * v, x=t)
    assert lhs == pytest.approx(rhs, abs=1e-5 * 0.5 * m * ev[0].velocity ** 2)


# --------------------------------------------------------- event machinery
@pytest.mark.parametrize("method", ["RK45", "DOP853", "Radau"])
def test_excursion_inside_one_step_is_recovered(method: str) -> None:
    """A brief touch of the drive flank shorter than one free-flight step is not missed.

    A plain callable drive carries no frequency, so free-flight steps are
    uncapped and the first step (milliseconds) spans the whole 0.1 ms contact;
    SciPy sees no sign change, the extremum check does.
    """
    p = thesis_pair()
    a = 1.0  # m/s² pulling away from the drive flank
    drive = HarmonicDrive([0.0], [1.0], offset=-a / p.base_radius_driving)
    y0 = (B - 1e-9, 1e-4)
    ex = solve_pair_exact(p, drive, (0.0, 0.05), y0)
    sol = solve_pair_ode(p, lambda t: -a / p.base_radius_driving, (0.0, 0.05), y0, method=method, rtol=1e-9)
    assert [(e.side, e.entered) for e in sol.events] == [(e.side, e.entered) for e in ex.events]
    assert sol.n_switches == 4
    assert sol.stats["n_recovered"] >= 1
    assert sol.events[1].t == pytest.approx(ex.events[1].t, abs=1e-8)


def test_piecewise_linear_drive_restarts_at_knots() -> None:
    p = thesis_pair()
    knots = np.linspace(0.0, 0.06, 13)
    drive = PiecewiseLinearDrive(knots, 400.0 * np.sin(38.8 * knots * 4))
    t = np.linspace(0.0, 0.06, 601)
    ex = solve_pair_exact(p, drive, (0.0, 0.06), t_eval=t)
    sol = solve_pair_ode(p, drive, (0.0, 0.06), method="LSODA", rtol=1e-12, t_eval=t)
    assert sol.n_switches == ex.n_switches > 2
    assert sol.stats["n_segments"] >= ex.n_switches + len(knots) - 2
    assert np.max(np.abs(sol.y[:, 0] - ex.y[:, 0])) < 1e-6 * B


def test_time_varying_stiffness_runs_and_reduces_to_constant() -> None:
    from rattle.models.pair import RattlePair

    const = thesis_pair()
    tv = RattlePair(
        const.driven_inertia,
        const.base_radius_driving,
        const.base_radius_driven,
        stiffness=lambda t: 2.39e8 + 0.0 * np.asarray(t),
        reference_stiffness=2.39e8,
        half_backlash=B,
        damping_ratio=0.05,
    )
    t = np.linspace(0, 0.03, 301)
    a = solve_pair_ode(tv, thesis_drive(), (0.0, 0.03), method="Radau", rtol=1e-9, t_eval=t)
    b = solve_pair_ode(const, thesis_drive(), (0.0, 0.03), method="Radau", rtol=1e-9, t_eval=t)
    np.testing.assert_allclose(a.y[:, 0], b.y[:, 0], rtol=0, atol=1e-9 * B)


@pytest.mark.parametrize("method", ["RK45", "LSODA", "Radau"])
def test_non_finite_drive_raises_solver_error(method: str) -> None:
    def bad(t: float) -> float:
        return math.nan if t > 0.01 else 300.0

    with pytest.raises(SolverError) as err:
        solve_pair_ode(thesis_pair(), bad, (0.0, 0.05), method=method)
    assert "t" in err.value.diagnostics


@pytest.mark.parametrize(
    ("kw", "name"),
    [
        ({"method": "Euler"}, "method"),
        ({"rtol": 1e-16}, "rtol"),
        ({"atol": (1e-9, 1e-9, 1e-9)}, "atol"),
        ({"atol": 0.0}, "atol"),
        ({"max_step": -1.0}, "max_step"),
        ({"contact_step_fraction": 2.0}, "contact_step_fraction"),
        ({"contact_step_fraction": 0.0}, "contact_step_fraction"),
        ({"t_span": (0.1, 0.0)}, "t_span"),
        ({"locate_switches": False}, "locate_switches"),
        ({"max_switches": 0}, "max_switches"),
    ],
)
def test_bad_ode_arguments(kw: dict, name: str) -> None:
    args = {"t_span": (0.0, 0.01)}
    args.update(kw)
    with pytest.raises(ParameterError) as err:
        solve_pair_ode(thesis_pair(), thesis_drive(), **args)
    assert err.value.name == name


def test_default_output_holds_every_switch() -> None:
    sol = solve_pair_ode(thesis_pair(), thesis_drive(), (0.0, 0.03), method="LSODA", rtol=1e-9)
    assert np.all(np.diff(sol.t) > 0)
    for e in sol.events:
        i = int(np.searchsorted(sol.t, e.t))
        assert sol.t[i] == e.t
        assert abs(sol.y[i, 0]) == pytest.approx(B, rel=1e-15)
    assert sol.stats["n_steps"] > 0 and sol.stats["n_restarts"] == sol.n_switches


# ------------------------------------------------- robust event location (rattle.solvers.piecewise)
class _Oscillator:
    """A one-gap system for the integrator: ``q'' = -a`` free, ``-ω² (q - r b) - a`` in contact (no damping)."""

    def __init__(self, b: float, w: float, a: float):
        self.b, self.w2, self.a = np.array([b]), w * w, a

    def fun(self, reg):
        r, b, w2, a = reg[0], self.b[0], self.w2, self.a
        if r == 0:
            return lambda t, y: [y[1], -a]
        return lambda t, y: [y[1], -w2 * (y[0] - r * b) - a]

    def jac(self, reg):
        return None

    def gaps(self, y):
        return y[:1], y[1:2]


def test_locate_root_never_lets_a_bracket_error_escape() -> None:
    """SciPy's brentq raises ``ValueError: f(a) and f(b) must have different signs`` when the dense output
    misses the boundary by round-off; locate_root returns the end with the smaller |f| instead."""
    from scipy.optimize import brentq

    from rattle.solvers.piecewise import locate_root

    def missed(t: float) -> float:  # the crossing is at t = 0, but the interpolant says -1e-15 there
        return -1e-15 - t

    with pytest.raises(ValueError, match="different signs"):
        brentq(missed, 0.0, 1e-4)
    assert locate_root(missed, 0.0, 1e-4) == 0.0
    assert locate_root(lambda t: 1e-15 + (1e-4 - t), 0.0, 1e-4) == 1e-4  # just past at the step end
    assert locate_root(lambda t: 1e-4 - 2 * t, 0.0, 1e-4) == pytest.approx(5e-5, rel=1e-14)  # the plain root
    with pytest.raises(SolverError) as err:
        locate_root(lambda t: math.nan, 0.0, 1e-4, {"regime": (1,)})
    assert err.value.diagnostics["regime"] == (1,) and "t" in err.value.diagnostics


@pytest.mark.parametrize("method", ["RK45", "DOP853", "LSODA", "Radau"])
def test_dense_output_missing_the_flank_at_the_step_start(method: str, monkeypatch) -> None:
    """A start 1e-15·b inside the coast flank, moving out, with a dense output that misses the flank by
    2e-15·b at the step start (as the interpolant of metre-sized angles does): the bracket of the first
    crossing fails in Brent's method; the integrator places it at the step start and goes on, with the
    exact solver's switches, instead of raising ValueError."""
    from rattle.solvers import piecewise

    eps = 1e-15 * B
    base = piecewise.SCIPY_SOLVERS[method]
    calls = {"n": 0}

    class Missing(base):  # type: ignore[misc, valid-type]
        def dense_output(self):
            d = super().dense_output()
            calls["n"] += 1
            shift = np.array([2 * eps, 0.0])
            return lambda t: d(t) - (shift if np.ndim(t) == 0 else shift[:, None])

    failed = {"n": 0}
    brentq = piecewise.brentq

    def counting_brentq(f, a, b, **kw):
        try:
            return brentq(f, a, b, **kw)
        except ValueError:
            failed["n"] += 1
            raise

    monkeypatch.setitem(piecewise.SCIPY_SOLVERS, method, Missing)
    monkeypatch.setattr(piecewise, "brentq", counting_brentq)
    y0 = (-B + eps, -0.01)
    with suspended():
        try:
            sol = solve_pair_ode(thesis_pair(), thesis_drive(), (0.0, 0.02), y0, method=method, rtol=1e-10)
        except SolverError as exc:  # allowed by the contract, with diagnostics; a ValueError is not
            assert "t" in exc.diagnostics
            return
        ex = solve_pair_exact(thesis_pair(), thesis_drive(), (0.0, 0.02), y0)
    assert calls["n"] > 0 and failed["n"] >= 1  # the provocation is real
    assert (sol.events[0].side, sol.events[0].entered, sol.events[0].t) == (-1, True, 0.0)
    assert [(e.side, e.entered) for e in sol.events] == [(e.side, e.entered) for e in ex.events]
    for ea, eb in zip(sol.events, ex.events, strict=True):
        assert ea.t == pytest.approx(eb.t, abs=1e-8)


@pytest.mark.parametrize("method", ["RK45", "DOP853", "Radau"])
def test_lift_off_inside_the_first_step_after_a_restart(method: str) -> None:
    """Entering contact with a small velocity against a pull-out acceleration, the contact is shorter than
    the first step, and the restart state lies 1e-18 m outside the flank (round-off of a gap computed from
    metre-sized angles).  On the restart flank the event function is the slope ``(h - h_s)/(t - t_s)``, so
    the lift-off is found in the first step at the analytic time; the plain distance (no ``start``, the
    full model's former rule) misses it and keeps the gear in contact far too long."""
    from rattle.solvers.piecewise import integrate_piecewise

    b, w, a, v = 1e-4, 2e4, 50.0, 1e-4
    t_exit = 2 * math.atan(v * w / a) / w  # x = (v/w) sin wt - (a/w²)(1 - cos wt) = 0
    kw = {"method": method, "rtol": 1e-9, "atol": [1e-12, 1e-8]}
    y0 = [b - 1e-18, v]
    res = integrate_piecewise(_Oscillator(b, w, a), (0.0, 0.002), y0, (1,), start=(0, 1), **kw)
    e = res.events[0]
    assert (e.side, e.entered) == (1, False)
    assert e.t == pytest.approx(t_exit, rel=1e-3)
    assert res.t[(res.t > 0.0) & (res.t < e.t)].size == 0  # it happened inside the first step
    plain = integrate_piecewise(_Oscillator(b, w, a), (0.0, 0.002), y0, (1,), start=None, **kw)
    assert plain.events[0].t > 2 * t_exit  # the control: without the restart rule it is missed


class _MetreGears:
    """Two gears with absolute angles ``(θ1, θ2, θ1', θ2')``; gap ``q = r1 θ1 - r2 θ2`` (metres minus metres).

    The driving gear turns at ~200 rad/s with the thesis drive on top; the loose gear is the thesis pair's.
    The relative motion is exactly the rattle SDOF, so the exact solver is the reference.
    """

    def __init__(self):
        p = thesis_pair()
        self.p, self.b = p, np.array([p.half_backlash])
        self.r1, self.r2, self.i2 = p.base_radius_driving, p.base_radius_driven, p.driven_inertia
        self.drive = thesis_drive().scalar()

    def fun(self, reg):
        r, p = reg[0], self.p
        k, c, b, r1, r2, i2, drv = p.stiffness, p.damping, p.half_backlash, self.r1, self.r2, self.i2, self.drive

        def f(t, y):
            q, dq = r1 * y[0] - r2 * y[1], r1 * y[2] - r2 * y[3]
            force = 0.0 if r == 0 else k * (q - r * b) + c * dq
            return [y[2], y[3], drv(t), force * r2 / i2]

        return f

    def jac(self, reg):
        return None

    def gaps(self, y):
        y = np.asarray(y)
        return np.array([self.r1 * y[0] - self.r2 * y[1]]), np.array([self.r1 * y[2] - self.r2 * y[3]])


@pytest.mark.parametrize(("method", "dt_max"), [("RK45", 5e-7), ("DOP853", 1e-8), ("LSODA", 2e-6)])
def test_gap_of_metre_sized_angles_restarts_cleanly(method: str, dt_max: float) -> None:
    """A gap that is a difference of metre-sized ``r θ`` (round-off ~1e-16 m at every restart) over one drive
    period: the integrator, without snapping, reproduces the exact solver's switches (no missed lift-off,
    no spurious zero-length segment, no bracket error).  ``dt_max`` [s] is the switch-time agreement, about
    5x the measured accuracy of each method at rtol 1e-13 on the absolute angles (9e-8, 1.4e-9, 4.4e-7 s)."""
    from rattle.solvers.piecewise import integrate_piecewise

    sysm = _MetreGears()
    theta0, omega = 100.0, 200.0  # r1 θ1 ≈ 2 m
    y0 = [theta0, sysm.r1 * theta0 / sysm.r2, omega, sysm.r1 * omega / sysm.r2]
    q0, v0 = (float(x[0]) for x in sysm.gaps(y0))
    assert abs(q0) < 1e-14 and abs(v0) < 1e-12  # co-moving, centred (up to round-off)
    atol = [1e-14 / sysm.r1, 1e-14 / sysm.r1, 1e-10 / sysm.r1, 1e-10 / sysm.r1]
    cap = 2 * math.pi / thesis_pair().natural_frequency / 8
    res = integrate_piecewise(sysm, (0.0, T_DRIVE), y0, (0,), method=method, rtol=1e-13, atol=atol, max_step=cap)
    with suspended():
        ex = solve_pair_exact(thesis_pair(), thesis_drive(), (0.0, T_DRIVE), (q0, v0))
    assert [(e.side, e.entered) for e in res.events] == [(e.side, e.entered) for e in ex.events]
    for ea, eb in zip(res.events, ex.events, strict=True):
        assert ea.t == pytest.approx(eb.t, abs=dt_max)
    assert res.stats["n_segments"] == ex.n_switches + 1
