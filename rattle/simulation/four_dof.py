"""The 4-DOF illustration model of Zhao (2002), Fig 2.11: speed 1, rigid shafts, rattle pair 2, by the
full coupled integration or the decoupled pipeline (:mod:`rattle.simulation.decoupled`)."""

from __future__ import annotations

from typing import Any

from numpy.typing import ArrayLike

from rattle._validate import check_choice
from rattle.simulation.decoupled import simulate_decoupled
from rattle.simulation.full import simulate_full
from rattle.solution import Solution
from rattle.transmission.spec import Transmission

__all__ = ["simulate_four_dof"]


def simulate_four_dof(
    transmission: Transmission,
    variant: str = "full",
    t_span: tuple[float, float] = (0.0, 1.0),
    t_eval: ArrayLike | None = None,
    **kwargs: Any,
) -> Solution:
    """The 4-DOF illustration model of Zhao (2002), Fig 2.11 / eqs 2.12-2.21.

    Speed 1, rigid shafts, rattle pair 2 (driven by its pinion on the input shaft) with its own DOF;
    DOFs: engine/flywheel, input shaft, output shaft, loose 2nd gear.  The other unladen gears
    (pairs 3-5) are lumped onto the output shaft (eq 2.19), as in the baseline.

    Parameters
    ----------
    transmission : Transmission
        Validated description.
    variant : {"full", "decoupled"}
        Coupled integration (eq 2.12) or baseline-then-SDOF (eqs 2.20-2.21): the decoupled pipeline with the
        sampled drive, laid out like the full model by
        :func:`rattle.simulation.decoupled.simulate_decoupled`.
    t_span, t_eval
        Interval and output times [s].
    **kwargs
        Passed to :func:`rattle.simulation.full.simulate_full_model` or
        :func:`rattle.simulation.decoupled.simulate_decoupled` (e.g. ``method="exact"`` for the decoupled SDOF).

    Returns
    -------
    Solution
        ``y = [theta_1, theta_2, theta_3, theta_4, theta'_1, ..., theta'_4]`` in the thesis's numbering.
    """
    check_choice("variant", variant, ("full", "decoupled"))
    if variant == "full":
        return simulate_full(transmission, 1, (2,), t_span, t_eval, shafts="rigid", **kwargs)
    return simulate_decoupled(transmission, 1, (2,), t_span, t_eval, shafts="rigid", **kwargs)
