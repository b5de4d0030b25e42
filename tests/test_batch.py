"""The batch kernel against the per-case path: solve_exact_batch vs solve_exact, explore_batch vs explore.

Tolerances.
* Switches.  The batch runs the exact solver's switch loop and its general march (ported to the compiled
  kernel with the same arithmetic) on the same parameter rows, so switch times, states and dense output
  must equal ``solve_exact``'s bit for bit, and impact counts and modes must equal ``explore``'s.
* Integrals.  The batch integrates the contact acceleration over each closed-form segment in closed form;
  a 24-point Gauss-Legendre rule on pieces of at most 20 µs between the switches, on ``solve_exact``'s
  dense output (an independent evaluation of the same closed forms), converges to round-off for these
  smooth pieces, so both must agree to a relative ``1e-10`` (measured ~1e-13; a wrong term of the
  exponential integrals is off by O(1)).
* E1 against ``explore``.  ``explore`` averages samples on a uniform grid, so its E1 carries a sampling
  error that falls as ``1/samples_per_period`` (an impact is a spike of ~0.15 ms; the integrand jumps at
  each contact entry).  Measured on 40 cases of the random sample: max relative difference 0.80 at 1024
  samples per period, 8.5e-3 at 8192, 9.3e-4 at 65536.  The test takes 12 impacting cases at 65536 and
  requires a max relative difference below 5e-3 and a median below 1e-4 (a ~5x margin on the measured
  values; a wrong segment or window shifts E1 by far more).
* Peak force.  The batch's peak of the closed form is at least the largest sample of ``explore`` (less
  its own search error, ~3e-5 relative, bound 1e-4 here).
"""

from __future__ import annotations

import itertools
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rattle import load_transmission
from rattle.analysis.explorer import SLIDERS, build_explorer, explore, random_settings
from rattle.analysis.maps import explore_batch
from rattle.components.drives import HarmonicDrive
from rattle.errors import ParameterError, RattleError, SolverError
from rattle.models.pair import RattlePair, RattleProblem, thesis_drive, thesis_pair
from rattle.perturb import suspended
from rattle.solvers.batch import BatchStats, _fast_row, harmonic_rows, solve_exact_batch, window_statistics_batch
from rattle.solvers.exact import solve_exact

REPO = Path(__file__).resolve().parents[1]
GEARBOX_B = REPO / "tests" / "data" / "gearbox_b.toml"
E1_RTOL = 1e-12


def _problems(n: int, seed: int) -> list[RattleProblem]:
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        pair = RattlePair(1.05e-3, 20.65e-3, 43.72e-3, stiffness=rng.uniform(5e7, 4e8),
                          half_backlash=rng.uniform(2e-5, 2.5e-4), damping_ratio=rng.uniform(0.0, 0.3),
                          drag_torque=rng.uniform(0.0, 0.1))
        drive = HarmonicDrive([rng.uniform(0.0, 800.0)], [rng.uniform(20.0, 300.0)], [rng.uniform(-3.0, 3.0)])
        out.append(RattleProblem(pair, drive, (0.0, rng.uniform(0.05, 0.4)),
                                 (rng.uniform(-1e-5, 1e-5), rng.uniform(-1e-3, 1e-3))))
    return out


def _same(a, b) -> bool:
    return (np.array_equal(a.t, b.t) and np.array_equal(a.y, b.y) and a.events == b.events
            and all(np.array_equal(a.extras[k], b.extras[k]) for k in ("force", "drive", "region")))


def test_solve_exact_batch_equals_solve_exact_case_by_case():
    probs = _problems(40, seed=11)
    # out of the fast loop's scope: two harmonics, and a start on the boundary -> solve_exact itself
    probs.append(RattleProblem(thesis_pair(), HarmonicDrive([300.0, 80.0], [38.8, 77.6]), (0.0, 0.2)))
    probs.append(RattleProblem(thesis_pair(), thesis_drive(), (0.0, 0.2), (thesis_pair().half_backlash, 0.01)))
    # a large drag holds the gear in long contacts without a fast certificate: the general march, in the kernel
    rng = np.random.default_rng(1)
    for _ in range(8):
        pair = RattlePair(1.05e-3, 20.65e-3, 43.72e-3, stiffness=rng.uniform(5e7, 4e8),
                          half_backlash=rng.uniform(2e-5, 2.5e-4), damping_ratio=rng.uniform(0.0, 0.3),
                          drag_torque=rng.uniform(0.5, 2.0))
        probs.append(RattleProblem(pair, HarmonicDrive([rng.uniform(0.0, 300.0)], [rng.uniform(20.0, 300.0)]),
                                   (0.0, 0.06)))
    t_evals = [None] * 20 + [np.linspace(0.0, p.t_span[1], 777) for p in probs[20:]]
    with suspended():  # the start on the boundary is one only unperturbed (RATTLE_PERTURB would move it off)
        sols, stats = solve_exact_batch(probs, t_evals, with_stats=True)
        refs = [solve_exact(p, t_eval=te) for p, te in zip(probs, t_evals, strict=True)]
    assert isinstance(stats, BatchStats) and stats.n_cases == len(probs) and stats.n_failed == 0
    assert stats.n_kernel >= 20 and stats.n_fallback >= 2  # both paths exercised
    assert stats.n_marched >= 6  # the compiled general march too
    for s, ref in zip(sols, refs, strict=True):
        assert _same(s, ref)


def test_a_failing_case_is_returned_as_its_error_and_the_others_survive():
    probs = _problems(6, seed=5)
    quiet = RattlePair(1.05e-3, 20.65e-3, 43.72e-3, stiffness=2e8, half_backlash=1e-4, damping_ratio=0.05)
    probs[2:2] = [RattleProblem(quiet, HarmonicDrive([a], [38.8]), (0.0, 0.2)) for a in (0.0, 1.0)]  # no contact
    sols = solve_exact_batch(probs, max_switches=3)
    ref = []
    for p in probs:
        try:
            ref.append(solve_exact(p, max_switches=3))
        except SolverError as exc:
            ref.append(exc)
    assert any(isinstance(s, SolverError) for s in sols) and any(not isinstance(s, SolverError) for s in sols)
    for s, r in zip(sols, ref, strict=True):
        assert type(s) is type(r)
        if isinstance(r, SolverError):
            assert str(s) == str(r)
        else:
            assert _same(s, r)
    with pytest.raises(ParameterError, match="t_evals"):
        solve_exact_batch(probs, [None])
    bad = solve_exact_batch([probs[0], "not a problem"])
    assert isinstance(bad[1], ParameterError) and not isinstance(bad[0], ParameterError)


def _explorer_cases():
    """200 seeded random settings: 120 on the thesis pair (explorer sliders), 80 on gearbox B's pairs."""
    cases = [(build_explorer(), s) for s in random_settings(120, seed=2024)]
    tr_b = load_transmission(GEARBOX_B)
    rng = np.random.default_rng(7)
    models = {}
    for _ in range(80):
        sp = int(rng.integers(1, 6))
        roles = tr_b.speed(sp).unladen
        pr = roles[int(rng.integers(len(roles)))].pair
        mdl = models.setdefault((sp, pr), build_explorer(tr_b, sp, pr))
        s = {name: float(rng.uniform(lo, hi)) * unit for name, (_l, lo, hi, _s, unit) in SLIDERS.items()}
        s["backlash"] = mdl.defaults["backlash"] * float(rng.uniform(0.5, 1.5))
        cases.append((mdl, s))
    return cases


def _batch_results(cases):
    groups: dict[int, list[int]] = {}
    for i, (mdl, _s) in enumerate(cases):
        groups.setdefault(id(mdl), []).append(i)
    batch: list = [None] * len(cases)
    for idx in groups.values():
        res = explore_batch(cases[idx[0]][0], [cases[i][1] for i in idx])
        for i, r in zip(idx, res, strict=True):
            batch[i] = r
    return batch


def test_explore_batch_has_explores_impacts_and_modes_on_200_random_cases():
    cases = _explorer_cases()
    batch = _batch_results(cases)
    n_impacting = 0
    for (mdl, s), b in zip(cases, batch, strict=True):
        ref = explore(mdl, **s, samples_per_period=1024)
        assert b["impacts_per_period"] == ref.impacts_per_period
        assert (b["n_drive"], b["n_coast"], b["mode"], b["linear"]) == (ref.n_drive, ref.n_coast, ref.mode, ref.linear)
        assert b["max_force"] >= ref.max_force * (1.0 - 1e-4)
        assert (b["e1"] == 0.0) == (ref.e1 == 0.0)
        n_impacting += ref.impacts_per_period > 0
    assert n_impacting >= 100  # the sample is not all quiet cases


def test_explore_batch_e1_is_the_limit_of_explores_sampled_e1():
    cases = [c for c in _explorer_cases()[::4]]
    batch = _batch_results(cases)
    rel = {1024: [], 65536: []}
    for (mdl, s), b in zip(cases, batch, strict=True):
        if b["impacts_per_period"] == 0 or len(rel[65536]) >= 12:
            continue
        for spp in rel:
            ref = explore(mdl, **s, samples_per_period=spp)
            rel[spp].append(abs(b["e1"] - ref.e1) / ref.e1)
    assert len(rel[65536]) == 12
    assert max(rel[65536]) < 5e-3 and float(np.median(rel[65536])) < 1e-4, rel[65536]
    assert float(np.median(rel[65536])) < float(np.median(rel[1024])) / 8  # the sampled E1 converges to it


def test_window_integrals_equal_gauss_legendre_quadrature_of_the_dense_output():
    probs = [RattleProblem(p.pair, p.drive, p.t_span, (0.0, 0.0)) for p in _problems(30, seed=3)]
    wins = [(0.3 * p.t_span[1], p.t_span[1]) for p in probs]
    res = window_statistics_batch(probs, wins)
    xg, wg = np.polynomial.legendre.leggauss(24)
    n_contact = 0
    for p, (ta, tb), r in zip(probs, wins, res, strict=True):
        sol = solve_exact(p)
        edges = np.unique([ta, *[e.t for e in sol.events if ta < e.t < tb], tb])
        pieces = []
        for a, b in itertools.pairwise(edges):
            sub = np.linspace(a, b, max(1, int(np.ceil((b - a) / 2e-5))) + 1)
            pieces += list(itertools.pairwise(sub))
        lo, hi = np.array(pieces).T
        nodes = 0.5 * (hi - lo)[:, None] * xg + 0.5 * (hi + lo)[:, None]
        weights = (0.5 * (hi - lo)[:, None] * wg).ravel()
        order = np.argsort(nodes.ravel())
        g = np.empty(nodes.size)
        g[order] = solve_exact(p, t_eval=nodes.ravel()[order]).extras["force"] / p.pair.effective_mass
        i1, i2, scale = weights @ g, weights @ (g * g), weights @ np.abs(g)
        assert abs(r.integral - i1) <= 1e-10 * scale + 1e-300
        assert abs(r.integral_square - i2) <= 1e-10 * i2 + 1e-300
        assert r.peak >= np.max(np.abs(g)) * (1.0 - 1e-4)
        assert r.n_drive + r.n_coast == sum(1 for e in sol.events if e.entered and ta <= e.t <= tb)
        n_contact += i2 > 0.0
    assert n_contact >= 20


def test_harmonic_rows_are_the_rows_of_the_per_problem_path():
    rng = np.random.default_rng(17)
    n = 300
    b, z, drag = rng.uniform(2e-5, 2.5e-4, n), rng.uniform(0.0, 0.95, n), rng.uniform(0.0, 0.3, n)
    amp, w, ph, t1 = rng.uniform(0.0, 900.0, n), rng.uniform(10.0, 3000.0, n), rng.uniform(-3.0, 3.0, n), 0.2
    amp[:10] = 0.0  # no harmonic at all
    par, st, errors = harmonic_rows(1.05e-3, 20.65e-3, 43.72e-3, 2.39e8, b, z, drag, amp, w, ph, t1)
    assert all(e is None for e in errors)
    for i in range(n):
        pair = RattlePair(1.05e-3, 20.65e-3, 43.72e-3, 2.39e8, b[i], damping_ratio=z[i], drag_torque=drag[i])
        row = _fast_row(RattleProblem(pair, HarmonicDrive([amp[i]], [w[i]], [ph[i]]), (0.0, t1)), 10_000_000)
        assert np.array_equal(par[i], row[0]) and np.array_equal(st[i], row[1]), i
    _p, _s, errs = harmonic_rows(1.05e-3, 20.65e-3, 43.72e-3, 2.39e8, [1e-4, 1e-4, 0.0], [0.05, 1.2, 0.05],
                                 0.0, 300.0, 38.8, 0.0, 0.2)
    assert errs[0] is None and isinstance(errs[1], ParameterError) and isinstance(errs[2], ParameterError)
    assert "damping_ratio" in str(errs[1]) and "half_backlash" in str(errs[2])


def test_a_failing_window_case_is_its_error_and_the_others_survive():
    probs = [RattleProblem(p.pair, p.drive, p.t_span, (0.0, 0.0)) for p in _problems(5, seed=8)]
    quiet = RattlePair(1.05e-3, 20.65e-3, 43.72e-3, stiffness=2e8, half_backlash=1e-4, damping_ratio=0.05)
    probs[2:2] = [RattleProblem(quiet, HarmonicDrive([a], [38.8]), (0.0, 0.2)) for a in (0.0, 1.0)]  # no contact
    wins = [(0.0, p.t_span[1]) for p in probs]
    two = RattleProblem(thesis_pair(), HarmonicDrive([300.0, 80.0], [38.8, 77.6]), (0.0, 0.2))
    res = window_statistics_batch([*probs, two, "x"], [*wins, (0.0, 0.2), (0.0, 0.1)], max_switches=4)
    assert isinstance(res[-1], ParameterError) and "problems[8]" in str(res[-1])
    assert isinstance(res[-2], ParameterError) and "scope" in str(res[-2])
    ok = [r for r in res[:-2] if not isinstance(r, RattleError)]
    failed = [r for r in res[:-2] if isinstance(r, SolverError)]
    assert ok and failed and all("max_switches" in str(f) for f in failed)
    with pytest.raises(ParameterError, match="windows"):
        window_statistics_batch(probs, wins[:2])
    bad = window_statistics_batch(probs[:1], [(0.1, 0.05)])
    assert isinstance(bad[0], ParameterError) and "windows[0]" in str(bad[0])


def test_batch_without_numba_jit_gives_the_same_results():
    """NUMBA_DISABLE_JIT=1 (the driver and loop as plain Python) in a fresh process: the same rows."""
    settings = random_settings(24, seed=99)
    ref = explore_batch(build_explorer(), settings)
    code = ("import json, sys; from rattle.analysis.explorer import build_explorer, random_settings; "
            "from rattle.analysis.maps import explore_batch; from rattle.solvers.batch import COMPILED; "
            "r = explore_batch(build_explorer(), random_settings(24, seed=99)); "
            "json.dump({'compiled': COMPILED, 'rows': r}, sys.stdout)")
    env = {**os.environ, "NUMBA_DISABLE_JIT": "1", "PYTHONPATH": str(REPO)}
    proc = subprocess.run([sys.executable, "-c", code], cwd=REPO, env=env, capture_output=True, text=True,
                          timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    out = json.loads(proc.stdout)
    assert out["compiled"] is False
    for a, b in zip(out["rows"], ref, strict=True):
        assert {k: a[k] for k in a if k != "e1"} == {k: b[k] for k in b if k != "e1"}
        assert math.isclose(a["e1"], b["e1"], rel_tol=E1_RTOL, abs_tol=0.0)
