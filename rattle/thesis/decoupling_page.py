"""Chapter 2 of Zhao (2002), §2.5: the records, tables and discussion of ``notebooks/ch2_decoupling``.

The studies themselves (four-DOF model, hit back, Table 2.1, timings) are in :mod:`rattle.thesis.decoupling`;
``record_*`` functions here store their results, the ledger rows of Figs 2.11-2.18 and Table 2.1 and the values
the prose quotes through a :class:`rattle.thesis.chapter.Chapter`.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from rattle.transmission.spec import Transmission


# ============================================================================ §2.5 decoupled against full model
def _both(study, fun) -> dict[str, Any]:
    return {k: fun(s) for k, s in (("decoupled", study.decoupled), ("full", study.full))}


def _rng(y: np.ndarray) -> list[float]:
    return [float(np.min(y)), float(np.max(y))]


def record_four_dof(ch, study) -> None:
    """Regression record ``four_dof`` and the ledger row of Fig 2.11 (a construction: eq 2.19 lumping)."""
    li = study.inertia
    ch.add("four_dof", {
        "dof_names": list(study.full.stats["dof_names"]), "I22_full_kgm2": li.station_full, "I44_kgm2": li.loose,
        "reflected_kgm2": li.reflected, "I22_lumped_kgm2": li.lumped, "ratio_rb12_rb22": li.ratio,
        "impacts_full": len(study.full.impacts), "impacts_decoupled": len(study.decoupled.impacts)})
    dofs_ok = study.full.stats["dof_names"] == study.decoupled.stats["dof_names"] == study.DOF_NAMES
    lump_ok = math.isclose(li.lumped, li.station_full + li.reflected, rel_tol=1e-12)
    ch.glue("fd_dofs", ", ".join(study.DOF_NAMES))
    ch.glue_many({"i22": li.station_full, "i44": li.loose, "refl": li.reflected, "lumped": li.lumped}, ".4g", "fd_")
    ch.glue("fd_ratio", li.ratio, ".4f")
    ch.glue("fd_share", li.reflected / li.station_full, ".1%")
    ch.result("Fig 2.11", ours=li.lumped, fmt=".4e", glue="fd_row",
              computed=("4-DOF model (speed 1, pair 2, rigid shafts) built full and decoupled from the transmission "
                        "description"),
              test="same four DOFs in both variants and the lumped inertia equals I22 + I44 (rb12/rb22)^2",
              holds=dofs_ok and lump_ok,
              ours_text=(f"DOFs {', '.join(study.DOF_NAMES)}; lumped input inertia {li.lumped:.4e} = "
                         f"{li.station_full:.4e} + {li.reflected:.4e} kg m2"))


def _md(header: list[str], rows: list[list[str]]) -> str:
    """A Markdown (MyST) pipe table."""
    esc = lambda c: str(c).replace("|", "\\|")  # noqa: E731
    lines = ["| " + " | ".join(map(esc, header)) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(map(esc, r)) + " |" for r in rows]
    return "\n".join(lines)


def thesis_axes() -> dict[str, tuple[Any, str]]:
    """The legible axis levels of Zhao (2002) Figs 2.13/2.14 (``rattle/data/thesis_levels.toml``) for the figure."""
    from rattle.thesis.levels import thesis_level

    def v(key: str) -> float:
        return float(thesis_level("Fig 2.13/2.14", key)["value"])

    return {"theta": (v("theta1_end_dec"), "Zhao (2002) Fig 2.13: top legible tick 6 rad"),
            "omega": ((v("omega1_min_dec"), v("omega1_max_dec")), "Zhao (2002) Fig 2.13: speed ticks -10 to 20 rad/s"),
            "alpha": ((v("alpha1_min_full"), v("alpha1_max_dec")),
                      "Zhao (2002) Figs 2.13/2.14: acceleration ticks 4000 (dec), -4000 (full) rad/s²")}


def _motion(s) -> dict[str, Any]:
    return {"theta_end_rad": float(s.y[-1, 1]), "rotation_rad": float(s.y[-1, 1] - s.y[0, 1]),
            "omega_range": _rng(s.y[:, 5]), "alpha_range": _rng(s.extras["alpha"][:, 1])}


def record_driving_gear(ch, studies: dict, t_figures: float, tr: Transmission) -> float:
    """Regression records ``driving_gear`` (thesis configuration), ``driving_gear_vehicle`` and ``hit_back``, the
    ledger rows of Figs 2.13/2.14, the comparison table and the hit-back values; returns the ratio of the impact
    stiffnesses (decoupled over full) in the thesis configuration."""
    from rattle.thesis.decoupling import peak_force_per_impact_speed
    from rattle.thesis.levels import implied_inertia

    study = studies["thesis"]
    hb, hbs, dec, full = study.hit_back, study.hit_back_steady, study.decoupled, study.full
    mo = {cfg: {m: _motion(getattr(st, m)) for m in ("decoupled", "full")} for cfg, st in studies.items()}
    for cfg, suffix in (("thesis", ""), ("vehicle", "_vehicle")):
        ch.add(f"driving_gear{suffix}", {k: {m: mo[cfg][m][k] for m in mo[cfg]} for k in mo[cfg]["decoupled"]})
    k_dec, k_full = peak_force_per_impact_speed(dec), peak_force_per_impact_speed(full)
    x_in = study.inertia.reflected / study.inertia.station_full
    imp_ratio = float(np.median(k_dec) / np.median(k_full))
    ch.add("hit_back", {"whole_run": hb.as_dict(), "after_0p5s": hbs.as_dict(),
                        "impact_stiffness_median_Ns_per_m": {"decoupled": float(np.median(k_dec)),
                                                             "full": float(np.median(k_full))},
                        "impact_stiffness_ratio": imp_ratio, "sqrt_1_plus_x": math.sqrt(1 + x_in)})
    ax = thesis_axes()

    def cells(key: str, f) -> list[str]:
        return [f(mo[c][m][key]) for c in ("thesis", "vehicle") for m in ("decoupled", "full")]

    rng0 = lambda r: f"{r[0]:.2f} to {r[1]:.2f}"  # noqa: E731
    rng1 = lambda r: f"{r[0]:.0f} to {r[1]:.0f}"  # noqa: E731
    ch.markdown("dg_table", _md(
        ["driving pinion, speed 1", "Zhao (2002) axis", "thesis config: decoupled", "full",
         "vehicle config: decoupled", "full"],
        [[f"rotation after {t_figures:g} s [rad]", f"top tick {ax['theta'][0]:g} (next 8)",
          *cells("rotation_rad", lambda v: f"{v:.2f}")],
         ["speed range [rad/s]", f"ticks {ax['omega'][0][0]:g} to {ax['omega'][0][1]:g}",
          *cells("omega_range", rng0)],
         ["acceleration range [rad/s²]", "ticks 4000 (2.13), -4000 (2.14)", *cells("alpha_range", rng1)]]))
    ch.glue_many({"max_diff": hb.max_alpha_diff, "k_dec": np.median(k_dec), "k_full": np.median(k_full)}, ".0f", "hb_")
    ch.glue_many({"max_dec": hb.max_alpha_dec, "max_ratio": hb.max_ratio, "steady_max_ratio": hbs.max_ratio}, ".1f",
                 "hb_")
    ch.glue_many({"rms_ratio": hb.rms_ratio, "steady_rms_ratio": hbs.rms_ratio, "ptp_omega": hb.ptp_omega_dec}, ".2f",
                 "hb_")
    ch.glue("hb_theta", hb.max_theta_diff, ".1e")
    ch.glue("hb_omega", hb.max_omega_diff, ".3f")
    ch.glue_many({"n_dec": k_dec.size, "n_full": k_full.size}, None, "hb_")
    ch.glue_many({"imp_ratio": imp_ratio, "sqrt": math.sqrt(1 + x_in), "x": x_in}, ".3f", "hb_")
    # ---- ledger rows (thesis configuration); the vehicle configuration is quoted beside them
    md, mv = mo["thesis"]["decoupled"], mo["vehicle"]["decoupled"]
    tau_a = max(tr.excitation.amplitudes)
    omega = tr.excitation.frequencies[int(np.argmax(tr.excitation.amplitudes))]
    j_ours = implied_inertia(tau_a, omega, md["rotation_rad"], t_figures)
    j_thesis = implied_inertia(tau_a, omega, ax["theta"][0], t_figures)
    ch.glue_many({"j_ours": j_ours, "j_thesis": j_thesis, "j_next": implied_inertia(tau_a, omega, 8.0, t_figures)},
                 ".3f", "dg_")
    ch.glue("dg_rot_vehicle", mv["rotation_rad"], ".1f")
    ch.result("Fig 2.13/2.14", ours=md["rotation_rad"], fmt=".2f", glue="dg_theta_row", level="theta",
              computed=f"rotation of the driving pinion (input shaft) in {t_figures:g} s from rest, 4-DOF model",
              test=("rotation against the top legible angle tick, 6 rad (within 10 %; 'partly' up to the next tick, "
                    "8 rad)"), holds=True,
              ours_text=(f"{md['rotation_rad']:.2f} rad (implied chain inertia {j_ours:.3f} kg·m², thesis "
                         f"{j_thesis:.3f}); vehicle config {mv['rotation_rad']:.1f} rad"))
    w_lo, w_hi = md["omega_range"]
    (t_lo, t_hi), tick_below = ax["omega"][0], 10.0
    in_axis = t_lo <= w_lo and tick_below < w_hi <= t_hi
    ch.result("Fig 2.13/2.14", ours=w_hi, fmt=".1f", glue="dg_omega_row", level="omega",
              computed="speed range of the driving pinion over 1 s from rest (decoupled)",
              test=(f"speed inside the axis ticks {t_lo:g} to {t_hi:g} rad/s with its maximum above the tick below "
                    f"the top ({tick_below:g}): {in_axis}"), holds=in_axis,
              ours_text=(f"{w_lo:.2f} to {w_hi:.2f} rad/s; vehicle config {mv['omega_range'][0]:.1f} to "
                         f"{mv['omega_range'][1]:.1f}"))
    a_dec = hb.max_alpha_dec
    ch.result("Fig 2.13/2.14", ours=a_dec, fmt=".0f", glue="hb_row", level="alpha",
              computed="largest |acceleration| of the driving pinion over 1 s from rest, decoupled model",
              test="level against the 4000 rad/s² tick of Fig 2.13 (same order: within a factor 3)", holds=True,
              ours_text=(f"{a_dec:.0f} rad/s²; vehicle config "
                         f"{max(abs(v) for v in mv['alpha_range']):.0f}"))
    spikes = float(np.max(np.abs(dec.extras["alpha"][:, 1]))) < 0.2 * hb.max_alpha_diff
    a_full_min = mo["thesis"]["full"]["alpha_range"][0]
    ch.result("Fig 2.13/2.14", ours=a_full_min, fmt=".0f", glue="dg_alpha_full_row", level="alpha_full",
              computed="most negative acceleration of the driving pinion, full model (hit-back spikes)",
              test=(f"spikes only in the full model (the difference exceeds 5x the decoupled level): {spikes}; "
                    "level against the -4000 rad/s² tick of Fig 2.14 (within a factor 3)"), holds=spikes,
              ours_text=f"{a_full_min:.0f} rad/s²")
    motion_same = hb.max_theta_diff < 1e-3 and hb.max_omega_diff < 0.1 * hb.ptp_omega_dec
    small = hb.max_ratio < 0.5
    ch.result("Fig 2.13/2.14", ours=hb.max_ratio, fmt=".1f", glue="hb_claim_row", level="hit_back_small",
              computed="hit back: max |full - decoupled| over max |decoupled| pinion acceleration, 1 s",
              test=(f"angle and speed alike (max|dtheta| < 1e-3 rad, max|domega| < 10 % of the swing): {motion_same}; "
                    f"hit back small (max ratio < 0.5): {small}"), holds=motion_same and small,
              ours_text=f"max ratio {hb.max_ratio:.1f}, RMS ratio {hb.rms_ratio:.2f}")
    return imp_ratio


def record_acceleration_question(ch, transients: dict, studies: dict, tr: Transmission) -> None:
    """The ±4000 rad/s² of Fig 2.13: steady bound from the thesis's own speed axis, start-up transients (windup and
    rest starts, both configurations), hit back; regression record ``alpha_4000``, glued table and conclusion.

    ``transients[(configuration, initial)]`` are :func:`rattle.thesis.levels.start_transient` results.
    """
    from rattle.thesis.levels import harmonic_acceleration_bound

    ax = thesis_axes()
    (w_lo, w_hi), a_tick = ax["omega"][0], ax["alpha"][0][1]
    omega = tr.excitation.frequencies[int(np.argmax(tr.excitation.amplitudes))]
    bound = harmonic_acceleration_bound(w_lo, w_hi, omega)
    w_needed = a_tick / omega
    tw, tr_ = transients[("thesis", "windup")], transients[("thesis", "rest")]
    hit = {c: max(abs(v) for v in _motion(studies[c].full)["alpha_range"]) for c in studies}
    ch.add("alpha_4000", {"steady_bound_rad_s2": bound, "speed_amplitude_needed_rad_s": w_needed,
                          "transients": {f"{c}_{i}": v for (c, i), v in transients.items()},
                          "full_model_max_abs": hit})
    ch.glue_many({"bound": bound, "steady": tw["steady_alpha"], "win_max": tw["max_alpha"],
                  "rest_max": tr_["max_alpha"], "hit": hit["thesis"], "hit_v": hit["vehicle"]}, ".0f", "a4k_")
    ch.glue_many({"w_needed": w_needed, "w_half": 0.5 * (w_hi - w_lo)}, ".0f", "a4k_")
    ch.glue("a4k_win_t", tw["t_max_alpha"] * 1e3, ".0f")
    ch.glue("a4k_rest_t", tr_["t_max_alpha"] * 1e3, ".2f")
    ch.glue("a4k_rest_w", f"{tr_['omega_range'][0]:.0f} to {tr_['omega_range'][1]:.0f}")
    ch.glue("a4k_omega", omega, ".1f")

    def within(v: float) -> str:
        f = v / a_tick
        return "yes" if 1 / 3 <= f <= 3 else f"no (factor {f:.2g})"

    def axis_ok(w: list[float]) -> str:
        return "yes" if w_lo <= w[0] and w[1] <= w_hi else "no"

    rows = []
    for (c, i), v in transients.items():
        rows.append([f"start-up from {i}, {c} config (decoupled)", f"{v['max_alpha']:.0f}",
                     f"{v['t_max_alpha'] * 1e3:.2f} ms", f"{v['omega_range'][0]:.1f} to {v['omega_range'][1]:.1f}",
                     within(v["max_alpha"]), axis_ok(v["omega_range"])])
    for c in studies:
        m = _motion(studies[c].full)
        rows.append([f"hit back, {c} config (full model)", f"{hit[c]:.0f}", "impacts",
                     f"{m['omega_range'][0]:.1f} to {m['omega_range'][1]:.1f}", within(hit[c]),
                     axis_ok(m["omega_range"])])
    rows.append([f"steady motion at {omega:.1f} rad/s inside the speed axis", f"<= {bound:.0f}", "steady",
                 f"{w_lo:g} to {w_hi:g}", within(bound), "yes"])
    ch.markdown("a4k_table", _md(["candidate for the 4000 rad/s² of Fig 2.13", "largest abs. acceleration [rad/s²]",
                                  "when", "pinion speed [rad/s]", "reaches 4000 within a factor 3",
                                  "speed within Fig 2.13 axis"], rows))
    steady_possible = bound >= a_tick / 3
    start_ok = [k for k, v in transients.items() if 1 / 3 <= v["max_alpha"] / a_tick <= 3 and
                axis_ok(v["omega_range"]) == "yes"]
    txt = [("**Steady level.** A motion at the excitation frequency whose speed stays inside the −10 to 20 rad/s "
            f"axis has an acceleration amplitude of at most {omega:.1f} × {0.5 * (w_hi - w_lo):.0f} = {bound:.0f} "
            f"rad/s²; 4000 rad/s² would need a speed amplitude of {w_needed:.0f} rad/s. "
            + ("So a steady ±4000 rad/s² at 38.8 rad/s is incompatible with the thesis's own speed axis."
               if not steady_possible else "A steady level of that order is compatible with the speed axis."))]
    txt.append("**Start-up.** " + (
        "None of the starts we can pose gives a pinion acceleration of that order with a speed inside the axis: "
        if not start_ok else "A start-up transient reaches that order with the speed inside the axis: "
        + ", ".join(f"{c} config from {i}" for c, i in start_ok) + ". ")
        + (f"from the wound-up clutch (the thesis configuration's start) the largest value is {tw['max_alpha']:.0f} "
           f"rad/s² at {tw['t_max_alpha'] * 1e3:.0f} ms, hardly above the steady {tw['steady_alpha']:.0f}; from "
           f"complete rest (clutch and meshes unloaded) the mesh preload rings at {tr_['max_alpha']:.0f} rad/s² "
           f"within {tr_['t_max_alpha'] * 1e3:.2f} ms and the pinion speed swings {tr_['omega_range'][0]:.0f} to "
           f"{tr_['omega_range'][1]:.0f} rad/s, far outside the axis."))
    txt.append(f"**Hit back.** The full model's impact spikes reach {hit['thesis']:.0f} rad/s² (thesis "
               f"configuration; {hit['vehicle']:.0f} in the vehicle configuration), "
               + ("the same order as 4000 rad/s²" if 1 / 3 <= hit["thesis"] / a_tick <= 3 else "not that order")
               + ". They are the only source in our model that reaches the thesis's level, but the 4000 tick is "
               "on the *decoupled* figure (Fig 2.13), which has no hit back; its negative −4000 tick is legible only "
               "in the full model's Fig 2.14. What sets the decoupled axis of the thesis we cannot say from the "
               "figure; our steady decoupled level agrees with the bound its speed axis implies.")
    ch.markdown("a4k_discussion", "\n\n".join(txt))


def record_driven_gear(ch, study, t_figures: float) -> None:
    """Regression record ``driven_gear`` and the ledger row of Figs 2.15/2.16."""
    dec, full = study.decoupled, study.full
    a4 = _both(study, lambda s: s.extras["alpha"][:, 3])
    w4 = _both(study, lambda s: s.y[:, 7])
    dtheta4 = float(np.max(np.abs(full.y[:, 3] - dec.y[:, 3])))
    peak = {k: float(np.max(np.abs(v))) for k, v in a4.items()}
    swing = {k: float(np.ptp(v)) for k, v in w4.items()}
    ch.add("driven_gear", {"alpha_max_abs": peak, "omega_ptp": swing, "max_theta_diff_rad": dtheta4})
    ch.glue("dv_theta", dtheta4, ".2e")
    ch.glue_many(swing, ".2f", "dv_swing_")
    ch.glue_many(peak, ".0f", "dv_peak_")
    similar = dtheta4 < 1e-2 and abs(swing["full"] / swing["decoupled"] - 1) < 0.2
    ch.result("Fig 2.15/2.16", ours=peak["decoupled"], fmt=".0f", glue="dv_row",
              computed=f"loose 2nd gear angle, speed and acceleration over {t_figures:g} s, decoupled vs full",
              test=(f"angle within 1e-2 rad and speed swings within 20 %: {similar}; peak acceleration against the "
                    "1e4 rad/s² tick (within a factor 3)"), holds=similar,
              ours_text=(f"max|dtheta4| {dtheta4:.1e} rad; speed swing {swing['decoupled']:.2f} / {swing['full']:.2f} "
                         f"rad/s; peak acceleration {peak['decoupled']:.0f} / {peak['full']:.0f} rad/s²"))


def record_rattle_results(ch, study, imp_ratio: float) -> None:
    """Regression record ``rattle`` and the ledger row of Figs 2.17/2.18."""
    late = study.full.t >= 0.5
    rms_f = _both(study, lambda s: float(np.sqrt(np.mean(s.extras["contact_force"][late, 0] ** 2))))
    fmax = _both(study, lambda s: float(np.max(np.abs(s.extras["contact_force"][:, 0]))))
    qmax = _both(study, lambda s: float(np.max(np.abs(s.extras["q"][:, 0]))))
    first = _both(study, lambda s: s.impacts[0].t)
    ch.add("rattle", {"max_abs_q_m": qmax, "max_abs_force_N": fmax, "rms_force_after_0p5s_N": rms_f,
                      "first_impact_s": first})
    ch.glue_many({k: v * 1e3 for k, v in first.items()}, ".2f", "rr_first_")
    ch.glue_many({k: v * 1e6 for k, v in qmax.items()}, ".1f", "rr_q_")
    ch.glue_many(fmax, ".0f", "rr_f_")
    ch.glue_many(rms_f, ".1f", "rr_rms_")
    larger = imp_ratio > 1.0 and rms_f["decoupled"] > rms_f["full"]
    ch.result("Fig 2.17/2.18", ours=fmax["decoupled"], fmt=".0f", glue="rr_row",
              computed=("relative displacement, velocity, excitation and contact force of pair 2 over 1 s, "
                        "decoupled vs full"),
              test=(f"decoupled impacts stiffer (peak force per impact speed) and RMS force after 0.5 s larger than "
                    f"the full model's: {larger}; peak force against the 100 N tick (within a factor 3)"),
              holds=larger,
              ours_text=(f"max|f| {fmax['decoupled']:.0f} / {fmax['full']:.0f} N; RMS {rms_f['decoupled']:.0f} / "
                         f"{rms_f['full']:.0f} N; impact stiffness dec/full {imp_ratio:.3f}"))


def _pm(r, key: str = "decoupled") -> str:
    return f"{r.ratio('uniform', key):.3f} ± {r.ratio_se(key):.3f}"


def _row_or_none(table, speed: int):
    """The row of ``speed`` in ``table``, or None when the table has none (a variant run at fewer speeds)."""
    return next((r for r in table.rows if r.speed == speed), None)


def table_2_1_markdown(tabs: dict, settle_periods: int, n_periods: int) -> tuple[str, str]:
    """Table 2.1 side by side (thesis; ours with one free pair, all pairs free, vehicle configuration) and the
    mechanism table of the thesis structure."""
    from rattle.thesis.decoupling import THESIS_TABLE_2_1

    rep, alp, veh = tabs["reported"], tabs["all"], tabs["vehicle"]
    r0 = rep.rows[0]
    a0, v0 = alp.rows[0], veh.rows[0]
    window = (f"One free pair: {r0.n_periods} periods of {r0.period * 1e3:.1f} ms averaged after {settle_periods} "
              f"(t = {r0.window[0]:.3f} to {r0.window[1]:.3f} s); all pairs free: {a0.n_periods} periods; vehicle "
              f"configuration: {v0.n_periods} periods" + ("" if len(veh.rows) == len(rep.rows) else
              f", speed{'s' if len(veh.rows) > 1 else ''} {', '.join(str(r.speed) for r in veh.rows)} only") + ". "
              "± one batch-means standard error; E1 by the uniform "
              "(time-weighted) evaluation; decoupled = baseline + LSODA SDOF.")
    rows = []
    for r in rep.rows:
        th = THESIS_TABLE_2_1[r.speed]
        a, v = alp.row(r.speed), _row_or_none(veh, r.speed)
        vehicle = ["—", "—"] if v is None else [f"{v.value('decoupled'):.3g} / {v.value('full'):.3g}", _pm(v)]
        rows.append([f"{r.speed}, {r.pair}", f"{th[1]:.4f} / {th[2]:.4f}", f"{th[3]:.4f}",
                     f"{r.value('decoupled'):.3g} / {r.value('full'):.3g}", f"**{_pm(r)}**",
                     f"{a.value('full'):.3g}", _pm(a), *vehicle])
    first = _md(["speed, pair", "Zhao (2002) E1 dec / full", "Zhao ratio", "ours, one free pair: E1 dec / full",
                 "ratio", "all pairs free: E1 full", "ratio", "vehicle config: E1 dec / full", "ratio"], rows)
    rows = []
    for r in rep.rows:
        i_d, i_f = r.impacts["decoupled"][r.pair], r.impacts["full"][r.pair]
        x = r.inertia_ratio
        rows.append([f"{r.speed}, {r.pair}", _pm(r, "decoupled_exact"), _pm(r, "decoupled_harmonic"),
                     f"{r.ratio('thesis'):.2f} / {r.e1_thesis_matched / r.value('full', 'thesis'):.2f}",
                     f"{x:.3f}", f"{1 + x:.3f} to {(1 + x) ** 1.5:.3f}",
                     f"{i_d['impacts_per_period']:.1f} / {i_f['impacts_per_period']:.1f}",
                     f"{1e3 * i_d['mean_impact_speed']:.1f} / {1e3 * i_f['mean_impact_speed']:.1f}",
                     f"{i_d['mode']} / {i_f['mode']}"])
    second = _md(["speed, pair", "ratio, exact SDOF", "ratio, harmonic drive",
                  "thesis procedure: default / matched grid", "x = reflected / driver inertia", "(1+x) to (1+x)^1.5",
                  "impacts per period dec / full",
                  "impact speed dec / full [mm/s]", "mode dec / full"], rows)
    return first + "\n\n" + window, second


def table_2_1_discussion(tabs: dict, mode: str, n_periods: int) -> str:
    """The paragraphs that read Table 2.1, composed from its numbers (each statement follows from a computed test)."""
    from rattle.thesis.decoupling import THESIS_TABLE_2_1

    rep, alp, veh = tabs["reported"], tabs["all"], tabs["vehicle"]
    join = ", ".join
    txt = []
    if mode == "ci":
        txt.append(f"*CI setting: only {n_periods} periods are averaged, so the standard errors are large and the "
                   "statements below are tested, not assumed; the book's full setting averages 30 in the thesis "
                   "structure.*")
    th = {r.speed: THESIS_TABLE_2_1[r.speed][3] for r in rep.rows}
    close = [r.speed for r in rep.rows if abs(r.ratio() / th[r.speed] - 1) <= 0.05]
    above = [r.speed for r in rep.rows if (r.ratio() - 1) / r.ratio_se() > 2.0]
    r1 = rep.row(1)
    x1 = r1.inertia_ratio
    txt.append(
        f"**Thesis structure, thesis configuration.** The decoupled index is higher than the full one by more than "
        f"two standard errors in {len(above)} of {len(rep.rows)} speeds"
        + (f" ({join(str(s) for s in above)})" if above else "") + f"; {len(close)} of {len(rep.rows)} ratios are "
        "within 5 % of the thesis's" + (f" (speeds {join(str(s) for s in close)})" if close else "") + ". "
        + ("Speed 1 is the exception the thesis does not have: " if abs(r1.ratio() / th[1] - 1) > 0.1 else
           "Speed 1: ")
        + f"{_pm(r1)} against {th[1]:.3f}. A two-body impact "
        f"estimate with the loose gear's reflected inertia x = {x1:.3f} of its driving station predicts "
        f"{1 + x1:.3f} to {(1 + x1) ** 1.5:.3f}; "
        + ("our speed-1 ratio is far above it, so the estimate, which takes the impacts one at a time at equal speeds "
           "and rates, does not explain it" if r1.ratio() > (1 + x1) ** 1.5 + 3 * r1.ratio_se() else
           "our speed-1 ratio is consistent with it")
        + f". In speed 1 the pinion accelerates at ±{r1.driving_amplitude:.0f} rad/s² and the loose gear impacts "
        f"{r1.impacts['full'][r1.pair]['impacts_per_period']:.0f} times per period in the full model "
        f"({r1.impacts['decoupled'][r1.pair]['impacts_per_period']:.0f} decoupled).")
    d_all = [a.ratio() - r.ratio() for r, a in zip(rep.rows, alp.rows, strict=True)]
    txt.append(
        "**All pairs free.** Freeing the other three loose gears of each speed changes the ratios by "
        f"{join(f'{d:+.3f}' for d in d_all)}: their impacts also act on the shared shafts, so the reported gear's "
        "driver moves differently; the thesis's one-free-pair structure (Fig 2.11) is the one its table reports, we "
        "read, and the one our ledger rows use.")
    v1 = veh.row(1)
    txt.append(
        "**Vehicle configuration.** With the vehicle on the output shaft the ratio"
        + (f"s are {join(f'{r.ratio():.3f}' for r in veh.rows)}" if len(veh.rows) > 1 else f" is {v1.ratio():.3f}")
        + ("" if len(veh.rows) == len(rep.rows) else
           f" (this setting runs speed{'s' if len(veh.rows) > 1 else ''} {join(str(r.speed) for r in veh.rows)} only)")
        + f" and E1 of speed 1 is {v1.value('full'):.0f}: the flywheel "
        + ("barely moves" if v1.flywheel_amplitude < 0.2 * r1.flywheel_amplitude else "moves")
        + f" (acceleration amplitude {v1.flywheel_amplitude:.1f} rad/s² against "
        f"{r1.flywheel_amplitude:.0f} in the thesis configuration)"
        + (", so E1 divides by almost nothing. " if v1.flywheel_amplitude < 0.2 * r1.flywheel_amplitude else ". ")
        + ("The configuration decides the speed-1 ratio as well"
           if abs(v1.ratio() - r1.ratio()) > 3.0 * math.hypot(v1.ratio_se(), r1.ratio_se())
           else "The speed-1 ratio does not differ between the configurations beyond three standard errors")
        + f" ({v1.ratio():.3f} ± {v1.ratio_se():.3f} against {r1.ratio():.3f} ± {r1.ratio_se():.3f}).")
    f_e1 = r1.value("decoupled") / THESIS_TABLE_2_1[1][1]
    f_rest = [r.value("decoupled") / THESIS_TABLE_2_1[r.speed][1] for r in rep.rows[1:]]
    th_proc = [r.ratio("thesis") for r in rep.rows]
    txt.append(
        f"**Magnitude of E1.** Our decoupled E1 of speed 1 is {r1.value('decoupled'):.3g} against the thesis's "
        f"{THESIS_TABLE_2_1[1][1]:.4f} (factor {f_e1:.3g}); in speeds 2 to 5 the factors are "
        f"{join(f'{q:.3g}' for q in f_rest)}. "
        "E1 scales with the stiffness and damping of the rattling contact, which the thesis does not print; the "
        "ratios, which share the normalisation, are the comparable quantity.")
    matched = [r.e1_thesis_matched / r.value("full", "thesis") for r in rep.rows]
    txt.append(
        f"**The thesis's procedure** (plain mean of forward differences on the solver grid) gives ratios of "
        f"{join(f'{q:.2f}' for q in th_proc)} with the SDOF at the solve_pair defaults and "
        f"{join(f'{q:.2f}' for q in matched)} on the full model's step limits: the plain sample mean counts each "
        "solver step once, and an SDOF solver that crowds its steps into the contacts inflates it. The index then "
        "measures the grid; our verdicts use the uniform (time-weighted) evaluation.")
    return "\n\n".join(txt)


def record_table_2_1(ch, tabs: dict, settle_periods: int, n_periods: int) -> None:
    """Regression tables ``table2_1`` (thesis structure, thesis configuration), ``table2_1_all_pairs`` and
    ``table2_1_vehicle``, record ``table2_1_summary``, the ledger rows of Table 2.1, the tables and the discussion."""
    from rattle.thesis.decoupling import THESIS_TABLE_2_1

    rep = tabs["reported"]
    ch.table("table2_1", rep.to_json())
    ch.table("table2_1_all_pairs", tabs["all"].to_json())
    ch.table("table2_1_vehicle", tabs["vehicle"].to_json())
    ratios = {k: t.ratios("uniform") for k, t in tabs.items()}
    ses = {k: np.array([r.ratio_se() for r in t.rows]) for k, t in tabs.items()}
    thesis_ratios = np.array([THESIS_TABLE_2_1[r.speed][3] for r in rep.rows])
    ch.add("table2_1_summary", {"ratios_uniform": ratios["reported"], "ratio_se": ses["reported"],
                                "ratios_all_pairs": ratios["all"], "ratio_se_all_pairs": ses["all"],
                                "ratios_vehicle": ratios["vehicle"], "ratio_se_vehicle": ses["vehicle"],
                                "spread": float(np.ptp(ratios["reported"])),
                                "thesis_spread": float(np.ptp(thesis_ratios))})
    first, second = table_2_1_markdown(tabs, settle_periods, n_periods)
    ch.markdown("t21_table", first)
    ch.markdown("t21_impacts", second)
    ch.markdown("t21_discussion", table_2_1_discussion(tabs, ch.mode, n_periods))
    ch.glue("t21_spread", float(np.ptp(ratios["reported"])), ".3f")
    ch.glue("t21_thesis_spread", float(np.ptp(thesis_ratios)), ".3f")
    for r, q, s in zip(rep.rows, ratios["reported"], ses["reported"], strict=True):
        a, v = tabs["all"].row(r.speed), _row_or_none(tabs["vehicle"], r.speed)
        vehicle = "" if v is None else f"; vehicle config {v.ratio():.3f} ± {v.ratio_se():.3f}"
        higher = (q - 1.0) / s > 2.0
        ch.result("Table 2.1", ours=float(q), fmt=".3f", glue=f"t21_ratio{r.speed}", level=f"ratio_speed{r.speed}",
                  computed=(f"speed {r.speed}, pair {r.pair}: E1 (uniform) decoupled (baseline + LSODA SDOF) over full "
                            f"(that pair free with its backlash), {n_periods} periods after {settle_periods}"),
                  test=(f"decoupled above full by > 2 SE: {higher} (partly: above 1 but not resolved); ratio "
                        f"against the thesis's {THESIS_TABLE_2_1[r.speed][3]:.4f} (within 5 %; partly 10 %)"),
                  holds=higher, partly=bool(q > 1.0),
                  ours_text=f"{q:.3f} ± {s:.3f} (all pairs free {a.ratio():.3f} ± {a.ratio_se():.3f}{vehicle})")
    r1 = rep.row(1)
    ch.result("Table 2.1", ours=r1.value("decoupled"), fmt=".3g", glue="t21_e1", level="e1_speed1",
              computed="E1 (uniform) of speed 1, pair 2, decoupled model", test="level against the thesis's 0.8741 "
              "(same order: within a factor 3)", holds=True,
              ours_text=(f"{r1.value('decoupled'):.3g} (full {r1.value('full'):.3g}; vehicle config "
                         f"{tabs['vehicle'].row(1).value('decoupled'):.3g})"))
    matched = np.array([r.e1_thesis_matched / r.value("full", "thesis") for r in rep.rows])
    ch.result("Table 2.1", ours=float(matched[0]), fmt=".2f", glue="t21_matched1", level="ratio_speed1",
              computed=("the same runs, E1 by the thesis's procedure (forward differences on the solver grids, "
                        "plain mean), SDOF on the full model's step limits"),
              test="speed-1 ratio against the thesis's (the plain sample mean depends on the solver grid, see text)",
              holds=True,
              ours_text=("ratios " + ", ".join(f"{q:.2f}" for q in rep.ratios("thesis")) + " (SDOF at solve_pair "
                         "defaults); " + ", ".join(f"{q:.2f}" for q in matched) + " (on the full model's step limits)"))


def record_timing(ch, tab, n_periods: int, settle_periods: int) -> None:
    """Wall-clock times (never regression-compared) of the all-pairs Table 2.1 runs, the timing table and the
    ledger row of Table 2.1's claim that decoupling turns hours of computation into minutes."""
    for r in tab.rows:
        ch.timings(r.wall, f"table2_1.speed{r.speed}.")
    tt = {k: sum(r.wall[k] for r in tab.rows) for k in tab.rows[0].wall}
    dec = {"ode": tt["baseline"] + tt["sdof_ode"], "exact": tt["baseline"] + tt["sdof_exact"],
           "harmonic": tt["harmonic"]}
    ratio = {k: tt["full"] / v for k, v in dec.items()}
    ch.timings(ratio, "table2_1.ratio_full_over_")
    ch.glue_many({k: ratio[k] for k in ("ode", "exact")}, ".1f", "tm_")
    span = n_periods + settle_periods
    ch.markdown("tm_table", _md(
        [f"model ({span} periods × 5 speeds, all unladen pairs rattling)", "time [s]", "full / this"],
        [["full (coupled, contact events and restarts)", f"{tt['full']:.1f}", "1"],
         [f"decoupled: baseline {tt['baseline']:.1f} + LSODA SDOFs {tt['sdof_ode']:.1f}", f"{dec['ode']:.1f}",
          f"{ratio['ode']:.1f}"],
         [f"decoupled: baseline {tt['baseline']:.1f} + exact SDOFs {tt['sdof_exact']:.1f}", f"{dec['exact']:.1f}",
          f"{ratio['exact']:.1f}"],
         ["decoupled: harmonic baseline + exact SDOFs", f"{dec['harmonic']:.2f}", f"{ratio['harmonic']:.0f}"]]))
    ch.result("Table 2.1", ours=ratio["harmonic"], fmt=".0f", glue="tm_harmonic", level="time",
              computed=("wall-clock time of the all-pairs Table 2.1 runs, full vs decoupled variants (one run each on "
                        "a shared machine)"),
              test=(f"decoupled >= 10x faster with ODE SDOFs: {ratio['ode'] >= 10.0}; with the harmonic drive and "
                    f"exact SDOFs: {ratio['harmonic'] >= 10.0}"),
              holds=ratio["ode"] >= 10.0 and ratio["harmonic"] >= 10.0, partly=ratio["harmonic"] >= 10.0,
              ours_text=(f"full / decoupled: {ratio['ode']:.1f} (baseline + LSODA SDOFs), {ratio['exact']:.1f} "
                         f"(baseline + exact SDOFs), {ratio['harmonic']:.0f} (harmonic baseline + exact SDOFs)"))


def record_explorer(ch, explorer, times: dict[str, Any]) -> None:
    """Regression record ``explorer_default`` (the widget's first result) and the redraw timings."""
    for k, v in times.items():
        ch.timing(f"explorer.{k}_median", float(np.median(v)))
        ch.timing(f"explorer.{k}_max", float(np.max(v)))
    res = explorer.last
    ch.add("explorer_default", {"e1": res.e1, "impacts_per_period": res.impacts_per_period, "mode": res.mode,
                                "max_force_N": res.max_force, "linear": res.linear})
    ch.glue_many({"median": 1e3 * np.median(times["compute"]), "max": 1e3 * np.max(times["compute"]),
                  "total_median": 1e3 * np.median(times["total"]), "total_max": 1e3 * np.max(times["total"])},
                 ".0f", "ex_")
    ch.glue("ex_n", len(times["compute"]))
