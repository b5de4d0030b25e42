"""Frequency response: by continuation (all branches, stable and unstable, folds, jumps) and by marching sweeps.

:func:`frequency_response` continues period-1 orbits in the excitation frequency over a range, looks for
branches it missed (orbits found from rest on a coarse grid that lie on no branch are continued too) and
marks the jumps: a fold where a stable part of a branch ends is where a slow sweep must jump (``"up"`` at a
maximum of Ω along the branch, ``"down"`` at a minimum).

:func:`marching_sweep` is the brute-force check: march the exact map at each frequency of a grid, starting
from the final state of the previous frequency, until the stroboscopic state settles; amplitude jumps larger
than the local trend are the sweep's jump frequencies, optionally refined by bisection on the frequency
(march from the last pre-jump state, decide whether the response stays on the branch or jumps).

Units: those of the problem (frequency [rad/s], displacement [m]; nondimensional for Kahraman-Singh).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from rattle.errors import ParameterError, SolverError

from ._checks import as_int, as_real, choice, interval
from .bifurcations import SpecialPoint
from .branch import Branch, join_branches
from .flow import march
from .orbit import Orbit, make_orbit
from .problem import PWLProblem
from .shooting import find_periodic_orbit
from .tracing import continue_orbits

__all__ = ["FrequencyResponse", "Jump", "SweepResult", "frequency_response", "marching_sweep"]


@dataclass(frozen=True)
class Jump:
    """A jump of a marching sweep (or one predicted at a fold).

    Attributes
    ----------
    direction : str
        ``"up"`` (increasing frequency) or ``"down"``.
    bracket : (float, float)
        Last frequency before and first after the jump [rad/s] (refined when ``refined``).
    amplitudes : (float, float)
        Peak-to-peak displacement before and after [m].
    periods : (int, int)
        Minimal period (in excitation periods; 0 = not periodic/settled) of the response before and after.
    refined : bool
        True if the bracket was narrowed by bisection.
    """

    direction: str
    bracket: tuple[float, float]
    amplitudes: tuple[float, float]
    periods: tuple[int, int] = (1, 1)
    refined: bool = False

    @property
    def frequency(self) -> float:
        """Midpoint of the bracket [rad/s]."""
        return 0.5 * (self.bracket[0] + self.bracket[1])


@dataclass(eq=False)
class SweepResult:
    """A brute-force frequency sweep by marching (see :func:`marching_sweep`)."""

    direction: str
    frequencies: np.ndarray
    x_max: np.ndarray
    x_min: np.ndarray
    x_rms: np.ndarray
    regimes: list[str]
    periods: np.ndarray  # minimal period found (1, 2, ... in units of T), 0 if not settled
    maps: np.ndarray  # stroboscopic maps marched at each frequency
    states: np.ndarray  # final section state at each frequency
    jumps: list[Jump] = field(default_factory=list)
    wall_time: float = 0.0

    @property
    def peak_to_peak(self) -> np.ndarray:
        """``x_max - x_min`` [m]."""
        return self.x_max - self.x_min


@dataclass(eq=False)
class FrequencyResponse:
    """Frequency response by continuation.

    Attributes
    ----------
    problem : PWLProblem
        The model (its ``frequency`` is irrelevant).
    branches : list of Branch
        Period-1 branches over the range (the first one starts at the low end from rest).
    folds : list of SpecialPoint
        Every fold of every branch (refined).
    jumps : list of (SpecialPoint, str)
        The folds where a stable part ends, with the sweep direction that jumps there.
    wall_time : float
        Seconds for the whole response.
    """

    problem: PWLProblem
    branches: list[Branch]
    folds: list[SpecialPoint]
    jumps: list[tuple[SpecialPoint, str]]
    wall_time: float

    def special_points(self, kind: str | None = None) -> list[SpecialPoint]:
        """Special points of all branches (optionally one kind)."""
        return [p for b in self.branches for p in b.points(kind)]

    def orbits_at(self, frequency: float) -> list[Orbit]:
        """All period-1 orbits of all branches at ``frequency`` (stable and unstable)."""
        return [o for b in self.branches for o in b.orbits_at(frequency)]


def _on_branches(orb: Orbit, branches: list[Branch], tol: float = 1e-6) -> bool:
    w = orb.problem.frequency
    sc = orb.problem.state_scale
    return any(np.max(np.abs(o.z0 - orb.z0) / sc) < tol for b in branches for o in b.orbits_at(w))


def frequency_response(problem: PWLProblem, omega_range: tuple[float, float] = (0.7, 1.3), *, n_probe: int = 5,
                       h_max: float = 0.05, max_points: int = 3000, extra_starts: ArrayLike | None = None
                       ) -> FrequencyResponse:
    """Period-1 frequency response by pseudo-arclength continuation in the excitation frequency.

    Parameters
    ----------
    problem : PWLProblem
        The model (any frequency).
    omega_range : (float, float)
        Frequency interval [rad/s].
    n_probe : int
        Frequencies (equispaced, ends included) where an orbit is also found from rest; one on no branch so
        far starts another branch (continued both ways).  0 disables the probe.
    h_max : float
        Largest continuation step (scaled units).
    max_points : int
        Cap on points per branch.
    extra_starts : array_like, shape (k, 3), optional
        Further starts ``(Ω, x0, x0')``: Newton from each (coexisting orbits), continued if new.

    Returns
    -------
    FrequencyResponse
    """
    tic = time.perf_counter()
    lo, hi = interval("omega_range", omega_range, lo=0.0)
    if lo <= 0.0:
        raise ParameterError("omega_range", omega_range, "frequencies > 0 rad/s")
    n_probe = as_int("n_probe", n_probe, lo=0)
    p_lo = problem.replace(frequency=lo)
    branches = [continue_orbits(p_lo, "frequency", (lo, hi), h_max=h_max, max_points=max_points)]
    starts: list[Orbit] = []
    for w in (np.linspace(lo, hi, n_probe) if n_probe else []):
        try:
            starts.append(find_periodic_orbit(problem.replace(frequency=float(w))))
        except SolverError:
            continue
    if extra_starts is not None:
        for row in np.atleast_2d(np.asarray(extra_starts, dtype=float)):
            try:
                starts.append(find_periodic_orbit(problem.replace(frequency=float(row[0])), guess=row[1:3],
                                                  use_march=False))
            except SolverError:
                continue
    for orb in starts:
        if _on_branches(orb, branches):
            continue
        halves = [continue_orbits(orb.problem, "frequency", (lo, hi), start=orb, direction=d, h_max=h_max,
                                  max_points=max_points) for d in (-1, 1)]
        branches.append(join_branches(*halves))
    folds = [p for b in branches for p in b.points("fold")]
    jumps = []
    for b in branches:
        for p in b.points("fold"):
            s_a, s_b = b.orbits[p.index].stable, b.orbits[p.index + 1].stable
            if s_a != s_b:
                jumps.append((p, "up" if p.details.get("parameter_extremum") == "max" else "down"))
    return FrequencyResponse(problem, branches, folds, jumps, time.perf_counter() - tic)


def _settle(problem: PWLProblem, z: np.ndarray, settle_tol: float, n_min: int, n_max: int
            ) -> tuple[np.ndarray, int, Orbit, int]:
    """March to steady state; the minimal period (1, 2, 3, 4, 6, 8; 0 if none) and its orbit metrics."""
    z, n, _ = march(problem, z, n_max, tol=settle_tol, n_min=n_min)
    for d in (1, 2, 3, 4, 6, 8):
        o = make_orbit(problem, z, d)
        if o.residual < (1e3 * settle_tol if d == 1 else 1e-6):
            return z, n, o, d
    return z, n, make_orbit(problem, z, 8), 0


def _jump_indices(p2p: np.ndarray, rel: float) -> list[int]:
    d = np.abs(np.diff(p2p))
    if d.size == 0:
        return []
    trend = 5.0 * float(np.median(d)) if d.size >= 5 else 0.0
    thr = max(trend, rel * float(p2p.max() - p2p.min()), 1e-12)
    return [int(k) for k in np.flatnonzero(d > thr)]


def marching_sweep(problem: PWLProblem, frequencies: ArrayLike, *, direction: str = "up",
                   z0: ArrayLike | None = None, settle_tol: float = 1e-9, n_min: int = 10, n_max: int = 800,
                   jump_threshold: float = 0.05, refine: bool = False, refine_tol: float = 1e-5,
                   refine_maps: int = 6000) -> SweepResult:
    """Brute-force sweep: march to steady state at each frequency, carrying the state from one to the next.

    Parameters
    ----------
    problem : PWLProblem
        The model.
    frequencies : array_like
        Sweep grid [rad/s]; sorted ascending for ``"up"``, descending for ``"down"`` (done here).
    direction : {"up", "down"}
        Sweep direction.
    z0 : array_like, optional
        State at the first frequency (default rest).
    settle_tol : float
        Stop marching when the scaled change of the stroboscopic state per period is below this.
    n_min, n_max : int
        Periods marched per frequency, at least / at most.
    jump_threshold : float
        A jump is a change of peak-to-peak displacement between neighbours larger than this fraction of its
        range over the sweep (and than 5 times the median change).
    refine : bool
        Narrow each jump bracket by bisection on the frequency to ``refine_tol``.
    refine_tol : float
        Width of a refined bracket [rad/s].
    refine_maps : int
        Periods marched per bisection step at most.

    Returns
    -------
    SweepResult
    """
    tic = time.perf_counter()
    direction = choice("direction", direction, ("up", "down"))
    w = np.sort(np.asarray(frequencies, dtype=float).ravel())
    if w.size < 2 or not np.all(np.isfinite(w)) or w[0] <= 0.0:
        raise ParameterError("frequencies", frequencies, "at least two finite frequencies > 0 rad/s")
    if direction == "down":
        w = w[::-1]
    z = np.zeros(2) if z0 is None else np.asarray(z0, dtype=float)
    settle_tol = as_real("settle_tol", settle_tol, lo=0.0, lo_open=True)
    rows: list[tuple[Any, ...]] = []
    for om in w:
        p = problem.replace(frequency=float(om))
        z, n, orb, d = _settle(p, z, settle_tol, n_min, n_max)
        rows.append((orb.x_max, orb.x_min, orb.x_rms, orb.regime, d, n, z.copy()))
    res = SweepResult(direction, w, np.array([r[0] for r in rows]), np.array([r[1] for r in rows]),
                      np.array([r[2] for r in rows]), [r[3] for r in rows], np.array([r[4] for r in rows]),
                      np.array([r[5] for r in rows]), np.array([r[6] for r in rows]))
    p2p = res.peak_to_peak
    for k in _jump_indices(p2p, jump_threshold):
        jump = Jump(direction, (float(w[k]), float(w[k + 1])), (float(p2p[k]), float(p2p[k + 1])),
                    (int(res.periods[k]), int(res.periods[k + 1])))
        if refine:
            jump = _refine_jump(problem, jump, res.states[k], res.states[k + 1], refine_tol, refine_maps)
        res.jumps.append(jump)
    res.wall_time = time.perf_counter() - tic
    return res


def _refine_jump(problem: PWLProblem, jump: Jump, z_a: np.ndarray, z_b: np.ndarray, tol: float,
                 n_max: int) -> Jump:
    """Bisection on the frequency: does a march from the pre-jump state stay on its attractor or leave it?

    The pre-jump attractor has minimal period ``d`` (``jump.periods[0]``), so the ``d``-period map is marched
    from its section point; "left" means farther than half the distance between the pre-jump point and the
    nearest section point of the post-jump attractor.  Not done (``refined=False``) when ``d = 0``.
    """
    d_a, d_b = jump.periods
    if d_a == 0:
        return jump
    (wa, wb), pb = jump.bracket, jump.amplitudes[1]
    sc = problem.state_scale
    p_b = problem.replace(frequency=wb)
    cloud, zc = [], z_b.copy()
    for _ in range(d_b if d_b else 8):
        cloud.append(zc)
        zc = march(p_b, zc, 1)[0]
    gap = min(float(np.max(np.abs(c - z_a) / sc)) for c in cloud)
    while abs(wb - wa) > tol:
        wm = 0.5 * (wa + wb)
        p = problem.replace(frequency=wm)
        z, done, stayed = z_a.copy(), 0, None
        while done < n_max:
            z_new, n, hist = march(p, z, 50, n_periods=d_a, tol=1e-12)
            done += n * d_a
            if float(np.max(np.abs(z_new - z_a) / sc)) > 0.5 * gap:
                stayed = False
                break
            z = z_new
            if hist and hist[-1] < 1e-12:
                stayed = True
                break
        if stayed is False:
            wb = wm
        else:
            wa, z_a = wm, z
    o = make_orbit(problem.replace(frequency=wa), z_a, d_a)
    return Jump(jump.direction, (wa, wb), (o.x_max - o.x_min, pb), jump.periods, refined=True)
