"""The one result type returned by every time-domain solver in ``rattle``.

Orientation: ``y`` has shape ``(n_t, n_state)`` (time down the rows), the
transpose of SciPy's ``OdeResult.y``.  For a rattle pair the state is
``(q, dq/dt)`` in [m, m/s] along the line of action (see
:mod:`rattle.conventions`).
"""


from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from rattle.errors import SolverError

#: Contact regions of a backlash pair (see rattle.conventions): +1 drive side (q > b),
#: 0 separated (``|q| <= b``),
#: -1 coast side (q < -b).
CONTACT_SIDES = {1: "drive", 0: "free", -1: "coast"}


@dataclass(frozen=True)
class ContactEvent:
    """One contact-state switch of a backlash pair.

    Attributes
    ----------
    t : float
        Time of the switch [s].
    side : int
        The contact side involved: +1 drive, -1 coast.
    entered : bool
        True when contact on ``side`` begins (an impact), False when it ends.
    velocity : float
        Relative velocity dq/dt at the switch [m/s].
    pair : int or None
        Gear pair the switch belongs to, in multi-pair models (the pair id of the full model's
        events; None for a single rattle pair).
    """

    t: float
    side: int
    entered: bool
    velocity: float
    pair: int | None = None


@dataclass(frozen=True)
class Solution:
    """Time history plus contact events, whichever solver produced it.

    Attributes
    ----------
    t : ndarray, shape (n_t,)
        Output times [s], increasing.
    y : ndarray, shape (n_t, n_state)
        State at ``t`` (units per model; rattle pair: q [m], dq/dt [m/s]).
    events : tuple of ContactEvent
        Every contact switch located, in time order.
    solver : str
        Name of the method that produced the result (e.g. ``"exact"``, ``"LSODA"``).
    stats : dict
        Counters (``n_switches``, ``n_segments``, ``nfev``, ``n_steps`` ...), ``method`` and
        ``wall_time`` [s].  What every method of :func:`rattle.solvers.solve` puts here is
        listed in :mod:`rattle.solvers.base`.
    extras : dict
        Named extra arrays of shape (n_t, ...) (e.g. ``"force"`` [N]).

    Raises
    ------
    ValueError
        ``t`` and ``y`` do not have matching shapes (a programming error).
    SolverError
        ``t`` or ``y`` holds a non-finite value: a solver produced garbage, which is a numerical
        failure, never returned.
    """

    t: np.ndarray
    y: np.ndarray
    events: tuple[ContactEvent, ...] = ()
    solver: str = ""
    stats: dict[str, Any] = field(default_factory=dict)
    extras: dict[str, np.ndarray] = field(default_factory=dict)

    def __post_init__(self) -> None:
        t = np.asarray(self.t, dtype=float)
        y = np.asarray(self.y, dtype=float)
        if y.ndim == 1:
            y = y[:, None]
        if t.ndim != 1 or y.shape[0] != t.shape[0]:
            raise ValueError(f"Solution: t has shape {t.shape} but y has shape {y.shape}; need y.shape[0] == len(t)")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(y))):
            bad = np.flatnonzero(~np.isfinite(y).all(axis=1) | ~np.isfinite(t))
            raise SolverError(
                "Solution: non-finite values in t or y (a solver returned garbage)",
                {"t": float(t[bad[0]]) if np.isfinite(t[bad[0]]) else None, "n_bad": int(bad.size)},
            )
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "y", y)
        object.__setattr__(self, "events", tuple(self.events))

    @property
    def n_switches(self) -> int:
        """Number of contact switches (entries plus exits)."""
        return len(self.events)

    @property
    def impacts(self) -> tuple[ContactEvent, ...]:
        """The contact entries only (each one is an impact)."""
        return tuple(e for e in self.events if e.entered)

