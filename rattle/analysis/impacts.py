"""Driven-gear motion of a rattle solution and impact statistics (counts, speeds, sides)."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rattle._validate import check_positive, check_t_span
from rattle.analysis.indices import forward_difference, signal_array
from rattle.conventions import COAST, DRIVE, FREE, REGION_NAMES
from rattle.errors import ParameterError
from rattle.solution import ContactEvent, Solution


def _check_pair_solution(sol: Solution) -> None:
    if not isinstance(sol, Solution):
        raise ParameterError("sol", type(sol).__name__, "a rattle.Solution")
    if sol.y.shape[1] < 2:
        raise ParameterError("sol.y", f"shape {sol.y.shape}", "at least 2 state columns (q [m], dq/dt [m/s])")
    if sol.t.size < 2:
        raise ParameterError("sol.t", f"{sol.t.size} sample(s)", "at least 2 samples")


def _on_grid(name: str, motion: ArrayLike | Callable[[np.ndarray], ArrayLike], t: np.ndarray, unit: str) -> np.ndarray:
    values = motion(t) if callable(motion) else motion
    return signal_array(name, values, t.size, unit)


def driven_gear_velocity(
    sol: Solution,
    driving_velocity: ArrayLike | Callable[[np.ndarray], ArrayLike],
    *,
    r_driving: float,
    r_driven: float,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    r"""Angular velocity of the driven gear from a rattle-pair solution [rad/s].

    .. math:: \dot\theta_2 = (r_{b,1}\dot\theta_1 - \dot q)/r_{b,2}

    with :math:`q = r_{b,1}\theta_1 - r_{b,2}\theta_2` (:mod:`rattle.conventions`).
    Feed the result to :func:`e1` with ``kind="velocity"`` (the thesis route).

    Parameters
    ----------
    sol : Solution
        Rattle-pair result; ``sol.y[:, 1]`` is dq/dt [m/s].
    driving_velocity : array_like, shape (n_t,), or callable
        :math:`\dot\theta_1` on ``sol.t`` [rad/s], or a function of time returning it
        (e.g. an interpolant of the baseline response).
    r_driving, r_driven : float
        Base radii :math:`r_{b,1}`, :math:`r_{b,2}` [m].

    Returns
    -------
    t : ndarray, shape (n_t,)
        ``sol.t`` [s].
    omega_driven : ndarray, shape (n_t,)
        :math:`\dot\theta_2` [rad/s].

    Examples
    --------
    >>> sol = Solution(t=[0.0, 1.0], y=[[0.0, 0.0], [0.0, 0.0]])
    >>> driven_gear_velocity(sol, [2.0, 2.0], r_driving=0.03, r_driven=0.06)[1]
    array([1., 1.])
    """
    _check_pair_solution(sol)
    r1 = check_positive("r_driving", r_driving, "m")
    r2 = check_positive("r_driven", r_driven, "m")
    w1 = _on_grid("driving_velocity", driving_velocity, sol.t, "rad/s")
    return sol.t.copy(), (r1 * w1 - sol.y[:, 1]) / r2


def driven_gear_acceleration(
    sol: Solution,
    driving_acceleration: ArrayLike | Callable[[np.ndarray], ArrayLike],
    *,
    r_driving: float,
    r_driven: float,
    q_ddot: ArrayLike | str | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    r"""Angular acceleration of the driven gear from a rattle-pair solution [rad/s²].

    .. math:: \ddot\theta_2 = (r_{b,1}\ddot\theta_1 - \ddot q)/r_{b,2}

    Parameters
    ----------
    sol : Solution
        Rattle-pair result; ``sol.y[:, 1]`` is dq/dt [m/s].
    driving_acceleration : array_like, shape (n_t,), or callable
        :math:`\ddot\theta_1` on ``sol.t`` [rad/s²], or a function of time.
    r_driving, r_driven : float
        Base radii [m].
    q_ddot : array_like, shape (n_t,), or str, optional
        :math:`\ddot q` [m/s²] on ``sol.t``, or the key of such an array in
        ``sol.extras``.  If omitted, :math:`\ddot q` is the forward difference
        of dq/dt and the result lives on ``sol.t[:-1]``.

    Returns
    -------
    t : ndarray
        ``sol.t`` (supplied ``q_ddot``) or ``sol.t[:-1]`` (forward differences) [s].
    alpha_driven : ndarray
        :math:`\ddot\theta_2` at ``t`` [rad/s²].

    Examples
    --------
    >>> sol = Solution(t=[0.0, 1.0, 2.0], y=[[0.0, 0.0], [0.0, 0.5], [0.0, 1.0]])
    >>> driven_gear_acceleration(sol, [0.0, 0.0, 0.0], r_driving=0.05, r_driven=0.1)[1]
    array([-5., -5.])
    """
    _check_pair_solution(sol)
    r1 = check_positive("r_driving", r_driving, "m")
    r2 = check_positive("r_driven", r_driven, "m")
    a1 = _on_grid("driving_acceleration", driving_acceleration, sol.t, "rad/s²")
    if q_ddot is None:
        t_left, qdd = forward_difference(sol.t, sol.y[:, 1])
        return t_left, (r1 * a1[:-1] - qdd) / r2
    if isinstance(q_ddot, str):
        if q_ddot not in sol.extras:
            raise ParameterError("q_ddot", q_ddot, "a key of sol.extras: " + ", ".join(map(repr, sol.extras)))
        qdd = signal_array(f"sol.extras[{q_ddot!r}]", np.asarray(sol.extras[q_ddot]).reshape(-1), sol.t.size, "m/s²")
    else:
        qdd = signal_array("q_ddot", q_ddot, sol.t.size, "m/s²")
    return sol.t.copy(), (r1 * a1 - qdd) / r2


@dataclass(frozen=True)
class ImpactSpeeds:
    """Impact speeds ``|dq/dt|`` at contact entry over a set of impacts.

    Attributes
    ----------
    n : int
        Number of impacts.
    mean, max, rms : float or None
        Mean, maximum and root-mean-square of ``|dq/dt|`` [m/s]; None when ``n == 0``.
    """

    n: int
    mean: float | None
    max: float | None
    rms: float | None

    @classmethod
    def of(cls, speeds: Sequence[float]) -> ImpactSpeeds:
        """Statistics of a list of speeds [m/s]."""
        if len(speeds) == 0:
            return cls(0, None, None, None)
        s = np.abs(np.asarray(speeds, dtype=float))
        return cls(int(s.size), float(s.mean()), float(s.max()), float(math.sqrt(float(np.mean(s**2)))))


@dataclass(frozen=True)
class ImpactStatistics:
    """Impact statistics of a backlash pair over a time window.

    Attributes
    ----------
    t_span : tuple of float
        Window (t0, t1) [s].
    total, drive, coast : ImpactSpeeds
        Counts and impact speeds of all / drive-side / coast-side impacts.
    impact_rate : float
        Impacts per second over the window [1/s].
    n_crossings : int
        Consecutive impacts (both in the window) on opposite sides [-].
    n_free_flights : int
        Complete free flights (contact exit to next entry, both in the window).
    mean_free_flight : float or None
        Mean duration of those flights [s]; None if there is none.
    time_fraction : dict or None
        Fraction of the window spent in each region, keys ``"drive"``,
        ``"free"``, ``"coast"`` [-]; None when the initial region is unknown
        (no events and neither ``initial_region`` nor ``b`` given).
    max_penetration : dict or None
        Largest tooth deflection ``q - b`` (drive) and ``-q - b`` (coast)
        sampled on ``sol.t`` in the window [m] (0 if that side is never
        reached); None unless a Solution and ``b`` were given.
    """

    t_span: tuple[float, float]
    total: ImpactSpeeds
    drive: ImpactSpeeds
    coast: ImpactSpeeds
    impact_rate: float
    n_crossings: int
    n_free_flights: int
    mean_free_flight: float | None
    time_fraction: dict[str, float] | None
    max_penetration: dict[str, float] | None

    @property
    def n_impacts(self) -> int:
        """Number of impacts (contact entries) in the window."""
        return self.total.n

    @property
    def duration(self) -> float:
        """Window length t1 − t0 [s]."""
        return self.t_span[1] - self.t_span[0]


def _events_of(source: Solution | Sequence[ContactEvent]) -> tuple[ContactEvent, ...]:
    if isinstance(source, Solution):
        events = source.events
    elif isinstance(source, Sequence) and not isinstance(source, (str, bytes)):
        events = tuple(source)
    else:
        raise ParameterError("source", type(source).__name__, "a Solution or a sequence of ContactEvent")
    last = -math.inf
    for k, ev in enumerate(events):
        if not isinstance(ev, ContactEvent):
            raise ParameterError(f"events[{k}]", type(ev).__name__, "a ContactEvent")
        if ev.side not in (DRIVE, COAST):
            raise ParameterError(f"events[{k}].side", ev.side, f"{DRIVE} (drive) or {COAST} (coast)")
        if not (math.isfinite(ev.t) and math.isfinite(ev.velocity)):
            raise ParameterError(f"events[{k}]", ev, "finite t [s] and velocity [m/s]")
        if ev.t < last:
            raise ParameterError(f"events[{k}].t", ev.t, f">= {last!r} s (events in time order)")
        last = ev.t
    return events


def _t_span(source: Solution | Sequence[ContactEvent], t_span: tuple[float, float] | None) -> tuple[float, float]:
    if t_span is None:
        if isinstance(source, Solution):
            return float(source.t[0]), float(source.t[-1])
        raise ParameterError("t_span", None, "(t0, t1) [s] with t1 > t0 (required when events are given)")
    return check_t_span(t_span)


def impact_statistics(
    source: Solution | Sequence[ContactEvent],
    *,
    t_span: tuple[float, float] | None = None,
    initial_region: int | None = None,
    b: float | None = None,
) -> ImpactStatistics:
    """Counts, speeds, rates and region occupancy from the contact events.

    Impacts are the contact *entries*; the impact speed is ``|dq/dt|`` at entry
    (:class:`~rattle.solution.ContactEvent`).  The region at each instant follows
    from the event sequence (entry on side s → region s; exit → free), so the
    time fractions are exact to the event-location accuracy.

    Parameters
    ----------
    source : Solution or sequence of ContactEvent
        Events in time order (a Solution also supplies ``t_span`` and ``q``).
    t_span : tuple of float, optional
        Window (t0, t1) [s]; default ``(sol.t[0], sol.t[-1])``; required for a
        bare event list.
    initial_region : {1, 0, -1}, optional
        Region before the first event (drive, free, coast).  Default: inferred
        from the first event (an entry starts from free, an exit from its
        side), else from ``sol.y[0, 0]`` and ``b``.
    b : float, optional
        Half backlash [m]; with a Solution it gives the initial region when
        there are no events, and the maximum penetrations.

    Returns
    -------
    ImpactStatistics

    Raises
    ------
    ParameterError
        Events out of order, an unknown side, or a sequence that is not
        physically possible (entry while in contact, exit from the wrong side).

    Examples
    --------
    >>> ev = [ContactEvent(0.2, 1, True, 0.01), ContactEvent(0.3, 1, False, -0.01)]
    >>> s = impact_statistics(ev, t_span=(0.0, 1.0))
    >>> s.n_impacts, s.impact_rate, round(s.time_fraction["drive"], 12)
    (1, 1.0, 0.1)
    """
    events = _events_of(source)
    t0, t1 = _t_span(source, t_span)
    bb = None if b is None else check_positive("b", b, "m")
    if initial_region is not None and initial_region not in (DRIVE, FREE, COAST):
        raise ParameterError("initial_region", initial_region, f"one of {DRIVE}, {FREE}, {COAST}")

    region: int | None = initial_region
    if region is None:
        if events:
            region = FREE if events[0].entered else events[0].side
        elif isinstance(source, Solution) and bb is not None:
            q0 = float(source.y[0, 0])
            region = DRIVE if q0 > bb else (COAST if q0 < -bb else FREE)

    durations = {DRIVE: 0.0, FREE: 0.0, COAST: 0.0}
    cursor = t0
    speeds: dict[int, list[float]] = {DRIVE: [], COAST: []}
    all_speeds: list[float] = []
    flights: list[float] = []
    n_cross = 0
    last_impact_side: int | None = None
    last_exit: float | None = None
    for k, ev in enumerate(events):
        if region is not None and ev.t > cursor:
            seg_end = min(ev.t, t1)
            if seg_end > cursor:
                durations[region] += seg_end - cursor
                cursor = seg_end
        inside = t0 <= ev.t <= t1
        if ev.entered:
            if region is not None and region != FREE:
                raise ParameterError(
                    f"events[{k}]", ev, f"an entry only from the free region (was in {REGION_NAMES[region]} contact)"
                )
            if inside:
                speeds[ev.side].append(ev.velocity)
                all_speeds.append(ev.velocity)
                if last_impact_side is not None and last_impact_side != ev.side:
                    n_cross += 1
                last_impact_side = ev.side
                if last_exit is not None:
                    flights.append(ev.t - last_exit)
            last_exit = None
            region = ev.side
        else:
            if region is not None and region != ev.side:
                raise ParameterError(
                    f"events[{k}]", ev, f"an exit from the side in contact (region was {REGION_NAMES[region]})"
                )
            last_exit = ev.t if inside else None
            region = FREE
    if region is not None and t1 > cursor:
        durations[region] += t1 - cursor

    duration = t1 - t0
    fractions = None
    if region is not None:
        fractions = {REGION_NAMES[r]: durations[r] / duration for r in (DRIVE, FREE, COAST)}

    penetration = None
    if isinstance(source, Solution) and bb is not None:
        m = (source.t >= t0) & (source.t <= t1)
        q = source.y[m, 0]
        penetration = {
            "drive": float(max(0.0, np.max(q - bb, initial=0.0))),
            "coast": float(max(0.0, np.max(-q - bb, initial=0.0))),
        }

    return ImpactStatistics(
        t_span=(t0, t1),
        total=ImpactSpeeds.of(all_speeds),
        drive=ImpactSpeeds.of(speeds[DRIVE]),
        coast=ImpactSpeeds.of(speeds[COAST]),
        impact_rate=len(all_speeds) / duration,
        n_crossings=n_cross,
        n_free_flights=len(flights),
        mean_free_flight=float(np.mean(flights)) if flights else None,
        time_fraction=fractions,
        max_penetration=penetration,
    )

