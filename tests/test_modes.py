"""Rattle-mode classifier on synthetic impact sequences (Zhao 2002, §5.3, Figs 5.1–5.3).

The sequences are built by hand so that the expected counts, visits and
per-block variabilities can be worked out in the comments.
"""

import numpy as np
import pytest

from rattle.analysis.modes import (
    DOUBLE_SIDED,
    IRREGULAR,
    NO_IMPACT,
    SINGLE_SIDED,
    ModeCriteria,
    classify_by_period,
    classify_impacts,
    classify_rattle_mode,
)
from rattle.errors import ParameterError
from rattle.solution import ContactEvent, Solution

T = 0.16  # excitation period [s]
D, C = 1, -1


def periodic(pattern, n_periods, t0=0.0):
    """Repeat a per-period pattern of sides (or cycle through a list of patterns), spread evenly in each period."""
    times, sides = [], []
    for k in range(n_periods):
        pat = pattern[k % len(pattern)] if isinstance(pattern[0], list) else pattern
        for j, s in enumerate(pat):
            times.append(t0 + (k + (j + 0.5) / len(pat)) * T)
            sides.append(s)
    return np.array(times), np.array(sides)


def alternating(counts, first=D, t0=0.0):
    """Impacts alternating D, C, D, ... with counts[k] impacts in period k."""
    times, sides, side = [], [], first
    for k, n in enumerate(counts):
        for j in range(n):
            times.append(t0 + (k + (j + 0.5) / n) * T)
            sides.append(side)
            side = -side
    return np.array(times), np.array(sides)


def test_no_impact_empty():
    m = classify_impacts([], [], period=T, t_span=(0.0, 5 * T))
    assert m.label == NO_IMPACT
    assert (m.n_impacts, m.n_visits, m.n_crossings) == (0, 0, 0)
    assert m.impacts_per_visit is None and m.side is None
    assert m.impacts_per_period == (0, 0, 0, 0, 0)


@pytest.mark.parametrize(("side", "name"), [(D, "drive"), (C, "coast")])
def test_one_impact_is_single_sided(side, name):
    m = classify_impacts([0.3 * T], [side], period=T, t_span=(0.0, 4 * T))
    assert m.label == SINGLE_SIDED
    assert (m.side, m.side_name, m.n_impacts, m.impacts_per_visit) == (side, name, 1, 1.0)
    # with min_impacts = 2 a lone impact is not called rattle
    m2 = classify_impacts([0.3 * T], [side], period=T, t_span=(0.0, 4 * T), criteria=ModeCriteria(min_impacts=2))
    assert m2.label == NO_IMPACT


def test_single_sided_drive_many_impacts():
    # 4 drive impacts per period for 6 periods: one visit of 24 impacts
    t, s = periodic([D, D, D, D], 6)
    m = classify_impacts(t, s, period=T, t_span=(0.0, 6 * T))
    assert (m.label, m.side_name, m.n_drive, m.n_coast) == (SINGLE_SIDED, "drive", 24, 0)
    assert m.impacts_per_visit == 24.0 and m.n_crossings == 0
    assert m.impacts_per_period == (4,) * 6


def test_double_sided_regular_multi_impact():
    # Fig 5.1 pattern: 3 drive then 2 coast impacts each period, 8 periods.
    # Runs: DDD CC DDD CC ... -> 16 visits, 40 impacts, 2.5 impacts per visit (3 drive, 2 coast);
    # every block has d = 3, c = 2, visit starts = 2 -> V_1 = 0.
    t, s = periodic([D, D, D, C, C], 8)
    m = classify_impacts(t, s, period=T, t_span=(0.0, 8 * T))
    assert m.label == DOUBLE_SIDED
    assert (m.n_impacts, m.n_drive, m.n_coast, m.n_visits, m.n_crossings) == (40, 24, 16, 16, 15)
    assert m.impacts_per_visit == pytest.approx(2.5)
    assert (m.impacts_per_visit_drive, m.impacts_per_visit_coast) == pytest.approx((3.0, 2.0))
    assert m.subharmonic_order == 1 and m.variability == pytest.approx(0.0)
    assert m.impacts_per_period == (5,) * 8


def test_double_sided_one_impact_per_side_is_not_irregular():
    # period-1 symmetric motion D C D C ...: 1 impact per visit but perfectly regular
    t, s = periodic([D, C], 6)
    m = classify_impacts(t, s, period=T, t_span=(0.0, 6 * T))
    assert m.label == DOUBLE_SIDED and m.impacts_per_visit == pytest.approx(1.0)


def test_double_sided_robust_to_timing_jitter():
    rng = np.random.default_rng(1)
    t, s = periodic([D, D, D, C, C], 8)
    t = t + rng.uniform(-0.02 * T, 0.02 * T, t.size)  # impacts stay well inside their period (>= 0.08 T away)
    m = classify_impacts(t, s, period=T, t_span=(0.0, 8 * T))
    assert m.label == DOUBLE_SIDED and m.variability == pytest.approx(0.0)


def test_period_two_pattern_is_double_sided_of_order_two():
    # even periods D D C, odd periods D D D D C C (8 periods):
    # m = 1: drive counts 2, 4, 2, 4 ... -> CV = 1/3 > 0.2;  m = 2: d = 6, c = 3, visit starts = 4 per block
    # -> V_2 = 0 with 4 blocks >= min_blocks = 3.
    t, s = periodic([[D, D, C], [D, D, D, D, C, C]], 8)
    m = classify_impacts(t, s, period=T, t_span=(0.0, 8 * T))
    assert m.label == DOUBLE_SIDED and m.subharmonic_order == 2
    # forbidding subharmonics turns it irregular; the reported variability is then V_1 >= 1/3
    m1 = classify_impacts(t, s, period=T, t_span=(0.0, 8 * T), criteria=ModeCriteria(max_subharmonic=1))
    assert m1.label == IRREGULAR and m1.subharmonic_order is None
    assert m1.variability >= 1 / 3 - 1e-12


def test_irregular_start_up_like_sequence_and_tunable_threshold():
    # crossings at every impact with wildly varying counts per period:
    # m = 1: counts 1, 2, 1, 8, 9, 7, 3, 1, 2 ; m = 2: 3, 9, 16, 4 ; m = 3: 4, 24, 6 -> all CVs >> 0.2
    t, s = alternating([1, 2, 1, 8, 9, 7, 3, 1, 2])
    m = classify_impacts(t, s, period=T, t_span=(0.0, 9 * T))
    assert m.label == IRREGULAR
    assert m.subharmonic_order is None and m.variability > 0.5
    assert m.impacts_per_visit == pytest.approx(1.0)  # every impact throws the gear across (Fig 5.3)
    assert m.impacts_per_period == (1, 2, 1, 8, 9, 7, 3, 1, 2)
    loose = classify_impacts(t, s, period=T, t_span=(0.0, 9 * T), criteria=ModeCriteria(cv_max=10.0))
    assert loose.label == DOUBLE_SIDED


def test_short_window_regularity_not_assessed():
    # 2 periods < min_blocks = 3: both sides -> double-sided, variability None, reason says so
    t, s = periodic([D, C, C], 2)
    m = classify_impacts(t, s, period=T, t_span=(0.0, 2 * T))
    assert m.label == DOUBLE_SIDED and m.variability is None
    assert "not assessed" in m.reason


def test_window_counts_whole_periods_only():
    # t_span of 3.7 periods -> K = 3; an impact at 3.5 T is outside the analysed window
    m = classify_impacts([0.5 * T, 1.5 * T, 3.5 * T], [D, D, C], period=T, t_span=(0.0, 3.7 * T))
    assert m.n_periods == 3 and m.t_span == pytest.approx((0.0, 3 * T))
    assert (m.label, m.n_impacts) == (SINGLE_SIDED, 2)


def test_transient_then_steady_by_period():
    # periods 0-3: alternating impacts, counts 1, 8, 2, 11 (22 impacts, the last one on the coast side);
    # periods 4-11: steady D D D C C.  Block k covers periods k, k+1, k+2:
    #   k = 3: drive 5, 3, 3 (CV 0.26), coast 6, 2, 2 (CV 0.57) -> irregular;
    #   k >= 4: all steady, d = 3, c = 2, two visit starts per period -> double-sided.
    tt, st = alternating([1, 8, 2, 11])
    ts, ss = periodic([D, D, D, C, C], 8, t0=4 * T)
    t, s = np.concatenate([tt, ts]), np.concatenate([st, ss])
    events = [ContactEvent(float(ti), int(si), True, 0.01 * si) for ti, si in zip(t, s, strict=True)]
    pm = classify_by_period(events, period=T, t_span=(0.0, 12 * T))
    assert len(pm.modes) == 12
    assert pm.labels[:4] == (IRREGULAR,) * 4
    assert pm.labels[4:] == (DOUBLE_SIDED,) * 8
    assert pm.settled_from == 4 and pm.t_settled == pytest.approx(4 * T)
    # the whole record is irregular; skipping the transient gives the steady mode
    assert classify_rattle_mode(events, period=T, t_span=(0.0, 12 * T)).label == IRREGULAR
    steady = classify_rattle_mode(events, period=T, t_span=(4 * T, 12 * T))
    assert steady.label == DOUBLE_SIDED and steady.impacts_per_visit == pytest.approx(2.5)


def test_from_solution_uses_entries_and_default_span():
    # drive entry/exit pairs once per period over 5 periods; exits must not count as impacts
    events = []
    for k in range(5):
        events += [ContactEvent((k + 0.2) * T, D, True, 0.01), ContactEvent((k + 0.3) * T, D, False, -0.01)]
    sol = Solution(t=np.linspace(0.0, 5 * T, 51), y=np.zeros((51, 2)), events=events)
    m = classify_rattle_mode(sol, period=T)
    assert (m.label, m.side, m.n_impacts, m.n_periods) == (SINGLE_SIDED, D, 5, 5)


def test_bad_inputs():
    t, s = periodic([D, C], 4)
    with pytest.raises(ParameterError) as exc:
        classify_impacts(t, s, period=0.0, t_span=(0.0, 1.0))
    assert exc.value.name == "period"
    with pytest.raises(ParameterError) as exc:  # shorter than one period
        classify_impacts(t, s, period=T, t_span=(0.0, 0.5 * T))
    assert exc.value.name == "t_span"
    with pytest.raises(ParameterError):
        classify_impacts(t, s, period=T, t_span=(1.0,))
    with pytest.raises(ParameterError) as exc:
        classify_impacts(t, np.where(s == D, 0, s), period=T, t_span=(0.0, 4 * T))
    assert exc.value.name == "sides[0]"
    with pytest.raises(ParameterError):
        classify_impacts(t[::-1], s, period=T, t_span=(0.0, 4 * T))
    with pytest.raises(ParameterError):
        classify_impacts(t[:-1], s, period=T, t_span=(0.0, 4 * T))
    with pytest.raises(ParameterError):
        classify_impacts([np.nan], [D], period=T, t_span=(0.0, 4 * T))
    with pytest.raises(ParameterError, match="t_span"):
        classify_rattle_mode([ContactEvent(0.1, D, True, 0.01)], period=T)
    with pytest.raises(ParameterError):
        classify_rattle_mode("events", period=T, t_span=(0.0, 1.0))
    with pytest.raises(ParameterError):
        classify_by_period([], period=T, t_span=(0.0, 1.0), block=0)
    with pytest.raises(ParameterError):
        classify_impacts(t, s, period=T, t_span=(0.0, 4 * T), criteria={"cv_max": 0.1})
    for bad in ({"cv_max": -0.1}, {"max_subharmonic": 0}, {"min_blocks": 1}, {"min_impacts": 0}, {"min_blocks": 2.5}):
        with pytest.raises(ParameterError):
            ModeCriteria(**bad)


def test_classify_impacts_batch_gives_classify_impacts_labels():
    """The compiled batch rule against the reference on 400 random sequences (all four labels, windows of
    1 to 12 periods, impacts before, inside, after and exactly on the window edges)."""
    from rattle.analysis import _modes_kernel, modes
    from rattle.analysis.modes import classify_impacts, classify_impacts_batch

    assert _modes_kernel.PERIOD_RTOL == modes._PERIOD_RTOL

    rng = np.random.default_rng(5)
    ent, off, per, spans, ref = [], [0], [], [], []
    for _ in range(400):
        T = float(rng.uniform(0.01, 0.2))
        k = int(rng.integers(1, 13))
        t0 = float(rng.uniform(0.0, 3.0)) * T
        kind = rng.integers(4)
        if kind == 0:  # periodic pattern, maybe subharmonic
            m = int(rng.integers(1, 4))
            base = [(float(rng.uniform(0, m * T)), int(rng.choice([-1, 1]))) for _ in range(int(rng.integers(1, 6)))]
            seq = sorted((t + j * m * T + t0 - m * T, s) for j in range(k // m + 3) for t, s in base)
        elif kind == 1:  # one side only
            seq = sorted((float(t), 1) for t in rng.uniform(t0 - T, t0 + (k + 1) * T, int(rng.integers(0, 30))))
        else:  # random sides and times, with some on the window edges
            ts = [*rng.uniform(t0 - T, t0 + (k + 1) * T, int(rng.integers(0, 40))), t0, t0 + k * T]
            seq = sorted((float(t), int(rng.choice([-1, 1]))) for t in ts)
        t = np.array([a for a, _ in seq], dtype=float)
        s = np.array([b for _, b in seq], dtype=int)
        span = (t0, t0 + k * T + float(rng.uniform(0.0, 0.9)) * T)
        ref.append(classify_impacts(t, s, period=T, t_span=span).label)
        ent += [(a, float(b)) for a, b in seq]
        off.append(len(ent))
        per.append(T)
        spans.append(span)
    got = classify_impacts_batch(np.array(ent).reshape(-1, 2), off, periods=per, t_spans=spans)
    assert got == ref
    assert set(ref) == {"no impact", "single-sided", "double-sided", "irregular"}
    with pytest.raises(ParameterError, match="offsets"):
        classify_impacts_batch(np.zeros((2, 2)), [0, 1], periods=[0.1], t_spans=[(0.0, 1.0)])
    with pytest.raises(ParameterError):
        classify_impacts_batch(np.zeros((0, 2)), [0, 0], periods=[0.1], t_spans=[(0.0, 0.05)])
