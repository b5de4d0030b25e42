"""Closed-form segment model of the exact rattle solver: coefficients, dense output, the Solution.

:func:`build_exact_model` turns a :class:`~rattle.models.pair.RattlePair` and a drive into the constants
of the piecewise closed form of :mod:`rattle.solvers.exact` (decay ``σ``, ``ω_n²``, ``ω_d``, the harmonic
particular solutions ``G_j H_j`` and the curvature bounds the certified searches use);
:func:`dense_segments` evaluates the stored segments at any output times (vectorised), and
:func:`exact_solution` assembles the :class:`~rattle.solution.Solution` of the contract of
:mod:`rattle.solvers.base`.  A segment is ``(t_start, region, c0, c1, c2, c3)``: free flight
``(q0 [m], v0 [m/s], a0 [m/s²], a1 [m/s³])``, contact ``(α, β, p0, p1)`` with
``x = q - r b = e^{-στ}(α cos ω_d τ + β sin ω_d τ) + p0 + p1 τ + Σ_j G_j Im(H_j e^{iθ_j(t)})``.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from rattle.components.drives import HarmonicDrive, PiecewiseLinearDrive
from rattle.conventions import FREE
from rattle.errors import ParameterError
from rattle.models.pair import RattlePair
from rattle.solution import ContactEvent, Solution
from rattle.solvers.base import contract_stats


@dataclass(frozen=True)
class ExactModel:
    """Constants of the closed form of one pair under one drive (SI units; see :func:`build_exact_model`)."""

    b: float
    sigma: float
    wn2: float
    wd: float
    k: float
    c: float
    harm: tuple[tuple[float, float, float], ...]  # (G [m/s²], w [rad/s], phi [rad])
    hp: tuple[tuple[float, float], ...]  # (G Re H, G Im H) [m]
    mp: float  # bound of |x_p''| of the harmonic particular solution [m/s²]
    mp3: float  # bound of |x_p'''| of the harmonic particular solution [m/s³]
    gsum: float  # Σ|G_j| [m/s²]
    gsum3: float  # Σ|G_j| ω_j [m/s³]
    t_fast: float  # fastest time scale [s]


def build_exact_model(pair: RattlePair, drive: HarmonicDrive | PiecewiseLinearDrive) -> ExactModel:
    """The closed-form constants of ``pair`` under ``drive``.

    Raises
    ------
    ParameterError
        Overdamped contact (``ζ >= 1``), or a drive frequency at the undamped contact resonance.
    """
    m = pair.effective_mass
    k = float(pair.stiffness)
    c = pair.damping
    sigma = c / (2.0 * m)
    wn2 = k / m
    if sigma * sigma >= wn2:
        raise ParameterError("pair.damping_ratio", pair.zeta, "< 1 (the exact solver handles underdamped contact only)")
    wd = math.sqrt(wn2 - sigma * sigma)
    r1 = pair.base_radius_driving
    harm, hp = [], []
    mp = mp3 = 0.0
    for a, w, p in zip(drive.amplitudes, drive.frequencies, drive.phases, strict=True):
        g = r1 * float(a)
        if g == 0.0:
            continue
        w = float(w)
        den = complex(wn2 - w * w, 2.0 * sigma * w)
        if abs(den) <= 1e-12 * wn2:  # undamped resonance: no bounded particular solution
            raise ParameterError("drive.frequencies", w, "not equal to the undamped contact natural frequency")
        h = 1.0 / den
        harm.append((g, w, float(p)))
        hp.append((g * h.real, g * h.imag))
        mp += abs(g) * abs(h) * w * w
        mp3 += abs(g) * abs(h) * w * w * w
    gsum = sum(abs(g) for g, _, _ in harm)
    gsum3 = sum(abs(g) * w for g, w, _ in harm)
    wmax = max([math.sqrt(wn2)] + [w for _, w, _ in harm])
    return ExactModel(
        pair.half_backlash, sigma, wn2, wd, k, c, tuple(harm), tuple(hp), mp, mp3, gsum, gsum3, 1.0 / wmax
    )



# ------------------------------------------------------------------------------------ switch rules
#: :func:`switch_region` when the normal velocity is zero: the drive decides (the caller's rule).
UNDECIDED = 2


def switch_region(side: int, w: float, b: float) -> int:
    """Region entered at a switch on the flank ``q = side·b`` with normal velocity ``w = side·q'`` [m/s].

    ``side`` (into contact) for ``w > 0``; for ``w < 0`` free flight, or the other flank when ``b = 0``;
    :data:`UNDECIDED` for ``w = 0``.  The rule of both switch loops of :mod:`rattle.solvers.exact` (plain
    Python, and compiled in ``rattle.solvers._exact_kernel``).
    """
    if w > 0.0:
        return side
    if w < 0.0:
        return FREE if b > 0.0 else -side
    return UNDECIDED


def entry_state(new: int, side: int, v: float) -> tuple[float, int]:
    """Velocity [m/s] and start flank of the segment that begins at a switch on ``side`` into ``new``.

    A velocity that points out of the new region (round-off at grazing) becomes 0; the start flank is the
    boundary the free flight leaves (0 upper, 1 lower), 0 in contact.
    """
    if new == FREE:
        if side * v > 0.0:
            v = 0.0
        return v, (0 if side == 1 else 1)
    if new * v < 0.0:
        v = 0.0
    return v, 0


def _event_maker() -> Callable[[list[tuple[float, int, bool, float]]], list[ContactEvent]]:
    """Build :class:`~rattle.solution.ContactEvent` objects from ``(t, side, entered, velocity)`` tuples.

    The frozen-dataclass ``__init__`` costs ~0.6 µs per event (one ``object.__setattr__`` per
    field), a noticeable share of a fast run.  When the class is a plain frozen dataclass with
    exactly these four fields plus defaulted ones, no ``__post_init__`` and no slots, the instance
    dict is filled directly, which gives an identical object (checked here once against the
    constructor); otherwise the constructor is used.
    """

    def slow(raw: list[tuple[float, int, bool, float]]) -> list[ContactEvent]:
        return [ContactEvent(*e) for e in raw]

    cls = ContactEvent
    try:
        fields = dataclasses.fields(cls)
    except TypeError:
        return slow
    names = tuple(f.name for f in fields)
    defaults = {f.name: f.default for f in fields[4:]}
    if (
        names[:4] != ("t", "side", "entered", "velocity")
        or any(f.default is dataclasses.MISSING for f in fields[4:])
        or hasattr(cls, "__post_init__")
        or "__slots__" in vars(cls)
    ):
        return slow
    new, setattr_ = object.__new__, object.__setattr__

    def fast(raw: list[tuple[float, int, bool, float]]) -> list[ContactEvent]:
        out = []
        add = out.append
        for t, side, entered, velocity in raw:
            obj = new(cls)
            setattr_(obj, "__dict__", {"t": t, "side": side, "entered": entered, "velocity": velocity, **defaults})
            add(obj)
        return out

    sample = [(0.5, -1, False, -0.25)]
    try:
        ok = fast(sample) == slow(sample) and repr(fast(sample)) == repr(slow(sample))
    except Exception:
        ok = False
    return fast if ok else slow


#: Build ContactEvent objects from ``(t, side, entered, velocity)`` tuples (fast, identical objects).
make_events = _event_maker()



def exact_solution(
    pair: RattlePair,
    drive: HarmonicDrive | PiecewiseLinearDrive,
    mod: ExactModel,
    seg_t: np.ndarray,
    seg_r: np.ndarray,
    seg_c: np.ndarray,
    ev_raw: list[tuple[float, int, bool, float]],
    t_end: float,
    te: np.ndarray | None,
    wall0: float,
) -> Solution:
    """Dense output at ``te`` (default: the switch grid) and the :class:`Solution` (contract of
    :mod:`rattle.solvers.base`: ``n_segments`` closed-form segments, ``method`` "exact")."""
    b = mod.b
    r1 = pair.base_radius_driving
    a_drag = pair.drag_acceleration
    events = make_events(ev_raw)
    if te is None:
        tt = np.append(seg_t, t_end)
        tt = tt[np.concatenate(([True], np.diff(tt) > 0))]
    else:
        tt = te
    q, v, reg, con, sins = dense_segments(mod, seg_t, seg_r, seg_c, tt)
    amps = [a for a in drive.amplitudes if a != 0.0]
    if isinstance(drive, HarmonicDrive) and len(amps) == len(sins):  # the same sines as drive(tt)
        a_drv = np.full(tt.shape, drive.offset)
        for a, s in zip(amps, sins, strict=True):
            a_drv = a_drv + a * s
    else:
        a_drv = np.asarray(drive(tt), dtype=float) * np.ones_like(tt)
    uu = r1 * a_drv + a_drag
    f = np.zeros_like(tt)
    if con.size:
        f[con] = mod.k * (q[con] - reg[con] * b) + mod.c * v[con]
    y = np.column_stack((q, v))
    stats = contract_stats({}, "exact", len(events), int(seg_t.size), wall0)
    extras = {"force": f, "drive": uu, "driving_acceleration": a_drv, "region": reg}
    return Solution(tt, y, tuple(events), solver="exact", stats=stats, extras=extras)



def dense_segments(
    mod: ExactModel, seg_t: np.ndarray, seg_r: np.ndarray, seg_c: np.ndarray, tt: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, list[np.ndarray]]:
    """Evaluate the stored closed forms at ``tt`` (vectorised over samples).

    Returns ``q``, ``q'``, the region at each sample, the indices of the contact
    samples and ``sin(ω_j t + φ_j)`` for every harmonic of ``mod`` (reused for the
    drive output).  The free-flight formula is evaluated at every sample and then
    overwritten at the (few) contact samples.
    """
    n, n_t = seg_t.size, tt.size
    # segment of each sample: the last one starting at or before it (both sorted)
    first = np.searchsorted(tt, seg_t, side="left")
    counts = np.empty_like(first)
    counts[:-1] = first[1:] - first[:-1]
    counts[-1] = n_t - first[-1]
    counts[0] += first[0]  # samples before the first segment start belong to it
    idx = np.repeat(np.arange(n), counts)
    ts = seg_t.take(idx)
    tau = tt - ts
    reg = seg_r.take(idx)
    q0, v0, a0 = seg_c[:, 0].take(idx), seg_c[:, 1].take(idx), seg_c[:, 2].take(idx)
    con = np.flatnonzero(reg)
    has_a1 = bool(seg_c[:, 3].any())
    if has_a1:
        a1 = np.where(reg == FREE, seg_c[:, 3].take(idx), 0.0)
        q = q0 + tau * (v0 + tau * (0.5 * a0 + tau * a1 / 6.0))
        v = v0 + tau * (a0 + 0.5 * a1 * tau)
    else:
        q = q0 + tau * (v0 + (0.5 * a0) * tau)
        v = v0 + a0 * tau
    sins = []
    for g, w, p in mod.harm:
        th = w * tt + p
        s, c = np.sin(th), np.cos(th)
        sins.append(s)
        th0 = w * seg_t + p
        s0, c0 = np.sin(th0).take(idx), np.cos(th0).take(idx)
        q -= g / (w * w) * ((s - s0) - (w * tau) * c0)
        v -= g / w * (c - c0)
    if con.size:
        tc, sg = tau[con], reg[con]
        lam = complex(-mod.sigma, mod.wd)
        z = (q0[con] - 1j * v0[con]) * np.exp(lam * tc)  # (α - iβ) e^{λτ}
        x = z.real + a0[con]
        xv = (z * lam).real
        if has_a1:
            p1 = seg_c[idx[con], 3]
            x += p1 * tc
            xv += p1
        for (_, w, _p), (ghr, ghi), s in zip(mod.harm, mod.hp, sins, strict=True):
            ez = complex(ghi, -ghr) * (np.cos(w * tt[con] + _p) + 1j * s[con])
            x += ez.real
            xv -= w * ez.imag
        q[con] = x + sg * mod.b
        v[con] = xv
    return q, v, reg, con, sins

