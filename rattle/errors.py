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

from typing import Any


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

    def __reduce__(self) -> tuple[Any, ...]:  # picklable: raised in a worker process, re-raised here
        return (type(self), (self.name, self.value, self.allowed))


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

    def __reduce__(self) -> tuple[Any, ...]:
        return (type(self), (str(self), self.diagnostics))

