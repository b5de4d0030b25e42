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


def test_failed_point_becomes_a_row_and_bugs_propagate():
    def fn(x):
        if x < 0:
            raise SolverError("did not converge")
        if x == 99:
            raise ZeroDivisionError("bug")
        return x

    rows = sweep(fn, {"x": [1, -1, 2]}, lambda r: {"x": r})
    assert [r.status for r in rows] == ["ok", "failed", "ok"]
    assert "SolverError: did not converge" in rows[1].message and rows[1].values == {}
    with pytest.raises(ZeroDivisionError):
        sweep(fn, {"x": [99]}, lambda r: {"x": r})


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
