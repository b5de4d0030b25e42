"""Several variants of Table 2.1 at once, every (variant, speed) an independent task on an executor.

The full model of Table 2.1 costs seconds per excitation period and speed, and the speeds are independent,
so the chapter runs them side by side: :func:`tables_2_1` submits one :func:`rattle.thesis.decoupling.table_2_1`
call per variant and speed to any ``concurrent.futures``-style executor (e.g. :func:`local_pool`) and joins
the rows in speed order.  The rows are those of the sequential call (each task runs the same deterministic
code on its own; ``RATTLE_PERTURB`` reaches the workers through their environment).
"""

from __future__ import annotations

import multiprocessing as mp
import os
from collections.abc import Mapping
from concurrent.futures import Executor, Future, ProcessPoolExecutor
from typing import Any

from rattle.errors import ParameterError
from rattle.thesis.decoupling import Table21, table_2_1

#: Speeds of a variant that names none.
ALL_SPEEDS = (1, 2, 3, 4, 5)


def local_pool(workers: int | None = None) -> ProcessPoolExecutor:
    """A process pool of ``workers`` (default: one per core, at most 2) started by ``spawn``.

    ``spawn`` (not ``fork``) because the chapters run in a Jupyter kernel, whose threads a fork would copy.

    Parameters
    ----------
    workers : int, optional
        Number of worker processes, >= 1.

    Returns
    -------
    concurrent.futures.ProcessPoolExecutor
        Use as a context manager (the workers stop at its end).
    """
    n = max(1, min(2, os.cpu_count() or 1)) if workers is None else workers
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ParameterError("workers", workers, "an integer >= 1 or None")
    return ProcessPoolExecutor(max_workers=n, mp_context=mp.get_context("spawn"))


def tables_2_1(requests: Mapping[str, Mapping[str, Any]], executor: Executor | None = None) -> dict[str, Table21]:
    """Table 2.1 variants, each speed of each variant a task on ``executor``.

    Parameters
    ----------
    requests : mapping
        Variant name -> keyword arguments of :func:`rattle.thesis.decoupling.table_2_1` (``transmission``
        required; ``speeds`` default all five).  ``reuse`` may name another variant of the same windows: its
        decoupled results are taken over (that variant runs first).
    executor : concurrent.futures.Executor, optional
        Anything with ``submit(fn, **kwargs) -> future``; None: the same tasks one after the other in this
        process.

    Returns
    -------
    dict of Table21
        One table per variant, rows in the order of its ``speeds``; equal to the sequential calls.
    """
    if not isinstance(requests, Mapping) or not requests:
        raise ParameterError("requests", requests, "a non-empty mapping of variant name -> table_2_1 arguments")
    for name, kw in requests.items():
        ref = kw.get("reuse")
        if ref is not None and (not isinstance(ref, str) or ref not in requests or ref == name
                                or requests[ref].get("reuse") is not None):
            raise ParameterError(f"requests[{name!r}]['reuse']", ref, "the name of another variant that reuses none")
    run_on = _InProcess() if executor is None else executor
    tables: dict[str, Table21] = {}

    def submit(name: str) -> list[Future]:
        kw = dict(requests[name])
        if kw.get("reuse") is not None:
            kw["reuse"] = tables[kw["reuse"]]
        speeds = tuple(kw.pop("speeds", ALL_SPEEDS))
        return [run_on.submit(table_2_1, speeds=(s,), **kw) for s in speeds]

    def join(futures: list[Future]) -> Table21:
        return Table21(tuple(f.result().rows[0] for f in futures))

    independent = [n for n, kw in requests.items() if kw.get("reuse") is None]
    pending = {name: submit(name) for name in independent}  # everything that can run now, at once
    for name in independent:
        tables[name] = join(pending[name])
    for name in requests:
        if name not in tables:
            tables[name] = join(submit(name))
    return {name: tables[name] for name in requests}


class _InProcess:
    """An executor that runs each task at once, in this process (``tables_2_1`` without an executor)."""

    def submit(self, fn: Any, /, *args: Any, **kwargs: Any) -> Future:
        future: Future = Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except Exception as err:  # re-raised by result(), as from a pool
            future.set_exception(err)
        return future
