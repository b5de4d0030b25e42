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
canonical case): the switch loop of ``rattle.solvers._exact_kernel``, one loop on scalar
``math``/``cmath`` arithmetic with per-call constants, compiled by numba when it is installed
(``accelerate``, :data:`ACCELERATE`) and otherwise run as the same plain Python function.  Each switch
is found by *predict, refine, certify*; whenever a certificate fails, that segment is handed to the
general march above (the kernel returns to Python for it), so the fast path changes the cost, never
the answer (tests compare the two switch by switch, and the kernel with stored values of the code
before this kernel became the only fast loop).

Fallback without numba, measured on ``benchmarks/bench_pair.py``'s case (5 drive periods from rest,
168 switches, 2001 output times; per solve, best and median of 9 interleaved rounds of 5 calls, one
process, shared 2-core machine): compiled kernel 0.90 / 1.01 ms; the kernel as plain Python with
float-list state 3.35 / 3.51 ms; the same with numpy-array state 5.41 / 5.61 ms; the general march
(``search="march"``) 5.35 / 5.48 ms; the former hand-written pure-Python loop 3.00 / 4.82 ms (after
the change, same protocol: compiled 1.07 / 1.11, plain Python 3.24 / 3.31, march 5.16 / 5.19 ms).  So the
fallback is the kernel's plain Python function with its parameters and state as Python float lists
(about 1.1x the former loop, 1.6x faster than the march), which keeps one switch loop and gives the
same switches bit for bit as the compiled kernel on the comparison cases.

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
evaluation of the stored segment coefficients (:mod:`rattle.solvers.exact_model`).
"""


from __future__ import annotations

import cmath
import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from rattle._validate import check_choice, check_t_eval
from rattle.components.contact import flank_region
from rattle.components.drives import HarmonicDrive, PiecewiseLinearDrive
from rattle.conventions import COAST, DRIVE, FREE
from rattle.errors import ParameterError, SolverError
from rattle.models.pair import RattlePair, RattleProblem
from rattle.perturb import perturb_state
from rattle.solution import Solution
from rattle.solvers.exact_model import (
    UNDECIDED,
    ExactModel,
    build_exact_model,
    entry_state,
    exact_solution,
    switch_region,
)

#: Drive types the exact solver understands.
EXACT_DRIVES = (HarmonicDrive, PiecewiseLinearDrive)


_EPS = np.finfo(float).eps


_MAX_MARCH = 200_000  # marching steps per segment before giving up


#: Switch searches of :func:`solve_exact`: ``"auto"`` (the fast path for a harmonic drive with
#: at most one harmonic, the general march otherwise) and ``"march"`` (always the general march).
SEARCHES = ("auto", "march")


# ---------------------------------------------------------------- free flight
def _march_free(
    mod: ExactModel, ts: float, q0: float, v0: float, a0: float, a1: float, tau_max: float, start: int | None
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
    mod: ExactModel, ts: float, x0: float, v0: float, a0: float, a1: float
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
    mod: ExactModel, side: int, ts: float, x0: float, v0: float, a0: float, a1: float, tau_max: float, start: bool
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


# ------------------------------------------------------- optional numba kernel
#: Run the fast loop compiled by numba when numba is installed (the default); ``False`` runs the same
#: kernel as plain Python (same switches; the fallback when numba is missing or disabled).
ACCELERATE = True


_KERNEL: list[Any] = []  # [the kernel module], filled on first use (numba is imported lazily)


def _kernel() -> Any:
    """The kernel module (its ``COMPILED`` is False when numba is missing or ``NUMBA_DISABLE_JIT`` is set)."""
    if not _KERNEL:
        from rattle.solvers import _exact_kernel

        _KERNEL.append(_exact_kernel)
    return _KERNEL[0]


#: Consecutive grazings (a contact boundary reached without a change of region) that count as a stall,
#: e.g. a start on the boundary at rest under zero forcing, where round-off keeps the state on the
#: boundary and the switch loop would crawl forward in ever shorter segments instead of finishing.
MAX_GRAZINGS = 200


def kernel_inputs(
    kern: Any, mod: ExactModel, t0: float, t1: float, region: int, start: int | None, q: float, v: float,
    a_c: float, max_switches: int,
) -> tuple[list[float], list[float]]:
    """The parameters ``par`` and the initial state ``st`` of the fast loop, as Python float lists.

    See ``rattle.solvers._exact_kernel`` for their layout; ``start`` is the boundary the state starts
    on (None: inside a region), ``a_c`` the constant part of the excitation [m/s²].
    """
    if mod.harm:
        (g, w, ph), (ghr, ghi) = mod.harm[0], mod.hp[0]
    else:
        g, w, ph, ghr, ghi = 0.0, 1.0, 0.0, 0.0, 0.0
    par = [float(x) for x in (mod.b, mod.sigma, mod.wd, mod.wn2, g, w, ph, ghr, ghi, a_c, t0, t1, mod.t_fast,
                              max_switches, MAX_GRAZINGS)]
    st = [0.0] * kern.N_STATE
    st[:5] = float(t0), float(region), -1.0 if start is None else float(start), float(q), float(v)
    return par, st


def _loop_kernel(
    kern: Any,
    compiled: bool,
    mod: ExactModel,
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
    """The fast loop (:func:`rattle.solvers._exact_kernel.loop_fast`), compiled or as plain Python.

    The general march, ``entered_from`` and the errors stay here (the kernel returns a status for them
    and is resumed).  Uncompiled, the parameters and the state are Python float lists (numpy scalars
    would make the arithmetic ~1.6x slower); the output arrays are numpy in both modes.  Returns the
    segments as rows ``(t, region, c0, c1, c2, c3)`` and the raw events.
    """
    b = mod.b
    par_l, st_l = kernel_inputs(kern, mod, t0, t1, region, start, q, v, a_c, max_switches)
    if compiled:
        par, st, loop = np.array(par_l), np.array(st_l), kern.loop_fast
    else:
        par, st, loop = par_l, st_l, kern.PY_LOOP
    segs, ev = np.empty((256, 6)), np.empty((512, 4))
    while True:
        status = loop(par, st, segs, ev)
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
            st[9:17] = [tau, 1.0 if h else 0.0, q_e - region * b, v_e, *coef]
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


def _check_exact_inputs(pair: Any, drive: Any) -> None:
    if not isinstance(pair, RattlePair):
        raise ParameterError("pair", pair, "a RattlePair")
    if pair.time_varying:
        raise ParameterError("pair.stiffness", pair.stiffness, "a constant stiffness [N/m] for the exact solver")
    if not isinstance(drive, EXACT_DRIVES):
        raise ParameterError("drive", drive, "a HarmonicDrive or PiecewiseLinearDrive (exact solver)")


def solve_exact(
    problem: RattleProblem,
    *,
    t_eval: ArrayLike | None = None,
    max_switches: int = 10_000_000,
    search: str = "auto",
    accelerate: bool | None = None,
) -> Solution:
    """Exact piecewise closed-form response of the rattle SDOF (eq 2.10/2.11): method ``"exact"``.

    Parameters
    ----------
    problem : RattleProblem
        Pair (constant stiffness, contact damping ratio ``ζ < 1``), drive (a
        :class:`~rattle.components.drives.HarmonicDrive` or
        :class:`~rattle.components.drives.PiecewiseLinearDrive`, ``θ1''(t)`` [rad/s²]), span [s] and
        initial ``(q [m], q' [m/s])``.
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
        Run the fast path compiled by numba when numba is installed (default: the module flag
        :data:`ACCELERATE`, true); ``False``: the same kernel as plain Python.

    Returns
    -------
    Solution
        ``t`` [s], ``y = (q [m], q' [m/s])``, ``extras["force"]`` contact force [N],
        ``extras["drive"]`` excitation ``u`` [m/s²], ``extras["driving_acceleration"]``
        [rad/s²], ``extras["region"]`` (+1/0/-1), every switch as a
        :class:`~rattle.solution.ContactEvent` (time to a few ulp), and ``stats``
        (``n_segments``, ``n_switches``, ``method``, ``wall_time`` [s]); the contract of
        :mod:`rattle.solvers.base`.

    Raises
    ------
    ParameterError
        Bad input, time-varying stiffness, overdamped contact, or undamped resonance.
    SolverError
        A switch search did not converge, more than ``max_switches`` switches, or no progress: more
        than 50 segments in a row shorter than 8 ulp of ``t`` or than the start kick ``1e-12/ω_max``
        (a grazing state whose region flips on round-off, e.g. ``b = 0`` at rest under a drive that
        vanishes at ``t0``).

    Notes
    -----
    At a switch the state is placed exactly on the boundary ``q = ±b`` and the
    new region is chosen from the sign of the velocity (of the acceleration when
    the velocity is exactly zero), so a grazing touch cannot loop.

    Examples
    --------
    >>> from rattle.models.pair import thesis_drive, thesis_pair
    >>> sol = solve_exact(RattleProblem(thesis_pair(), thesis_drive(), (0.0, 0.1)))
    >>> sol.n_switches > 10, sol.stats["method"]
    (True, 'exact')
    """
    wall0 = time.perf_counter()
    if not isinstance(problem, RattleProblem):
        raise ParameterError("problem", problem, "a RattleProblem")
    pair, drive = problem.pair, problem.drive
    _check_exact_inputs(pair, drive)
    t0, t1 = problem.t_span
    q0, v0 = problem.y0
    te = check_t_eval(t_eval, t0, t1)
    if isinstance(max_switches, bool) or not isinstance(max_switches, int) or max_switches < 1:
        raise ParameterError("max_switches", max_switches, "an int >= 1")
    check_choice("search", search, SEARCHES)
    mod = build_exact_model(pair, drive)
    b = mod.b
    q0, v0 = (float(x) for x in perturb_state((q0, v0), pair.state_scale))
    r1 = pair.base_radius_driving
    a_drag = pair.drag_acceleration
    pieces = drive.pieces(t0, t1)
    n_pieces = len(pieces)
    if b == 0.0:  # the linear limit: the law k q + c q' acts at every q, so there is nothing to switch
        return _solve_linear_limit(pair, drive, mod, pieces, t0, t1, q0, v0, te, wall0)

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
    region = flank_region(q0, b)
    if region is None:  # on a flank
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
        kern = _kernel()
        compiled = kern.COMPILED and bool(ACCELERATE if accelerate is None else accelerate)
        arr, ev_raw = _loop_kernel(kern, compiled, mod, t0, t1, region, start, q0, v0, a_c, max_switches,
                                   entered_from)
        return exact_solution(pair, drive, mod, arr[:, 0], arr[:, 1].astype(int), arr[:, 2:], ev_raw, t1, te,
                              wall0)

    # segment store: start time, region, and the closed-form coefficients
    s_t: list[float] = []
    s_r: list[int] = []
    s_c: list[tuple[float, float, float, float]] = []  # free: (q0, v0, a0, a1); contact: (α, β, p0, p1)
    ev_raw: list[tuple[float, int, bool, float]] = []
    t, q, v = t0, q0, v0
    ip = 0
    stuck = grazings = 0
    tiny = 8.0 * _EPS
    kick0 = 1e-12 * mod.t_fast  # the start kick of the marches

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
        new = switch_region(side, side * v_e, b)
        if new == UNDECIDED:
            new = entered_from(side, v_e, t_sw)
        if region == 0:
            if new != 0:
                ev_raw.append((t_sw, side, True, v_e))
        elif new != side:
            ev_raw.append((t_sw, side, False, v_e))
            if new != 0:
                ev_raw.append((t_sw, new, True, v_e))
        grazings = grazings + 1 if new == region else 0
        if grazings > MAX_GRAZINGS:
            raise SolverError(
                "switch sequence makes no progress (grazing that cannot be resolved): "
                f"more than {MAX_GRAZINGS} boundary contacts in a row without a change of region",
                {"t": t_sw, "q": side * b, "v": v_e, "region": region, "n_events": len(ev_raw)},
            )
        # no progress: a segment below the ulp of t, or not much longer than the start kick (a grazing
        # state whose region flips on round-off, e.g. b = 0 at rest with u = 0, or a start on the boundary
        # at rest under zero forcing, where each segment is the kick rounded up)
        if tau <= tiny * (t_sw if t_sw > 0.0 else -t_sw) + 1e-300 or tau <= 4.0 * kick0:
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
        v_e, start = entry_state(new, side, v_e)
        region = new
        t, q, v = t_sw, side * b, v_e

    seg_t = np.asarray(s_t)
    seg_r = np.asarray(s_r, dtype=int)
    seg_c = np.asarray(s_c, dtype=float).reshape(-1, 4)
    return exact_solution(pair, drive, mod, seg_t, seg_r, seg_c, ev_raw, t_end, te, wall0)


def _solve_linear_limit(pair: RattlePair, drive: Any, mod: ExactModel, pieces: list[tuple[float, float, float, float]],
                        t0: float, t1: float, q0: float, v0: float, te: np.ndarray | None, wall0: float) -> Solution:
    """Zero backlash: one closed-form linear-oscillator segment per drive piece, region +1, no events.

    With ``b = 0`` the contact law ``k q + c q'`` holds on both sides of ``q = 0`` (the same convention as the
    full model), so the pair is the damped oscillator ``m_e q'' + c q' + k q = m_e u(t)`` for all ``t``.
    """
    r1, a_drag = pair.base_radius_driving, pair.drag_acceleration
    lam = complex(-mod.sigma, mod.wd)
    s_t, s_c = [], []
    t, q, v = t0, q0, v0
    for ta, tb, c0, c1 in pieces:
        a1 = r1 * c1
        a0 = r1 * c0 + a_drag + a1 * (t - ta)
        alpha, beta, p0, p1, harm = _contact_coeffs(mod, t, q, v, a0, a1)
        s_t.append(t)
        s_c.append((alpha, beta, p0, p1))
        q, v = _contact_state((alpha, beta, p0, p1), lam, harm, tb - t)
        t = tb
    seg_t = np.asarray(s_t)
    return exact_solution(pair, drive, mod, seg_t, np.full(seg_t.size, DRIVE, dtype=int),
                          np.asarray(s_c, dtype=float).reshape(-1, 4), [], t1, te, wall0)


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

    A thin wrapper of :func:`solve_exact` (and so of :func:`rattle.solvers.solve` with ``"exact"``).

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
    t_eval, max_switches, search, accelerate : optional
        As in :func:`solve_exact`.

    Returns
    -------
    Solution
        As :func:`solve_exact`.

    Raises
    ------
    ParameterError
        Bad input, time-varying stiffness, overdamped contact, or undamped resonance.
    SolverError
        A switch search did not converge, or more than ``max_switches`` switches.

    Examples
    --------
    >>> from rattle import RattlePair, HarmonicDrive
    >>> pair = RattlePair(1.05e-3, 20.65e-3, 43.72e-3, stiffness=2.39e8, half_backlash=1.25e-4,
    ...                   damping_ratio=0.05)
    >>> sol = solve_pair_exact(pair, HarmonicDrive([325.0], [38.8]), (0.0, 0.1))
    >>> sol.n_switches > 10
    True
    """
    return solve_exact(RattleProblem(pair, drive, t_span, y0), t_eval=t_eval, max_switches=max_switches,
                       search=search, accelerate=accelerate)


