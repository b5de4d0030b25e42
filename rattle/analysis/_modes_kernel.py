"""The rattle-mode rule of :func:`rattle.analysis.modes.classify_impacts`, compiled for many cases at once.

:func:`classify_batch` returns, for each case of a batch, the index of its label in
:data:`rattle.analysis.modes.MODE_LABELS` (0 no impact, 1 single-sided, 2 double-sided, 3 irregular),
by the same rule, on the same window, with the same thresholds as ``classify_impacts`` (the module
notes of :mod:`rattle.analysis.modes`); ``tests/test_batch.py`` checks the labels against it.  Without
numba it is the same plain Python function.
"""

from __future__ import annotations

import math

import numpy as np

from rattle._jit import njit

#: Relative tolerance on a period boundary, ``rattle.analysis.modes._PERIOD_RTOL`` (``tests/test_modes.py``).
PERIOD_RTOL = 1e-9


@njit(cache=True)
def _cv(x):
    """Population std / mean of ``x`` (0 for an all-zero series), as ``rattle.analysis.modes._cv``."""
    n = x.size
    mean = 0.0
    for v in x:
        mean += v
    mean /= n
    if mean == 0.0:
        return 0.0
    acc = 0.0
    for v in x:
        d = v - mean
        acc += d * d
    return math.sqrt(acc / n) / mean


@njit(cache=True)
def _classify_one(t_all, s_all, t0, period, n_per, cv_max, max_sub, min_blocks, min_impacts):
    tol = PERIOD_RTOL * period
    t_end = t0 + n_per * period
    n_all = t_all.size
    n = 0
    n_drive = 0
    for k in range(n_all):
        if t0 - tol <= t_all[k] < t_end - tol:
            n += 1
            if s_all[k] > 0.0:
                n_drive += 1
    n_coast = n - n_drive
    if n < min_impacts:
        return 0
    if n_drive == 0 or n_coast == 0:
        return 1
    phase = np.empty(n, np.int64)
    side = np.empty(n)
    start = np.empty(n, np.bool_)
    j = 0
    for k in range(n_all):
        if t0 - tol <= t_all[k] < t_end - tol:
            p = math.floor((t_all[k] - t0) / period + PERIOD_RTOL)
            phase[j] = min(max(p, 0), n_per - 1)
            side[j] = s_all[k]
            start[j] = k == 0 or s_all[k] != s_all[k - 1]
            j += 1
    assessed = False
    for m in range(1, max_sub + 1):
        n_blocks = n_per // m
        if n_blocks < min_blocks:
            break
        assessed = True
        d = np.zeros(n_blocks)
        c = np.zeros(n_blocks)
        v = np.zeros(n_blocks)
        for k in range(n):
            blk = phase[k] // m
            if blk < n_blocks:
                if side[k] > 0.0:
                    d[blk] += 1.0
                else:
                    c[blk] += 1.0
                if start[k]:
                    v[blk] += 1.0
        if max(_cv(d), _cv(c), _cv(v)) <= cv_max:
            return 2
    return 3 if assessed else 2


@njit(cache=True)
def classify_batch(ent, ent_off, t0, period, n_per, cv_max, max_sub, min_blocks, min_impacts):
    """Label index of each case: contact entries ``ent[ent_off[i]:ent_off[i+1]] = (t, side)`` in time order,
    window ``[t0[i], t0[i] + n_per[i] period[i])`` (the whole periods of the case's ``t_span``)."""
    n = t0.size
    out = np.zeros(n, np.int64)
    for i in range(n):
        a, b = ent_off[i], ent_off[i + 1]
        out[i] = _classify_one(ent[a:b, 0], ent[a:b, 1], t0[i], period[i], n_per[i], cv_max, max_sub, min_blocks,
                               min_impacts)
    return out
