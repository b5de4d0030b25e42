"""Parameter sweeps (rattle.analysis.sweep)."""

from concurrent.futures import ThreadPoolExecutor

import pytest

from rattle.analysis.explorer import build_explorer, explore
from rattle.analysis.sweep import sweep
from rattle.errors import ParameterError, SolverError


def test_grid_order_and_values():
    rows = sweep(lambda a, b, c: a + 10 * b + 100 * c, {"a": [1, 2], "b": [3, 4]}, lambda r: {"v": r}, {"c": 5})
    assert [r.point for r in rows] == [{"a": 1, "b": 3}, {"a": 1, "b": 4}, {"a": 2, "b": 3}, {"a": 2, "b": 4}]
    assert [r.values["v"] for r in rows] == [531, 541, 532, 542]
    assert all(r.status == "ok" and r.message == "" for r in rows)


def test_failed_point_becomes_a_row_and_bugs_stay_visible():
    def fn(x):
        if x < 0:
            raise SolverError("did not converge")
        if x == 99:
            raise ZeroDivisionError("bug")
        return x

    rows = sweep(fn, {"x": [1, -1, 2, 99, 3]}, lambda r: {"x": r})
    assert [r.status for r in rows] == ["ok", "failed", "ok", "failed", "ok"]
    assert "SolverError: did not converge" in rows[1].message and rows[1].values == {}
    # a bug (not a RattleError) of one point is a failed row marked "unexpected"; no finished row is lost
    assert rows[3].message == "unexpected ZeroDivisionError: bug" and rows[4].values == {"x": 3}


def test_time_limit_turns_a_hanging_point_into_a_failed_row():
    import time

    def fn(x):
        if x == 2:
            time.sleep(60)
        return x

    t0 = time.perf_counter()
    rows = sweep(fn, {"x": [1, 2, 3]}, lambda r: {"x": r}, time_limit=1.0)
    assert time.perf_counter() - t0 < 20
    assert [r.status for r in rows] == ["ok", "failed", "ok"] and "TimeoutError" in rows[1].message
    assert rows[2].values == {"x": 3}


@pytest.mark.parametrize(("grid", "fixed", "name"), [
    ({"x": 1.0}, None, "grid['x']"), ({"x": "1e-4"}, None, "grid['x']"), ({"x": []}, None, "grid['x']"),
    ({"x": [1, 2]}, {"x": 3}, "grid"), ({}, None, "grid"),
])
def test_grid_is_validated(grid, fixed, name):
    with pytest.raises(ParameterError) as info:
        sweep(lambda x: x, grid, lambda v: {"v": v}, fixed=fixed)
    assert info.value.name == name


def test_executor_gives_the_same_rows():
    grid = {"x": list(range(6))}
    seq = sweep(lambda x: x * x, grid, lambda r: {"y": r})
    with ThreadPoolExecutor(2) as ex:
        par = sweep(lambda x: x * x, grid, lambda r: {"y": r}, executor=ex)
    assert seq == par


def test_drag_sweep_physics():
    # drag holds the loose gear on its drive flank: a large drag removes coast-side impacts
    model = build_explorer()
    rows = sweep(explore, {"drag_torque": [0.0, 0.5]}, lambda r: {"coast": r.n_coast, "drive": r.n_drive},
                 {"model": model, "n_periods": 3, "samples_per_period": 512})
    assert rows[0].values["coast"] > 0 and rows[0].values["drive"] > 0
    assert rows[1].values["coast"] == 0


@pytest.mark.parametrize(("grid", "name"), [({}, "grid"), ({"x": []}, "grid['x']"), (3, "grid")])
def test_bad_grid(grid, name):
    with pytest.raises(ParameterError) as err:
        sweep(lambda x: x, grid, lambda r: {})
    assert err.value.name == name
