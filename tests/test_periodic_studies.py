"""Studies of the periodic-rattle chapter: orbit shares, closed-form grazing, folds vs bisected jumps, HB."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from rattle import ParameterError, SolverError
from rattle.analysis.periodic import frequency_response, kahraman_singh
from rattle.analysis.periodic import studies as st

ZETA, FM = 0.05, 0.1


@pytest.fixture(scope="module")
def frf_002():
    return frequency_response(kahraman_singh(amplitude=0.02), (0.7, 1.3), n_probe=3)


def _amp(fa: float, w: float) -> float:
    return fa / np.hypot(1.0 - w * w, 2.0 * ZETA * w)


@pytest.mark.parametrize(("fa", "n_roots"), [(0.02, 2), (0.1, 1), (0.005, 0)])
def test_grazing_closed_form_roots_make_the_no_impact_amplitude_equal_the_mean_force(fa, n_roots):
    roots = st.grazing_closed_form(ZETA, FM, fa)
    assert len(roots) == n_roots
    for w in roots:
        assert _amp(fa, w) == pytest.approx(FM, rel=1e-12)


def test_continuation_grazings_equal_the_closed_form(frf_002):
    rows = [r for r in st.special_point_rows(frf_002) if r["kind"] == "grazing"]
    closed = st.grazing_closed_form(ZETA, FM, 0.02)
    assert [r["value"] for r in rows] == pytest.approx(list(closed), abs=1e-9)
    for r in rows:
        assert sorted(r["impacts"]) == [(0, 0), (1, 0)]
        assert max(abs(m) for m in r["multipliers"]) < 1.0  # stable at the graze
    md = st.special_points_markdown({0.02: rows}, {0.02: closed})
    assert md.count(f"{closed[0]:.9f}") == 2 and len(md.splitlines()) == 4


def test_orbit_share_regimes_follow_the_closed_form_grazing():
    grid = [0.70, 0.76, 0.94, 1.00, 1.06, 1.20, 1.30]
    share = st.orbit_share(0.02, grid)
    assert share.n_found == len(grid) and not share.failures and not share.exceptions
    lo, hi = st.grazing_closed_form(ZETA, FM, 0.02)
    for w, reg in zip(grid, share.regimes, strict=True):
        if lo < w < hi:  # no no-impact orbit can exist here
            assert reg != "no_impact"
        elif w < 0.79 or w > hi:  # only the no-impact orbit exists (below the lower fold, above the graze)
            assert reg == "no_impact"
    assert np.nanmax(share.residuals) < 1e-9
    assert sum(share.regime_counts.values()) == len(grid)


def test_orbit_share_counts_solver_failures_and_raw_exceptions(monkeypatch):
    real = st.find_periodic_orbit

    def flaky(problem, *a, **k):
        if problem.frequency == 0.8:
            raise SolverError("no orbit", {})
        if problem.frequency == 0.9:
            raise np.linalg.LinAlgError("singular")
        return real(problem, *a, **k)

    monkeypatch.setattr(st, "find_periodic_orbit", flaky)
    share = st.orbit_share(0.02, [0.7, 0.8, 0.9])
    assert share.n_found == 1 and share.share == pytest.approx(1 / 3)
    assert list(share.failures) == [0.8] and share.exceptions == {0.9: "LinAlgError"}
    assert "| 1/3 | 33% |" in st.shares_markdown([share])


def test_fold_equals_the_bisected_jump_of_a_sweep(frf_002):
    p = kahraman_singh(amplitude=0.02)
    up, down, wall = st.marching_response(p, (0.78, 0.93), 0.01)
    assert wall > 0.0 and up.frequencies[0] == pytest.approx(0.78) and up.frequencies[-1] == pytest.approx(0.93)
    checks = st.fold_jump_checks(frf_002, [up, down], tol=1e-4)
    assert [c.direction for c in checks] == ["down", "up"]
    for c in checks:
        assert c.source == "sweep" and c.refined
        assert c.width <= 1e-4 and c.contains
        assert c.coarse[1] - c.coarse[0] == pytest.approx(0.01)
        assert max(abs(m) for m in c.multipliers) == pytest.approx(1.0, abs=1e-7)
    assert "| 0.02 | up | 0.909334 |" in st.jumps_markdown({0.02: checks})


def test_fold_without_a_sweep_jump_is_checked_by_a_local_sweep(frf_002):
    checks = st.fold_jump_checks(frf_002, [], tol=1e-4)
    assert len(checks) == 2
    assert all(c.source == "local sweep" and c.refined and c.contains and c.width <= 1e-4 for c in checks)


def test_hb_is_exact_without_impacts_and_algebraic_with_impacts():
    from rattle.analysis.periodic import find_periodic_orbit

    free = find_periodic_orbit(kahraman_singh(amplitude=0.02, frequency=0.7))
    hit = find_periodic_orbit(kahraman_singh(amplitude=0.02, frequency=1.0))
    assert free.regime == "no_impact" and hit.regime == "single_sided"
    e_free = st.hb_convergence(free, [1, 4, 16])
    assert max(e_free.values()) < 1e-12
    e_hit = st.hb_convergence(hit, [1, 2, 4, 8, 16, 32])
    errs = [e_hit[h] for h in (1, 2, 4, 8, 16, 32)]
    assert all(b < a for a, b in itertools.pairwise(errs))
    assert -4.0 < st.algebraic_slope(e_hit) < -1.5
    with pytest.raises(ParameterError):
        st.algebraic_slope(e_free)


def test_bad_input_raises_parameter_error():
    p = kahraman_singh()
    with pytest.raises(ParameterError):
        st.marching_response(p, (1.0, 0.5), 0.01)
    with pytest.raises(ParameterError):
        st.marching_response(p, (0.5, 1.0), 0.0)
    with pytest.raises(ParameterError):
        st.orbit_share(0.02, [])
    with pytest.raises(ParameterError):
        st.grazing_closed_form(ZETA, 0.0, 0.02)
