"""The fast switch loop of :mod:`rattle.solvers.exact` (a harmonic drive with at most one harmonic).

One loop on scalars (the predict-refine-certify searches of the exact solver's module notes), written
as a resumable state machine: whenever the loop needs Python (a segment without a fast certificate
goes to the general march, a switch with zero velocity needs the drive, an error must be raised, or
the output arrays are full) it stores its state in ``st`` and returns a status; the caller does that
piece and calls again.  With numba installed the functions are compiled (``@njit``); without it, or
with ``NUMBA_DISABLE_JIT=1``, they are the same plain Python functions (:data:`COMPILED` is False)
and :data:`PY_LOOP` is the loop to call, with ``par`` and ``st`` as lists of Python floats (faster
than numpy scalars in the interpreter).  Both give the same switches, bit for bit on the comparison
cases of ``tests/test_exact.py``.

Parameters ``par``: 0 b, 1 σ, 2 ω_d, 3 ω_n², 4 G, 5 ω, 6 φ, 7 G Re H, 8 G Im H, 9 constant
excitation, 10 t0, 11 t1, 12 fastest time scale, 13 max_switches, 14 max consecutive grazings (SI
units).

State ``st`` (float64): 0 t, 1 region, 2 start (-1: None), 3 q, 4 v, 5 stuck, 6 n_ev,
7 n_seg, 8 mode, 9 tau, 10 hs/hit, 11 qq/x_e, 12 vv/v_e, 13-16 coef, 17 new, 18 side,
19 v_e (of a pending switch), 20 t_sw (of an error), 21 consecutive grazings (switch candidates
that leave the region unchanged; more than ``par[14]`` in a row is a stall, status 5).

Statuses: 0 done, 1 free march needed, 2 contact march needed, 3 ``entered_from``
needed, 4 too many switches, 5 stuck, 6 output arrays full.
"""


from __future__ import annotations

import cmath
import math

import numpy as np

from rattle._jit import njit
from rattle.solvers.exact_model import UNDECIDED
from rattle.solvers.exact_model import entry_state as py_entry_state
from rattle.solvers.exact_model import switch_region as py_switch_region

_EPS = float(np.finfo(float).eps)

#: The switch rules of :mod:`rattle.solvers.exact_model`, compiled for the loop.
switch_region = njit(cache=True)(py_switch_region)
entry_state = njit(cache=True)(py_entry_state)


N_STATE = 22


@njit(cache=True)
def time_to_cover(v: float, acc: float, c: float) -> float:
    """First time [s] at which ``v t + acc t²/2`` reaches the distance ``c >= 0`` [m] ahead (velocity
    ``v`` [m/s] and acceleration ``acc`` [m/s²] counted positive towards it); ``inf`` if never.  The root
    of the quadratic in its cancellation-free form.
    """
    if v > 0.0:
        d_ = v * v + 2.0 * acc * c
        return 2.0 * c / (math.sqrt(d_) + v) if d_ >= 0.0 else math.inf
    if acc > 0.0:
        return (math.sqrt(v * v + 2.0 * acc * c) - v) / acc
    return math.inf


@njit(cache=True)
def _taylor_step(c_, b_, a_, j_, s_cap, m4):
    """Certified step ``(s, s_t)`` for a distance with value ``c_ >= 0`` and derivatives ``b_, a_, j_``.

    ``s_t`` is the first positive root of the Taylor quadratic ``c + b s + a s²/2`` (``inf`` if none);
    ``s <= min(s_t, s_cap)`` is the first positive root of ``c + b s + k s²/2``, a lower bound of the
    distance on ``[0, min(s_t, s_cap)]`` because its fourth derivative is bounded by ``m4``.
    """
    s_t = time_to_cover(-b_, -a_, c_)  # the root of c + b s + a s²/2 (signs flipped: exact)
    big = s_t if s_t < s_cap else s_cap
    k_ = a_ - m4 * big * big / 12.0
    if j_ < 0.0:
        k_ += j_ * big / 3.0
    s_ = time_to_cover(-b_, -k_, c_)
    return (s_ if s_ < big else big), s_t


@njit(cache=True)
def _positive_piece(c, d1, d2, d3, ln, m4):
    """True if a distance ``c >= 0`` with derivatives ``d1, d2, d3`` at one end stays > 0 on ``(0, ln]``.

    With the fourth derivative bounded by ``m4``, Taylor's theorem (adverse cubic term, quartic
    remainder bounded with ``s³ <= ln s²``) gives ``d(s) >= c + d1 s + k2 s²``, checked positive.
    """
    k2 = 0.5 * d2 - ((-d3 if d3 < 0.0 else 0.0) / 6.0 + m4 * ln / 24.0) * ln
    if c + ln * (d1 + k2 * ln) <= 0.0:
        return False
    if c <= 0.0:
        return d1 > 0.0
    return k2 <= 0.0 or d1 >= 0.0 or -d1 >= 2.0 * k2 * ln or 4.0 * k2 * c > d1 * d1


@njit(cache=True)
def _certify_free(ta, ha, tb, hb, b2, m4, q_b, v, ha_c, a_c, wc, wim, wre, wre_w, sg, w, depth):
    """No boundary is touched in free flight on ``(ta, tb)``: adaptive Taylor certificate.

    ``ha``, ``hb``: value and three derivatives of the distance to the target boundary at ``ta``, ``tb``
    (``b2`` minus it is the distance to the other one); each half is checked from its outer end with
    :func:`_positive_piece`, and a failing interval is split at its midpoint (depth-first, left half
    first), ``depth`` times, with the data there from the closed form of the flight.
    """
    n_max = 2 * depth + 4
    st_t = np.empty((n_max, 2))
    st_h = np.empty((n_max, 2, 4))
    st_d = np.empty(n_max, np.int64)
    st_t[0, 0], st_t[0, 1] = ta, tb
    for i in range(4):
        st_h[0, 0, i] = ha[i]
        st_h[0, 1, i] = hb[i]
    st_d[0] = depth
    n = 1
    while n > 0:
        n -= 1
        ta, tb, dep = st_t[n, 0], st_t[n, 1], st_d[n]
        h, h1, h2, h3 = st_h[n, 0, 0], st_h[n, 0, 1], st_h[n, 0, 2], st_h[n, 0, 3]
        k, k1, k2, k3 = st_h[n, 1, 0], st_h[n, 1, 1], st_h[n, 1, 2], st_h[n, 1, 3]
        ln = 0.5 * (tb - ta)
        if (
            _positive_piece(h, h1, h2, h3, ln, m4)
            and _positive_piece(b2 - h, -h1, -h2, -h3, ln, m4)
            and _positive_piece(k, -k1, k2, -k3, ln, m4)
            and _positive_piece(b2 - k, k1, -k2, k3, ln, m4)
        ):
            continue
        if dep <= 0:
            return False
        tm = ta + ln
        we = wc * cmath.exp(complex(0.0, w * tm))
        e_ = q_b + tm * (v + ha_c * tm) - (we.imag - wim - tm * wre_w)
        m0 = sg * e_
        m1 = sg * (v + a_c * tm - w * (we.real - wre))
        m2 = sg * (a_c + w * w * we.imag)
        m3 = sg * math.pow(w, 3.0) * we.real
        if not 0.0 < m0 < b2:
            return False
        # right half [tm, tb] below, left half [ta, tm] on top (checked first)
        st_t[n, 0], st_t[n, 1], st_d[n] = tm, tb, dep - 1
        st_h[n, 0, 0], st_h[n, 0, 1], st_h[n, 0, 2], st_h[n, 0, 3] = m0, m1, m2, m3
        st_h[n, 1, 0], st_h[n, 1, 1], st_h[n, 1, 2], st_h[n, 1, 3] = k, k1, k2, k3
        n += 1
        st_t[n, 0], st_t[n, 1], st_d[n] = ta, tm, dep - 1
        st_h[n, 0, 0], st_h[n, 0, 1], st_h[n, 0, 2], st_h[n, 0, 3] = h, h1, h2, h3
        st_h[n, 1, 0], st_h[n, 1, 1], st_h[n, 1, 2], st_h[n, 1, 3] = m0, m1, m2, m3
        n += 1
    return True


@njit(cache=True)
def _push_segment(segs, n: int, t: float, r: float, c0: float, c1: float, c2: float, c3: float) -> int:
    """Store the segment ``(t, region, c0, c1, c2, c3)`` in row ``n`` of ``segs``; the next row."""
    segs[n, 0], segs[n, 1], segs[n, 2] = t, r, c0
    segs[n, 3], segs[n, 4], segs[n, 5] = c1, c2, c3
    return n + 1


@njit(cache=True)
def _gaps(q: float, b: float, start: int) -> tuple[float, float]:
    """Clearances ``(b - q, q + b)`` [m] to the upper and lower flank; the flank the state starts on
    (``start`` 0 upper, 1 lower, -1 none) counts as 0."""
    cu, cl = b - q, q + b
    if start != -1:
        if start == 0:
            cu = 0.0
        else:
            cl = 0.0
    return cu, cl


@njit(cache=True)
def wall_times(v: float, acc: float, cu: float, cl: float) -> tuple[float, float]:
    """Times [s] at which free flight from velocity ``v`` [m/s] under the constant acceleration ``acc``
    [m/s²] first covers the distances ``cu`` up and ``cl`` down [m] (both >= 0) to the walls; ``inf``
    where it never does (the lower wall is the upper one seen with the signs of ``v`` and ``acc``
    flipped, which is exact in floating point).
    """
    return time_to_cover(v, acc, cu), time_to_cover(-v, -acc, cl)


@njit(cache=True)
def loop_fast(par, st, segs, ev):
    """Run the fast loop from the state ``st`` (see the module notes); returns a status.

    Writes segments ``(t, region, c0, c1, c2, c3)`` into ``segs`` (n, 6), events
    ``(t, side, entered, velocity)`` into ``ev`` (m, 4), and its state back into ``st``.
    """
    b, sigma, wd, wn2 = par[0], par[1], par[2], par[3]
    g, w, ph, ghr, ghi = par[4], par[5], par[6], par[7], par[8]
    a_c, t0, t1, t_fast, max_switches, max_grazings = par[9], par[10], par[11], par[12], par[13], par[14]
    w2, w3 = w * w, w * w * w
    g2 = g / w2
    ag = abs(g)
    m4 = ag * w2
    m2 = abs(a_c) + ag
    b2 = 2.0 * b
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
    pi_max = e_win * psum
    pd_max = e_win * (sigma * psum + w * aqf)
    r_min = max(2.0 * pi_max, (pd_max + 2.2 * sigma * pi_max) / (0.8660254 * wd))
    wn3 = wn2 * math.sqrt(wn2)
    wn4 = wn2 * wn2
    m3q, m4q = aqf * w3, aqf * w3 * w
    half_pi = 0.5 * math.pi
    sqrt, inf = math.sqrt, math.inf
    eps = _EPS
    kick = 1e-12 * t_fast
    tol0 = 2.5 * _EPS
    tiny = 8.0 * _EPS
    tiny_span = tiny * max(abs(t0), abs(t1)) + 1e-300
    n_iter = 60
    n_seg_max, n_ev_max = segs.shape[0], ev.shape[0]

    t, region, start, q, v = st[0], int(st[1]), int(st[2]), st[3], st[4]
    stuck, n_ev, n_seg, mode = int(st[5]), int(st[6]), int(st[7]), int(st[8])
    tau, hs, qq, vv = st[9], int(st[10]), st[11], st[12]
    c0, c1, c2, c3 = st[13], st[14], st[15], st[16]
    side, v_e, new = int(st[18]), st[19], int(st[17])
    hit = hs
    if mode == 2:
        v_e = vv
    while True:
        if mode == 0:
            if n_seg + 1 > n_seg_max or n_ev + 2 > n_ev_max:
                st[0], st[1], st[2], st[3], st[4] = t, region, start, q, v
                st[5], st[6], st[7], st[8] = stuck, n_ev, n_seg, 0
                return 6
            tau_max = t1 - t
            if region == 0:
                # ================================================= free flight
                e0 = cmath.exp(iw * t + iph)
                wre, wim = g2 * e0.real, g2 * e0.imag
                wc = complex(wre, wim)
                wre_w = w * wre
                tau, qq, vv = 0.0, q, v
                acc, jerk = a_c + w2 * wim, w3 * wre
                hs = 2
                cu, cl = _gaps(q, b, start)
                stu, stl = wall_times(v, acc, cu, cl)
                if stu <= stl:
                    s, s_o, sg, qb, c_, g0 = stu, stl, -1.0, b, cu, cl
                else:
                    s, s_o, sg, qb, c_, g0 = stl, stu, 1.0, -b, cl, cu
                b0, a0, j0 = sg * v, sg * acc, sg * jerk
                n_newton = 1
                if c_ == 0.0 and s < tau_max:
                    d_ = 0.25 * a0 * a0 - b0 * j0 / 1.5
                    if d_ >= 0.0 and a0 < 0.0:
                        s, n_newton = 2.0 * b0 / (sqrt(d_) - 0.5 * a0), 0
                    else:
                        s, sg, qb, c_, g0 = s_o, -sg, -qb, g0, c_
                        b0, a0, j0 = -b0, -a0, -j0
                if not s < tau_max and j0 < 0.0 and c_ > 0.0:
                    s, n_newton = (6.0 * c_ / -j0) ** (1.0 / 3.0), 4
                for _ in range(n_newton):
                    dp = b0 + s * (a0 + 0.5 * j0 * s)
                    if not dp < 0.0:
                        break
                    s -= (c_ + s * (b0 + s * (0.5 * a0 + s * j0 / 6.0))) / dp
                if s < tau_max:
                    tau = s
                    q_b = q - qb
                    for _ in range(8):
                        if not 0.0 < tau < tau_max:
                            break
                        we = wc * cmath.exp(iw * tau)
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
                        if adl * 1e5 > tau:
                            tau += dl
                            continue
                        hp = vv + acc * dl
                        a3 = adl * adl * adl
                        if m4 * a3 <= sg * -hp * eps and (
                            (abs(jerk) / 6.0 + m4 * adl / 24.0) * a3 <= sg * -hp * eps * abs(t + tau)
                        ):
                            sig = 0.5 * (tau + dl)
                            ub = tau - sig
                            jb = sg * jerk
                            ak = sg * acc
                            d1 = -sg * vv
                            if (
                                c_ == 0.0
                                and b0 > 0.0
                                and d1 > 0.0
                                and tau + dl < tau_max
                                and a0 + ((j0 if j0 > 0.0 else 0.0) + 0.5 * m4 * sig) * sig < 0.0
                                and ak + ((-jb if jb < 0.0 else 0.0) + 0.5 * m4 * ub) * ub < 0.0
                                and b0 * d1 * tau < (b2 - (sg * e_ if sg * e_ > 0.0 else 0.0)) * (b0 + d1)
                            ):
                                ok = True
                            else:
                                mf, mb = m4 * sig / 24.0, m4 * ub / 24.0
                                k2 = 0.5 * a0 - ((-j0 if j0 < 0.0 else 0.0) / 6.0 + mf) * sig
                                ok = (
                                    tau + dl < tau_max
                                    and c_ + sig * (b0 + k2 * sig) > 0.0
                                    and (
                                        (b0 > 0.0)
                                        if c_ <= 0.0
                                        else (
                                            k2 <= 0.0 or b0 >= 0.0 or -b0 >= 2.0 * k2 * sig or 4.0 * k2 * c_ > b0 * b0
                                        )
                                    )
                                )
                                if ok:
                                    kb = (jb if jb > 0.0 else 0.0) / 6.0 + mb
                                    ok = d1 > 0.0 and d1 + (0.5 * sg * acc - kb * ub) * ub > 0.0
                                if ok and not (
                                    c_ + sig * ((b0 if b0 > 0.0 else -b0) + 0.5 * m2 * sig) < b2
                                    and ub * (d1 + 0.5 * m2 * ub) < b2 - (sg * e_ if sg * e_ > 0.0 else 0.0)
                                ):
                                    k2 = -0.5 * a0 - ((j0 if j0 > 0.0 else 0.0) / 6.0 + mf) * sig
                                    ok = g0 + sig * (k2 * sig - b0) > 0.0 and (
                                        (b0 < 0.0)
                                        if g0 <= 0.0
                                        else (k2 <= 0.0 or b0 <= 0.0 or b0 >= 2.0 * k2 * sig or 4.0 * k2 * g0 > b0 * b0)
                                    )
                                    if ok:
                                        d1 = sg * vv
                                        k2 = -0.5 * sg * acc - ((-jb if jb < 0.0 else 0.0) / 6.0 + mb) * ub
                                        gk = b2 - sg * e_
                                        ok = gk + ub * (d1 + k2 * ub) > 0.0 and (
                                            k2 <= 0.0 or d1 >= 0.0 or -d1 >= 2.0 * k2 * ub or 4.0 * k2 * gk > d1 * d1
                                        )
                            if not ok and tau + dl < tau_max:
                                ok = _certify_free(
                                    0.0,
                                    (c_, b0, a0, j0),
                                    tau,
                                    (0.0, sg * vv, sg * acc, jb),
                                    b2,
                                    m4,
                                    q_b,
                                    v,
                                    ha_c,
                                    a_c,
                                    wc,
                                    wim,
                                    wre,
                                    wre_w,
                                    sg,
                                    w,
                                    3,
                                )
                            if ok:
                                vv += dl * (acc + 0.5 * jerk * dl)
                                tau += dl
                                hs = -1 if sg > 0.0 else 1
                            break
                        tau += dl
                    if hs == 2:
                        tau, vv = 0.0, v
                        acc, jerk = a_c + w2 * wim, w3 * wre
                for _ in range(n_iter if hs == 2 else 0):
                    cu, cl = _gaps(qq, b, start if tau == 0.0 else -1)
                    stu, stl = wall_times(vv, acc, cu, cl)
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
                    far = inf
                    af = -0.5 * a_ if a_ > 0.0 else 0.0
                    jf = (j_ if j_ > 0.0 else -j_) / 6.0
                    if cf - s * (b_ - s * (af - s * (jf + m4 * s / 24.0))) <= 0.0:
                        far, far_t = _taylor_step(cf, -b_, -a_, -j_, s_cap, m4)
                        if far < s:
                            s, far, s_t, idx = far, s, far_t, 1 - idx
                            b_, a_, j_, cf = -b_, -a_, -j_, c_
                    if tau == 0.0:
                        if start != -1 and s < kick:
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
                    we = wc * cmath.exp(iw * tau)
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
                if hs == 2:  # no certificate: the general march (in Python) decides
                    st[0], st[1], st[2], st[3], st[4] = t, region, start, q, v
                    st[5], st[6], st[7], st[8] = stuck, n_ev, n_seg, 1
                    return 1
                mode = 10
            else:
                # ================================================= contact on side `region`
                side = region
                hit = -1
                if start != -1:
                    qc = qf * cmath.exp(iw * t + iph)
                    xp, vp = p0 + qc.real, -w * qc.imag
                    alpha = -xp
                    beta = (v - vp - sigma * xp) / wd
                    c0, c1, c2, c3 = alpha, beta, p0, 0.0
                    zc = complex(alpha, -beta) if side == 1 else complex(-alpha, beta)
                    r0 = abs(zc)
                    if r0 > r_min:
                        rho = pi_max / r0
                        dlt = math.asin(rho)
                        psi = math.atan2(zc.imag, zc.real)
                        if -dlt <= psi + half_pi <= dlt:
                            tau_c = (half_pi - psi) / wd
                            lo, hi = tau_c - dlt / wd, tau_c + dlt / wd
                            if hi <= tau_max:
                                p0r, p1r = side * xp / r0, side * vp / r0
                                ec = math.exp(sigma * tau_c)
                                arg = ec * (p0r + p1r * tau_c)
                                arg = rho if arg > rho else (-rho if arg < -rho else arg)
                                dt_ = math.asin(arg) / wd
                                arg = ec * (1.0 + sigma * dt_) * (p0r + p1r * (tau_c + dt_))
                                arg = rho if arg > rho else (-rho if arg < -rho else arg)
                                tau = tau_c + math.asin(arg) / wd
                                qs = side * qc
                                c0s = side * p0
                                m3 = r0 * wn3 + m3q
                                m4c = r0 * wn4 + m4q
                                for _ in range(n_iter):
                                    h0 = zc * cmath.exp(lam * tau)
                                    h1 = h0 * lam
                                    qe = qs * cmath.exp(iw * tau)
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
                                            hit = 1
                                        break
                                    if f > 0.0:
                                        lo = tau
                                    else:
                                        hi = tau
                                    tau += d
                                    if not lo < tau < hi:
                                        tau = 0.5 * (lo + hi)
                            elif lo > tau_max:
                                z = complex(alpha, -beta) * cmath.exp(lam * tau_max)
                                ez = qc * cmath.exp(iw * tau_max)
                                v_e = (z * lam).real + (iw * ez).real
                                tau, hit = tau_max, 0
                if hit == -1:  # no certificate (or not starting on the boundary): the march, in Python
                    st[0], st[1], st[2], st[3], st[4] = t, region, start, q, v
                    st[5], st[6], st[7], st[8] = stuck, n_ev, n_seg, 2
                    return 2
                mode = 20
        if mode == 1:  # free march result from Python
            mode = 10
        elif mode == 2:  # contact march result from Python
            side = region
            mode = 20
        if mode == 10 or mode == 20:
            into = mode == 10  # a free flight ends in contact, a contact ends in free flight
            if into:  # free flight up to the flank hs = ±1, or to the end of the span (hs = 0)
                n_seg = _push_segment(segs, n_seg, t, 0.0, q, v, a_c, 0.0)
                done = hs == 0
            else:  # contact on `side` until it is left (hit = 1), or to the end of the span (hit = 0)
                n_seg = _push_segment(segs, n_seg, t, side + 0.0, c0, c1, c2, c3)
                done = hit == 0
            if done:
                st[7] = n_seg
                st[6] = n_ev
                return 0
            t_sw = t + tau
            if into:
                side, v_e = hs, vv
            # a clear switch (the velocity leaves the segment's region, not a grazing): no rule needed
            if (side * v_e > 0.0 if into else (side * v_e < 0.0 and b > 0.0)) and tau > tiny_span:
                ev[n_ev, 0], ev[n_ev, 1], ev[n_ev, 2], ev[n_ev, 3] = t_sw, side, 1.0 if into else 0.0, v_e
                n_ev += 1
                if n_ev > max_switches:
                    st[20] = t_sw
                    return 4
                stuck, region, start = 0, (side if into else 0), (0 if into or side == 1 else 1)
                t, q, v = t_sw, side * b, v_e
                mode = 0
                continue
            mode = 30
        # ===================================================== switch at t + tau on `side`
        t_sw = t + tau
        if mode == 30:
            new = switch_region(side, side * v_e, b)
            if new == UNDECIDED:  # the drive decides: Python
                st[0], st[1], st[2], st[3], st[4] = t, region, start, q, v
                st[5], st[6], st[7], st[8] = stuck, n_ev, n_seg, 3
                st[9], st[18], st[19] = tau, side, v_e
                return 3
        if region == 0:
            if new != 0:
                ev[n_ev, 0], ev[n_ev, 1], ev[n_ev, 2], ev[n_ev, 3] = t_sw, side, 1.0, v_e
                n_ev += 1
        elif new != side:
            ev[n_ev, 0], ev[n_ev, 1], ev[n_ev, 2], ev[n_ev, 3] = t_sw, side, 0.0, v_e
            n_ev += 1
            if new != 0:
                ev[n_ev, 0], ev[n_ev, 1], ev[n_ev, 2], ev[n_ev, 3] = t_sw, new, 1.0, v_e
                n_ev += 1
        if new == region:
            st[21] += 1.0
            if st[21] > max_grazings:
                st[20], st[19], st[18], st[1], st[6] = t_sw, v_e, side, region, n_ev
                return 5
        else:
            st[21] = 0.0
        # no progress: a segment below the ulp of t, or not much longer than the start kick (a grazing
        # state whose region flips on round-off, e.g. b = 0 at rest with u = 0, or a start on the boundary
        # at rest under zero forcing, where each segment is the kick rounded up)
        if tau <= tiny * (t_sw if t_sw > 0.0 else -t_sw) + 1e-300 or tau <= 4.0 * kick:
            stuck += 1
            if stuck > 50:
                st[20], st[19], st[18], st[1], st[6] = t_sw, v_e, side, region, n_ev
                return 5
        else:
            stuck = 0
        if n_ev > max_switches:
            st[20] = t_sw
            return 4
        v_e, start = entry_state(new, side, v_e)
        region = new
        t, q, v = t_sw, side * b, v_e
        mode = 0


#: True when :func:`loop_fast` is compiled by numba.
COMPILED = hasattr(loop_fast, "py_func")


#: The loop as a plain Python function (the fallback; call it with ``par`` and ``st`` as float lists).
PY_LOOP = getattr(loop_fast, "py_func", loop_fast)
