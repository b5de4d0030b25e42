"""Closed-form solution of the piecewise-linear oscillator inside one contact region, and switch location.

In region ``r`` the equation ``m x'' + C_r x' + K_r x = F0_r + F_a cos(Ω t + φ)`` is solved as
``z(t) = E(t - t_a) (z_a - p(t_a)) + p(t)``: particular part ``p`` (constant, ramp or parabola plus one
harmonic ``Re(H e^{iΩt})``, ``H = F_a e^{iφ}/(K_r - m Ω² + i C_r Ω)``) and matrix exponential
``E(τ) = e^{sτ} [cosh(qτ) I + sinh(qτ)/q (A_r - s I)]``, ``s = -C_r/(2m)``, ``q² = s² - K_r/m``
(trigonometric for ``q² < 0``, ``τ`` for ``q² = 0``; overflow-safe exponentials for the overdamped case).

Switch search: ``x, x', x''`` on a grid of ``π/(8 ω)`` (``ω`` the fastest frequency of the segment), in chunks;
a grid interval is examined when ``g = ±(x - level)`` changes sign, when ``x'`` turns the orbit back toward the
boundary, or when ``x''`` changes sign with the boundary within reach; it is split at the zero of ``x''``
(then ``x'`` is monotone) and at the zeros of ``x'`` (then ``g`` is monotone), and the first root of ``g`` is
bracketed by Brent's method.  Units: those of the problem.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np
from scipy.optimize import brentq

from .problem import PWLProblem

__all__: list[str] = []

_N_CHUNK = 48
_RES = 8.0  # grid points per half period of the fastest oscillation


@dataclass(frozen=True)
class _Region:
    r: int
    m: float
    s: float
    k_m: float  # K_r / m
    kind: int  # +1 hyperbolic, -1 trigonometric, 0 degenerate (q = 0)
    q: float
    poly: int  # 0: constant (K_r > 0), 1: ramp (K_r = 0, C_r > 0), 2: parabola (K_r = C_r = 0)
    P: float
    hr: float  # Re and Im of the harmonic amplitude H = F_a e^{iφ} / (K_r - m Ω² + i C_r Ω)
    hi: float
    w: float  # Ω
    f0_m: float  # F0_r / m
    fa_m: float  # F_a / m
    phase: float
    c_m: float  # C_r / m
    h_scan: float
    boundaries: tuple[tuple[float, float, int], ...]  # (level, sign, next region): g = sign (x - level) > 0 inside


@lru_cache(maxsize=256)
def regions(p: PWLProblem) -> dict[int, _Region]:
    out = {}
    b = p.half_backlash
    for r in (-1, 0, 1):
        C, K, F0 = p.region_coefficients(r)
        m = p.mass
        s = -C / (2.0 * m)
        q2 = s * s - K / m
        kind = 1 if q2 > 0.0 else (-1 if q2 < 0.0 else 0)
        q = math.sqrt(abs(q2))
        if K > 0.0:
            poly, P = 0, F0 / K
        elif C > 0.0:
            poly, P = 1, F0 / C
        else:
            poly, P = 2, F0 / (2.0 * m)
        H = p.amplitude * complex(math.cos(p.phase), math.sin(p.phase)) / complex(K - m * p.frequency**2,
                                                                                  C * p.frequency)
        w_fast = max(p.frequency, q if kind == -1 else 0.0, (abs(s) + q) if kind == 1 else 0.0, 1e-300)
        if b == 0.0:
            bd: tuple[tuple[float, float, int], ...] = ()
        elif r == 1:
            bd = ((b, 1.0, 0),)
        elif r == -1:
            bd = ((-b, -1.0, 0),)
        else:
            bd = ((b, -1.0, 1), (-b, 1.0, -1))
        out[r] = _Region(r, m, s, K / m, kind, q, poly, P, H.real, H.imag, p.frequency, F0 / m, p.amplitude / m,
                         p.phase, C / m, math.pi / (_RES * w_fast), bd)
    return out


def _particular(R: _Region, t: Any, tau: Any, xp: Any = math) -> tuple[Any, Any]:
    """Particular solution ``(x_p, x_p')`` at ``t`` (``tau`` into the segment); ``xp``: ``math`` for
    floats, ``numpy`` for arrays."""
    c, s = xp.cos(R.w * t), xp.sin(R.w * t)
    x = R.hr * c - R.hi * s
    v = -R.w * (R.hr * s + R.hi * c)
    if R.poly == 0:
        x = x + R.P
    elif R.poly == 1:
        x = x + R.P * tau
        v = v + R.P
    else:
        x = x + R.P * tau * tau
        v = v + 2.0 * R.P * tau
    return x, v


def _ecs(R: _Region, tau: Any, xp: Any = math) -> tuple[Any, Any]:
    """``(e^{sτ} c(τ), e^{sτ} sn(τ))`` with ``c = cosh qτ`` and ``sn = sinh(qτ)/q`` (or their trig/limit forms);
    ``xp``: ``math`` for a float ``tau``, ``numpy`` for an array."""
    if R.kind == -1:
        e = xp.exp(R.s * tau)
        return e * xp.cos(R.q * tau), e * xp.sin(R.q * tau) / R.q
    if R.kind == 0:
        e = xp.exp(R.s * tau)
        return e, e * tau
    ep, em = xp.exp((R.s + R.q) * tau), xp.exp((R.s - R.q) * tau)
    if xp is math:
        esn = (ep - em) / (2.0 * R.q) if R.q * tau > 0.5 else math.exp(R.s * tau) * math.sinh(R.q * tau) / R.q
    else:
        esn = np.where(R.q * tau > 0.5, (ep - em) / (2.0 * R.q), np.exp(R.s * tau) * np.sinh(R.q * tau) / R.q)
    return 0.5 * (ep + em), esn


def transition(R: _Region, tau: float) -> np.ndarray:
    ec, esn = _ecs(R, tau)
    return np.array([[ec - R.s * esn, esn], [-R.k_m * esn, ec + R.s * esn]])


class Segment:
    """The closed-form solution in one region from ``(t_a, z_a)``."""

    __slots__ = ("R", "ta", "y0", "y1")

    def __init__(self, R: _Region, ta: float, xa: float, va: float):
        px, pv = _particular(R, ta, 0.0)
        self.R, self.ta, self.y0, self.y1 = R, ta, xa - px, va - pv

    def at(self, tau: float) -> tuple[float, float]:
        R = self.R
        ec, esn = _ecs(R, tau)
        px, pv = _particular(R, self.ta + tau, tau)
        return (ec * self.y0 + esn * (self.y1 - R.s * self.y0) + px,
                ec * self.y1 + esn * (R.s * self.y1 - R.k_m * self.y0) + pv)

    def acc(self, tau: float) -> float:
        R = self.R
        x, v = self.at(tau)
        return R.f0_m + R.fa_m * math.cos(R.w * (self.ta + tau) + R.phase) - R.c_m * v - R.k_m * x

    def acc_arr(self, tau: np.ndarray, x: np.ndarray, v: np.ndarray) -> np.ndarray:
        R = self.R
        return R.f0_m + R.fa_m * np.cos(R.w * (self.ta + tau) + R.phase) - R.c_m * v - R.k_m * x

    def at_arr(self, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        R = self.R
        ec, esn = _ecs(R, tau, np)
        px, pv = _particular(R, self.ta + tau, tau, np)
        return (ec * self.y0 + esn * (self.y1 - R.s * self.y0) + px,
                ec * self.y1 + esn * (R.s * self.y1 - R.k_m * self.y0) + pv)


def _zero(f, lo: float, hi: float, xtol: float) -> float:
    return brentq(f, lo, hi, xtol=xtol, rtol=4 * np.finfo(float).eps)


def _refine(seg: Segment, level: float, sgn: float, T: np.ndarray, start: bool, xtol: float,
            near: list[tuple[float, float, float]]) -> float | None:
    """First root of ``g = sgn (x - level)`` in ``[T[0], T[1]]``, with ``g(T[0]) >= 0``.

    The interval is split at a zero of ``x''`` (then ``x'`` is monotone on each piece) and at the zeros of
    ``x'`` (then ``g`` is monotone on each piece), so two switches inside one grid interval are found.
    """
    lo, hi = float(T[0]), float(T[1])
    acc = seg.acc
    cuts = [lo, hi]
    if acc(lo) * acc(hi) < 0.0:
        cuts.insert(1, _zero(acc, lo, hi, xtol))
    pts = [cuts[0]]
    for a, c in itertools.pairwise(cuts):
        va, vc = seg.at(a)[1], seg.at(c)[1]
        if va * vc < 0.0:
            m = _zero(lambda tt: seg.at(tt)[1], a, c, xtol)
            pts.append(m)
            if sgn * va < 0.0:  # a local minimum of g: how close the orbit came to the boundary
                near.append((seg.ta + m, sgn * (seg.at(m)[0] - level), level))
        pts.append(c)
    g = [sgn * (seg.at(t)[0] - level) for t in pts]
    if start:
        g[0] = max(g[0], 0.0)
    for i in range(len(pts) - 1):
        if g[i] >= 0.0 and g[i + 1] < 0.0:
            if g[i] == 0.0 and i == 0 and start:
                continue  # starts on the boundary moving out: a grazing start, not a switch
            return _zero(lambda tt: sgn * (seg.at(tt)[0] - level), pts[i], pts[i + 1], xtol)
    return None


def next_switch(seg: Segment, tau_max: float, xtol: float,
                 near: list[tuple[float, float, float]]) -> tuple[float, float, int] | None:
    """``(τ, level, next region)`` of the first switch within ``(0, tau_max]``, or None."""
    R = seg.R
    if not R.boundaries:
        return None
    h = R.h_scan
    t_prev = 0.0
    x_prev, v_prev = seg.at(0.0)
    a_prev = seg.acc(0.0)
    first = True
    while t_prev < tau_max:
        taus = np.minimum(t_prev + h * np.arange(1, _N_CHUNK + 1), tau_max)
        taus = taus[np.concatenate(([True], taus[1:] > taus[:-1]))]
        xs, vs = seg.at_arr(taus)
        T = np.concatenate(([t_prev], taus))
        X = np.concatenate(([x_prev], xs))
        V = np.concatenate(([v_prev], vs))
        A = np.concatenate(([a_prev], seg.acc_arr(taus, xs, vs)))
        # a sign change of x'' can hide two extrema of x inside one grid interval; only worth a look when
        # the orbit is within reach of a boundary there (generous bound |Δx| <= 2 h (|v| + h |a|))
        dt = np.diff(T)
        reach = 2.0 * dt * (np.maximum(np.abs(V[:-1]), np.abs(V[1:])) + dt * np.maximum(np.abs(A[:-1]), np.abs(A[1:])))
        a_flip = A[:-1] * A[1:] < 0.0
        best = None
        for level, sgn, nxt in R.boundaries:
            g = sgn * (X - level)
            gd = sgn * V
            if first:
                g[0] = max(g[0], 0.0)
            close = np.minimum(g[:-1], g[1:]) <= reach
            cand = np.flatnonzero((g[1:] < 0.0) | ((gd[:-1] < 0.0) & (gd[1:] > 0.0)) | (a_flip & close))
            for j in cand:
                if best is not None and T[j] > best[0]:
                    break
                root = _refine(seg, level, sgn, T[j:j + 2], first and j == 0, xtol, near)
                if root is not None:
                    if best is None or root < best[0]:
                        best = (root, level, nxt)
                    break
        if best is not None:
            return best
        t_prev, x_prev, v_prev, a_prev, first = float(T[-1]), float(X[-1]), float(V[-1]), float(A[-1]), False
    return None
