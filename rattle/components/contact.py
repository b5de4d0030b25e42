"""Backlash contact law of one gear mesh (Zhao 2002, §2.4.2, eq 2.11, in our sign).

Governing law, force of the driving gear on the driven gear along the line of
action [N], with ``q`` the relative displacement of :mod:`rattle.conventions`:

.. math::

    f_n(q, \\dot q) =
    \\begin{cases}
      k\\,(q - b) + c\\,\\dot q & q > b \\quad\\text{(drive side)}\\\\
      0                       & |q| \\le b \\quad\\text{(free flight)}\\\\
      k\\,(q + b) + c\\,\\dot q & q < -b \\quad\\text{(coast side)}
    \\end{cases}

The damping acts only while the teeth touch, as in eq 2.11, so the force jumps
by ``c q'`` when contact starts or ends.  Inside each region the law is linear,
which is what the region-wise solvers in :mod:`rattle.solvers` exploit.
"""


from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from rattle._docs import DocFiller
from rattle._validate import check_nonnegative, check_positive
from rattle.conventions import COAST, DRIVE, FREE
from rattle.errors import ParameterError

#: The parameter all the methods of the law share.
_fill = DocFiller(q="""
    q : float or array_like
        Relative displacement [m].
""")


def flank_region(q: float, b: float) -> int | None:
    """Region of a scalar displacement ``q`` [m] off the flanks, for a half backlash ``b`` [m].

    +1 drive side (``q > b``), -1 coast side (``q < -b``), 0 free (``|q| < b``, and NaN); None on a
    flank, ``q = ±b``, where the motion decides (:func:`state_region`).

    Examples
    --------
    >>> [flank_region(q, 1.0) for q in (2.0, 0.5, -2.0, -1.0)]
    [1, 0, -1, None]
    """
    if q > b:
        return DRIVE
    if q < -b:
        return COAST
    if q == b or q == -b:
        return None
    return FREE


def state_region(q: float, v: float, b: float) -> int | None:
    """Region of a scalar state ``(q [m], v [m/s])`` for a half backlash ``b > 0`` [m].

    As :func:`flank_region`; on a flank ``q = side·b`` the velocity decides: ``side`` when it points into
    contact (``side·v > 0``), 0 when it points into the gap, None when ``v = 0`` (the caller decides,
    e.g. by the acceleration: ``state_region(q, a, b)``).

    Examples
    --------
    >>> [state_region(1.0, v, 1.0) for v in (1.0, -1.0, 0.0)]
    [1, 0, None]
    """
    region = flank_region(q, b)
    if region is not None:
        return region
    side = DRIVE if q > 0.0 else COAST
    w = side * v
    if w > 0.0:
        return side
    return FREE if w < 0.0 else None


@dataclass(frozen=True)
class BacklashContact:
    """Piecewise-linear backlash contact with contact-only viscous damping.

    Parameters
    ----------
    stiffness : float
        Mesh stiffness ``k`` along the line of action [N/m], > 0.
    damping : float
        Mesh damping ``c`` [N·s/m], >= 0; acts only in contact.
    half_backlash : float
        Half the circumferential free play ``b`` along the line of action [m], >= 0.

    Notes
    -----
    Zhao (2002), §2.4.2, eq 2.11, with ``q`` of opposite sign (see
    :mod:`rattle.conventions`); the law is odd in ``(q, q')`` so only the labels
    of the two contact sides change.

    Examples
    --------
    >>> law = BacklashContact(stiffness=2.0e8, damping=1.0e3, half_backlash=1.25e-4)
    >>> law.region([0.0, 2e-4, -2e-4]).tolist()
    [0, 1, -1]
    """

    stiffness: float
    damping: float
    half_backlash: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "stiffness", check_positive("stiffness", self.stiffness, "N/m"))
        object.__setattr__(self, "damping", check_nonnegative("damping", self.damping, "N·s/m"))
        object.__setattr__(self, "half_backlash", check_nonnegative("half_backlash", self.half_backlash, "m"))

    # ------------------------------------------------------------------ regions
    @_fill
    def region(self, q: ArrayLike) -> np.ndarray | int:
        """Contact region of each displacement.

        Parameters
        ----------
        %(q)s

        Returns
        -------
        int or ndarray of int
            +1 drive side (``q > b``), 0 free (``|q| <= b``), -1 coast side (``q < -b``).
        """
        qa = np.asarray(q, dtype=float)
        b = self.half_backlash
        r = np.where(qa > b, DRIVE, np.where(qa < -b, COAST, FREE)).astype(int)
        return int(r) if r.ndim == 0 else r

    def _stiffness(self, k: ArrayLike | None) -> np.ndarray | float:
        if k is None:
            return self.stiffness
        ka = np.asarray(k, dtype=float)
        if not np.all(np.isfinite(ka)) or np.any(ka <= 0.0):
            raise ParameterError("k", k, "finite and > 0 N/m")
        return ka

    # -------------------------------------------------------------------- force
    @_fill
    def force(self, q: ArrayLike, qdot: ArrayLike, k: ArrayLike | None = None) -> np.ndarray | float:
        """Contact force ``f_n`` of eq 2.11 [N].

        Parameters
        ----------
        %(q)s
        qdot : float or array_like
            Relative velocity [m/s].
        k : float or array_like, optional
            Instantaneous mesh stiffness [N/m] (time-varying mesh); defaults to
            :attr:`stiffness`.

        Returns
        -------
        float or ndarray
            Force of the driving gear on the driven gear along the line of action [N].
        """
        qa = np.asarray(q, dtype=float)
        va = np.asarray(qdot, dtype=float)
        ka = self._stiffness(k)
        b = self.half_backlash
        f = np.where(
            qa > b, ka * (qa - b) + self.damping * va, np.where(qa < -b, ka * (qa + b) + self.damping * va, 0.0)
        )
        return float(f) if f.ndim == 0 else f

    @_fill
    def dforce_dq(self, q: ArrayLike, k: ArrayLike | None = None) -> np.ndarray | float:
        """Partial derivative ``∂f_n/∂q`` [N/m] (``k`` in contact, 0 in free flight).

        Parameters
        ----------
        %(q)s
        k : float or array_like, optional
            Instantaneous mesh stiffness [N/m]; defaults to :attr:`stiffness`.

        Returns
        -------
        float or ndarray
            Region-wise derivative [N/m]; at ``|q| = b`` the free-flight value 0.
        """
        qa = np.asarray(q, dtype=float)
        ka = self._stiffness(k)
        d = np.where(np.abs(qa) > self.half_backlash, ka, 0.0) * np.ones_like(qa)
        return float(d) if d.ndim == 0 else d

    @_fill
    def dforce_dqdot(self, q: ArrayLike) -> np.ndarray | float:
        """Partial derivative ``∂f_n/∂q'`` [N·s/m] (``c`` in contact, 0 in free flight).

        Parameters
        ----------
        %(q)s

        Returns
        -------
        float or ndarray
            Region-wise derivative [N·s/m].
        """
        qa = np.asarray(q, dtype=float)
        d = np.where(np.abs(qa) > self.half_backlash, self.damping, 0.0)
        return float(d) if d.ndim == 0 else d

    def region_force(self, side: int, q: float, qdot: float, k: float | None = None) -> float:
        """Force of the smooth law that holds in region ``side`` (no region test) [N].

        Used by region-wise solvers, which keep one smooth law between switches.

        Parameters
        ----------
        side : int
            +1 drive, 0 free, -1 coast.
        q : float
            Relative displacement [m].
        qdot : float
            Relative velocity [m/s].
        k : float, optional
            Instantaneous mesh stiffness [N/m]; defaults to :attr:`stiffness`.

        Returns
        -------
        float
            ``k (q - side b) + c q'`` in contact, 0 for ``side == 0`` [N].
        """
        if side == FREE:
            return 0.0
        kk = self.stiffness if k is None else k
        return kk * (q - side * self.half_backlash) + self.damping * qdot

