"""The harmonically forced piecewise-linear backlash oscillator, as one small frozen dataclass.

Model (any consistent units; SI for a gear pair)::

    m x'' + c x' + k x + f_c(x, x') = F_m + F_a cos(Ω t + φ),

    f_c = k_c (x - b) + c_c x'   for x > b       (drive side, region +1)
    f_c = 0                      for |x| <= b    (free flight, region 0)
    f_c = k_c (x + b) + c_c x'   for x < -b      (coast side, region -1)

``c, k`` act at all times (the Kahraman-Singh model puts its damping there), ``c_c`` only in
contact (the rattle pair of :mod:`rattle`, eq 2.11 of Zhao 2002).  In each region the equation is
linear with constant coefficients, ``m x'' + C_r x' + K_r x = F_m + r k_c b + F_a cos(Ω t + φ)``
with ``C_r = c + |r| c_c`` and ``K_r = k + |r| k_c``, which :mod:`~rattle.analysis.periodic.flow` solves in closed form.

The Kahraman-Singh (1990) oscillator is :func:`kahraman_singh` (nondimensional: ``m = 1``,
``k_c = 1``, ``b = 1``, time in units of ``1/ω_n``, so ``Ω`` is the frequency ratio); the rattle SDOF
of a :class:`rattle.RattlePair` driven by a one-harmonic :class:`rattle.HarmonicDrive` is
:meth:`PWLProblem.from_pair` (SI).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from rattle.components.contact import BacklashContact
from rattle.components.drives import HarmonicDrive
from rattle.errors import ParameterError
from rattle.models.pair import RattlePair
from rattle.solvers.fet.systems import BacklashOscillator

from ._checks import as_real

__all__ = ["CONTINUATION_PARAMETERS", "ForcingLaw", "PWLProblem", "kahraman_singh"]

#: A forcing law: excitation frequency Ω [rad/s] -> (amplitude F_a [N], phase φ [rad]) of ``F_a cos(Ω t + φ)``.
ForcingLaw = Callable[[float], tuple[float, float]]

#: Fields of :class:`PWLProblem` that can be continued (the first is the default).
CONTINUATION_PARAMETERS = ("frequency", "amplitude", "mean_force", "half_backlash", "damping",
                           "contact_damping", "stiffness", "contact_stiffness")


@dataclass(frozen=True)
class PWLProblem:
    """Harmonically forced SDOF with symmetric backlash (see the module docstring for the equation).

    Parameters
    ----------
    mass : float
        ``m`` [kg] (nondimensional: 1), > 0.
    damping : float
        Global viscous damping ``c`` [N·s/m], >= 0 (Kahraman-Singh: ``2ζ``).
    stiffness : float
        Global linear stiffness ``k`` [N/m], >= 0 (0 for both KS and the rattle pair).
    contact_stiffness : float
        Contact (mesh) stiffness ``k_c`` [N/m], > 0.
    contact_damping : float
        Contact-only damping ``c_c`` [N·s/m], >= 0 (the rattle pair's mesh damping).
    half_backlash : float
        Half backlash ``b`` [m], >= 0.
    mean_force : float
        Constant force ``F_m`` [N] (drag, preload).
    amplitude : float
        Harmonic force amplitude ``F_a`` [N], >= 0.
    frequency : float
        Excitation frequency ``Ω`` [rad/s], > 0.
    phase : float
        Phase ``φ`` [rad] of the excitation ``F_a cos(Ω t + φ)``.
    forcing_law : callable, optional
        ``Ω -> (F_a [N], φ [rad])``: the amplitude and phase follow the frequency (an engine order driving a
        gearbox whose response depends on the frequency, an unbalance force ``∝ Ω²`` ...).  When given,
        ``amplitude`` and ``phase`` are computed from it at every ``frequency`` (values passed for them are
        replaced), so continuation in the frequency, marching sweeps and probes all follow the law; the
        amplitude cannot then be continued on its own.

    Raises
    ------
    ParameterError
        A value out of range (also a law returning one), or an undamped region driven exactly at its
        resonance (``C_r = 0`` and ``K_r = m Ω²``: no bounded periodic response).

    Examples
    --------
    >>> p = kahraman_singh(amplitude=0.02, frequency=0.9)
    >>> p.region_coefficients(1)   # (C_r, K_r, constant force) in region +1
    (0.1, 1.0, 1.1)
    """

    mass: float = 1.0
    damping: float = 0.0
    stiffness: float = 0.0
    contact_stiffness: float = 1.0
    contact_damping: float = 0.0
    half_backlash: float = 1.0
    mean_force: float = 0.0
    amplitude: float = 0.0
    frequency: float = 1.0
    phase: float = 0.0
    forcing_law: ForcingLaw | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        s = object.__setattr__
        if self.forcing_law is not None:
            if not callable(self.forcing_law):
                raise ParameterError("forcing_law", self.forcing_law, "a callable Ω [rad/s] -> (F_a [N], φ [rad])")
            w = as_real("frequency", self.frequency, lo=0.0, lo_open=True, unit="rad/s")
            try:
                amp, ph = self.forcing_law(w)
            except (TypeError, ValueError):
                raise ParameterError("forcing_law", self.forcing_law,
                                     "a callable returning (F_a [N], φ [rad]) at each frequency") from None
            s(self, "amplitude", amp)
            s(self, "phase", ph)
        s(self, "mass", as_real("mass", self.mass, lo=0.0, lo_open=True, unit="kg"))
        s(self, "damping", as_real("damping", self.damping, lo=0.0, unit="N·s/m"))
        s(self, "stiffness", as_real("stiffness", self.stiffness, lo=0.0, unit="N/m"))
        s(self, "contact_stiffness", as_real("contact_stiffness", self.contact_stiffness, lo=0.0, lo_open=True,
                                             unit="N/m"))
        s(self, "contact_damping", as_real("contact_damping", self.contact_damping, lo=0.0, unit="N·s/m"))
        s(self, "half_backlash", as_real("half_backlash", self.half_backlash, lo=0.0, unit="m"))
        s(self, "mean_force", as_real("mean_force", self.mean_force, unit="N"))
        s(self, "amplitude", as_real("amplitude", self.amplitude, lo=0.0, unit="N"))
        s(self, "frequency", as_real("frequency", self.frequency, lo=0.0, lo_open=True, unit="rad/s"))
        s(self, "phase", as_real("phase", self.phase, unit="rad"))
        for r in (-1, 0, 1):
            C, K, _ = self.region_coefficients(r)
            if C == 0.0 and self.amplitude > 0.0 and abs(K - self.mass * self.frequency**2) <= 1e-14 * max(K, 1e-300):
                raise ParameterError("frequency", self.frequency,
                                     f"not the undamped resonance sqrt(K_r/m) = {math.sqrt(K / self.mass):g} rad/s "
                                     f"of region {r}")

    # ----------------------------------------------------------------- derived
    @property
    def period(self) -> float:
        """Excitation period ``T = 2π/Ω`` [s]."""
        return 2.0 * math.pi / self.frequency

    @property
    def reference_frequency(self) -> float:
        """In-contact natural frequency ``ω_ref = sqrt((k + k_c)/m)`` [rad/s] (the time scale)."""
        return math.sqrt((self.stiffness + self.contact_stiffness) / self.mass)

    @property
    def length_scale(self) -> float:
        """Displacement scale ``L`` [m]: ``b`` if ``b > 0``, else the static deflection of the forces."""
        if self.half_backlash > 0.0:
            return self.half_backlash
        f = max(abs(self.mean_force), self.amplitude)
        return f / (self.stiffness + self.contact_stiffness) if f > 0.0 else 1.0

    @property
    def state_scale(self) -> np.ndarray:
        """Scale of the state ``(L, L ω_ref)`` [m, m/s] used to nondimensionalise residuals."""
        L = self.length_scale
        return np.array([L, L * self.reference_frequency])

    def region_coefficients(self, region: int) -> tuple[float, float, float]:
        """``(C_r, K_r, F_m + r k_c b)`` of region ``r`` in {-1, 0, +1} [N·s/m, N/m, N]."""
        a = abs(int(region))
        return (self.damping + a * self.contact_damping, self.stiffness + a * self.contact_stiffness,
                self.mean_force + int(region) * self.contact_stiffness * self.half_backlash)

    def region(self, x: ArrayLike) -> np.ndarray | int:
        """Region of each displacement ``x`` [m]: +1 if ``x > b``, -1 if ``x < -b``, else 0."""
        xa = np.asarray(x, dtype=float)
        b = self.half_backlash
        r = np.where(xa > b, 1, np.where(xa < -b, -1, 0))
        return int(r) if r.ndim == 0 else r

    def forcing(self, t: ArrayLike) -> np.ndarray | float:
        """External force ``F_m + F_a cos(Ω t + φ)`` [N] at times ``t`` [s]."""
        f = self.mean_force + self.amplitude * np.cos(self.frequency * np.asarray(t, dtype=float) + self.phase)
        return float(f) if np.ndim(f) == 0 else f

    def restoring_force(self, x: ArrayLike, v: ArrayLike, region: ArrayLike | None = None) -> np.ndarray | float:
        """``c x' + k x + f_c(x, x')`` [N]; ``region`` overrides the region of ``x`` (one-sided limits)."""
        xa, va = np.asarray(x, dtype=float), np.asarray(v, dtype=float)
        r = np.asarray(self.region(xa) if region is None else region)
        a = np.abs(r)
        f = (self.damping * va + self.stiffness * xa
             + a * (self.contact_stiffness * (xa - r * self.half_backlash) + self.contact_damping * va))
        return float(f) if np.ndim(f) == 0 else f

    def acceleration(self, t: ArrayLike, x: ArrayLike, v: ArrayLike,
                     region: ArrayLike | None = None) -> np.ndarray | float:
        """``x''`` [m/s²] from the equation of motion (``region`` as in :meth:`restoring_force`)."""
        a = (np.asarray(self.forcing(t)) - np.asarray(self.restoring_force(x, v, region))) / self.mass
        return float(a) if np.ndim(a) == 0 else a

    # -------------------------------------------------------------- builders
    def replace(self, **changes: Any) -> PWLProblem:
        """A copy with some fields changed (validated again)."""
        bad = [n for n in changes if n not in {f.name for f in dataclasses.fields(self)}]
        if bad:
            raise ParameterError(bad[0], changes[bad[0]], "a field of PWLProblem")
        return dataclasses.replace(self, **changes)

    def with_parameter(self, name: str, value: float) -> PWLProblem:
        """A copy with the continuation parameter ``name`` (see :data:`CONTINUATION_PARAMETERS`) set."""
        if name not in CONTINUATION_PARAMETERS:
            raise ParameterError("parameter", name, "one of " + ", ".join(CONTINUATION_PARAMETERS))
        if name == "amplitude" and self.forcing_law is not None:
            raise ParameterError("parameter", name, "not 'amplitude' when a forcing_law sets it from the frequency")
        return dataclasses.replace(self, **{name: value})

    def to_oscillator(self) -> BacklashOscillator:
        """The same model as a :class:`rattle.BacklashOscillator` (for the package's FET solvers)."""
        fm, fa, w, ph = self.mean_force, self.amplitude, self.frequency, self.phase

        def force(t: np.ndarray) -> np.ndarray:
            return fm + fa * np.cos(w * np.asarray(t, dtype=float) + ph)

        contact = BacklashContact(self.contact_stiffness, self.contact_damping, self.half_backlash)
        return BacklashOscillator(self.mass, contact, forcing=force, damping=self.damping, stiffness=self.stiffness)

    @classmethod
    def from_pair(cls, pair: RattlePair, drive: HarmonicDrive) -> PWLProblem:
        """The rattle SDOF ``m_e q'' + f_n(q, q') = m_e (r_b1 θ1''(t)) + τ_d / r_b2`` (Zhao 2002, eq 2.10).

        Parameters
        ----------
        pair : rattle.RattlePair
            Constant-stiffness pair (mass ``m_e`` [kg], mesh stiffness [N/m], contact damping [N·s/m],
            half backlash [m], drag torque [N·m]).
        drive : rattle.HarmonicDrive
            Driving-gear acceleration with exactly one harmonic, ``θ1'' = a0 + A sin(ω t + φ)`` [rad/s²].

        Returns
        -------
        PWLProblem
            ``mass = m_e``, no global damping or stiffness, ``F_m = m_e (r_b1 a0 + τ_d/(r_b2 m_e))``,
            ``F_a = m_e r_b1 |A|``, ``Ω = ω``, and ``φ`` such that ``F_a cos(Ω t + φ) = m_e r_b1 A sin(ω t + φ_d)``.
        """
        if not isinstance(pair, RattlePair):
            raise ParameterError("pair", pair, "a rattle.RattlePair")
        if pair.time_varying:
            raise ParameterError("pair.stiffness", pair.stiffness, "a constant mesh stiffness [N/m]")
        if not isinstance(drive, HarmonicDrive) or drive.amplitudes.size != 1:
            raise ParameterError("drive", drive, "a rattle.HarmonicDrive with exactly one harmonic")
        me, rb1 = pair.effective_mass, pair.base_radius_driving
        amp = me * rb1 * float(drive.amplitudes[0])
        phase = float(drive.phases[0]) - math.pi / 2.0 + (math.pi if amp < 0.0 else 0.0)
        return cls(mass=me, damping=0.0, stiffness=0.0, contact_stiffness=pair.reference_stiffness,
                   contact_damping=pair.damping, half_backlash=pair.half_backlash,
                   mean_force=me * (rb1 * drive.offset + pair.drag_acceleration), amplitude=abs(amp),
                   frequency=float(drive.frequencies[0]), phase=math.remainder(phase, 2.0 * math.pi))


def kahraman_singh(zeta: float = 0.05, mean_force: float = 0.1, amplitude: float = 0.02, frequency: float = 1.0,
                   half_backlash: float = 1.0) -> PWLProblem:
    """The Kahraman-Singh (1990) gear-pair oscillator ``x'' + 2ζ x' + f(x) = F_m + F_a cos(Ω t)``.

    Nondimensional: displacement in units of the (half) backlash, time in ``1/ω_n`` of the mesh, so
    ``f(x) = x - b`` (x > b), ``0`` (``|x| <= b``), ``x + b`` (x < -b) with ``b = 1`` by default, and ``Ω``
    is the frequency ratio.

    Parameters
    ----------
    zeta : float
        Damping ratio ``ζ`` [-] (global viscous damping ``2ζ``).
    mean_force, amplitude : float
        ``F_m`` and ``F_a`` [-] (in units of ``k_c b``).
    frequency : float
        ``Ω`` [-].
    half_backlash : float
        ``b`` [-].

    Returns
    -------
    PWLProblem
    """
    return PWLProblem(mass=1.0, damping=2.0 * as_real("zeta", zeta, lo=0.0), stiffness=0.0, contact_stiffness=1.0,
                      contact_damping=0.0, half_backlash=half_backlash, mean_force=mean_force, amplitude=amplitude,
                      frequency=frequency)
