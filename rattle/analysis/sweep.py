"""Parameter sweeps: a map over a grid of keyword arguments; a failed point becomes a row, not a crash.

:func:`sweep` evaluates ``fn(**fixed, **point)`` for every point of the Cartesian product of ``grid``
and returns one :class:`SweepRow` per point, in grid order, with the extracted numbers, a ``status``
(``"ok"`` or ``"failed"``) and the error message of a failed point.  Points can run in a
``concurrent.futures`` executor (``executor=``); by default they run in this process, which is the
fastest choice for the millisecond-scale rattle evaluations of :mod:`rattle.analysis.explorer`.
"""


from __future__ import annotations

import itertools
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

from rattle.errors import ParameterError, RattleError


@dataclass(frozen=True)
class SweepRow:
    """One evaluated grid point.

    Attributes
    ----------
    point : dict
        The grid values of this point (SI units, as passed to ``fn``).
    values : dict
        What ``extract`` returned for the result (empty for a failed point).
    status : str
        ``"ok"`` or ``"failed"``.
    message : str
        The error of a failed point (``"ExceptionType: text"``), else empty.
    """

    point: dict[str, Any]
    values: dict[str, Any] = field(default_factory=dict)
    status: str = "ok"
    message: str = ""


def _grid_points(grid: Mapping[str, Iterable[Any]]) -> list[dict[str, Any]]:
    if not isinstance(grid, Mapping) or not grid:
        raise ParameterError("grid", grid, "a non-empty mapping parameter name -> sequence of values")
    names = list(grid)
    columns = []
    for name in names:
        values = list(grid[name])
        if not values:
            raise ParameterError(f"grid[{name!r}]", grid[name], "a non-empty sequence of values")
        columns.append(values)
    return [dict(zip(names, combo, strict=True)) for combo in itertools.product(*columns)]


def sweep(
    fn: Callable[..., Any],
    grid: Mapping[str, Iterable[Any]],
    extract: Callable[[Any], Mapping[str, Any]],
    fixed: Mapping[str, Any] | None = None,
    executor: Any | None = None,
) -> list[SweepRow]:
    """Evaluate ``fn`` over the Cartesian product of ``grid``.

    Parameters
    ----------
    fn : callable
        Called as ``fn(**fixed, **point)``.
    grid : mapping
        Parameter name -> sequence of values.
    extract : callable
        Turns a result into a mapping of numbers to keep (results themselves are not stored).
    fixed : mapping, optional
        Keyword arguments common to every point.
    executor : concurrent.futures.Executor, optional
        Where to run the points (its ``map`` is used); default: sequentially here.

    Returns
    -------
    list of SweepRow
        In grid order (last name varies fastest).  A point whose evaluation raised a
        :class:`~rattle.errors.RattleError` (bad parameter, solver failure) is a ``"failed"`` row
        with the message; any other exception propagates (it is a bug, not a result).

    Examples
    --------
    >>> rows = sweep(lambda x, y: x * y, {"x": [1, 2], "y": [10]}, lambda r: {"xy": r})
    >>> [r.values["xy"] for r in rows]
    [10, 20]
    """
    if not callable(fn):
        raise ParameterError("fn", fn, "a callable")
    if not callable(extract):
        raise ParameterError("extract", extract, "a callable result -> mapping")
    fixed = dict(fixed or {})
    points = _grid_points(grid)

    def run(point: dict[str, Any]) -> SweepRow:
        try:
            result = fn(**fixed, **point)
        except RattleError as err:
            return SweepRow(point=point, status="failed", message=f"{type(err).__name__}: {err}")
        return SweepRow(point=point, values=dict(extract(result)))

    mapper = map if executor is None else executor.map
    return list(mapper(run, points))

