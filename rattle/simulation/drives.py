"""Driving-gear motions for the rattle SDOFs: a sampled baseline acceleration (cubic spline of the samples)
and the linear baseline's steady frequency response to the engine harmonics (Zhao 2002, §2.5)."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy.interpolate import CubicSpline

from rattle.components.drives import HarmonicDrive
from rattle.errors import ParameterError
from rattle.models.baseline import BaselineModel


class SampledDrive:
    """Driving-gear acceleration given on a uniform grid, as a cubic spline with a fast scalar path.

    For the ODE solvers of :func:`rattle.solvers.pair_methods.solve_pair`: smooth (no restarts at the knots, unlike a
    :class:`~rattle.components.drives.PiecewiseLinearDrive`) and cheap to evaluate one time at a time.

    Parameters
    ----------
    t : array_like, shape (n,)
        Uniform, increasing times [s], n >= 4.
    alpha : array_like, shape (n,)
        Acceleration at ``t`` [rad/s²].

    Examples
    --------
    >>> d = SampledDrive([0.0, 1.0, 2.0, 3.0], [0.0, 1.0, 2.0, 3.0])
    >>> round(float(d(1.5)), 12), round(d.scalar()(2.5), 12)
    (1.5, 2.5)
    """

    def __init__(self, t: ArrayLike, alpha: ArrayLike):
        tt = np.asarray(t, dtype=float)
        aa = np.asarray(alpha, dtype=float)
        if tt.ndim != 1 or tt.size < 4 or aa.shape != tt.shape:
            raise ParameterError("t", f"array of shape {tt.shape}", "a 1-D grid of >= 4 times matching alpha")
        h = np.diff(tt)
        if not (np.all(h > 0) and np.allclose(h, h[0], rtol=1e-6, atol=0.0)):
            raise ParameterError("t", "non-uniform grid", "uniformly spaced, increasing times [s]")
        self._spline = CubicSpline(tt, aa)
        self.t0 = float(tt[0])
        self.h = float(h[0])
        self.n = tt.size - 1
        self._c = [list(map(float, row)) for row in self._spline.c]

    def __call__(self, t: ArrayLike) -> np.ndarray | float:
        """Acceleration at ``t`` [rad/s²] (vectorised)."""
        out = np.asarray(self._spline(np.asarray(t, dtype=float)), dtype=float)
        return float(out) if out.ndim == 0 else out

    def scalar(self) -> Callable[[float], float]:
        """A fast scalar evaluator ``f(t) -> float`` [rad/s²] (uniform-grid lookup, Horner form)."""
        t0, h, n = self.t0, self.h, self.n
        c0, c1, c2, c3 = self._c

        def f(t: float) -> float:
            i = int((t - t0) / h)
            i = 0 if i < 0 else (n - 1 if i >= n else i)
            dx = t - (t0 + i * h)
            return ((c0[i] * dx + c1[i]) * dx + c2[i]) * dx + c3[i]

        return f


@dataclass(frozen=True)
class HarmonicResponse:
    """Steady response of the linearised baseline to the engine-torque harmonics.

    ``theta_d(t) = Re(sum_j X[j, d] e^{i omega_j t})`` about the operating point; accelerations are
    ``-omega_j^2`` times that.

    Attributes
    ----------
    model : BaselineModel
        The baseline.
    frequencies : ndarray, shape (n_h,)
        ``omega_j`` [rad/s].
    X : ndarray of complex, shape (n_h, n_dof)
        Complex angle amplitudes [rad] (phase of ``e^{i omega t}``).
    """

    model: BaselineModel
    frequencies: np.ndarray
    X: np.ndarray

    def dof(self, name_or_index: str | int) -> int:
        """Physical DOF index of a name (``"engine"``, ``"input"``, ...) or an index."""
        if isinstance(name_or_index, str):
            names = self.model.dof_names
            if name_or_index not in names:
                raise ParameterError("dof", name_or_index, "one of " + ", ".join(names))
            return names.index(name_or_index)
        return int(name_or_index)

    def acceleration_drive(self, dof: str | int) -> HarmonicDrive:
        """Acceleration of one DOF as a :class:`~rattle.components.drives.HarmonicDrive` [rad/s²]."""
        i = self.dof(dof)
        z = -(self.frequencies**2) * self.X[:, i]  # Re(z e^{iwt}) = |z| sin(wt + arg z + pi/2)
        return HarmonicDrive(np.abs(z), self.frequencies, np.angle(z) + 0.5 * math.pi)

    def acceleration(self, dof: str | int, t: ArrayLike) -> np.ndarray:
        """Acceleration of one DOF at ``t`` [rad/s²]."""
        return np.asarray(self.acceleration_drive(dof)(np.asarray(t, dtype=float)), dtype=float)

    def velocity(self, dof: str | int, t: ArrayLike) -> np.ndarray:
        """Fluctuating part of the speed of one DOF at ``t`` [rad/s] (no mean speed)."""
        return self._fluctuation(self.dof(dof), t, 1)

    def angle(self, dof: str | int, t: ArrayLike) -> np.ndarray:
        """Fluctuating part of the angle of one DOF at ``t`` [rad] (no operating point, no mean rotation)."""
        return self._fluctuation(self.dof(dof), t, 0)

    def _fluctuation(self, i: int, t: ArrayLike, order: int) -> np.ndarray:
        w = self.frequencies
        z = self.X[:, i] if order == 0 else 1j * w * self.X[:, i]
        return np.real(np.exp(1j * np.multiply.outer(np.asarray(t, dtype=float), w)) @ z)

    def steady_state(self, t: float = 0.0) -> np.ndarray:
        """Physical state ``[theta, theta']`` of the steady cycle at ``t`` [rad, rad/s].

        The operating point (:attr:`BaselineModel.theta_static`, rigid rotation at ``mean_speed``) plus
        the harmonic fluctuation: started from it, the baseline has no start-up transient (while the
        response is :attr:`linear`).
        """
        m = self.model
        n = m.n_dof
        th = m.theta_static + m.mean_speed * t * m.rigid_mode + np.array([self._fluctuation(i, t, 0) for i in range(n)])
        om = m.mean_speed * m.rigid_mode + np.array([self._fluctuation(i, t, 1) for i in range(n)])
        return np.concatenate([th, om])

    def mean_square_acceleration(self, dof: str | int) -> float:
        """``<theta''^2>`` over whole periods of a single harmonic (or distinct harmonics) [rad²/s⁴]."""
        i = self.dof(dof)
        return float(0.5 * np.sum(np.abs(self.frequencies**2 * self.X[:, i]) ** 2))

    def windup_range(self) -> tuple[float, float]:
        """Bounds of the clutch wind-up over the steady cycle [rad] (sum of the harmonic amplitudes)."""
        m = self.model
        d = np.abs(self.X[:, m.engine_dof] - self.X[:, m.hub_dof]).sum()
        return m.static_windup - float(d), m.static_windup + float(d)

    @property
    def linear(self) -> bool:
        """True when the wind-up stays inside the clutch stage of the operating point (response exact)."""
        lo, hi = self.windup_range()
        knots = sorted(float(b) for b in self.model.clutch.breakpoints)
        w0 = self.model.static_windup
        below = max([k for k in knots if k <= w0], default=-math.inf)
        above = min([k for k in knots if k > w0], default=math.inf)
        return below < lo and hi < above


def harmonic_response(
    model: BaselineModel,
    amplitudes: Sequence[float] | None = None,
    frequencies: Sequence[float] | None = None,
    phases: Sequence[float] | None = None,
) -> HarmonicResponse:
    """Frequency response of the baseline, linearised at its operating point, to engine harmonics.

    Solves ``(K_lin - omega_j^2 M + i omega_j C) X_j = e_e A_j e^{i(phi_j - pi/2)}`` for each
    harmonic ``A_j sin(omega_j t + phi_j)`` [N·m] of the engine torque (physical matrices, clutch at
    its tangent stiffness at the static wind-up).  While the wind-up stays in one clutch stage
    (:attr:`HarmonicResponse.linear`) this is the exact steady state of the rigid baseline with a
    constant laden mesh.

    Parameters
    ----------
    model : BaselineModel
        From :func:`rattle.models.baseline.build_baseline`.
    amplitudes, frequencies, phases : sequence of float, optional
        Harmonics [N·m], [rad/s], [rad]; default those of the model's engine torque.

    Returns
    -------
    HarmonicResponse

    Examples
    --------
    >>> from rattle.models.baseline import build_baseline
    >>> from rattle.transmission import load_transmission
    >>> hr = harmonic_response(build_baseline(load_transmission(), 1))
    >>> hr.linear, round(float(hr.acceleration_drive("input").amplitudes[0]), 1)
    (True, 325.2)
    """
    if not isinstance(model, BaselineModel):
        raise ParameterError("model", type(model).__name__, "a BaselineModel")
    ex = model.transmission.excitation
    amps = np.asarray(ex.amplitudes if amplitudes is None else amplitudes, dtype=float)
    freqs = np.asarray(ex.frequencies if frequencies is None else frequencies, dtype=float)
    ph = np.asarray((ex.phases if amplitudes is None else np.zeros_like(amps)) if phases is None else phases,
                    dtype=float)
    if amps.ndim != 1 or freqs.shape != amps.shape or ph.shape != amps.shape:
        raise ParameterError("frequencies", freqs.tolist(), f"one frequency and phase per amplitude ({amps.size})")
    if not np.all(np.isfinite(amps)) or not np.all(np.isfinite(ph)):
        raise ParameterError("amplitudes", amps.tolist(), "finite amplitudes [N·m] and phases [rad]")
    if not np.all(np.isfinite(freqs)) or np.any(freqs <= 0):
        raise ParameterError("frequencies", freqs.tolist(), "every value > 0 rad/s")
    n = model.n_dof
    X = np.zeros((amps.size, n), dtype=complex)
    for j, (a, w, p) in enumerate(zip(amps, freqs, ph, strict=True)):
        rhs = np.zeros(n, dtype=complex)
        rhs[model.engine_dof] = a * np.exp(1j * (p - 0.5 * math.pi))  # a sin(wt + p) = Re(a e^{i(p - pi/2)} e^{iwt})
        X[j] = np.linalg.solve(model.K_linear - w * w * model.M + 1j * w * model.C, rhs)
    return HarmonicResponse(model=model, frequencies=freqs, X=X)


# ------------------------------------------------------------------------------------ pipeline
@dataclass(frozen=True, eq=False)
class HarmonicMotion:
    """Steady motion of the driving member of one unladen pair from the baseline's frequency response.

    The harmonic counterpart of :class:`~rattle.simulation.baseline.DrivingGearMotion` (same callables):
    the operating point, the rigid rotation at ``mean_speed`` and the harmonic fluctuation.

    Attributes
    ----------
    pair, dof, dof_name : int, int, str
        Pair id, physical DOF of the driving station and its name.
    response : HarmonicResponse
        The frequency response.
    """

    pair: int
    dof: int
    dof_name: str
    response: HarmonicResponse

    def angle(self, t: ArrayLike) -> np.ndarray:
        """Driving angle [rad] at ``t`` [s]."""
        m, d = self.response.model, self.dof
        tt = np.asarray(t, dtype=float)
        return m.theta_static[d] + m.mean_speed * m.rigid_mode[d] * tt + self.response.angle(d, tt)

    def velocity(self, t: ArrayLike) -> np.ndarray:
        """Driving speed [rad/s] at ``t`` [s]."""
        m, d = self.response.model, self.dof
        return m.mean_speed * m.rigid_mode[d] + self.response.velocity(d, t)

    def acceleration(self, t: ArrayLike) -> np.ndarray:
        """Driving acceleration [rad/s²] at ``t`` [s]."""
        return self.response.acceleration(self.dof, t)
