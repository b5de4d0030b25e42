"""The optional initial-state perturbation (``RATTLE_PERTURB``, :mod:`rattle.perturb`) at an entry point."""

from __future__ import annotations

import numpy as np

from rattle import perturb
from rattle.models.pair import thesis_drive, thesis_pair
from rattle.solvers.exact import solve_pair_exact

Y0 = (2e-5, 0.01)  # m, m/s: a state inside the backlash


def _start(monkeypatch, size: str | None, seed: str = "3") -> tuple[np.ndarray, dict]:
    """The state ``solve_pair_exact`` started from, and :func:`rattle.perturb.record` before the call."""
    if size is None:
        monkeypatch.delenv(perturb.ENV_SIZE, raising=False)
    else:
        monkeypatch.setenv(perturb.ENV_SIZE, size)
    monkeypatch.setenv(perturb.ENV_SEED, seed)
    before = perturb.record()
    sol = solve_pair_exact(thesis_pair(), thesis_drive(), (0.0, 1e-3), Y0)
    return sol.y[0], before


def test_a_perturbed_entry_point_moves_its_state_by_the_stated_size_and_counts_it(monkeypatch) -> None:
    y, before = _start(monkeypatch, "1e-12")
    # each component moves by at most 1e-12 times the larger of its size and its scale (the half
    # backlash for the relative displacement)
    scale = np.array([max(abs(Y0[0]), thesis_pair().half_backlash), abs(Y0[1])])
    moved = np.abs(y - np.array(Y0))
    assert np.all(moved > 0.0) and np.all(moved <= 1e-12 * scale)
    after = perturb.record()
    assert (after["size"], after["seed"]) == (1e-12, 3)
    assert after["states"] == before["states"] + 1
    # another seed, another pattern; the same seed, the same one
    assert not np.array_equal(_start(monkeypatch, "1e-12", seed="4")[0], y)
    np.testing.assert_array_equal(_start(monkeypatch, "1e-12")[0], y)


def test_off_by_default_and_at_zero_nothing_moves_and_nothing_is_counted(monkeypatch) -> None:
    for size in (None, "", "0"):
        y, before = _start(monkeypatch, size)
        np.testing.assert_array_equal(y, Y0)
        assert perturb.record()["states"] == before["states"]
        assert perturb.record()["size"] == 0.0
