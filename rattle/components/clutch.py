"""Multi-stage clutch-damper torque (Zhao 2002, eq 2.13, Fig 2.12).

With the wind-up angle ``delta = theta_engine - theta_hub`` [rad] and
breakpoints ``beta1 > 0 > beta2 > beta3`` [rad]:

.. math::

    \\tau_{cl}(\\delta) = \\begin{cases}
      K_1(\\delta-\\beta_1) + K_2\\beta_1 & \\delta > \\beta_1 \\text{ (drive stage)}\\\\
      K_2\\delta & \\beta_2 \\le \\delta \\le \\beta_1 \\text{ (idle stage)}\\\\
      K_3(\\delta-\\beta_2) + K_2\\beta_2 & \\beta_3 \\le \\delta < \\beta_2 \\text{ (coast stage)}\\\\
      K_4(\\delta-\\beta_3) + K_3(\\beta_3-\\beta_2) + K_2\\beta_2 & \\delta < \\beta_3 \\text{ (coast stop)}
    \\end{cases}

The OCR of eq 2.13 is garbled; this is the continuous reading of
``book/parameters.md#clutch-damper``.  The torque is continuous by
construction and has no drive-side stop.  Hysteresis (dry friction) is not in
the thesis model (Zhao 2002, §6.3 lists it as future work) and is not
modelled here.
"""


from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from rattle._validate import check_positive, check_real
from rattle.errors import ParameterError


@dataclass(frozen=True)
class ClutchDamper:
    """Four-stage piecewise-linear clutch damper.

    Parameters
    ----------
    k1, k2, k3, k4 : float
        Stage stiffnesses [N·m/rad]: drive, idle (central), coast, coast stop.
    beta1, beta2, beta3 : float
        Stage breakpoints [rad], ``beta1 > 0 > beta2 > beta3``.

    Examples
    --------
    >>> cl = ClutchDamper.reconstructed()
    >>> round(float(cl.torque(np.deg2rad(-13.0))), 1)
    -80.1
    """

    k1: float
    k2: float
    k3: float
    k4: float
    beta1: float
    beta2: float
    beta3: float

    def __post_init__(self) -> None:
        for name in ("k1", "k2", "k3", "k4"):
            object.__setattr__(self, name, check_positive(name, getattr(self, name), "N·m/rad"))
        b1 = check_real("beta1", self.beta1, "rad")
        b2 = check_real("beta2", self.beta2, "rad")
        b3 = check_real("beta3", self.beta3, "rad")
        if not b1 > 0.0:
            raise ParameterError("beta1", self.beta1, "> 0 rad (drive-stage breakpoint)")
        if not b2 < 0.0:
            raise ParameterError("beta2", self.beta2, "< 0 rad (coast-stage breakpoint)")
        if not b3 < b2:
            raise ParameterError("beta3", self.beta3, f"< beta2 = {b2:g} rad (coast-stop breakpoint)")
        object.__setattr__(self, "beta1", b1)
        object.__setattr__(self, "beta2", b2)
        object.__setattr__(self, "beta3", b3)

    @classmethod
    def reconstructed(cls) -> ClutchDamper:
        """Reconstructed NT350-like damper (book/parameters.md#clutch-damper, tag [R]).

        K1..K4 = 900, 30, 450, 5000 N·m/rad; breakpoints +3°, −3°, −13°
        (−13° is the only number legible in Zhao 2002, Fig 2.12).  Always the damper alone (also when
        called on a subclass that adds fields, such as the transmission's clutch spec).
        """
        return ClutchDamper(
            k1=900.0,
            k2=30.0,
            k3=450.0,
            k4=5000.0,
            beta1=float(np.deg2rad(3.0)),
            beta2=float(np.deg2rad(-3.0)),
            beta3=float(np.deg2rad(-13.0)),
        )

    @property
    def breakpoints(self) -> tuple[float, float, float]:
        """(beta1, beta2, beta3) [rad]."""
        return (self.beta1, self.beta2, self.beta3)

    def stage(self, delta: ArrayLike) -> np.ndarray:
        """Stage index at wind-up ``delta`` [rad]: 1 drive, 2 idle, 3 coast, 4 coast stop."""
        d = np.asarray(delta, dtype=float)
        return np.select([d > self.beta1, d >= self.beta2, d >= self.beta3], [1, 2, 3], default=4)

    def torque(self, delta: ArrayLike) -> np.ndarray:
        """Transmitted torque [N·m] at wind-up ``delta`` [rad] (any shape)."""
        d = np.asarray(delta, dtype=float)
        b1, b2, b3 = self.breakpoints
        drive = self.k1 * (d - b1) + self.k2 * b1
        idle = self.k2 * d
        coast = self.k3 * (d - b2) + self.k2 * b2
        stop = self.k4 * (d - b3) + self.k3 * (b3 - b2) + self.k2 * b2
        return np.select([d > b1, d >= b2, d >= b3], [drive, idle, coast], default=stop)

    def stiffness(self, delta: ArrayLike) -> np.ndarray:
        """Tangent stiffness d tau/d delta [N·m/rad] at ``delta`` [rad] (right-continuous at breakpoints)."""
        d = np.asarray(delta, dtype=float)
        return np.select(
            [d > self.beta1, d >= self.beta2, d >= self.beta3], [self.k1, self.k2, self.k3], default=self.k4
        ).astype(float)

    def windup(self, torque: float) -> float:
        """Wind-up angle [rad] that transmits a static ``torque`` [N·m] (inverse of :meth:`torque`)."""
        tq = check_real("torque", torque, "N·m")
        b1, b2, b3 = self.breakpoints
        t1, t2, t3 = (float(self.torque(b)) for b in (b1, b2, b3))
        if tq > t1:
            return b1 + (tq - t1) / self.k1
        if tq >= t2:
            return tq / self.k2
        if tq >= t3:
            return b2 + (tq - t2) / self.k3
        return b3 + (tq - t3) / self.k4

