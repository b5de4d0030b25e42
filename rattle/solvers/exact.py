"""Exact piecewise closed-form solution of the rattle SDOF (constant mesh stiffness).

Governing equation (Zhao 2002, §2.4.2, eq 2.10/2.11 in the sign of :mod:`rattle.conventions`):

.. math::

    \\ddot q + \\frac{f_n(q,\\dot q)}{m_e} = u(t), \\qquad
    u(t) = r_{b,1}\\ddot\\theta_1(t) + \\frac{\\tau_d}{r_{b,2} m_e}
         = P_0 + P_1 (t - t_a) + \\sum_j G_j \\sin(\\omega_j t + \\varphi_j),

for a drive that is, piece by piece, linear plus a sum of sines
(:class:`rattle.components.drives.HarmonicDrive`, :class:`rattle.components.drives.PiecewiseLinearDrive`).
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
so the root is obtained to round-off without a separate bracketing stage.
This general march is used for every drive.

Fast path (a :class:`~rattle.components.drives.HarmonicDrive` with at most one harmonic, the
canonical case).  The whole time loop runs in one Python frame on scalar
``math``/``cmath`` arithmetic with per-call constants, and each switch is found
by *predict, refine, certify*; whenever a certificate fails, that segment is
handed to the general march above, so the fast path changes the cost, never the
answer (tests compare the two switch by switch).

* Free flight: the first root of the Taylor quadratic of the distance to each
  boundary at ``τ = 0`` picks the boundary and a first guess, which is polished
  on the cubic Taylor polynomial and then refined on the closed form by the
  local-quadratic (third-order) iteration until the predicted error is below an
  ulp of ``t`` (velocity there by Taylor).  Certificate, with
  ``|q''''| <= |G| ω²`` and Taylor expansions forward from ``τ = 0`` on
  ``[0, σ]`` and backward from the root on ``[σ, τ*]`` (``σ = τ*/2``): for a
  flight back to the boundary it left, ``h'' < 0`` on both halves makes the
  distance ``h`` concave, hence positive in between and below the meeting point
  of its end tangents (checked ``< 2b``); otherwise each distance (to the hit
  boundary and to the other one) is bounded below by ``c + d1 s + k2 s²``
  (adverse cubic and quartic terms bounded with ``s³ <= L s²``), checked
  positive on each half, and a failing half is split at its midpoint (up to
  three times).  So nothing was hit before ``τ*``.
* Contact: with ``F = e^{στ} x = R cos(ω_d τ + ψ) + e^{στ}P(τ)`` and
  ``|e^{στ}P| <= Π``, ``|(e^{στ}P)'| <= Π'`` bounded over ``1.5 π/ω_d``, roots of ``x``
  can only lie in windows ``|cos| <= ρ = Π/R`` around ``ω_d τ + ψ = π/2 + kπ``.
  For ``ρ <= 1/2`` and ``R ω_d cos(asin ρ) > Π' + 2.2 σ Π`` the signed ``x`` is
  strictly monotone in every window, so the start window holds only ``τ = 0``
  and the next one exactly one root: the exit.  It is found by two phase
  iterations with ``P`` frozen to its tangent and bracketed Newton, accepted when
  the next Newton correction is below an ulp.  Soft, grazing or long contacts
  (small ``R``) fail the test and go to the march.

Dense output is produced only at the requested ``t_eval`` by one vectorised
evaluation of the stored segment coefficients.
"""


from __future__ import annotations

import cmath
import dataclasses
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from rattle._validate import check_choice, check_t_eval, check_t_span, check_y0
from rattle.components.drives import HarmonicDrive, PiecewiseLinearDrive
from rattle.conventions import COAST, DRIVE, FREE
from rattle.errors import ParameterError, SolverError
from rattle.models.pair import RattlePair
from rattle.perturb import perturb_state
from rattle.solution import ContactEvent, Solution

#: Drive types the exact solver understands.
EXACT_DRIVES = (HarmonicDrive, PiecewiseLinearDrive)


_EPS = np.finfo(float).eps


_MAX_MARCH = 200_000  # marching steps per segment before giving up


#: Switch searches of :func:`solve_pair_exact`: ``"auto"`` (the fast path for a harmonic drive with
#: at most one harmonic, the general march otherwise) and ``"march"`` (always the general march).
SEARCHES = ("auto", "march")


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


# ------------------------------------------------------------------ fast path
_FAST_ITERS = 60  # iterations of a fast search before delegating to the general march


def _taylor_step(c_: float, b_: float, a_: float, j_: float, s_cap: float, m4: float) -> tuple[float, float]:
    """Certified step ``(s, s_t)`` for a distance ``h`` with ``h = c_ >= 0, h' = b_, h'' = a_, h''' = j_``.

    ``s_t`` is the first positive root of the Taylor quadratic ``c + b s + a s²/2`` (``inf`` if none);
    ``s <= min(s_t, s_cap)`` is the first positive root of ``c + b s + k s²/2``, which bounds ``h``
    from below on ``[0, min(s_t, s_cap)]`` because ``|h''''| <= m4`` (Taylor's theorem), so ``h > 0``
    on ``[0, s)``.
    """
    if b_ < 0.0:
        d_ = b_ * b_ - 2.0 * a_ * c_
        s_t = 2.0 * c_ / (math.sqrt(d_) - b_) if d_ >= 0.0 else math.inf
    elif a_ < 0.0:
        s_t = (b_ + math.sqrt(b_ * b_ - 2.0 * a_ * c_)) / -a_
    else:
        s_t = math.inf
    big = s_t if s_t < s_cap else s_cap
    k_ = a_ - m4 * big * big / 12.0
    if j_ < 0.0:
        k_ += j_ * big / 3.0
    if b_ < 0.0:
        d_ = b_ * b_ - 2.0 * k_ * c_
        s_ = 2.0 * c_ / (math.sqrt(d_) - b_) if d_ >= 0.0 else math.inf
    elif k_ < 0.0:
        s_ = (b_ + math.sqrt(b_ * b_ - 2.0 * k_ * c_)) / -k_
    else:
        s_ = math.inf
    return (s_ if s_ < big else big), s_t


def _positive_piece(c: float, d1: float, d2: float, d3: float, ln: float, m4: float) -> bool:
    """True if a distance with value ``c >= 0`` and derivatives ``d1, d2, d3`` (along the piece) at one
    end stays > 0 on ``(0, ln]``, given that its fourth derivative is bounded by ``m4``.

    Taylor's theorem with an adverse cubic term and the quartic remainder bounded by ``s³ <= ln s²``
    gives ``d(s) >= c + d1 s + k2 s²``; that quadratic must be positive at ``ln`` and at its vertex
    if the vertex lies inside (``c > 0``), or start rising (``c = 0``).
    """
    k2 = 0.5 * d2 - ((-d3 if d3 < 0.0 else 0.0) / 6.0 + m4 * ln / 24.0) * ln
    if c + ln * (d1 + k2 * ln) <= 0.0:
        return False
    if c <= 0.0:
        return d1 > 0.0
    return k2 <= 0.0 or d1 >= 0.0 or -d1 >= 2.0 * k2 * ln or 4.0 * k2 * c > d1 * d1


def _certify_free(
    ta: float,
    ha: tuple[float, float, float, float],
    tb: float,
    hb: tuple[float, float, float, float],
    b2: float,
    m4: float,
    fl: tuple[Any, ...],
    w: float,
    depth: int,
) -> bool:
    """No boundary is touched in free flight on ``(ta, tb)``: adaptive Taylor certificate.

    ``ha``, ``hb`` are ``(h, h', h'', h''')`` of the distance ``h`` to the target boundary at
    ``ta``, ``tb`` (``g = b2 - h`` is the distance to the other one); each half of the interval is
    checked from its outer end (:func:`_positive_piece`), and a failing interval is split at its
    midpoint, where the closed form (constants ``fl`` of the flight) gives the data, ``depth`` times.
    """
    ln = 0.5 * (tb - ta)
    h, h1, h2, h3 = ha
    k, k1, k2, k3 = hb
    pos = _positive_piece
    if (
        pos(h, h1, h2, h3, ln, m4)
        and pos(b2 - h, -h1, -h2, -h3, ln, m4)
        and pos(k, -k1, k2, -k3, ln, m4)
        and pos(b2 - k, k1, -k2, k3, ln, m4)
    ):
        return True
    if depth <= 0:
        return False
    q_b, v, ha_c, a_c, wc, wim, wre, wre_w, sg = fl
    tm = ta + ln
    we = wc * cmath.exp(complex(0.0, w * tm))
    e_ = q_b + tm * (v + ha_c * tm) - (we.imag - wim - tm * wre_w)
    hm = (sg * e_, sg * (v + a_c * tm - w * (we.real - wre)), sg * (a_c + w * w * we.imag), sg * w**3 * we.real)
    if not 0.0 < hm[0] < b2:
        return False
    return _certify_free(ta, ha, tm, hm, b2, m4, fl, w, depth - 1) and _certify_free(
        tm, hm, tb, hb, b2, m4, fl, w, depth - 1
    )


def _loop_fast(
    mod: _Model,
    t0: float,
    t1: float,
    region: int,
    start: int | None,
    q: float,
    v: float,
    a_c: float,
    max_switches: int,
    entered_from: Callable[[int, float, float], int],
) -> tuple[list[float], list[tuple[float, int, bool, float]]]:
    """Time loop for a harmonic drive with at most one harmonic (single drive piece).

    The same switch logic as the general loop in :func:`solve_pair_exact`, with the
    predict-refine-certify searches of the module notes written inline (one Python
    frame for the whole run); a segment without a certificate goes to
    :func:`_march_free` / :func:`_march_contact`.  Returns the segments flattened,
    ``(t, region, c0, c1, c2, c3)`` each, and the raw events.
    """
    if mod.harm:
        (g, w, ph), (ghr, ghi) = mod.harm[0], mod.hp[0]
    else:
        g, w, ph, ghr, ghi = 0.0, 1.0, 0.0, 0.0, 0.0
    b, sigma, wd, wn2 = mod.b, mod.sigma, mod.wd, mod.wn2
    w2, w3 = w * w, w * w * w
    g2 = g / w2
    ag = abs(g)
    m4 = ag * w2  # >= |q''''| in free flight
    m2 = abs(a_c) + ag  # >= |q''| in free flight
    b2 = 2.0 * b
    # trial-step cap while the 4th-order term matters (finite, so that m4 * s_cap² stays finite;
    # a step past the end of the span is clipped, which keeps it certified)
    s_cap = 1.0 / w if g != 0.0 else 1e100
    iw = complex(0.0, w)
    iph = complex(0.0, ph)
    lam = complex(-sigma, wd)
    qf = complex(ghi, -ghr)
    aqf = abs(qf)
    p0 = a_c / wn2
    ha_c = 0.5 * a_c
    t_win = 1.5 * math.pi / wd
    e_win = math.exp(sigma * t_win)
    psum = abs(p0) + aqf
    pi_max = e_win * psum  # >= |e^{στ} P(τ)| on [0, t_win]
    pd_max = e_win * (sigma * psum + w * aqf)  # >= |(e^{στ} P)'| on [0, t_win]
    # r0 above this gives ρ = pi_max / r0 <= 1/2 and a monotone F in every window (sqrt(3)/2 <= cos δ)
    r_min = max(2.0 * pi_max, (pd_max + 2.2 * sigma * pi_max) / (0.8660254 * wd))
    wn3 = wn2 * math.sqrt(wn2)
    wn4 = wn2 * wn2
    m3q, m4q = aqf * w3, aqf * w3 * w
    half_pi = 0.5 * math.pi
    cexp, sqrt, asin, exp, atan2, inf = cmath.exp, math.sqrt, math.asin, math.exp, math.atan2, math.inf
    eps = _EPS
    kick = 1e-12 * mod.t_fast
    tol0 = 2.5 * _EPS
    tiny = 8.0 * _EPS
    tiny_span = tiny * max(abs(t0), abs(t1)) + 1e-300  # a step longer than this always makes progress
    step = _taylor_step
    n_iter = _FAST_ITERS
    segs: list[float] = []  # flat: (t, region, c0, c1, c2, c3) per segment
    ev: list[tuple[float, int, bool, float]] = []
    seg_add, ev_add = segs.extend, ev.append
    n_ev = 0
    stuck = 0
    t = t0
    while True:
        tau_max = t1 - t
        if region == 0:
            # ================================================= free flight
            e0 = cexp(iw * t + iph)
            wre, wim = g2 * e0.real, g2 * e0.imag
            wc = complex(wre, wim)
            wre_w = w * wre
            tau, qq, vv = 0.0, q, v
            acc, jerk = a_c + w2 * wim, w3 * wre
            hs = 2  # undecided
            # ---- (1) predict the first switch from the Taylor data at τ = 0, refine it on the
            # closed form, then certify that nothing comes first; (2) else the certified march
            cu, cl = b - q, q + b
            if start is not None:
                if start == 0:
                    cu = 0.0
                else:
                    cl = 0.0
            if v > 0.0:
                d_ = v * v + 2.0 * acc * cu
                stu = 2.0 * cu / (sqrt(d_) + v) if d_ >= 0.0 else inf
            elif acc > 0.0:
                stu = (sqrt(v * v + 2.0 * acc * cu) - v) / acc
            else:
                stu = inf
            if v < 0.0:
                d_ = v * v - 2.0 * acc * cl
                stl = 2.0 * cl / (sqrt(d_) - v) if d_ >= 0.0 else inf
            elif acc < 0.0:
                stl = (sqrt(v * v - 2.0 * acc * cl) + v) / -acc
            else:
                stl = inf
            if stu <= stl:  # distance h = sg (q - qb) to the predicted boundary, g = 2b - h to the other
                s, s_o, sg, qb, c_, g0 = stu, stl, -1.0, b, cu, cl
            else:
                s, s_o, sg, qb, c_, g0 = stl, stu, 1.0, -b, cl, cu
            b0, a0, j0 = sg * v, sg * acc, sg * jerk
            n_newton = 1
            if c_ == 0.0 and s < tau_max:  # turning back to the start boundary: root of the cubic Taylor
                d_ = 0.25 * a0 * a0 - b0 * j0 / 1.5  # polynomial b0 s + a0 s²/2 + j0 s³/6, if any
                if d_ >= 0.0 and a0 < 0.0:
                    s, n_newton = 2.0 * b0 / (sqrt(d_) - 0.5 * a0), 0
                else:  # it does not come back: aim at the other boundary
                    s, sg, qb, c_, g0 = s_o, -sg, -qb, g0, c_
                    b0, a0, j0 = -b0, -a0, -j0
            if not s < tau_max and j0 < 0.0 and c_ > 0.0:  # no quadratic root: the cubic one, from its
                s, n_newton = (6.0 * c_ / -j0) ** (1.0 / 3.0), 4  # dominant balance c + j0 s³/6 = 0
            for _ in range(n_newton):  # Newton on the cubic Taylor polynomial
                dp = b0 + s * (a0 + 0.5 * j0 * s)
                if not dp < 0.0:
                    break
                s -= (c_ + s * (b0 + s * (0.5 * a0 + s * j0 / 6.0))) / dp
            if s < tau_max:
                tau = s
                q_b = q - qb
                for _ in range(8):  # local-quadratic (third-order) iteration on the closed form
                    if not 0.0 < tau < tau_max:
                        break
                    we = wc * cexp(iw * tau)
                    wer, wei = we.real, we.imag
                    e_ = q_b + tau * (v + ha_c * tau) - (wei - wim - tau * wre_w)
                    vv = v + a_c * tau - w * (wer - wre)
                    acc = a_c + w2 * wei
                    jerk = w3 * wer
                    d_ = vv * vv - 2.0 * acc * e_
                    if d_ < 0.0 or vv == 0.0:
                        break
                    dl = -2.0 * e_ / (vv + sqrt(d_)) if vv > 0.0 else 2.0 * e_ / (sqrt(d_) - vv)
                    adl = abs(dl)
                    if adl * 1e5 > tau:  # far from converged: skip the acceptance test
                        tau += dl
                        continue
                    hp = vv + acc * dl
                    a3 = adl * adl * adl
                    if m4 * a3 <= sg * -hp * eps and (
                        (abs(jerk) / 6.0 + m4 * adl / 24.0) * a3 <= sg * -hp * eps * abs(t + tau)
                    ):
                        sig = 0.5 * (tau + dl)
                        ub = tau - sig
                        jb = sg * jerk  # third derivative of h at τ (at 0 it is j0; that of g is -jb)
                        ak = sg * acc  # h'' at τ
                        d1 = -sg * vv  # -h' at τ (> 0: approaching)
                        if (
                            c_ == 0.0  # back to the start boundary: h(0) = h(τ*) = 0
                            and b0 > 0.0
                            and d1 > 0.0
                            and tau + dl < tau_max
                            # h concave on [0, σ] and on [σ, τ] (h'' bounded by Taylor from each end) ...
                            and a0 + ((j0 if j0 > 0.0 else 0.0) + 0.5 * m4 * sig) * sig < 0.0
                            and ak + ((-jb if jb < 0.0 else 0.0) + 0.5 * m4 * ub) * ub < 0.0
                            # ... so 0 < h <= the meeting point of its end tangents < 2b in between
                            and b0 * d1 * tau < (b2 - (sg * e_ if sg * e_ > 0.0 else 0.0)) * (b0 + d1)
                        ):
                            ok = True
                        else:
                            # certificate: on [0, σ] (Taylor at 0) and on [σ, τ] (Taylor at τ, backwards)
                            # each distance is >= c + d1 s + k2 s² (an adverse cubic term and the quartic
                            # remainder bounded with s³ <= L s²), and that quadratic is > 0 on (0, L]:
                            # positive at L, and at its vertex if that lies inside (c > 0), or rising from 0
                            mf, mb = m4 * sig / 24.0, m4 * ub / 24.0
                            k2 = 0.5 * a0 - ((-j0 if j0 < 0.0 else 0.0) / 6.0 + mf) * sig  # h forward
                            ok = (
                                tau + dl < tau_max
                                and c_ + sig * (b0 + k2 * sig) > 0.0
                                and (
                                    (b0 > 0.0)
                                    if c_ <= 0.0
                                    else (k2 <= 0.0 or b0 >= 0.0 or -b0 >= 2.0 * k2 * sig or 4.0 * k2 * c_ > b0 * b0)
                                )
                            )
                            if ok:  # h backward from τ, where h ≈ 0 and h' < 0
                                kb = (jb if jb > 0.0 else 0.0) / 6.0 + mb
                                ok = d1 > 0.0 and d1 + (0.5 * sg * acc - kb * ub) * ub > 0.0
                            # g = 2b - h > 0: first the crude h <= h(end) + |h'(end)| L + m2 L²/2 (|q''| <= m2)
                            if ok and not (
                                c_ + sig * ((b0 if b0 > 0.0 else -b0) + 0.5 * m2 * sig) < b2
                                and ub * (d1 + 0.5 * m2 * ub) < b2 - (sg * e_ if sg * e_ > 0.0 else 0.0)
                            ):
                                k2 = -0.5 * a0 - ((j0 if j0 > 0.0 else 0.0) / 6.0 + mf) * sig  # g forward
                                ok = g0 + sig * (k2 * sig - b0) > 0.0 and (
                                    (b0 < 0.0)
                                    if g0 <= 0.0
                                    else (k2 <= 0.0 or b0 <= 0.0 or b0 >= 2.0 * k2 * sig or 4.0 * k2 * g0 > b0 * b0)
                                )
                                if ok:  # g backward
                                    d1 = sg * vv
                                    k2 = -0.5 * sg * acc - ((-jb if jb < 0.0 else 0.0) / 6.0 + mb) * ub
                                    gk = b2 - sg * e_
                                    ok = gk + ub * (d1 + k2 * ub) > 0.0 and (
                                        k2 <= 0.0 or d1 >= 0.0 or -d1 >= 2.0 * k2 * ub or 4.0 * k2 * gk > d1 * d1
                                    )
                        if not ok and tau + dl < tau_max:  # finer pieces (long or slow flights)
                            fl = (q_b, v, ha_c, a_c, wc, wim, wre, wre_w, sg)
                            ok = _certify_free(
                                0.0, (c_, b0, a0, j0), tau, (0.0, sg * vv, sg * acc, jb), b2, m4, fl, w, 3
                            )
                        if ok:
                            vv += dl * (acc + 0.5 * jerk * dl)
                            tau += dl
                            hs = -1 if sg > 0.0 else 1
                        break
                    tau += dl
                if hs == 2:  # not certified: start the march afresh
                    tau, vv = 0.0, v
                    acc, jerk = a_c + w2 * wim, w3 * wre
            for _ in range(n_iter if hs == 2 else 0):
                # distances to q = +b and q = -b, and the first roots of their Taylor quadratics
                cu, cl = b - qq, qq + b
                if tau == 0.0 and start is not None:
                    if start == 0:
                        cu = 0.0
                    else:
                        cl = 0.0
                if vv > 0.0:
                    d_ = vv * vv + 2.0 * acc * cu
                    stu = 2.0 * cu / (sqrt(d_) + vv) if d_ >= 0.0 else inf
                elif acc > 0.0:
                    stu = (sqrt(vv * vv + 2.0 * acc * cu) - vv) / acc
                else:
                    stu = inf
                if vv < 0.0:
                    d_ = vv * vv - 2.0 * acc * cl
                    stl = 2.0 * cl / (sqrt(d_) - vv) if d_ >= 0.0 else inf
                elif acc < 0.0:
                    stl = (sqrt(vv * vv - 2.0 * acc * cl) + vv) / -acc
                else:
                    stl = inf
                # the boundary predicted first ("near") gets the certified bound, the other a check
                if stu <= stl:
                    idx, c_, b_, a_, j_, s_t, cf = 0, cu, -vv, -acc, -jerk, stu, cl
                else:
                    idx, c_, b_, a_, j_, s_t, cf = 1, cl, vv, acc, jerk, stl, cu
                big = s_t if s_t < s_cap else s_cap
                k_ = a_ - m4 * big * big / 12.0
                if j_ < 0.0:
                    k_ += j_ * big / 3.0
                if b_ < 0.0:
                    d_ = b_ * b_ - 2.0 * k_ * c_
                    s = 2.0 * c_ / (sqrt(d_) - b_) if d_ >= 0.0 else big
                elif k_ < 0.0:
                    s = (b_ + sqrt(b_ * b_ - 2.0 * k_ * c_)) / -k_
                else:
                    s = big
                if s > big:
                    s = big
                # the other boundary: its Taylor polynomial with h'' clipped to <= 0 and the
                # higher terms bounded below is concave, so checking the end of the step suffices
                far = inf
                af = -0.5 * a_ if a_ > 0.0 else 0.0
                jf = (j_ if j_ > 0.0 else -j_) / 6.0
                if cf - s * (b_ - s * (af - s * (jf + m4 * s / 24.0))) <= 0.0:
                    far, far_t = step(cf, -b_, -a_, -j_, s_cap, m4)
                    if far < s:
                        s, far, s_t, idx = far, s, far_t, 1 - idx
                        b_, a_, j_, cf = -b_, -a_, -j_, c_
                if tau == 0.0:
                    if start is not None and s < kick:
                        s = kick
                else:
                    if s_t < inf:
                        hp = b_ + a_ * s_t
                        s3 = s_t * s_t * s_t
                        if (
                            m4 * s3 <= -hp * eps
                            and hp < 0.0
                            and tau + s_t < tau_max
                            and (abs(j_) / 6.0 + m4 * s_t / 24.0) * s3 <= -hp * eps * abs(t + tau)
                            and (
                                far >= s_t
                                if far < inf
                                else cf - s_t * (b_ - s_t * (af - s_t * (jf + m4 * s_t / 24.0))) > 0.0
                            )
                        ):
                            vv += s_t * (acc + 0.5 * jerk * s_t)
                            tau += s_t
                            hs = 1 if idx == 0 else -1
                            break
                    if s <= tol0 * abs(t + tau):
                        hs = 1 if idx == 0 else -1
                        break
                tau += s
                if tau >= tau_max:
                    tau = tau_max
                we = wc * cexp(iw * tau)
                wer, wei = we.real, we.imag
                qq = q + tau * (v + 0.5 * a_c * tau) - (wei - wim - tau * wre_w)
                vv = v + a_c * tau - w * (wer - wre)
                if tau == tau_max:
                    hs = 0
                    break
                if qq >= b:
                    hs = 1
                    break
                if qq <= -b:
                    hs = -1
                    break
                acc = a_c + w2 * wei
                jerk = w3 * wer
            if hs == 2:  # no certificate: the general march decides
                tau, hit, qq, vv = _march_free(mod, t, q, v, a_c, 0.0, tau_max, start)
                hs = 0 if hit is None else (1 if hit == 0 else -1)
            seg_add((t, 0.0, q, v, a_c, 0.0))
            if hs == 0:
                break
            t_sw = t + tau
            if hs * vv > 0.0 and tau > tiny_span:  # the common impact (see the stuck test below)
                ev_add((t_sw, hs, True, vv))
                n_ev += 1
                if n_ev > max_switches:
                    raise SolverError(f"more than max_switches = {max_switches} contact switches", {"t": t_sw})
                stuck, region, start = 0, hs, 0
                t, q, v = t_sw, hs * b, vv
                continue
            side, v_e = hs, vv
        else:
            # ================================================= contact on side `region`
            side = region
            hit = None
            if start is not None:
                qc = qf * cexp(iw * t + iph)
                xp, vp = p0 + qc.real, -w * qc.imag
                alpha = -xp
                beta = (v - vp - sigma * xp) / wd
                coef = (alpha, beta, p0, 0.0)
                zc = complex(alpha, -beta) if side == 1 else complex(-alpha, beta)
                r0 = abs(zc)
                if r0 > r_min:
                    rho = pi_max / r0
                    dlt = asin(rho)
                    psi = atan2(zc.imag, zc.real)
                    if -dlt <= psi + half_pi <= dlt:
                        tau_c = (half_pi - psi) / wd
                        lo, hi = tau_c - dlt / wd, tau_c + dlt / wd
                        if hi <= tau_max:
                            # two phase iterations, with e^{στ} updated to first order in between
                            p0r, p1r = side * xp / r0, side * vp / r0
                            ec = exp(sigma * tau_c)
                            arg = ec * (p0r + p1r * tau_c)
                            arg = rho if arg > rho else (-rho if arg < -rho else arg)
                            dt_ = asin(arg) / wd
                            arg = ec * (1.0 + sigma * dt_) * (p0r + p1r * (tau_c + dt_))
                            arg = rho if arg > rho else (-rho if arg < -rho else arg)
                            tau = tau_c + asin(arg) / wd
                            qs = side * qc
                            c0s = side * p0
                            m3 = r0 * wn3 + m3q
                            m4c = r0 * wn4 + m4q
                            for _ in range(n_iter):
                                h0 = zc * cexp(lam * tau)
                                h1 = h0 * lam
                                qe = qs * cexp(iw * tau)
                                f = h0.real + c0s + qe.real
                                fp = h1.real - w * qe.imag
                                if not fp < 0.0:
                                    break
                                h2 = h1 * lam
                                f2 = h2.real - w2 * qe.real
                                d = -f / fp
                                ad = abs(d)
                                if (0.5 * abs(f2) + m3 * ad / 6.0) * ad * ad <= -fp * eps * abs(
                                    t + tau
                                ) and m4c * ad * ad * ad <= -fp * eps:
                                    if tau + d < tau_max:
                                        f3 = (h2 * lam).real + w3 * qe.imag
                                        tau += d
                                        v_e = side * (fp + d * (f2 + 0.5 * d * f3))
                                        hit = True
                                    break
                                if f > 0.0:
                                    lo = tau
                                else:
                                    hi = tau
                                tau += d
                                if not lo < tau < hi:
                                    tau = 0.5 * (lo + hi)
                        elif lo > tau_max:  # the exit window starts after the end: no switch
                            z = complex(alpha, -beta) * cexp(lam * tau_max)
                            ez = qc * cexp(iw * tau_max)
                            x_e = z.real + p0 + ez.real
                            v_e = (z * lam).real + (iw * ez).real
                            tau, hit = tau_max, False
            if hit is None:  # no certificate (or not starting on the boundary): general march
                tau, hit, q_e, v_e, coef = _march_contact(
                    mod, side, t, q - side * b, v, a_c, 0.0, tau_max, start is not None
                )
                x_e = q_e - side * b
            seg_add((t, side + 0.0, *coef))
            if not hit:
                q, v = x_e + side * b, v_e
                break
            t_sw = t + tau
            if side * v_e < 0.0 and b > 0.0 and tau > tiny_span:  # the common exit
                ev_add((t_sw, side, False, v_e))
                n_ev += 1
                if n_ev > max_switches:
                    raise SolverError(f"more than max_switches = {max_switches} contact switches", {"t": t_sw})
                stuck, region, start = 0, 0, (0 if side == 1 else 1)
                t, q, v = t_sw, side * b, v_e
                continue
        # ===================================================== switch at t + tau on `side`
        t_sw = t + tau
        wv = side * v_e
        if wv > 0.0:
            new = side
        elif wv < 0.0:
            new = 0 if b > 0.0 else -side
        else:
            new = entered_from(side, v_e, t_sw)
        if region == 0:
            if new != 0:
                ev_add((t_sw, side, True, v_e))
                n_ev += 1
        elif new != side:
            ev_add((t_sw, side, False, v_e))
            n_ev += 1
            if new != 0:
                ev_add((t_sw, new, True, v_e))
                n_ev += 1
        if tau <= tiny * (t_sw if t_sw > 0.0 else -t_sw) + 1e-300:
            stuck += 1
            if stuck > 50:
                raise SolverError(
                    "switch sequence makes no progress (grazing that cannot be resolved)",
                    {"t": t_sw, "q": side * b, "v": v_e, "region": region, "n_events": n_ev},
                )
        else:
            stuck = 0
        if n_ev > max_switches:
            raise SolverError(f"more than max_switches = {max_switches} contact switches", {"t": t_sw})
        if new == 0:
            if wv > 0.0:
                v_e = 0.0
            start = 0 if side == 1 else 1
        else:
            if new * v_e < 0.0:
                v_e = 0.0
            start = 0
        region = new
        t, q, v = t_sw, side * b, v_e
    return segs, ev


# ------------------------------------------------------- optional numba kernel
#: Use the numba kernel of the fast loop (:mod:`rattle.solvers._exact_kernel`) when numba is
#: installed; ``False`` forces the pure-Python loop (same switches, agreement to round-off).
ACCELERATE = True


_KERNEL: list[Any] = []  # [module or None], filled on first use (numba is imported lazily)


def _kernel() -> Any:
    if not _KERNEL:
        try:
            from rattle.solvers import _exact_kernel
        except Exception:  # numba missing or unusable: the pure-Python loop
            _exact_kernel = None  # type: ignore[assignment]
        _KERNEL.append(_exact_kernel)
    return _KERNEL[0]


def _loop_kernel(
    kern: Any,
    mod: _Model,
    t0: float,
    t1: float,
    region: int,
    start: int | None,
    q: float,
    v: float,
    a_c: float,
    max_switches: int,
    entered_from: Callable[[int, float, float], int],
) -> tuple[np.ndarray, list[tuple[float, int, bool, float]]]:
    """:func:`_loop_fast` run by the compiled kernel; the general march, ``entered_from`` and the
    errors stay here (the kernel returns a status for them and is resumed)."""
    if mod.harm:
        (g, w, ph), (ghr, ghi) = mod.harm[0], mod.hp[0]
    else:
        g, w, ph, ghr, ghi = 0.0, 1.0, 0.0, 0.0, 0.0
    b = mod.b
    par = np.array([b, mod.sigma, mod.wd, mod.wn2, g, w, ph, ghr, ghi, a_c, t0, t1, mod.t_fast, float(max_switches)])
    st = np.zeros(kern.N_STATE)
    st[:5] = t0, region, -1 if start is None else start, q, v
    segs, ev = np.empty((256, 6)), np.empty((512, 4))
    while True:
        status = kern.loop_fast(par, st, segs, ev)
        if status == 0:
            break
        if status == 6:  # output full: grow and resume
            segs = np.concatenate((segs, np.empty_like(segs)))
            ev = np.concatenate((ev, np.empty_like(ev)))
            continue
        t, region, s0, q, v = st[0], int(st[1]), int(st[2]), st[3], st[4]
        start = None if s0 < 0 else s0
        if status == 1:
            tau, hit, _, vv = _march_free(mod, t, q, v, a_c, 0.0, t1 - t, start)
            st[9], st[10], st[12] = tau, 0 if hit is None else (1 if hit == 0 else -1), vv
        elif status == 2:
            tau, h, q_e, v_e, coef = _march_contact(
                mod, region, t, q - region * b, v, a_c, 0.0, t1 - t, start is not None
            )
            st[9:17] = tau, 1.0 if h else 0.0, q_e - region * b, v_e, *coef
        elif status == 3:
            st[17] = entered_from(int(st[18]), st[19], t + st[9])
        elif status == 4:
            raise SolverError(f"more than max_switches = {max_switches} contact switches", {"t": st[20]})
        else:
            raise SolverError(
                "switch sequence makes no progress (grazing that cannot be resolved)",
                {"t": st[20], "q": st[18] * b, "v": st[19], "region": region, "n_events": int(st[6])},
            )
    n_ev = int(st[6])
    evn = ev[:n_ev]
    cols = evn[:, 0].tolist(), evn[:, 1].astype(int).tolist(), (evn[:, 2] != 0.0).tolist(), evn[:, 3].tolist()
    ev_raw = list(zip(*cols, strict=True))
    return segs[: int(st[7])].copy(), ev_raw


# ---------------------------------------------------------------- the solver
def _event_maker() -> Callable[[list[tuple[float, int, bool, float]]], list[ContactEvent]]:
    """Build :class:`~rattle.solution.ContactEvent` objects from ``(t, side, entered, velocity)`` tuples.

    The frozen-dataclass ``__init__`` costs ~0.6 µs per event (one ``object.__setattr__`` per
    field), a noticeable share of a fast run.  When the class is a plain frozen dataclass with
    exactly these four fields plus defaulted ones, no ``__post_init__`` and no slots, the instance
    dict is filled directly, which gives an identical object (checked here once against the
    constructor); otherwise the constructor is used.
    """

    def slow(raw: list[tuple[float, int, bool, float]]) -> list[ContactEvent]:
        return [ContactEvent(*e) for e in raw]

    cls = ContactEvent
    try:
        fields = dataclasses.fields(cls)
    except TypeError:
        return slow
    names = tuple(f.name for f in fields)
    defaults = {f.name: f.default for f in fields[4:]}
    if (
        names[:4] != ("t", "side", "entered", "velocity")
        or any(f.default is dataclasses.MISSING for f in fields[4:])
        or hasattr(cls, "__post_init__")
        or "__slots__" in vars(cls)
    ):
        return slow
    new, setattr_ = object.__new__, object.__setattr__

    def fast(raw: list[tuple[float, int, bool, float]]) -> list[ContactEvent]:
        out = []
        add = out.append
        for t, side, entered, velocity in raw:
            obj = new(cls)
            setattr_(obj, "__dict__", {"t": t, "side": side, "entered": entered, "velocity": velocity, **defaults})
            add(obj)
        return out

    sample = [(0.5, -1, False, -0.25)]
    try:
        ok = fast(sample) == slow(sample) and repr(fast(sample)) == repr(slow(sample))
    except Exception:
        ok = False
    return fast if ok else slow


_make_events = _event_maker()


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
    search: str = "auto",
    accelerate: bool | None = None,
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
    search : {"auto", "march"}, optional
        ``"auto"`` (default): the fast path for a :class:`~rattle.components.drives.HarmonicDrive`
        with at most one harmonic (see the module notes), the general certified
        march otherwise; ``"march"``: always the general march (reference, slower).
    accelerate : bool, optional
        Run the fast path in the compiled numba kernel when numba is installed
        (default: the module flag ``ACCELERATE``, true); ``False``: the pure-Python loop.

    Returns
    -------
    Solution
        ``t`` [s], ``y = (q [m], q' [m/s])``, ``extras["force"]`` contact force [N],
        ``extras["drive"]`` excitation ``u`` [m/s²], ``extras["driving_acceleration"]``
        [rad/s²], ``extras["region"]`` (+1/0/-1), every switch as a
        :class:`~rattle.solution.ContactEvent` (time to a few ulp), and ``stats``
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
    >>> from rattle import RattlePair, HarmonicDrive
    >>> pair = RattlePair(1.05e-3, 20.65e-3, 43.72e-3, stiffness=2.39e8, half_backlash=1.25e-4,
    ...                   damping_ratio=0.05)
    >>> sol = solve_pair_exact(pair, HarmonicDrive([325.0], [38.8]), (0.0, 0.1))
    >>> sol.n_switches > 10
    True
    """
    wall0 = time.perf_counter()
    _check_exact_inputs(pair, drive)
    t0, t1 = check_t_span(t_span)
    q0, v0 = check_y0(y0)
    te = check_t_eval(t_eval, t0, t1)
    if isinstance(max_switches, bool) or not isinstance(max_switches, int) or max_switches < 1:
        raise ParameterError("max_switches", max_switches, "an int >= 1")
    check_choice("search", search, SEARCHES)
    mod = _build_model(pair, drive)
    b = mod.b
    q0, v0 = (float(x) for x in perturb_state((q0, v0), pair.state_scale))
    r1 = pair.base_radius_driving
    a_drag = pair.drag_acceleration
    pieces = drive.pieces(t0, t1)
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

    if search == "auto" and isinstance(drive, HarmonicDrive) and len(mod.harm) <= 1:
        a_c = r1 * drive.offset + a_drag
        kern = _kernel() if (ACCELERATE if accelerate is None else accelerate) else None
        if kern is not None:
            arr, ev_raw = _loop_kernel(kern, mod, t0, t1, region, start, q0, v0, a_c, max_switches, entered_from)
        else:
            segs, ev_raw = _loop_fast(mod, t0, t1, region, start, q0, v0, a_c, max_switches, entered_from)
            arr = np.fromiter(segs, float, len(segs)).reshape(-1, 6)
        return _finish(pair, drive, mod, arr[:, 0], arr[:, 1].astype(int), arr[:, 2:], ev_raw, t1, te, wall0)

    # segment store: start time, region, and the closed-form coefficients
    s_t: list[float] = []
    s_r: list[int] = []
    s_c: list[tuple[float, float, float, float]] = []  # free: (q0, v0, a0, a1); contact: (α, β, p0, p1)
    ev_raw: list[tuple[float, int, bool, float]] = []
    t, q, v = t0, q0, v0
    ip = 0
    stuck = 0
    tiny = 8.0 * _EPS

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
            tau, hit, q_e, v_e = _march_free(mod, t, q, v, a0, a1, tb - t, start)
            s_c.append((q, v, a0, a1))
            side = None if hit is None else (1 if hit == 0 else -1)
        else:
            x_s = q - region * b
            tau, h, q_e, v_e, coef = _march_contact(mod, region, t, x_s, v, a0, a1, tb - t, start is not None)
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

    seg_t = np.asarray(s_t)
    seg_r = np.asarray(s_r, dtype=int)
    seg_c = np.asarray(s_c, dtype=float).reshape(-1, 4)
    return _finish(pair, drive, mod, seg_t, seg_r, seg_c, ev_raw, t_end, te, wall0)


def _finish(
    pair: RattlePair,
    drive: HarmonicDrive | PiecewiseLinearDrive,
    mod: _Model,
    seg_t: np.ndarray,
    seg_r: np.ndarray,
    seg_c: np.ndarray,
    ev_raw: list[tuple[float, int, bool, float]],
    t_end: float,
    te: np.ndarray | None,
    wall0: float,
) -> Solution:
    """Dense output at ``te`` (default: the switch grid) and the :class:`Solution`."""
    b = mod.b
    r1 = pair.base_radius_driving
    a_drag = pair.drag_acceleration
    events = _make_events(ev_raw)
    if te is None:
        tt = np.append(seg_t, t_end)
        tt = tt[np.concatenate(([True], np.diff(tt) > 0))]
    else:
        tt = te
    q, v, reg, con, sins = _dense(mod, seg_t, seg_r, seg_c, tt)
    amps = [a for a in drive.amplitudes if a != 0.0]
    if isinstance(drive, HarmonicDrive) and len(amps) == len(sins):  # the same sines as drive(tt)
        a_drv = np.full(tt.shape, drive.offset)
        for a, s in zip(amps, sins, strict=True):
            a_drv = a_drv + a * s
    else:
        a_drv = np.asarray(drive(tt), dtype=float) * np.ones_like(tt)
    uu = r1 * a_drv + a_drag
    f = np.zeros_like(tt)
    if con.size:
        f[con] = mod.k * (q[con] - reg[con] * b) + mod.c * v[con]
    y = np.column_stack((q, v))
    stats = {"n_segments": int(seg_t.size), "n_switches": len(events), "wall_time": time.perf_counter() - wall0}
    extras = {"force": f, "drive": uu, "driving_acceleration": a_drv, "region": reg}
    return Solution(tt, y, tuple(events), solver="exact", stats=stats, extras=extras)


def _dense(
    mod: _Model, seg_t: np.ndarray, seg_r: np.ndarray, seg_c: np.ndarray, tt: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, list[np.ndarray]]:
    """Evaluate the stored closed forms at ``tt`` (vectorised over samples).

    Returns ``q``, ``q'``, the region at each sample, the indices of the contact
    samples and ``sin(ω_j t + φ_j)`` for every harmonic of ``mod`` (reused for the
    drive output).  The free-flight formula is evaluated at every sample and then
    overwritten at the (few) contact samples.
    """
    n, n_t = seg_t.size, tt.size
    # segment of each sample: the last one starting at or before it (both sorted)
    first = np.searchsorted(tt, seg_t, side="left")
    counts = np.empty_like(first)
    counts[:-1] = first[1:] - first[:-1]
    counts[-1] = n_t - first[-1]
    counts[0] += first[0]  # samples before the first segment start belong to it
    idx = np.repeat(np.arange(n), counts)
    ts = seg_t.take(idx)
    tau = tt - ts
    reg = seg_r.take(idx)
    q0, v0, a0 = seg_c[:, 0].take(idx), seg_c[:, 1].take(idx), seg_c[:, 2].take(idx)
    con = np.flatnonzero(reg)
    has_a1 = bool(seg_c[:, 3].any())
    if has_a1:
        a1 = np.where(reg == FREE, seg_c[:, 3].take(idx), 0.0)
        q = q0 + tau * (v0 + tau * (0.5 * a0 + tau * a1 / 6.0))
        v = v0 + tau * (a0 + 0.5 * a1 * tau)
    else:
        q = q0 + tau * (v0 + (0.5 * a0) * tau)
        v = v0 + a0 * tau
    sins = []
    for g, w, p in mod.harm:
        th = w * tt + p
        s, c = np.sin(th), np.cos(th)
        sins.append(s)
        th0 = w * seg_t + p
        s0, c0 = np.sin(th0).take(idx), np.cos(th0).take(idx)
        q -= g / (w * w) * ((s - s0) - (w * tau) * c0)
        v -= g / w * (c - c0)
    if con.size:
        tc, sg = tau[con], reg[con]
        lam = complex(-mod.sigma, mod.wd)
        z = (q0[con] - 1j * v0[con]) * np.exp(lam * tc)  # (α - iβ) e^{λτ}
        x = z.real + a0[con]
        xv = (z * lam).real
        if has_a1:
            p1 = seg_c[idx[con], 3]
            x += p1 * tc
            xv += p1
        for (_, w, _p), (ghr, ghi), s in zip(mod.harm, mod.hp, sins, strict=True):
            ez = complex(ghi, -ghr) * (np.cos(w * tt[con] + _p) + 1j * s[con])
            x += ez.real
            xv -= w * ez.imag
        q[con] = x + sg * mod.b
        v[con] = xv
    return q, v, reg, con, sins

