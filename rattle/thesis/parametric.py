"""Chapter 5 of Zhao (2002), parametric studies of the reconstructed NT350: the studies behind
``notebooks/ch5_parametric`` (rattle modes, §5.2; drag torque and backlash, §5.4).

Study functions return plain records; ``record_*`` functions store their regression quantities, ledger rows and
prose values through a :class:`rattle.thesis.chapter.Chapter`.  The figures are in
:mod:`rattle.thesis.figures_parametric`.
"""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np

from rattle.solvers.exact import solve_pair_exact
from rattle.thesis.nt350 import PERIOD, baseline_drive

# ============================================================================ chapter 5: parametric studies
# Zhao (2002), ch. 5, on the same first-speed pair 2: rattle modes (§5.2), drag torque and backlash (§5.4).
# The cases run on the explorer's fast path (rattle.analysis.explorer): the linear baseline's steady response at
# the cruise point drives the exact piecewise solution, and E1 is averaged over whole periods after settling.

#: Drag torques of the thesis's Figs 5.6-5.10 [N·m].
THESIS_DRAGS = (0.0, 0.05, 0.10, 0.15, 0.20)
#: The mode each of Figs 5.6-5.10 shows, in our classes (Zhao 2002, §5.4): rattle on both flanks at 0, 0.05 and
#: 0.10 N·m (force ticks of both signs at 0.10), drive side only at 0.15, no separation at 0.20 (the last two
#: inferred from the text's progression, see thesis_levels.toml).
THESIS_MODES = ("double-sided", "double-sided", "double-sided", "single-sided", "no impact")
#: Mode order along a drag sweep: rattle on both flanks, on the drive flank only, no impact.
MODE_ORDER = {"double-sided": 0, "irregular": 0, "single-sided": 1, "no impact": 2}
#: Relative scatter of an averaged E1 of a chaotic response, allowed before a rise counts [-].
E1_SCATTER = 0.05


def _keep(r) -> dict[str, Any]:
    return {"e1": r.e1, "mode": r.mode, "drive": r.n_drive, "coast": r.n_coast,
            "impacts_per_period": r.impacts_per_period}


def batch_sweep(common: dict[str, Any], name: str, values: Any, fixed: dict[str, Any] | None = None) -> list[Any]:
    """:func:`rattle.analysis.sweep.sweep` of the explorer over one parameter, on the batch path.

    The same model and window as ``explore(**common, name=value, **fixed)`` for each value, evaluated by
    :func:`rattle.analysis.maps.explore_batch` in one compiled pass (E1 integrated over the closed-form
    segments, so without the sampling error of ``explore``'s grid; the same impacts and modes).  Returns
    :class:`~rattle.analysis.sweep.SweepRow` with the values of ``_keep`` (e1, mode, drive, coast,
    impacts_per_period); a failing point is a ``"failed"`` row.
    """
    from rattle.analysis.maps import explore_batch
    from rattle.analysis.sweep import SweepRow
    from rattle.errors import RattleError

    settings = [{**(fixed or {}), name: float(v)} for v in values]
    res = explore_batch(common["model"], settings, settle_periods=common["settle_periods"],
                        n_periods=common["n_periods"])
    rows = []
    for st, r in zip(settings, res, strict=True):
        if isinstance(r, RattleError):
            rows.append(SweepRow({name: st[name]}, status="failed", message=f"{type(r).__name__}: {r}"))
        else:
            rows.append(SweepRow({name: st[name]}, {"e1": r["e1"], "mode": r["mode"], "drive": r["n_drive"],
                                                   "coast": r["n_coast"],
                                                   "impacts_per_period": r["impacts_per_period"]}))
    return rows


def explorer_setting(settle_periods: int, n_periods: int, samples_per_period: int,
                     transmission=None) -> dict[str, Any]:
    """The common keyword arguments of the chapter's :func:`rattle.analysis.explorer.explore` calls (speed 1,
    pair 2; ``transmission`` default: the shipped thesis configuration)."""
    from rattle.analysis.explorer import build_explorer

    return {"model": build_explorer(transmission), "settle_periods": settle_periods, "n_periods": n_periods,
            "samples_per_period": samples_per_period}


def rattle_modes(common: dict[str, Any], single_drag: float = 0.15, n_start: int = 8) -> dict[str, Any]:
    """Figs 5.1-5.3: the settled modes at zero and at a drag that leaves the drive flank only (Fig 5.9's), and
    the per-period modes of a start from rest.

    The start from rest uses the chapter's one baseline drive (:func:`rattle.thesis.nt350.baseline_drive`: the
    steady response of the configuration's linearised baseline at the pinion), from a centred gap at rest.
    """
    from rattle.analysis.explorer import explore
    from rattle.analysis.modes import classify_by_period

    runs = {"double-sided (drag 0)": explore(**common, drag_torque=0.0),
            f"single-sided (drag {single_drag:g} N m)": explore(**common, drag_torque=single_drag)}
    pair, drive = baseline_drive(common["model"].transmission)
    t_end = n_start * PERIOD
    start = solve_pair_exact(pair, drive, (0.0, t_end), t_eval=np.linspace(0.0, t_end, n_start * 2048 + 1))
    per_period = classify_by_period(start, period=PERIOD)
    double, single = runs.values()
    numbers = {"drag0": double.mode, "drag_single": single.mode, "single_drag_Nm": single_drag,
               "from_rest_per_period": list(per_period.labels),
               "settled_from": per_period.settled_from}
    return {"runs": runs, "start": start, "per_period": per_period, "backlash": common["model"].defaults["backlash"],
            "numbers": numbers, "q_max": float(np.max(np.abs(double.q))),
            "drive_amplitude": float(np.max(drive.amplitudes))}


def record_modes(ch, m: dict[str, Any]) -> None:
    """Regression record ``modes``, ledger rows of Figs 5.1-5.3 and prose values."""
    ch.add("modes", m["numbers"])
    double, single = m["runs"].values()
    labels = m["per_period"].labels
    ch.glue_many({"double_mode": double.mode, "single_mode": single.mode, "settled": m["per_period"].settled_from,
                  "first": ", ".join(labels[:3])}, None, "md_")
    ch.glue("md_double_ipp", double.impacts_per_period, ".1f")
    ch.glue("md_drive", m["drive_amplitude"], ".0f")
    ch.glue("md_single_drag", single.params["drag_torque"], ".2f")
    ch.glue_many({"double_e1": double.e1, "single_e1": single.e1}, ".0f", "md_")
    ch.result("Fig 5.1", ours=m["q_max"], fmt=".3g", glue="md_qmax",
              computed="speed-1 pair-2 rattle, drag 0, classified from the impact sequence",
              test="classified double-sided; the peak |q| is compared with the axis of the thesis's figure",
              holds=double.mode == "double-sided",
              ours_text=f"{double.mode}; {double.impacts_per_period:.1f} impacts per period; peak |q| "
                        f"{m['q_max']:.3g} m")
    ch.result("Fig 5.2", ours=single.e1, fmt=".0f", glue="md_single",
              computed="the same with a small drag torque",
              test="single-sided on the drive flank with a lower E1 than at zero drag",
              holds=single.mode == "single-sided" and single.n_coast == 0 and single.e1 < double.e1,
              ours_text=(f"{single.mode} (drive {single.n_drive}, coast {single.n_coast}); E1 {single.e1:.0f} vs "
                         f"{double.e1:.0f} at drag 0"))
    ch.result("Fig 5.3", ours=m["per_period"].settled_from, glue="md_start",
              computed="start from rest, modes per excitation period",
              test="the first period irregular, then a settled mode",
              holds=labels[0] == "irregular" and m["per_period"].settled_from is not None,
              ours_text=f"first periods: {', '.join(labels[:3])}; settled from period {m['per_period'].settled_from}")


def drag_backlash_sweeps(common: dict[str, Any], n_drag: int, n_back: int,
                         vehicle: dict[str, Any] | None = None) -> dict[str, Any]:
    """Figs 5.4/5.5: E1 over drag 0-0.2 N·m at backlash 90/100/110 %, and over backlash 90-110 % at zero drag.

    Every curve is one :func:`batch_sweep` (E1 integrated over the closed-form segments).

    The drag grid has ``n_drag`` uniform points over 0-0.2 N·m, the range of Fig 5.4.  With ``vehicle`` (the
    explorer setting of the vehicle configuration) the 100 % curve is also computed there (``drag_vehicle``).
    """
    b0 = common["model"].defaults["backlash"]
    drags = np.linspace(0.0, 0.2, n_drag)
    backs = {"90 %": 0.9 * b0, "100 %": b0, "110 %": 1.1 * b0}
    drag_rows = {k: batch_sweep(common, "drag_torque", drags, {"backlash": b}) for k, b in backs.items()}
    back_grid = np.linspace(0.9, 1.1, n_back) * b0
    back_rows = batch_sweep(common, "backlash", back_grid, {"drag_torque": 0.0})
    failed = [r for rows in (*drag_rows.values(), back_rows) for r in rows if r.status != "ok"]
    col = {k: np.array([r.values[k] for r in drag_rows["100 %"]]) for k in ("e1", "coast", "drive")}
    e1_nom, coast_nom = col["e1"], col["coast"]
    stop = next((float(d) for d, c, dr in zip(drags, coast_nom, col["drive"], strict=True) if c == 0 and dr == 0), None)
    no_coast = next((float(d) for d, c in zip(drags, coast_nom, strict=True) if c == 0), None)
    monotone = bool(np.all(np.diff(e1_nom) <= E1_SCATTER * e1_nom[:-1]))
    e1_back = np.array([r.values["e1"] for r in back_rows])
    i_min = int(np.argmin(e1_back))
    drag_effect, back_effect = float(e1_nom.max() / e1_nom.min()), float(e1_back.max() / e1_back.min())
    rises = [(float(drags[i + 1]), float(e1_nom[i + 1] / e1_nom[i])) for i in range(len(drags) - 1)
             if e1_nom[i + 1] > (1 + E1_SCATTER) * e1_nom[i]]
    veh, mono_veh = None, None
    if vehicle is not None:
        veh = [r.values["e1"] for r in batch_sweep(vehicle, "drag_torque", drags)]
        mono_veh = bool(np.all(np.diff(veh) <= E1_SCATTER * np.asarray(veh[:-1])))
    drag = {"drag_Nm": drags, "e1_100": e1_nom, "e1_90": [r.values["e1"] for r in drag_rows["90 %"]],
            "e1_110": [r.values["e1"] for r in drag_rows["110 %"]], "coast_100": coast_nom,
            "drag_no_coast_Nm": no_coast, "drag_no_impact_Nm": stop, "monotone": monotone, "failed": len(failed),
            "e1_vehicle": veh, "monotone_vehicle": mono_veh}
    d_back = np.diff(e1_back)
    back = {"backlash_pct": back_grid / b0 * 100, "e1": e1_back, "argmin_pct": float(back_grid[i_min] / b0 * 100),
            "effect_ratio": back_effect, "drag_effect_ratio": drag_effect,
            "monotonic": bool(np.all(d_back >= 0) or np.all(d_back <= 0))}
    return {"drags": drags, "drag_rows": drag_rows, "back_grid": back_grid, "back_rows": back_rows, "b0": b0,
            "drag": drag, "backlash": back, "rises": rises, "n_cases": sum(len(v) for v in drag_rows.values())
            + len(back_rows), "fine_modes": [r.values["mode"] for r in drag_rows["100 %"]]}


def five_drags(settings: dict[str, dict[str, Any]], bisection_steps: int = 12) -> dict[str, Any]:
    """Figs 5.6-5.10: mode, E1 and impacts at the thesis's five drag torques, and the bisected drag that ends
    impacts (:func:`rattle.thesis.levels.drag_modes`), in each configuration of ``settings`` (name -> explorer
    setting).  Returns ``{name: drag_modes record}`` and, per name, the five explorer results (``runs``).
    """
    from rattle.analysis.explorer import explore
    from rattle.thesis.levels import drag_modes

    out: dict[str, Any] = {"records": {}, "runs": {}}
    for name, c in settings.items():
        m = c["model"]
        out["records"][name] = drag_modes(m.transmission, THESIS_DRAGS, speed=m.speed, pair=m.pair,
                                          settle_periods=c["settle_periods"], n_periods=c["n_periods"],
                                          bisection_steps=bisection_steps)
        out["runs"][name] = [explore(**c, drag_torque=d) for d in THESIS_DRAGS]
    return out


def _rattles(mode: str) -> str:
    return "double-sided" if mode == "irregular" else mode  # impacts on both flanks either way


def record_sweeps(ch, s: dict[str, Any], five: dict[str, Any]) -> None:
    """Regression records ``drag_sweep``, ``backlash_sweep``, ``five_drags``; ledger rows of Figs 5.4-5.10 in
    each configuration; the five-drag table."""
    d, bk = s["drag"], s["backlash"]
    ch.add("drag_sweep", d)
    ch.add("backlash_sweep", bk)
    recs = five["records"]
    ch.add("five_drags", {k: {kk: v[kk] for kk in ("modes", "e1", "impacts_per_period", "no_impact_drag")}
                          for k, v in recs.items()})
    e1_nom = d["e1_100"]
    no_coast = d["drag_no_coast_Nm"]
    ch.glue_many({"cases": s["n_cases"], "failed": d["failed"], "no_coast": no_coast,
                  "monotone": d["monotone"]}, None, "sw_")
    ch.glue("sw_rises", ", ".join(f"{dd:.3f} N·m (x{f:.2f})" for dd, f in s["rises"]) or "none")
    ch.glue("sw_back_effect", bk["effect_ratio"], ".2f")
    ch.glue("sw_drag_effect", bk["drag_effect_ratio"], ".0f")
    ch.glue("sw_e1_0", float(e1_nom[0]), ".1f")
    ch.glue("sw_e1_end", float(e1_nom[-1]), ".2f")
    names = list(recs)
    for name in names:
        stop = recs[name]["no_impact_drag"]
        ch.glue(f"sw_stop_{name}", stop, ".3f")
        cfg = "" if name == names[0] else f" ({name} configuration, sensitivity)"
        ch.result("Fig 5.4", ours=stop, fmt=".3f", glue=f"sw_stop54_{name}", level="stop_drag",
                  computed=(f"drag that ends impacts of speed-1 pair 2, bisected between the drags of Figs 5.6-5.10"
                            f"{cfg}; E1 over drag 0-0.2 N m ({len(s['drags'])} points) at backlash 90/100/110 %"),
                  test=(f"impacts stop within 0-0.2 N m and E1 is non-increasing in drag within {E1_SCATTER:.0%} "
                        "(partly: impacts stop); the drag is compared with 0.15-0.2 N m"),
                  holds=stop is not None and bool(d["monotone"] if name == names[0] else d["monotone_vehicle"]),
                  partly=stop is not None,
                  ours_text=(f"impacts stop at {stop:.3f} N m" if stop is not None else "impacts never stop")
                  + (f"; E1 {e1_nom[0]:.1f} -> {e1_nom[-1]:.2f}" if name == names[0] else ""))
    ch.result("Fig 5.5", ours=bk["argmin_pct"], fmt=".0f", glue="sw_argmin",
              computed=f"E1 over backlash 90-110 % at zero drag ({len(s['back_grid'])} points)",
              test="E1 not monotonic in backlash and a smaller effect than drag; the minimum is compared with 100 %",
              holds=(not bk["monotonic"]) and bk["effect_ratio"] < bk["drag_effect_ratio"],
              ours_text=(f"minimum at {bk['argmin_pct']:.0f} %; max/min {bk['effect_ratio']:.2f} "
                         f"(drag: {bk['drag_effect_ratio']:.0f}); monotonic: {bk['monotonic']}"))
    fine = s["fine_modes"]
    progress = all(MODE_ORDER[a] <= MODE_ORDER[b] for a, b in itertools.pairwise(fine))
    rows = []
    for i, dr in enumerate(THESIS_DRAGS):
        cells = [f"{dr:.2f}", f"5.{6 + i}", THESIS_MODES[i]]
        for name in names:
            r = recs[name]
            cells.append(f"{r['modes'][i]} ({r['e1'][i]:.2f}; {r['impacts_per_period'][i]:.1f})")
        rows.append("| " + " | ".join(cells) + " |")
    head = ("| drag [N·m] | Zhao (2002) Fig | thesis's mode | "
            + " | ".join(f"{n} configuration: mode (E1; impacts per period)" for n in names)
            + " |\n|---|---|---|" + "---|" * len(names) + "\n")
    ch.markdown("five_table", head + "\n".join(rows))
    for name in names:
        modes = recs[name]["modes"]
        match = [_rattles(a) == b for a, b in zip(modes, THESIS_MODES, strict=True)]
        ch.glue(f"sw_five_{name}", ", ".join(modes))
        ch.glue(f"sw_match_{name}", sum(match))
        cfg = "" if name == names[0] else f" ({name} configuration, sensitivity)"
        ch.result("Fig 5.6-5.10", ours=recs[name]["no_impact_drag"], fmt=".3f", glue=f"sw_five_row_{name}",
                  computed=f"steady modes of speed-1 pair 2 at drag 0, 0.05, 0.10, 0.15, 0.20 N m{cfg}",
                  test=("the mode at each of the five drags is the thesis's (both flanks, both, both, drive side, "
                        "none); partly: modes progress double-sided -> single-sided -> no impact on the fine grid"),
                  holds=all(match),
                  partly=name == names[0] and progress and "single-sided" in fine and fine[-1] == "no impact",
                  ours_text=f"{', '.join(modes)}; {sum(match)} of 5 as the thesis")
