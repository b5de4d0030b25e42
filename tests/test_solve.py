"""The one entry point ``rattle.solvers.solve``: every method on one problem, against the same contract.

Problem: the thesis pair (speed 1, pair 2) from rest under ``θ1'' = 325 sin(38.8 t)`` rad/s² over one
drive period ``T = 2π/38.8`` s, 48 contact switches.  Over this horizon an initial error grows about
7-fold (checked below with :func:`rattle.analysis.sensitivity.perturbation_growth`), so each method's
error against the exact solution measures the method, not the chaos, and the switch sequences must
agree.  Errors are normalised by ``b`` (displacement) and ``b ω_n`` (velocity); the tolerances and work
budgets are about 3x (errors) and 1.3x (work) what was measured when they were set, so that a
regression in accuracy or cost fails loudly:

======  ===================  ===========  ==================  =============
method  measured error       tolerance    work (measured)     budget
======  ===================  ===========  ==================  =============
exact   3e-13 (vs march)     1e-11        49 segments         55 segments
LSODA   9.0e-4               3e-3         2619 nfev           3400 nfev
Radau   1.4e-6               5e-6         6530 nfev           8500 nfev
BDF     1.4e-3               5e-3         3509 nfev           4600 nfev
DOP853  5.7e-7               2e-6         4151 nfev           5400 nfev
RK45    1.4e-4               5e-4         2726 nfev           3500 nfev
fet     6.7e-7               2e-6         529 elements        690 elements
======  ===================  ===========  ==================  =============

(SciPy methods at the default ``rtol = 1e-8``, FET at its defaults, cG(4) on aligned elements, the
exact fast path against the exact solver's general certified march; 401 output times.)
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from rattle.analysis.sensitivity import perturbation_growth
from rattle.components.drives import HarmonicDrive
from rattle.errors import ParameterError, SolverError
from rattle.models.pair import RattleProblem, thesis_drive, thesis_pair
from rattle.perturb import suspended
from rattle.solution import ContactEvent, Solution
from rattle.solvers import METHODS, solve
from rattle.solvers.base import STATS_KEYS, contract_violations
from rattle.solvers.exact import solve_pair_exact
from rattle.solvers.fet.solve import solve_pair_fet
from rattle.solvers.ode import solve_pair_ode
from rattle.solvers.pair_methods import solve_pair

T_DRIVE = 2 * math.pi / 38.8
PAIR = thesis_pair()
B, WN = PAIR.half_backlash, PAIR.natural_frequency
PROBLEM = RattleProblem(PAIR, thesis_drive(), (0.0, T_DRIVE))
T_EVAL = np.linspace(0.0, T_DRIVE, 401)

#: method -> (options, error tolerance [-], switch-time tolerance [s], work key, work budget)
CASES = {
    "exact": ({}, 1e-11, 1e-13, "n_segments", 55),
    "LSODA": ({}, 3e-3, 1e-4, "nfev", 3400),
    "Radau": ({}, 5e-6, 2e-7, "nfev", 8500),
    "BDF": ({}, 5e-3, 2e-4, "nfev", 4600),
    "DOP853": ({}, 2e-6, 1e-7, "nfev", 5400),
    "RK45": ({}, 5e-4, 2e-5, "nfev", 3500),
    "fet": ({}, 2e-6, 1e-7, "n_elements", 690),
}


def test_every_registered_method_is_tested() -> None:
    assert set(CASES) == set(METHODS) == {"exact", "LSODA", "Radau", "BDF", "DOP853", "RK45", "fet"}


def test_the_horizon_is_insensitive() -> None:
    """An initial error of 1e-12 m grows less than 10-fold over the test horizon (measured ≈ 7)."""
    g = perturbation_growth(PAIR, thesis_drive(), PROBLEM.t_span, delta=1e-12, n_samples=801)
    assert 1.0 <= g.growth[-1] < 10.0


@pytest.fixture(scope="module")
def reference() -> Solution:
    """The exact solution (general certified march, an independent path of the exact solver)."""
    with suspended():
        return solve(PROBLEM, "exact", t_eval=T_EVAL, search="march")


@pytest.fixture(scope="module")
def runs() -> dict[str, Solution]:
    with suspended():
        return {m: solve(PROBLEM, m, t_eval=T_EVAL, **CASES[m][0]) for m in METHODS}


@pytest.mark.parametrize("method", list(CASES))
def test_contract_fields(method: str, runs) -> None:
    sol = runs[method]
    assert contract_violations(sol, PROBLEM.t_span, method, T_EVAL) == []
    assert all(k in sol.stats for k in STATS_KEYS)
    assert sol.stats["method"] == method and sol.stats["n_switches"] == sol.n_switches == len(sol.events)
    assert all(type(e) is ContactEvent and e.pair is None for e in sol.events)
    np.testing.assert_allclose(sol.extras["drive"], PROBLEM.excitation(sol.t), rtol=1e-12, atol=1e-12)
    on = sol.extras["region"] != 0
    assert np.all(np.abs(sol.y[~on, 0]) <= B * (1 + 1e-9)) and np.all(np.abs(sol.y[on, 0]) >= B * (1 - 1e-9))


def test_contract_check_flags_violations(runs) -> None:
    """The checker itself can fail: a solution with broken fields is reported item by item."""
    from dataclasses import replace

    good = runs["exact"]
    assert contract_violations(good, PROBLEM.t_span, "LSODA", T_EVAL) == ["5: method = 'exact', called 'LSODA'"]
    stats = {k: v for k, v in good.stats.items() if k != "wall_time"}
    assert contract_violations(replace(good, stats=stats), PROBLEM.t_span, "exact", T_EVAL)[0].startswith("5:")
    force = good.extras["force"].copy()
    force[good.extras["region"] == 0] = 1.0
    bad = replace(good, extras={**good.extras, "force": force})
    assert contract_violations(bad, PROBLEM.t_span, "exact", T_EVAL) == ["6: non-zero force in free flight"]
    late = replace(good, events=(*good.events[1:], good.events[0]))
    assert "4: events not in time order" in contract_violations(late, PROBLEM.t_span, "exact", T_EVAL)
    assert contract_violations(good, PROBLEM.t_span, "exact", T_EVAL[:-1])[0].startswith("2:")


@pytest.mark.parametrize("method", list(CASES))
def test_contract_on_the_default_grid(method: str) -> None:
    """Without ``t_eval`` the grid runs from t0 to t1, increasing, and holds every switch time."""
    with suspended():
        sol = solve(PROBLEM, method, **CASES[method][0])
    assert contract_violations(sol, PROBLEM.t_span, method) == []
    i = np.searchsorted(sol.t, [e.t for e in sol.events])
    np.testing.assert_array_equal(sol.t[i], [e.t for e in sol.events])
    np.testing.assert_allclose(np.abs(sol.y[i, 0]), B, rtol=1e-9)


@pytest.mark.parametrize("method", list(CASES))
def test_same_switches_as_exact(method: str, runs, reference) -> None:
    sol, tol_t = runs[method], CASES[method][2]
    assert sol.n_switches == reference.n_switches == 48
    assert [(e.side, e.entered) for e in sol.events] == [(e.side, e.entered) for e in reference.events]
    dt = max(abs(a.t - b.t) for a, b in zip(sol.events, reference.events, strict=True))
    assert dt <= tol_t, f"{method}: switch times off by {dt:.3g} s > {tol_t:g} s"


@pytest.mark.parametrize("method", list(CASES))
def test_error_against_exact(method: str, runs, reference) -> None:
    sol, tol = runs[method], CASES[method][1]
    err_q = np.max(np.abs(sol.y[:, 0] - reference.y[:, 0])) / B
    err_v = np.max(np.abs(sol.y[:, 1] - reference.y[:, 1])) / (B * WN)
    assert max(err_q, err_v) <= tol, f"{method}: error {max(err_q, err_v):.3g} > {tol:g}"


@pytest.mark.parametrize("method", list(CASES))
def test_work_budget(method: str, runs) -> None:
    sol, key, budget = runs[method], CASES[method][3], CASES[method][4]
    assert sol.stats[key] <= budget, f"{method}: {key} = {sol.stats[key]} > budget {budget}"


# ------------------------------------------------------------------------------- errors
@pytest.mark.parametrize("method", list(CASES))
@pytest.mark.parametrize(
    "t_eval",
    [[0.01, 0.0], [0.0, 2 * T_DRIVE], [-0.01, 0.0], [0.0, math.nan], [], [[0.0, 0.01]], "soon"],
    ids=["unsorted", "past-end", "before-start", "nan", "empty", "2-d", "text"],
)
def test_bad_t_eval_is_a_parameter_error(method: str, t_eval) -> None:
    with pytest.raises(ParameterError) as err:
        solve(PROBLEM, method, t_eval=t_eval)
    assert err.value.name == "t_eval"


@pytest.mark.parametrize("method", ["Euler", "lsoda", "exact ", "", None, 3, ("exact",)])
def test_bad_method_is_a_parameter_error(method) -> None:
    with pytest.raises(ParameterError) as err:
        solve(PROBLEM, method)
    assert err.value.name == "method"
    assert "fet" in err.value.allowed and "exact" in err.value.allowed


@pytest.mark.parametrize(("method", "option"), [("exact", "rtol"), ("LSODA", "order"), ("fet", "rtol"),
                                                ("RK45", "accelerate"), ("DOP853", "search")])
def test_unknown_option_is_a_parameter_error(method: str, option: str) -> None:
    with pytest.raises(ParameterError) as err:
        solve(PROBLEM, method, **{option: 1})
    assert err.value.name == option and method in err.value.allowed


def test_problem_must_be_a_rattle_problem() -> None:
    with pytest.raises(ParameterError) as err:
        solve((PAIR, thesis_drive(), (0.0, 0.01)), "exact")  # type: ignore[arg-type]
    assert err.value.name == "problem"


def _nan_after(t0: float):
    def drive(t):
        ta = np.asarray(t, dtype=float)
        out = np.where(ta > t0, np.nan, 300.0)
        return float(out) if out.ndim == 0 else out

    return drive


@pytest.mark.parametrize("method", list(CASES))
def test_numerical_failure_is_a_solver_error(method: str) -> None:
    """A drive that turns NaN (or, for the exact solver, too many switches): SolverError with the time."""
    if method == "exact":
        problem, options = PROBLEM, {"max_switches": 5}
    else:
        problem, options = RattleProblem(PAIR, _nan_after(0.01), (0.0, 0.05)), {}
    with pytest.raises(SolverError) as err:
        solve(problem, method, **options)
    assert "t" in err.value.diagnostics


def test_raw_numerical_errors_become_solver_errors(monkeypatch) -> None:
    """Whatever a method raises from numpy/SciPy arithmetic reaches the caller as a SolverError."""
    from rattle.solvers import pair_methods

    def broken(problem, *, t_eval=None):
        raise np.linalg.LinAlgError("Singular matrix")

    monkeypatch.setitem(pair_methods.METHODS, "exact", broken)
    with pytest.raises(SolverError) as err:
        solve(PROBLEM, "exact")
    assert err.value.diagnostics["method"] == "exact" and "Singular matrix" in err.value.diagnostics["exception"]
    assert isinstance(err.value.__cause__, np.linalg.LinAlgError)


# ------------------------------------------------------------------------ old wrappers
def _same(a: Solution, b: Solution) -> None:
    np.testing.assert_array_equal(a.t, b.t)
    np.testing.assert_array_equal(a.y, b.y)
    assert a.events == b.events and a.solver == b.solver
    assert {k: v for k, v in a.stats.items() if k != "wall_time"} == {k: v for k, v in b.stats.items()
                                                                       if k != "wall_time"}
    assert a.extras.keys() == b.extras.keys()
    for k in a.extras:
        np.testing.assert_array_equal(a.extras[k], b.extras[k])


def test_solve_equals_the_old_wrappers() -> None:
    p, d, span, y0 = PAIR, thesis_drive(), (0.0, 0.3 * T_DRIVE), (2e-5, -0.003)
    prob = RattleProblem(p, d, span, y0)
    te = np.linspace(*span, 101)
    with suspended():
        _same(solve(prob, "exact", t_eval=te), solve_pair_exact(p, d, span, y0, te))
        _same(solve(prob, "exact", search="march"), solve_pair_exact(p, d, span, y0, search="march"))
        _same(solve(prob, "exact"), solve_pair(p, d, span, y0, method="exact"))
        for m in ("LSODA", "Radau", "BDF", "DOP853", "RK45"):
            _same(solve(prob, m, t_eval=te, rtol=1e-9), solve_pair_ode(p, d, span, y0, m, 1e-9, None, te))
            _same(solve(prob, m, rtol=1e-9), solve_pair(p, d, span, y0, method=m, rtol=1e-9))
        _same(solve(prob, "fet", t_eval=te), solve_pair_fet(p, d, span, y0, t_eval=te))
        _same(solve(prob, "fet", order=3), solve_pair_fet(p, d, span, y0, order=3))


def test_t_eval_is_a_keyword_everywhere() -> None:
    te = np.linspace(0.0, 0.01, 11)
    with suspended():
        for sol in (
            solve_pair(PAIR, thesis_drive(), (0.0, 0.01), t_eval=te),
            solve_pair_exact(PAIR, thesis_drive(), (0.0, 0.01), t_eval=te),
            solve_pair_ode(PAIR, thesis_drive(), (0.0, 0.01), t_eval=te),
            solve_pair_fet(PAIR, thesis_drive(), (0.0, 0.01), t_eval=te),
            solve_pair_fet(PAIR, thesis_drive(), (0.0, 0.01), t_eval=te, mesh="fixed", order=2),
        ):
            np.testing.assert_array_equal(sol.t, te)


def test_fet_output_times_are_element_ends() -> None:
    """FET at ``t_eval`` ends elements there: the values keep the nodal accuracy of the default grid."""
    span = (0.0, 0.5 * T_DRIVE)
    prob = RattleProblem(PAIR, HarmonicDrive([325.0], [38.8]), span)
    te = np.linspace(*span, 57)
    with suspended():
        ex = solve(prob, "exact", t_eval=te)
        fe = solve(prob, "fet", t_eval=te)
    assert np.max(np.abs(fe.y[:, 0] - ex.y[:, 0])) < 1e-6 * B
    assert fe.stats["n_elements"] >= te.size - 1
