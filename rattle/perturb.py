"""Optional perturbation of every simulation's initial state, for portable regression of chaotic runs.

Rattle is chaotic: a perturbation of the initial state grows about 18-fold per excitation period
(see the powertrain chapter), so last-bit differences between CPUs (SIMD paths of ``numpy``'s
transcendental functions, numba's code generation, BLAS) become visible within a few periods.  To see
which results depend on such round-off, every simulation entry point of the package passes its initial
state through :func:`perturb_state`, which does nothing unless the environment variable
``RATTLE_PERTURB`` is set:

``RATTLE_PERTURB=<eps>``
    relative size ``eps`` of the perturbation (e.g. ``1e-12``); unset, empty or ``0``: off (default).
``RATTLE_PERTURB_SEED=<int>``
    seed of the perturbation pattern (default 0); different seeds give independent perturbed runs.

Each component ``y_i`` of the initial state becomes ``y_i + eps * max(|y_i|, s_i) * u_i`` with
``u_i`` uniform in ``[-1, 1]`` (a fixed pattern per seed) and ``s_i > 0`` a scale of that component
given by the entry point (e.g. the half backlash for a relative displacement), so that a state at rest
is perturbed too.  The regression harness (``tools/regression.py``) runs the notebooks several times
with different seeds and derives the tolerance of every chaotic quantity from the measured spread.

Entry points that apply it: :func:`rattle.simulate_baseline`, :func:`rattle.simulation.full.simulate_full_model`
(and so :func:`rattle.simulate_full`, :func:`rattle.simulate_four_dof`), :func:`rattle.simulate_decoupled`,
:func:`rattle.solve_pair_exact`, :func:`rattle.solvers.ode.solve_pair_ode`, :func:`rattle.solve_fet`
and the initial guess of :func:`rattle.solve_fet_periodic`.
"""


from __future__ import annotations

import contextlib
import math
import os
from collections.abc import Iterator

import numpy as np
from numpy.typing import ArrayLike

from rattle.errors import ParameterError

ENV_SIZE = "RATTLE_PERTURB"


ENV_SEED = "RATTLE_PERTURB_SEED"


#: Largest accepted relative size: a perturbation is a probe of round-off, not a change of the problem.
MAX_SIZE = 1e-3


_SUSPENDED: list[bool] = []


#: Initial states :func:`perturb_state` has perturbed in this process.
_PERTURBED = [0]


@contextlib.contextmanager
def suspended() -> Iterator[None]:
    """Switch the perturbation off inside the block.

    For a study that compares several solutions of *one* initial state (a convergence study against a
    closed form, say): it perturbs that state once with :func:`perturb_state` and solves every variant
    from the same perturbed state inside this block.
    """
    _SUSPENDED.append(True)
    try:
        yield
    finally:
        _SUSPENDED.pop()


def perturbation_size() -> float:
    """The relative size set by ``RATTLE_PERTURB`` (0.0 when unset, empty, or inside :func:`suspended`).

    Raises
    ------
    ParameterError
        If the variable is not a finite number in ``[0, 1e-3]``.
    """
    raw = os.environ.get(ENV_SIZE, "").strip()
    if not raw or _SUSPENDED:
        return 0.0
    try:
        eps = float(raw)
    except ValueError:
        raise ParameterError(ENV_SIZE, raw, f"a relative size in [0, {MAX_SIZE:g}], e.g. 1e-12") from None
    if not (math.isfinite(eps) and 0.0 <= eps <= MAX_SIZE):
        raise ParameterError(ENV_SIZE, raw, f"a relative size in [0, {MAX_SIZE:g}], e.g. 1e-12")
    return eps


def _seed() -> int:
    raw = os.environ.get(ENV_SEED, "").strip()
    if not raw:
        return 0
    try:
        return int(raw)
    except ValueError:
        raise ParameterError(ENV_SEED, raw, "an integer") from None


def perturb_state(y0: ArrayLike, scale: ArrayLike) -> np.ndarray:
    """``y0`` perturbed as set by ``RATTLE_PERTURB`` (a float copy of ``y0`` when it is off).

    Parameters
    ----------
    y0 : array_like
        Initial state (any shape; units of the caller).
    scale : float or array_like
        Positive scale of each component, broadcast to ``y0``'s shape (same units): the floor of the
        perturbation of a component that is zero.

    Returns
    -------
    ndarray
        ``y0 + eps * max(|y0|, scale) * u`` with ``u`` uniform in ``[-1, 1]`` from the seed
        ``RATTLE_PERTURB_SEED``; ``y0`` unchanged (as float) when ``eps = 0``.

    Examples
    --------
    >>> with suspended():  # as when RATTLE_PERTURB is unset: unchanged
    ...     perturb_state([0.0, 1.0], 1e-4)
    array([0., 1.])
    """
    y = np.array(y0, dtype=float)
    eps = perturbation_size()
    if eps == 0.0:
        return y
    s = np.broadcast_to(np.asarray(scale, dtype=float), y.shape)
    u = np.random.default_rng(_seed()).uniform(-1.0, 1.0, size=y.shape)
    _PERTURBED[0] += 1
    return y + eps * np.maximum(np.abs(y), np.abs(s)) * u


def record() -> dict[str, float | int]:
    """The perturbation of this process: ``size`` (relative, 0.0 when off), ``seed``, and ``states``, the
    number of initial states :func:`perturb_state` has perturbed so far (the regression harness checks
    that a perturbed run really reached the simulations)."""
    with contextlib.suppress(ParameterError):
        return {"size": perturbation_size(), "seed": _seed(), "states": _PERTURBED[0]}
    return {"size": float("nan"), "seed": 0, "states": _PERTURBED[0]}


def mechanical_scale(y: ArrayLike, n_positions: int, position_floor: float = 1e-3,
                     velocity_floor: float = 0.0) -> np.ndarray:
    """Scales for :func:`perturb_state` of a state ``[positions, velocities]``.

    Every position gets ``max(max |positions|, position_floor)`` and every velocity
    ``max(max |velocities|, velocity_floor)`` (units of the state, e.g. rad and rad/s); by default a
    state at rest is perturbed in its positions only.
    """
    y = np.asarray(y, dtype=float).reshape(-1)
    pos, vel = y[:n_positions], y[n_positions:]
    s_pos = max(float(np.abs(pos).max()) if pos.size else 0.0, position_floor)
    s_vel = max(float(np.abs(vel).max()) if vel.size else 0.0, velocity_floor)
    return np.concatenate([np.full(pos.size, s_pos), np.full(vel.size, s_vel)])

