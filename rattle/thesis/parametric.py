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

from rattle.models.pair import thesis_drive, thesis_pair
from rattle.solvers.exact import solve_pair_exact
from rattle.thesis.nt350 import PERIOD

# ============================================================================ chapter 5: parametric studies
# Zhao (2002), ch. 5, on the same first-speed pair 2: rattle modes (§5.2), drag torque and backlash (§5.4).
# The cases run on the explorer's fast path (rattle.analysis.explorer): the linear baseline's steady response at
# the cruise point drives the exact piecewise solution, and E1 is averaged over whole periods after settling.

#: Drag torques of the thesis's Figs 5.6-5.10 [N·m].
THESIS_DRAGS = (0.0, 0.05, 0.10, 0.15, 0.20)
#: Mode order along a drag sweep: rattle on both flanks, on the drive flank only, no impact.
MODE_ORDER = {"double-sided": 0, "irregular": 0, "single-sided": 1, "no impact": 2}
#: Relative scatter of an averaged E1 of a chaotic response, allowed before a rise counts [-].
E1_SCATTER = 0.05


def _keep(r) -> dict[str, Any]:
    return {"e1": r.e1, "mode": r.mode, "drive": r.n_drive, "coast": r.n_coast,
            "impacts_per_period": r.impacts_per_period}


def explorer_setting(settle_periods: int, n_periods: int, samples_per_period: int) -> dict[str, Any]:
    """The common keyword arguments of the chapter's :func:`rattle.analysis.explorer.explore` calls (speed 1,
    pair 2)."""
    from rattle.analysis.explorer import build_explorer

    return {"model": build_explorer(), "settle_periods": settle_periods, "n_periods": n_periods,
            "samples_per_period": samples_per_period}


def rattle_modes(common: dict[str, Any], single_drag: float = 0.025, n_start: int = 8) -> dict[str, Any]:
    """Figs 5.1-5.3: the settled modes at zero and at a small drag, and the per-period modes of a start from rest.

    The start from rest uses the stronger rigid-driveline drive of the earlier chapters (``thesis_drive``).
    """
    from rattle.analysis.explorer import explore
    from rattle.analysis.modes import classify_by_period

    runs = {"double-sided (drag 0)": explore(**common, drag_torque=0.0),
            f"single-sided (drag {single_drag:g} N m)": explore(**common, drag_torque=single_drag)}
    pair, drive = thesis_pair(), thesis_drive()
    t_end = n_start * PERIOD
    start = solve_pair_exact(pair, drive, (0.0, t_end), t_eval=np.linspace(0.0, t_end, n_start * 2048 + 1))
    per_period = classify_by_period(start, period=PERIOD)
    double, single = runs.values()
    numbers = {"drag0": double.mode, "drag0025": single.mode, "from_rest_per_period": list(per_period.labels),
               "settled_from": per_period.settled_from}
    return {"runs": runs, "start": start, "per_period": per_period, "backlash": common["model"].defaults["backlash"],
            "numbers": numbers, "q_max": float(np.max(np.abs(double.q)))}


def record_modes(ch, m: dict[str, Any]) -> None:
    """Regression record ``modes``, ledger rows of Figs 5.1-5.3 and prose values."""
    ch.add("modes", m["numbers"])
    double, single = m["runs"].values()
    labels = m["per_period"].labels
    ch.glue_many({"double_mode": double.mode, "single_mode": single.mode, "settled": m["per_period"].settled_from,
                  "first": ", ".join(labels[:3])}, None, "md_")
    ch.glue("md_double_ipp", double.impacts_per_period, ".1f")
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


def drag_backlash_sweeps(common: dict[str, Any], n_drag: int, n_back: int) -> dict[str, Any]:
    """Figs 5.4/5.5: E1 over drag 0-0.2 N·m at backlash 90/100/110 %, and over backlash 90-110 % at zero drag.

    The drag grid has ``n_drag`` points over 0-0.05 N·m, where the modes change, and 7 more up to 0.2 N·m.
    """
    from rattle.analysis.explorer import explore
    from rattle.analysis.sweep import sweep

    b0 = common["model"].defaults["backlash"]
    drags = np.unique(np.r_[np.linspace(0.0, 0.05, n_drag), np.linspace(0.05, 0.2, 7)])
    backs = {"90 %": 0.9 * b0, "100 %": b0, "110 %": 1.1 * b0}
    drag_rows = {k: sweep(explore, {"drag_torque": drags}, _keep, {**common, "backlash": b}) for k, b in backs.items()}
    back_grid = np.linspace(0.9, 1.1, n_back) * b0
    back_rows = sweep(explore, {"backlash": back_grid}, _keep, {**common, "drag_torque": 0.0})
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
    drag = {"drag_Nm": drags, "e1_100": e1_nom, "e1_90": [r.values["e1"] for r in drag_rows["90 %"]],
            "e1_110": [r.values["e1"] for r in drag_rows["110 %"]], "coast_100": coast_nom,
            "drag_no_coast_Nm": no_coast, "drag_no_impact_Nm": stop, "monotone": monotone, "failed": len(failed)}
    back = {"backlash_pct": back_grid / b0 * 100, "e1": e1_back, "argmin_pct": float(back_grid[i_min] / b0 * 100),
            "effect_ratio": back_effect, "drag_effect_ratio": drag_effect}
    return {"drags": drags, "drag_rows": drag_rows, "back_grid": back_grid, "back_rows": back_rows, "b0": b0,
            "drag": drag, "backlash": back, "rises": rises, "n_cases": sum(len(v) for v in drag_rows.values())
            + len(back_rows), "fine_modes": [r.values["mode"] for r in drag_rows["100 %"]]}


def five_drags(common: dict[str, Any]) -> dict[str, Any]:
    """Figs 5.6-5.10: mode and E1 at the thesis's five drag torques (regression record ``five_drags``)."""
    from rattle.analysis.explorer import explore
    from rattle.analysis.sweep import sweep

    rows = sweep(explore, {"drag_torque": list(THESIS_DRAGS)}, _keep, common)
    return {"modes": [r.values["mode"] for r in rows], "e1": [r.values["e1"] for r in rows]}


def record_sweeps(ch, s: dict[str, Any], five: dict[str, Any]) -> None:
    """Regression records ``drag_sweep``, ``backlash_sweep``, ``five_drags``; ledger rows of Figs 5.4-5.10."""
    d, bk = s["drag"], s["backlash"]
    ch.add("drag_sweep", d)
    ch.add("backlash_sweep", bk)
    ch.add("five_drags", five)
    e1_nom = d["e1_100"]
    stop, no_coast = d["drag_no_impact_Nm"], d["drag_no_coast_Nm"]
    ch.glue_many({"cases": s["n_cases"], "failed": d["failed"], "no_coast": no_coast, "stop": stop,
                  "monotone": d["monotone"]}, None, "sw_")
    ch.glue("sw_rises", ", ".join(f"{dd:.3f} N·m (x{f:.2f})" for dd, f in s["rises"]) or "none")
    ch.glue("sw_back_effect", bk["effect_ratio"], ".2f")
    ch.glue("sw_drag_effect", bk["drag_effect_ratio"], ".0f")
    ch.result("Fig 5.4", ours=float(e1_nom[0]), fmt=".0f", glue="sw_e1_0",
              computed=f"E1 of speed-1 pair 2 over drag 0-0.2 N m ({len(s['drags'])} points) at backlash 90/100/110 %",
              test=(f"E1 non-increasing in drag within {E1_SCATTER:.0%} and impacts stop within 0-0.2 N m (partly: "
                    "impacts stop and E1 falls below a tenth)"),
              holds=d["monotone"] and stop is not None and stop <= 0.2,
              partly=stop is not None and e1_nom[-1] < 0.1 * e1_nom[0],
              ours_text=(f"E1 {e1_nom[0]:.0f} -> {e1_nom[-1]:.1f}, non-increasing: {d['monotone']}; coast impacts stop "
                         f"at {no_coast} N m, all impacts at {stop} N m"))
    ch.result("Fig 5.5", ours=bk["argmin_pct"], fmt=".0f", glue="sw_argmin",
              computed=f"E1 over backlash 90-110 % at zero drag ({len(s['back_grid'])} points)",
              test="minimum within 100 +- 2.5 % and a smaller effect than drag (partly: the smaller effect only)",
              holds=abs(bk["argmin_pct"] / 100 - 1.0) <= 0.025 and bk["effect_ratio"] < bk["drag_effect_ratio"],
              partly=bk["effect_ratio"] < bk["drag_effect_ratio"],
              ours_text=(f"minimum at {bk['argmin_pct']:.0f} %; max/min {bk['effect_ratio']:.2f} "
                         f"(drag: {bk['drag_effect_ratio']:.0f})"))
    fine = s["fine_modes"]
    progress = all(MODE_ORDER[a] <= MODE_ORDER[b] for a, b in itertools.pairwise(fine))
    ch.glue("sw_five", ", ".join(five["modes"]))
    ch.result("Fig 5.6-5.10", ours=stop, glue="sw_stop_row",
              computed="modes at drag 0, 0.05, 0.10, 0.15, 0.20 N m (and on the fine grid)",
              test="modes progress double-sided -> single-sided -> no impact as drag grows",
              holds=progress and "single-sided" in fine and fine[-1] == "no impact",
              ours_text=(f"{', '.join(five['modes'])}; fine grid passes through "
                         f"{', '.join(sorted(set(fine), key=MODE_ORDER.get))}; no impact from {stop} N m"))
