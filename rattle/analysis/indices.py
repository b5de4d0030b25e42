r"""Rattle indices E1–E4 and impact statistics of a backlash (rattle) pair.

Definitions of the indices
--------------------------
Let :math:`T = 2\pi/\omega` [s] be the period of the engine (flywheel)
excitation and let the window :math:`W = [t_0, t_0 + nT)` cover an integer
number ``n`` of periods, normally in steady state.  The time average is

.. math:: \langle x^2\rangle_W = \frac{1}{nT}\int_{t_0}^{t_0+nT} x^2\,dt .

With :math:`g` the driven (loose) gear of an unladen pair, :math:`f` the
flywheel and :math:`i` running over the rattling gears (Zhao (2002), §4.5,
eqs 4.6–4.11, after Padmanabhan, Rook & Singh (1995)):

.. math::

    E_1 &= \langle\ddot\theta_g^2\rangle_W \,/\, \langle\ddot\theta_f^2\rangle_W
        &&\text{(mean-square ratio, eqs 4.6/4.8)}\\
    E_2 &= \ddot\theta_{g,pp} \,/\, \ddot\theta_{f,pp},\quad
        \ddot\theta_{pp} = \max_W\ddot\theta - \min_W\ddot\theta
        &&\text{(peak-to-peak ratio, eqs 4.7/4.9)}\\
    E_3 &= \textstyle\sum_i \langle (I_i\ddot\theta_i)^2\rangle_W
        &&\text{(mean-square "energy", eq 4.10)}\\
    E_4 &= \textstyle\sum_i (I_i\ddot\theta_{i,p})^2\,\delta t_i
        &&\text{(energy of the initial sharp pulse, eq 4.11)}

The overall index of one speed is the root-sum-square over its unladen pairs,
:math:`E_{1,speed} = \sqrt{\sum_j E_{1,j}^2}` (Zhao (2002), §4.5).

The thesis printed E1 and E2 legibly; the OCR lost eqs 4.10–4.11, so the
:math:`I_i` weighting of E3/E4 is a reconstruction (``book/parameters.md#readings-of-garbled-equations``,
tag [A]).  Passing ``inertias=None`` gives the unweighted
fallback :math:`\sum_i\langle\ddot\theta_i^2\rangle` and
:math:`\sum_i\ddot\theta_{i,p}^2\delta t_i`.

How accelerations are obtained (``method``)
--------------------------------------------
The thesis differentiated the rattle-model *velocities* (and the flywheel
velocity) by forward differences (Zhao (2002), §4.5).  Three evaluations are
offered; each returns weighted samples :math:`(t_k, a_k, w_k)` with
:math:`\sum_k w_k = 1`, so that :math:`\langle a^2\rangle \approx \sum_k w_k a_k^2`.

``"thesis"``
    Forward differences :math:`a_k = (v_{k+1}-v_k)/(t_{k+1}-t_k)` on the
    solver's own (generally non-uniform) grid, attributed to :math:`t_k`, and a
    *plain sample mean* over the samples with :math:`t_0 \le t_k < t_0+nT`
    (:math:`w_k = 1/N`).  This is our reading of the thesis procedure.  It is
    **grid dependent**: an adaptive solver crowds its steps around impacts,
    and a plain mean then over-weights exactly the impulsive samples, so the
    value changes with the tolerances and the solver.  In the check described
    under ``"uniform"`` the plain mean on the LSODA grid gave E1 ≈ 480–530
    where the time-weighted value was ≈ 19; refining a clustered grid does not
    remove the bias, which depends on the density ratio, not on the step.
``"native"``
    The same forward differences, but time-weighted: :math:`w_k` is the length
    of :math:`[t_k, t_{k+1}]\cap W` divided by :math:`nT`.  This is the exact
    mean square of the derivative of the piecewise-linear velocity interpolant,
    so it does not depend on how densely the solver sampled a smooth part.
    With ``kind="acceleration"`` it is the trapezoid rule on the native grid.
``"uniform"`` (default, recommended in book/parameters.md#readings-of-garbled-equations)
    The signal is linearly interpolated onto a uniform grid of
    ``samples_per_period`` intervals per period over the window; velocities
    are differentiated with second-order central differences
    (:func:`numpy.gradient`) and the mean uses the trapezoid rule (spectrally
    accurate for a periodic integrand over whole periods).  The step must
    resolve the contact duration :math:`\pi\sqrt{m_e/k}` (about 1.6e-4 s for
    :math:`m_e` = 0.55 kg, :math:`k` = 2e8 N/m); the default 65536 intervals
    per period give 2.5e-6 s at :math:`\omega` = 38.8 rad/s, about 60 samples
    per contact.  In one check (a reconstructed speed-1 pair, 1.05e-3 kg·m²,
    2.39e8 N/m, driving-gear acceleration 325 sin(38.8 t) rad/s² used as both
    excitation and reference, LSODA output) 16384 intervals smeared
    the impact pulses enough to lower E1 by 1.5 %; 65536 came within 0.2 % of
    ``"native"``.

``kind="acceleration"`` uses supplied accelerations (e.g. computed from the
equations of motion) instead of differentiating velocities.

Ambiguities kept as options
---------------------------
Tag [A] of book/parameters.md#readings-of-garbled-equations:

* ``form="rms"`` in :func:`e1` returns the ratio of RMS values (the square root
  of the mean-square ratio), one candidate explanation of the thesis's E1 < 1.
* :math:`\langle\cdot\rangle` is the mean of the square, not the variance: a
  non-zero mean acceleration (run-up) is included, as in the definition.
* E3/E4 weighting by :math:`I_i` (``inertias``) or not (``inertias=None``).

Driven-gear motion from a rattle-pair solution
----------------------------------------------
With :math:`q = r_{b,1}\theta_1 - r_{b,2}\theta_2` (1 driving, 2 driven, see
:mod:`rattle.conventions`),

.. math:: \dot\theta_2 = (r_{b,1}\dot\theta_1 - \dot q)/r_{b,2},\qquad
          \ddot\theta_2 = (r_{b,1}\ddot\theta_1 - \ddot q)/r_{b,2}.

References
----------
.. [1] C. Padmanabhan, T. E. Rook, R. Singh, "Modeling of automotive gear
   rattle phenomenon: state of the art", SAE Technical Paper 951316 (1995).
.. [2] W. Zhao, PhD thesis on gear rattle, University of Maryland (2002), §4.5,
   eqs 4.6–4.11.
"""


from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from numbers import Integral
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rattle._validate import MAX_SAMPLES, check_choice, check_count, check_positive, check_real
from rattle.errors import ParameterError

#: Default number of uniform intervals per excitation period (``method="uniform"``).
DEFAULT_SAMPLES_PER_PERIOD = 65536


Method = Literal["thesis", "native", "uniform"]


Kind = Literal["velocity", "acceleration"]


_METHODS = ("thesis", "native", "uniform")


_KINDS = ("velocity", "acceleration")


#: Relative tolerance (times the window length) for window bounds vs sample times.
_WINDOW_RTOL = 1e-9


def _describe(arr: np.ndarray) -> str:
    """Short description of an array for error messages (never the whole array)."""
    return f"array of shape {arr.shape}"


def _float_array(name: str, x: ArrayLike) -> NDArray[np.float64]:
    try:
        raw = np.asarray(x)
        if raw.dtype.kind not in "iuf":  # strings, objects, booleans are not numbers here
            raise TypeError
        arr = raw.astype(float)
    except (TypeError, ValueError):
        raise ParameterError(name, x, "an array of real numbers") from None
    return arr


def _time_array(name: str, t: ArrayLike) -> NDArray[np.float64]:
    """1-D, finite, strictly increasing times [s] with at least two samples."""
    arr = _float_array(name, t)
    if arr.ndim != 1 or arr.size < 2:
        raise ParameterError(name, _describe(arr), "a 1-D array of at least 2 times [s]")
    if not np.all(np.isfinite(arr)):
        k = int(np.argmax(~np.isfinite(arr)))
        raise ParameterError(f"{name}[{k}]", float(arr[k]), "a finite time [s]")
    bad = np.flatnonzero(np.diff(arr) <= 0.0)
    if bad.size:
        k = int(bad[0])
        raise ParameterError(
            f"{name}[{k + 1}]", float(arr[k + 1]), f"> {name}[{k}] = {arr[k]!r} (strictly increasing times [s])"
        )
    return arr


def signal_array(name: str, x: ArrayLike, n: int, unit: str) -> NDArray[np.float64]:
    """1-D finite signal of length ``n``."""
    arr = _float_array(name, x)
    if arr.shape != (n,):
        raise ParameterError(name, _describe(arr), f"a 1-D array of length {n} (one value per time) [{unit}]")
    if not np.all(np.isfinite(arr)):
        k = int(np.argmax(~np.isfinite(arr)))
        raise ParameterError(f"{name}[{k}]", float(arr[k]), f"a finite value [{unit}]")
    return arr


def _check_int(name: str, value: object, lo: int) -> int:
    if isinstance(value, bool) or not isinstance(value, Integral) or int(value) < lo:
        raise ParameterError(name, value, f"an integer >= {lo}")
    return int(value)


def _unit(kind: str) -> str:
    return "rad/s" if kind == "velocity" else "rad/s²"


@dataclass(frozen=True)
class _Window:
    t_start: float
    t_end: float
    period: float
    n_periods: int

    @property
    def length(self) -> float:
        return self.t_end - self.t_start

    @property
    def tol(self) -> float:
        return _WINDOW_RTOL * self.length


def _resolve_window(
    period: float, t_start: float | None, n_periods: int, grids: Sequence[NDArray[np.float64]]
) -> _Window:
    """Window of ``n_periods`` whole periods inside every grid (default: the last ones)."""
    T = check_positive("period", period, "s")
    n = _check_int("n_periods", n_periods, 1)
    lo = max(float(g[0]) for g in grids)
    hi = min(float(g[-1]) for g in grids)
    span = n * T
    tol = _WINDOW_RTOL * max(span, abs(lo), abs(hi))
    available = (hi - lo) / T
    if t_start is None:
        if span > hi - lo + tol:
            raise ParameterError(
                "n_periods",
                n,
                f"<= {math.floor(available + 1e-9)}: the data cover {hi - lo:g} s = {available:.4g} "
                f"period(s) of {T:g} s, and the window must hold whole periods",
            )
        start = max(hi - span, lo)
    else:
        start = check_real("t_start", t_start, "s")
        if start < lo - tol or start + span > hi + tol:
            raise ParameterError(
                "t_start",
                t_start,
                f"in [{lo:g}, {hi - span:g}] s, so that {n} period(s) of {T:g} s fit inside the data "
                f"[{lo:g}, {hi:g}] s",
            )
    return _Window(t_start=start, t_end=start + span, period=T, n_periods=n)


@dataclass(frozen=True)
class _Samples:
    t: NDArray[np.float64]  # sample times [s]
    a: NDArray[np.float64]  # accelerations at t [rad/s²] (or whatever unit the caller's signal has)
    w: NDArray[np.float64]  # averaging weights, sum 1


def forward_difference(t: ArrayLike, x: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    r"""Forward-difference derivative on an arbitrary increasing grid.

    .. math:: \dot x_k \approx (x_{k+1} - x_k)/(t_{k+1} - t_k),\qquad k = 0,\dots,n-2,

    attributed to the left point :math:`t_k` (the thesis's procedure, Zhao (2002), §4.5).

    Parameters
    ----------
    t : array_like, shape (n,)
        Strictly increasing times [s], n >= 2.
    x : array_like, shape (n,)
        Signal at ``t`` [unit].

    Returns
    -------
    t_left : ndarray, shape (n - 1,)
        ``t[:-1]`` [s].
    dxdt : ndarray, shape (n - 1,)
        Forward differences [unit/s].

    Examples
    --------
    >>> forward_difference([0.0, 1.0, 3.0], [0.0, 2.0, 4.0])[1]
    array([2., 1.])
    """
    tt = _time_array("t", t)
    xx = signal_array("x", x, tt.size, "unit")
    return tt[:-1].copy(), np.diff(xx) / np.diff(tt)


def _samples(
    t: NDArray[np.float64], x: NDArray[np.float64], kind: str, method: str, win: _Window, spp: int
) -> _Samples:
    """Accelerations in the window and their averaging weights (see the module docstring)."""
    tol = win.tol
    inside = int(np.count_nonzero((t >= win.t_start - tol) & (t <= win.t_end + tol)))
    if inside < 2:
        raise ParameterError("period", win.period, f"a period whose {win.n_periods} period(s) hold at least two "
                                                   f"samples of the signal (the window [{win.t_start:g}, "
                                                   f"{win.t_end:g}] s holds {inside}; a period in ms instead of s?)")
    if method == "uniform":
        n_int = win.n_periods * spp
        check_count("samples_per_period", spp, n_int, MAX_SAMPLES, "samples in the window")
        tu = win.t_start + win.length * np.arange(n_int + 1) / n_int
        xu = np.interp(tu, t, x)
        a = np.gradient(xu, tu, edge_order=2) if kind == "velocity" else xu
        w = np.full(n_int + 1, 1.0 / n_int)
        w[0] = w[-1] = 0.5 / n_int
        return _Samples(tu, a, w)
    if kind == "velocity":
        t_left, a_all = t[:-1], np.diff(x) / np.diff(t)
        if method == "thesis":
            m = (t_left >= win.t_start - tol) & (t_left < win.t_end - tol)
            n = int(np.count_nonzero(m))
            if n == 0:
                raise ParameterError("t", _describe(t), "at least one sample inside the averaging window")
            return _Samples(t_left[m], a_all[m], np.full(n, 1.0 / n))
        overlap = np.minimum(t[1:], win.t_end) - np.maximum(t_left, win.t_start)
        m = overlap > 0.0
        return _Samples(t_left[m], a_all[m], overlap[m] / win.length)
    # kind == "acceleration"
    if method == "thesis":
        m = (t >= win.t_start - tol) & (t < win.t_end - tol)
        n = int(np.count_nonzero(m))
        if n == 0:
            raise ParameterError("t", _describe(t), "at least one sample inside the averaging window")
        return _Samples(t[m], x[m], np.full(n, 1.0 / n))
    inner = (t > win.t_start + tol) & (t < win.t_end - tol)
    tt = np.concatenate(([win.t_start], t[inner], [win.t_end]))
    aa = np.concatenate(([np.interp(win.t_start, t, x)], x[inner], [np.interp(win.t_end, t, x)]))
    dt = np.diff(tt)
    w = np.zeros_like(tt)
    w[:-1] += 0.5 * dt
    w[1:] += 0.5 * dt
    return _Samples(tt, aa, w / win.length)


def _prepare(
    name: str,
    t: ArrayLike,
    x: ArrayLike,
    kind: str,
    method: str,
    spp: int,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    check_choice("kind", kind, _KINDS)
    check_choice("method", method, _METHODS)
    _check_int("samples_per_period", spp, 8)
    tt = _time_array(f"t_{name}" if name else "t", t)
    xx = signal_array(f"x_{name}" if name else "x", x, tt.size, _unit(kind))
    return tt, xx


def window_acceleration(
    t: ArrayLike,
    x: ArrayLike,
    *,
    period: float,
    t_start: float | None = None,
    n_periods: int = 1,
    kind: Kind = "velocity",
    method: Method = "uniform",
    samples_per_period: int = DEFAULT_SAMPLES_PER_PERIOD,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The acceleration samples an index uses in its window (for plots and checks).

    Parameters
    ----------
    t : array_like, shape (n,)
        Strictly increasing times [s].
    x : array_like, shape (n,)
        Angular velocity [rad/s] (``kind="velocity"``) or acceleration [rad/s²].
    period : float
        Excitation period T = 2π/ω [s].
    t_start : float, optional
        Start of the window [s]; default: the last ``n_periods`` periods of the data.
    n_periods : int
        Number of whole periods in the window (>= 1).
    kind : {"velocity", "acceleration"}
        What ``x`` is.
    method : {"uniform", "thesis", "native"}
        How accelerations are obtained (module docstring).
    samples_per_period : int
        Uniform intervals per period for ``method="uniform"`` (>= 8).

    Returns
    -------
    t_a : ndarray [s]
        Sample times (left points of the forward differences for ``"thesis"``/``"native"``).
    a : ndarray [rad/s²]
        Accelerations at ``t_a``.

    Examples
    --------
    >>> t = np.linspace(0.0, 1.0, 11)
    >>> ta, a = window_acceleration(t, 3.0 * t, period=1.0, method="thesis")
    >>> float(a.mean()), ta.size
    (3.0, 10)
    """
    tt, xx = _prepare("", t, x, kind, method, samples_per_period)
    win = _resolve_window(period, t_start, n_periods, [tt])
    s = _samples(tt, xx, kind, method, win, samples_per_period)
    return s.t, s.a


def mean_square(
    t: ArrayLike,
    x: ArrayLike,
    *,
    period: float,
    t_start: float | None = None,
    n_periods: int = 1,
    kind: Kind = "velocity",
    method: Method = "uniform",
    samples_per_period: int = DEFAULT_SAMPLES_PER_PERIOD,
) -> float:
    r"""Mean square :math:`\langle\ddot\theta^2\rangle_W` of an angular acceleration [rad²/s⁴].

    Parameters are those of :func:`window_acceleration`.

    Returns
    -------
    float
        :math:`\sum_k w_k a_k^2` with the weights of ``method`` [rad²/s⁴].

    Examples
    --------
    >>> t = np.linspace(0.0, 2.0 * np.pi, 2001)
    >>> round(mean_square(t, np.sin(t), period=2.0 * np.pi), 4)   # <cos²> = 1/2
    0.5
    """
    tt, xx = _prepare("", t, x, kind, method, samples_per_period)
    win = _resolve_window(period, t_start, n_periods, [tt])
    s = _samples(tt, xx, kind, method, win, samples_per_period)
    m, ms = _scaled_mean_square(s)
    return m * m * ms


def peak_to_peak(
    t: ArrayLike,
    x: ArrayLike,
    *,
    period: float,
    t_start: float | None = None,
    n_periods: int = 1,
    kind: Kind = "velocity",
    method: Method = "uniform",
    samples_per_period: int = DEFAULT_SAMPLES_PER_PERIOD,
) -> float:
    r"""Peak-to-peak acceleration :math:`\max_W\ddot\theta - \min_W\ddot\theta` [rad/s²].

    Parameters are those of :func:`window_acceleration`; ``"thesis"`` and
    ``"native"`` both use the forward-difference samples in the window.

    Examples
    --------
    >>> t = np.linspace(0.0, 1.0, 4001)
    >>> round(peak_to_peak(t, 1.0 + 2.0 * np.sin(2 * np.pi * t), period=1.0, kind="acceleration"), 6)
    4.0
    """
    tt, xx = _prepare("", t, x, kind, method, samples_per_period)
    win = _resolve_window(period, t_start, n_periods, [tt])
    s = _samples(tt, xx, kind, method, win, samples_per_period)
    return float(np.max(s.a) - np.min(s.a))


def excitation_period(omega: float) -> float:
    """Excitation period T = 2π/ω [s] for an angular frequency ``omega`` [rad/s].

    Examples
    --------
    >>> round(excitation_period(38.8), 6)
    0.161938
    """
    return 2.0 * math.pi / check_positive("omega", omega, "rad/s")


def _scaled_mean_square(s: _Samples) -> tuple[float, float]:
    """``(m, <(a/m)²>)`` with ``m = max |a|`` (1 when a = 0): the mean square without overflow."""
    m = float(np.max(np.abs(s.a))) if s.a.size else 0.0
    m = m if m > 0.0 else 1.0
    return m, float(np.dot(s.w, (s.a / m) ** 2))


def e1(
    t_g: ArrayLike,
    x_g: ArrayLike,
    t_f: ArrayLike,
    x_f: ArrayLike,
    *,
    period: float,
    t_start: float | None = None,
    n_periods: int = 1,
    kind: Kind = "velocity",
    method: Method = "uniform",
    samples_per_period: int = DEFAULT_SAMPLES_PER_PERIOD,
    form: Literal["ms", "rms"] = "ms",
) -> float:
    r"""Rattle index E1, the mean-square acceleration ratio driven gear / flywheel [-].

    .. math:: E_1 = \langle\ddot\theta_g^2\rangle_W / \langle\ddot\theta_f^2\rangle_W
       \quad\text{(Zhao (2002), §4.5, eqs 4.6 and 4.8)}

    The two signals may live on different grids (rattle model and baseline
    model); the window is common to both.

    Parameters
    ----------
    t_g, x_g : array_like, shape (n_g,)
        Times [s] and angular velocity [rad/s] (or acceleration [rad/s²], see
        ``kind``) of the driven (loose) gear.
    t_f, x_f : array_like, shape (n_f,)
        Same for the flywheel (the reference).
    period : float
        Excitation period T = 2π/ω [s].
    t_start : float, optional
        Window start [s]; default: the last ``n_periods`` whole periods that
        both signals cover.
    n_periods : int
        Whole periods in the window (>= 1).
    kind : {"velocity", "acceleration"}
        Whether ``x_g``/``x_f`` are velocities (differentiated here) or accelerations.
    method : {"uniform", "thesis", "native"}
        Acceleration and averaging scheme (module docstring); ``"thesis"`` is the
        forward-difference, plain-sample-mean procedure of the thesis.
    samples_per_period : int
        Uniform intervals per period for ``method="uniform"``.
    form : {"ms", "rms"}
        ``"ms"``: ratio of mean squares (the definition); ``"rms"``: ratio of
        RMS values, i.e. the square root [A].

    Returns
    -------
    float
        E1 [-].

    Raises
    ------
    ParameterError
        Bad arrays or window, or a flywheel acceleration that is identically zero.

    Examples
    --------
    >>> t = np.linspace(0.0, 1.0, 2001)
    >>> w = 2.0 * np.pi
    >>> round(e1(t, 2.0 * np.sin(3 * w * t), t, np.sin(w * t), period=1.0), 2)   # (2·3)² = 36
    36.0
    """
    check_choice("form", form, ("ms", "rms"))
    tg, xg = _prepare("g", t_g, x_g, kind, method, samples_per_period)
    tf, xf = _prepare("f", t_f, x_f, kind, method, samples_per_period)
    win = _resolve_window(period, t_start, n_periods, [tg, tf])
    sg = _samples(tg, xg, kind, method, win, samples_per_period)
    sf = _samples(tf, xf, kind, method, win, samples_per_period)
    scale_g, ms_g = _scaled_mean_square(sg)
    scale_f, ms_f = _scaled_mean_square(sf)
    if not ms_f > 0.0:
        raise ParameterError("x_f", "zero flywheel acceleration in the window", "a reference with <a_f²> > 0")
    # E1 = (s_g/s_f)² <(a_g/s_g)²>/<(a_f/s_f)²>: finite for any finite signals (no overflow of a²)
    rms_ratio = (scale_g / scale_f) * math.sqrt(ms_g / ms_f)
    return rms_ratio if form == "rms" else rms_ratio**2


def e2(
    t_g: ArrayLike,
    x_g: ArrayLike,
    t_f: ArrayLike,
    x_f: ArrayLike,
    *,
    period: float,
    t_start: float | None = None,
    n_periods: int = 1,
    kind: Kind = "velocity",
    method: Method = "uniform",
    samples_per_period: int = DEFAULT_SAMPLES_PER_PERIOD,
) -> float:
    r"""Rattle index E2, the peak-to-peak acceleration ratio driven gear / flywheel [-].

    .. math:: E_2 = \frac{\max_W\ddot\theta_g - \min_W\ddot\theta_g}
                         {\max_W\ddot\theta_f - \min_W\ddot\theta_f}
       \quad\text{(Zhao (2002), §4.5, eqs 4.7 and 4.9)}

    Parameters are those of :func:`e1` (without ``form``).

    Examples
    --------
    >>> t = np.linspace(0.0, 1.0, 2001)
    >>> w = 2.0 * np.pi
    >>> round(e2(t, 5.0 * np.cos(w * t), t, np.cos(w * t), period=1.0, kind="acceleration"), 6)
    5.0
    """
    tg, xg = _prepare("g", t_g, x_g, kind, method, samples_per_period)
    tf, xf = _prepare("f", t_f, x_f, kind, method, samples_per_period)
    win = _resolve_window(period, t_start, n_periods, [tg, tf])
    sg = _samples(tg, xg, kind, method, win, samples_per_period)
    sf = _samples(tf, xf, kind, method, win, samples_per_period)
    pp_f = float(np.max(sf.a) - np.min(sf.a))
    if not pp_f > 0.0:
        raise ParameterError("x_f", "constant flywheel acceleration in the window", "a reference with a_f,pp > 0")
    return float(np.max(sg.a) - np.min(sg.a)) / pp_f


def _gear_signals(
    signals: Sequence[tuple[ArrayLike, ArrayLike]], inertias: Sequence[float] | None
) -> tuple[list[tuple[ArrayLike, ArrayLike]], list[float]]:
    if isinstance(signals, (str, bytes)) or not isinstance(signals, Sequence) or len(signals) == 0:
        raise ParameterError("signals", signals, "a non-empty sequence of (t [s], x) pairs, one per rattling gear")
    pairs = []
    for i, s in enumerate(signals):
        if not (isinstance(s, Sequence) and len(s) == 2):
            raise ParameterError(f"signals[{i}]", type(s).__name__, "a pair (t [s], x)")
        pairs.append((s[0], s[1]))
    if inertias is None:
        weights = [1.0] * len(pairs)
    else:
        if isinstance(inertias, (str, bytes)) or not isinstance(inertias, Sequence) or len(inertias) != len(pairs):
            raise ParameterError("inertias", inertias, f"None or a sequence of {len(pairs)} inertias [kg·m²]")
        weights = [check_positive(f"inertias[{i}]", v, "kg·m²") for i, v in enumerate(inertias)]
    return pairs, weights


def e3(
    signals: Sequence[tuple[ArrayLike, ArrayLike]],
    *,
    inertias: Sequence[float] | None = None,
    period: float,
    t_start: float | None = None,
    n_periods: int = 1,
    kind: Kind = "velocity",
    method: Method = "uniform",
    samples_per_period: int = DEFAULT_SAMPLES_PER_PERIOD,
) -> float:
    r"""Rattle index E3, the mean-square "energy" of the rattling gears.

    .. math:: E_3 = \sum_i \langle (I_i\ddot\theta_i)^2\rangle_W
       \quad\text{(Zhao (2002), §4.5, eq 4.10, reconstructed [A])}

    Parameters
    ----------
    signals : sequence of (t, x)
        One pair per rattling gear: times [s] and angular velocity [rad/s]
        (or acceleration [rad/s²], see ``kind``).
    inertias : sequence of float, optional
        :math:`I_i` [kg·m²], one per gear; ``None`` gives the unweighted fallback
        :math:`\sum_i\langle\ddot\theta_i^2\rangle`.
    period, t_start, n_periods, kind, method, samples_per_period
        As in :func:`e1`; the window is common to all gears.

    Returns
    -------
    float
        E3 [(N·m)²] with inertias, [rad²/s⁴] without.

    Examples
    --------
    >>> t = np.linspace(0.0, 1.0, 2001)
    >>> a = np.cos(2 * np.pi * t)
    >>> round(e3([(t, a)], inertias=[2.0], period=1.0, kind="acceleration"), 4)   # 2² · 1/2
    2.0
    """
    pairs, weights = _gear_signals(signals, inertias)
    prepared = [_prepare(f"{i}", t, x, kind, method, samples_per_period) for i, (t, x) in enumerate(pairs)]
    win = _resolve_window(period, t_start, n_periods, [p[0] for p in prepared])
    total = 0.0
    for (tt, xx), inertia in zip(prepared, weights, strict=True):
        s = _samples(tt, xx, kind, method, win, samples_per_period)
        total += inertia**2 * float(np.dot(s.w, s.a**2))
    return total


@dataclass(frozen=True)
class Pulse:
    """One detected sharp acceleration pulse.

    Attributes
    ----------
    t_peak : float
        Time of the peak [s].
    peak : float
        Signed acceleration at the peak [rad/s²].
    t_begin, t_end : float
        Where ``|a|`` crosses ``level`` × ``|peak|`` on each side (linear interpolation
        between samples; clipped at the window edges) [s].
    """

    t_peak: float
    peak: float
    t_begin: float
    t_end: float

    @property
    def duration(self) -> float:
        """Pulse duration δt = t_end − t_begin [s]."""
        return self.t_end - self.t_begin


def detect_pulse(
    t: ArrayLike,
    a: ArrayLike,
    *,
    level: float = 0.5,
    which: Literal["max", "first"] = "max",
    threshold: float = 0.5,
) -> Pulse:
    r"""Find the sharp pulse used by E4 in a sampled acceleration.

    Detector (our definition; the thesis names only "peak pulse" and "pulse
    duration", Zhao (2002), §4.5, eq 4.11):

    1. Peak: ``which="max"`` takes the sample of largest :math:`|a|`;
       ``which="first"`` takes the first local maximum of :math:`|a|` whose
       value is at least ``threshold`` × :math:`\max|a|` (the *initial* sharp
       pulse of an impact train).
    2. Duration: from the peak, walk left and right while
       :math:`|a| \ge` ``level`` × :math:`|a_p|`; the crossings are located by
       linear interpolation, so δt is the full width at ``level`` of the peak
       (``level=0.5``: full width at half maximum).  A pulse cut by the ends of
       the samples is truncated there.

    Parameters
    ----------
    t : array_like, shape (n,)
        Strictly increasing times [s].
    a : array_like, shape (n,)
        Acceleration [rad/s²].
    level : float
        Fraction of the peak that bounds the pulse, in (0, 1).
    which : {"max", "first"}
        Peak selection rule.
    threshold : float
        For ``which="first"``: fraction of max|a| a peak must reach, in (0, 1].

    Returns
    -------
    Pulse

    Examples
    --------
    >>> p = detect_pulse([0.0, 1.0, 2.0, 3.0, 4.0], [0.0, 0.0, 4.0, 0.0, 0.0])
    >>> p.t_peak, p.peak, p.duration
    (2.0, 4.0, 1.0)
    """
    tt = _time_array("t", t)
    aa = signal_array("a", a, tt.size, "rad/s²")
    lv = check_real("level", level)
    if not 0.0 < lv < 1.0:
        raise ParameterError("level", level, "in (0, 1)")
    check_choice("which", which, ("max", "first"))
    th = check_real("threshold", threshold)
    if not 0.0 < th <= 1.0:
        raise ParameterError("threshold", threshold, "in (0, 1]")
    mag = np.abs(aa)
    amax = float(mag.max())
    if amax == 0.0:
        raise ParameterError("a", "identically zero acceleration", "a signal with a non-zero peak")
    if which == "max":
        p = int(np.argmax(mag))
    else:
        p = int(np.argmax(mag >= th * amax))
        while p + 1 < mag.size and mag[p + 1] >= mag[p]:
            p += 1
    cut = lv * mag[p]
    i = p
    while i > 0 and mag[i - 1] >= cut:
        i -= 1
    if i == 0:
        t_begin = float(tt[0])
    else:  # crossing between i-1 (below) and i (at or above)
        frac = (cut - mag[i - 1]) / (mag[i] - mag[i - 1])
        t_begin = float(tt[i - 1] + frac * (tt[i] - tt[i - 1]))
    j = p
    while j < mag.size - 1 and mag[j + 1] >= cut:
        j += 1
    if j == mag.size - 1:
        t_end = float(tt[-1])
    else:
        frac = (mag[j] - cut) / (mag[j] - mag[j + 1])
        t_end = float(tt[j] + frac * (tt[j + 1] - tt[j]))
    return Pulse(t_peak=float(tt[p]), peak=float(aa[p]), t_begin=t_begin, t_end=t_end)


def e4(
    signals: Sequence[tuple[ArrayLike, ArrayLike]],
    *,
    inertias: Sequence[float] | None = None,
    period: float,
    t_start: float | None = None,
    n_periods: int = 1,
    kind: Kind = "velocity",
    method: Method = "uniform",
    samples_per_period: int = DEFAULT_SAMPLES_PER_PERIOD,
    level: float = 0.5,
    which: Literal["max", "first"] = "max",
    threshold: float = 0.5,
) -> float:
    r"""Rattle index E4, the energy of the initial sharp pulse.

    .. math:: E_4 = \sum_i (I_i\ddot\theta_{i,p})^2\,\delta t_i
       \quad\text{(Zhao (2002), §4.5, eq 4.11, reconstructed [A])}

    The pulse of each gear is found by :func:`detect_pulse` (``level``,
    ``which``, ``threshold``) among the window's acceleration samples.

    Parameters
    ----------
    signals, inertias, period, t_start, n_periods, kind, method, samples_per_period
        As in :func:`e3`.
    level, which, threshold
        Pulse detector settings, see :func:`detect_pulse`.

    Returns
    -------
    float
        E4 [(N·m)²·s] with inertias, [rad²/s³] without.

    Examples
    --------
    >>> t = np.linspace(0.0, 1.0, 1001)
    >>> a = np.maximum(0.0, 1.0 - np.abs(t - 0.5) / 0.1)   # triangle, FWHM 0.1 s
    >>> round(e4([(t, a)], inertias=[3.0], period=1.0, kind="acceleration", method="native"), 9)
    0.9
    """
    pairs, weights = _gear_signals(signals, inertias)
    prepared = [_prepare(f"{i}", t, x, kind, method, samples_per_period) for i, (t, x) in enumerate(pairs)]
    win = _resolve_window(period, t_start, n_periods, [p[0] for p in prepared])
    total = 0.0
    for (tt, xx), inertia in zip(prepared, weights, strict=True):
        s = _samples(tt, xx, kind, method, win, samples_per_period)
        if s.t.size < 2:
            raise ParameterError("t", _describe(tt), "at least 2 samples inside the window")
        pulse = detect_pulse(s.t, s.a, level=level, which=which, threshold=threshold)
        total += (inertia * pulse.peak) ** 2 * pulse.duration
    return total


def combine_rss(values: Sequence[float] | ArrayLike) -> float:
    r"""Root-sum-square of per-pair indices, :math:`E_{speed} = \sqrt{\sum_j E_j^2}` [-].

    The overall index of one speed (Zhao (2002), §4.5).

    Parameters
    ----------
    values : sequence of float
        Non-negative, finite indices of the unladen pairs (at least one).

    Examples
    --------
    >>> combine_rss([0.3, 0.4])
    0.5
    """
    arr = _float_array("values", values)
    if arr.ndim != 1 or arr.size == 0:
        raise ParameterError("values", values, "a non-empty 1-D sequence of indices")
    for j, v in enumerate(arr):
        if not (math.isfinite(v) and v >= 0.0):
            raise ParameterError(f"values[{j}]", float(v), "a finite index >= 0")
    m = float(np.max(arr))
    return 0.0 if m == 0.0 else m * math.sqrt(float(np.sum((arr / m) ** 2)))  # no overflow of v²

