"""Pseudo-arclength continuation of ``R(u) = 0``, ``u = (y, λ) ∈ R^{n+1}``, with step control.

Generic and dimension-free: the caller passes ``fun(u) -> (R, J, data)`` in *scaled* unknowns (``J = ∂R/∂u``,
shape ``(n, n+1)``, the parameter last) and gets back the list of accepted points.  Predictor: the unit tangent
``t`` (null vector of ``J``, oriented by the previous one); corrector: Newton on ``R(u) = 0`` with one linear
constraint ``c·u = value`` (Keller's pseudo-arclength ``c = t``, the parameter bound ``c = e_λ``, or a plane
across the branch for the refinement of special points).  Step control: grow after quick convergence,
shrink on failure or when the tangent turns by more than ``max_angle`` in one step, stop below ``h_min``.
Because the parameter is an unknown, folds are passed like any other point.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from rattle.errors import ParameterError, SolverError

__all__ = ["ContinuationPoint", "correct", "pseudo_arclength", "tangent"]

Fun = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray, Any]]


@dataclass
class ContinuationPoint:
    """One accepted point: scaled unknowns ``u``, unit tangent, the data ``fun`` returned, corrector iterations."""

    u: np.ndarray
    tangent: np.ndarray
    data: Any
    iterations: int
    step: float
    on_bound: bool = False


def tangent(J: np.ndarray, t_prev: np.ndarray) -> np.ndarray:
    """Unit null vector of ``J`` (shape (n, n+1)) with ``t · t_prev > 0``."""
    A = np.vstack([J, t_prev])
    rhs = np.zeros(A.shape[0])
    rhs[-1] = 1.0
    try:
        x = np.linalg.solve(A, rhs)
    except np.linalg.LinAlgError:
        x = None
    if x is None or not np.all(np.isfinite(x)):
        _, _, vt = np.linalg.svd(J)
        x = vt[-1] * (1.0 if vt[-1] @ t_prev >= 0.0 else -1.0)
    return x / np.linalg.norm(x)


def correct(fun: Fun, u: np.ndarray, c: np.ndarray, value: float, *, tol: float = 1e-11, max_iter: int = 8,
            max_step: float = math.inf) -> tuple[np.ndarray, np.ndarray, np.ndarray, Any, int] | None:
    """Newton on ``[R(u); c·u - value] = 0`` from ``u``; returns ``(u, R, J, data, iterations)`` or None.

    Converged when ``max |R| < tol`` and the last update is below ``sqrt(tol)`` (scaled units).
    """
    u = np.array(u, dtype=float)
    last = math.inf
    for it in range(max_iter + 1):
        try:
            R, J, data = fun(u)
        except (ParameterError, SolverError):
            return None
        if not (np.all(np.isfinite(R)) and np.all(np.isfinite(J))):
            return None
        g = float(c @ u - value)
        if float(np.max(np.abs(R))) < tol and abs(g) < tol and last < math.sqrt(tol):
            return u, R, J, data, it
        if it == max_iter:
            return None
        A = np.vstack([J, c])
        try:
            du = np.linalg.solve(A, -np.concatenate([R, [g]]))
        except np.linalg.LinAlgError:
            return None
        if not np.all(np.isfinite(du)):
            return None
        last = float(np.max(np.abs(du)))
        if last > max_step:
            return None
        u = u + du
    return None


def pseudo_arclength(fun: Fun, u0: np.ndarray, direction: np.ndarray, *, h0: float = 0.02, h_min: float = 1e-7,
                     h_max: float = 0.1, max_points: int = 2000, bounds: tuple[float, float] = (-math.inf, math.inf),
                     tol: float = 1e-11, max_angle: float = 0.3, max_corrector: int = 8,
                     stop: Callable[[ContinuationPoint], bool] | None = None
                     ) -> tuple[list[ContinuationPoint], str]:
    """Follow the branch of ``R(u) = 0`` through ``u0`` (scaled unknowns, parameter last).

    Parameters
    ----------
    fun : callable
        ``u -> (R (n,), J (n, n+1), data)``; may raise ``ParameterError``/``SolverError`` (then the step fails).
    u0 : ndarray, shape (n+1,)
        A solution (it is corrected first, at its parameter value).
    direction : ndarray, shape (n+1,)
        Initial orientation of the tangent (e.g. ``+e_λ`` for increasing parameter).
    h0, h_min, h_max : float
        First, smallest and largest arclength step (scaled units).
    max_points : int
        Cap on the number of points.
    bounds : (float, float)
        Stop when the (scaled) parameter leaves this interval; the last point is put on the bound.
    tol : float
        Corrector tolerance on ``max |R|``.
    max_angle : float
        Largest turn of the tangent in one step [rad]; larger turns are retried with half the step.
    max_corrector : int
        Corrector iterations per step.
    stop : callable, optional
        ``point -> bool``; True ends the continuation after that point.

    Returns
    -------
    (points, status)
        Accepted points and why it ended: ``"bound"``, ``"max_points"``, ``"step too small"``, ``"stopped"``.

    Raises
    ------
    SolverError
        ``u0`` is not (close to) a solution.
    """
    u0 = np.asarray(u0, dtype=float)
    e_par = np.zeros(u0.size)
    e_par[-1] = 1.0
    first = correct(fun, u0, e_par, float(u0[-1]), tol=tol, max_iter=2 * max_corrector)
    if first is None:
        raise SolverError("continuation: the start point is not a solution", {"u0": u0.tolist()})
    u, _, J, data, its = first
    t = tangent(J, np.asarray(direction, dtype=float))
    pts = [ContinuationPoint(u, t, data, its, 0.0)]
    h = h0
    lo, hi = bounds
    cos_max = math.cos(max_angle)
    while len(pts) < max_points:
        pred = u + h * t
        out = correct(fun, pred, t, float(t @ pred), tol=tol, max_iter=max_corrector, max_step=max(4.0 * h, 1e-3))
        if out is not None:
            u_new, _, J_new, data_new, its = out
            t_new = tangent(J_new, t)
            if t_new @ t < cos_max and h > h_min:
                out = None
        if out is None:
            h *= 0.5
            if h < h_min:
                return pts, "step too small"
            continue
        lam = u_new[-1]
        if lam < lo or lam > hi:
            bnd = lo if lam < lo else hi
            w = (bnd - u[-1]) / (lam - u[-1])
            got = correct(fun, u + w * (u_new - u), e_par, bnd, tol=tol, max_iter=2 * max_corrector)
            if got is not None:
                ub, _, Jb, db, itb = got
                pts.append(ContinuationPoint(ub, tangent(Jb, t), db, itb, h, on_bound=True))
            return pts, "bound"
        pts.append(ContinuationPoint(u_new, t_new, data_new, its, h))
        if stop is not None and stop(pts[-1]):
            return pts, "stopped"
        u, t = u_new, t_new
        h = min(h_max, h * (1.6 if its <= 2 else 1.2 if its == 3 else 1.0 if its == 4 else 0.7))
    return pts, "max_points"
