"""Sensitivity of a rattle trajectory to its initial state: how fast a small perturbation grows."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rattle._validate import check_positive, check_t_span, check_y0
from rattle.components.drives import HarmonicDrive, PiecewiseLinearDrive
from rattle.errors import ParameterError
from rattle.models.pair import RattlePair
from rattle.solvers.exact import solve_pair_exact


# ------------------------------------------------------------- sensitivity
@dataclass(frozen=True)
class PerturbationGrowth:
    """Growth of a tiny initial perturbation along the exact solution.

    Attributes
    ----------
    t : ndarray, shape (n,)
        Sample times [s].
    growth : ndarray, shape (n,)
        Running maximum over ``[t0, t]`` of ``|Δq| / δ`` [-] (worst of ``±δ``).
    delta : float
        Initial displacement perturbation ``δ`` [m].
    switches : tuple of int
        Number of switches of the reference and of the two perturbed runs.
    """

    t: np.ndarray
    growth: np.ndarray
    delta: float
    switches: tuple[int, int, int]

    def horizon(self, max_growth: float) -> float:
        """Latest sample time [s] up to which the growth stays <= ``max_growth`` [-]."""
        bad = np.nonzero(self.growth > max_growth)[0]
        return float(self.t[-1]) if bad.size == 0 else float(self.t[max(bad[0] - 1, 0)])


def perturbation_growth(
    pair: RattlePair,
    drive: HarmonicDrive | PiecewiseLinearDrive,
    t_span: tuple[float, float],
    y0: tuple[float, float] = (0.0, 0.0),
    delta: float = 1e-12,
    n_samples: int = 4001,
) -> PerturbationGrowth:
    """Finite-time growth of an initial perturbation ``q0 → q0 ± δ`` (exact solver).

    A growth factor ``G(t)`` means that any error of size ``ε`` committed near
    ``t0`` (round-off, solver tolerance) may be amplified to ``G(t)·ε`` by time
    ``t``; trajectories can then be compared point by point only while
    ``G·ε`` is small against the required accuracy; beyond that only
    statistics of the response (impact rates, rattle indices) are reproducible.

    Parameters
    ----------
    pair : RattlePair
        The gear pair.
    drive : HarmonicDrive or PiecewiseLinearDrive
        Driving-gear acceleration [rad/s²].
    t_span : (float, float)
        Time window [s].
    y0 : (float, float), optional
        Reference initial state ``(q [m], q' [m/s])``.
    delta : float, optional
        Initial displacement perturbation ``δ`` [m], > 0.
    n_samples : int, optional
        Number of equally spaced sample times [-].

    Returns
    -------
    PerturbationGrowth
        Times [s], running-maximum growth ``max |Δq|/δ`` [-], ``δ`` [m], switch counts.
    """
    delta = check_positive("delta", delta, "m")
    if isinstance(n_samples, bool) or not isinstance(n_samples, int) or n_samples < 2:
        raise ParameterError("n_samples", n_samples, "an int >= 2")
    t0, t1 = check_t_span(t_span)
    q0, v0 = check_y0(y0)
    tt = np.linspace(t0, t1, n_samples)
    ref = solve_pair_exact(pair, drive, (t0, t1), (q0, v0), t_eval=tt)
    worst = np.zeros_like(tt)
    counts = [ref.n_switches]
    for sgn in (1.0, -1.0):
        pert = solve_pair_exact(pair, drive, (t0, t1), (q0 + sgn * delta, v0), t_eval=tt)
        worst = np.maximum(worst, np.abs(pert.y[:, 0] - ref.y[:, 0]) / delta)
        counts.append(pert.n_switches)
    return PerturbationGrowth(tt, np.maximum.accumulate(worst), delta, (counts[0], counts[1], counts[2]))

