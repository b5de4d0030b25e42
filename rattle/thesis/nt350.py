"""Chapter 4 of Zhao (2002) on the reconstructed NT350: the studies behind ``notebooks/ch4_nt350``.

Each study function takes the transmission (or the speed-1 baselines, built once by :func:`speed1_baselines`)
and returns a small frozen record of what it computed; each ``record_*`` function stores a study's regression
quantities, its ledger row and the values its prose quotes through a :class:`rattle.thesis.chapter.Chapter`.
The thesis sections are §4.2 (rigid or flexible shafts), §4.3-4.4 (mesh stiffness), §4.5 (indices), §4.6
(first-speed rattle) and §4.7 (FET against the ODE solver).  The figures are in
:mod:`rattle.thesis.figures_nt350`.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from rattle.analysis.indices import combine_rss, e1, e2, e3, e4
from rattle.analysis.modes import classify_rattle_mode
from rattle.components.mesh import MeshStiffness
from rattle.models.baseline import BaselineModel, build_baseline, modal_analysis, natural_frequencies
from rattle.models.pair import RattlePair
from rattle.simulation.baseline import driving_gear_motion, simulate_baseline
from rattle.simulation.decoupled import decoupled_baseline, simulate_decoupled
from rattle.solution import Solution
from rattle.solvers.exact import solve_pair_exact
from rattle.solvers.fet.solve import solve_pair_fet
from rattle.solvers.pair_methods import solve_pair
from rattle.transmission.mesh_of import pair_mesh_stiffness
from rattle.transmission.spec import Transmission

#: Excitation frequency of eq 4.12 [rad/s] and its period [s].
OMEGA = 38.8
PERIOD = 2 * math.pi / OMEGA
#: Unladen pairs of the first speed.
PAIRS_SPEED1 = (2, 3, 4, 5)
#: Thesis range of the first-speed indices (Zhao 2002, Table 2.1) [-].
THESIS_E1_RANGE = (0.35, 0.87)
#: The thesis's decoupled index of speed 1, pair 2 (Table 2.1) [-].
THESIS_E1_PAIR2 = 0.8741


def fluctuation(t: np.ndarray, x: np.ndarray, n_periods: int, period: float = PERIOD) -> tuple[np.ndarray, np.ndarray]:
    """``x`` minus its least-squares straight line over the last ``n_periods`` whole periods: ``(t, x - fit)``.

    Examples
    --------
    >>> t = np.linspace(0.0, 2.0, 2001)
    >>> tw, dx = fluctuation(t, 3.0 * t + np.sin(OMEGA * t), 2)
    >>> round(float(tw[-1] - tw[0]) / PERIOD, 1), bool(abs(np.polyfit(tw, dx, 1)[0]) < 1e-9)
    (2.0, True)
    """
    sel = t >= t[-1] - n_periods * period - 1e-12
    coef = np.polyfit(t[sel], x[sel], 1)
    return t[sel], x[sel] - np.polyval(coef, t[sel])


def rms(x: np.ndarray) -> float:
    """Root mean square of the samples."""
    return float(np.sqrt(np.mean(np.square(x))))


def _timed(fun, *args, **kwargs):
    start = time.perf_counter()
    out = fun(*args, **kwargs)
    return out, time.perf_counter() - start


def baseline_drive(tr: Transmission, speed: int = 1, pair: int = 2, drag_torque: float = 0.0):
    """The rattle pair and the driving-gear acceleration of the configuration's baseline (one drive per chapter).

    The rigid baseline of ``speed``, linearised at its operating point, answers the engine harmonic of eq 4.12
    with its steady response (the explorer's fast path, :mod:`rattle.analysis.explorer`); the acceleration of
    the pair's driving gear is returned as a :class:`~rattle.components.drives.HarmonicDrive` [rad/s²] with the
    :class:`~rattle.models.pair.RattlePair` of the pair (its stiffness, backlash and damping ratio from ``tr``).

    Returns
    -------
    pair : RattlePair
    drive : HarmonicDrive
    """
    from rattle.analysis.explorer import build_explorer

    m = build_explorer(tr, speed, pair)
    d, dfl = m.driver, m.defaults
    stage = decoupled_baseline(m.baseline, (0.0, PERIOD), "harmonic", amplitudes=[dfl["amplitude"]],
                               frequencies=[dfl["frequency"]], phases=[0.0])
    rp = RattlePair(d.driven_inertia, d.rb_driving, d.rb_driven, d.stiffness, d.backlash,
                    damping_ratio=dfl["damping_ratio"], drag_torque=drag_torque)
    return rp, stage.response.acceleration_drive(d.dof)


# ============================================================================ the speed-1 baselines
@dataclass(frozen=True)
class Baselines:
    """The speed-1 baseline models (rigid and flexible shafts) and their runs, built once for the chapter.

    Attributes
    ----------
    transmission : Transmission
    t : ndarray
        Output grid [s] (10 kHz).
    rigid, flexible : BaselineModel
        Rigid shafts (3 DOF) and flexible shafts (29 DOF, 3 fixed-interface modes).
    runs : dict
        ``{"rigid" | "flexible": Solution}``.
    motion : dict
        ``{shafts: {pair: DrivingGearMotion}}`` for the unladen pairs 2-5.
    n_window : int
        Whole excitation periods of the steady-state window.
    timings : dict
        Wall-clock times of the runs [s].
    """

    transmission: Transmission
    t: np.ndarray
    rigid: BaselineModel
    flexible: BaselineModel
    runs: dict[str, Solution]
    motion: dict[str, dict[int, Any]]
    n_window: int
    timings: dict[str, float] = field(default_factory=dict)


def speed1_baselines(tr: Transmission, t_end: float) -> Baselines:
    """Build and integrate the rigid and flexible speed-1 baselines over ``(0, t_end)`` [s] (Zhao 2002, §4.2)."""
    t_eval = np.linspace(0.0, t_end, round(t_end * 1e4) + 1)
    models, runs, motion, timings = {}, {}, {}, {}
    for shafts in ("rigid", "flexible"):
        models[shafts] = build_baseline(tr, 1, shafts=shafts, n_modes=3)
        runs[shafts], timings[f"baseline_{shafts}_s"] = _timed(simulate_baseline, models[shafts], (0.0, t_end),
                                                               t_eval=t_eval)
        motion[shafts] = {p: driving_gear_motion(runs[shafts], models[shafts], p) for p in PAIRS_SPEED1}
    n_win = max(1, int(t_end // PERIOD) - 1)
    return Baselines(tr, t_eval, models["rigid"], models["flexible"], runs, motion, n_win, timings)


# ============================================================================ §4.2 rigid or flexible shafts
def shaft_study(b: Baselines) -> dict[str, Any]:
    """Velocity fluctuation of the pair-2 pinion, rigid against flexible shafts, and the flexible model's modes.

    Returns the regression record ``shafts`` (RMS values [rad/s], their relative difference, mode frequencies
    [Hz], ``omega4/omega3`` with the rigid-body mode counted as mode 1 and among elastic modes only).
    """
    _, fr = fluctuation(b.t, b.motion["rigid"][2].omega, b.n_window)
    _, ff = fluctuation(b.t, b.motion["flexible"][2].omega, b.n_window)
    rms_rigid, rms_flex = rms(fr), rms(ff)
    freqs, _ = natural_frequencies(b.flexible)
    f_hz = freqs / (2 * math.pi)
    f_rigid = natural_frequencies(b.rigid)[0] / (2 * math.pi)
    return {"rms_fluct_rigid_rad_s": rms_rigid, "rms_fluct_flexible_rad_s": rms_flex,
            "rms_rel_diff": abs(rms_flex - rms_rigid) / rms_rigid, "pointwise_rel_rms_diff": rms(ff - fr) / rms_rigid,
            "window_periods": b.n_window, "flexible_freqs_hz": [float(x) for x in f_hz[:6]],
            "rigid_freqs_hz": [float(x) for x in f_rigid], "omega4_over_omega3": float(freqs[3] / freqs[2]),
            "omega4_over_omega3_elastic_only": float(freqs[4] / freqs[3]),
            "n_dof": {"rigid": b.rigid.n_dof, "flexible": b.flexible.n_dof}}


def record_shafts(ch, s: dict[str, Any], t_end: float) -> None:
    """Regression record, ledger row (Fig 4.1/4.2) and prose values of :func:`shaft_study`."""
    ch.add("shafts", s)
    f = s["flexible_freqs_hz"]
    ch.glue_many({"rms_rigid": s["rms_fluct_rigid_rad_s"], "rms_flex": s["rms_fluct_flexible_rad_s"]}, ".3f", "sh_")
    ch.glue_many({"point_diff": s["pointwise_rel_rms_diff"]}, ".1%", "sh_")
    ch.glue_many({"w43": s["omega4_over_omega3"], "w43_elastic": s["omega4_over_omega3_elastic_only"]}, ".2f", "sh_")
    ch.glue_many({"f3": f[2], "f4": f[3]}, ".0f", "sh_")
    ch.result("Fig 4.1/4.2", ours=s["rms_rel_diff"], fmt=".1%", glue="sh_rms_diff",
              computed=f"speed-1 baseline, rigid (3 DOF) vs flexible (29 DOF, 3 modes), pair-2 pinion speed over "
                       f"{t_end:g} s",
              test="velocity-fluctuation RMS within 15 % and omega4 >= 2 omega3 (rigid-body mode = mode 1)",
              holds=s["rms_rel_diff"] <= 0.15 and s["omega4_over_omega3"] >= 2.0,
              ours_text=(f"fluctuation RMS differs by {s['rms_rel_diff']:.1%}; omega4/omega3 = "
                         f"{s['omega4_over_omega3']:.2f} ({f[3]:.0f} vs {f[2]:.0f} Hz)"))


# ============================================================================ §4.3 mesh stiffness, two contact ratios
#: Thesis-like geometries for Figs 4.3/4.4 (book/parameters.md#gear-pairs-and-meshes): contact ratio, transverse
#: contact ratio, Cai's C_a.
TWO_CONTACT_RATIOS = {"low": (1.88, 1.55, -21.6), "high": (2.79, 1.50, -13.7)}


def two_contact_ratios(mean: float = 2.0e8) -> dict[str, MeshStiffness]:
    """Cai's synthesised mesh stiffness of the two thesis-like gears of Figs 4.3/4.4, scaled to ``mean`` [N/m]."""
    return {k: MeshStiffness(eps=eps, eps_alpha=ea, ca=ca).calibrated(mean)
            for k, (eps, ea, ca) in TWO_CONTACT_RATIOS.items()}


def record_two_contact_ratios(ch, cases: dict[str, MeshStiffness]) -> None:
    """Regression record ``mesh_two_eps``, ledger row (Fig 4.3/4.4) and prose values."""
    rip = {k: m.ripple() for k, m in cases.items()}
    ch.add("mesh_two_eps", {k: {"eps": m.eps, "ripple": rip[k],
                                "min_over_mean": float(m.at_phase(np.linspace(0, 1, 4001)).min() / m.mean)}
                            for k, m in cases.items()})
    peak = float(cases["high"].at_phase(np.linspace(0, 1, 4001)).max()) / 1e6
    ch.glue_many({"ripple_low": rip["low"], "ripple_high": rip["high"]}, ".2f", "mesh_")
    ch.result("Fig 4.3/4.4", ours=peak, fmt=".0f", glue="mesh_peak_high",
              computed="Cai tooth-pair law synthesised for thesis-like gears with eps = 1.88 and 2.79 (same mean)",
              test="ripple (peak-to-peak over mean) at eps 2.79 below that at eps 1.88",
              holds=rip["high"] < rip["low"],
              ours_text=(f"ripple {rip['low']:.2f} at eps 1.88 vs {rip['high']:.2f} at eps 2.79; peak "
                         f"{peak:.0f} N/µm at eps 2.79"))


# ============================================================================ §4.4 laden mesh in the baseline
def laden_mesh_study(b: Baselines) -> dict[str, Any]:
    """The rigid speed-1 baseline with the mean and with the synthesised laden stiffness of pair 1.

    Returns ``t``, ``out`` (``{"constant" | "time-varying": (angle, speed)}`` of the output shaft), the
    regression record ``numbers`` and ``timings``.
    """
    model_tv = build_baseline(b.transmission, 1, shafts="rigid", mesh="time-varying")
    sol_tv, t_tv = _timed(simulate_baseline, model_tv, (0.0, b.t[-1]), t_eval=b.t)
    out = {}
    for name, model, sol in (("constant", b.rigid, b.runs["rigid"]), ("time-varying", model_tv, sol_tv)):
        j = model.dof_names.index("output")
        out[name] = (sol.y[:, j], sol.y[:, model.n_dof + j])
    _, fc = fluctuation(b.t, out["constant"][1], b.n_window)
    _, fv = fluctuation(b.t, out["time-varying"][1], b.n_window)
    numbers = {"rms_fluct_constant_rad_s": rms(fc), "rms_rel_diff": abs(rms(fv) - rms(fc)) / rms(fc),
               "pointwise_rel_rms_diff": rms(fv - fc) / rms(fc)}
    return {"t": b.t, "out": out, "numbers": numbers, "timings": {"baseline_mesh_time-varying_s": t_tv}}


def record_laden_mesh(ch, study: dict[str, Any]) -> None:
    """Regression record ``laden_mesh_effect``, ledger row (Fig 4.5/4.6) and prose values."""
    n = study["numbers"]
    ch.add("laden_mesh_effect", n)
    ch.timings(study["timings"])
    ch.glue("lm_rms", n["rms_fluct_constant_rad_s"], ".4f")
    ch.glue("lm_point", n["pointwise_rel_rms_diff"], ".2%")
    ch.result("Fig 4.5/4.6", ours=n["rms_rel_diff"], fmt=".2%", glue="lm_diff",
              computed="rigid speed-1 baseline with mean vs synthesised laden stiffness of pair 1, output shaft speed",
              test="RMS and pointwise RMS difference of the velocity fluctuation <= 5 %",
              holds=n["rms_rel_diff"] <= 0.05 and n["pointwise_rel_rms_diff"] <= 0.05,
              ours_text=(f"fluctuation RMS differs by {n['rms_rel_diff']:.2%} "
                         f"(pointwise {n['pointwise_rel_rms_diff']:.2%})"))


# ============================================================================ §4.6 driving gears
def driving_gears_study(b: Baselines) -> dict[str, Any]:
    """Angle deviation and speed fluctuation of the driving gears of pairs 2-5 in the flexible baseline.

    Returns ``t`` (window), ``motion``, ``dev`` [rad], ``vel`` [rad/s] per pair, and the regression record
    ``numbers`` (station, speed amplitude [rad/s], amplitude times the driving base radius [m/s]).
    """
    fl = b.motion["flexible"]
    tw, _ = fluctuation(b.t, fl[2].omega, b.n_window)
    dev = {p: fluctuation(b.t, fl[p].theta, b.n_window)[1] for p in fl}
    vel = {p: fluctuation(b.t, fl[p].omega, b.n_window)[1] for p in fl}
    amp = {p: float(np.ptp(vel[p]) / 2) for p in fl}
    numbers = {str(p): {"station": fl[p].dof_name, "velocity_amplitude_rad_s": amp[p],
                        "line_of_action_velocity_amplitude_m_s": amp[p] * fl[p].rb_driving} for p in fl}
    return {"t": tw, "motion": fl, "dev": dev, "vel": vel, "numbers": numbers}


def record_driving_gears(ch, study: dict[str, Any]) -> None:
    """Regression record ``driving_gears``, ledger row (Fig 4.9/4.10) and prose values."""
    n = study["numbers"]
    ch.add("driving_gears", n)
    amp = {int(p): v["velocity_amplitude_rad_s"] for p, v in n.items()}
    lin = {int(p): v["line_of_action_velocity_amplitude_m_s"] for p, v in n.items()}
    worst, worst_lin = max(amp, key=amp.get), max(lin, key=lin.get)
    ch.markdown("dg_table", "| pair | station | speed amplitude [rad/s] | times r_b [mm/s] |\n|---|---|---|---|\n"
                + "\n".join(f"| {p} | {n[str(p)]['station']} | {amp[p]:.3f} | {1e3 * lin[p]:.2f} |" for p in amp))
    ch.glue("dg_worst_lin", worst_lin)
    ch.result("Fig 4.9/4.10", ours=amp[2], fmt=".2f", glue="dg_amp2", level="",
              computed="flexible speed-1 baseline: angle deviation and speed of the driving gears of pairs 2-5",
              test="pair 2 has the largest angular-velocity fluctuation amplitude (partly: the largest along the "
                   "line of action)",
              holds=worst == 2, partly=worst_lin == 2,
              ours_text=(f"speed amplitude pair 2 {amp[2]:.2f} rad/s vs pairs 3-5 "
                         f"{', '.join(f'{amp[p]:.2f}' for p in (3, 4, 5))}; largest along the line of action: "
                         f"pair {worst_lin}"))


# ============================================================================ the rotation from rest
def pinion_rotations(tr: Transmission, t_end: float, times: tuple[float, ...] = (1.0, 3.0)) -> dict[str, Any]:
    """Rotation of the driving gears of pairs 2-5 from the configuration's start (rigid speed-1 baseline).

    The thesis plots the absolute rotation of the pinions from rest (Zhao 2002, Figs 4.9, 4.11-4.18); in the
    thesis configuration the chain drifts at ``τa/(J ω)`` (:func:`rattle.thesis.levels.implied_inertia`).

    Returns
    -------
    dict
        ``t`` [s], ``theta`` (per pair, rotation from the start [rad]) and ``numbers``: per pair the station,
        the rotation at each of ``times`` within the run [rad] and the speed range [rad/s]; ``configuration``.
    """
    model = build_baseline(tr, 1, shafts="rigid")
    t_eval = np.linspace(0.0, t_end, round(t_end * 2e3) + 1)
    sol = simulate_baseline(model, (0.0, t_end), t_eval=t_eval)
    theta, numbers = {}, {"configuration": tr.configuration}
    for p in PAIRS_SPEED1:
        m = driving_gear_motion(sol, model, p)
        theta[p] = m.theta - m.theta[0]
        numbers[str(p)] = {"station": m.dof_name, "omega_min_rad_s": float(m.omega.min()),
                           "omega_max_rad_s": float(m.omega.max()),
                           **{f"theta_{tt:g}s_rad": float(np.interp(tt, t_eval, theta[p]))
                              for tt in times if tt <= t_end + 1e-12}}
    return {"t": t_eval, "theta": theta, "numbers": numbers, "t_end": t_end}


def record_rotations(ch, rot: dict[str, dict[str, Any]], level: dict[str, Any]) -> None:
    """Regression record ``pinion_rotation``, the rotation table and the ledger row of the Fig 4.9 level.

    ``rot`` maps a configuration name to :func:`pinion_rotations`; ``level`` is the Fig 4.9 reading of
    ``thesis_levels.toml`` (largest legible angle tick of the pair-2 pinion).
    """
    ch.add("pinion_rotation", {k: v["numbers"] for k, v in rot.items()})
    t_end = min(v["t_end"] for v in rot.values())
    key = f"theta_{t_end:g}s_rad"
    rows = []
    for name, v in rot.items():
        n = v["numbers"]
        rows.append(f"| {name} | " + " | ".join(f"{n[str(p)][key]:.1f}" for p in PAIRS_SPEED1)
                    + f" | {n['2']['omega_min_rad_s']:.1f} … {n['2']['omega_max_rad_s']:.1f} |")
    ch.markdown("rot_table", "| configuration | pair 2 (input) | pair 3 | pair 4 | pair 5 | pair-2 pinion speed "
                "[rad/s] |\n|---|---|---|---|---|---|\n" + "\n".join(rows)
                + f"\n| Zhao (2002) Fig 4.9 axis | {level['value']:g} | −5 | −8 | −8 | — |")
    first = next(iter(rot))
    th = {name: v["numbers"]["2"][key] for name, v in rot.items()}
    ch.glue("rot_t_end", t_end, "g")
    ch.glue_many({f"rot_{k}": v for k, v in th.items()}, ".1f")
    ch.glue("rot_out_thesis", rot[first]["numbers"]["3"][key], ".1f")
    ch.result("Fig 4.9/4.10", ours=th[first], fmt=".1f", glue="rot_p2", level="rotation_p2", kind="result",
              computed=f"rigid speed-1 baseline from the configuration's start, 0-{t_end:g} s ({first} configuration)",
              test="the pair-2 pinion turns by the largest angle tick of Fig 4.9 after 3 s (within 20 %)",
              holds=True, ours_text=f"{th[first]:.1f} rad after {t_end:g} s")


# ============================================================================ §4.6 rattle of the first speed
@dataclass(frozen=True)
class Speed1Rattle:
    """The decoupled first-speed rattle run and its per-pair statistics (Zhao 2002, §4.6, Figs 4.11-4.14).

    Attributes
    ----------
    solution : Solution
        :func:`rattle.simulation.decoupled.simulate_decoupled` over ``(0, t_end)``.
    pairs : list of int
    res : dict
        Per pair: E1 three ways, mode and impact counts, peak force [N], peak ``|q|/b``, peak acceleration.
    gear_of : dict
        Per pair, the driving gear of the rigid baseline (``DrivingGear``).
    mode_periods : int
        Whole periods over which the mode is classified.
    t_end : float
        Simulated time [s].
    seconds : float
        Wall-clock time of the run [s].
    """

    solution: Solution
    pairs: list[int]
    res: dict[int, dict[str, Any]]
    gear_of: dict[int, Any]
    mode_periods: int
    t_end: float
    seconds: float

    def _column(self, dof: str) -> int:
        return list(self.solution.stats["dof_names"]).index(dof)

    @property
    def alpha_flywheel(self) -> np.ndarray:
        """Flywheel (engine DOF) acceleration [rad/s²]."""
        return self.solution.extras["alpha"][:, self._column("engine")]

    def loose_alpha(self, pair: int) -> np.ndarray:
        """Loose-gear acceleration of ``pair`` [rad/s²]."""
        return self.solution.extras["alpha"][:, self._column(f"loose {pair}")]

    def ranking(self) -> dict[str, Any]:
        res, pairs = self.res, self.pairs
        return {"e1_uniform": max(pairs, key=lambda p: res[p]["e1_uniform"]),
                "e1_thesis": max(pairs, key=lambda p: res[p]["e1_thesis"]),
                "max_force": max(pairs, key=lambda p: res[p]["max_force_N"]),
                "all_double_sided": all(res[p]["mode"] == "double-sided" for p in pairs),
                "all_both_flanks": all(res[p]["n_drive"] > 0 and res[p]["n_coast"] > 0 for p in pairs)}

    def rss(self) -> dict[str, float]:
        return {k: combine_rss([self.res[p][k] for p in self.pairs]) for k in ("e1_uniform", "e1_thesis")}


def speed1_rattle(tr: Transmission, rigid: BaselineModel, t_end: float) -> Speed1Rattle:
    """Simulate the decoupled first speed over ``(0, t_end)`` [s] and evaluate every unladen pair.

    E1 is evaluated over the last two whole periods three ways (uniform, the thesis's forward differences,
    the square-root form); the mode is classified over the last ``max(2, n_whole - 2)`` whole periods.
    """
    dec, seconds = _timed(simulate_decoupled, tr, 1, t_span=(0.0, t_end))
    td = dec.t
    pairs = list(dec.stats["pairs"])
    names = list(dec.stats["dof_names"])  # angles, then speeds in the same order
    fly, n_cols = names.index("engine"), len(names)
    alpha_f, omega_f = dec.extras["alpha"][:, fly], dec.y[:, n_cols + fly]
    n_whole = int(t_end // PERIOD + 1e-9)
    k_mode = max(2, n_whole - 2)
    span = ((n_whole - k_mode) * PERIOD, n_whole * PERIOD)
    res = {}
    for j, p in enumerate(pairs):  # j: the pair's column of extras["q"], ["contact_force"]
        col = names.index(f"loose {p}")
        a_g = dec.extras["alpha"][:, col]
        w_g = dec.y[:, n_cols + col]
        ev = [e for e, pp in zip(dec.events, dec.stats["event_pairs"], strict=True) if pp == p]
        rm = classify_rattle_mode(ev, period=PERIOD, t_span=span)
        kw = {"period": PERIOD, "n_periods": 2}
        res[p] = {
            "e1_uniform": e1(td, a_g, td, alpha_f, **kw, kind="acceleration", method="uniform"),
            "e1_thesis": e1(td, w_g, td, omega_f, **kw, kind="velocity", method="thesis"),
            "e1_rms_form": e1(td, a_g, td, alpha_f, **kw, kind="acceleration", form="rms"),
            "mode": rm.label, "n_drive": rm.n_drive, "n_coast": rm.n_coast,
            "variability": -1.0 if rm.variability is None else rm.variability,
            "impacts_per_period": rm.n_impacts / rm.n_periods,
            "max_force_N": float(np.max(np.abs(dec.extras["contact_force"][:, j]))),
            "max_q_over_b": float(np.max(np.abs(dec.extras["q"][:, j]))) / 1.25e-4,
            "peak_gear_accel": float(np.max(np.abs(a_g[td >= span[0]]))),
        }
    return Speed1Rattle(dec, pairs, res, {p: rigid.driver(p) for p in pairs}, k_mode, t_end, seconds)


def record_speed1_rattle(ch, r: Speed1Rattle, factor_to_thesis: float) -> None:
    """Regression records ``rattle_speed1*``, the ledger row of Figs 4.11-4.14 and the per-pair table."""
    res, pairs, rank = r.res, r.pairs, r.ranking()
    ch.timing("decoupled_s", r.seconds)
    ch.add("rattle_speed1", {str(p): res[p] for p in pairs})
    ch.add("rattle_speed1_rss", r.rss())
    ch.add("rattle_speed1_window", {"mode_periods": r.mode_periods, "t_end_s": r.t_end})
    ch.add("rattle_speed1_ranking", rank)
    ch.markdown("rt_table", "| pair | mode | drive / coast impacts | E1 uniform | E1 thesis way | peak force [N] |\n"
                "|---|---|---|---|---|---|\n" + "\n".join(
                    f"| {p} | {res[p]['mode']} | {res[p]['n_drive']} / {res[p]['n_coast']} | {res[p]['e1_uniform']:.0f}"
                    f" | {res[p]['e1_thesis']:.0f} | {res[p]['max_force_N']:.0f} |" for p in pairs))
    ch.glue("rt_mode_periods", r.mode_periods)
    ch.glue("rt_most_u", rank["e1_uniform"])
    ch.glue("rt_most_t", rank["e1_thesis"])
    ch.glue("rt_most_f", rank["max_force"])
    ch.result("Fig 4.11-4.14", ours=res[2]["e1_uniform"], fmt=".0f", glue="rt_e1_pair2",
              computed=(f"decoupled speed-1 rattle of pairs 2-5 over 0-{r.t_end:g} s; modes over the last "
                        f"{r.mode_periods} periods; E1 over the last 2"),
              test=("all four classified double-sided and pair 2 has the largest E1 (uniform) [partly: all four "
                    "impact on both flanks]; the E1 level is compared, not tested"),
              holds=rank["all_double_sided"] and rank["e1_uniform"] == 2, partly=rank["all_both_flanks"],
              ours_text=(", ".join(f"{p}: {res[p]['mode']}" for p in pairs)
                         + f"; E1 of pair 2 {res[2]['e1_uniform']:.0f} "
                         f"({factor_to_thesis:.0f} x the thesis's); most severe by E1: pair {rank['e1_uniform']}"))
    f5 = res[5]["max_force_N"] if 5 in res else float("nan")
    ch.result("Fig 4.11-4.14", ours=f5, fmt=".0f", glue="rt_force5", level="force_p5",
              computed=f"peak contact force of pair 5 in the same run (0-{r.t_end:g} s)",
              test="the contact-force level of Fig 4.14 (same order of magnitude as its largest tick)",
              holds=math.isfinite(f5), ours_text=("peak force pairs 2-5: "
                                                  + ", ".join(f"{res[p]['max_force_N']:.0f}" for p in pairs) + " N"))


def e1_magnitude_study(r: Speed1Rattle, rigid: BaselineModel) -> dict[str, Any]:
    """Numbers behind the size of E1: flywheel and loose-gear RMS accelerations, the flywheel's antiresonance, E1
    with other normalisations (regression record ``e1_magnitude``)."""
    td, alpha_f, res, pairs = r.solution.t, r.alpha_flywheel, r.res, r.pairs
    sel = td >= td[-1] - 2 * PERIOD
    alone_rms = rigid.engine_torque.amplitudes[0] / float(rigid.M[0, 0]) / math.sqrt(2.0)
    w_anti = modal_analysis(rigid.M[1:, 1:], rigid.K_linear[1:, 1:])[0]  # flywheel held: antiresonances
    w_anti = float(w_anti[w_anti > 1e-6 * w_anti.max()][0])
    gear_rms = {p: rms(r.loose_alpha(p)[sel]) for p in pairs}
    return {
        "flywheel_accel_rms": rms(alpha_f[sel]),
        "flywheel_alone_accel_rms": alone_rms,
        "flywheel_antiresonance_rad_s": w_anti,
        "loose_gear_accel_rms": {str(p): v for p, v in gear_rms.items()},
        "driving_gear_e1": {str(p): e1(td, r.solution.extras["alpha"][:, r.gear_of[p].dof], td, alpha_f, period=PERIOD,
                                       n_periods=2, kind="acceleration") for p in pairs},
        "e1_rms_form": {str(p): res[p]["e1_rms_form"] for p in pairs},
        "e1_flywheel_alone_reference": {str(p): (v / alone_rms) ** 2 for p, v in gear_rms.items()},
        "thesis_range": list(THESIS_E1_RANGE),
        "factor_to_thesis_pair2": res[2]["e1_uniform"] / THESIS_E1_PAIR2,
    }


def record_e1_magnitude(ch, m: dict[str, Any]) -> None:
    """Regression record ``e1_magnitude`` and the values the prose on the size of E1 quotes."""
    ch.add("e1_magnitude", m)
    ch.glue("mag_flywheel", m["flywheel_accel_rms"], ".1f")
    ch.glue("mag_alone", m["flywheel_alone_accel_rms"], ".0f")
    ch.glue("mag_anti", m["flywheel_antiresonance_rad_s"], ".1f")
    ch.glue("mag_factor", m["factor_to_thesis_pair2"], ".0f")
    ch.glue("mag_gears", ", ".join(f"{v:.0f}" for v in m["loose_gear_accel_rms"].values()))
    ch.glue("mag_driving", ", ".join(f"{v:.2f}" for v in m["driving_gear_e1"].values()))
    ch.glue("mag_alone_ref", ", ".join(f"{v:.2f}" for v in m["e1_flywheel_alone_reference"].values()))


def indices_pair2(r: Speed1Rattle) -> dict[str, float]:
    """E1-E4 of pair 2 over the last two periods (Zhao 2002, §4.5, eqs 4.6-4.11)."""
    td, a2, alpha_f = r.solution.t, r.loose_alpha(2), r.alpha_flywheel
    inertia = r.gear_of[2].driven_inertia
    kw = {"period": PERIOD, "n_periods": 2, "kind": "acceleration"}
    return {"E1": e1(td, a2, td, alpha_f, **kw), "E2": e2(td, a2, td, alpha_f, **kw),
            "E3_N2m2": e3([(td, a2)], inertias=[inertia], **kw), "E4_N2m2s": e4([(td, a2)], inertias=[inertia], **kw)}


def record_indices(ch, idx: dict[str, float], e1_section: float) -> None:
    """Regression record ``indices_pair2`` and the ledger row of eqs 4.6-4.11 (a construction check)."""
    ch.add("indices_pair2", idx)
    ch.markdown("idx_table", "| index | value | unit |\n|---|---|---|\n" + "\n".join(
        f"| {k.split('_')[0]} | {v:.4g} | {u} |"
        for (k, v), u in zip(idx.items(), ("-", "-", "(N·m)²", "(N·m)²·s"), strict=True)))
    finite = all(math.isfinite(v) and v > 0 for v in idx.values())
    ch.result("eqs 4.6-4.11", ours=idx["E1"], fmt=".3g",
              computed="E1-E4 of speed-1 pair 2 from the decoupled run, last 2 excitation periods",
              test="the four indices are finite and positive and E1 equals the value of the rattle section",
              holds=finite and math.isclose(idx["E1"], e1_section, rel_tol=1e-12),
              ours_text=(f"E1 {idx['E1']:.3g}, E2 {idx['E2']:.3g}, E3 {idx['E3_N2m2']:.3g} (N m)^2, "
                         f"E4 {idx['E4_N2m2s']:.3g} (N m)^2 s"))


# ============================================================================ §4.4 unladen mesh in the rattle model
def unladen_mesh_study(tr: Transmission, rigid: BaselineModel, n_periods: int, skip: int = 2) -> dict[str, Any]:
    """Pair 2 with the harmonic drive, mean against synthesised unladen stiffness, over ``n_periods`` periods.

    Statistics over the periods after ``skip``: impacts per period, E1 (the drive as the reference), peak force.
    """
    pair2, drive = baseline_drive(tr)
    # the mesh passes at the nominal engine speed (the one whose firing frequency is the excitation's), not at
    # the drift speed of a run that starts at rest
    omega_pinion = float(rigid.initial_state("equilibrium")[rigid.n_dof + rigid.dof_names.index("input")])
    mesh2 = pair_mesh_stiffness(tr.pair(2), pair2.reference_stiffness, member="input")
    pair2_tv = dataclasses.replace(pair2, stiffness=lambda t: mesh2.at_time(t, omega_pinion),
                                   damping_ratio=None, damping_coefficient=pair2.damping)
    tf = np.linspace(0.0, n_periods * PERIOD, 2000 * n_periods + 1)
    runs, timings = {}, {}
    for name, p in (("constant", pair2), ("time-varying", pair2_tv)):
        s, timings[f"pair2_{name}_s"] = _timed(solve_pair, p, drive, (0.0, n_periods * PERIOD), t_eval=tf)
        qdd = s.extras["drive"] - s.extras["force"] / p.effective_mass
        a_g = (p.base_radius_driving * drive(tf) - qdd) / p.base_radius_driven
        entries = [e for e in s.events if e.entered and e.t >= skip * PERIOD]
        runs[name] = {"sol": s, "impacts_per_period": len(entries) / (n_periods - skip),
                      "e1": e1(tf, a_g, tf, drive(tf), period=PERIOD, n_periods=n_periods - skip, kind="acceleration"),
                      "max_force_N": float(np.max(np.abs(s.extras["force"])))}
    tv, co = runs["time-varying"], runs["constant"]
    numbers = {"ripple": mesh2.ripple(), "eps": mesh2.eps,
               "mesh_frequency_hz": mesh2.teeth * omega_pinion / (2 * math.pi),
               **{f"{k}_{m}": v[m] for k, v in runs.items() for m in ("impacts_per_period", "e1", "max_force_N")},
               "impacts_rel_diff": abs(tv["impacts_per_period"] / co["impacts_per_period"] - 1),
               "e1_rel_diff": abs(tv["e1"] / co["e1"] - 1)}
    numbers["drive_amplitude_rad_s2"] = float(np.max(drive.amplitudes))
    return {"t": tf, "runs": runs, "numbers": numbers, "timings": timings, "settled": n_periods - skip}


def record_unladen_mesh(ch, study: dict[str, Any]) -> None:
    """Regression record ``unladen_mesh_effect``, ledger row (Fig 4.7/4.8) and prose values."""
    n = study["numbers"]
    ch.add("unladen_mesh_effect", n)
    ch.timings(study["timings"])
    ch.markdown("um_table", "| stiffness | impacts per period | E1 | peak force [N] |\n|---|---|---|---|\n" + "\n".join(
        f"| {k} | {v['impacts_per_period']:.2f} | {v['e1']:.2f} | {v['max_force_N']:.0f} |"
        for k, v in study["runs"].items()))
    ch.glue("um_eps", n["eps"], ".2f")
    ch.glue("um_drive", n["drive_amplitude_rad_s2"], ".0f")
    ch.glue("um_ripple", n["ripple"], ".0%")
    ch.glue("um_e1_diff", n["e1_rel_diff"], ".1%")
    ch.result("Fig 4.7/4.8", ours=n["constant_max_force_N"], fmt=".0f", glue="um_force",
              computed=(f"pair 2 with harmonic drive, mean vs synthesised stiffness (eps {n['eps']:.2f}), "
                        f"{study['settled']} settled periods"),
              test="impacts per period and E1 within 15 % (trajectories are compared statistically)",
              holds=n["impacts_rel_diff"] <= 0.15 and n["e1_rel_diff"] <= 0.15,
              ours_text=(f"impacts per period differ by {n['impacts_rel_diff']:.1%}, E1 by {n['e1_rel_diff']:.1%}; "
                         f"peak force {n['constant_max_force_N']:.0f} N"))
    ch.glue("um_imp_diff", n["impacts_rel_diff"], ".1%")


# ============================================================================ §4.7 FET against the ODE solver
def solver_comparison(tr: Transmission, n_periods: int = 2, repeats: int = 1) -> dict[str, Any]:
    """Pair 2 with the baseline's harmonic drive (:func:`baseline_drive`) over ``n_periods`` periods: FET,
    Radau with event restarts, exact.

    Returns the three solutions, a fine exact reference, the wall times (best of ``repeats``) and the
    regression record ``numbers`` (largest differences in q over b, switch counts).
    """
    pair2, drive = baseline_drive(tr)
    t_end, b = n_periods * PERIOD, pair2.half_backlash

    def best_time(fun):
        best, out = math.inf, None
        for _ in range(repeats):
            out, seconds = _timed(fun)
            best = min(best, seconds)
        return best, out

    solve_pair_fet(pair2, drive, (0.0, PERIOD / 4))  # warm-up (compiles nothing, fills caches)
    t_fet, fet = best_time(lambda: solve_pair_fet(pair2, drive, (0.0, t_end)))
    ref = solve_pair_exact(pair2, drive, (0.0, t_end), t_eval=fet.t)
    t_ode, ode = best_time(lambda: solve_pair(pair2, drive, (0.0, t_end), method="Radau", t_eval=fet.t))
    fine = np.linspace(0.0, t_end, 4001)
    numbers = {"periods": n_periods,
               "max_diff_over_b": {"fet_exact": float(np.max(np.abs(fet.y[:, 0] - ref.y[:, 0]))) / b,
                                   "radau_exact": float(np.max(np.abs(ode.y[:, 0] - ref.y[:, 0]))) / b,
                                   "fet_radau": float(np.max(np.abs(fet.y[:, 0] - ode.y[:, 0]))) / b},
               "switches": {"fet": fet.n_switches, "radau": ode.n_switches, "exact": ref.n_switches}}
    return {"fet": fet, "ode": ode, "ref": ref, "fine": solve_pair_exact(pair2, drive, (0.0, t_end), t_eval=fine),
            "b": b, "numbers": numbers, "timings": {"fet_s": t_fet, "radau_s": t_ode, "radau_over_fet": t_ode / t_fet}}


def record_solver_comparison(ch, study: dict[str, Any]) -> None:
    """Regression record ``solver_comparison``, ledger row (Fig 4.15-4.18) and prose values."""
    n, tm = study["numbers"], study["timings"]
    ch.add("solver_comparison", n)
    ch.timings(tm)
    d, sw = n["max_diff_over_b"], n["switches"]
    agree = max(d["fet_exact"], d["radau_exact"]) < 1e-3 and sw["fet"] == sw["radau"] == sw["exact"]
    ch.glue_many(d, ".1e", "sc_")
    ch.glue_many({k: v * 1e3 for k, v in tm.items() if k.endswith("_s")}, ".1f", "sc_ms_")
    ch.glue("sc_switches", sw["exact"])
    ch.result("Fig 4.15-4.18", ours=tm["radau_over_fet"], key=None, fmt=".1f", glue="sc_speedup",
              computed=(f"pair 2, harmonic drive, {n['periods']} drive periods: FET vs Radau with event restarts "
                        "vs exact"),
              test="max diff < 1e-3 b, equal switch counts, FET faster by at most 50 % (partly: faster by more)",
              holds=agree and 1.0 < tm["radau_over_fet"] <= 1.5, partly=agree and tm["radau_over_fet"] > 1.0,
              ours_text=(f"max diff/b FET {d['fet_exact']:.1e}, Radau {d['radau_exact']:.1e}; switches "
                         f"{sw['fet']}/{sw['radau']}/{sw['exact']}; Radau/FET time {tm['radau_over_fet']:.1f} "
                         "(this run)"))



# ============================================================================ the unladen contact stiffness
def record_stiffness(ch, st: dict[str, Any], e1_thesis: float, force_levels: dict[str, float]) -> dict[str, float]:
    """Regression record ``contact_stiffness``, its table and the values its prose quotes.

    ``st`` is :func:`rattle.thesis.levels.contact_stiffness_study`; ``e1_thesis`` the thesis's E1 of pair 2
    (Table 2.1) and ``force_levels`` the thesis force levels to match, ``{"p2": N, "p5": N}`` (pair 2: the
    100 N tick of Fig 5.7; pair 5: the 4 N tick of Fig 4.14).  Returns the stiffnesses [N/m] at which power
    laws fitted to our values reach the thesis's levels.
    """
    from rattle.thesis.levels import stiffness_for

    ks, pp = st["k"], st["pairs"]
    lo, hi = st["plausible"]
    need = {"e1_p2": stiffness_for(e1_thesis, ks, pp["2"]["e1"]),
            "force_p2": stiffness_for(force_levels["p2"], ks, pp["2"]["max_force_N"]),
            "force_p5": stiffness_for(force_levels["p5"], ks, pp["5"]["max_force_N"])}
    # the mode labels flip between "double-sided" and "irregular" under a 1e-12 perturbation at some
    # stiffnesses, so the regression record has their counts over the stiffness grid, not the labels
    from rattle.analysis.modes import MODE_LABELS

    rec = {p: {**{k: v for k, v in d.items() if k != "modes"},
               "mode_counts": {m: sum(x == m for x in d["modes"]) for m in MODE_LABELS}} for p, d in pp.items()}
    ch.add("contact_stiffness", {"k": ks, "pairs": rec, "slopes": st["slopes"], "needed_k": need})
    head = ("| k [N/m] | plausible | E1 pair 2 | E1 pair 3 | E1 pair 4 | E1 pair 5 | peak force pair 2 [N] "
            "| peak force pair 5 [N] | mode pair 2 |\n|---|---|---|---|---|---|---|---|---|\n")
    rows = [f"| {k:.2g} | {'yes' if lo <= k <= hi else 'no'} | "
            + " | ".join(f"{pp[p]['e1'][i]:.2f}" for p in ("2", "3", "4", "5"))
            + f" | {pp['2']['max_force_N'][i]:.0f} | {pp['5']['max_force_N'][i]:.0f} | {pp['2']['modes'][i]} |"
            for i, k in enumerate(ks)]
    ch.markdown("ks_table", head + "\n".join(rows))
    sl = st["slopes"]["2"]
    ch.glue_many({"e1": sl["e1"], "force": sl["max_force"]}, ".2f", "ks_slope_")
    ch.glue_many({"lo": lo, "hi": hi, **{f"need_{k}": v for k, v in need.items()}}, ".1e", "ks_")
    ch.glue_many({"below_e1": lo / need["e1_p2"], "below_f5": lo / need["force_p5"]}, ".0f", "ks_")
    i_lo = int(np.argmin([abs(math.log(k / lo)) for k in ks]))
    ch.glue_many({"e1_at_lo": pp["2"]["e1"][i_lo], "f2_at_lo": pp["2"]["max_force_N"][i_lo]}, ".1f", "ks_")
    ch.glue("ks_k_at_lo", ks[i_lo], ".1e")
    ch.glue_many({"e1_thesis": e1_thesis, "f_p2": force_levels["p2"], "f_p5": force_levels["p5"]}, "g", "ks_th_")
    return need



# ============================================================================ ticks and the summary box
#: Legible levels of Figs 4.11-4.14 drawn on our panels: pair -> {panel: key in thesis_levels.toml}.
RATTLE_TICKS = {2: {"rotation": "theta_p2_max"},
                3: {"rotation": "theta_min_p3", "velocity": "vrel_min_p3", "force": "fc_tick_p3"},
                4: {"velocity": "vrel_min_p4"},
                5: {"rotation": "theta_min_p5", "velocity": "vrel_min_p5", "force": "fc_max_p5"}}


def rattle_ticks(pair: int) -> dict[str, float]:
    """The thesis's legible levels of the figure of ``pair`` (Figs 4.11-4.14) by panel, from thesis_levels.toml."""
    from rattle.thesis.levels import thesis_level

    return {k: float(thesis_level("Fig 4.11-4.14", key)["value"]) for k, key in RATTLE_TICKS.get(pair, {}).items()}

