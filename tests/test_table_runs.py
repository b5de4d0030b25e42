"""Table 2.1 variants run side by side (rattle.thesis.table_runs)."""

from __future__ import annotations

import pickle

import pytest

from rattle.errors import ParameterError, SolverError
from rattle.thesis.table_runs import local_pool, tables_2_1
from rattle.transmission.load import load_transmission


@pytest.fixture(scope="module")
def runs():
    tr = load_transmission()
    return {"a": dict(transmission=tr, speeds=(4,), settle_periods=0, n_periods=2)}


def test_a_process_pool_gives_the_sequential_tables(runs):
    """Bit for bit (the chapter's CI run checks the ``reuse`` route against the sequential baselines)."""
    seq = tables_2_1(runs)
    with local_pool(2) as pool:
        par = tables_2_1(runs, pool)
    for name in runs:
        (r_seq,), (r_par,) = seq[name].rows, par[name].rows
        assert r_seq.speed == r_par.speed == 4
        for model in ("decoupled", "full"):
            assert r_par.value(model) == r_seq.value(model)  # the same deterministic code: bit for bit
        assert r_par.impacts == r_seq.impacts


def test_bad_requests_name_the_parameter(runs):
    with pytest.raises(ParameterError) as info:
        tables_2_1({})
    assert info.value.name == "requests"
    with pytest.raises(ParameterError) as info:
        tables_2_1({"a": runs["a"], "b": {**runs["a"], "reuse": "c"}})
    assert info.value.name == "requests['b']['reuse']"
    with pytest.raises(ParameterError) as info:
        tables_2_1({"a": {**runs["a"], "reuse": "b"}, "b": {**runs["a"], "reuse": "a"}})
    assert info.value.name == "requests['a']['reuse']"
    with pytest.raises(ParameterError) as info:
        local_pool(0)
    assert info.value.name == "workers"


def test_errors_survive_a_worker_process():
    """Raised in a worker, re-raised in the caller with their fields (they are pickled on the way)."""
    err = pickle.loads(pickle.dumps(ParameterError("speeds", 9, "one of 1-5")))
    assert (err.name, err.value, err.allowed) == ("speeds", 9, "one of 1-5") and isinstance(err, ValueError)
    solver = pickle.loads(pickle.dumps(SolverError("no bracket", {"t": 0.25})))
    assert str(solver) == "no bracket" and solver.diagnostics == {"t": 0.25}
    with local_pool(1) as pool, pytest.raises(ParameterError) as info:
        tables_2_1({"a": {"transmission": load_transmission(), "speeds": (9,)}}, pool)
    assert info.value.name == "speed"
