"""Small argument checks that raise :class:`rattle.ParameterError` (private helpers of the subpackage)."""

from __future__ import annotations

import math
from numbers import Integral, Real
from typing import Any

import numpy as np

from rattle.errors import ParameterError

__all__ = ["as_int", "as_real", "as_state", "choice", "interval"]


def as_real(name: str, value: Any, *, lo: float = -math.inf, hi: float = math.inf, lo_open: bool = False,
            unit: str = "") -> float:
    """``value`` as a finite float with ``lo <= value <= hi`` (``lo < value`` if ``lo_open``), else raise."""
    u = f" [{unit}]" if unit else ""
    if isinstance(value, bool) or not isinstance(value, Real) or not math.isfinite(float(value)):
        raise ParameterError(name, value, f"a finite real number{u}")
    x = float(value)
    ok = (x > lo if lo_open else x >= lo) and x <= hi
    if not ok:
        left = "(" if lo_open else "["
        raise ParameterError(name, value, f"in {left}{lo:g}, {hi:g}]{u}")
    return x


def as_int(name: str, value: Any, *, lo: int = 1, hi: int | None = None) -> int:
    """``value`` as an int in ``[lo, hi]``, else raise."""
    if isinstance(value, bool) or not isinstance(value, Integral) or value < lo or (hi is not None and value > hi):
        raise ParameterError(name, value, f"an integer >= {lo}" + (f" and <= {hi}" if hi is not None else ""))
    return int(value)


def as_state(name: str, value: Any) -> np.ndarray:
    """``value`` as a finite state vector ``(x, x')`` of shape (2,), else raise."""
    try:
        z = np.array(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ParameterError(name, value, "a finite state (x, x') of two real numbers") from None
    if z.shape != (2,) or not np.all(np.isfinite(z)):
        raise ParameterError(name, value, "a finite state (x, x') of two real numbers")
    return z


def choice(name: str, value: Any, allowed: tuple[Any, ...]) -> Any:
    """``value`` if it is one of ``allowed``, else raise."""
    if not isinstance(value, str | int | float) or value not in allowed:
        raise ParameterError(name, value, "one of " + ", ".join(repr(a) for a in allowed))
    return value


def interval(name: str, value: Any, *, lo: float = -math.inf) -> tuple[float, float]:
    """``value`` as a pair ``(a, b)`` of finite floats with ``lo <= a < b``, else raise."""
    try:
        a, b = value
    except (TypeError, ValueError):
        raise ParameterError(name, value, "a pair (a, b) of finite reals with a < b") from None
    a = as_real(f"{name}[0]", a, lo=lo)
    b = as_real(f"{name}[1]", b, lo=lo)
    if not b > a:
        raise ParameterError(name, value, "a pair (a, b) of finite reals with a < b")
    return a, b
