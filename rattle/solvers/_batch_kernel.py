"""Compiled pieces of the batch solver (:mod:`rattle.solvers.batch`): whole cases without Python.

Three jobs, for a :class:`~rattle.components.drives.HarmonicDrive` with at most one harmonic:

* :func:`march_free` and :func:`march_contact`: the general certified march of
  :mod:`rattle.solvers.exact` (``_march_free`` / ``_march_contact``) for one harmonic and a constant
  offset, the same arithmetic in the same order, so that the fast switch loop
  (``rattle.solvers._exact_kernel.loop_fast``) can be resumed without returning to Python when a
  segment has no fast certificate;
* :func:`run_case`: the fast loop with every status that needed Python handled here (the general
  march, the drive's sign at a switch with zero velocity); it returns 0 (done) or an error status;
* :func:`window_moments`: integrals over a time window of the contact acceleration
  ``g(t) = f_n(t)/m_e`` [m/s²] of a solved case, in closed form segment by segment, and its peak.

Parameter row ``par`` (float64): entries 0-14 as ``loop_fast`` (see ``rattle.solvers._exact_kernel``),
then 15 ``Σ|G|`` (``gsum``) [m/s²], 16 the bound ``|G||H|ω²`` of the particular solution's curvature
(``mp``) [m/s²].

Without numba, or with ``NUMBA_DISABLE_JIT=1``, these are the same plain Python functions.
"""

from __future__ import annotations

import cmath
import math

import numpy as np

from rattle._jit import njit
from rattle.solvers import _exact_kernel as kern

N_PAR = 17

#: State entries: those of ``loop_fast`` plus two counters, the segments the general march solved and the
#: switches at zero velocity that the drive decided.
N_STATE = kern.N_STATE + 2

_EPS = float(np.finfo(float).eps)
_MAX_MARCH = 200_000  # marching steps per segment before giving up (as rattle.solvers.exact)

#: Final statuses of :func:`run_case` besides ``loop_fast``'s 0 (done), 4 (too many switches), 5 (stuck).
MARCH_FAILED = 7


@njit(cache=True)
def march_free(par, ts, q0, v0, tau_max, start):
    """First boundary hit in free flight from ``(ts, q0, v0)``: ``(tau, hit, v)``.

    ``hit``: 1 upper flank, -1 lower flank, 0 none (``tau = tau_max``), 2 no convergence.  ``start``:
    the flank the flight leaves (0 upper, 1 lower, -1 none).  ``rattle.solvers.exact._march_free`` with
    one harmonic and ``a1 = 0``.
    """
    b, g, w, ph, a0 = par[0], par[4], par[5], par[6], par[9]
    t_fast, gsum = par[12], par[15]
    wj = (g / (w * w)) * cmath.exp(complex(0.0, w * ts + ph))
    wim, wre_w = wj.imag, w * wj.real
    iw = complex(0.0, w)
    m_ = max(abs(a0), abs(a0 + 0.0 * tau_max)) + gsum
    ha0 = 0.5 * a0
    kick = 1e-12 * t_fast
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
            return tau, 1, v
        elif cl <= 0.0:
            return tau, -1, v
        if m_ > 0.0:
            bu = -v
            d_ = math.sqrt(bu * bu + 2.0 * m_ * cu)
            su = (bu + d_) / m_ if bu >= 0.0 else 2.0 * cu / (d_ - bu)
            d_ = math.sqrt(v * v + 2.0 * m_ * cl)
            sl = (v + d_) / m_ if v >= 0.0 else 2.0 * cl / (d_ - v)
        else:
            su = math.inf if v <= 0.0 else cu / v
            sl = math.inf if v >= 0.0 else cl / -v
        if tau == 0.0 and start != -1:
            if start == 0:
                su = max(su, kick)
            else:
                sl = max(sl, kick)
        s = su if su < sl else sl
        if tau > 0.0 and s <= tol0 * abs(ts + tau):
            return tau, (1 if su <= sl else -1), v
        tau += s
        last = tau >= tau_max
        if last:
            tau = tau_max
        q = q0 + tau * (v0 + tau * (ha0 + tau * 0.0))
        v = v0 + tau * (a0 + 0.0 * tau)
        we = wj * cmath.exp(iw * tau)
        q -= we.imag - wim - tau * wre_w
        v -= w * (we.real - wj.real)
        if last:
            return tau, 0, v
    return tau, 2, v


@njit(cache=True)
def march_contact(par, side, ts, x0, v0, tau_max, start):
    """First exit from contact on ``side`` (±1): ``(tau, hit, x, v, alpha, beta, p0)``.

    ``hit``: 1 the contact is left at ``tau`` (``x = 0``), 0 it lasts to ``tau_max``, 2 no convergence;
    ``x`` [m] and ``v`` [m/s] at ``tau``, and the segment's closed-form coefficients.
    ``rattle.solvers.exact._march_contact`` with one harmonic and ``a1 = 0``.
    """
    b, sigma, wd, wn2 = par[0], par[1], par[2], par[3]
    w, ph, ghr, ghi, a0 = par[5], par[6], par[7], par[8], par[9]
    t_fast, mp = par[12], par[16]
    p1 = 0.0 / wn2
    p0 = (a0 - 2.0 * sigma * p1) / wn2
    qj = complex(ghi, -ghr) * cmath.exp(complex(0.0, w * ts + ph))
    iw = complex(0.0, w)
    iwq = iw * qj
    xp = p0 + qj.real
    vp = p1 + iwq.real
    alpha = x0 - xp
    beta = (v0 - vp + sigma * alpha) / wd
    sg = float(side)
    lam = complex(-sigma, wd)
    zc = complex(sg * alpha, -sg * beta)
    zl = zc * lam
    hq, hiwq = sg * qj, sg * iwq
    p0s, p1s = sg * p0, sg * p1
    r0 = abs(zc)
    rw2 = r0 * wn2
    kick = 1e-12 * t_fast
    tol0 = 2.5 * _EPS
    tau = 0.0
    c_, b_ = sg * x0, sg * v0
    e = 1.0
    for _ in range(_MAX_MARCH):
        if tau == 0.0:
            if start:
                c_ = 0.0
        elif c_ <= 0.0:
            return tau, 1, sg * b, sg * b_, alpha, beta, p0
        m_ = rw2 * e + mp
        if m_ > 0.0:
            d_ = math.sqrt(b_ * b_ + 2.0 * m_ * c_)
            s = (b_ + d_) / m_ if b_ >= 0.0 else 2.0 * c_ / (d_ - b_)
        else:
            s = math.inf if b_ >= 0.0 else c_ / -b_
        if tau == 0.0:
            if start and s < kick:
                s = kick
        elif s <= tol0 * abs(ts + tau):
            return tau, 1, sg * b, sg * b_, alpha, beta, p0
        tau += s
        if tau >= tau_max:
            tau = tau_max
            z = complex(alpha, -beta) * cmath.exp(lam * tau)
            ez = cmath.exp(iw * tau)
            x = z.real + p0 + p1 * tau + (qj * ez).real
            vx = (z * lam).real + p1 + (iwq * ez).real
            return tau, 0, x + sg * b, vx, alpha, beta, p0
        z = cmath.exp(lam * tau)
        c_ = (zc * z).real + p0s + p1s * tau
        b_ = (zl * z).real + p1s
        ez = cmath.exp(iw * tau)
        c_ += (hq * ez).real
        b_ += (hiwq * ez).real
        e = abs(z)
    return tau, 2, 0.0, 0.0, alpha, beta, p0


@njit(cache=True)
def _entered_from(par, side, v, t):
    """Region entered from the flank ``side`` with velocity ``v`` at ``t`` (the drive decides at ``v = 0``)."""
    w = side * v
    if w == 0.0:
        w = side * (par[9] + par[4] * math.sin(par[5] * t + par[6]))
        if w == 0.0:
            t2 = t + 1e-9 * par[12]
            w = side * (par[9] + par[4] * math.sin(par[5] * t2 + par[6]))
    if w > 0.0:
        return side
    if par[0] > 0.0:
        return 0
    return -side


@njit(cache=True)
def run_case(par, st, segs, ev):
    """Run one case to its end: ``loop_fast`` with the general march and the switch rule done here.

    ``st`` has :data:`N_STATE` entries (the last two count the marched segments and the drive-decided
    switches).  Returns the status: 0
    done, 4 too many switches, 5 no progress, 6 output arrays full (grow them and call again),
    :data:`MARCH_FAILED` a march did not converge.
    """
    b, t1 = par[0], par[11]
    while True:
        s = kern.loop_fast(par, st, segs, ev)
        if s == 0 or s == 4 or s == 5 or s == 6:
            return s
        t, region, q, v = st[0], int(st[1]), st[3], st[4]
        start = int(st[2])
        if s == 1 or s == 2:
            st[N_STATE - 2] += 1.0
        elif s == 3:
            st[N_STATE - 1] += 1.0
        if s == 1:
            tau, hit, vv = march_free(par, t, q, v, t1 - t, start)
            if hit == 2:
                st[20] = t + tau
                return MARCH_FAILED
            st[9], st[10], st[12] = tau, hit, vv
        elif s == 2:
            tau, hit, q_e, v_e, al, be, p0 = march_contact(par, region, t, q - region * b, v, t1 - t, start != -1)
            if hit == 2:
                st[20] = t + tau
                return MARCH_FAILED
            st[9], st[10], st[11], st[12] = tau, hit, q_e - region * b, v_e
            st[13], st[14], st[15], st[16] = al, be, p0, 0.0
        else:  # s == 3
            st[17] = _entered_from(par, int(st[18]), st[19], t + st[9])


@njit(cache=True)
def _exp_integral(mu, e_a, e_l, length):
    """``∫_{t_a}^{t_a+L} e^{μτ} dτ`` from ``e_a = e^{μ t_a}`` and ``e_l = e^{μL}`` (series where ``|μL|`` is small)."""
    z = mu * length
    if abs(z) < 1e-2:
        return e_a * length * (1.0 + z * (0.5 + z * (1.0 / 6.0 + z * (1.0 / 24.0 + z * (1.0 / 120.0 + z / 720.0)))))
    return e_a * (e_l - 1.0) / mu


@njit(cache=True)
def window_moments(par, segs, n_seg, t_end, t_a, t_b, n_peak):
    """``(∫g dt, ∫g² dt, max|g|)`` over ``[t_a, t_b]`` of ``g = f_n/m_e`` [m/s²] of a solved case.

    In a contact segment on side ``s`` (``x = q - s b``, coefficients ``α, β, p0`` of ``segs``)
    ``g = ω_n² x + 2σ x' = K + Re(A e^{λτ}) + Re(B e^{iωτ})`` with ``K = ω_n² p0``,
    ``A = (α - iβ)(ω_n² + 2σλ)``, ``B = Q (ω_n² + 2iσω)``, ``Q = (G Im H - iG Re H) e^{i(ω t_s + φ)}``,
    so both integrals are sums of exponential integrals (``Re a Re b = Re(ab + a b̄)/2``); free flight
    has ``g = 0``.  The peak is the largest ``|g|`` on equally spaced points of each contact piece in the
    window, ``n_peak`` per period ``2π/ω_d`` of the contact oscillation (at least ``n_peak`` per piece),
    refined by the vertex of the parabola through the largest one and its neighbours.
    """
    sigma, wd, wn2 = par[1], par[2], par[3]
    w, ph, ghr, ghi = par[5], par[6], par[7], par[8]
    lam = complex(-sigma, wd)
    iw = complex(0.0, w)
    two_pi = 2.0 * math.pi
    s1 = 0.0
    s2 = 0.0
    peak = 0.0
    for i in range(n_seg):
        if segs[i, 1] == 0.0:
            continue
        ts = segs[i, 0]
        te = segs[i + 1, 0] if i + 1 < n_seg else t_end
        lo = ts if ts > t_a else t_a
        hi = te if te < t_b else t_b
        if not hi > lo:
            continue
        ta, ln = lo - ts, hi - lo
        k_ = wn2 * segs[i, 4]
        a_ = complex(segs[i, 2], -segs[i, 3]) * (wn2 + 2.0 * sigma * lam)
        b_ = complex(ghi, -ghr) * cmath.exp(complex(0.0, w * ts + ph)) * (wn2 + 2.0 * sigma * iw)
        ea_l = cmath.exp(lam * ta) if ta != 0.0 else complex(1.0, 0.0)
        ea_w = cmath.exp(iw * ta) if ta != 0.0 else complex(1.0, 0.0)
        el_l, el_w = cmath.exp(lam * ln), cmath.exp(iw * ln)
        i_l = _exp_integral(lam, ea_l, el_l, ln)
        i_w = _exp_integral(iw, ea_w, el_w, ln)
        lin = (a_ * i_l).real + (b_ * i_w).real
        s1 += k_ * ln + lin
        sq = k_ * ln * k_ + 2.0 * k_ * lin
        aa, bb = abs(a_), abs(b_)
        sq += 0.5 * ((a_ * a_ * _exp_integral(2.0 * lam, ea_l * ea_l, el_l * el_l, ln)).real
                     + aa * aa * _exp_integral(complex(-2.0 * sigma, 0.0), complex(abs(ea_l) ** 2, 0.0),
                                               complex(abs(el_l) ** 2, 0.0), ln).real)
        sq += 0.5 * ((b_ * b_ * _exp_integral(2.0 * iw, ea_w * ea_w, el_w * el_w, ln)).real + bb * bb * ln)
        sq += (a_ * b_ * _exp_integral(lam + iw, ea_l * ea_w, el_l * el_w, ln)).real
        sq += (a_ * b_.conjugate() * _exp_integral(lam - iw, ea_l * ea_w.conjugate(), el_l * el_w.conjugate(),
                                                   ln)).real
        s2 += sq
        if n_peak > 0:  # the samples by recurrence: e^{μ(τ+h)} = e^{μτ} e^{μh}
            n_pts = n_peak * (1 + int(ln * wd / two_pi))
            h = ln / n_pts
            za, zb = a_ * ea_l, b_ * ea_w
            ra, rb = cmath.exp(lam * h), cmath.exp(iw * h)
            best, jb, gm, g0, gp = -1.0, 0, 0.0, 0.0, 0.0
            prev = 0.0
            for j in range(n_pts + 1):
                agj = abs(k_ + za.real + zb.real)
                if agj > best:
                    best, jb, gm, g0 = agj, j, prev, agj
                if j == jb + 1:
                    gp = agj
                prev = agj
                za *= ra
                zb *= rb
            if 0 < jb < n_pts:
                den = gm - 2.0 * g0 + gp
                if den < 0.0:
                    best = g0 - 0.125 * (gp - gm) ** 2 / den
            if best > peak:
                peak = best
    return s1, s2, peak


@njit(cache=True)
def doubled(a):
    """A copy of the 2-D buffer ``a`` with twice the rows (the new rows uninitialised): output arrays grow."""
    out = np.empty((2 * a.shape[0], a.shape[1]))
    out[: a.shape[0]] = a
    return out


@njit(cache=True)
def drive_window_batch(par, st0, win, n_peak, seg_cap, ev_cap):
    """Solve every case (rows of ``par``/``st0``) and reduce it over its window ``win[i] = (t_a, t_b)``.

    Returns ``(status, mom, cnt, ent_off, ent)``: per case the final status (0 done), ``mom = (∫g, ∫g²,
    max|g|)`` over the window, ``cnt = (drive, coast)`` contact entries with ``t_a <= t <= t_b``, and all its
    contact entries ``ent[ent_off[i]:ent_off[i+1]] = (t, side)`` in time order (for the mode rule).
    """
    n = par.shape[0]
    status = np.zeros(n, np.int64)
    mom = np.zeros((n, 3))
    cnt = np.zeros((n, 2), np.int64)
    ent_off = np.zeros(n + 1, np.int64)
    ent = np.empty((max(ev_cap, 16) * max(n, 1), 2))
    segs = np.empty((max(seg_cap, 64), 6))
    ev = np.empty((max(ev_cap, 128), 4))
    st = np.empty(st0.shape[1])
    n_ent = 0
    for i in range(n):
        for j in range(st0.shape[1]):
            st[j] = st0[i, j]
        while True:
            s = run_case(par[i], st, segs, ev)
            if s != 6:
                break
            segs, ev = doubled(segs), doubled(ev)
        status[i] = s
        if s != 0:
            ent_off[i + 1] = n_ent
            continue
        n_seg, n_ev = int(st[7]), int(st[6])
        t_a, t_b = win[i, 0], win[i, 1]
        m1, m2, pk = window_moments(par[i], segs, n_seg, par[i, 11], t_a, t_b, n_peak)
        mom[i, 0], mom[i, 1], mom[i, 2] = m1, m2, pk
        while n_ent + n_ev > ent.shape[0]:
            ent = doubled(ent)
        for k in range(n_ev):
            if ev[k, 2] != 0.0:
                te, sd = ev[k, 0], ev[k, 1]
                ent[n_ent, 0], ent[n_ent, 1] = te, sd
                n_ent += 1
                if t_a <= te <= t_b:
                    if sd > 0.0:
                        cnt[i, 0] += 1
                    else:
                        cnt[i, 1] += 1
        ent_off[i + 1] = n_ent
    return status, mom, cnt, ent_off, ent[:n_ent].copy()
