"""Argument checks shared by the public entry points: each raises a ParameterError that names the
parameter, its value and the allowed range (with the unit)."""

from __future__ import annotations

import math
from numbers import Real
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
    try:
        t0, t1 = t_span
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
    if t_eval is None:
        return None
    te = float_array("t_eval", t_eval, "s")
    if te.size == 0:
        raise ParameterError("t_eval", t_eval, "a non-empty sequence of times [s]")
    if np.any(np.diff(te) < 0.0):
        raise ParameterError("t_eval", t_eval, "sorted increasing [s]")
    if te[0] < t0 or te[-1] > t1:
        raise ParameterError("t_eval", t_eval, f"inside t_span [{t0:g}, {t1:g}] s")
    return te

