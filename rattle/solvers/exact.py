"""Exact piecewise closed-form solution of the rattle SDOF (constant mesh stiffness).

Governing equation (Zhao 2002, §2.4.2, eq 2.10/2.11 in the sign of :mod:`rattle.conventions`):

.. math::

    \\ddot q + \\frac{f_n(q,\\dot q)}{m_e} = u(t), \\qquad
    u(t) = r_{b,1}\\ddot\\theta_1(t) + \\frac{\\tau_d}{r_{b,2} m_e}
         = P_0 + P_1 (t - t_a) + \\sum_j G_j \\sin(\\omega_j t + \\varphi_j),

for a drive that is, piece by piece, linear plus a sum of sines
(:class:`rattle.pair.HarmonicDrive`, :class:`rattle.pair.PiecewiseLinearDrive`).
In each contact region the equation is linear with constant coefficients, so
the motion is known in closed form:

* free flight ``|q| <= b`` (no force, and no damping, eq 2.11)::

      q = q0 + v0 τ + P0 τ²/2 + P1 τ³/6 − Σ_j (G_j/ω_j²)[sin θ_j(t) − sin θ_j0 − ω_j τ cos θ_j0]

* contact on side ``s = ±1`` with ``x = q − s b``, ``σ = c/(2 m_e)``,
  ``ω_n² = k/m_e``, ``ω_d = sqrt(ω_n² − σ²)`` (underdamped, ζ < 1)::

      x = e^{−στ}(α cos ω_d τ + β sin ω_d τ) + p0 + p1 τ + Σ_j G_j Im(H_j e^{iθ_j(t)}),
      H_j = 1/(ω_n² − ω_j² + 2iσω_j),  p1 = P1/ω_n²,  p0 = (P0 − 2σ p1)/ω_n²,

  the damped oscillator's homogeneous solution plus its particular solutions
  (e.g. Meirovitch, *Elements of Vibration Analysis*, ch. 3; the
  piecewise approach of Theodossiades & Natsiavas 2000).

Switch times.  The next switch is the first root of the signed distance
``h(τ) > 0`` to the region's boundaries.  It is found by *certified marching*:
with a bound ``M >= |h''|`` on the rest of the segment (free flight:
``max|P| + Σ|G_j|``; contact: ``R ω_n² e^{−στ} + Σ|G_j||H_j|ω_j²`` with ``R`` the
homogeneous amplitude), Taylor's theorem gives ``h(τ+s) >= C + B s − M s²/2``
with ``C = h(τ)``, ``B = h'(τ)``, so no root can lie before the positive root
``s*`` of that quadratic.  Stepping by ``s*`` therefore never jumps over a
crossing, not even a grazing double crossing, and near a simple root the
iteration converges quadratically from the inside (``h`` shrinks like ``h²``),
so the root is obtained to round-off (a few ulp of ``t``) without a separate
bracketing stage.  Far from the boundaries the steps are long, so the
per-switch cost is a handful of closed-form evaluations.

Dense output is produced only at the requested ``t_eval`` by one vectorised
evaluation of the stored segment coefficients.
"""

from __future__ import annotations

import cmath
import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from rattle.conventions import COAST, DRIVE, FREE
from rattle.errors import ParameterError, SolverError, check_positive
from rattle.pair import (
    HarmonicDrive,
    PiecewiseLinearDrive,
    RattlePair,
    _check_t_eval,
    _check_t_span,
    _check_y0,
)
from rattle.result import ContactEvent, Solution

__all__ = ["EXACT_DRIVES", "PerturbationGrowth", "perturbation_growth", "solve_pair_exact"]

#: Drive types the exact solver understands.
EXACT_DRIVES = (HarmonicDrive, PiecewiseLinearDrive)
_EPS = np.finfo(float).eps
_MAX_MARCH = 200_000  # marching steps per segment before giving up


@dataclass(frozen=True)
class _Model:
    b: float
    sigma: float
    wn2: float
    wd: float
    k: float
    c: float
    harm: tuple[tuple[float, float, float], ...]  # (G [m/s²], w [rad/s], phi [rad])
    hp: tuple[tuple[float, float], ...]  # (G Re H, G Im H) [m]
    mp: float  # bound of |x_p''| of the harmonic particular solution [m/s²]
    mp3: float  # bound of |x_p'''| of the harmonic particular solution [m/s³]
    gsum: float  # Σ|G_j| [m/s²]
    gsum3: float  # Σ|G_j| ω_j [m/s³]
    t_fast: float  # fastest time scale [s]


def _build_model(pair: RattlePair, drive: HarmonicDrive | PiecewiseLinearDrive) -> _Model:
    m = pair.effective_mass
    k = float(pair.stiffness)
    c = pair.damping
    sigma = c / (2.0 * m)
    wn2 = k / m
    if sigma * sigma >= wn2:
        raise ParameterError("pair.damping_ratio", pair.zeta, "< 1 (the exact solver handles underdamped contact only)")
    wd = math.sqrt(wn2 - sigma * sigma)
    r1 = pair.base_radius_driving
    harm, hp = [], []
    mp = mp3 = 0.0
    for a, w, p in zip(drive.amplitudes, drive.frequencies, drive.phases, strict=True):
        g = r1 * float(a)
        if g == 0.0:
            continue
        w = float(w)
        den = complex(wn2 - w * w, 2.0 * sigma * w)
        if abs(den) <= 1e-12 * wn2:  # undamped resonance: no bounded particular solution
            raise ParameterError("drive.frequencies", w, "not equal to the undamped contact natural frequency")
        h = 1.0 / den
        harm.append((g, w, float(p)))
        hp.append((g * h.real, g * h.imag))
        mp += abs(g) * abs(h) * w * w
        mp3 += abs(g) * abs(h) * w * w * w
    gsum = sum(abs(g) for g, _, _ in harm)
    gsum3 = sum(abs(g) * w for g, w, _ in harm)
    wmax = max([math.sqrt(wn2)] + [w for _, w, _ in harm])
    return _Model(pair.half_backlash, sigma, wn2, wd, k, c, tuple(harm), tuple(hp), mp, mp3, gsum, gsum3, 1.0 / wmax)


# ---------------------------------------------------------------- free flight
def _march_free(
    mod: _Model, ts: float, q0: float, v0: float, a0: float, a1: float, tau_max: float, start: int | None
) -> tuple[float, int | None, float, float]:
    """First boundary hit in free flight: ``(tau, index or None, q, v)``; index 0 → +b, 1 → −b.

    ``q = q0 + v0 τ + a0 τ²/2 + a1 τ³/6 − Σ_j [Im(W_j E_j) − Im W_j − ω_j τ Re W_j]`` with
    ``W_j = (G_j/ω_j²) e^{iθ_j0}``, ``E_j = e^{iω_j τ}``.
    """
    b = mod.b
    cexp = cmath.exp
    harm = []
    for g, w, p in mod.harm:
        wj = (g / (w * w)) * cexp(complex(0.0, w * ts + p))
        harm.append((wj, wj.imag, w * wj.real, w, complex(0.0, w)))
    M = max(abs(a0), abs(a0 + a1 * tau_max)) + mod.gsum
    ha0, sa1, ha1 = 0.5 * a0, a1 / 6.0, 0.5 * a1
    sqrt, inf = math.sqrt, math.inf
    kick = 1e-12 * mod.t_fast
    tol0 = 2.5 * _EPS
    tau = 0.0
    q, v = q0, v0
    for _ in range(_MAX_MARCH):
        cu, cl = b - q, q + b
        if tau == 0.0:
            if start == 0:
                cu = 0.0
            elif start == 1:
                cl = 0.0
        elif cu <= 0.0:
            return tau, 0, b, v
        elif cl <= 0.0:
            return tau, 1, -b, v
        # certified step: C + B s - M s²/2 > 0 on [0, s) for both boundaries (M >= |q''|)
        if M > 0.0:
            bu = -v
            d_ = sqrt(bu * bu + 2.0 * M * cu)
            su = (bu + d_) / M if bu >= 0.0 else 2.0 * cu / (d_ - bu)
            d_ = sqrt(v * v + 2.0 * M * cl)
            sl = (v + d_) / M if v >= 0.0 else 2.0 * cl / (d_ - v)
        else:
            su = inf if v <= 0.0 else cu / v
            sl = inf if v >= 0.0 else cl / -v
        if tau == 0.0 and start is not None:
            if start == 0:
                su = max(su, kick)
            else:
                sl = max(sl, kick)
        s = su if su < sl else sl
        if tau > 0.0 and s <= tol0 * abs(ts + tau):
            return (tau, 0, b, v) if su <= sl else (tau, 1, -b, v)
        tau += s
        if tau >= tau_max:
            tau = tau_max
            q, v = _free_state(q0, v0, a0, a1, harm, tau)
            return tau, None, q, v
        q = q0 + tau * (v0 + tau * (ha0 + tau * sa1))
        v = v0 + tau * (a0 + ha1 * tau)
        for wj, wim, wre_w, w, iw in harm:
            we = wj * cexp(iw * tau)
            q -= we.imag - wim - tau * wre_w
            v -= w * (we.real - wj.real)
    raise SolverError("free-flight switch search did not converge", {"t": ts + tau, "q": q, "v": v})


def _free_state(
    q0: float, v0: float, a0: float, a1: float, harm: list[tuple[Any, ...]], tau: float
) -> tuple[float, float]:
    q = q0 + tau * (v0 + tau * (0.5 * a0 + tau * a1 / 6.0))
    v = v0 + tau * (a0 + 0.5 * a1 * tau)
    for wj, wim, wre_w, w, iw in harm:
        we = wj * cmath.exp(iw * tau)
        q -= we.imag - wim - tau * wre_w
        v -= w * (we.real - wj.real)
    return q, v


# -------------------------------------------------------------------- contact
def _contact_coeffs(
    mod: _Model, ts: float, x0: float, v0: float, a0: float, a1: float
) -> tuple[float, float, float, float, list[tuple[complex, complex, complex]]]:
    """Homogeneous ``(α, β)``, particular ``(p0, p1)`` and harmonic ``(Q_j, iω_j Q_j, iω_j)`` of a contact segment.

    The harmonic particular part is ``Re(Q_j e^{iω_j τ})`` with ``Q_j = −i G_j H_j e^{iθ_j0}``.
    """
    p1 = a1 / mod.wn2
    p0 = (a0 - 2.0 * mod.sigma * p1) / mod.wn2
    xp, vp = p0, p1
    harm = []
    for (_g, w, p), (ghr, ghi) in zip(mod.harm, mod.hp, strict=True):
        qj = complex(ghi, -ghr) * cmath.exp(complex(0.0, w * ts + p))
        iw = complex(0.0, w)
        xp += qj.real
        vp += (iw * qj).real
        harm.append((qj, iw * qj, iw))
    alpha = x0 - xp
    beta = (v0 - vp + mod.sigma * alpha) / mod.wd
    return alpha, beta, p0, p1, harm


def _march_contact(
    mod: _Model, side: int, ts: float, x0: float, v0: float, a0: float, a1: float, tau_max: float, start: bool
) -> tuple[float, bool, float, float, tuple[float, float, float, float]]:
    """First exit from contact on ``side``: ``(tau, hit, q, v, (α, β, p0, p1))``.

    ``x = Re(Z e^{λτ}) + p0 + p1 τ + Σ_j Re(Q_j e^{iω_j τ})`` with ``Z = α − iβ``, ``λ = −σ + iω_d``.
    """
    alpha, beta, p0, p1, harm = _contact_coeffs(mod, ts, x0, v0, a0, a1)
    sg = float(side)
    lam = complex(-mod.sigma, mod.wd)
    zc = complex(sg * alpha, -sg * beta)  # side-signed homogeneous amplitude
    zl = zc * lam
    hs = [(sg * qj, sg * iwq, iw) for qj, iwq, iw in harm]
    p0s, p1s = sg * p0, sg * p1
    r0 = abs(zc)
    rw2 = r0 * mod.wn2
    mp = mod.mp
    cexp, sqrt, inf = cmath.exp, math.sqrt, math.inf
    kick = 1e-12 * mod.t_fast
    tol0 = 2.5 * _EPS
    coef = (alpha, beta, p0, p1)
    tau = 0.0
    C, B = sg * x0, sg * v0  # signed distance into contact and its rate
    e = 1.0
    for _ in range(_MAX_MARCH):
        if tau == 0.0:
            if start:
                C = 0.0
        elif C <= 0.0:
            return tau, True, sg * mod.b, sg * B, coef
        # certified step: C + B s - M s²/2 > 0 on [0, s) with M >= |x''| on the rest
        M = rw2 * e + mp
        if M > 0.0:
            d_ = sqrt(B * B + 2.0 * M * C)
            s = (B + d_) / M if B >= 0.0 else 2.0 * C / (d_ - B)
        else:  # no curvature at all: the distance is linear in time
            s = inf if B >= 0.0 else C / -B
        if tau == 0.0:
            if start and s < kick:
                s = kick
        elif s <= tol0 * abs(ts + tau):
            return tau, True, sg * mod.b, sg * B, coef
        tau += s
        if tau >= tau_max:
            tau = tau_max
            x, v = _contact_state(coef, lam, harm, tau)
            return tau, False, x + sg * mod.b, v, coef
        z = cexp(lam * tau)
        C = (zc * z).real + p0s + p1s * tau
        B = (zl * z).real + p1s
        for qj, iwq, iw in hs:
            ez = cexp(iw * tau)
            C += (qj * ez).real
            B += (iwq * ez).real
        e = abs(z)
    raise SolverError("contact switch search did not converge", {"t": ts + tau, "side": side})


def _contact_state(
    coef: tuple[float, float, float, float],
    lam: complex,
    harm: list[tuple[complex, complex, complex]],
    tau: float,
) -> tuple[float, float]:
    alpha, beta, p0, p1 = coef
    z = complex(alpha, -beta) * cmath.exp(lam * tau)
    x = z.real + p0 + p1 * tau
    v = (z * lam).real + p1
    for qj, iwq, iw in harm:
        ez = cmath.exp(iw * tau)
        x += (qj * ez).real
        v += (iwq * ez).real
    return x, v


# ---------------------------------------------------------------- the solver
def _check_exact_inputs(pair: Any, drive: Any) -> None:
    if not isinstance(pair, RattlePair):
        raise ParameterError("pair", pair, "a RattlePair")
    if pair.time_varying:
        raise ParameterError("pair.stiffness", pair.stiffness, "a constant stiffness [N/m] for the exact solver")
    if not isinstance(drive, EXACT_DRIVES):
        raise ParameterError("drive", drive, "a HarmonicDrive or PiecewiseLinearDrive (exact solver)")


def solve_pair_exact(
    pair: RattlePair,
    drive: HarmonicDrive | PiecewiseLinearDrive,
    t_span: tuple[float, float],
    y0: tuple[float, float] = (0.0, 0.0),
    t_eval: ArrayLike | None = None,
    *,
    max_switches: int = 10_000_000,
) -> Solution:
    """Exact piecewise closed-form response of the rattle SDOF (eq 2.10/2.11).

    Parameters
    ----------
    pair : RattlePair
        The gear pair; constant stiffness, contact damping ratio ``ζ < 1``.
    drive : HarmonicDrive or PiecewiseLinearDrive
        Driving-gear angular acceleration ``θ1''(t)`` [rad/s²].
    t_span : (float, float)
        Start and end time [s].
    y0 : (float, float), optional
        Initial ``(q [m], q' [m/s])``.
    t_eval : array_like, optional
        Output times [s], sorted, inside ``t_span``.  By default the start time,
        every switch time and the end time.
    max_switches : int, optional
        Safety limit on the number of contact switches [-].

    Returns
    -------
    Solution
        ``t`` [s], ``y = (q [m], q' [m/s])``, ``extras["force"]`` contact force [N],
        ``extras["drive"]`` excitation ``u`` [m/s²], ``extras["driving_acceleration"]``
        [rad/s²], ``extras["region"]`` (+1/0/-1), every switch as a
        :class:`~rattle.result.ContactEvent` (time to a few ulp), and ``stats``
        (``n_segments``, ``n_switches``, ``wall_time`` [s]).

    Raises
    ------
    ParameterError
        Bad input, time-varying stiffness, overdamped contact, or undamped resonance.
    SolverError
        A switch search did not converge, or more than ``max_switches`` switches.

    Notes
    -----
    At a switch the state is placed exactly on the boundary ``q = ±b`` and the
    new region is chosen from the sign of the velocity (of the acceleration when
    the velocity is exactly zero), so a grazing touch cannot loop.

    Examples
    --------
    >>> from rattle.pair import RattlePair, HarmonicDrive
    >>> pair = RattlePair(1.05e-3, 20.65e-3, 43.72e-3, stiffness=2.39e8, half_backlash=1.25e-4,
    ...                   damping_ratio=0.05)
    >>> sol = solve_pair_exact(pair, HarmonicDrive([325.0], [38.8]), (0.0, 0.1))
    >>> sol.n_switches > 10
    True
    """
    wall0 = time.perf_counter()
    _check_exact_inputs(pair, drive)
    t0, t1 = _check_t_span(t_span)
    q0, v0 = _check_y0(y0)
    te = _check_t_eval(t_eval, t0, t1)
    if isinstance(max_switches, bool) or not isinstance(max_switches, int) or max_switches < 1:
        raise ParameterError("max_switches", max_switches, "an int >= 1")
    mod = _build_model(pair, drive)
    b = mod.b
    r1 = pair.base_radius_driving
    a_drag = pair.drag_acceleration
    pieces = drive._pieces(t0, t1)
    n_pieces = len(pieces)

    def u_at(t: float) -> float:
        return float(pair.excitation(drive, t))

    def entered_from(side: int, v: float, t: float) -> int:
        """Region entered from ``q = side·b`` with velocity ``v``."""
        w = side * v
        if w == 0.0:
            w = side * u_at(t)
            if w == 0.0:
                w = side * u_at(t + 1e-9 * mod.t_fast)
        if w > 0.0:
            return side
        if b > 0.0:
            return FREE
        return -side

    # initial region
    start: int | None = None
    if q0 > b:
        region = DRIVE
    elif q0 < -b:
        region = COAST
    elif abs(q0) < b:
        region = FREE
    else:
        if b > 0.0:
            side = DRIVE if q0 > 0 else COAST
        else:
            w = v0 if v0 != 0.0 else u_at(t0)
            if w == 0.0:
                w = u_at(t0 + 1e-9 * mod.t_fast)
            side = COAST if w < 0.0 else DRIVE
        q0 = side * b
        region = entered_from(side, v0, t0) if b > 0.0 else side
        start = (0 if side == DRIVE else 1) if region == FREE else 0

    # segment store: start time, region, and the closed-form coefficients
    s_t: list[float] = []
    s_r: list[int] = []
    s_c: list[tuple[float, float, float, float]] = []  # free: (q0, v0, a0, a1); contact: (α, β, p0, p1)
    ev_raw: list[tuple[float, int, bool, float]] = []
    t, q, v = t0, q0, v0
    ip = 0
    stuck = 0
    tiny = 8.0 * _EPS
    march_free, march_contact = _march_free, _march_contact
    last_piece = n_pieces - 1
    ta, tb, c0, c1 = pieces[0]
    while True:
        if ip < last_piece and tb <= t:
            while ip < last_piece and pieces[ip][1] <= t:
                ip += 1
            ta, tb, c0, c1 = pieces[ip]
        a1 = r1 * c1
        a0 = r1 * c0 + a_drag + a1 * (t - ta)
        s_t.append(t)
        s_r.append(region)
        if region == 0:
            tau, hit, q_e, v_e = march_free(mod, t, q, v, a0, a1, tb - t, start)
            s_c.append((q, v, a0, a1))
            side = None if hit is None else (1 if hit == 0 else -1)
        else:
            x_s = q - region * b
            tau, h, q_e, v_e, coef = march_contact(mod, region, t, x_s, v, a0, a1, tb - t, start is not None)
            s_c.append(coef)
            side = region if h else None
        if side is None:
            if ip >= last_piece:
                t_end = t1
                break
            t, q, v, start = tb, q_e, v_e, None
            continue
        t_sw = t + tau
        w = side * v_e
        if w > 0.0:
            new = side
        elif w < 0.0:
            new = 0 if b > 0.0 else -side
        else:
            new = entered_from(side, v_e, t_sw)
        if region == 0:
            if new != 0:
                ev_raw.append((t_sw, side, True, v_e))
        elif new != side:
            ev_raw.append((t_sw, side, False, v_e))
            if new != 0:
                ev_raw.append((t_sw, new, True, v_e))
        if tau <= tiny * (t_sw if t_sw > 0.0 else -t_sw) + 1e-300:
            stuck += 1
            if stuck > 50:
                raise SolverError(
                    "switch sequence makes no progress (grazing that cannot be resolved)",
                    {"t": t_sw, "q": side * b, "v": v_e, "region": region, "n_events": len(ev_raw)},
                )
            if len(ev_raw) > max_switches:
                raise SolverError(f"more than max_switches = {max_switches} contact switches", {"t": t_sw})
        else:
            stuck = 0
            if len(ev_raw) > max_switches:
                raise SolverError(f"more than max_switches = {max_switches} contact switches", {"t": t_sw})
        # inward velocity of the new region must not be negative (round-off at grazing)
        if new == 0:
            if side * v_e > 0.0:
                v_e = 0.0
            start = 0 if side == 1 else 1
        else:
            if new * v_e < 0.0:
                v_e = 0.0
            start = 0
        region = new
        t, q, v = t_sw, side * b, v_e

    events = [ContactEvent(*e) for e in ev_raw]
    seg_t = np.asarray(s_t)
    seg_r = np.asarray(s_r, dtype=int)
    seg_c = np.asarray(s_c, dtype=float).reshape(-1, 4)
    if te is None:
        tt = np.append(seg_t, t_end)
        tt = tt[np.concatenate(([True], np.diff(tt) > 0))]
    else:
        tt = te
    y, reg = _dense(mod, seg_t, seg_r, seg_c, tt)
    a_drv = np.asarray(drive(tt), dtype=float) * np.ones_like(tt)
    uu = r1 * a_drv + a_drag
    f = np.where(reg == FREE, 0.0, mod.k * (y[:, 0] - reg * b) + mod.c * y[:, 1])
    stats = {"n_segments": int(seg_t.size), "n_switches": len(events), "wall_time": time.perf_counter() - wall0}
    extras = {"force": f, "drive": uu, "driving_acceleration": a_drv, "region": reg}
    return Solution(tt, y, tuple(events), solver="exact", stats=stats, extras=extras)


def _dense(
    mod: _Model, seg_t: np.ndarray, seg_r: np.ndarray, seg_c: np.ndarray, tt: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Evaluate the stored closed forms at ``tt`` (vectorised over samples)."""
    idx = np.clip(np.searchsorted(seg_t, tt, side="right") - 1, 0, seg_t.size - 1)
    ts = seg_t[idx]
    tau = tt - ts
    reg = seg_r[idx]
    cf = seg_c[idx]
    q = np.empty_like(tt)
    v = np.empty_like(tt)
    free = reg == FREE
    if np.any(free):
        tf, th = tau[free], ts[free]
        q0, v0, a0, a1 = cf[free].T
        qf = q0 + tf * (v0 + tf * (0.5 * a0 + tf * a1 / 6.0))
        vf = v0 + tf * (a0 + 0.5 * a1 * tf)
        for g, w, p in mod.harm:
            th0 = w * th + p
            thn = th0 + w * tf
            qf -= g / (w * w) * (np.sin(thn) - np.sin(th0) - w * tf * np.cos(th0))
            vf -= g / w * (np.cos(thn) - np.cos(th0))
        q[free], v[free] = qf, vf
    con = ~free
    if np.any(con):
        tc, th, sg = tau[con], ts[con], reg[con].astype(float)
        al, be, p0, p1 = cf[con].T
        lam = complex(-mod.sigma, mod.wd)
        z = (al - 1j * be) * np.exp(lam * tc)
        x = z.real + p0 + p1 * tc
        xv = (z * lam).real + p1
        for (_, w, p), (ghr, ghi) in zip(mod.harm, mod.hp, strict=True):
            ez = complex(ghi, -ghr) * np.exp(1j * (w * th + p + w * tc))
            x += ez.real
            xv += (1j * w * ez).real
        q[con], v[con] = x + sg * mod.b, xv
    return np.column_stack([q, v]), reg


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
    t0, t1 = _check_t_span(t_span)
    q0, v0 = _check_y0(y0)
    tt = np.linspace(t0, t1, n_samples)
    ref = solve_pair_exact(pair, drive, (t0, t1), (q0, v0), t_eval=tt)
    worst = np.zeros_like(tt)
    counts = [ref.n_switches]
    for sgn in (1.0, -1.0):
        pert = solve_pair_exact(pair, drive, (t0, t1), (q0 + sgn * delta, v0), t_eval=tt)
        worst = np.maximum(worst, np.abs(pert.y[:, 0] - ref.y[:, 0]) / delta)
        counts.append(pert.n_switches)
    return PerturbationGrowth(tt, np.maximum.accumulate(worst), delta, (counts[0], counts[1], counts[2]))
