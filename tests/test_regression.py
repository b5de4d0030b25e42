"""Papermill regression: every notebook's key numbers and figures against the baselines in tests/baselines.

The book build of the session (``book_build`` fixture) executed each notebook of ``_toc.yml`` with
papermill at its CI setting and with ``RATTLE_PERTURB=1e-12`` (seed 1000, not one of the baselines'
seeds): the regression passes on a draw of the round-off another CPU would bring, not only on this
machine's own bits (the baselines are this machine's plain run).  Tolerances are stated per quantity
and per figure in ``tests/baselines/tolerances.toml``; a quantity or figure with no stated tolerance
fails.  Regenerate the baselines with ``make baselines`` (prints every number that moved).
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tools.book import toc_notebooks
from tools.regression import compare_figures, compare_numbers, load_tolerances

NOTEBOOKS = [Path(n).name for n in toc_notebooks()]


@pytest.mark.book
@pytest.mark.parametrize("notebook", NOTEBOOKS)
def test_numbers_match_baseline(book_results, notebook):
    problems = compare_numbers(notebook, book_results, load_tolerances())
    assert problems == [], "\n".join(problems)


@pytest.mark.book
@pytest.mark.parametrize("notebook", NOTEBOOKS)
def test_figures_match_baseline(book_results, notebook):
    problems = compare_figures(notebook, book_results, load_tolerances())
    assert problems == [], "\n".join(problems)


def _moved_by_perturbation(notebook: str) -> bool:
    """True when the baselines' perturbed runs moved some quantity of ``notebook`` (its ``spread.json``)."""
    from tools.regression import BASELINES, SPREAD_FILE, moved

    spread = json.loads((BASELINES / notebook / SPREAD_FILE).read_text())["numbers"]
    return any(moved(s) for s in spread.values())


@pytest.mark.book
def test_the_session_build_is_perturbed(book_build, book_results):
    """The requested perturbation reached the simulations of every notebook it can move.

    Each notebook records its run's ``RATTLE_PERTURB`` size, seed and the number of initial states
    perturbed (``perturbation.json``).  Every notebook whose quantities the baselines' perturbed runs moved
    must have perturbed at least one state: otherwise the regression above would test this machine's
    round-off only.
    """
    kernel_env = json.loads((book_build / "build.json").read_text())["kernel_env"]
    size, seed = float(kernel_env.get("RATTLE_PERTURB", "0")), int(kernel_env.get("RATTLE_PERTURB_SEED", "0"))
    if size == 0.0:
        pytest.skip("the session's build is plain on request (RATTLE_PERTURB=0)")
    sensitive = [nb for nb in NOTEBOOKS if _moved_by_perturbation(nb)]
    assert len(sensitive) >= 4, sensitive
    for nb in NOTEBOOKS:
        record = json.loads((book_results / nb / "perturbation.json").read_text())
        assert (record["size"], record["seed"]) == (size, seed), (nb, record)
        if nb in sensitive:
            assert record["states"] > 0, f"{nb}: no initial state perturbed ({record})"


def _write(directory, nb, quantities, spread=None):
    (directory / nb).mkdir(parents=True, exist_ok=True)
    (directory / nb / "numbers.json").write_text(json.dumps(quantities))
    if spread is not None:
        (directory / nb / "spread.json").write_text(json.dumps({"numbers": spread, "figures": {}}))


def test_every_quantity_needs_a_stated_class(tmp_path):
    _write(tmp_path / "base", "nb", {"a": {"x": 1.0}})
    _write(tmp_path / "got", "nb", {"a": {"x": 1.0}})
    problems = compare_numbers("nb", tmp_path / "got", {}, baselines=tmp_path / "base")
    assert any("no tolerance class" in p for p in problems)
    # a tolerance without a class is not enough either
    tol = {"nb": {"numbers": {"a.*": {"rtol": 1e-9}}}}
    assert compare_numbers("nb", tmp_path / "got", tol, baselines=tmp_path / "base")


def test_deterministic_and_categorical_classes(tmp_path):
    _write(tmp_path / "base", "nb", {"x": 1.0, "mode": "double-sided"})
    tol = {"nb": {"numbers": {"x": {"class": "deterministic", "rtol": 1e-9}, "mode": {"class": "categorical"}}}}
    _write(tmp_path / "got", "nb", {"x": 1.0 + 1e-10, "mode": "double-sided"})
    assert compare_numbers("nb", tmp_path / "got", tol, baselines=tmp_path / "base") == []
    _write(tmp_path / "got", "nb", {"x": 1.0 + 1e-8, "mode": "irregular"})
    problems = compare_numbers("nb", tmp_path / "got", tol, baselines=tmp_path / "base")
    assert len(problems) == 2
    assert any("deterministic" in p for p in problems) and any("categorical" in p for p in problems)


def test_statistical_tolerance_is_k_times_the_measured_spread(tmp_path):
    from tools.regression import prediction_factor

    k = prediction_factor()
    assert 8.0 < k < 8.7  # 8 runs, false alarm 1e-4: t(7 dof) quantile 7.88 times sqrt(1 + 1/8)
    _write(tmp_path / "base", "nb", {"e1": 10.0}, spread={"e1": {"n": 8, "mean": 10.2, "std": 0.1,
                                                                 "min": 10.0, "max": 10.4}})
    tol = {"nb": {"numbers": {"e1": {"class": "statistical", "rtol": 1e-9}}}}
    _write(tmp_path / "got", "nb", {"e1": 10.2 + 0.99 * k * 0.1})
    assert compare_numbers("nb", tmp_path / "got", tol, baselines=tmp_path / "base") == []
    _write(tmp_path / "got", "nb", {"e1": 10.2 + 1.01 * k * 0.1})
    assert compare_numbers("nb", tmp_path / "got", tol, baselines=tmp_path / "base")
    # no measured spread: a statistical quantity cannot pass
    (tmp_path / "base" / "nb" / "spread.json").unlink()
    assert any("no measured spread" in p for p in compare_numbers("nb", tmp_path / "got", tol,
                                                                   baselines=tmp_path / "base"))


def test_measured_spread_contradicting_a_class_is_reported():
    from tools.regression import check_classes, measure_spread

    runs = [{"x": 1.0, "mode": "a", "e": 5.0}, {"x": 1.0 + 1e-6, "mode": "b", "e": 5.1}]
    spread = measure_spread(runs)
    assert spread["mode"]["values"] == ["a", "b"] and abs(spread["e"]["std"] - 0.0707) < 1e-3
    tol = {"nb": {"numbers": {"x": {"class": "deterministic", "rtol": 1e-9}, "mode": {"class": "categorical"},
                              "e": {"class": "statistical"}}}}
    problems = check_classes("nb", spread, {}, tol)
    assert len(problems) == 2
    assert any("deterministic x moved" in p for p in problems) and any("categorical mode" in p for p in problems)
    fig_tol = {"nb": {"numbers": {}, "figures": {"f": {"class": "pixel", "rms": 2.0}}}}
    assert check_classes("nb", {}, {"f": 1.5}, fig_tol) and not check_classes("nb", {}, {"f": 0.1}, fig_tol)


def test_moved_tells_a_quantity_the_perturbed_runs_changed():
    from tools.regression import measure_spread, moved

    runs = [{"x": 1.0, "v": [1.0, 2.0], "w": [1.0, 2.0], "mode": "a", "m": "a", "s": [1.0]},
            {"x": 1.0, "v": [1.0, 2.0], "w": [1.0, 2.5], "mode": "a", "m": "b", "s": [1.0, 2.0]}]
    spread = measure_spread(runs)
    assert {k: moved(v) for k, v in spread.items()} == {"x": False, "v": False, "w": True, "mode": False,
                                                         "m": True, "s": True}
