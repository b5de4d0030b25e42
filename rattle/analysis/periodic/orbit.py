"""A periodic orbit of the piecewise-linear oscillator: state, Floquet multipliers, amplitudes, regime.

An :class:`Orbit` is built from a point ``z0`` of the stroboscopic section ``t = t0`` by one exact pass of the
flow (:func:`rattle.analysis.periodic.flow.period_map`) over ``N`` excitation periods; everything else (multipliers,
extrema, RMS, impacts, regime, how close the orbit comes to grazing) is derived from that pass.

Regimes (Kahraman & Singh 1990, Comparin & Singh 1989): ``"no_impact"`` (stays in contact on one side),
``"single_sided"`` (contact on one side and free flight), ``"double_sided"`` (both sides),
``"free"`` (never in contact), ``"linear"`` (no backlash, ``b = 0``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.optimize import brentq

from rattle.solution import ContactEvent

from .flow import period_map
from .problem import PWLProblem
from .segments import Segment, regions

__all__ = ["REGIMES", "Orbit", "make_orbit", "regime_of"]

#: Names of the response regimes, in order of "violence".
REGIMES = ("linear", "no_impact", "free", "single_sided", "double_sided")

_GL_X, _GL_W = np.polynomial.legendre.leggauss(8)


def regime_of(regions: set[int], half_backlash: float) -> str:
    """Regime name of an orbit that visits ``regions`` (subset of {-1, 0, 1})."""
    if half_backlash == 0.0:
        return "linear"
    if regions in ({1}, {-1}):
        return "no_impact"
    if regions == {0}:
        return "free"
    if -1 in regions and 1 in regions:
        return "double_sided"
    return "single_sided"


@dataclass(frozen=True, eq=False)
class Orbit:
    """A (numerically) periodic orbit of period ``n_periods · T``.

    Attributes
    ----------
    problem : PWLProblem
        The model (its parameter values are those of this orbit).
    z0 : ndarray, shape (2,)
        State ``(x, x')`` at the section ``t = t0`` [m, m/s].
    n_periods : int
        Number ``N`` of excitation periods in one period of the orbit.
    t0 : float
        Section time [s].
    monodromy : ndarray, shape (2, 2)
        ``∂z(t0 + N T)/∂z(t0)`` with saltation matrices.
    multipliers : ndarray of complex, shape (2,)
        Floquet multipliers, by decreasing modulus.
    residual : float
        ``max |P(z0) - z0| / state_scale`` [-] of the returned point.
    events : tuple of rattle.ContactEvent
        Switches over one orbit period.
    x_max, x_min, x_rms : float
        Largest, smallest and RMS displacement over the orbit [m] (extrema exact, RMS by Gauss quadrature).
    x_mean : float
        Mean displacement [m].
    regime : str
        One of :data:`REGIMES`.
    impacts : tuple of int
        Contact entries ``(drive side, coast side)`` per orbit period.
    graze_margin : float
        Distance to grazing [-]: the smallest of (a) the gap to the boundary of an extremum of ``x`` that did
        not cross it, over ``L``, and (b) ``|x'|`` at a switch, over ``L ω_ref``.  Zero at a grazing.
    trace_integral : float
        ``∫ tr(∂F/∂z) dt`` over the orbit [-]; Liouville: ``det monodromy = exp(trace_integral)``.
    info : dict
        How it was found: ``strategy``, ``iterations``, ``residual_history``, ...
    """

    problem: PWLProblem
    z0: np.ndarray
    n_periods: int
    t0: float
    monodromy: np.ndarray
    multipliers: np.ndarray
    residual: float
    events: tuple[ContactEvent, ...]
    x_max: float
    x_min: float
    x_rms: float
    x_mean: float
    regime: str
    impacts: tuple[int, int]
    graze_margin: float
    trace_integral: float
    segments: tuple[tuple[float, int, float, float, float], ...] = field(repr=False, default=())
    info: dict[str, Any] = field(default_factory=dict, repr=False)

    @property
    def period(self) -> float:
        """Orbit period ``N T`` [s]."""
        return self.n_periods * self.problem.period

    @property
    def spectral_radius(self) -> float:
        """Largest multiplier modulus ``max |μ|`` [-]."""
        return float(np.abs(self.multipliers).max())

    @property
    def stable(self) -> bool:
        """True if every Floquet multiplier lies strictly inside the unit circle."""
        return self.spectral_radius < 1.0

    @property
    def amplitude(self) -> float:
        """Half peak-to-peak displacement ``(x_max - x_min)/2`` [m]."""
        return 0.5 * (self.x_max - self.x_min)

    @property
    def n_impacts(self) -> int:
        """Impacts (contact entries, both sides) per orbit period."""
        return self.impacts[0] + self.impacts[1]

    def sample(self, n: int = 512) -> tuple[np.ndarray, np.ndarray]:
        """``n`` equispaced times over ``[t0, t0 + N T)`` [s] and the states there, shape (n, 2) [m, m/s]."""
        t = self.t0 + self.period * np.arange(n) / n
        return t, states_at(self.problem, self.segments, t)

    def minimal_periods(self, tol: float = 1e-7) -> int:
        """Smallest ``d`` dividing ``N`` with ``|P_d(z0) - z0| < tol`` (scaled): the true period in units of T."""
        sc = self.problem.state_scale
        for d in range(1, self.n_periods):
            if self.n_periods % d == 0:
                z = period_map(self.problem, self.z0, d, self.t0, monodromy=False).z
                if np.max(np.abs(z - self.z0) / sc) < tol:
                    return d
        return self.n_periods


def states_at(problem: PWLProblem, segments: tuple[tuple[float, int, float, float, float], ...],
              t: np.ndarray) -> np.ndarray:
    """States ``(x, x')`` at times ``t`` inside the span of ``segments`` (from :class:`.FlowResult`)."""
    regs = regions(problem)
    t = np.asarray(t, dtype=float)
    out = np.empty((t.size, 2))
    starts = np.array([s[0] for s in segments])
    idx = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(segments) - 1)
    for k in np.unique(idx):
        ta, r, xa, va, _ = segments[k]
        sel = idx == k
        x, v = Segment(regs[r], ta, xa, va).at_arr(t[sel] - ta)
        out[sel, 0], out[sel, 1] = x, v
    return out


def _segment_metrics(problem: PWLProblem, seg_data: tuple[float, int, float, float, float]
                     ) -> tuple[float, float, float, float]:
    """``(max x, min x, ∫x dt, ∫x² dt)`` over one segment."""
    ta, r, xa, va, tb = seg_data
    R = regions(problem)[r]
    seg = Segment(R, ta, xa, va)
    L = tb - ta
    if L <= 0.0:
        return xa, xa, 0.0, 0.0
    n = max(2, math.ceil(L / R.h_scan))
    edges = np.linspace(0.0, L, n + 1)
    xs, vs = seg.at_arr(edges)
    ext = [float(xs[0]), float(xs[-1])]
    for j in np.flatnonzero(vs[:-1] * vs[1:] < 0.0):
        m = brentq(lambda tt: seg.at(tt)[1], edges[j], edges[j + 1], xtol=1e-15 * max(L, 1e-300))
        ext.append(seg.at(m)[0])
    h = np.diff(edges)
    tq = (edges[:-1, None] + 0.5 * h[:, None] * (_GL_X[None, :] + 1.0)).ravel()
    wq = (0.5 * h[:, None] * _GL_W[None, :]).ravel()
    xq, _ = seg.at_arr(tq)
    return max(ext), min(ext), float(wq @ xq), float(wq @ (xq * xq))


def make_orbit(problem: PWLProblem, z0: np.ndarray, n_periods: int = 1, t0: float = 0.0,
               info: dict[str, Any] | None = None) -> Orbit:
    """Build an :class:`Orbit` from a section point ``z0`` (one exact pass of the flow, metrics included)."""
    z0 = np.asarray(z0, dtype=float).copy()
    res = period_map(problem, z0, n_periods, t0, monodromy=True)
    sc = problem.state_scale
    resid = float(np.max(np.abs(res.z - z0) / sc))
    mu = np.linalg.eigvals(res.monodromy)
    mu = mu[np.argsort(-np.abs(mu), kind="stable")]
    mx, mn, s1, s2 = -math.inf, math.inf, 0.0, 0.0
    regions = set()
    for sd in res.segments:
        a, b, i1, i2 = _segment_metrics(problem, sd)
        mx, mn, s1, s2 = max(mx, a), min(mn, b), s1 + i1, s2 + i2
        if sd[4] > sd[0]:
            regions.add(sd[1])
    Tn = n_periods * problem.period
    drive = sum(1 for e in res.events if e.entered and e.side == 1)
    coast = sum(1 for e in res.events if e.entered and e.side == -1)
    gaps = [g / sc[0] for _, g, _ in res.near_misses]
    gaps += [abs(e.velocity) / sc[1] for e in res.events]
    z0.setflags(write=False)
    return Orbit(problem=problem, z0=z0, n_periods=n_periods, t0=t0, monodromy=res.monodromy, multipliers=mu,
                 residual=resid, events=tuple(res.events), x_max=mx, x_min=mn, x_rms=math.sqrt(max(s2 / Tn, 0.0)),
                 x_mean=s1 / Tn, regime=regime_of(regions, problem.half_backlash), impacts=(drive, coast),
                 graze_margin=min(gaps) if gaps else math.inf, trace_integral=res.trace_integral,
                 segments=tuple(res.segments), info=dict(info or {}))
