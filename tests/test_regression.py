"""Papermill regression: every notebook's key numbers and figures against the baselines in tests/baselines.

The book build of the session (``book_build`` fixture) executed each notebook of ``_toc.yml`` with
papermill at its CI setting.  Tolerances are stated per quantity and per figure in
``tests/baselines/tolerances.toml``; a quantity or figure with no stated tolerance fails.  Regenerate
the baselines with ``make baselines`` (prints every number that moved).
"""

from __future__ import annotations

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


def test_tolerance_lookup_requires_a_stated_tolerance(tmp_path):
    # a baseline quantity without a tolerance entry must be reported, never silently accepted
    import json

    from tools import regression

    nb = "fake_nb"
    (tmp_path / nb).mkdir()
    (tmp_path / nb / "numbers.json").write_text(json.dumps({"a": {"x": 1.0}}))
    base = tmp_path / "baselines"
    (base / nb).mkdir(parents=True)
    (base / nb / "numbers.json").write_text(json.dumps({"a": {"x": 1.0}}))
    old = regression.BASELINES
    regression.BASELINES = base
    try:
        assert any("no tolerance" in p for p in compare_numbers(nb, tmp_path, {}))
        assert compare_numbers(nb, tmp_path, {nb: {"numbers": {"a.*": {"rtol": 1e-9}}}}) == []
        (tmp_path / nb / "numbers.json").write_text(json.dumps({"a": {"x": 1.001}}))
        assert compare_numbers(nb, tmp_path, {nb: {"numbers": {"a.*": {"rtol": 1e-9}}}})
    finally:
        regression.BASELINES = old
