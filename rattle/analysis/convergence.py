"""Measured convergence rates: least-squares slopes of log error against log step, above round-off."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from rattle.errors import ParameterError

#: Errors at or below ``ROUNDOFF_FLOOR * eps * scale`` are left out of convergence-rate fits.  Measured on
#: the backlash study (cG/thesis k = 4, errors 1.9e-8 ... 8e-12): a relative change of 1e-14 of the initial
#: state moves errors near 1e-11 by up to 20 % (where the switches cut the elements shifts), errors above
#: 5e-11 by at most 1 %; so only errors above 1e5 eps (2.2e-11 times the solution's scale) count.
ROUNDOFF_FLOOR = 1e5


def fitted_rate(h: ArrayLike, errors: ArrayLike, scale: float = 1.0) -> tuple[float, list[bool]]:
    """Convergence rate: least-squares slope of ``log error`` against ``log h`` above the round-off floor.

    Parameters
    ----------
    h : array_like
        Element lengths (any time unit).
    errors : array_like
        Errors at those lengths (units of the solution).
    scale : float, optional
        Size of the solution (``max |y|``, same units), > 0.

    Returns
    -------
    rate : float
        The slope over the errors ``> ROUNDOFF_FLOOR * eps * scale`` (``eps`` = double-precision machine
        epsilon).
    used : list of bool
        Which points entered the fit.

    Raises
    ------
    ParameterError
        Fewer than two errors above the floor (choose larger elements).

    Examples
    --------
    >>> round(fitted_rate([0.2, 0.1, 0.05], [1.6e-3, 1e-4, 1e-18])[0], 6)  # the last point is round-off
    4.0
    """
    hh = np.asarray(h, dtype=float).reshape(-1)
    ee = np.asarray(errors, dtype=float).reshape(-1)
    if hh.shape != ee.shape or hh.size < 2 or np.any(hh <= 0.0) or not np.all(np.isfinite(ee)):
        raise ParameterError("errors", errors, "finite errors, one per element length (>= 2)")
    floor = ROUNDOFF_FLOOR * np.finfo(float).eps * max(float(scale), np.finfo(float).tiny)
    used = ee > floor
    if used.sum() < 2:
        raise ParameterError("errors", errors, f"at least two errors above the round-off floor {floor:.1e}")
    rate = float(np.polyfit(np.log(hh[used]), np.log(ee[used]), 1)[0])
    return rate, [bool(u) for u in used]

