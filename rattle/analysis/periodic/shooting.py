"""Robust periodic solves by shooting on the exact stroboscopic map.

The residual is ``R(z) = P_N(z) - z`` with ``P_N`` the exact flow over ``N`` excitation periods; its Jacobian
``Φ - I`` comes with the flow (monodromy with saltation).  :func:`find_periodic_orbit` combines

1. a transient march of the map into the basin of an attractor (skipped, or tried second, with a guess);
2. damped Newton in the scaled state ``z / (L, L ω_ref)``: backtracking on ``|R|``, a cap on the step,
   and a singularity check of ``Φ - I`` (smallest singular value; a multiplier near +1 means a fold), where
   a Levenberg-Marquardt step replaces the Newton step;
3. fallbacks: longer marches and a second start, until the attempts are used up; then a
   :class:`rattle.SolverError` carrying every attempt's residual history.

No ``LinAlgError`` or non-finite value leaves this module.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from rattle.errors import ParameterError, SolverError

from ._checks import as_int, as_real, as_state
from .flow import march, period_map
from .orbit import Orbit, make_orbit
from .problem import PWLProblem

__all__ = ["find_periodic_orbit", "newton_periodic"]

_MAX_STEP = 4.0  # largest Newton step, in units of the state scale


def _scaled_jacobian(phi: np.ndarray, sc: np.ndarray) -> np.ndarray:
    return (phi - np.eye(2)) * sc[None, :] / sc[:, None]


def _step(J: np.ndarray, r: np.ndarray, sing_tol: float) -> tuple[np.ndarray, bool]:
    """Newton step ``-J⁻¹ r`` or, if ``J`` is (nearly) singular, a Levenberg-Marquardt step; flag = singular."""
    try:
        s = np.linalg.svd(J, compute_uv=False)
        singular = not (s[-1] > sing_tol * s[0])
        if not singular:
            d = np.linalg.solve(J, -r)
            if np.all(np.isfinite(d)):
                return d, False
        mu = max(1e-8 * s[0] ** 2, 1e-300)
        d = np.linalg.solve(J.T @ J + mu * np.eye(J.shape[1]), -J.T @ r)
    except np.linalg.LinAlgError:
        d, singular = -r, True
    if not np.all(np.isfinite(d)):
        d = -r
    return d, True if singular else singular


def newton_periodic(problem: PWLProblem, z0: ArrayLike, *, n_periods: int = 1, t0: float = 0.0,
                    tol: float = 1e-11, max_iter: int = 30, sing_tol: float = 1e-10
                    ) -> tuple[np.ndarray | None, dict[str, Any]]:
    """Damped Newton on ``P_N(z) - z = 0`` from ``z0``; returns ``(z or None, diagnostics)``.

    Parameters
    ----------
    problem : PWLProblem
        The model.
    z0 : array_like, shape (2,)
        Start ``(x, x')`` [m, m/s].
    n_periods : int
        ``N``: the orbit's period in excitation periods.
    t0 : float
        Section time [s].
    tol : float
        Convergence when ``max |P(z) - z| / state_scale < tol`` [-].
    max_iter : int
        Iteration cap.
    sing_tol : float
        ``Φ - I`` (scaled) counts as singular when its singular-value ratio is below this.

    Returns
    -------
    (z, diagnostics)
        ``z`` is None when Newton failed; ``diagnostics`` has ``residual_history``, ``iterations``,
        ``singular_steps`` and ``reason``.
    """
    sc = problem.state_scale
    z = np.asarray(z0, dtype=float).copy()
    hist: list[float] = []
    n_sing = 0
    reason = "iteration cap"
    res = period_map(problem, z, n_periods, t0)
    r = (res.z - z) / sc
    for it in range(max_iter + 1):
        nr = float(np.max(np.abs(r)))
        hist.append(nr)
        if nr < tol:
            return z, {"residual_history": hist, "iterations": it, "singular_steps": n_sing, "reason": "converged"}
        if it == max_iter:
            break
        d, sing = _step(_scaled_jacobian(res.monodromy, sc), r, sing_tol)
        n_sing += int(sing)
        size = float(np.max(np.abs(d)))
        if size > _MAX_STEP:
            d *= _MAX_STEP / size
        alpha, accepted = 1.0, False
        while alpha >= 1.0 / 256:
            z_try = z + alpha * d * sc
            try:
                res_try = period_map(problem, z_try, n_periods, t0)
            except SolverError:
                alpha *= 0.5
                continue
            r_try = (res_try.z - z_try) / sc
            if float(np.max(np.abs(r_try))) < (1.0 - 1e-4 * alpha) * nr:
                z, res, r, accepted = z_try, res_try, r_try, True
                break
            alpha *= 0.5
        if not accepted:
            reason = "line search failed (no decrease of |P(z) - z|)"
            break
    return None, {"residual_history": hist, "iterations": len(hist) - 1, "singular_steps": n_sing, "reason": reason}


def find_periodic_orbit(problem: PWLProblem, guess: ArrayLike | Orbit | None = None, *, n_periods: int = 1,
                        t0: float = 0.0, tol: float = 1e-11, max_iter: int = 30, use_march: bool = True,
                        transient: tuple[int, ...] = (30, 300, 3000), march_tol: float = 1e-3) -> Orbit:
    """A period-``N`` orbit, robustly: Newton from a guess, transient march into a basin, damped Newton, fallbacks.

    Parameters
    ----------
    problem : PWLProblem
        The model (units as its fields).
    guess : array_like (x, x') or Orbit, optional
        Start state at ``t0`` [m, m/s] (or an orbit, e.g. at a nearby parameter).  With a guess, Newton is
        tried from it first (this reaches unstable and coexisting orbits); the default start is rest,
        ``(0, 0)``, from which the map is first marched.
    n_periods : int
        Orbit period in excitation periods (1: period-1; 2: period-2 ...).
    t0 : float
        Section time [s].
    tol : float
        Newton tolerance on ``max |P(z) - z| / state_scale`` [-].
    max_iter : int
        Newton iterations per attempt.
    use_march : bool
        Allow the transient march (False: Newton from the guess only).
    transient : tuple of int
        Cumulative map counts of the successive marching stages; Newton is attempted after each.
    march_tol : float
        A stage ends early once the scaled change of the state per map is below this [-].

    Returns
    -------
    Orbit
        With ``info["strategy"]``, ``info["attempts"]`` and the Newton ``residual_history``.

    Raises
    ------
    ParameterError
        Bad input.
    SolverError
        No attempt converged; ``diagnostics["attempts"]`` lists each attempt and its residual history.

    Examples
    --------
    >>> from rattle.analysis.periodic import kahraman_singh
    >>> orb = find_periodic_orbit(kahraman_singh(amplitude=0.1, frequency=0.9))
    >>> orb.regime, orb.stable
    ('single_sided', True)
    """
    if not isinstance(problem, PWLProblem):
        raise ParameterError("problem", problem, "a rattle.analysis.periodic.PWLProblem")
    n_periods = as_int("n_periods", n_periods)
    t0 = as_real("t0", t0, unit="s")
    tol = as_real("tol", tol, lo=0.0, lo_open=True)
    max_iter = as_int("max_iter", max_iter)
    march_tol = as_real("march_tol", march_tol, lo=0.0, lo_open=True)
    try:
        stages = [as_int("transient", int(n), lo=0) for n in transient]
    except (TypeError, ValueError):
        raise ParameterError("transient", transient, "a tuple of non-negative integers") from None
    if isinstance(guess, Orbit):
        z_start = np.array(guess.z0, dtype=float)
    else:
        z_start = np.zeros(2) if guess is None else as_state("guess", guess)
    attempts: list[dict[str, Any]] = []

    def attempt(z: np.ndarray, strategy: str, extra: dict[str, Any]) -> Orbit | None:
        try:
            zs, diag = newton_periodic(problem, z, n_periods=n_periods, t0=t0, tol=tol, max_iter=max_iter)
        except SolverError as exc:
            zs, diag = None, {"residual_history": [], "reason": f"flow failed: {exc}"}
        attempts.append({"strategy": strategy, **extra, **diag})
        if zs is None:
            return None
        return make_orbit(problem, zs, n_periods, t0, {"strategy": strategy, "attempts": attempts, **extra, **diag})

    if guess is not None:
        orb = attempt(z_start, "newton from guess", {})
        if orb is not None:
            return orb
    if use_march:
        starts = [z_start] if guess is None else [z_start, np.zeros(2)]
        sc = problem.state_scale
        for k, z_s in enumerate(starts):
            z, done = z_s, 0
            for stage in stages:
                if stage > done:
                    try:
                        z, n, hist = march(problem, z, stage - done, n_periods=n_periods, tol=march_tol)
                    except SolverError as exc:
                        attempts.append({"strategy": "march", "reason": f"flow failed: {exc}",
                                         "residual_history": []})
                        break
                    done += n
                    if not np.all(np.isfinite(z)) or np.max(np.abs(z) / sc) > 1e12:
                        attempts.append({"strategy": "march", "reason": "unbounded response",
                                         "residual_history": hist})
                        break
                name = f"march {done} maps" + (" from rest" if k else "") + " + damped Newton"
                orb = attempt(z, name, {"transient_maps": done})
                if orb is not None:
                    return orb
    hist_all = [a.get("residual_history", []) for a in attempts]
    last = next((h for h in reversed(hist_all) if h), [math.inf])
    raise SolverError(f"no period-{n_periods} orbit found at {problem!r} after {len(attempts)} attempts "
                      f"(last residual {last[-1]:.3g})",
                      {"attempts": attempts, "residual_history": last, "problem": problem})
