"""Branches of periodic orbits: pseudo-arclength continuation of the shooting problem in one parameter.

Unknowns ``u = (x0/L, x0'/(L ω_ref), λ/λ_s)`` (state at the section ``t = t0`` and the parameter, scaled),
residual ``R(u) = (P_N(z; λ) - z) / (L, L ω_ref)``.  ``∂R/∂z = Φ - I`` is exact (monodromy with saltation);
``∂R/∂λ`` is a central difference of the exact flow.  Every point carries its :class:`.Orbit`
(Floquet multipliers, amplitudes, regime, impacts); special points are found and refined by
:mod:`~rattle.analysis.periodic.bifurcations`.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from rattle.errors import ParameterError

from ._checks import as_real
from .continuation import ContinuationPoint, correct
from .flow import FlowResult, period_map
from .orbit import Orbit, make_orbit
from .problem import PWLProblem

__all__ = ["Branch", "OrbitResidual", "branch_from_points", "join_branches"]


class OrbitResidual:
    """``u ↦ (R, ∂R/∂u, FlowResult)`` of the scaled shooting problem (see the module docstring)."""

    def __init__(self, problem: PWLProblem, parameter: str, n_periods: int, t0: float, par_scale: float):
        self.problem, self.parameter, self.n_periods, self.t0 = problem, parameter, n_periods, t0
        self.sc = problem.state_scale
        self.ps = par_scale

    def problem_at(self, lam: float) -> PWLProblem:
        """The model at parameter value ``lam`` (unscaled)."""
        return self.problem.with_parameter(self.parameter, lam)

    def unscale(self, u: np.ndarray) -> tuple[np.ndarray, float]:
        """``(z [m, m/s], λ)`` of scaled unknowns ``u``."""
        return u[:2] * self.sc, float(u[2] * self.ps)

    def scale(self, z: np.ndarray, lam: float) -> np.ndarray:
        """Scaled unknowns of ``(z, λ)``."""
        return np.array([z[0] / self.sc[0], z[1] / self.sc[1], lam / self.ps])

    def map(self, z: np.ndarray, lam: float, monodromy: bool) -> FlowResult:
        return period_map(self.problem_at(lam), z, self.n_periods, self.t0, monodromy=monodromy)

    def __call__(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray, FlowResult]:
        z, lam = self.unscale(u)
        res = self.map(z, lam, True)
        R = (res.z - z) / self.sc
        Jz = (res.monodromy - np.eye(2)) * self.sc[None, :] / self.sc[:, None]
        d = 1e-7 * max(abs(lam), self.ps)
        try:
            zp = self.map(z, lam + d, False).z
        except ParameterError:
            zp, dp = res.z, 0.0
        else:
            dp = d
        try:
            zm = self.map(z, lam - d, False).z
        except ParameterError:
            zm, dm = res.z, 0.0
        else:
            dm = d
        if dp + dm == 0.0:
            raise ParameterError(self.parameter, lam, "a value with a valid neighbourhood for differences")
        Jl = (zp - zm) / (dp + dm) / self.sc * self.ps
        return R, np.column_stack([Jz, Jl]), res


@dataclass(eq=False)
class Branch:
    """A continued branch of period-``N`` orbits.

    Attributes
    ----------
    problem : PWLProblem
        The model at the start point (other parameters fixed along the branch).
    parameter : str
        Continued field of the problem (see :data:`rattle.analysis.periodic.problem.CONTINUATION_PARAMETERS`).
    n_periods : int
        ``N``.
    orbits : list of Orbit
        The orbits along the branch, in arclength order.
    u : ndarray, shape (n, 3)
        Scaled unknowns of the points; ``tangents`` the unit tangents (same scaling).
    status : str
        Why the continuation stopped.
    special_points : list of SpecialPoint
        Folds, period doublings, grazings, impact changes (filled by :func:`.analyse`).
    wall_time : float
        Seconds spent (continuation + special points).
    """

    problem: PWLProblem
    parameter: str
    n_periods: int
    t0: float
    orbits: list[Orbit]
    u: np.ndarray
    tangents: np.ndarray
    residual: OrbitResidual
    status: str
    special_points: list[Any] = field(default_factory=list)
    wall_time: float = 0.0

    def __len__(self) -> int:
        return len(self.orbits)

    @property
    def values(self) -> np.ndarray:
        """Parameter value of each orbit."""
        return np.array([getattr(o.problem, self.parameter) for o in self.orbits])

    def _col(self, name: str) -> np.ndarray:
        return np.array([getattr(o, name) for o in self.orbits])

    @property
    def x_max(self) -> np.ndarray:
        """Largest displacement of each orbit [m]."""
        return self._col("x_max")

    @property
    def x_min(self) -> np.ndarray:
        """Smallest displacement of each orbit [m]."""
        return self._col("x_min")

    @property
    def x_rms(self) -> np.ndarray:
        """RMS displacement of each orbit [m]."""
        return self._col("x_rms")

    @property
    def stable(self) -> np.ndarray:
        """Floquet stability of each orbit (bool)."""
        return self._col("stable")

    @property
    def regimes(self) -> list[str]:
        """Regime of each orbit."""
        return [o.regime for o in self.orbits]

    @property
    def multipliers(self) -> np.ndarray:
        """Floquet multipliers, shape (n, 2), complex."""
        return np.array([o.multipliers for o in self.orbits])

    def points(self, kind: str | None = None) -> list[Any]:
        """Special points, all or of one ``kind``."""
        return [p for p in self.special_points if kind is None or p.kind == kind]

    def orbits_at(self, value: float, tol: float = 1e-11) -> list[Orbit]:
        """Every orbit of the branch at parameter ``value`` (coexisting stable and unstable ones), refined.

        Each crossing of ``value`` between consecutive points is corrected by Newton at the fixed parameter.
        """
        value = as_real("value", value)
        lam = self.values
        out: list[Orbit] = []
        e = np.array([0.0, 0.0, 1.0])
        target = value / self.residual.ps
        for i in range(len(lam) - 1):
            a, b = lam[i] - value, lam[i + 1] - value
            if a == 0.0 or a * b < 0.0:
                w = 0.0 if a == 0.0 else a / (a - b)
                got = correct(self.residual, self.u[i] + w * (self.u[i + 1] - self.u[i]), e, target, tol=tol,
                              max_iter=16)
                if got is not None:
                    z, lv = self.residual.unscale(got[0])
                    out.append(make_orbit(self.residual.problem_at(lv), z, self.n_periods, self.t0,
                                          {"strategy": "branch intersection", "index": i}))
        if len(lam) and lam[-1] == value:
            out.append(self.orbits[-1])
        return out


def branch_from_points(fun: OrbitResidual, pts: list[ContinuationPoint], status: str) -> Branch:
    """A :class:`Branch` (with an :class:`Orbit` per point) from the output of the continuation engine."""
    orbits = []
    for p in pts:
        z, lam = fun.unscale(p.u)
        orbits.append(make_orbit(fun.problem_at(lam), z, fun.n_periods, fun.t0,
                                 {"strategy": "continuation", "corrector_iterations": p.iterations, "step": p.step}))
    return Branch(problem=fun.problem, parameter=fun.parameter, n_periods=fun.n_periods, t0=fun.t0, orbits=orbits,
                  u=np.array([p.u for p in pts]), tangents=np.array([p.tangent for p in pts]), residual=fun,
                  status=status)


def join_branches(backward: Branch, forward: Branch) -> Branch:
    """One branch from two continuations that leave the same start point in opposite directions."""
    if backward.residual is not forward.residual and (backward.parameter != forward.parameter
                                                      or backward.n_periods != forward.n_periods):
        raise ParameterError("backward", backward, "a branch of the same parameter and period as forward")
    nb = len(backward)
    swap = {"events_before": "events_after", "events_after": "events_before", "impacts_before": "impacts_after",
            "impacts_after": "impacts_before"}
    pts = [dataclasses.replace(p, index=nb - 2 - p.index, details={swap.get(k, k): v for k, v in p.details.items()})
           for p in reversed(backward.special_points)]
    pts += [dataclasses.replace(p, index=p.index + nb - 1) for p in forward.special_points]
    return Branch(problem=forward.problem, parameter=forward.parameter, n_periods=forward.n_periods, t0=forward.t0,
                  orbits=backward.orbits[::-1] + forward.orbits[1:],
                  u=np.vstack([backward.u[::-1], forward.u[1:]]),
                  tangents=np.vstack([-backward.tangents[::-1], forward.tangents[1:]]), residual=forward.residual,
                  status=f"{backward.status} / {forward.status}", special_points=pts,
                  wall_time=backward.wall_time + forward.wall_time)
