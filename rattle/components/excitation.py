"""Engine excitation torque: a mean plus harmonic firing orders.

.. math::

    \\tau(t) = \\tau_m + \\sum_j A_j \\sin(\\omega_j t + \\phi_j)

The thesis drives every simulation with one order,
``tau(t) = 150 + 40 sin(38.8 t)`` N·m (Zhao 2002, eq 4.12).  A four-stroke
four-cylinder engine fires twice per crankshaft revolution, so its dominant
order is the 2nd (Zhao 2002, §2.2.1): one engine revolution spans two
excitation periods, and the crankshaft speed implied by a firing frequency
``omega`` is ``omega / 2`` [rad/s].
"""


from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from rattle._validate import check_nonnegative, check_positive, check_real
from rattle.errors import ParameterError

#: Dominant excitation order of a four-stroke in-line four-cylinder engine
#: (firing pulses per crankshaft revolution).
FIRING_ORDER_I4 = 2


@dataclass(frozen=True)
class EngineTorque:
    """Mean engine torque plus harmonic fluctuation.

    Parameters
    ----------
    mean : float
        Mean torque tau_m [N·m].
    amplitudes : tuple of float
        Amplitudes A_j of the harmonic components [N·m], each >= 0.
    frequencies : tuple of float
        Circular frequencies omega_j [rad/s], each > 0.
    phases : tuple of float, optional
        Phases phi_j [rad]; zeros by default.

    Examples
    --------
    >>> tau = EngineTorque.thesis()
    >>> float(tau.torque(0.0))
    150.0
    """

    mean: float
    amplitudes: tuple[float, ...] = ()
    frequencies: tuple[float, ...] = ()
    phases: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        for name in ("amplitudes", "frequencies", "phases"):
            v = getattr(self, name)
            if v is None and name == "phases":
                continue
            if isinstance(v, str) or not isinstance(v, list | tuple | np.ndarray):
                raise ParameterError(name, v, "a sequence of finite real numbers (one per harmonic), e.g. [40.0]")
        check_real("mean", self.mean, "N·m")
        amps = tuple(float(check_nonnegative(f"amplitudes[{i}]", a, "N·m")) for i, a in enumerate(self.amplitudes))
        freqs = tuple(float(check_positive(f"frequencies[{i}]", w, "rad/s")) for i, w in enumerate(self.frequencies))
        if len(amps) != len(freqs):
            raise ParameterError(
                "frequencies", self.frequencies, f"one frequency per amplitude ({len(amps)} amplitudes given)"
            )
        phases = (0.0,) * len(amps) if self.phases is None else tuple(self.phases)
        if len(phases) != len(amps):
            raise ParameterError("phases", self.phases, f"one phase per amplitude ({len(amps)} amplitudes given)")
        phases = tuple(check_real(f"phases[{i}]", p, "rad") for i, p in enumerate(phases))
        object.__setattr__(self, "mean", float(self.mean))
        object.__setattr__(self, "amplitudes", amps)
        object.__setattr__(self, "frequencies", freqs)
        object.__setattr__(self, "phases", phases)

    @classmethod
    def thesis(cls) -> EngineTorque:
        """The excitation of Zhao (2002), eq 4.12: 150 + 40 sin(38.8 t) N·m."""
        return cls(mean=150.0, amplitudes=(40.0,), frequencies=(38.8,))

    @property
    def fundamental(self) -> float:
        """Lowest excitation frequency [rad/s] (raises if there is none)."""
        if not self.frequencies:
            raise ParameterError("frequencies", self.frequencies, "at least one harmonic component")
        return min(self.frequencies)

    @property
    def period(self) -> float:
        """Period of the lowest component, 2π/ω [s]."""
        return 2.0 * np.pi / self.fundamental

    @property
    def relative_fluctuation(self) -> float:
        """Sum of amplitudes over the mean torque [-] (the thesis quotes ~10 % petrol, ~25 % diesel)."""
        if self.mean == 0.0:
            raise ParameterError("mean", self.mean, "non-zero to form a relative fluctuation")
        return sum(self.amplitudes) / abs(self.mean)

    def torque(self, t: ArrayLike) -> np.ndarray:
        """Torque tau(t) [N·m] at times ``t`` [s] (any shape)."""
        t = np.asarray(t, dtype=float)
        out = np.full_like(t, self.mean)
        for a, w, p in zip(self.amplitudes, self.frequencies, self.phases, strict=True):
            out = out + a * np.sin(w * t + p)
        return out

    def derivative(self, t: ArrayLike) -> np.ndarray:
        """Time derivative d tau/dt [N·m/s] at times ``t`` [s]."""
        t = np.asarray(t, dtype=float)
        out = np.zeros_like(t)
        for a, w, p in zip(self.amplitudes, self.frequencies, self.phases, strict=True):
            out = out + a * w * np.cos(w * t + p)
        return out

    def crank_speed(self, order: int = FIRING_ORDER_I4) -> float:
        """Mean crankshaft speed [rad/s] implied by the fundamental at the given engine order."""
        if isinstance(order, bool) or not isinstance(order, int) or order < 1:
            raise ParameterError("order", order, "an integer >= 1 (engine order of the fundamental)")
        return self.fundamental / order

    def revolution_period(self, order: int = FIRING_ORDER_I4) -> float:
        """Duration of one crankshaft revolution [s] at the implied mean speed."""
        return 2.0 * np.pi / self.crank_speed(order)


def count_local_maxima(values: np.ndarray) -> int:
    """Number of strict interior local maxima of a sampled signal (periodic wrap not assumed)."""
    v = np.asarray(values, dtype=float)
    if v.ndim != 1 or v.size < 3:
        raise ParameterError("values", getattr(v, "shape", v), "a 1-D array of at least 3 samples")
    return int(np.count_nonzero((v[1:-1] > v[:-2]) & (v[1:-1] >= v[2:])))

