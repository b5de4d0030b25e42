"""Chapter 2 of Zhao (2002), §2.5: the records, tables and discussion of ``notebooks/ch2_decoupling``.

The studies themselves (four-DOF model, hit back, Table 2.1, timings) are in :mod:`rattle.thesis.decoupling`;
``record_*`` functions here store their results, the ledger rows of Figs 2.11-2.18 and Table 2.1 and the values
the prose quotes through a :class:`rattle.thesis.chapter.Chapter`.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from rattle.models.baseline import build_baseline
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


def record_driving_gear(ch, study, t_figures: float) -> float:
    """Regression records ``driving_gear`` and ``hit_back``, the ledger row of Figs 2.13/2.14, the comparison table
    and the hit-back values; returns the ratio of the impact stiffnesses (decoupled over full)."""
    from rattle.thesis.decoupling import peak_force_per_impact_speed

    hb, hbs, dec, full = study.hit_back, study.hit_back_steady, study.decoupled, study.full
    ch.add("driving_gear", {"theta_end_rad": _both(study, lambda s: float(s.y[-1, 1])),
                            "omega_range": _both(study, lambda s: _rng(s.y[:, 5])),
                            "alpha_range": _both(study, lambda s: _rng(s.extras["alpha"][:, 1]))})
    k_dec, k_full = peak_force_per_impact_speed(dec), peak_force_per_impact_speed(full)
    x_in = study.inertia.reflected / study.inertia.station_full
    imp_ratio = float(np.median(k_dec) / np.median(k_full))
    ch.add("hit_back", {"whole_run": hb.as_dict(), "after_0p5s": hbs.as_dict(),
                        "impact_stiffness_median_Ns_per_m": {"decoupled": float(np.median(k_dec)),
                                                             "full": float(np.median(k_full))},
                        "impact_stiffness_ratio": imp_ratio, "sqrt_1_plus_x": math.sqrt(1 + x_in)})
    a = {k: s.extras["alpha"][:, 1] for k, s in (("dec", dec), ("full", full))}
    w = {k: s.y[:, 5] for k, s in (("dec", dec), ("full", full))}
    ch.markdown("dg_table", "\n".join([
        "| | decoupled | full |", "|---|---|---|",
        f"| angle after {t_figures:g} s [rad] | {dec.y[-1, 1]:.3f} | {full.y[-1, 1]:.3f} |",
        f"| speed range [rad/s] | {w['dec'].min():.2f} to {w['dec'].max():.2f} | "
        f"{w['full'].min():.2f} to {w['full'].max():.2f} |",
        f"| acceleration range [rad/s²] | {a['dec'].min():.0f} to {a['dec'].max():.0f} | "
        f"{a['full'].min():.0f} to {a['full'].max():.0f} |"]))
    ch.glue_many({"max_diff": hb.max_alpha_diff, "k_dec": np.median(k_dec), "k_full": np.median(k_full)}, ".0f", "hb_")
    ch.glue_many({"max_dec": hb.max_alpha_dec, "max_ratio": hb.max_ratio, "steady_max_ratio": hbs.max_ratio}, ".1f",
                 "hb_")
    ch.glue_many({"rms_ratio": hb.rms_ratio, "steady_rms_ratio": hbs.rms_ratio, "ptp_omega": hb.ptp_omega_dec}, ".2f",
                 "hb_")
    ch.glue("hb_theta", hb.max_theta_diff, ".1e")
    ch.glue("hb_omega", hb.max_omega_diff, ".3f")
    ch.glue_many({"n_dec": k_dec.size, "n_full": k_full.size}, None, "hb_")
    ch.glue_many({"imp_ratio": imp_ratio, "sqrt": math.sqrt(1 + x_in), "x": x_in}, ".3f", "hb_")
    motion_same = hb.max_theta_diff < 1e-3 and hb.max_omega_diff < 0.1 * hb.ptp_omega_dec
    spikes = hb.max_ratio > 1.0 and float(np.max(np.abs(a["dec"]))) < 0.2 * hb.max_alpha_diff
    small = hb.max_ratio < 0.5
    ch.result("Fig 2.13/2.14", ours=hb.max_alpha_dec, fmt=".0f", glue="hb_row",
              computed=(f"driving pinion (input shaft) angle, speed, acceleration over {t_figures:g} s, 4-DOF model, "
                        "decoupled vs full; hit back = full minus decoupled acceleration"),
              test=(f"angle and speed alike (max|dtheta| < 1e-3 rad, max|domega| < 10 % of swing): {motion_same}; "
                    f"spikes only in the full model: {spikes}; hit back small (max ratio < 0.5): {small}; "
                    "the acceleration level compared with the thesis's axis"),
              holds=motion_same and spikes and small, partly=motion_same and spikes,
              ours_text=(f"angle 0..{dec.y[-1, 1]:.1f} rad, speed swing {float(np.ptp(w['dec'])):.1f} rad/s, "
                         f"acceleration +-{hb.max_alpha_dec:.0f} rad/s2 (decoupled); hit back max ratio "
                         f"{hb.max_ratio:.1f}; impact stiffness dec/full {imp_ratio:.3f}"))
    return imp_ratio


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
    order = all(3e3 <= v <= 3e4 for v in peak.values())
    ch.result("Fig 2.15/2.16", ours=peak["decoupled"], fmt=".0f", glue="dv_row",
              computed=f"loose 2nd gear angle, speed and acceleration over {t_figures:g} s, decoupled vs full",
              test="angle within 1e-2 rad and speed swings within 20 %; peak acceleration in 3e3..3e4 rad/s2",
              holds=similar and order,
              ours_text=(f"max|dtheta4| {dtheta4:.1e} rad; speed swing {swing['decoupled']:.2f} / {swing['full']:.2f} "
                         f"rad/s; peak acceleration {peak['decoupled']:.0f} / {peak['full']:.0f} rad/s2"))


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
    bounded = all(1e-4 <= v <= 2e-4 for v in qmax.values())
    force_order = all(30.0 <= v <= 300.0 for v in fmax.values())
    ch.result("Fig 2.17/2.18", ours=fmax["decoupled"], fmt=".0f", glue="rr_row",
              computed=("relative displacement, velocity, excitation and contact force of pair 2 over 1 s, "
                        "decoupled vs full"),
              test=("max|q| in 1e-4..2e-4 m, max|f| in 30..300 N, decoupled impacts stiffer (peak force per impact "
                    "speed) than the full model's"),
              holds=bounded and force_order and imp_ratio > 1.0,
              ours_text=(f"max|q| {qmax['decoupled'] * 1e6:.0f} / {qmax['full'] * 1e6:.0f} um; max|f| "
                         f"{fmax['decoupled']:.0f} / {fmax['full']:.0f} N; impact stiffness dec/full {imp_ratio:.3f}"))


def table_2_1_markdown(tab, settle_periods: int, n_periods: int) -> tuple[str, str]:
    """The two Markdown tables of Table 2.1 (indices and ratios; impacts and inertia ratios) with the window."""
    from rattle.thesis.decoupling import THESIS_TABLE_2_1

    r0 = tab.rows[0]
    window = (f"Window: periods {settle_periods}..{settle_periods + n_periods} after the start, t = "
              f"{r0.window[0]:.3f}..{r0.window[1]:.3f} s ({n_periods} periods of {r0.period * 1e3:.1f} ms).")
    lines = ["| speed, pair | thesis dec / full = ratio | ours (uniform) dec / full | ratio ± SE | exact SDOF | "
             "harmonic + exact | RSS ratio | thesis method: ratio (default / matched grid) |",
             "|---|---|---|---|---|---|---|---|"]
    for r in tab.rows:
        th = THESIS_TABLE_2_1[r.speed]
        lines.append(
            f"| {r.speed}, {r.pair} | {th[1]:.4f} / {th[2]:.4f} = {th[3]:.4f} | {r.value('decoupled'):.4g} / "
            f"{r.value('full'):.4g} | **{r.ratio():.3f}** ± {r.ratio_se():.3f} | "
            f"{r.ratio('uniform', 'decoupled_exact'):.3f} ± {r.ratio_se('decoupled_exact'):.3f} | "
            f"{r.ratio('uniform', 'decoupled_harmonic'):.3f} ± {r.ratio_se('decoupled_harmonic'):.3f} | "
            f"{r.rss_ratio():.3f} | {r.ratio('thesis'):.2f} / {r.e1_thesis_matched / r.value('full', 'thesis'):.2f} |")
    first = "\n".join(lines) + "\n\n" + window
    lines = ["| speed, pair | E1 thesis method dec / full | x = reflected / driver inertia | (1+x) .. (1+x)^1.5 | "
             "E1 if locked to the driver | impacts per period dec / full | impact speed dec / full [mm/s] | "
             "mode dec / full |", "|---|---|---|---|---|---|---|---|"]
    for r in tab.rows:
        i_d, i_f = r.impacts["decoupled"][r.pair], r.impacts["full"][r.pair]
        x = r.inertia_ratio
        lines.append(
            f"| {r.speed}, {r.pair} | {r.value('decoupled', 'thesis'):.4g} / {r.value('full', 'thesis'):.4g} | "
            f"{x:.3f} | {1 + x:.3f} .. {(1 + x) ** 1.5:.3f} | {r.e1_locked:.3g} | "
            f"{i_d['impacts_per_period']:.2f} / {i_f['impacts_per_period']:.2f} | "
            f"{1e3 * i_d['mean_impact_speed']:.2f} / {1e3 * i_f['mean_impact_speed']:.2f} | "
            f"{i_d['mode']} / {i_f['mode']} |")
    return first, "\n".join(lines)


def table_2_1_discussion(tab, tr: Transmission, mode: str, n_periods: int) -> str:
    """The paragraphs that read Table 2.1, composed from its numbers (each statement follows from a computed test)."""
    rows = {r.speed: r for r in tab.rows}
    r1, r2 = rows[1], rows[2]
    low = [r for r in tab.rows if r.speed >= 3]
    sig = {r.speed: (r.ratio() - 1.0) / r.ratio_se() for r in tab.rows}
    ratios, th_ratios = tab.ratios("uniform"), tab.ratios("thesis")
    matched = [r.e1_thesis_matched / r.value("full", "thesis") for r in tab.rows]
    join = ", ".join
    txt = []
    if mode == "ci":
        txt.append(f"*CI setting: only {n_periods} periods are averaged, so the standard errors are several per cent "
                   "and the statements below are tested, not assumed; the book's full setting averages 60.*")
    x1 = r1.inertia_ratio
    s1 = (f"the decoupled index is higher by {100 * (r1.ratio() - 1):.1f} % ± {100 * r1.ratio_se():.1f} % "
          f"(exact SDOF {100 * (r1.ratio('uniform', 'decoupled_exact') - 1):.1f} %, harmonic drive "
          f"{100 * (r1.ratio('uniform', 'decoupled_harmonic') - 1):.1f} %)")
    s1b = (f"The loose gear's reflected inertia is x = {x1:.3f} of its driving station. For impacts at equal speeds "
           f"and rates, a two-body impact predicts a ratio between 1 + x = {1 + x1:.3f} and (1 + x)^1.5 = "
           f"{(1 + x1) ** 1.5:.3f}.")
    if sig[1] > 2.0 and 1.0 + 0.5 * x1 <= r1.ratio() <= (1 + x1) ** 1.5 + 2 * r1.ratio_se():
        s1b += (" The measured ratio is in that range: the sign and the size of the thesis's effect follow from the "
                "recoil of the light input shaft, and the thesis's ~10 % would correspond to x of roughly 0.07-0.1.")
    else:
        s1b += " The measured ratio is not resolved well enough (or not in that range) to confirm the mechanism here."
    txt.append(f"**Speed 1, pair 2** (the 4-DOF case): {s1}. {s1b}")
    vr = [r.impacts["full"][r.pair]["mean_impact_speed"] / r.impacts["decoupled"][r.pair]["mean_impact_speed"]
          for r in low]
    none_low = all(abs(sig[r.speed]) < 2.0 or r.ratio() < 1.0 for r in low)
    ipp_low = [(r.impacts["full"][r.pair]["impacts_per_period"], r.impacts["full"][r.pair]["mean_impact_speed"])
               for r in low]
    e1_low = [r.value("full") for r in low]
    s3 = (f"**Speeds 3-5, pair 1**: the ratios are {join(f'{r.ratio():.3f}' for r in low)} "
          f"(± {join(f'{r.ratio_se():.3f}' for r in low)})"
          + (", i.e. no significant over-estimate," if none_low else ",")
          + f" with x = {join(f'{r.inertia_ratio:.3f}' for r in low)}. The loose 1st gear makes "
          f"{join(f'{i[0]:.1f}' for i in ipp_low)} impacts per period here "
          f"(impact speeds {join(f'{1e3 * i[1]:.1f}' for i in ipp_low)} mm/s in the full model). "
          "The clutch isolates the input shaft, whose acceleration amplitude falls from "
          f"{r1.driving_amplitude:.0f} rad/s² in speed 1 to {join(f'{r.driving_amplitude:.1f}' for r in low)} rad/s² "
          "(the flywheel's anti-resonance moves away as the vehicle inertia reflected to the input shaft shrinks with "
          "the gear ratio).")
    if none_low and all(v > 1.0 for v in vr):
        s3 += (f" In the full model the impacts arrive faster ({join(f'{v:.3f}' for v in vr)} × the decoupled "
               "impact speed), which offsets the softer contact.")
    else:
        s3 += (f" The full/decoupled impact-speed ratios are {join(f'{v:.3f}' for v in vr)}: the two models do not "
               "impact at equal speeds, so the two-body estimate does not carry over.")
    s3 += (" The thesis's speed-1 driving gear accelerated by thousands of rad/s² (Fig 2.14), far above ours, so its "
           "pairs were presumably impact-dominated in every speed.")
    txt.append(s3)
    i2 = r2.impacts["full"][r2.pair]
    txt.append(f"**Speed 2, pair 1**: {r2.ratio():.3f} ± {r2.ratio_se():.3f}; {i2['impacts_per_period']:.1f} impacts "
               f"per period, mode {i2['mode']}.")
    base1 = build_baseline(tr, 1)
    j_gearbox = float(base1.rigid_mode[1:] @ base1.M[1:, 1:] @ base1.rigid_mode[1:])  # gearbox + vehicle at the input
    w_anti = math.sqrt(tr.clutch.k1 / j_gearbox)
    txt.append(
        "**Magnitude of E1.** Our E1 values are not the thesis's 0.35-0.87. In speed 1 the loose gear's impulsive "
        f"acceleration is divided by a flywheel acceleration of only {r1.flywheel_amplitude:.1f} rad/s² amplitude. "
        f"With the reconstructed clutch ({tr.clutch.k1:.0f} N·m/rad) and the gearbox plus vehicle inertia seen from "
        "the "
        f"input shaft ({j_gearbox:.2f} kg·m²), the excitation at 38.8 rad/s lies close to the flywheel's "
        f"anti-resonance at √({tr.clutch.k1:.0f}/{j_gearbox:.2f}) = {w_anti:.1f} rad/s. Hence E1 ≈ "
        f"{r1.value('full'):.0f}. In speeds 3-5 the flywheel moves more "
        f"({join(f'{r.flywheel_amplitude:.0f}' for r in low)} rad/s²) and the gear rattles gently, and E1 drops to "
        f"{join(f'{v:.2f}' for v in e1_low)}. Since both models share the normalisation, the "
        "ratios are unaffected.")
    txt.append(
        f"**The thesis's procedure** gives ratios of {join(f'{q:.1f}' for q in th_ratios)} with the SDOF at the "
        "solve_pair defaults. The plain sample mean counts each solver step once. The SDOF solver caps its step at an "
        "eighth of the contact period inside contacts, so its samples crowd into the impacts far more than the full "
        "model's do, and the mean is inflated. The index then measures the solver grid, not the gear. On the full "
        f"model's step limits the ratios are {join(f'{q:.2f}' for q in matched)}, against the uniform "
        f"{join(f'{q:.3f}' for q in ratios)}: whatever agrees with the thesis here does so for the wrong reason. The "
        "thesis's Table 2.1 may carry some of this grid effect. The uniform (time-weighted) evaluation is the one our "
        "verdict uses.")
    sc = {k: np.std(r1.per_period[k]) / np.mean(r1.per_period[k]) for k in ("full", "decoupled")}
    apart = abs(r1.ratio() - r1.ratio("uniform", "decoupled_exact")) / math.hypot(r1.ratio_se(),
                                                                               r1.ratio_se("decoupled_exact"))
    txt.append(
        "**Statistics, not trajectories.** With the same excitation the two models need not follow the same "
        f"attractor. The period-by-period scatter of E1 in speed 1 is {sc['full']:.1%} (full) and "
        f"{sc['decoupled']:.1%} (decoupled); a scatter near zero means the run has locked onto a periodic orbit, a "
        "large one that it wanders. The ODE and exact decoupled runs are the same model solved twice, yet in speed 1 "
        f"they give {r1.ratio():.3f} and {r1.ratio('uniform', 'decoupled_exact'):.3f}, {apart:.1f} combined standard "
        "errors apart: the batch-means error understates the wandering between attractors, and tens of periods are "
        "the minimum to resolve an effect of a few per cent.")
    return "\n\n".join(txt)


def record_table_2_1(ch, tab, tr: Transmission, settle_periods: int, n_periods: int) -> None:
    """Regression table ``table2_1`` and record ``table2_1_summary``, the two ledger rows of Table 2.1 (uniform
    index; the thesis's procedure), the tables and the discussion."""
    from rattle.thesis.decoupling import THESIS_TABLE_2_1

    ch.table("table2_1", tab.to_json())
    ratios = tab.ratios("uniform")
    ses = np.array([r.ratio_se() for r in tab.rows])
    z = (ratios - 1.0) / ses
    higher, significant = bool(np.all(ratios > 1.0)), bool(np.all(z > 2.0))
    in_band = bool(np.all((ratios >= 1.05) & (ratios <= 1.15)))
    spread = float(ratios.max() - ratios.min())
    thesis_ratios = np.array([THESIS_TABLE_2_1[r.speed][3] for r in tab.rows])
    thesis_spread = float(thesis_ratios.max() - thesis_ratios.min())
    ch.add("table2_1_summary", {"ratios_uniform": ratios, "ratio_se": ses, "spread": spread,
                                "thesis_spread": thesis_spread})
    first, second = table_2_1_markdown(tab, settle_periods, n_periods)
    ch.markdown("t21_table", first)
    ch.markdown("t21_impacts", second)
    ch.markdown("t21_discussion", table_2_1_discussion(tab, tr, ch.mode, n_periods))
    per_speed = ", ".join(f"{r.speed}: {q:.3f}±{s:.3f}" for r, q, s in zip(tab.rows, ratios, ses, strict=True))
    ch.glue("t21_spread", spread, ".3f")
    ch.glue("t21_thesis_spread", thesis_spread, ".3f")
    s1 = next(i for i, r in enumerate(tab.rows) if r.speed == 1)
    ch.result("Table 2.1", ours=float(ratios[s1]), fmt=".3f", glue="t21_ratio1", level="ratio_speed1",
              computed=(f"E1 (uniform) of the thesis's pair, decoupled (baseline + LSODA SDOF) vs full (all four "
                        f"unladen pairs with backlash), rigid shafts, {n_periods} periods after {settle_periods}"),
              test=(f"decoupled > full for every speed (by > 2 SE): {higher and significant}; every ratio in "
                    f"1.05-1.15: {in_band}; spread <= 0.05: {spread <= 0.05}; the speed-1 ratio compared with the "
                    "thesis's"),
              holds=higher and significant and in_band and spread <= 0.05,
              partly=bool(np.any((z > 2.0) & (ratios >= 1.05) & (ratios <= 1.15))),
              ours_text=f"ratios {per_speed}; spread {spread:.3f} (thesis {thesis_spread:.3f})")
    th_ratios = tab.ratios("thesis")
    matched = np.array([r.e1_thesis_matched / r.value("full", "thesis") for r in tab.rows])
    ch.result("Table 2.1", ours=float(matched[s1]), fmt=".2f", glue="t21_matched1", level="ratio_speed1",
              computed=("the same runs, E1 by the thesis's procedure (forward differences on the solver grids, "
                        "plain mean)"),
              test="every matched-grid ratio in 1.05-1.15 (the plain sample mean depends on the solver grid, see text)",
              holds=bool(np.all((matched >= 1.05) & (matched <= 1.15))),
              partly=bool(np.any((matched >= 1.05) & (matched <= 1.15))),
              ours_text=("ratios " + ", ".join(f"{q:.2f}" for q in th_ratios) + " (SDOF at solve_pair defaults); "
                         + ", ".join(f"{q:.2f}" for q in matched) + " (SDOF on the full model's step limits)"))


def record_timing(ch, tm: dict[str, float], tab, n_periods: int, settle_periods: int) -> None:
    """Wall-clock times (never regression-compared), the timing table and the ledger row of Table 2.1's claim that
    decoupling turns hours of computation into minutes."""
    ch.timings(tm, "speed1_1s.")
    ratio = {k: tm["full"] / tm[v] for k, v in (("ode", "decoupled_ode"), ("package", "decoupled_package"),
                                                ("exact", "decoupled_exact"), ("harmonic", "harmonic"))}
    ch.timings(ratio, "speed1_1s.ratio_full_over_")
    ch.glue_many({k: ratio[k] for k in ("ode", "package", "exact")}, ".2f", "tm_")
    for r in tab.rows:
        ch.timings(r.wall, f"table2_1.speed{r.speed}.")
    tt = {k: sum(r.wall[k] for r in tab.rows) for k in tab.rows[0].wall}
    ch.markdown("tm_table", "\n".join([
        "| model (1 s, speed 1, 4 rattling pairs) | time [s] | full / this |", "|---|---|---|",
        f"| full (coupled, events) | {tm['full']:.3f} | 1 |",
        f"| decoupled, `simulate_decoupled` (ODE SDOFs on the full model's step limits) | {tm['decoupled_package']:.3f}"
        f" | {ratio['package']:.2f} |",
        f"| decoupled: baseline {tm['baseline']:.3f} + LSODA SDOFs {tm['sdof_ode']:.3f} | {tm['decoupled_ode']:.3f} | "
        f"{ratio['ode']:.2f} |",
        f"| decoupled: baseline {tm['baseline']:.3f} + exact SDOFs {tm['sdof_exact']:.3f} | {tm['decoupled_exact']:.3f}"
        f" | {ratio['exact']:.1f} |",
        f"| decoupled: harmonic baseline + exact SDOFs | {tm['harmonic']:.4f} | {ratio['harmonic']:.0f} |",
        "", f"Table 2.1 runs ({n_periods + settle_periods} periods × 5 speeds): full {tt['full']:.1f} s; decoupled "
        f"baseline {tt['baseline']:.1f} s + LSODA SDOFs {tt['sdof_ode']:.1f} s, + exact SDOFs {tt['sdof_exact']:.1f} "
        f"s; harmonic {tt['harmonic']:.3f} s."]))
    ch.result("Table 2.1", ours=ratio["harmonic"], fmt=".0f", glue="tm_harmonic", level="time",
              computed=("wall-clock time of 1 s of speed 1 with four rattling pairs, full vs decoupled variants "
                        "(best of N)"),
              test=(f"decoupled >= 10x faster with ODE SDOFs: {ratio['ode'] >= 10.0}; with the harmonic drive and "
                    f"exact SDOFs: {ratio['harmonic'] >= 10.0}"),
              holds=ratio["ode"] >= 10.0 and ratio["harmonic"] >= 10.0, partly=ratio["harmonic"] >= 10.0,
              ours_text=(f"full / decoupled: {ratio['ode']:.2f} (baseline + LSODA SDOFs), {ratio['package']:.2f} "
                         f"(simulate_decoupled), {ratio['exact']:.1f} (baseline + exact SDOFs), "
                         f"{ratio['harmonic']:.0f} (harmonic baseline + exact SDOFs)"))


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
