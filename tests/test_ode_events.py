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

import math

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


def test_naive_integration_is_worse_than_event_restart(thesis_exact) -> None:
    """At rtol 1e-6, integrating the non-smooth right-hand side straight through is far less accurate."""
    ex = thesis_exact
    kw = {"method": "LSODA", "rtol": 1e-6, "t_eval": ex.t}
    naive = solve_pair_ode(thesis_pair(), thesis_drive(), (0.0, T_DRIVE), locate_switches=False, **kw)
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
