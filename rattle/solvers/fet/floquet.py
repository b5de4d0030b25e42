"""Floquet multipliers of periodic orbits: monodromy products, saltation matrices, Liouville check.

For a ``T``-periodic orbit of ``y' = F(t, y)`` the monodromy ``Φ = ∂y(T)/∂y(0)`` maps a
perturbation once round the orbit; its eigenvalues are the Floquet multipliers and the
orbit is asymptotically stable when all of them lie inside the unit circle.  A time
finite element gives Φ as the ordered product of its element transfer matrices
(Zhao 2002, §1.3: the transition matrix is a by-product of the FET solution).

Where the vector field jumps across a switching surface ``h(y) = 0`` (the contact-only
damping of eq 2.11 makes the contact force jump by ``c q'`` when contact starts or
ends) the product needs a saltation matrix at each crossing (Leine & Nijmeijer 2004):

.. math::

    S = I + \\frac{(F^+ - F^-)\\,n^T}{n^T F^-},\\qquad n = \\nabla h.

Liouville's formula gives an independent check, ``det Φ = exp(∫_0^T tr ∂F/∂y dt)``
(saltation matrices of this type have unit determinant when ``F`` jumps only in the
velocity equation).

References
----------
Leine, R. I., Nijmeijer, H. (2004), *Dynamics and Bifurcations of Non-Smooth
Mechanical Systems*, Springer, ch. 7.
"""


from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from typing import Any

import numpy as np

from rattle.errors import ParameterError


def saltation_matrix(f_minus: np.ndarray, f_plus: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """Saltation matrix ``I + (F⁺ − F⁻) nᵀ / (nᵀ F⁻)`` of a transversal crossing.

    Parameters
    ----------
    f_minus, f_plus : ndarray, shape (n,)
        Vector field just before and just after the crossing (units of ``y``/s).
    normal : ndarray, shape (n,)
        Gradient of the switching function at the crossing.

    Returns
    -------
    ndarray, shape (n, n)

    Raises
    ------
    ParameterError
        If the crossing is not transversal (``nᵀF⁻ = 0``: grazing).
    """
    fm, fp, nv = (np.asarray(a, dtype=float).ravel() for a in (f_minus, f_plus, normal))
    den = float(nv @ fm)
    if den == 0.0 or not np.isfinite(den):
        raise ParameterError("f_minus", f_minus, "a transversal crossing (normal · F⁻ != 0); grazing has no saltation")
    return np.eye(fm.size) + np.outer(fp - fm, nv) / den


def backlash_saltation(entered: bool, damping: float, mass: float = 1.0, momentum: bool = False) -> np.ndarray:
    """Saltation matrix of a backlash switch ``q = ±b`` with contact-only damping (eq 2.11).

    At the switch the spring force is zero and the damping force ``c q'`` appears
    (entering) or disappears (leaving), so with the state ``(q, q')``::

        S = [[1, 0], [∓c/m, 1]]   (− entering, + leaving)

    Parameters
    ----------
    entered : bool
        True when contact begins.
    damping : float
        Contact damping ``c`` [N·s/m].
    mass : float, optional
        Mass ``m`` [kg].
    momentum : bool, optional
        Use the state ``(q, p = m q')`` instead; then ``S21 = ∓c``.

    Returns
    -------
    ndarray, shape (2, 2)

    Examples
    --------
    >>> backlash_saltation(True, damping=0.2).tolist()
    [[1.0, 0.0], [-0.2, 1.0]]
    """
    sigma = -damping if entered else damping
    if not momentum:
        sigma = sigma / mass
    return np.array([[1.0, 0.0], [sigma, 1.0]])


def monodromy_product(factors: Iterable[np.ndarray]) -> np.ndarray:
    """Ordered product ``Φ = F_N ⋯ F_2 F_1`` of transfer (and saltation) matrices given first to last."""
    phi = None
    for f in factors:
        f = np.asarray(f, dtype=float)
        phi = f.copy() if phi is None else f @ phi
    if phi is None:
        raise ParameterError("factors", factors, "at least one matrix")
    return phi


def multipliers(monodromy: np.ndarray) -> np.ndarray:
    """Floquet multipliers (eigenvalues of the monodromy), sorted by decreasing modulus.
    Examples
    --------
    >>> multipliers(np.diag([0.5, -2.0])).tolist()
    [-2.0, 0.5]
    """
    mu = np.linalg.eigvals(np.asarray(monodromy, dtype=float))
    return mu[np.argsort(-np.abs(mu), kind="stable")]


def liouville_determinant(trace_integral: float) -> float:
    """``exp(∫ tr(∂F/∂y) dt)``: what ``det Φ`` must equal (e.g. ``exp(−c T / m)`` for a damped oscillator)."""
    return float(np.exp(trace_integral))


def contact_time(events: Sequence[Any], t0: float, t1: float, in_contact_at_start: bool) -> float:
    """Total time in contact on ``[t0, t1]`` from a time-ordered list of contact events [s].

    Parameters
    ----------
    events : sequence of ContactEvent
        Switches in ``[t0, t1]`` (``entered`` True when contact begins).
    t0, t1 : float
        Interval [s].
    in_contact_at_start : bool
        Whether the pair is in contact at ``t0``.

    Returns
    -------
    float
        Time spent in contact [s]; with contact-only damping ``c`` the Liouville
        determinant of the monodromy is ``exp(-c/m · contact_time)``.
    """
    total, start = 0.0, (t0 if in_contact_at_start else None)
    for e in events:
        if e.entered:
            start = e.t
        elif start is not None:
            total += e.t - start
            start = None
    if start is not None:
        total += t1 - start
    return total


def finite_difference_monodromy(flow: Callable[[np.ndarray], np.ndarray], y0: np.ndarray,
                                delta: float | Sequence[float] = 1e-6) -> np.ndarray:
    """Monodromy ``∂flow/∂y0`` by central differences (an independent reference for FET multipliers).

    Parameters
    ----------
    flow : callable
        ``y0 -> y(T)``, e.g. one period of the exact piecewise solver.
    y0 : ndarray, shape (n,)
        Point on the periodic orbit.
    delta : float or sequence of float, optional
        Perturbation of each component (units of ``y``).

    Returns
    -------
    ndarray, shape (n, n)
    """
    y0 = np.asarray(y0, dtype=float)
    d = np.broadcast_to(np.asarray(delta, dtype=float), y0.shape)
    cols = []
    for j in range(y0.size):
        e = np.zeros_like(y0)
        e[j] = d[j]
        cols.append((np.asarray(flow(y0 + e)) - np.asarray(flow(y0 - e))) / (2 * d[j]))
    return np.column_stack(cols)

