"""The thesis's levels: the configuration its figures imply, and the studies that test it.

Zhao (2002) prints few numbers, but its figures' axes fix levels: the driving gear turns about 6 rad in 1 s
(Fig 2.13), the input shaft about 25 rad in 3 s (Fig 4.9), the pinion's speed stays within −10…20 rad/s,
and the drag that ends rattle lies between 0.15 and 0.2 N·m (Figs 5.4, 5.6–5.10).  These studies compute
our counterparts in the thesis configuration (the shipped description: no vehicle inertia, the mean torque
reacted at the output, start at rest with the clutch wound up) and, where the configuration decides a
verdict, in the sensitivity configuration (``configuration="vehicle"``: the vehicle on the output shaft).

* :func:`implied_inertia` — the chain inertia a drift from rest implies, ``J = τa / (ω · mean speed)``;
* :func:`drag_modes` — the rattle mode at the drag torques of Figs 5.6–5.10 and the drag that ends impacts;
* :func:`contact_stiffness_study` — E1 and the peak contact force against the unladen contact stiffness,
  with the plausible range of a lightly loaded steel flank.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from rattle.analysis.explorer import build_explorer, explore
from rattle.analysis.maps import explore_batch
from rattle.errors import ParameterError, RattleError
from rattle.transmission import Transmission, load_transmission, transmission_from_dict
from rattle.transmission.load import read_transmission_dict

__all__ = [
    "FIG_5_6_TO_5_10_DRAGS",
    "PLAUSIBLE_FLANK_STIFFNESS",
    "contact_stiffness_study",
    "drag_modes",
    "harmonic_acceleration_bound",
    "implied_inertia",
    "start_transient",
    "stiffness_for",
    "thesis_level",
    "transmission_with",
]

#: Drag torques of Figs 5.6–5.10 [N·m] and the mode each figure shows (Zhao 2002, §5.3).
FIG_5_6_TO_5_10_DRAGS = (0.0, 0.05, 0.10, 0.15, 0.20)

#: Plausible stiffness of a lightly loaded (rattling) steel flank [N/m]: from a crowning-dominated contact
#: length at a few newtons (about 2e7) to the ISO 6336 single-tooth-pair value of the full face (2.4e8 for
#: the 17 mm 2nd gear); see the chapter on parameters and :func:`contact_stiffness_study`.
PLAUSIBLE_FLANK_STIFFNESS = (2.0e7, 2.4e8)


def implied_inertia(torque_amplitude: float, frequency: float, angle: float, time: float) -> float:
    """Chain inertia [kg·m²] that a drift from rest implies.

    From rest, ``J θ'' = τa sin ωt`` (the mean torque reacted) gives ``θ' = τa (1 − cos ωt)/(J ω)``, so the
    chain turns at the mean speed ``τa/(J ω)``: an angle ``θ`` after ``t`` means ``J = τa t / (ω θ)``.

    Parameters
    ----------
    torque_amplitude : float
        ``τa`` [N·m].
    frequency : float
        ``ω`` [rad/s].
    angle : float
        Angle turned [rad].
    time : float
        After this time [s].

    Examples
    --------
    >>> round(implied_inertia(40.0, 38.8, 6.0, 1.0), 3)   # Fig 2.13: about 6 rad in 1 s
    0.172
    """
    return torque_amplitude * time / (frequency * angle)


def harmonic_acceleration_bound(speed_lo: float, speed_hi: float, frequency: float) -> float:
    """Largest acceleration amplitude [rad/s²] of a motion at one frequency whose speed stays in a range.

    A speed ``ω̄ + W sin ωt`` inside ``[speed_lo, speed_hi]`` has ``W <= (speed_hi − speed_lo)/2`` and an
    acceleration amplitude ``ω W``.  Applied to the speed axis of a figure, it bounds the *steady* acceleration at
    the excitation frequency that the figure's speed curve allows; anything larger must come from other
    frequencies (impacts, a start-up transient).

    Parameters
    ----------
    speed_lo, speed_hi : float
        Speed range [rad/s], ``speed_lo < speed_hi``.
    frequency : float
        ``ω`` [rad/s], > 0.

    Examples
    --------
    >>> round(harmonic_acceleration_bound(-10.0, 20.0, 38.8), 1)   # Fig 2.13's speed axis at 38.8 rad/s
    582.0
    """
    from rattle.errors import ParameterError

    if not speed_hi > speed_lo:
        raise ParameterError("speed_hi", speed_hi, f"> speed_lo = {speed_lo:g} rad/s")
    if not frequency > 0.0:
        raise ParameterError("frequency", frequency, "> 0 rad/s")
    return 0.5 * frequency * (speed_hi - speed_lo)


def start_transient(transmission: Transmission, initial: str, *, speed: int = 1, pair: int = 2,
                    t_end: float = 0.5, dt: float = 1.0e-5) -> dict[str, Any]:
    """Driving-gear acceleration of the lumped (decoupled) baseline from a given start, and its steady level.

    The baseline of ``speed`` (rigid shafts, every unladen gear lumped, eq 2.19) is integrated from the start
    ``initial`` (see :meth:`rattle.models.baseline.BaselineModel.initial_state`) for ``t_end``; the acceleration
    of the driving member of ``pair`` is compared over the whole run and over its last excitation period.

    Parameters
    ----------
    transmission : Transmission
    initial : {"windup", "rest", "equilibrium"}
    speed, pair : int
        Engaged speed and the unladen pair whose driving member is read (default the 2nd pinion of speed 1).
    t_end, dt : float
        Simulated time and output step [s].

    Returns
    -------
    dict
        ``initial``, ``configuration``, ``max_alpha`` and ``t_max_alpha`` (largest ``|θ''|`` [rad/s²] and when [s]),
        ``steady_alpha`` (largest ``|θ''|`` in the last period), ``omega_range`` [rad/s] and ``rotation`` [rad]
        (angle turned over the run).
    """
    from rattle.models.baseline import build_baseline
    from rattle.simulation.baseline import simulate_baseline

    t_end = float(t_end)
    base = build_baseline(transmission, speed)
    g = base.driver(pair)
    ex = transmission.excitation
    period = 2.0 * math.pi / ex.frequencies[int(np.argmax(ex.amplitudes))]
    if not t_end > period:
        from rattle.errors import ParameterError

        raise ParameterError("t_end", t_end, f"> one excitation period ({period:.4f} s)")
    te = np.linspace(0.0, t_end, round(t_end / dt) + 1)
    sol = simulate_baseline(base, (0.0, t_end), t_eval=te, initial=initial)
    a = sol.extras["alpha"][:, g.dof]
    w = sol.y[:, base.n_dof + g.dof]
    k = int(np.argmax(np.abs(a)))
    late = sol.t >= t_end - period
    return {"initial": initial, "configuration": transmission.configuration, "max_alpha": float(np.abs(a[k])),
            "t_max_alpha": float(sol.t[k]), "steady_alpha": float(np.max(np.abs(a[late]))),
            "omega_range": [float(w.min()), float(w.max())], "rotation": float(sol.y[-1, g.dof] - sol.y[0, g.dof])}


def transmission_with(overrides: dict[str, Any], configuration: str | None = None,
                      base: Transmission | None = None) -> Transmission:
    """The shipped description (or ``base``'s file) with dotted-key overrides, validated again."""
    src = None if base is None else base.source
    data = read_transmission_dict(src)
    for dotted, value in overrides.items():
        node = data
        *parents, leaf = dotted.split(".")
        for part in parents:
            node = node[part]
        node[leaf] = value
    return transmission_from_dict(data, source=f"{src or 'nt350.toml'} with {overrides}",
                                  configuration=configuration)


def _steady(model: Any, drags: Sequence[float], settle: int, n: int) -> list[dict[str, Any]]:
    """The explorer's indices at each drag, on the batch path (E1 integrated over the closed-form segments)."""
    rows = explore_batch(model, [{"drag_torque": float(d)} for d in drags], settle_periods=settle, n_periods=n)
    for r in rows:
        if isinstance(r, RattleError):
            raise r
    return rows


def drag_modes(transmission: Transmission | None = None, drags: Sequence[float] = FIG_5_6_TO_5_10_DRAGS, *,
               speed: int = 1, pair: int = 2, settle_periods: int = 6, n_periods: int = 24,
               bisection_steps: int = 12) -> dict[str, Any]:
    """Steady rattle mode, E1 and impacts at each drag torque, and the drag at which impacts stop.

    The explorer's fast path (harmonic drive of the linearised baseline, exact SDOF) after
    ``settle_periods`` periods, averaged over ``n_periods``, evaluated on the batch path
    (:func:`rattle.analysis.maps.explore_batch`: E1 integrated over the closed-form segments).  The drag
    that ends impacts is bisected between the last drag with impacts and the first without
    (``bisection_steps`` halvings).

    Returns
    -------
    dict
        ``drags`` [N·m], ``modes``, ``e1``, ``impacts_per_period``, ``no_impact_drag`` [N·m] (None if
        impacts never stop in the range) and ``configuration``.
    """
    tr = load_transmission() if transmission is None else transmission
    model = build_explorer(tr, speed, pair)
    kw = {"settle": settle_periods, "n": n_periods}
    rows = _steady(model, drags, **kw)
    out = {"configuration": tr.configuration, "drags": [float(d) for d in drags], "modes": [r["mode"] for r in rows],
           "e1": [r["e1"] for r in rows], "impacts_per_period": [r["impacts_per_period"] for r in rows]}
    hit = [r["impacts_per_period"] > 0 for r in rows]
    stop = None
    if hit[0] and not all(hit):
        j = hit.index(False)
        lo, hi = float(drags[j - 1]), float(drags[j])
        for _ in range(bisection_steps):
            mid = 0.5 * (lo + hi)
            if _steady(model, [mid], **kw)[0]["impacts_per_period"] > 0:
                lo = mid
            else:
                hi = mid
        stop = 0.5 * (lo + hi)
    out["no_impact_drag"] = stop
    return out


def contact_stiffness_study(stiffnesses: Sequence[float] = tuple(np.geomspace(1e6, 3e8, 8)), *,
                            speed: int = 1, pairs: Sequence[int] = (2, 3, 4, 5), settle_periods: int = 6,
                            n_periods: int = 24, samples_per_period: int = 4096) -> dict[str, Any]:
    """E1, peak contact force and mode of each pair against the unladen contact stiffness (thesis config).

    ``mesh.unladen_mean_stiffness`` is set to each value for every unladen pair (the contact damping
    ``c = 2ζ√(k m_e)`` follows), and the steady response is computed on the explorer's fast path.

    Returns
    -------
    dict
        ``k`` [N/m]; per pair ``e1``, ``max_force_N``, ``modes``; the fitted exponents of E1 and of the
        peak force against k (log-log slope), and ``plausible`` (:data:`PLAUSIBLE_FLANK_STIFFNESS`).
    """
    ks = [float(k) for k in stiffnesses]
    per_pair: dict[str, dict[str, list[Any]]] = {str(p): {"e1": [], "max_force_N": [], "modes": []} for p in pairs}
    for k in ks:
        tr = transmission_with({"mesh.unladen_mean_stiffness": k})
        for p in pairs:
            r = explore(build_explorer(tr, speed, p), settle_periods=settle_periods, n_periods=n_periods,
                        samples_per_period=samples_per_period)
            row = per_pair[str(p)]
            row["e1"].append(r.e1)
            row["max_force_N"].append(r.max_force)
            row["modes"].append(r.mode)
    lk = np.log(ks)
    slopes = {p: {"e1": float(np.polyfit(lk, np.log(v["e1"]), 1)[0]),
                  "max_force": float(np.polyfit(lk, np.log(v["max_force_N"]), 1)[0])}
              for p, v in per_pair.items() if len(ks) > 1 and min(v["e1"]) > 0}
    return {"k": ks, "pairs": per_pair, "slopes": slopes, "plausible": list(PLAUSIBLE_FLANK_STIFFNESS)}


def stiffness_for(target: float, ks: Sequence[float], values: Sequence[float]) -> float:
    """The stiffness [N/m] at which a power law fitted to ``values(ks)`` reaches ``target`` (log-log).

    Examples
    --------
    >>> round(stiffness_for(4.0, [1.0, 100.0], [1.0, 10.0]), 6)   # values = sqrt(k)
    16.0
    """
    if len(ks) != len(values) or len(ks) < 2 or min(ks) <= 0 or min(values) <= 0 or target <= 0:
        raise ParameterError("ks, values, target", (len(ks), len(values), target),
                             "two or more positive (k, value) pairs and a positive target")
    slope, icpt = np.polyfit(np.log(ks), np.log(values), 1)
    return float(math.exp((math.log(target) - icpt) / slope))


def thesis_level(item: str, key: str) -> dict[str, Any]:
    """One reading of ``rattle/data/thesis_levels.toml`` (a tick, axis span or printed number of the thesis).

    Examples
    --------
    >>> thesis_level("Fig 4.9/4.10", "theta_p2_max")["value"]
    25.0
    """
    import tomllib
    from importlib import resources

    text = resources.files("rattle.data").joinpath("thesis_levels.toml").read_text(encoding="utf-8")
    for lv in tomllib.loads(text)["level"]:
        if lv["item"] == item and lv["key"] == key:
            return lv
    raise ParameterError("thesis level", f"{item}:{key}", "an (item, key) of rattle/data/thesis_levels.toml")
