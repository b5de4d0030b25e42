r"""Automatic classification of rattle modes from the impact sequence.

Zhao (2002), ch. 5 (§5.3, Figs 5.1–5.3) describes three rattle modes of an
unladen gear pair: *double-sided* impacts (the usual case; several impacts
on one flank before the gear is thrown to the other), *single-sided* impacts
(low speed or high drag, which keeps the loose gear off the coast flank), and
an *irregular* mode during start-up, with fast, aperiodic crossings of the
gap.  We add *no impact* (steady contact or steady separation).  The spec
asks for the mode to be decided by code from the impact sequence, not by eye;
this module gives the rule.

Inputs
------
The impacts are the contact *entries* :math:`(t_j, s_j)`, :math:`s_j = +1`
(drive, :math:`q > b`) or :math:`-1` (coast, :math:`q < -b`), see
:mod:`rattle.conventions`.  The analysed window is the largest integer number
:math:`K` of excitation periods :math:`T = 2\pi/\omega` that fits in
``t_span``, i.e. :math:`[t_0, t_0 + KT)`.

Definitions of the modes
------------------------
* A *visit* is a maximal run of consecutive impacts on the same side;
  ``impacts_per_visit`` = impacts / visits in the window (the first and the
  last run may be cut by the window edges).  ``n_crossings`` = visits − 1.
* An impact *starts a visit* if the previous impact of the whole supplied
  sequence (possibly before the window) was on the other side, or if there is
  none.
* For a block length :math:`m` (periods), split the window into
  :math:`B = \lfloor K/m\rfloor` blocks of :math:`m` periods and count, in each
  block :math:`\ell`, drive impacts :math:`d_\ell`, coast impacts
  :math:`c_\ell` and visit starts :math:`v_\ell`.  With
  :math:`\mathrm{CV}(x) = \mathrm{std}(x)/\mathrm{mean}(x)` (population std;
  0 for an all-zero series) the *variability* at order :math:`m` is

  .. math:: V_m = \max\{\mathrm{CV}(d), \mathrm{CV}(c), \mathrm{CV}(v)\}.

  Orders :math:`m = 1, \dots,` ``max_subharmonic`` with
  :math:`B \ge` ``min_blocks`` are tried.  The pattern is *regular* if some
  :math:`V_m \le` ``cv_max``; the smallest such :math:`m` is reported as
  ``subharmonic_order`` (1: the impact pattern repeats every period;
  2: every second period, ...).

Rule
----
1. fewer than ``min_impacts`` impacts → ``"no impact"``;
2. impacts on one side only → ``"single-sided"`` (``side`` = +1 or −1);
3. both sides and regular → ``"double-sided"``;
4. both sides and not regular → ``"irregular"``;
5. both sides but no order has ``min_blocks`` blocks (window too short) →
   ``"double-sided"`` with ``variability = None`` and the reason saying that
   regularity was not assessed.

Impact speed and tooth penetration, which the thesis also mentions for the
irregular mode, are *not* used by the rule (see
:func:`rattle.analysis.impacts.impact_statistics`); a period-1 motion with one impact
per side per period is regular double-sided, not irregular.

:func:`classify_by_period` labels every period by the mode of a block of
``block`` periods starting there (clamped at the end of the data), so a
start-up transient followed by a steady mode shows up as a change of label.

References
----------
.. [1] W. Zhao, PhD thesis on gear rattle, University of Maryland (2002), §5.3, Figs 5.1–5.3.
.. [2] C. Padmanabhan, T. E. Rook, R. Singh, "Modeling of automotive gear
   rattle phenomenon: state of the art", SAE Technical Paper 951316 (1995).
"""


from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from numbers import Integral

import numpy as np
from numpy.typing import ArrayLike

from rattle._validate import MAX_PERIODS, check_count, check_nonnegative, check_positive, check_real
from rattle.conventions import COAST, DRIVE, REGION_NAMES
from rattle.errors import ParameterError
from rattle.solution import ContactEvent, Solution

NO_IMPACT = "no impact"


SINGLE_SIDED = "single-sided"


DOUBLE_SIDED = "double-sided"


IRREGULAR = "irregular"


#: All labels, in order of increasing rattle.
MODE_LABELS = (NO_IMPACT, SINGLE_SIDED, DOUBLE_SIDED, IRREGULAR)


#: Tolerance (in periods) when counting whole periods in a window.
_PERIOD_RTOL = 1e-9  # relative tolerance on a period boundary (also rattle.analysis._modes_kernel.PERIOD_RTOL)


def _check_int(name: str, value: object, lo: int) -> int:
    if isinstance(value, bool) or not isinstance(value, Integral) or int(value) < lo:
        raise ParameterError(name, value, f"an integer >= {lo}")
    return int(value)


@dataclass(frozen=True)
class ModeCriteria:
    """Tunable thresholds of the mode rule (module docstring).

    Attributes
    ----------
    cv_max : float
        Largest variability V_m [-] still called regular (default 0.2).
    max_subharmonic : int
        Largest block length m [periods] tried (default 4).
    min_blocks : int
        Fewest blocks needed to assess regularity at an order (default 3, >= 2).
    min_impacts : int
        Fewer impacts than this in the window count as "no impact" (default 1).
    """

    cv_max: float = 0.2
    max_subharmonic: int = 4
    min_blocks: int = 3
    min_impacts: int = 1

    def __post_init__(self) -> None:
        check_nonnegative("cv_max", self.cv_max)
        _check_int("max_subharmonic", self.max_subharmonic, 1)
        _check_int("min_blocks", self.min_blocks, 2)
        _check_int("min_impacts", self.min_impacts, 1)


@dataclass(frozen=True)
class RattleMode:
    """A rattle-mode label and the numbers behind it.

    Attributes
    ----------
    label : str
        One of :data:`MODE_LABELS`.
    side : int or None
        +1 (drive) or −1 (coast) for ``"single-sided"``; else None.
    t_span : tuple of float
        Analysed window (t0, t0 + K T) [s].
    n_periods : int
        K, whole excitation periods analysed.
    n_impacts, n_drive, n_coast : int
        Impacts in the window: all, drive side, coast side.
    n_visits : int
        Runs of consecutive same-side impacts in the window.
    impacts_per_visit : float or None
        n_impacts / n_visits; None without impacts.
    impacts_per_visit_drive, impacts_per_visit_coast : float or None
        The same per side; None if that side has no impact.
    impacts_per_period : tuple of int
        Impacts in each of the K periods.
    variability : float or None
        V_m at the reported order if regular, else the smallest V_m tried [-];
        None when no order had ``min_blocks`` blocks.
    subharmonic_order : int or None
        Smallest m with V_m <= cv_max; None if there is none.
    criteria : ModeCriteria
        Thresholds used.
    reason : str
        One-line explanation of the label.
    """

    label: str
    side: int | None
    t_span: tuple[float, float]
    n_periods: int
    n_impacts: int
    n_drive: int
    n_coast: int
    n_visits: int
    impacts_per_visit: float | None
    impacts_per_visit_drive: float | None
    impacts_per_visit_coast: float | None
    impacts_per_period: tuple[int, ...]
    variability: float | None
    subharmonic_order: int | None
    criteria: ModeCriteria = field(default_factory=ModeCriteria)
    reason: str = ""

    @property
    def side_name(self) -> str | None:
        """``"drive"`` or ``"coast"`` for a single-sided mode, else None."""
        return None if self.side is None else REGION_NAMES[self.side]

    @property
    def n_crossings(self) -> int:
        """Side changes between consecutive impacts in the window."""
        return max(self.n_visits - 1, 0)


@dataclass(frozen=True)
class PeriodModes:
    """Mode of each excitation period (see :func:`classify_by_period`).

    Attributes
    ----------
    modes : tuple of RattleMode
        ``modes[k]`` is the mode of the block of periods starting at period k
        (clamped so that the block stays inside the data).
    t0 : float
        Start of period 0 [s].
    period : float
        Excitation period T [s].
    block : int
        Periods per block.
    """

    modes: tuple[RattleMode, ...]
    t0: float
    period: float
    block: int

    @property
    def labels(self) -> tuple[str, ...]:
        """The label of every period."""
        return tuple(m.label for m in self.modes)

    @property
    def settled_from(self) -> int:
        """First period of the final run of equal labels (0 if all are equal)."""
        labels = self.labels
        k = len(labels) - 1
        while k > 0 and labels[k - 1] == labels[-1]:
            k -= 1
        return k

    @property
    def t_settled(self) -> float:
        """Start time of period :attr:`settled_from` [s]."""
        return self.t0 + self.settled_from * self.period


def _impact_arrays(times: ArrayLike, sides: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    try:
        t = np.asarray(times, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ParameterError("times", times, "a 1-D array of impact times [s]") from None
    try:
        s_raw = np.asarray(sides).reshape(-1)
    except (TypeError, ValueError):
        raise ParameterError("sides", sides, "a 1-D array of +1 (drive) / -1 (coast)") from None
    if s_raw.size != t.size:
        raise ParameterError("sides", f"{s_raw.size} values", f"one side per impact time ({t.size})")
    if t.size and not np.all(np.isfinite(t)):
        k = int(np.argmax(~np.isfinite(t)))
        raise ParameterError(f"times[{k}]", float(t[k]), "a finite time [s]")
    if t.size > 1 and np.any(np.diff(t) < 0.0):
        k = int(np.flatnonzero(np.diff(t) < 0.0)[0]) + 1
        raise ParameterError(f"times[{k}]", float(t[k]), f">= times[{k - 1}] = {t[k - 1]!r} (time order)")
    s = np.zeros(s_raw.size, dtype=int)
    for k, v in enumerate(s_raw):
        if isinstance(v, (bool, np.bool_)) or v not in (DRIVE, COAST):
            raise ParameterError(f"sides[{k}]", v, f"{DRIVE} (drive) or {COAST} (coast)")
        s[k] = int(v)
    return t, s


def _window(period: float, t_span: object) -> tuple[float, float, int]:
    T = check_positive("period", period, "s")
    try:
        ok = len(t_span) == 2  # type: ignore[arg-type]
    except TypeError:
        ok = False
    if not ok:
        raise ParameterError("t_span", t_span, "(t0, t1) [s] with t1 - t0 >= one period")
    t0 = check_real("t_span[0]", t_span[0], "s")  # type: ignore[index]
    t1 = check_real("t_span[1]", t_span[1], "s")  # type: ignore[index]
    check_count("period", period, (t1 - t0) / T, MAX_PERIODS, "periods in t_span", "a period in ms instead of s?")
    k = math.floor((t1 - t0) / T + _PERIOD_RTOL)
    if k < 1:
        raise ParameterError(
            "t_span", (t0, t1), f"(t0, t1) with t1 - t0 >= one excitation period T = {T:g} s (got {t1 - t0:g} s)"
        )
    return t0, T, k


def _cv(x: np.ndarray) -> float:
    mean = float(x.mean())
    return 0.0 if mean == 0.0 else float(x.std()) / mean


def _per_visit(n: int, visits: int) -> float | None:
    return None if visits == 0 else n / visits


def classify_impacts(
    times: ArrayLike,
    sides: ArrayLike,
    *,
    period: float,
    t_span: tuple[float, float],
    criteria: ModeCriteria | None = None,
) -> RattleMode:
    """Classify the rattle mode of an impact sequence (module docstring for the rule).

    Parameters
    ----------
    times : array_like, shape (n,)
        Impact (contact-entry) times in time order [s]; may extend beyond
        ``t_span`` (earlier impacts tell which side the first impact in the
        window came from).
    sides : array_like of int, shape (n,)
        +1 (drive side) or −1 (coast side) for each impact.
    period : float
        Excitation period T = 2π/ω [s].
    t_span : tuple of float
        (t0, t1) [s]; the analysed window is [t0, t0 + K T) with K the number
        of whole periods that fit (K >= 1).
    criteria : ModeCriteria, optional
        Thresholds; default ``ModeCriteria()``.

    Returns
    -------
    RattleMode

    Examples
    --------
    >>> T = 0.1
    >>> one_period = [(0.01, 1), (0.02, 1), (0.03, 1), (0.06, -1), (0.07, -1)]
    >>> imp = [(t + k * T, s) for k in range(6) for t, s in one_period]
    >>> m = classify_impacts([t for t, _ in imp], [s for _, s in imp], period=T, t_span=(0.0, 0.6))
    >>> m.label, m.impacts_per_visit, m.subharmonic_order
    ('double-sided', 2.5, 1)
    """
    crit = ModeCriteria() if criteria is None else criteria
    if not isinstance(crit, ModeCriteria):
        raise ParameterError("criteria", crit, "a ModeCriteria or None")
    t_all, s_all = _impact_arrays(times, sides)
    t0, T, K = _window(period, t_span)
    t_end = t0 + K * T
    tol = _PERIOD_RTOL * T
    # visit starts over the whole sequence (previous impact on the other side, or none)
    starts_all = np.ones(t_all.size, dtype=bool)
    if t_all.size > 1:
        starts_all[1:] = s_all[1:] != s_all[:-1]
    inside = (t_all >= t0 - tol) & (t_all < t_end - tol)
    t, s, starts = t_all[inside], s_all[inside], starts_all[inside]
    n = int(t.size)
    n_drive = int(np.count_nonzero(s == DRIVE))
    n_coast = n - n_drive
    # runs inside the window (the first impact in the window always opens a run)
    run_start = np.ones(n, dtype=bool)
    if n > 1:
        run_start[1:] = s[1:] != s[:-1]
    visits_d = int(np.count_nonzero(run_start & (s == DRIVE)))
    visits_c = int(np.count_nonzero(run_start & (s == COAST)))
    visits = visits_d + visits_c
    phase = np.clip(np.floor((t - t0) / T + _PERIOD_RTOL).astype(int), 0, K - 1)
    per_period = tuple(int(c) for c in np.bincount(phase, minlength=K))

    best_v: float | None = None
    order: int | None = None
    for m in range(1, crit.max_subharmonic + 1):
        n_blocks = K // m
        if n_blocks < crit.min_blocks:
            break
        blk = phase // m
        use = blk < n_blocks
        d = np.bincount(blk[use & (s == DRIVE)], minlength=n_blocks)
        c = np.bincount(blk[use & (s == COAST)], minlength=n_blocks)
        v = np.bincount(blk[use & starts], minlength=n_blocks)
        vm = max(_cv(d), _cv(c), _cv(v))
        if vm <= crit.cv_max:
            best_v, order = vm, m
            break
        best_v = vm if best_v is None else min(best_v, vm)

    side: int | None = None
    if n < crit.min_impacts:
        label = NO_IMPACT
        reason = f"{n} impact(s) in {K} period(s) (< min_impacts = {crit.min_impacts})"
    elif n_drive == 0 or n_coast == 0:
        label = SINGLE_SIDED
        side = DRIVE if n_coast == 0 else COAST
        reason = f"all {n} impacts on the {REGION_NAMES[side]} side"
    elif best_v is None:
        label = DOUBLE_SIDED
        reason = (
            f"impacts on both sides; regularity not assessed: {K} period(s) give fewer than "
            f"min_blocks = {crit.min_blocks} blocks"
        )
    elif order is not None:
        label = DOUBLE_SIDED
        reason = (
            f"impacts on both sides; per-block pattern repeats every {order} period(s) "
            f"(V = {best_v:.3g} <= cv_max = {crit.cv_max:g})"
        )
    else:
        label = IRREGULAR
        reason = (
            f"impacts on both sides; no block length 1..{crit.max_subharmonic} period(s) gives a repeating "
            f"pattern (smallest V = {best_v:.3g} > cv_max = {crit.cv_max:g})"
        )
    return RattleMode(
        label=label,
        side=side,
        t_span=(t0, t_end),
        n_periods=K,
        n_impacts=n,
        n_drive=n_drive,
        n_coast=n_coast,
        n_visits=visits,
        impacts_per_visit=_per_visit(n, visits),
        impacts_per_visit_drive=_per_visit(n_drive, visits_d),
        impacts_per_visit_coast=_per_visit(n_coast, visits_c),
        impacts_per_period=per_period,
        variability=best_v,
        subharmonic_order=order,
        criteria=crit,
        reason=reason,
    )


def classify_impacts_batch(
    entries: ArrayLike,
    offsets: ArrayLike,
    *,
    periods: ArrayLike,
    t_spans: ArrayLike,
    criteria: ModeCriteria | None = None,
) -> list[str]:
    """:func:`classify_impacts`'s label for each case of a batch, in one compiled pass.

    Parameters
    ----------
    entries : array_like, shape (m, 2)
        Contact entries ``(t [s], side ±1)`` of all cases, each case's in time order.
    offsets : array_like of int, shape (n + 1,)
        Case ``i`` owns ``entries[offsets[i]:offsets[i + 1]]``.
    periods : array_like, shape (n,)
        Excitation period of each case [s].
    t_spans : array_like, shape (n, 2)
        Window ``(t0, t1)`` of each case [s] (its whole periods are analysed, as in ``classify_impacts``).
    criteria : ModeCriteria, optional
        Thresholds; default ``ModeCriteria()``.

    Returns
    -------
    list of str
        One of :data:`MODE_LABELS` per case, equal to ``classify_impacts(...).label``.
    """
    crit = ModeCriteria() if criteria is None else criteria
    if not isinstance(crit, ModeCriteria):
        raise ParameterError("criteria", crit, "a ModeCriteria or None")
    ent = np.asarray(entries, dtype=float).reshape(-1, 2)
    off = np.asarray(offsets, dtype=np.int64).reshape(-1)
    per = np.asarray(periods, dtype=float).reshape(-1)
    spans = np.asarray(t_spans, dtype=float).reshape(-1, 2)
    n = per.size
    if off.size != n + 1 or spans.shape[0] != n or (n and (off[0] != 0 or off[-1] != ent.shape[0]
                                                          or np.any(np.diff(off) < 0))):
        raise ParameterError("offsets", f"{off.size} offsets", f"n + 1 = {n + 1} nondecreasing offsets from 0 to "
                             f"len(entries) = {ent.shape[0]}, one period and t_span per case")
    with np.errstate(divide="ignore", invalid="ignore"):
        k_f = np.floor((spans[:, 1] - spans[:, 0]) / per + _PERIOD_RTOL)  # as _window
    bad = ~(np.isfinite(per) & (per > 0.0) & np.isfinite(spans).all(axis=1) & (k_f >= 1.0) & (k_f <= MAX_PERIODS))
    for i in np.flatnonzero(bad):  # the scalar check raises the error that names the case's value
        _window(float(per[i]), (float(spans[i, 0]), float(spans[i, 1])))
        raise ParameterError(f"periods[{i}]", float(per[i]), f"a period with 1 to {MAX_PERIODS} periods in t_span")
    n_per = k_f.astype(np.int64)
    from rattle.analysis import _modes_kernel  # compiled on first use (numba is imported lazily)

    codes = _modes_kernel.classify_batch(ent, off, np.ascontiguousarray(spans[:, 0]), per, n_per,
                                         float(crit.cv_max), int(crit.max_subharmonic), int(crit.min_blocks),
                                         int(crit.min_impacts))
    return [MODE_LABELS[int(c)] for c in codes]


def _impacts_of(
    source: Solution | Sequence[ContactEvent], t_span: tuple[float, float] | None
) -> tuple[np.ndarray, np.ndarray, tuple[float, float]]:
    if isinstance(source, Solution):
        events = source.events
        span = (float(source.t[0]), float(source.t[-1])) if t_span is None else t_span
    elif isinstance(source, Sequence) and not isinstance(source, (str, bytes)):
        events = tuple(source)
        if t_span is None:
            raise ParameterError("t_span", None, "(t0, t1) [s] (required when events are given)")
        span = t_span
    else:
        raise ParameterError("source", type(source).__name__, "a Solution or a sequence of ContactEvent")
    for k, ev in enumerate(events):
        if not isinstance(ev, ContactEvent):
            raise ParameterError(f"events[{k}]", type(ev).__name__, "a ContactEvent")
    entries = [ev for ev in events if ev.entered]
    return (
        np.array([ev.t for ev in entries], dtype=float),
        np.array([ev.side for ev in entries], dtype=int),
        span,
    )


def classify_rattle_mode(
    source: Solution | Sequence[ContactEvent],
    *,
    period: float,
    t_span: tuple[float, float] | None = None,
    criteria: ModeCriteria | None = None,
) -> RattleMode:
    """Classify the rattle mode of a Solution or an event list.

    Uses the contact entries only; see :func:`classify_impacts`.

    Parameters
    ----------
    source : Solution or sequence of ContactEvent
        Contact events in time order.
    period : float
        Excitation period T = 2π/ω [s].
    t_span : tuple of float, optional
        Window (t0, t1) [s]; default ``(sol.t[0], sol.t[-1])``; required for an
        event list.  To skip a start-up transient pass a later t0.
    criteria : ModeCriteria, optional
        Thresholds.

    Returns
    -------
    RattleMode

    Examples
    --------
    >>> ev = [ContactEvent(0.05 + 0.1 * k, 1, True, 0.01) for k in range(5)]
    >>> m = classify_rattle_mode(ev, period=0.1, t_span=(0.0, 0.5))
    >>> m.label, m.side_name
    ('single-sided', 'drive')
    """
    t, s, span = _impacts_of(source, t_span)
    return classify_impacts(t, s, period=period, t_span=span, criteria=criteria)


def classify_by_period(
    source: Solution | Sequence[ContactEvent],
    *,
    period: float,
    t_span: tuple[float, float] | None = None,
    block: int = 3,
    criteria: ModeCriteria | None = None,
) -> PeriodModes:
    """Mode of each excitation period, to see a transient settle into a steady mode.

    Period k (of the K whole periods in ``t_span``) gets the mode of the block
    of ``block`` periods starting at k; near the end the block is clamped to
    the last ``block`` periods.  With the default criteria (``min_blocks = 3``)
    and ``block = 3`` only order m = 1 is tested inside a block.

    Parameters
    ----------
    source : Solution or sequence of ContactEvent
        Contact events in time order.
    period : float
        Excitation period T [s].
    t_span : tuple of float, optional
        Window (t0, t1) [s]; default from the Solution.
    block : int
        Periods per block (>= 1).
    criteria : ModeCriteria, optional
        Thresholds.

    Returns
    -------
    PeriodModes

    Examples
    --------
    >>> ev = [ContactEvent(0.05 + 0.1 * k, 1, True, 0.01) for k in range(3)]
    >>> pm = classify_by_period(ev, period=0.1, t_span=(0.0, 0.8))
    >>> pm.labels[:3], pm.labels[-1], pm.settled_from   # block k covers periods k, k+1, k+2
    (('single-sided', 'single-sided', 'single-sided'), 'no impact', 3)
    """
    nb = _check_int("block", block, 1)
    t, s, span = _impacts_of(source, t_span)
    t0, T, K = _window(period, span)
    nb = min(nb, K)
    modes = []
    for k in range(K):
        start = min(k, K - nb)
        sub = (t0 + start * T, t0 + (start + nb) * T)
        modes.append(classify_impacts(t, s, period=T, t_span=sub, criteria=criteria))
    return PeriodModes(modes=tuple(modes), t0=t0, period=T, block=nb)

