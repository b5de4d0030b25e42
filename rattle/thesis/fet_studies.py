"""The FET studies of the book's chapter 3: model problems, convergence studies, energy histories."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from rattle._validate import check_choice
from rattle.analysis.convergence import fitted_rate
from rattle.perturb import perturb_state, suspended
from rattle.solvers.fet.solve import solve_fet, solve_fet_periodic
from rattle.solvers.fet.systems import BacklashOscillator, LinearSystem, Problem

# ======================================================== verification problems (closed forms)
#: Canonical problems of :func:`convergence_study` (nondimensional; see its docstring).
STUDY_CASES = ("linear_ivp", "linear_periodic", "backlash_aligned", "backlash_fixed")


_LIN = {"m": 1.0, "c": 0.1, "k": 1.0, "F0": 0.2, "F": 0.5, "w": 0.7, "t1": 20.0, "y0": (1.0, 0.0)}


_RAT = {"zeta": 0.1, "Fm": 0.05, "Fa": 0.2, "Omega": 0.5}


def _linear_exact(t: np.ndarray, y0: tuple[float, float] | None) -> np.ndarray:
    """Closed form of ``m x'' + c x' + k x = F0 + F cos wt`` (transient when ``y0`` is given)."""
    m, c, k, F0, F, w = (_LIN[s] for s in ("m", "c", "k", "F0", "F", "w"))
    D = (k - m * w * w) ** 2 + (c * w) ** 2
    Xc, Xs = F * (k - m * w * w) / D, F * c * w / D
    x = F0 / k + Xc * np.cos(w * t) + Xs * np.sin(w * t)
    v = -Xc * w * np.sin(w * t) + Xs * w * np.cos(w * t)
    if y0 is not None:
        wn, z = math.sqrt(k / m), c / (2 * math.sqrt(k * m))
        wd = wn * math.sqrt(1 - z * z)
        a = y0[0] - (F0 / k + Xc)
        b = (y0[1] - Xs * w + z * wn * a) / wd
        e, cs, sn = np.exp(-z * wn * t), np.cos(wd * t), np.sin(wd * t)
        x = x + e * (a * cs + b * sn)
        v = v + e * (-z * wn * (a * cs + b * sn) + wd * (-a * sn + b * cs))
    return np.column_stack([x, v])


def study_system(case: str) -> tuple[Any, dict[str, float]]:
    """The model of a :data:`STUDY_CASES` problem and its parameters.

    ``linear_*``: ``x'' + 0.1 x' + x = 0.2 + 0.5 cos 0.7t`` (ζ = 0.05); IVP on [0, 20] from
    ``(1, 0)``, or the periodic steady state.  ``backlash_*``: the nondimensional rattle oscillator
    ``x'' + f_n(x, x') = 0.05 + 0.2 cos 0.5t`` with ``b = 1``, contact stiffness 1 and contact-only
    damping ζ = 0.1 (eq 2.11), over two forcing periods from rest.
    """
    check_choice("case", case, STUDY_CASES)
    if case.startswith("linear"):
        sysm = LinearSystem(_LIN["m"], _LIN["c"], _LIN["k"],
                            forcing=lambda t: _LIN["F0"] + _LIN["F"] * np.cos(_LIN["w"] * t))
        return sysm, dict(_LIN)
    from rattle.components.drives import HarmonicDrive
    from rattle.models.pair import RattlePair

    pair = RattlePair(1.0, 1.0, 1.0, stiffness=1.0, half_backlash=1.0, damping_coefficient=2 * _RAT["zeta"])
    drive = HarmonicDrive([_RAT["Fa"]], [_RAT["Omega"]], phases=[math.pi / 2], offset=_RAT["Fm"])
    return BacklashOscillator.from_pair(pair, drive), {**_RAT, "pair": pair, "drive": drive}


def convergence_study(case: str, form: str, order: int, sizes: ArrayLike, **kwargs: Any) -> dict[str, Any]:
    """Nodal error against the closed form for a sequence of element sizes, and the measured order.

    Parameters
    ----------
    case : str
        One of :data:`STUDY_CASES` (see :func:`study_system`).
    form : {"thesis", "cg"}
        Formulation.
    order : int
        Element order 1..4.
    sizes : array_like
        Number of elements (``linear_*``) or element lengths ``h`` [time units] (``backlash_*``).
    **kwargs
        Passed to :func:`solve_fet` (e.g. ``momentum="condensed"``; IVP cases only).

    Returns
    -------
    dict
        ``h`` (element lengths), ``error`` (max nodal error in ``(x, x')``, nondimensional),
        ``rate`` (least-squares slope of log error against log h over the errors above the round-off
        floor, see :func:`fitted_rate`), ``fitted`` (which sizes entered the fit) and ``switches``.

    Examples
    --------
    >>> round(convergence_study("linear_ivp", "cg", 2, [40, 80])["rate"], 1)
    4.0
    """
    sysm, par = study_system(case)
    sizes = np.asarray(sizes, dtype=float)
    hs, errs, sw, peak = [], [], [], 0.0
    # RATTLE_PERTURB (rattle.perturb) moves the study's initial state once; every solve and its reference
    # then start from that same state, so the errors measure the discretisation only
    scale = Problem(sysm).state_scale()
    with suspended():
        if case == "linear_ivp":
            y0 = perturb_state(par["y0"], scale)
            for ne in sizes.astype(int):
                sol = solve_fet(sysm, (0.0, par["t1"]), y0, form=form, order=order, n_elements=int(ne),
                                mesh="fixed", **kwargs)
                errs.append(float(np.abs(sol.y - _linear_exact(sol.t, y0)).max()))
                hs.append(par["t1"] / ne)
                sw.append(0)
                peak = max(peak, float(np.abs(sol.y).max()))
        elif case == "linear_periodic":
            T = 2 * math.pi / par["w"]
            for ne in sizes.astype(int):
                sol = solve_fet_periodic(sysm, T, form=form, order=order, n_elements=int(ne))
                errs.append(float(np.abs(sol.y - _linear_exact(sol.t, None)).max()))
                hs.append(T / ne)
                sw.append(0)
                peak = max(peak, float(np.abs(sol.y).max()))
        else:
            from rattle.solvers.exact import solve_pair_exact

            t1 = 2 * 2 * math.pi / par["Omega"]
            y0 = perturb_state((0.0, 0.0), scale)
            ex = solve_pair_exact(par["pair"], par["drive"], (0.0, t1), tuple(y0))
            mesh = "aligned" if case == "backlash_aligned" else "fixed"
            for hh in sizes:
                sol = solve_fet(sysm, (0.0, t1), y0, form=form, order=order, h=float(hh), mesh=mesh, **kwargs)
                errs.append(float(np.abs(sol.y[-1] - ex.y[-1]).max()))
                hs.append(float(hh))
                sw.append(sol.n_switches)
            peak = float(np.abs(ex.y).max())
    rate, used = fitted_rate(hs, errs, peak)
    return {"h": hs, "error": errs, "rate": rate, "switches": sw, "fitted": used}


def energy_history(form: str, order: int, n_steps: int, omega_h: float = 0.5) -> np.ndarray:
    """Relative energy error ``|E_n/E_0 − 1|`` of the undamped oscillator ``x'' + x = 0`` from ``(1, 0)``.

    Parameters
    ----------
    form : {"thesis", "cg"}
        Formulation.
    order : int
        Element order 1..4.
    n_steps : int
        Number of elements.
    omega_h : float, optional
        ``ω h`` [-].

    Returns
    -------
    ndarray, shape (n_steps + 1,)
    """
    sol = solve_fet(LinearSystem(1.0, 0.0, 1.0), (0.0, n_steps * omega_h), (1.0, 0.0), form=form, order=order,
                    h=omega_h)
    E = 0.5 * (sol.y[:, 0] ** 2 + sol.y[:, 1] ** 2)
    return np.abs(E / E[0] - 1.0)

