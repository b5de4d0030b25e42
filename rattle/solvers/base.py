"""What every rattle-pair method returns: the contract of :func:`rattle.solvers.solve`.

A *method* is a callable ``impl(problem, *, t_eval=None, **options) -> Solution`` registered under
its name in :data:`rattle.solvers.pair_methods.METHODS` (``"exact"``, ``"LSODA"``, ``"Radau"``,
``"BDF"``, ``"DOP853"``, ``"RK45"``, ``"fet"``), in the manner of SciPy's ``solve_ivp`` methods.
``problem`` is a :class:`rattle.models.pair.RattlePair` problem
(:class:`rattle.models.pair.RattleProblem`: pair, drive ``θ1''(t)`` [rad/s²], ``t_span`` [s], ``y0``).
Every method, and every old entry point that wraps one (``solve_pair``, ``solve_pair_exact``,
``solve_pair_ode``, ``solve_pair_fet``), honours this contract:

1. **Type.**  It returns a :class:`rattle.solution.Solution` whose ``solver`` names the method
   variant (e.g. ``"exact"``, ``"LSODA"``, ``"FET-cg(4)-aligned"``).
2. **Times.**  ``t`` [s], shape ``(n_t,)``: exactly ``t_eval`` when given (a sorted array inside
   ``t_span``, ``t_eval`` accepted as a keyword by every method); otherwise a method-chosen
   increasing grid from ``t_span[0]`` to ``t_span[1]`` that contains every switch time (the
   switch times for ``"exact"``, the steps for the SciPy methods, the element ends for ``"fet"``).
3. **State.**  ``y``, shape ``(n_t, 2)``: ``(q [m], q' [m/s])`` along the line of action
   (:mod:`rattle.conventions`), all finite.
4. **Events.**  ``events`` is a tuple of :class:`rattle.solution.ContactEvent`
   ``(t [s], side ±1, entered, velocity q' [m/s], pair)`` in time order (non-decreasing ``t``,
   inside ``t_span``), one per contact-state switch; ``pair`` is None for a single pair (the
   full model sets it to the pair id).  An impact is ``entered=True``; with ``b = 0`` a crossing
   of ``q = 0`` is an exit and an entry at one instant.
5. **Stats.**  ``stats`` holds at least ``n_switches`` (``== len(events)``), ``n_segments``
   (smooth pieces integrated: closed-form segments, ``solve_ivp`` restarts, contact-region
   stretches of elements; ``>= 1``), ``wall_time`` [s] (``> 0``) and ``method`` (the registry
   name), plus the method's work counters (``nfev`` for SciPy, ``n_elements`` for FET,
   ``n_segments`` for the exact solver).
6. **Extras.**  ``extras`` holds at least ``force`` (contact force [N], 0 where the pair is
   free), ``drive`` (excitation ``u(t)`` [m/s²] of eq 2.10) and ``region`` (+1 drive side, 0
   free, -1 coast side; at a switch instant the label of either neighbouring region), each of
   shape ``(n_t,)``.
7. **Errors.**  Bad input raises :class:`rattle.errors.ParameterError` naming the parameter, its
   value and the allowed range (unknown method name, bad ``t_eval``, unknown option included).  A
   numerical failure raises :class:`rattle.errors.SolverError` with ``diagnostics`` (at least the
   time ``"t"`` where known).  Never a raw SciPy/numpy exception, never NaN.
8. **Initial state.**  The method perturbs ``y0`` once through :func:`rattle.perturb.perturb_state`
   (a no-op unless ``RATTLE_PERTURB`` is set) and is otherwise deterministic.

:func:`contract_violations` checks a solution against this list (the tests use it).
"""

from __future__ import annotations

import contextlib
import itertools
import math
import time
from collections.abc import Callable, Iterator, Sequence
from typing import Any

import numpy as np

from rattle.conventions import COAST, DRIVE, FREE
from rattle.errors import RattleError, SolverError
from rattle.models.pair import RattlePair
from rattle.solution import ContactEvent, Solution

#: Keys every method puts in ``Solution.stats`` (item 5 of the contract).
STATS_KEYS = ("n_switches", "n_segments", "wall_time", "method")


#: Keys every method puts in ``Solution.extras`` (item 6 of the contract).
EXTRAS_KEYS = ("force", "drive", "region")


def contract_stats(stats: dict[str, Any], method: str, n_switches: int, n_segments: int, wall0: float) -> dict:
    """Add the contract's keys to ``stats`` (in place) and return it.

    Parameters
    ----------
    stats : dict
        The method's own counters.
    method : str
        Registry name of the method.
    n_switches, n_segments : int
        Contact switches and smooth pieces [-].
    wall0 : float
        ``time.perf_counter()`` at the start of the call [s].

    Returns
    -------
    dict
        ``stats`` with ``n_switches``, ``n_segments``, ``method`` and ``wall_time`` [s] set.
    """
    stats["n_switches"] = int(n_switches)
    stats["n_segments"] = int(n_segments)
    stats["method"] = method
    stats["wall_time"] = max(time.perf_counter() - wall0, 1e-9)
    return stats


def initial_region(q0: float, v0: float, b: float) -> int:
    """Region of the state ``(q0 [m], v0 [m/s])`` with half backlash ``b`` [m] (on a flank: by the velocity)."""
    if q0 > b:
        return DRIVE
    if q0 < -b:
        return COAST
    if abs(q0) < b:
        return FREE
    side = DRIVE if q0 > 0.0 or (q0 == 0.0 and v0 >= 0.0) else COAST
    return side if (side * v0 > 0.0 or b == 0.0) else FREE


def regions_from_events(t: np.ndarray, events: Sequence[ContactEvent], region0: int) -> np.ndarray:
    """Contact region at each time of ``t`` [s] from the switch sequence (after the switches at ``t``).

    Parameters
    ----------
    t : ndarray, shape (n_t,)
        Sorted times [s].
    events : sequence of ContactEvent
        The switches, in time order.
    region0 : int
        Region before the first switch (+1, 0, -1).

    Returns
    -------
    ndarray of int, shape (n_t,)
        +1 drive, 0 free, -1 coast.
    """
    after = [region0]
    for e in events:
        after.append(int(e.side) if e.entered else FREE)
    after_arr = np.asarray(after, dtype=int)
    ev_t = np.asarray([e.t for e in events], dtype=float)
    return after_arr[np.searchsorted(ev_t, np.asarray(t, dtype=float), side="right")]


def region_before(events: Sequence[ContactEvent], q0: float, v0: float, b: float) -> int:
    """Region at the start of a run: from its first switch if any, else from the initial state."""
    if events:
        e = events[0]
        return FREE if (e.entered and b > 0.0) else (-int(e.side) if e.entered else int(e.side))
    return initial_region(q0, v0, b)


def sample(f: Callable[[Any], Any], t: np.ndarray) -> np.ndarray:
    """``f`` at the times ``t`` [s] as a float array: vectorised if ``f`` accepts arrays, else point by point."""
    try:
        out = np.asarray(f(t), dtype=float)
    except (TypeError, ValueError):  # a scalar-only callable (e.g. written with math.sin)
        out = np.array([float(f(float(x))) for x in t])
    return np.broadcast_to(out, t.shape).astype(float)


def contract_extras(pair: RattlePair, drive: Callable[[Any], Any], t: np.ndarray, y: np.ndarray,
                    region: np.ndarray) -> dict[str, np.ndarray]:
    """``force`` [N], ``drive`` [m/s²], ``driving_acceleration`` [rad/s²] and ``region`` at the samples.

    The force is the contact law of the labelled region, ``k (q - r b) + c q'`` for ``r = ±1`` and 0 in
    free flight (eq 2.11), so that it is 0 exactly where ``region == 0``.
    """
    t = np.asarray(t, dtype=float)
    a = sample(drive, t)
    u = pair.base_radius_driving * a + pair.drag_acceleration
    k = sample(pair.stiffness_at, t) if pair.time_varying else np.full(t.shape, float(pair.stiffness))
    r = np.asarray(region, dtype=int)
    f = np.where(r == FREE, 0.0, k * (y[:, 0] - r * pair.half_backlash) + pair.damping * y[:, 1])
    return {"force": f, "drive": u, "driving_acceleration": a, "region": r}


@contextlib.contextmanager
def numerical_errors(method: str, diagnostics: dict[str, Any] | None = None) -> Iterator[None]:
    """Turn a raw numerical exception inside the block into a :class:`SolverError` (item 7).

    :class:`RattleError` (ParameterError, SolverError) passes unchanged, and so do programming errors
    (``TypeError``, ``AttributeError``, ``IndexError`` ...); ``ArithmeticError``, ``ValueError``,
    ``RuntimeError`` and ``numpy.linalg.LinAlgError`` become a SolverError chained to the original.
    """
    try:
        yield
    except RattleError:
        raise
    except (ArithmeticError, ValueError, RuntimeError, np.linalg.LinAlgError) as exc:
        diag = {"method": method, "exception": f"{type(exc).__name__}: {exc}"}
        diag.update(diagnostics or {})
        diag.setdefault("t", None)
        raise SolverError(f"method {method!r} failed: {type(exc).__name__}: {exc}", diag) from exc


def contract_violations(sol: Any, t_span: tuple[float, float], method: str,
                        t_eval: np.ndarray | None = None) -> list[str]:
    """Every item of the contract that ``sol`` breaks (an empty list when it honours the contract).

    Parameters
    ----------
    sol : Solution
        What the method returned.
    t_span : (float, float)
        The problem's span [s].
    method : str
        The registry name that was called.
    t_eval : ndarray, optional
        The requested output times [s].

    Returns
    -------
    list of str
        One line per violation.
    """
    bad: list[str] = []
    if not isinstance(sol, Solution):
        return [f"1: returned {type(sol).__name__}, not a Solution"]
    t, y = sol.t, sol.y
    if t_eval is not None:
        if t.shape != np.shape(t_eval) or not np.array_equal(t, t_eval):
            bad.append("2: t is not t_eval")
    else:
        if t.size < 2 or t[0] != t_span[0] or t[-1] != t_span[1] or np.any(np.diff(t) <= 0.0):
            bad.append("2: default grid not increasing from t0 to t1")
    if y.shape != (t.size, 2):
        bad.append(f"3: y has shape {y.shape}, need ({t.size}, 2)")
    ev = sol.events
    if not all(type(e) is ContactEvent for e in ev):
        bad.append("4: an event is not a ContactEvent")
    else:
        et = [e.t for e in ev]
        if any(b_ < a_ for a_, b_ in itertools.pairwise(et)):
            bad.append("4: events not in time order")
        if ev and (et[0] < t_span[0] or et[-1] > t_span[1]):
            bad.append("4: event outside t_span")
        if any(e.side not in (DRIVE, COAST) or type(e.entered) is not bool or not math.isfinite(e.velocity)
               for e in ev):
            bad.append("4: bad side, entered or velocity")
    st = sol.stats
    missing = [k for k in STATS_KEYS if k not in st]
    if missing:
        bad.append(f"5: stats lack {missing}")
    else:
        if st["n_switches"] != len(ev):
            bad.append(f"5: n_switches {st['n_switches']} != {len(ev)} events")
        if not (isinstance(st["n_segments"], int) and st["n_segments"] >= 1):
            bad.append(f"5: n_segments = {st['n_segments']!r}")
        if not (isinstance(st["wall_time"], float) and st["wall_time"] > 0.0):
            bad.append(f"5: wall_time = {st['wall_time']!r}")
        if st["method"] != method:
            bad.append(f"5: method = {st['method']!r}, called {method!r}")
    for k in EXTRAS_KEYS:
        if k not in sol.extras:
            bad.append(f"6: extras lack {k!r}")
        elif np.shape(sol.extras[k]) != t.shape or not np.all(np.isfinite(sol.extras[k])):
            bad.append(f"6: extras[{k!r}] has shape {np.shape(sol.extras[k])} or non-finite values")
    if not bad:
        r = np.asarray(sol.extras["region"])
        if not np.all(np.isin(r, (DRIVE, FREE, COAST))):
            bad.append("6: region outside {+1, 0, -1}")
        elif np.any(sol.extras["force"][r == FREE] != 0.0):
            bad.append("6: non-zero force in free flight")
    return bad
