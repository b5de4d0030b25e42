"""Prescribed driving-gear accelerations: the drive protocol of the rattle solvers.

A drive is a callable ``θ1''(t)`` [rad/s²] (vectorised) with ``max_frequency`` [rad/s],
``breakpoints(t0, t1)`` (times where it is not smooth), ``pieces(t0, t1)`` (linear pieces
``(t_a, t_b, c0, c1)`` of its non-harmonic part) and ``scalar()`` (a fast scalar evaluator).
:class:`HarmonicDrive` is a constant plus a sum of sines; :class:`PiecewiseLinearDrive` interpolates
samples.  Both are understood by the exact piecewise solver."""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from rattle._validate import check_real, float_array
from rattle.errors import ParameterError


# --------------------------------------------------------------------------- drives
@dataclass(frozen=True, eq=False)
class HarmonicDrive:
    """Driving-gear angular acceleration ``θ''(t) = offset + Σ_j A_j sin(ω_j t + φ_j)``.

    Parameters
    ----------
    amplitudes : sequence of float
        ``A_j`` [rad/s²].
    frequencies : sequence of float
        ``ω_j`` [rad/s], each > 0.
    phases : sequence of float, optional
        ``φ_j`` [rad]; zeros by default.
    offset : float, optional
        Constant part [rad/s²]; 0 by default.

    Examples
    --------
    >>> drive = HarmonicDrive(amplitudes=[325.0], frequencies=[38.8])
    >>> float(drive(0.0))
    0.0
    """

    amplitudes: Sequence[float] | np.ndarray
    frequencies: Sequence[float] | np.ndarray
    phases: Sequence[float] | np.ndarray | None = None
    offset: float = 0.0

    def __post_init__(self) -> None:
        amp = float_array("amplitudes", self.amplitudes, "rad/s²")
        freq = float_array("frequencies", self.frequencies, "rad/s")
        if freq.shape != amp.shape:
            raise ParameterError("frequencies", self.frequencies, f"same length as amplitudes ({amp.size})")
        if np.any(freq <= 0.0):
            raise ParameterError("frequencies", self.frequencies, "every value > 0 rad/s")
        if self.phases is None:
            ph = np.zeros_like(amp)
        else:
            ph = float_array("phases", self.phases, "rad")
            if ph.shape != amp.shape:
                raise ParameterError("phases", self.phases, f"same length as amplitudes ({amp.size})")
        for arr in (amp, freq, ph):
            arr.setflags(write=False)
        object.__setattr__(self, "amplitudes", amp)
        object.__setattr__(self, "frequencies", freq)
        object.__setattr__(self, "phases", ph)
        object.__setattr__(self, "offset", check_real("offset", self.offset, "rad/s²"))

    def __call__(self, t: ArrayLike) -> np.ndarray | float:
        """Driving-gear angular acceleration at ``t`` [s], in [rad/s²] (vectorised)."""
        ta = np.asarray(t, dtype=float)
        out = np.full(ta.shape, self.offset)
        for a, w, p in zip(self.amplitudes, self.frequencies, self.phases, strict=True):
            out = out + a * np.sin(w * ta + p)
        return float(out) if out.ndim == 0 else out

    @property
    def max_frequency(self) -> float:
        """Highest frequency present [rad/s] (0 for a constant drive)."""
        return float(self.frequencies.max()) if self.frequencies.size else 0.0

    def breakpoints(self, t0: float, t1: float) -> np.ndarray:
        """Times in ``(t0, t1)`` where the drive is not smooth [s] (none for a harmonic drive)."""
        return np.empty(0)

    def scaled(self, factor: float) -> HarmonicDrive:
        """The same drive multiplied by ``factor`` [-] (e.g. ``-1`` for the mirrored drive)."""
        f = check_real("factor", factor)
        return HarmonicDrive(f * self.amplitudes, self.frequencies, self.phases, f * self.offset)

    def pieces(self, t0: float, t1: float) -> list[tuple[float, float, float, float]]:
        """Polynomial part on ``[t0, t1]`` as ``(t_a, t_b, c0, c1)``, value ``c0 + c1 (t - t_a)``."""
        return [(t0, t1, self.offset, 0.0)]

    def scalar(self) -> Callable[[float], float]:
        """A fast scalar evaluator (pure Python ``math``) of the drive."""
        terms = [
            (float(a), float(w), float(p))
            for a, w, p in zip(self.amplitudes, self.frequencies, self.phases, strict=True)
        ]
        off = self.offset
        sin = math.sin
        if len(terms) == 1:
            a0, w0, p0 = terms[0]
            return lambda t: off + a0 * sin(w0 * t + p0)
        return lambda t: off + sum(a * sin(w * t + p) for a, w, p in terms)


@dataclass(frozen=True, eq=False)
class PiecewiseLinearDrive:
    """Driving-gear angular acceleration interpolated linearly between knots.

    Outside ``[times[0], times[-1]]`` the end values are held constant.

    Parameters
    ----------
    times : sequence of float
        Knot times [s], strictly increasing, at least two.
    values : sequence of float
        ``θ''`` at the knots [rad/s²].

    Examples
    --------
    >>> drive = PiecewiseLinearDrive(times=[0.0, 0.01, 0.02], values=[0.0, 500.0, -500.0])
    >>> float(drive(0.005))
    250.0
    """

    times: Sequence[float] | np.ndarray
    values: Sequence[float] | np.ndarray
    amplitudes: np.ndarray = field(init=False, repr=False)
    frequencies: np.ndarray = field(init=False, repr=False)
    phases: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        ts = float_array("times", self.times, "s")
        vs = float_array("values", self.values, "rad/s²")
        if ts.size < 2:
            raise ParameterError("times", self.times, "at least two knots")
        if vs.shape != ts.shape:
            raise ParameterError("values", self.values, f"same length as times ({ts.size})")
        if np.any(np.diff(ts) <= 0.0):
            raise ParameterError("times", self.times, "strictly increasing [s]")
        for arr in (ts, vs):
            arr.setflags(write=False)
        object.__setattr__(self, "times", ts)
        object.__setattr__(self, "values", vs)
        empty = np.empty(0)
        empty.setflags(write=False)
        object.__setattr__(self, "amplitudes", empty)
        object.__setattr__(self, "frequencies", empty)
        object.__setattr__(self, "phases", empty)

    def __call__(self, t: ArrayLike) -> np.ndarray | float:
        """Driving-gear angular acceleration at ``t`` [s], in [rad/s²] (vectorised)."""
        out = np.interp(np.asarray(t, dtype=float), self.times, self.values)
        return float(out) if np.ndim(out) == 0 else out

    @property
    def max_frequency(self) -> float:
        """Highest frequency present [rad/s]: 0 (no harmonic part)."""
        return 0.0

    @property
    def offset(self) -> float:
        """Not used for a piecewise-linear drive (kept for a uniform interface) [rad/s²]."""
        return 0.0

    def breakpoints(self, t0: float, t1: float) -> np.ndarray:
        """Knots strictly inside ``(t0, t1)`` [s], where ``θ''`` has a kink."""
        ts = self.times
        return ts[(ts > t0) & (ts < t1)].copy()

    def scaled(self, factor: float) -> PiecewiseLinearDrive:
        """The same drive multiplied by ``factor`` [-]."""
        f = check_real("factor", factor)
        return PiecewiseLinearDrive(self.times, f * self.values)

    def pieces(self, t0: float, t1: float) -> list[tuple[float, float, float, float]]:
        """Linear pieces covering ``[t0, t1]`` as ``(t_a, t_b, c0, c1)``, value ``c0 + c1 (t - t_a)``."""
        edges = np.concatenate(([t0], self.breakpoints(t0, t1), [t1]))
        out = []
        ts, vs = self.times, self.values
        for ta, tb in itertools.pairwise(edges):
            tm = 0.5 * (ta + tb)
            j = int(np.searchsorted(ts, tm)) - 1
            if j < 0 or j >= ts.size - 1:  # constant hold outside the knots
                out.append((float(ta), float(tb), float(np.interp(tm, ts, vs)), 0.0))
            else:
                slope = (vs[j + 1] - vs[j]) / (ts[j + 1] - ts[j])
                out.append((float(ta), float(tb), float(vs[j] + slope * (ta - ts[j])), float(slope)))
        return out

    def scalar(self) -> Callable[[float], float]:
        """A scalar evaluator of the drive."""
        ts, vs = self.times, self.values
        return lambda t: float(np.interp(t, ts, vs))


def as_drive(driving_acceleration: Any) -> Callable[[Any], Any]:
    if not callable(driving_acceleration):
        raise ParameterError("driving_acceleration", driving_acceleration, "a callable θ''(t) [rad/s²]")
    return driving_acceleration

