"""Mesh stiffness of a helical gear pair: Cai's tooth-pair function, synthesis, calibration.

Tooth-pair stiffness (Cai 1995 as used by Zhao 2002, §4.3.1, eqs 4.1-4.2; the
OCR is garbled, this is the reconstruction of ``book/parameters.md#gear-pairs-and-meshes``
§2.3).  With ``s = t / t_z`` the time since the pair entered contact in units
of the transverse-base-pitch period ``t_z``:

.. math::

    k(s) = k_p \\exp\\!\\big(C_a\\,|x|^3\\big),\\quad 0 \\le s \\le \\varepsilon,\\qquad k = 0 \\text{ otherwise},

.. math::

    x_B = \\frac{s - \\varepsilon/2}{1.125\\,\\varepsilon/2}\\ \\text{(normalisation B, default)},\\qquad
    x_A = \\frac{s - \\varepsilon/2}{1.125\\,\\varepsilon_\\alpha}\\ \\text{(A)},

.. math::

    C_a = 0.322(\\beta[°] - 5) + 0.23\\,b/H - 23.26 .

Synthesized pair stiffness (§4.3.2; book/parameters.md#gear-pairs-and-meshes): successive tooth pairs
enter contact one base pitch apart, so

.. math::

    K(s) = \\sum_{j=0}^{\\lceil\\varepsilon\\rceil} k(\\mathrm{mod}(s, 1) + j),\\qquad
    \\bar K = \\int_0^1 K\\,ds = \\int_0^{\\varepsilon} k\\,ds ,

``K`` is 1-periodic in ``s``; in time ``t_z = 2\\pi/(z\\,\\Omega)`` for a driving
member of ``z`` teeth turning at ``Omega``; in the driving member's angle
``phi`` the period is ``2\\pi/z`` and ``s = z\\phi/(2\\pi)``.

Calibration (book/parameters.md#gear-pairs-and-meshes): Cai's absolute ``k_p`` (eqs 4.3-4.5) is not
recoverable from the OCR, so ``k_p`` is scaled so that ``\\bar K`` equals a
target mean, by default ISO 6336-1 ``c_{\\gamma\\alpha} b`` with

.. math::

    c' = \\frac{C_M C_R C_B \\cos\\beta}{q'},\\quad
    q' = C_1 + \\frac{C_2}{z_{n1}} + \\frac{C_3}{z_{n2}} + \\dots,\\quad
    c_{\\gamma\\alpha} = c'(0.75\\,\\varepsilon_\\alpha + 0.25).

All stiffnesses are linear, along the line of action [N/m] (Zhao 2002, §2.4.1).
"""


from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike
from scipy.integrate import quad

from rattle._validate import check_choice, check_positive, check_range, check_real
from rattle.errors import ParameterError

if TYPE_CHECKING:
    pass


#: Cai tooth-pair time normalisations, "B" half contact duration (default) and "A" eps_alpha t_z
#: (book/parameters.md#gear-pairs-and-meshes).
NORMALIZATIONS = ("A", "B")


#: ISO 6336-1 Method B single-stiffness polynomial C1..C9 [mm·µm/N] (book/parameters.md#gear-pairs-and-meshes, [P-m]).
ISO6336_COEFFICIENTS = (0.04723, 0.15551, 0.25791, -0.00635, -0.11654, -0.00193, -0.24188, 0.00529, 0.00182)


_SPAN = 1.125  # Cai's widening of the exponential's support beyond the contact interval (eq 4.1)


def cai_coefficient(helix_angle: float, face_width: float, total_depth: float) -> float:
    """Cai's shape coefficient ``C_a`` (Zhao 2002, eq 4.2) [-].

    Parameters
    ----------
    helix_angle : float
        ``beta`` [rad] (the formula uses degrees internally).
    face_width : float
        ``b`` [m].
    total_depth : float
        Tooth depth ``H`` [m].

    Returns
    -------
    float
        ``0.322 (beta_deg - 5) + 0.23 b/H - 23.26``; negative for practical gears.
    """
    beta = check_range("helix_angle", helix_angle, 0.0, math.pi / 4, "rad", hi_open=True)
    b = check_positive("face_width", face_width, "m")
    h = check_positive("total_depth", total_depth, "m")
    return 0.322 * (math.degrees(beta) - 5.0) + 0.23 * b / h - 23.26


def tooth_pair_stiffness(
    s: ArrayLike, eps: float, eps_alpha: float, ca: float, kp: float = 1.0, normalization: str = "B"
) -> np.ndarray:
    """Stiffness of one tooth pair ``k(s)`` [N/m] (eq 4.1, reconstructed; module docstring).

    Parameters
    ----------
    s : array_like
        Time since the pair entered contact over ``t_z`` [-] (contact for ``0 <= s <= eps``).
    eps : float
        Total contact ratio [-], >= 1.
    eps_alpha : float
        Transverse contact ratio [-], > 0 (used by normalisation A only).
    ca : float
        Cai's ``C_a`` [-], < 0.
    kp : float
        Pitch-point stiffness [N/m], > 0.
    normalization : {"B", "A"}
        Time normalisation (book/parameters.md#gear-pairs-and-meshes).

    Returns
    -------
    ndarray
        ``k(s)``, zero outside the contact interval.
    """
    eps = check_range("eps", eps, 1.0, 10.0)
    eps_alpha = check_range("eps_alpha", eps_alpha, 0.0, 10.0, lo_open=True)
    ca = check_range("ca", ca, -100.0, 0.0, hi_open=True)
    kp = check_positive("kp", kp, "N/m")
    check_choice("normalization", normalization, NORMALIZATIONS)
    return _tooth(np.asarray(s, dtype=float), eps, eps_alpha, ca, kp, normalization)


def _tooth(s: np.ndarray, eps: float, eps_alpha: float, ca: float, kp: float, normalization: str) -> np.ndarray:
    half = _SPAN * (eps / 2.0 if normalization == "B" else eps_alpha)
    x = (s - eps / 2.0) / half
    inside = (s >= 0.0) & (s <= eps)
    return np.where(inside, kp * np.exp(ca * np.abs(x) ** 3), 0.0)


def iso6336_mean_stiffness(
    z_n1: float,
    z_n2: float,
    helix_angle: float,
    eps_alpha: float,
    face_width: float,
    c_m: float = 0.8,
    c_r: float = 1.0,
    c_b: float = 0.975,
    x1: float = 0.0,
    x2: float = 0.0,
) -> float:
    """Mean mesh stiffness ``c_gamma_alpha * b`` of ISO 6336-1 (book/parameters.md#gear-pairs-and-meshes) [N/m].

    Parameters
    ----------
    z_n1, z_n2 : float
        Virtual tooth numbers ``z / (cos^2 beta_b cos beta)`` [-].
    helix_angle : float
        ``beta`` [rad].
    eps_alpha : float
        Transverse contact ratio [-].
    face_width : float
        ``b`` [m].
    c_m, c_r, c_b : float
        Correction factors ``C_M``, ``C_R``, ``C_B`` [-].
    x1, x2 : float
        Profile-shift coefficients [-].

    Returns
    -------
    float
        ``c'(0.75 eps_alpha + 0.25) b`` converted from N/(mm·µm)·mm to N/m.
    """
    zn1 = check_positive("z_n1", z_n1)
    zn2 = check_positive("z_n2", z_n2)
    beta = check_range("helix_angle", helix_angle, 0.0, math.pi / 4, "rad", hi_open=True)
    ea = check_positive("eps_alpha", eps_alpha)
    b = check_positive("face_width", face_width, "m")
    x1 = check_real("x1", x1)
    x2 = check_real("x2", x2)
    c1, c2, c3, c4, c5, c6, c7, c8, c9 = ISO6336_COEFFICIENTS
    q = c1 + c2 / zn1 + c3 / zn2 + c4 * x1 + c5 * x1 / zn1 + c6 * x2 + c7 * x2 / zn2 + c8 * x1**2 + c9 * x2**2
    c_single = c_m * c_r * c_b * math.cos(beta) / q  # N/(mm·µm)
    c_gamma_alpha = c_single * (0.75 * ea + 0.25)
    return c_gamma_alpha * (b * 1e3) * 1e6  # N/(mm·µm) * mm = N/µm -> N/m


@dataclass(frozen=True)
class MeshStiffness:
    """Synthesized, periodic mesh stiffness of one pair (module docstring).

    Parameters
    ----------
    eps : float
        Total contact ratio [-], >= 1.
    eps_alpha : float
        Transverse contact ratio [-].
    ca : float
        Cai's ``C_a`` [-], < 0.
    kp : float
        Pitch-point tooth-pair stiffness [N/m].
    teeth : int
        Teeth of the driving member (maps angle and time to phase).
    normalization : {"B", "A"}
        Tooth-pair time normalisation.

    Examples
    --------
    >>> m = MeshStiffness(eps=2.79, eps_alpha=1.5, ca=-13.7, kp=1.0, teeth=20).calibrated(2.0e8)
    >>> round(m.mean / 1e8, 6)
    2.0
    """

    eps: float
    eps_alpha: float
    ca: float
    kp: float = 1.0
    teeth: int = 1
    normalization: str = "B"

    def __post_init__(self) -> None:
        object.__setattr__(self, "eps", check_range("eps", self.eps, 1.0, 10.0))
        object.__setattr__(self, "eps_alpha", check_range("eps_alpha", self.eps_alpha, 0.0, 10.0, lo_open=True))
        object.__setattr__(self, "ca", check_range("ca", self.ca, -100.0, 0.0, hi_open=True))
        object.__setattr__(self, "kp", check_positive("kp", self.kp, "N/m"))
        if isinstance(self.teeth, bool) or not isinstance(self.teeth, int) or self.teeth < 1:
            raise ParameterError("teeth", self.teeth, "an integer >= 1")
        check_choice("normalization", self.normalization, NORMALIZATIONS)

    # ------------------------------------------------------------------------------------ functions
    def tooth_pair(self, s: ArrayLike) -> np.ndarray:
        """One tooth pair's stiffness ``k(s)`` [N/m], ``s`` in base pitches since contact start."""
        return _tooth(np.asarray(s, dtype=float), self.eps, self.eps_alpha, self.ca, self.kp, self.normalization)

    def at_phase(self, s: ArrayLike) -> np.ndarray | float:
        """Synthesized ``K(s)`` [N/m] at mesh phase ``s`` [base pitches] (1-periodic)."""
        sa = np.asarray(s, dtype=float)
        sm = np.mod(sa, 1.0)
        out = np.zeros_like(sm)
        for j in range(math.ceil(self.eps) + 1):
            out = out + self.tooth_pair(sm + j)
        return float(out) if out.ndim == 0 else out

    def at_angle(self, phi: ArrayLike) -> np.ndarray | float:
        """``K`` [N/m] at driving-member rotation ``phi`` [rad] (period ``2 pi / teeth``)."""
        return self.at_phase(np.asarray(phi, dtype=float) * self.teeth / (2.0 * math.pi))

    def angle_scalar(self, phi: float) -> float:
        """Scalar fast path of :meth:`at_angle` for one angle ``phi`` [rad] (same formula, no arrays)."""
        sm = (phi * self.teeth / (2.0 * math.pi)) % 1.0
        half = _SPAN * (self.eps / 2.0 if self.normalization == "B" else self.eps_alpha)
        out = 0.0
        j = 0
        while sm + j <= self.eps:
            x = (sm + j - self.eps / 2.0) / half
            out += math.exp(self.ca * abs(x) ** 3)
            j += 1
        return self.kp * out

    def mesh_period(self, omega: float) -> float:
        """``t_z = 2 pi / (teeth * omega)`` [s] for a driving-member speed ``omega`` [rad/s]."""
        w = check_positive("omega", omega, "rad/s")
        return 2.0 * math.pi / (self.teeth * w)

    def at_time(self, t: ArrayLike, omega: float) -> np.ndarray | float:
        """``K`` [N/m] at time ``t`` [s] for constant driving speed ``omega`` [rad/s] (period ``t_z``)."""
        return self.at_phase(np.asarray(t, dtype=float) / self.mesh_period(omega))

    def pairs_in_contact(self, s: ArrayLike) -> np.ndarray | int:
        """Number of tooth pairs in contact at phase ``s`` (contact interval ``[0, eps)``)."""
        sm = np.mod(np.asarray(s, dtype=float), 1.0)
        n = np.zeros(sm.shape, dtype=int)
        for j in range(math.ceil(self.eps) + 1):
            n = n + ((sm + j >= 0.0) & (sm + j < self.eps))
        return int(n) if n.ndim == 0 else n

    # --------------------------------------------------------------------------------- statistics
    @property
    def mean(self) -> float:
        """``Kbar = int_0^eps k ds`` [N/m] (exact identity of the synthesis, by adaptive quadrature)."""
        val, _ = quad(lambda s: float(self.tooth_pair(s)), 0.0, self.eps, epsabs=0.0, epsrel=1e-12, limit=200)
        return val

    def ripple(self, n: int = 4000) -> float:
        """Peak-to-peak over mean ``(max K - min K) / Kbar`` over one period [-] (grid of ``n`` points)."""
        s = np.arange(n) / n
        k = self.at_phase(s)
        return float((np.max(k) - np.min(k)) / self.mean)

    def calibrated(self, target_mean: float) -> MeshStiffness:
        """Copy with ``kp`` scaled so that the mean equals ``target_mean`` [N/m].

        See book/parameters.md#gear-pairs-and-meshes.
        """
        target = check_positive("target_mean", target_mean, "N/m")
        return replace(self, kp=self.kp * target / self.mean)

