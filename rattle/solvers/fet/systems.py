"""The systems the Finite Element in Time solves: linear multi-DOF and the SDOF with backlash."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from rattle._validate import check_nonnegative, check_positive
from rattle.components.contact import BacklashContact, state_region
from rattle.errors import ParameterError

#: The formulations — the thesis form made consistent (primal/HLVA + reaction momentum), and cG(k).
FORMS = ("thesis", "cg")


#: The meshes of the IVP march — elements aligned on contact switches, or a fixed mesh (thesis).
MESHES = ("aligned", "fixed")


# ============================================================================ models
@dataclass(frozen=True, eq=False)
class LinearSystem:
    """Linear ``n``-DOF system ``M q'' + C q' + K q = f(t)``.

    Parameters
    ----------
    mass : array_like, shape (n, n) or float
        Mass matrix ``M`` [kg], symmetric positive definite.
    damping : array_like, shape (n, n) or float
        Damping matrix ``C`` [N·s/m].
    stiffness : array_like, shape (n, n) or float
        Stiffness matrix ``K`` [N/m].
    forcing : callable, optional
        ``f(t)`` [N], vectorised: an array of times of shape (m,) gives an array of shape
        (m, n) (or (m,) when n = 1).  ``None`` means no forcing.

    Examples
    --------
    >>> sys1 = LinearSystem(1.0, 0.1, 4.0, forcing=lambda t: np.cos(t))
    >>> sys1.n_dof
    1
    """

    mass: Any
    damping: Any
    stiffness: Any
    forcing: Callable[[np.ndarray], np.ndarray] | None = None

    def __post_init__(self) -> None:
        M = _square("mass", self.mass)
        n = M.shape[0]
        C = _square("damping", self.damping, n)
        K = _square("stiffness", self.stiffness, n)
        if not np.allclose(M, M.T) or np.any(np.linalg.eigvalsh(0.5 * (M + M.T)) <= 0.0):
            raise ParameterError("mass", self.mass, "a symmetric positive-definite matrix [kg]")
        if self.forcing is not None and not callable(self.forcing):
            raise ParameterError("forcing", self.forcing, "a callable f(t) [N] or None")
        for name, arr in (("mass", M), ("damping", C), ("stiffness", K)):
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)

    @property
    def n_dof(self) -> int:
        """Number of degrees of freedom ``n``."""
        return self.mass.shape[0]


@dataclass(frozen=True, eq=False)
class BacklashOscillator:
    """SDOF with backlash: ``m q'' + c0 q' + k0 q + f_n(t, q, q') = f(t)``, ``f_n`` of eq 2.11.

    Parameters
    ----------
    mass : float
        Mass ``m`` [kg], > 0.
    contact : BacklashContact
        Backlash law (stiffness ``k`` [N/m], contact-only damping ``c`` [N·s/m], half
        backlash ``b`` [m]).  With ``b = 0`` the pair never separates.
    forcing : callable, optional
        ``f(t)`` [N], vectorised over an array of times.
    mesh_stiffness : callable, optional
        Time-varying mesh stiffness ``k(t)`` [N/m] (vectorised, > 0) that replaces
        ``contact.stiffness`` in the law.
    damping : float, optional
        Viscous damping ``c0`` acting at all times [N·s/m] (0: the thesis model; the
        Kahraman-Singh model puts its damping here).
    stiffness : float, optional
        Linear spring ``k0`` acting at all times [N/m].
    breakpoints : callable, optional
        ``breakpoints(t0, t1)`` -> times in ``(t0, t1)`` where ``f`` is not smooth [s];
        the aligned march ends elements there.

    Examples
    --------
    >>> osc = BacklashOscillator(1.0, BacklashContact(1.0, 0.1, 1.0), forcing=lambda t: 0.1 * np.cos(0.8 * t))
    >>> osc.contact.half_backlash
    1.0
    """

    mass: float
    contact: BacklashContact
    forcing: Callable[[np.ndarray], np.ndarray] | None = None
    mesh_stiffness: Callable[[np.ndarray], np.ndarray] | None = None
    damping: float = 0.0
    stiffness: float = 0.0
    breakpoints: Callable[[float, float], np.ndarray] | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "mass", check_positive("mass", self.mass, "kg"))
        if not isinstance(self.contact, BacklashContact):
            raise ParameterError("contact", self.contact, "a rattle.components.contact.BacklashContact")
        for name in ("forcing", "mesh_stiffness", "breakpoints"):
            v = getattr(self, name)
            if v is not None and not callable(v):
                raise ParameterError(name, v, "a callable or None")
        object.__setattr__(self, "damping", check_nonnegative("damping", self.damping, "N·s/m"))
        object.__setattr__(self, "stiffness", check_nonnegative("stiffness", self.stiffness, "N/m"))

    @classmethod
    def from_pair(cls, pair: Any, driving_acceleration: Callable[[Any], Any]) -> BacklashOscillator:
        """The rattle SDOF of a :class:`rattle.models.pair.RattlePair` driven by ``θ1''(t)`` [rad/s²] (eq 2.10).

        ``f(t) = m_e (r_b1 θ1''(t) + τ_d / (r_b2 m_e))`` [N]; a time-varying mesh stiffness of the
        pair becomes ``mesh_stiffness``; drive breakpoints (piecewise-linear drives) are kept.
        """
        if not callable(driving_acceleration):
            raise ParameterError("driving_acceleration", driving_acceleration, "a callable θ''(t) [rad/s²]")
        me = pair.effective_mass
        rb1 = pair.base_radius_driving
        drag = pair.drag_acceleration
        from rattle.components.drives import HarmonicDrive

        if isinstance(driving_acceleration, HarmonicDrive) and driving_acceleration.amplitudes.size:
            # same sum of sines, evaluated without the generic per-call overhead
            A = me * rb1 * np.asarray(driving_acceleration.amplitudes, dtype=float)
            w = np.asarray(driving_acceleration.frequencies, dtype=float)
            ph = np.asarray(driving_acceleration.phases, dtype=float)
            c0 = me * (rb1 * float(driving_acceleration.offset) + drag)
            if A.size == 1:
                a0, w0, p0 = float(A[0]), float(w[0]), float(ph[0])

                def force(t: np.ndarray) -> np.ndarray:
                    return c0 + a0 * np.sin(w0 * t + p0)
            else:
                def force(t: np.ndarray) -> np.ndarray:
                    return c0 + np.sin(np.multiply.outer(t, w) + ph) @ A
        else:
            def force(t: np.ndarray) -> np.ndarray:
                return me * (rb1 * np.asarray(driving_acceleration(t), dtype=float) + drag)

        kfun = None
        if pair.time_varying:
            def kfun(t: np.ndarray) -> np.ndarray:
                return np.asarray(pair.stiffness_at(t), dtype=float)

        bp = getattr(driving_acceleration, "breakpoints", None)
        return cls(me, pair.contact, forcing=force, mesh_stiffness=kfun, breakpoints=bp if callable(bp) else None)


def _square(name: str, value: Any, n: int | None = None) -> np.ndarray:
    try:
        a = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(name, value, "a real square matrix (or a float for one DOF)") from None
    if a.ndim == 0:
        a = a.reshape(1, 1)
    if a.ndim != 2 or a.shape[0] != a.shape[1] or not np.all(np.isfinite(a)):
        raise ParameterError(name, value, "a finite real square matrix (or a float for one DOF)")
    if n is not None and a.shape[0] != n:
        raise ParameterError(name, value, f"shape ({n}, {n}) like the mass matrix")
    return a


# ===================================================================== internal model
class Problem:
    """Uniform internal view: n DOFs, base linear part, optional SDOF backlash."""

    def __init__(self, system: Any):
        if isinstance(system, LinearSystem):
            self.n = system.n_dof
            self.M = np.array(system.mass)
            self.C0 = np.array(system.damping)
            self.K0 = np.array(system.stiffness)
            self.f = system.forcing
            self.backlash = False
            self.kc, self.kfun, self.c, self.b = 0.0, None, 0.0, 0.0
            self.bp = None
        elif isinstance(system, BacklashOscillator):
            self.n = 1
            self.M = np.array([[system.mass]])
            self.C0 = np.array([[system.damping]])
            self.K0 = np.array([[system.stiffness]])
            self.f = system.forcing
            self.backlash = True
            self.kc = system.contact.stiffness
            self.kfun = system.mesh_stiffness
            self.c = system.contact.damping
            self.b = system.contact.half_backlash
            self.bp = system.breakpoints
        else:
            raise ParameterError("system", system, "a LinearSystem or a BacklashOscillator")
        self.Minv = np.linalg.inv(self.M)
        self.m = float(self.M[0, 0]) if self.n == 1 else None

    def state_scale(self) -> np.ndarray:
        """Scales of ``(q, q')`` (floor of the optional initial-state perturbation, :mod:`rattle.perturb`).

        Positions: the half backlash (1 in the user's unit when there is none); speeds: that times the
        highest natural frequency of the linear part plus contact (1/s when there is none).
        """
        q_scale = self.b if self.backlash and self.b > 0.0 else 1.0
        k_top = self.K0 + (self.kc * np.eye(self.n) if self.backlash else 0.0)
        w2 = float(np.max(np.abs(np.linalg.eigvals(self.Minv @ k_top)))) if np.any(k_top) else 1.0
        return np.concatenate([np.full(self.n, q_scale), np.full(self.n, q_scale * math.sqrt(w2))])

    @property
    def time_invariant(self) -> bool:
        return self.kfun is None

    def forcing(self, t: np.ndarray) -> np.ndarray:
        """f(t) at times t (m,) as an (m, n) array [N]."""
        if self.f is None:
            return np.zeros((t.size, self.n))
        F = np.asarray(self.f(t), dtype=float)
        if F.shape == (t.size,) and self.n == 1:
            return F.reshape(-1, 1)
        if F.shape != (t.size, self.n):
            raise ParameterError("forcing", self.f, f"a vectorised f(t) returning shape ({t.size}, {self.n})")
        return F

    def kt(self, t: np.ndarray) -> np.ndarray:
        """Mesh stiffness at times t [N/m]."""
        if self.kfun is None:
            return np.full(t.size, self.kc)
        k = np.asarray(self.kfun(t), dtype=float).reshape(-1)
        if k.shape != (t.size,) or not np.all(np.isfinite(k)) or np.any(k <= 0.0):
            raise ParameterError("mesh_stiffness", self.kfun, "a vectorised k(t) > 0 N/m")
        return k

    def region(self, q: float, v: float) -> int:
        """Contact region of a state; on the boundary the velocity decides."""
        if not self.backlash:
            return 0
        if self.b == 0.0:
            return 1
        region = state_region(q, v, self.b)
        return 0 if region is None else region

    def breakpoints(self, t0: float, t1: float) -> np.ndarray:
        if self.bp is None:
            return np.empty(0)
        return np.asarray(self.bp(t0, t1), dtype=float).reshape(-1)


def kron_dofs(X: np.ndarray, Y: np.ndarray) -> np.ndarray:
    """Kronecker product ``X ⊗ Y`` (time factor first: node-major vectors, eq 3.29)."""
    if Y.shape == (1, 1):
        return X * Y[0, 0]
    return np.kron(X, Y)

