"""Argument checks shared by the public entry points: each raises a ParameterError that names the
parameter, its value and the allowed range (with the unit)."""

from __future__ import annotations

import math
from numbers import Integral, Real
from typing import Any

import numpy as np

from rattle.errors import ParameterError


def check_real(name: str, value: Any, unit: str = "") -> float:
    """Return ``value`` as a finite float or raise :class:`ParameterError`."""
    if isinstance(value, bool) or not isinstance(value, Real):
        raise ParameterError(name, value, f"a finite real number{(' [' + unit + ']') if unit else ''}")
    x = float(value)
    if not math.isfinite(x):
        raise ParameterError(name, value, f"a finite real number{(' [' + unit + ']') if unit else ''}")
    return x


def check_positive(name: str, value: Any, unit: str = "") -> float:
    """Return ``value`` as a float if it is finite and > 0, else raise."""
    x = check_real(name, value, unit)
    if not x > 0.0:
        raise ParameterError(name, value, f"> 0{(' ' + unit) if unit else ''}")
    return x


def check_nonnegative(name: str, value: Any, unit: str = "") -> float:
    """Return ``value`` as a float if it is finite and >= 0, else raise."""
    x = check_real(name, value, unit)
    if not x >= 0.0:
        raise ParameterError(name, value, f">= 0{(' ' + unit) if unit else ''}")
    return x


def check_range(
    name: str,
    value: Any,
    lo: float,
    hi: float,
    unit: str = "",
    *,
    lo_open: bool = False,
    hi_open: bool = False,
) -> float:
    """Return ``value`` as a float if ``lo <= value <= hi`` (bounds optionally open)."""
    x = check_real(name, value, unit)
    ok_lo = x > lo if lo_open else x >= lo
    ok_hi = x < hi if hi_open else x <= hi
    if not (ok_lo and ok_hi):
        left = "(" if lo_open else "["
        right = ")" if hi_open else "]"
        raise ParameterError(name, value, f"in {left}{lo:g}, {hi:g}{right}{(' ' + unit) if unit else ''}")
    return x


def check_int(name: str, value: Any, lo: int | None = None, hi: int | None = None, unit: str = "") -> int:
    """Return ``value`` as an int if it is an integer (Python or numpy, not bool) in ``[lo, hi]``."""
    lo_t, hi_t = ("-inf" if lo is None else lo), ("inf" if hi is None else hi)
    rng = "" if lo is None and hi is None else f" in {lo_t}..{hi_t}"
    allowed = f"an integer{rng}{(' [' + unit + ']') if unit else ''}"
    if isinstance(value, bool) or not isinstance(value, Integral):
        raise ParameterError(name, value, allowed)
    n = int(value)
    if (lo is not None and n < lo) or (hi is not None and n > hi):
        raise ParameterError(name, value, allowed)
    return n


#: Largest number of samples, elements or output times one call may allocate (a float64 array of this
#: length is 400 MB); larger requests are refused up front, before any allocation.
MAX_SAMPLES = 50_000_000
#: Largest number of excitation periods one call may loop over.
MAX_PERIODS = 100_000


def check_count(name: str, value: Any, count: float, limit: int, what: str, hint: str = "") -> None:
    """Refuse a request for ``count`` items (samples, elements, periods) above ``limit``, before allocating.

    Parameters
    ----------
    name : str
        The parameter that set the count (named in the message).
    value : Any
        Its value.
    count : float
        The number of items it implies.
    limit : int
        The largest number allowed.
    what : str
        What is counted (e.g. ``"samples"``).
    hint : str
        A likely cause (e.g. ``"a period in ms instead of s?"``).
    """
    if not (count <= limit):  # also catches NaN
        extra = f"; {hint}" if hint else ""
        raise ParameterError(name, value, f"a value giving at most {limit:.3g} {what} (this gives {count:.3g}){extra}")


def check_choice(name: str, value: Any, choices: tuple[Any, ...]) -> Any:
    """Return ``value`` if it is one of ``choices``, else raise."""
    if value not in choices:
        raise ParameterError(name, value, "one of " + ", ".join(repr(c) for c in choices))
    return value


def float_array(name: str, value: Any, unit: str) -> np.ndarray:
    try:
        arr = np.atleast_1d(np.asarray(value, dtype=float))
    except (TypeError, ValueError):
        raise ParameterError(name, value, f"a sequence of finite real numbers [{unit}]") from None
    if arr.ndim != 1 or not np.all(np.isfinite(arr)):
        raise ParameterError(name, value, f"a 1-D sequence of finite real numbers [{unit}]")
    return arr


# --------------------------------------------------------------------------- solve
def check_t_span(t_span: Any) -> tuple[float, float]:
    """``(t0, t1)`` from a pair of finite times [s] with ``t1 > t0`` (tuple, list or numpy array)."""
    if isinstance(t_span, str):
        raise ParameterError("t_span", t_span, "a pair (t0, t1) of finite times [s] with t1 > t0")
    try:
        t0, t1 = (x.item() if isinstance(x, np.generic) else x for x in t_span)
    except (TypeError, ValueError):
        raise ParameterError("t_span", t_span, "a pair (t0, t1) of finite times [s] with t1 > t0") from None
    t0 = check_real("t_span[0]", t0, "s")
    t1 = check_real("t_span[1]", t1, "s")
    if not t1 > t0:
        raise ParameterError("t_span", t_span, "t1 > t0 [s] (forward integration only)")
    return t0, t1


def check_y0(y0: Any) -> tuple[float, float]:
    try:
        q0, v0 = y0
    except (TypeError, ValueError):
        raise ParameterError("y0", y0, "a pair (q0 [m], q0' [m/s])") from None
    return check_real("y0[0]", q0, "m"), check_real("y0[1]", v0, "m/s")


def check_t_eval(t_eval: Any, t0: float, t1: float) -> np.ndarray | None:
    """Output times: finite, sorted, inside ``[t0, t1]`` (a last-digit overshoot of the input's precision,
    e.g. a float32 ``linspace``, is clipped), at most :data:`MAX_SAMPLES` of them."""
    if t_eval is None:
        return None
    n = np.size(t_eval) if isinstance(t_eval, np.ndarray) else None
    if n is not None:
        check_count("t_eval", f"array of {n} times", n, MAX_SAMPLES, "output times")
    te = float_array("t_eval", t_eval, "s")
    check_count("t_eval", f"{te.size} times", te.size, MAX_SAMPLES, "output times")
    if te.size == 0:
        raise ParameterError("t_eval", t_eval, "a non-empty sequence of times [s]")
    if np.any(np.diff(te) < 0.0):
        raise ParameterError("t_eval", t_eval, "sorted increasing [s]")
    dtype = np.asarray(t_eval).dtype
    eps = float(np.finfo(dtype).eps) if np.issubdtype(dtype, np.floating) else float(np.finfo(float).eps)
    slack = 4.0 * eps * max(abs(t0), abs(t1), t1 - t0)
    if te[0] < t0 - slack or te[-1] > t1 + slack:
        raise ParameterError("t_eval", t_eval, f"inside t_span [{t0:g}, {t1:g}] s")
    return np.clip(te, t0, t1)
