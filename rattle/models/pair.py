"""Rattle SDOF of one unladen gear pair driven by a prescribed driving-gear motion.

Governing equation (Zhao 2002, §2.4.2, eq 2.10, in the sign of :mod:`rattle.conventions`):

.. math::

    m_e\\,\\ddot q + f_n(t, q, \\dot q) = m_e\\,r_{b,1}\\,\\ddot\\theta_1(t) + \\tau_d / r_{b,2},
    \\qquad m_e = I_2 / r_{b,2}^2,

with ``q = r_b1 θ1 − r_b2 θ2`` [m] along the line of action, ``θ1(t)`` the
prescribed driving-gear angle, ``I_2`` the driven (loose) gear inertia, ``τ_d``
the drag torque on the loose gear and ``f_n`` the backlash law of eq 2.11
(:class:`rattle.components.contact.BacklashContact`).  Dividing by ``m_e`` gives the form
the solvers use, ``q'' = u(t) − f_n/m_e`` with the *excitation*

.. math::

    u(t) = r_{b,1}\\,\\ddot\\theta_1(t) + \\tau_d / (r_{b,2}\\,m_e)   \\quad [\\mathrm{m/s^2}].

Driving-gear accelerations are described by :class:`HarmonicDrive` (constant plus
a sum of sines) or :class:`PiecewiseLinearDrive`; both are plain callables of
``t`` and both are understood by the exact piecewise solver
(:func:`rattle.solvers.exact.solve_pair_exact`).

:class:`RattleProblem` bundles a pair, its drive, the time span and the initial state: the
argument of the one solver entry point :func:`rattle.solvers.solve`.
"""


from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from rattle._validate import check_nonnegative, check_positive, check_real, check_t_span, check_y0
from rattle.components.contact import BacklashContact
from rattle.components.drives import HarmonicDrive
from rattle.errors import ParameterError


# ----------------------------------------------------------------------------- pair
@dataclass(frozen=True)
class RattlePair:
    """One unladen gear pair: driven (loose) gear with backlash, driving gear prescribed.

    Parameters
    ----------
    driven_inertia : float
        Polar inertia of the driven (loose) gear ``I_2`` [kg·m²], > 0.
    base_radius_driving : float
        Base radius of the driving gear ``r_b1`` [m], > 0.
    base_radius_driven : float
        Base radius of the driven gear ``r_b2`` [m], > 0.
    stiffness : float or callable
        Mesh stiffness along the line of action [N/m], > 0; or a callable
        ``k(t)`` [N/m] for a time-varying mesh (then ``reference_stiffness`` is
        required).
    half_backlash : float
        Half the circumferential free play ``b`` [m], >= 0.
    damping_ratio : float, optional
        Mesh damping ratio ``ζ`` [-], >= 0; ``c = 2 ζ sqrt(k m_e)``.  Give exactly
        one of ``damping_ratio`` and ``damping_coefficient``.
    damping_coefficient : float, optional
        Mesh damping ``c`` [N·s/m], >= 0.
    drag_torque : float, optional
        Drag torque ``τ_d`` on the loose gear [N·m]; > 0 opposes its positive
        rotation and pushes the pair to the drive side (see
        :mod:`rattle.conventions`).  A negative value is accepted (mirror studies).
    reference_stiffness : float, optional
        Stiffness [N/m] used for ``natural_frequency`` and for ``ζ → c`` when
        ``stiffness`` is a callable; defaults to ``stiffness`` when that is a number.

    Examples
    --------
    >>> pair = RattlePair(1.05e-3, 20.65e-3, 43.72e-3, stiffness=2.39e8, half_backlash=1.25e-4,
    ...                   damping_ratio=0.05)
    >>> round(pair.effective_mass, 4)
    0.5493
    """

    driven_inertia: float
    base_radius_driving: float
    base_radius_driven: float
    stiffness: float | Callable[[float], float]
    half_backlash: float
    damping_ratio: float | None = None
    damping_coefficient: float | None = None
    drag_torque: float = 0.0
    reference_stiffness: float | None = None

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "driven_inertia", check_positive("driven_inertia", self.driven_inertia, "kg·m²"))
        set_(self, "base_radius_driving", check_positive("base_radius_driving", self.base_radius_driving, "m"))
        set_(self, "base_radius_driven", check_positive("base_radius_driven", self.base_radius_driven, "m"))
        set_(self, "half_backlash", check_nonnegative("half_backlash", self.half_backlash, "m"))
        set_(self, "drag_torque", check_real("drag_torque", self.drag_torque, "N·m"))
        if callable(self.stiffness):
            if self.reference_stiffness is None:
                raise ParameterError(
                    "reference_stiffness", None, "> 0 N/m (required when stiffness is a callable k(t))"
                )
            set_(self, "reference_stiffness", check_positive("reference_stiffness", self.reference_stiffness, "N/m"))
        else:
            set_(self, "stiffness", check_positive("stiffness", self.stiffness, "N/m"))
            if self.reference_stiffness is None:
                set_(self, "reference_stiffness", self.stiffness)
            else:
                set_(
                    self, "reference_stiffness", check_positive("reference_stiffness", self.reference_stiffness, "N/m")
                )
        if (self.damping_ratio is None) == (self.damping_coefficient is None):
            raise ParameterError(
                "damping_ratio",
                self.damping_ratio,
                "exactly one of damping_ratio (>= 0) and damping_coefficient (>= 0 N·s/m)",
            )
        if self.damping_ratio is not None:
            set_(self, "damping_ratio", check_nonnegative("damping_ratio", self.damping_ratio))
        else:
            set_(
                self, "damping_coefficient", check_nonnegative("damping_coefficient", self.damping_coefficient, "N·s/m")
            )

    # ------------------------------------------------------------ derived values
    @property
    def effective_mass(self) -> float:
        """Equivalent mass ``m_e = I_2 / r_b2²`` along the line of action [kg]."""
        return self.driven_inertia / self.base_radius_driven**2

    @property
    def natural_frequency(self) -> float:
        """Contact natural frequency ``ω_n = sqrt(k / m_e)`` [rad/s] (reference stiffness)."""
        return math.sqrt(self.reference_stiffness / self.effective_mass)

    @property
    def state_scale(self) -> tuple[float, float]:
        """Perturbation floors of ``(q [m], q' [m/s])``: the half backlash (1 µm when it is 0), and 0.

        Used by the optional initial-state perturbation (:mod:`rattle.perturb`): a state at rest gets a
        displacement of relative size ``eps`` of ``b``; a speed is perturbed relative to itself only.
        """
        return (self.half_backlash if self.half_backlash > 0.0 else 1e-6), 0.0

    @property
    def damping(self) -> float:
        """Mesh damping coefficient ``c`` [N·s/m] (contact only)."""
        if self.damping_coefficient is not None:
            return self.damping_coefficient
        return 2.0 * self.damping_ratio * math.sqrt(self.reference_stiffness * self.effective_mass)

    @property
    def zeta(self) -> float:
        """Contact damping ratio ``c / (2 sqrt(k m_e))`` [-] (reference stiffness)."""
        return self.damping / (2.0 * math.sqrt(self.reference_stiffness * self.effective_mass))

    @property
    def time_varying(self) -> bool:
        """True when the mesh stiffness is a callable ``k(t)``."""
        return callable(self.stiffness)

    @property
    def contact(self) -> BacklashContact:
        """The backlash contact law (eq 2.11) at the reference stiffness."""
        return BacklashContact(self.reference_stiffness, self.damping, self.half_backlash)

    @property
    def drag_acceleration(self) -> float:
        """Constant part of the excitation due to drag, ``τ_d / (r_b2 m_e)`` [m/s²]."""
        return self.drag_torque / (self.base_radius_driven * self.effective_mass)

    def stiffness_at(self, t: ArrayLike) -> np.ndarray | float:
        """Mesh stiffness at time ``t`` [s], in [N/m]."""
        if callable(self.stiffness):
            k = np.asarray(self.stiffness(t), dtype=float)
            return float(k) if k.ndim == 0 else k
        ta = np.asarray(t, dtype=float)
        return self.stiffness if ta.ndim == 0 else np.full(ta.shape, self.stiffness)

    def excitation(self, driving_acceleration: Callable[[Any], Any], t: ArrayLike) -> np.ndarray | float:
        """Excitation ``u(t) = r_b1 θ1''(t) + τ_d / (r_b2 m_e)`` [m/s²].

        Parameters
        ----------
        driving_acceleration : callable
            ``θ1''(t)`` [rad/s²].
        t : float or array_like
            Time [s].

        Returns
        -------
        float or ndarray
            Right-hand side of ``q'' + f_n / m_e = u`` [m/s²].
        """
        a = np.asarray(driving_acceleration(t), dtype=float)
        u = self.base_radius_driving * a + self.drag_acceleration
        return float(u) if u.ndim == 0 else u

    def contact_force(self, t: ArrayLike, q: ArrayLike, qdot: ArrayLike) -> np.ndarray | float:
        """Contact force of eq 2.11 at states ``(q, q')`` and times ``t`` [N]."""
        k = self.stiffness_at(t) if self.time_varying else None
        return self.contact.force(q, qdot, k)

    def mirrored(self) -> RattlePair:
        """The pair with the drag torque reversed (``q → −q`` symmetry partner)."""
        from dataclasses import replace

        return replace(self, drag_torque=-self.drag_torque)


# ----------------------------------------------------------------------------- problem
@dataclass(frozen=True, eq=False)
class RattleProblem:
    """The initial-value problem of one rattle pair: what :func:`rattle.solvers.solve` integrates.

    ``m_e q'' + f_n(q, q') = m_e r_b1 θ1''(t) + τ_d / r_b2`` (eq 2.10/2.11) on ``t_span`` from ``y0``.

    Parameters
    ----------
    pair : RattlePair
        The gear pair.
    drive : callable
        Driving-gear angular acceleration ``θ1''(t)`` [rad/s²], vectorised over ``t`` [s]; a
        :class:`~rattle.components.drives.HarmonicDrive` or
        :class:`~rattle.components.drives.PiecewiseLinearDrive` for ``method="exact"``.
    t_span : (float, float)
        Start and end time ``(t0, t1)`` [s], finite, ``t1 > t0``.
    y0 : (float, float), optional
        Initial ``(q [m], q' [m/s])``, finite; default ``(0, 0)``, centred in the backlash at rest
        relative to the driving gear.

    Raises
    ------
    ParameterError
        A field is of the wrong type or out of range (the message names it, its value and the range).

    Examples
    --------
    >>> prob = RattleProblem(thesis_pair(), thesis_drive(), (0.0, 0.1))
    >>> prob.t_span, prob.y0
    ((0.0, 0.1), (0.0, 0.0))
    """

    pair: RattlePair
    drive: Callable[[Any], Any]
    t_span: tuple[float, float]
    y0: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self) -> None:
        if not isinstance(self.pair, RattlePair):
            raise ParameterError("pair", self.pair, "a RattlePair")
        if not callable(self.drive):
            raise ParameterError("drive", self.drive, "a callable θ1''(t) [rad/s²] (e.g. a HarmonicDrive)")
        object.__setattr__(self, "t_span", check_t_span(self.t_span))
        object.__setattr__(self, "y0", check_y0(self.y0))

    def excitation(self, t: ArrayLike) -> np.ndarray | float:
        """Excitation ``u(t)`` of the pair under the drive [m/s²] (see :meth:`RattlePair.excitation`)."""
        return self.pair.excitation(self.drive, t)


# ------------------------------------------------------------ canonical case
#: Excitation frequency of the thesis speed-1 case, eq 4.12 [rad/s] (book/parameters.md#engine-excitation).
THESIS_DRIVE_FREQUENCY = 38.8


#: Driving-gear acceleration amplitude [rad/s²] from a rigid-driveline estimate:
#: torque amplitude 40 N·m (eq 4.12) over engine+flywheel 0.12 kg·m² plus clutch hub and
#: input shaft 3.0e-3 kg·m² (book/parameters.md#shafts-and-stations), i.e. 40 / 0.123 ≈ 325 rad/s².
THESIS_DRIVE_AMPLITUDE = 40.0 / (0.12 + 3.0e-3)


def thesis_pair(damping_ratio: float = 0.05, drag_torque: float = 0.0, half_backlash: float = 1.25e-4) -> RattlePair:
    """Speed-1, pair-2 unladen pair of the reconstructed NT350 (book/parameters.md#gear-pairs-and-meshes).

    Driven (loose) 2nd-speed gear on the output shaft, ``I = 1.05e-3`` kg·m²,
    ``r_b,driven = 43.72e-3`` m, driving pinion ``r_b,driving = 20.65e-3`` m,
    mesh stiffness ``2.39e8`` N/m; backlash as in Zhao (2002), §4.6.

    Parameters
    ----------
    damping_ratio : float, optional
        Mesh damping ratio ``ζ`` [-] (default 0.05, book/parameters.md#damping).
    drag_torque : float, optional
        Drag torque on the loose gear [N·m] (0 in the Ch. 2/4 runs).
    half_backlash : float, optional
        Half backlash ``b`` [m] (default 1.25e-4).

    Returns
    -------
    RattlePair
        The pair.
    """
    return RattlePair(
        driven_inertia=1.05e-3,
        base_radius_driving=20.65e-3,
        base_radius_driven=43.72e-3,
        stiffness=2.39e8,
        half_backlash=half_backlash,
        damping_ratio=damping_ratio,
        drag_torque=drag_torque,
    )


def thesis_drive(amplitude: float = THESIS_DRIVE_AMPLITUDE) -> HarmonicDrive:
    """Driving-gear acceleration ``amplitude · sin(38.8 t)`` [rad/s²] of the speed-1 case.

    Parameters
    ----------
    amplitude : float, optional
        Amplitude [rad/s²]; default :data:`THESIS_DRIVE_AMPLITUDE` (rigid estimate).

    Returns
    -------
    HarmonicDrive
        The drive.
    """
    return HarmonicDrive([amplitude], [THESIS_DRIVE_FREQUENCY])

