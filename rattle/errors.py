"""Exceptions and argument checks shared by the whole package.

Two kinds of failure, two mechanisms:

* bad input raises :class:`ParameterError` (a ``ValueError``) at the boundary,
  and the message names the parameter, the value received and the allowed range;
* a numerical failure (solver did not converge, a contact switch could not be
  located, ...) raises :class:`SolverError` carrying whatever diagnostics the
  solver has (e.g. a residual history).

Nothing in ``rattle`` returns NaN silently.
"""

from __future__ import annotations

import math
from numbers import Real
from typing import Any

__all__ = [
    "ParameterError",
    "RattleError",
    "SolverError",
    "check_choice",
    "check_nonnegative",
    "check_positive",
    "check_range",
    "check_real",
]


class RattleError(Exception):
    """Base class of every exception raised on purpose by ``rattle``."""


class ParameterError(RattleError, ValueError):
    """An input value is missing, of the wrong type, or out of its allowed range.

    Parameters
    ----------
    name : str
        Name of the parameter, as the user wrote it (dotted path for data files,
        e.g. ``"pairs[2].backlash"``).
    value : Any
        The offending value.
    allowed : str
        Human-readable description of what is allowed (e.g. ``"> 0 kg·m²"``).
    """

    def __init__(self, name: str, value: Any, allowed: str):
        self.name = name
        self.value = value
        self.allowed = allowed
        super().__init__(f"parameter {name!r} = {value!r} is invalid; allowed: {allowed}")


class SolverError(RattleError, RuntimeError):
    """A numerical method failed; ``diagnostics`` holds what it knew.

    Parameters
    ----------
    message : str
        What failed and, where known, what to try.
    diagnostics : dict, optional
        Solver-specific data, e.g. ``{"residual_history": [...], "t": 0.31}``.
    """

    def __init__(self, message: str, diagnostics: dict[str, Any] | None = None):
        self.diagnostics = dict(diagnostics or {})
        super().__init__(message)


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
