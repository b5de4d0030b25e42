"""The batch kernel equals the per-case path: solve_exact_batch vs solve_exact, explore_batch vs explore.

Tolerances.  Both paths run the same switch loop (``rattle.solvers._exact_kernel.loop_fast``) on the same
parameter rows, the same dense evaluation of the closed-form segments and the same E1 function on the
same sample grid, over short deterministic horizons (8 excitation periods from a centred start), so the
results must agree to round-off: switch times, states and impact counts exactly, E1 to a relative
``1e-12`` (the only admissible difference is the order of floating-point operations; a wrong
switch, segment or sample changes E1 by far more than that).
"""

from __future__ import annotations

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
from rattle.errors import ParameterError, SolverError
from rattle.models.pair import RattlePair, RattleProblem, thesis_drive, thesis_pair
from rattle.solvers.batch import BatchStats, solve_exact_batch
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
    t_evals = [None] * 20 + [np.linspace(0.0, p.t_span[1], 777) for p in probs[20:]]
    sols, stats = solve_exact_batch(probs, t_evals, with_stats=True)
    assert isinstance(stats, BatchStats) and stats.n_cases == len(probs) and stats.n_failed == 0
    assert stats.n_kernel >= 20 and stats.n_fallback >= 2  # both paths exercised
    for p, te, s in zip(probs, t_evals, sols, strict=True):
        assert _same(s, solve_exact(p, t_eval=te))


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


def test_explore_batch_equals_explore_on_200_random_cases():
    cases = _explorer_cases()
    groups: dict[int, list[int]] = {}
    for i, (mdl, _s) in enumerate(cases):
        groups.setdefault(id(mdl), []).append(i)
    batch: list = [None] * len(cases)
    for idx in groups.values():
        res = explore_batch(cases[idx[0]][0], [cases[i][1] for i in idx], samples_per_period=1024)
        for i, r in zip(idx, res, strict=True):
            batch[i] = r
    worst = 0.0
    n_impacting = 0
    for (mdl, s), b in zip(cases, batch, strict=True):
        ref = explore(mdl, **s, samples_per_period=1024)
        assert b["impacts_per_period"] == ref.impacts_per_period
        assert (b["n_drive"], b["n_coast"], b["mode"], b["linear"]) == (ref.n_drive, ref.n_coast, ref.mode, ref.linear)
        assert b["max_force"] == pytest.approx(ref.max_force, rel=E1_RTOL, abs=0.0)
        if ref.e1 > 0.0:
            worst = max(worst, abs(b["e1"] - ref.e1) / ref.e1)
        else:
            assert b["e1"] == ref.e1
        n_impacting += ref.impacts_per_period > 0
    assert worst <= E1_RTOL, worst
    assert n_impacting >= 100  # the sample is not all quiet cases


def test_batch_without_numba_jit_gives_the_same_results():
    """NUMBA_DISABLE_JIT=1 (the driver and loop as plain Python) in a fresh process: the same rows."""
    settings = random_settings(24, seed=99)
    ref = explore_batch(build_explorer(), settings, samples_per_period=512)
    code = ("import json, sys; from rattle.analysis.explorer import build_explorer, random_settings; "
            "from rattle.analysis.maps import explore_batch; from rattle.solvers.batch import COMPILED; "
            "r = explore_batch(build_explorer(), random_settings(24, seed=99), samples_per_period=512); "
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
