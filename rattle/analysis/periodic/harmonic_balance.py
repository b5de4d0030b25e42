"""Harmonic balance (HB) with alternating frequency-time (AFT) evaluation of the piecewise-linear force.

An independent method for the same periodic orbits: ``x(t) = a0 + Σ_{k=1}^{H} (a_k cos kωt + b_k sin kωt)``
with ``ω = Ω/ν`` (``ν`` = 1 for period-1, 2 for period-2 ...).  The linear part ``m x'' + c x' + k x`` is
exact in the frequency domain; the contact force ``f_c(x, x')`` is evaluated on ``N_t`` equispaced times and
projected back on the harmonics (AFT).  Its Jacobian uses the same samples,
``∂f̂/∂ĉ = P diag(k_c 1[|x|>b]) B + P diag(c_c 1[|x|>b]) B'``.  Residuals are scaled by ``(k + k_c) L``,
unknowns by ``L`` (``L`` the length scale of the problem).

Limits (measured in ``REPORT.md``): with no impact the motion stays in one linear region and one harmonic
is exact; with impacts the contact force has kinks, its Fourier coefficients decay only like ``k^-2``..``k^-3``,
so the HB error falls algebraically with ``H``, and the AFT sum adds an aliasing/quadrature error
``O(N_t^-2)``; the HB residual is only piecewise smooth in the coefficients (a sample enters or leaves contact),
which can stall Newton near grazing.  No stability information is computed here (use shooting).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import brentq

from rattle.errors import ParameterError, SolverError

from ._checks import as_int, as_real, interval
from .continuation import correct, pseudo_arclength, tangent
from .orbit import Orbit
from .problem import PWLProblem

__all__ = ["HBBranch", "HBSolution", "continue_harmonic_balance", "hb_error", "solve_harmonic_balance"]


class _HB:
    """Residual and Jacobian of the HB equations for fixed ``H``, ``ν``, ``N_t``."""

    def __init__(self, problem: PWLProblem, H: int, nu: int, n_time: int):
        self.p, self.H, self.nu, self.nt = problem, H, nu, n_time
        self.n = 2 * H + 1
        th = 2.0 * math.pi * np.arange(n_time) / n_time
        k = np.arange(1, H + 1)
        C, S = np.cos(np.outer(th, k)), np.sin(np.outer(th, k))
        self.B = np.empty((n_time, self.n))
        self.B[:, 0] = 1.0
        self.B[:, 1::2], self.B[:, 2::2] = C, S
        self.D1 = np.zeros((n_time, self.n))  # d/dθ basis
        self.D1[:, 1::2], self.D1[:, 2::2] = -S * k, C * k
        self.P = self.B.T / n_time
        self.P[1:] *= 2.0
        self.k = k
        self.L = problem.length_scale
        self.fs = (problem.stiffness + problem.contact_stiffness) * self.L
        self.F = self._forcing_vector(problem)

    def _forcing_vector(self, problem: PWLProblem) -> np.ndarray:
        """Fourier coefficients of ``F_m + F_a cos(Ω t + φ)`` [N] (harmonic ``ν`` of the base frequency)."""
        F = np.zeros(self.n)
        F[0] = problem.mean_force
        if self.nu <= self.H:
            F[2 * self.nu - 1] = problem.amplitude * math.cos(problem.phase)
            F[2 * self.nu] = -problem.amplitude * math.sin(problem.phase)
        return F

    def forcing(self, Omega: float) -> tuple[np.ndarray, np.ndarray]:
        """Forcing coefficients at ``Omega`` and their derivative in ``Omega`` (nonzero with a forcing law)."""
        if self.p.forcing_law is None:
            return self.F, np.zeros(self.n)
        dw = 1e-6 * Omega
        lo, hi = (self._forcing_vector(self.p.replace(frequency=Omega + s * dw)) for s in (-1.0, 1.0))
        return self._forcing_vector(self.p.replace(frequency=Omega)), (hi - lo) / (2.0 * dw)

    def linear(self, w: float) -> tuple[np.ndarray, np.ndarray]:
        """``L(ω)`` and ``dL/dω`` (block diagonal) for base frequency ``w``."""
        p, k = self.p, self.k
        Lm, dL = np.zeros((self.n, self.n)), np.zeros((self.n, self.n))
        Lm[0, 0] = p.stiffness
        kk = p.stiffness - p.mass * (k * w) ** 2
        ck = p.damping * k * w
        ia, ib = 2 * k - 1, 2 * k
        Lm[ia, ia], Lm[ib, ib], Lm[ia, ib], Lm[ib, ia] = kk, kk, ck, -ck
        dk, dc = -2.0 * p.mass * k * k * w, p.damping * k
        dL[ia, ia], dL[ib, ib], dL[ia, ib], dL[ib, ia] = dk, dk, dc, -dc
        return Lm, dL

    def residual(self, c: np.ndarray, Omega: float, jac: bool = True
                 ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
        """Unscaled residual [N], ``∂R/∂c`` [N/m] and ``∂R/∂Ω`` [N·s] at coefficients ``c`` [m]."""
        p = self.p
        w = Omega / self.nu
        x = self.B @ c
        v = w * (self.D1 @ c)
        b = p.half_backlash
        contact = (np.abs(x) > b) if b > 0.0 else np.ones(self.nt, dtype=bool)
        r = np.where(x > b, 1.0, np.where(x < -b, -1.0, 0.0)) if b > 0.0 else np.zeros(self.nt)
        f = np.where(contact, p.contact_stiffness * (x - r * b) + p.contact_damping * v, 0.0)
        Lm, dL = self.linear(w)
        F, dF = self.forcing(Omega)
        R = Lm @ c + self.P @ f - F
        if not jac:
            return R, None, None
        kt = np.where(contact, p.contact_stiffness, 0.0)
        ct = np.where(contact, p.contact_damping, 0.0)
        J = Lm + self.P @ (kt[:, None] * self.B + (ct * w)[:, None] * self.D1)
        dR = (dL @ c + self.P @ (ct * (self.D1 @ c))) / self.nu - dF
        return R, J, dR


@dataclass(eq=False)
class HBSolution:
    """A harmonic-balance orbit.

    Attributes
    ----------
    problem : PWLProblem
        The model.
    coefficients : ndarray, shape (2H+1,)
        ``[a0, a1, b1, ..., aH, bH]`` [m].
    n_harmonics : int
        ``H``.
    nu : int
        Subharmonic order ``ν`` (base frequency ``Ω/ν``).
    n_time : int
        AFT samples per period.
    residual : float
        Final scaled residual ``max |R| / ((k + k_c) L)`` [-].
    info : dict
        ``iterations``, ``residual_history``, ``wall_time`` [s].
    """

    problem: PWLProblem
    coefficients: np.ndarray
    n_harmonics: int
    nu: int
    n_time: int
    residual: float
    info: dict[str, Any] = field(default_factory=dict)

    def evaluate(self, t: ArrayLike) -> np.ndarray:
        """States ``(x, x')`` at times ``t`` [s], shape (m, 2) [m, m/s]."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        w = self.problem.frequency / self.nu
        k = np.arange(1, self.n_harmonics + 1)
        a, b = self.coefficients[1::2], self.coefficients[2::2]
        C, S = np.cos(np.outer(w * t, k)), np.sin(np.outer(w * t, k))
        return np.column_stack([self.coefficients[0] + C @ a + S @ b, w * (C @ (b * k) - S @ (a * k))])

    def extrema(self, n: int = 4096) -> tuple[float, float]:
        """``(x_max, x_min)`` over one period from ``n`` samples [m]."""
        x = self.evaluate(self.nu * self.problem.period * np.arange(n) / n)[:, 0]
        return float(x.max()), float(x.min())


def _coefficients_of(orbit: Orbit, H: int, nu: int) -> np.ndarray:
    """Fourier coefficients ``[a0, a1, b1, ...]`` of an orbit's displacement, by quadrature on its samples."""
    if orbit.n_periods != nu:
        raise ParameterError("guess", orbit, f"an orbit with n_periods = {nu}")
    n = max(4096, 8 * H)
    t, y = orbit.sample(n)
    th = (orbit.problem.frequency / nu) * t
    k = np.arange(1, H + 1)
    c = np.empty(2 * H + 1)
    c[0] = y[:, 0].mean()
    c[1::2] = 2.0 * np.cos(np.outer(k, th)) @ y[:, 0] / n
    c[2::2] = 2.0 * np.sin(np.outer(k, th)) @ y[:, 0] / n
    return c


def _default_ntime(H: int) -> int:
    return int(max(256, 2 ** math.ceil(math.log2(32 * (H + 1)))))


def _guess(problem: PWLProblem, H: int, nu: int, guess: Any) -> np.ndarray:
    if isinstance(guess, Orbit):
        return _coefficients_of(guess, H, nu)
    if isinstance(guess, HBSolution):
        c = np.zeros(2 * H + 1)
        m = min(c.size, guess.coefficients.size)
        c[:m] = guess.coefficients[:m]
        return c
    if guess is not None:
        c = np.asarray(guess, dtype=float).ravel()
        if c.shape != (2 * H + 1,) or not np.all(np.isfinite(c)):
            raise ParameterError("guess", guess, f"an Orbit, an HBSolution or {2 * H + 1} finite coefficients")
        return c.copy()
    # the in-contact (drive side) linear response
    _, K, F0 = problem.region_coefficients(1)
    C = problem.damping + problem.contact_damping
    c = np.zeros(2 * H + 1)
    c[0] = F0 / K
    if nu <= H:
        Hc = problem.amplitude * complex(math.cos(problem.phase), math.sin(problem.phase)) / complex(
            K - problem.mass * problem.frequency**2, C * problem.frequency)
        c[2 * nu - 1], c[2 * nu] = Hc.real, -Hc.imag
    return c


def solve_harmonic_balance(problem: PWLProblem, n_harmonics: int, *, guess: Any = None, nu: int = 1,
                           n_time: int | None = None, tol: float = 1e-12, max_iter: int = 60) -> HBSolution:
    """Solve the HB equations by damped Newton.

    Parameters
    ----------
    problem : PWLProblem
        The model.
    n_harmonics : int
        ``H`` >= ``ν``.
    guess : Orbit, HBSolution or array_like, optional
        Start: an orbit's Fourier coefficients, a previous HB solution (padded/truncated) or coefficients;
        default the in-contact linear response.
    nu : int
        Subharmonic order (base frequency ``Ω/ν``).
    n_time : int, optional
        AFT samples (default ``max(256, 2^⌈log2 32(H+1)⌉)``).
    tol : float
        On the scaled residual ``max |R| / ((k + k_c) L)``.
    max_iter : int
        Newton iterations.

    Returns
    -------
    HBSolution

    Raises
    ------
    SolverError
        Newton failed (``diagnostics["residual_history"]``).
    """
    tic = time.perf_counter()
    H = as_int("n_harmonics", n_harmonics)
    nu = as_int("nu", nu)
    if H < nu:
        raise ParameterError("n_harmonics", n_harmonics, f">= nu = {nu} (the forcing harmonic)")
    nt = _default_ntime(H) if n_time is None else as_int("n_time", n_time, lo=2 * H + 2)
    hb = _HB(problem, H, nu, nt)
    c = _guess(problem, H, nu, guess)
    hist: list[float] = []
    R, J, _ = hb.residual(c, problem.frequency)
    for _it in range(max_iter + 1):
        nr = float(np.max(np.abs(R))) / hb.fs
        hist.append(nr)
        if nr < tol:
            return HBSolution(problem, c, H, nu, nt, nr, {"iterations": len(hist) - 1, "residual_history": hist,
                                                           "wall_time": time.perf_counter() - tic})
        try:
            d = np.linalg.solve(J, -R)
        except np.linalg.LinAlgError:
            d = np.linalg.lstsq(J, -R, rcond=None)[0]
        alpha = 1.0
        while alpha > 1.0 / 1024:
            c_try = c + alpha * d
            R_try, J_try, _ = hb.residual(c_try, problem.frequency)
            if float(np.max(np.abs(R_try))) / hb.fs < (1.0 - 1e-4 * alpha) * nr:
                c, R, J = c_try, R_try, J_try
                break
            alpha *= 0.5
        else:
            break
    raise SolverError(f"harmonic balance (H = {H}) did not converge", {"residual_history": hist})


def hb_error(hb: HBSolution, orbit: Orbit, n: int = 4096) -> float:
    """``max_t |x_HB(t) - x(t)|`` over one period, in units of the length scale ``L`` [-]."""
    t, y = orbit.sample(n)
    return float(np.max(np.abs(hb.evaluate(t)[:, 0] - y[:, 0]))) / orbit.problem.length_scale


@dataclass(eq=False)
class HBBranch:
    """A branch of HB solutions continued in the excitation frequency (no stability information)."""

    frequencies: np.ndarray
    coefficients: np.ndarray
    x_max: np.ndarray
    x_min: np.ndarray
    folds: list[float]
    n_harmonics: int
    status: str
    wall_time: float


def continue_harmonic_balance(problem: PWLProblem, n_harmonics: int, omega_range: tuple[float, float], *,
                              nu: int = 1, n_time: int | None = None, h0: float = 0.01, h_max: float = 0.05,
                              max_points: int = 3000, tol: float = 1e-10, guess: Any = None) -> HBBranch:
    """Pseudo-arclength continuation of HB solutions in Ω from the low end of ``omega_range``.

    ``guess`` starts the first HB solve (see :func:`solve_harmonic_balance`; e.g. a shooting orbit at the low
    end when the in-contact linear start does not converge).  Folds are the sign changes of the Ω-component of
    the tangent, refined on the arc by Brent's method.
    """
    tic = time.perf_counter()
    lo, hi = interval("omega_range", omega_range, lo=0.0)
    H = as_int("n_harmonics", n_harmonics)
    tol = as_real("tol", tol, lo=0.0, lo_open=True)
    p0 = problem.replace(frequency=lo)
    sol = solve_harmonic_balance(p0, H, nu=nu, n_time=n_time, guess=guess)
    hb = _HB(p0, H, nu, sol.n_time)
    Ls, ws = hb.L, lo

    def fun(u: np.ndarray) -> tuple[np.ndarray, np.ndarray, None]:
        R, J, dR = hb.residual(u[:-1] * Ls, u[-1] * ws)
        return R / hb.fs, np.column_stack([J * Ls, dR * ws]) / hb.fs, None

    u0 = np.concatenate([sol.coefficients / Ls, [1.0]])
    d = np.zeros(u0.size)
    d[-1] = 1.0
    pts, status = pseudo_arclength(fun, u0, d, h0=h0, h_max=h_max, max_points=max_points, tol=tol,
                                   bounds=(lo / ws, hi / ws))
    U = np.array([p.u for p in pts])
    T = np.array([p.tangent for p in pts])
    folds = []
    for i in range(len(pts) - 1):
        if T[i, -1] * T[i + 1, -1] < 0.0:
            t_i, u_i = T[i], U[i]
            s1 = float(t_i @ (U[i + 1] - u_i))

            def on_arc(s: float, t_i: np.ndarray = t_i, u_i: np.ndarray = u_i, s1: float = s1, i: int = i):
                got = correct(fun, u_i + (s / s1) * (U[i + 1] - u_i), t_i, float(t_i @ u_i) + s, tol=tol,
                              max_iter=20)
                if got is None:
                    raise SolverError("HB fold refinement: corrector failed", {"s": s})
                return got

            try:
                s = brentq(lambda s, t_i=t_i: tangent(on_arc(s)[2], t_i)[-1], 0.0, s1, xtol=1e-13)
                folds.append(float(on_arc(s)[0][-1] * ws))
            except (SolverError, ValueError):
                folds.append(float(0.5 * (U[i, -1] + U[i + 1, -1]) * ws))
    coef = U[:, :-1] * Ls
    xmax, xmin = [], []
    for k, u in enumerate(U):
        s = HBSolution(problem.replace(frequency=float(u[-1] * ws)), coef[k], H, nu, hb.nt, 0.0)
        a, b = s.extrema(1024)
        xmax.append(a)
        xmin.append(b)
    return HBBranch(U[:, -1] * ws, coef, np.array(xmax), np.array(xmin), folds, H, status,
                    time.perf_counter() - tic)
