"""Chapter 2 of Zhao (2002): the studies behind ``notebooks/ch2_excitation_and_clutch`` and
``notebooks/ch2_powertrain_model`` (the decoupling chapter's records are in
:mod:`rattle.thesis.decoupling_page`).

Study functions return plain records of what they computed (the regression quantities under their keys);
``record_*`` functions store them, the ledger row of the thesis item and the values the prose quotes through a
:class:`rattle.thesis.chapter.Chapter`.  Thesis sections: §2.2 (engine excitation, Fig 2.2), §2.2-2.4 (layout
and model, Figs 2.1, 2.3-2.10), §2.4 and eq 2.13 (clutch damper, Fig 2.12).
"""

from __future__ import annotations

import math
import tomllib
from functools import lru_cache
from importlib import resources
from typing import Any

import numpy as np

from rattle.analysis.sensitivity import perturbation_growth
from rattle.components.clutch import ClutchDamper
from rattle.components.excitation import EngineTorque, count_local_maxima
from rattle.errors import ParameterError
from rattle.models.baseline import build_baseline
from rattle.models.pair import thesis_drive, thesis_pair
from rattle.solvers.exact import solve_pair_exact
from rattle.solvers.pair_methods import solve_pair
from rattle.transmission.mesh_of import pair_mesh_stiffness
from rattle.transmission.spec import Transmission
from rattle.viz.plots import plot_clutch_characteristic, plot_engine_torque, plot_mesh_stiffness


# ============================================================================ thesis readings drawn on figures
@lru_cache(maxsize=1)
def _readings() -> dict[tuple[str, str], dict[str, Any]]:
    text = resources.files("rattle").joinpath("data/thesis_levels.toml").read_text(encoding="utf-8")
    return {(lv["item"], lv["key"]): lv for lv in tomllib.loads(text)["level"]}


def thesis_reading(item_id: str, key: str) -> dict[str, Any]:
    """One legible level of Zhao (2002) from ``rattle/data/thesis_levels.toml`` (value, unit, OCR line, ...).

    Examples
    --------
    >>> r = thesis_reading("Fig 2.12", "coast_stop")
    >>> r["value"], r["unit"], r["ocr_line"]
    (-13.0, 'deg', 1499)
    """
    try:
        return dict(_readings()[(item_id, key)])
    except KeyError:
        raise ParameterError("thesis reading", f"{item_id} / {key}",
                             "an item / key pair of rattle/data/thesis_levels.toml") from None


def figure_engine(tau: EngineTorque, n_samples: int):
    """Fig 2.2's analogue with the fluctuation levels Zhao (2002), §2.2.1 states (10 % petrol, 25 % diesel)."""
    levels = {name: thesis_reading("Fig 2.2", key)["value_si"]
              for name, key in (("petrol", "fluct_gasoline"), ("diesel", "fluct_diesel"))}
    return plot_engine_torque(tau, n_samples=n_samples, fluctuation_levels=levels, source="Zhao (2002), §2.2.1")


def figure_clutch(clutch: ClutchDamper, n_samples: int):
    """Fig 2.12's analogue with the one legible angle of the thesis figure (the coast end) marked."""
    r = thesis_reading("Fig 2.12", "coast_stop")
    label = f"Zhao (2002) Fig 2.12: coast end {r['value']:g}°"
    return plot_clutch_characteristic(clutch, n_samples=n_samples, thesis_angles={label: r["value"]})


def figure_mesh(mesh, n_periods: float = 3.0):
    """Fig 2.3's analogue with the legible tick span of the thesis figure (its unit is illegible)."""
    r = thesis_reading("Fig 2.3", "stiffness_axis")
    label = f"Zhao (2002) Fig 2.3: ticks {r['lo']:g}–{r['hi']:g} (unit illegible)"
    return plot_mesh_stiffness(mesh, n_periods=n_periods, thesis_ticks=(r["lo"], r["hi"], label))


# ============================================================================ §2.2 engine excitation
def engine_study(tau: EngineTorque, n_samples: int) -> dict[str, Any]:
    """The excitation of eq 4.12 over one crank revolution (2nd-order firing): the regression record ``engine``."""
    t_rev = tau.revolution_period(order=2)
    t = np.linspace(0.0, t_rev, n_samples)
    torque = tau.torque(t)
    return {"period_s": tau.period, "revolution_period_s": t_rev,
            "crank_speed_rpm": tau.crank_speed(2) * 60 / (2 * np.pi),
            "pulses_per_revolution": count_local_maxima(torque), "relative_fluctuation": tau.relative_fluctuation,
            "torque_max_Nm": float(torque.max()), "torque_min_Nm": float(torque.min()),
            "torque_mean_Nm": float(np.trapezoid(torque, t) / t_rev)}


def record_engine(ch, tau: EngineTorque, s: dict[str, Any]) -> None:
    """Regression record ``engine``, ledger rows of Fig 2.2 and eq 4.12, prose values."""
    ch.add("engine", s)
    ch.glue("en_rpm", s["crank_speed_rpm"], ".0f")
    ch.glue_many({"min": s["torque_min_Nm"], "max": s["torque_max_Nm"]}, ".1f", "en_")
    pulses, fl = s["pulses_per_revolution"], s["relative_fluctuation"]
    ch.result("Fig 2.2", ours=fl, fmt=".1%", glue="en_fluct",
              computed="eq 4.12 sampled over one crank revolution (2nd-order firing)",
              test="two maxima per revolution and fluctuation within 25 % +- 5 points", holds=pulses == 2
              and 0.20 <= fl <= 0.30, ours_text=f"{pulses} pulses per revolution; fluctuation {fl:.1%}")
    printed = np.allclose([tau.mean, tau.amplitudes[0], tau.frequencies[0]], [150.0, 40.0, 38.8])
    ch.result("eq 4.12", ours=tau.mean, glue="en_mean",
              computed="the excitation object used by every simulation",
              test="mean, amplitude and frequency equal the printed values", holds=printed,
              ours_text=f"{tau.mean:g} + {tau.amplitudes[0]:g} sin({tau.frequencies[0]:g} t) N m")


# ============================================================================ eq 2.13 clutch damper
def clutch_study(clutch: ClutchDamper, tau: EngineTorque, n_samples: int) -> dict[str, Any]:
    """Stages, continuity and operating point of the clutch damper: the regression record ``clutch``."""
    delta = np.radians(np.linspace(-20.0, 20.0, n_samples))
    slopes = np.round(np.gradient(clutch.torque(delta), delta), 6)
    n_stages = len(np.unique(slopes[np.isin(slopes, [clutch.k1, clutch.k2, clutch.k3, clutch.k4])]))
    jumps = [abs(float(clutch.torque(b + 1e-12) - clutch.torque(b - 1e-12))) for b in clutch.breakpoints]
    windup = clutch.windup(tau.mean)
    windup_range = [clutch.windup(tau.mean - tau.amplitudes[0]), clutch.windup(tau.mean + tau.amplitudes[0])]
    return {"breakpoints_deg": np.degrees(clutch.breakpoints),
            "torque_at_breakpoints_Nm": [float(clutch.torque(b)) for b in clutch.breakpoints],
            "stages_seen": n_stages, "max_jump_at_breakpoint_Nm": max(jumps),
            "windup_at_mean_torque_deg": float(np.degrees(windup)), "windup_range_deg": np.degrees(windup_range)}


def record_clutch(ch, clutch: ClutchDamper, s: dict[str, Any]) -> None:
    """Regression record ``clutch``, ledger row of Fig 2.12, prose values."""
    ch.add("clutch", s)
    lo, hi = s["windup_range_deg"]
    ch.glue_many({"windup": s["windup_at_mean_torque_deg"], "lo": lo, "hi": hi}, ".1f", "cl_")
    beta3 = float(np.degrees(clutch.beta3))
    ok = (s["stages_seen"] == 4 and s["max_jump_at_breakpoint_Nm"] < 1e-6 and np.isclose(beta3, -13.0)
          and s["windup_at_mean_torque_deg"] > 10.0)
    ch.result("Fig 2.12", ours=beta3, fmt=".0f", glue="cl_beta3",
              computed="clutch-damper torque over -20..20 deg (reconstructed stiffnesses)",
              test=("4 distinct slopes, continuous, coast stop at -13 deg, drive travel beyond 10 deg (stiffnesses "
                    "reconstructed, so only the shape is tested)"), holds=ok,
              ours_text=(f"{s['stages_seen']} stages, continuous (max jump {s['max_jump_at_breakpoint_Nm']:.1e} N m), "
                         f"coast stop at {beta3:.0f} deg, drive operating point "
                         f"{s['windup_at_mean_torque_deg']:.1f} deg"))


# ============================================================================ §2.2-2.4 layout and model
def layout_table(tr: Transmission) -> tuple[str, dict[str, Any]]:
    """Markdown table of the laden and unladen pairs of every speed, and the regression record ``layout``."""
    rows = ["| speed | laden pair | unladen pairs: driving shaft → loose member on |", "|---|---|---|"]
    counts = set()
    for n in range(1, tr.n_speeds + 1):
        cfg = tr.speed(n)
        counts.add(len(cfg.unladen))
        rows.append(f"| {n} | {cfg.laden.pair} | "
                    + ", ".join(f"{r.pair}: {r.driving} → {r.driven}" for r in cfg.unladen) + " |")
    numbers = {"n_pairs": len(tr.pairs), "n_synchronizers": len(tr.synchronizers), "unladen_per_speed": sorted(counts),
               "contact_ratios": [p.geometry.eps for p in tr.pairs]}
    return "\n".join(rows), numbers


def record_layout(ch, tr: Transmission) -> None:
    """Regression records ``layout`` and ``baseline_dofs``, ledger rows of Figs 2.1 and 2.4-2.6."""
    table, layout = layout_table(tr)
    ch.add("layout", layout)
    ch.markdown("pt_layout", table)
    rigid = build_baseline(tr, 1, shafts="rigid")
    flexible = build_baseline(tr, 1, shafts="flexible", n_modes=None)
    ch.add("baseline_dofs", {"rigid": rigid.n_dof, "flexible": flexible.n_dof})
    ch.glue("pt_rigid_dofs", ", ".join(rigid.dof_names))
    ch.result("Fig 2.1", ours=len(tr.pairs), glue="pt_pairs",
              computed="schematic of the modelled gearbox drawn from the transmission description",
              test="schematic of our model in place of the photograph; data reconstructed", holds=True,
              ours_text=(f"{len(tr.pairs)} pairs, {len(tr.synchronizers)} synchronisers, "
                         f"{layout['unladen_per_speed'][0]} unladen pairs in every speed"))
    names = " ".join(rigid.dof_names).lower()
    chain = all(key in names for key in ("engine", "input", "output"))
    ch.result("Fig 2.4-2.6", ours=flexible.n_dof, glue="pt_flex_dofs",
              computed="degrees of freedom of the speed-1 baseline model (rigid and flexible shafts)",
              test="rigid chain engine/input/output with 3 DOF and a 29-DOF flexible model",
              holds=chain and rigid.n_dof == 3 and flexible.n_dof == 29,
              ours_text=f"rigid: {', '.join(rigid.dof_names)}; flexible: {flexible.n_dof} DOF")


def stiffness_study(tr: Transmission) -> dict[str, Any]:
    """The laden mesh of pair 1 and the unladen pair of speed 1, pair 2 (Figs 2.3, 2.7).

    Returns ``mesh`` (:class:`~rattle.components.mesh.MeshStiffness`), ``pair`` (the thesis pair), ``clutch``
    and the regression record ``numbers`` (``mesh_pair1``).
    """
    laden = tr.pair(1)
    mesh = pair_mesh_stiffness(laden, "laden")
    in_contact = np.asarray(mesh.pairs_in_contact(np.linspace(0.0, 1.0, 20001)))
    numbers = {"eps": mesh.eps, "mean_N_per_m": mesh.mean, "target_N_per_m": laden.laden_stiffness,
               "ripple": mesh.ripple(), "pairs_min": int(in_contact.min()), "pairs_max": int(in_contact.max()),
               "fraction_with_max_pairs": float(np.mean(in_contact == in_contact.max()))}
    return {"mesh": mesh, "pair": thesis_pair(), "clutch": tr.clutch_damper(), "numbers": numbers}


def record_stiffness(ch, s: dict[str, Any]) -> None:
    """Regression record ``mesh_pair1``, ledger rows of Figs 2.3 and 2.7, prose values."""
    n, mesh, pair2 = s["numbers"], s["mesh"], s["pair"]
    ch.add("mesh_pair1", n)
    ch.glue_many({"eps": n["eps"]}, ".3f", "st_")
    ch.glue_many({"pmin": n["pairs_min"], "pmax": n["pairs_max"]}, None, "st_")
    ch.glue_many({"mean": n["mean_N_per_m"] / 1e6, "target": n["target_N_per_m"] / 1e6}, ".1f", "st_")
    ch.glue("st_ripple", n["ripple"], ".1%")
    ok = (n["pairs_min"] == math.floor(mesh.eps) and n["pairs_max"] == math.ceil(mesh.eps)
          and abs(n["mean_N_per_m"] / n["target_N_per_m"] - 1) < 1e-6 and n["ripple"] > 0)
    ch.result("Fig 2.3", ours=n["ripple"], fmt=".1%", glue="st_fig23",
              computed="Cai tooth-pair stiffness synthesised over the mesh cycle, pair 1 (laden in speed 1)",
              test="pairs in contact alternate between floor(eps) and ceil(eps); mean equals the calibration target",
              holds=ok, ours_text=(f"eps = {mesh.eps:.2f}: {n['pairs_min']}/{n['pairs_max']} pairs, ripple "
                                   f"{n['ripple']:.1%}, mean {n['mean_N_per_m'] / 1e6:.0f} N/um"))
    b = pair2.half_backlash
    dead = float(pair2.contact.force(0.999 * b, 0.0)) == 0.0 and float(pair2.contact.force(1.001 * b, 0.0)) > 0.0
    ch.result("Fig 2.7", ours=2 * b * 1e3, fmt=".2f", glue="st_dead_zone",
              computed="clutch, unladen-pair and laden-pair characteristics from the model objects",
              test="zero force inside +-b, restoring force outside, non-constant laden stiffness",
              holds=dead and n["ripple"] > 0,
              ours_text=f"clutch 4 stages; dead zone {2 * b * 1e3:.2f} mm; laden ripple {n['ripple']:.1%}")


def regimes_study(n_periods: int) -> dict[str, Any]:
    """The exact rattle response of speed 1, pair 2 over ``n_periods`` drive periods (Figs 2.8-2.10).

    Returns ``solution``, ``pair``, ``drive``, ``period`` [s] and the regression record ``numbers`` (``regimes``).
    """
    pair2, drive = thesis_pair(), thesis_drive()
    period = 2 * math.pi / drive.frequencies[0]
    t_end = n_periods * period
    sol = solve_pair_exact(pair2, drive, (0.0, t_end), t_eval=np.linspace(0.0, t_end, 40 * 1024 * n_periods + 1))
    q, b = sol.y[:, 0], pair2.half_backlash
    fractions = {name: float(np.mean(sel)) for name, sel in
                 (("drive", q > b), ("free", np.abs(q) <= b), ("coast", q < -b))}
    impacts = {side: sum(1 for e in sol.events if e.entered and e.side == s)
               for side, s in (("drive", 1), ("coast", -1))}
    numbers = {"time_fraction": fractions, "impacts": impacts, "n_switches": sol.n_switches,
               "max_penetration_um": float(np.max(np.abs(q)) - b) * 1e6,
               "max_force_N": float(np.max(np.abs(sol.extras["force"])))}
    return {"solution": sol, "pair": pair2, "drive": drive, "period": period, "n_periods": n_periods,
            "numbers": numbers}


def record_regimes(ch, s: dict[str, Any]) -> None:
    """Regression record ``regimes``, ledger row of Figs 2.8-2.10, prose values."""
    n = s["numbers"]
    ch.add("regimes", n)
    fr, imp = n["time_fraction"], n["impacts"]
    ch.glue_many({"drive": imp["drive"], "coast": imp["coast"], "switches": n["n_switches"]}, None, "rg_imp_")
    ch.glue_many(fr, ".1%", "rg_fr_")
    ch.glue("rg_force", n["max_force_N"], ".0f")
    ch.glue("rg_pen", n["max_penetration_um"], ".2f")
    ch.result("Fig 2.8-2.10", ours=n["n_switches"], glue="rg_row",
              computed=f"exact rattle response of speed-1 pair 2 over {s['n_periods']} drive periods",
              test="all three regimes visited, impacts on both flanks",
              holds=all(v > 0 for v in fr.values()) and min(imp.values()) > 0,
              ours_text=(f"{imp['drive']} drive / {imp['coast']} coast impacts; time fractions "
                         + ", ".join(f"{k} {v:.0%}" for k, v in fr.items())))


def sensitivity_study(pair, drive, period: float, n_periods: int) -> dict[str, Any]:
    """Growth of a 1e-12 m perturbation of ``q0`` along the exact solution over ``n_periods`` drive periods.

    Returns ``growth`` and the regression record ``numbers`` (``sensitivity``: the growth after each whole period
    and the log growth per period fitted between periods 1 and 3).
    """
    growth = perturbation_growth(pair, drive, (0.0, n_periods * period), delta=1e-12, n_samples=200 * n_periods + 1)
    per_period = {int(k): float(np.interp(k * period, growth.t, growth.growth)) for k in range(1, n_periods + 1)}
    k3 = min(3, n_periods)
    rate = (math.log(per_period[k3]) - math.log(per_period[1])) / (k3 - 1)
    return {"growth": growth, "numbers": {"growth_after_periods": {str(k): v for k, v in per_period.items()},
                                          "log_growth_per_period": rate}}


def record_sensitivity(ch, s: dict[str, Any]) -> None:
    """Regression record ``sensitivity`` and prose values."""
    n = s["numbers"]
    ch.add("sensitivity", n)
    ch.glue("sn_growth", ", ".join(f"{v:.3g}" for v in n["growth_after_periods"].values()))
    ch.glue("sn_factor", math.exp(n["log_growth_per_period"]), ".0f")


def cross_check(pair, drive, period: float) -> dict[str, Any]:
    """The exact solution against LSODA with event restarts over one drive period: regression record
    ``cross_check`` (largest difference in q over b, switch counts)."""
    t1 = np.linspace(0.0, period, 4001)
    ref = solve_pair_exact(pair, drive, (0.0, period), t_eval=t1)
    ode = solve_pair(pair, drive, (0.0, period), method="LSODA", rtol=1e-10, t_eval=t1)
    return {"max_error_over_b": float(np.max(np.abs(ode.y[:, 0] - ref.y[:, 0]))) / pair.half_backlash,
            "switches_exact": ref.n_switches, "switches_lsoda": ode.n_switches}


def record_cross_check(ch, c: dict[str, Any]) -> None:
    """Regression record ``cross_check`` and prose values."""
    ch.add("cross_check", c)
    ch.glue("cc_err", c["max_error_over_b"], ".1e")
    ch.glue_many({"exact": c["switches_exact"], "lsoda": c["switches_lsoda"]}, None, "cc_")


# ============================================================================ page summaries (results first)
def record_excitation_summary(ch, tau: EngineTorque, clutch: ClutchDamper) -> str:
    """Glue ``ex_summary``: what the excitation-and-clutch page finds, from the records ``engine`` and ``clutch``
    already in ``ch`` (Markdown for a ``{glue:md}`` directive under the page's title)."""
    eng, clu = ch.report.numbers["engine"], ch.report.numbers["clutch"]
    petrol, diesel = (thesis_reading("Fig 2.2", k)["value_si"] for k in ("fluct_gasoline", "fluct_diesel"))
    coast = thesis_reading("Fig 2.12", "coast_stop")["value"]
    lo, hi = clu["windup_range_deg"]
    linear = bool(np.all(clutch.stage(np.radians([lo, hi])) == 1))
    beta3 = float(np.degrees(clutch.beta3))
    text = (f"**What this page finds.** The excitation is eq 4.12 as printed, {tau.mean:g} + "
            f"{tau.amplitudes[0]:g} sin({tau.frequencies[0]:g} t) N·m: {eng['pulses_per_revolution']} firing "
            f"pulses per crank revolution and a fluctuation of {eng['relative_fluctuation']:.1%} of the mean, "
            f"against {petrol:.0%} (petrol) and {diesel:.0%} (diesel) in Zhao (2002), §2.2.1. The printed "
            f"frequency implies a crank speed of only {eng['crank_speed_rpm']:.0f} rpm. The clutch law is our "
            f"reconstruction: its coast end is at {beta3:.0f}° (Fig 2.12: {coast:g}°), and at the mean torque it "
            f"winds up {clu['windup_at_mean_torque_deg']:.1f}°; over the fluctuation it moves between {lo:.1f}° "
            f"and {hi:.1f}°, " + ("inside its drive stage K1, so the clutch acts linearly at the thesis's operating "
                                  "point. " if linear else "across stage boundaries, so the clutch is nonlinear at "
                                  "the thesis's operating point. ")
            + "These are inputs and constructions (ledger: implemented as printed), not reproductions.")
    ch.markdown("ex_summary", text)
    return text


def record_model_summary(ch, n_periods: int) -> str:
    """Glue ``pt_summary``: what the powertrain-model page finds, from the records ``layout``, ``baseline_dofs``,
    ``mesh_pair1``, ``regimes`` and ``sensitivity`` already in ``ch`` (``n_periods``: drive periods of the
    contact-regime run)."""
    n = ch.report.numbers
    lay, dofs, mesh, rg, sn = (n[k] for k in ("layout", "baseline_dofs", "mesh_pair1", "regimes", "sensitivity"))
    ticks = thesis_reading("Fig 2.3", "stiffness_axis")
    mean = mesh["mean_N_per_m"] / 1e6
    inside = ticks["lo"] <= mean <= ticks["hi"]
    imp = rg["impacts"]
    text = (f"**What this page finds.** The reconstructed NT350 has {lay['n_pairs']} gear pairs and "
            f"{lay['n_synchronizers']} synchronisers, with {lay['unladen_per_speed'][0]} unladen pairs in every "
            f"speed; its speed-1 baseline has {dofs['rigid']} degrees of freedom with rigid shafts and "
            f"{dofs['flexible']} with flexible ones, the count of Zhao (2002), §4.2 (our shaft discretisation was "
            f"chosen to give it: a construction, not a reproduction). The laden mesh of pair 1 (contact ratio "
            f"{mesh['eps']:.2f}) alternates between {mesh['pairs_min']} and {mesh['pairs_max']} tooth pairs with a "
            f"{mesh['ripple']:.1%} ripple about {mean:.0f} N/µm, "
            + ("inside" if inside else "outside")
            + f" the {ticks['lo']:g}–{ticks['hi']:g} span of the legible ticks of Fig 2.3 (whose unit is "
            f"illegible). The exact solution of the speed-1, pair-2 rattle model visits all three contact regimes "
            f"({imp['drive']} drive-side and {imp['coast']} coast-side impacts in {n_periods} drive periods), and a "
            f"perturbation of its start grows about {math.exp(sn['log_growth_per_period']):.0f}-fold per period: "
            "beyond a few periods only rattle statistics, not time histories, can be compared with the thesis.")
    ch.markdown("pt_summary", text)
    return text
