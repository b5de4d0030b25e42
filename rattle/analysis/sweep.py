"""Parameter sweeps: a map over a grid of keyword arguments; a failed point becomes a row, not a crash.

:func:`sweep` evaluates ``fn(**fixed, **point)`` for every point of the Cartesian product of ``grid``
and returns one :class:`SweepRow` per point, in grid order, with the extracted numbers, a ``status``
(``"ok"`` or ``"failed"``) and the error message of a failed point.  Points can run in a
``concurrent.futures`` executor (``executor=``); by default they run in this process, which is the
fastest choice for the millisecond-scale rattle evaluations of :mod:`rattle.analysis.explorer`.
"""


from __future__ import annotations

import functools
import itertools
import math
import multiprocessing as mp
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from rattle._validate import check_positive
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


#: Largest sweep accepted (points), checked before anything runs.
MAX_POINTS = 1_000_000


def _grid_points(grid: Mapping[str, Iterable[Any]], fixed: Mapping[str, Any]) -> list[dict[str, Any]]:
    if not isinstance(grid, Mapping) or not grid:
        raise ParameterError("grid", grid, "a non-empty mapping parameter name -> sequence of values")
    names = list(grid)
    both = [n for n in names if n in fixed]
    if both:
        raise ParameterError("grid", both, "names that are not also in fixed (a parameter is swept or fixed)")
    columns = []
    for name in names:
        v = grid[name]
        if isinstance(v, str | bytes) or not isinstance(v, Sequence | np.ndarray | range):
            raise ParameterError(f"grid[{name!r}]", v, "a sequence of values (list, tuple, range or 1-D array), "
                                                       "e.g. [1e-4] for one value")
        values = list(np.asarray(v).reshape(-1)) if isinstance(v, np.ndarray) else list(v)
        if not values:
            raise ParameterError(f"grid[{name!r}]", v, "a non-empty sequence of values")
        columns.append(values)
    n = math.prod(len(c) for c in columns)
    if n > MAX_POINTS:
        raise ParameterError("grid", f"{n} points", f"at most {MAX_POINTS} points")
    return [dict(zip(names, combo, strict=True)) for combo in itertools.product(*columns)]


def _evaluate(fn: Callable[..., Any], extract: Callable[[Any], Mapping[str, Any]], fixed: Mapping[str, Any],
              point: dict[str, Any]) -> SweepRow:
    """One point; any exception becomes a failed row (a non-rattle exception is marked ``unexpected``)."""
    try:
        return SweepRow(point=point, values=dict(extract(fn(**fixed, **point))))
    except RattleError as err:
        return SweepRow(point=point, status="failed", message=f"{type(err).__name__}: {err}")
    except Exception as err:  # a bug of one point stays a visible row; the finished rows are kept
        return SweepRow(point=point, status="failed", message=f"unexpected {type(err).__name__}: {err}")


def _child(conn: Any, fn: Any, extract: Any, fixed: Any, point: Any) -> None:
    row = _evaluate(fn, extract, fixed, point)
    try:
        conn.send(row)
    except Exception as err:  # an unpicklable value: report it, never hang
        conn.send(SweepRow(point=point, status="failed", message=f"unexpected {type(err).__name__}: {err}"))
    conn.close()


def _evaluate_limited(fn: Callable[..., Any], extract: Callable[[Any], Mapping[str, Any]], fixed: Mapping[str, Any],
                      point: dict[str, Any], time_limit: float) -> SweepRow:
    """One point in a forked child process, killed after ``time_limit`` seconds."""
    ctx = mp.get_context("fork")
    parent, child = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_child, args=(child, fn, extract, fixed, point))
    proc.start()
    child.close()
    try:
        if parent.poll(time_limit):
            row = parent.recv()
            proc.join(5.0)
            return row
        return SweepRow(point=point, status="failed",
                        message=f"TimeoutError: the point ran longer than time_limit = {time_limit:g} s")
    except EOFError:
        return SweepRow(point=point, status="failed", message=f"the point's process died (exit code {proc.exitcode})")
    finally:
        if proc.is_alive():
            proc.kill()
            proc.join()
        parent.close()


def sweep(
    fn: Callable[..., Any],
    grid: Mapping[str, Iterable[Any]],
    extract: Callable[[Any], Mapping[str, Any]],
    fixed: Mapping[str, Any] | None = None,
    executor: Any | None = None,
    time_limit: float | None = None,
) -> list[SweepRow]:
    """Evaluate ``fn`` over the Cartesian product of ``grid``.

    Parameters
    ----------
    fn : callable
        Called as ``fn(**fixed, **point)``.
    grid : mapping
        Parameter name -> sequence of values (a list, tuple, range or 1-D array; a single value is
        ``[value]``).  A name may not be in ``fixed`` too.
    extract : callable
        Turns a result into a mapping of numbers to keep (results themselves are not stored).
    fixed : mapping, optional
        Keyword arguments common to every point.
    executor : concurrent.futures.Executor, optional
        Where to run the points (its ``map`` is used); default: sequentially here.
    time_limit : float, optional
        Seconds a point may take (> 0); each point then runs in its own forked process, and one that
        runs longer becomes a failed row.  Not with ``executor``.

    Returns
    -------
    list of SweepRow
        In grid order (last name varies fastest).  A point whose evaluation raised is a ``"failed"``
        row with the message (``"unexpected ..."`` for an exception that is not a
        :class:`~rattle.errors.RattleError`: a bug, kept visible); the other rows are never lost.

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
    if fixed is not None and not isinstance(fixed, Mapping):
        raise ParameterError("fixed", fixed, "a mapping of keyword arguments or None")
    fixed = dict(fixed or {})
    if time_limit is not None:
        time_limit = check_positive("time_limit", time_limit, "s")
        if executor is not None:
            raise ParameterError("time_limit", time_limit, "None when an executor runs the points")
    points = _grid_points(grid, fixed)
    if time_limit is not None:
        return [_evaluate_limited(fn, extract, fixed, pt, time_limit) for pt in points]
    if executor is None:
        return [_evaluate(fn, extract, fixed, pt) for pt in points]
    return list(executor.map(functools.partial(_evaluate, fn, extract, fixed), points))
