"""Figures of the NT350 chapters (Zhao 2002, chs. 4 and 5): generic layouts (traces, rows, rattle panels, bars)
and one function per figure of ``notebooks/ch4_nt350``, drawn from the records
of :mod:`rattle.thesis.nt350`."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import matplotlib.pyplot as plt
import numpy as np

# default label of the excitation panel (the driving gear's acceleration on the line of action)
EXCITATION_LABEL = r"$r_{b,1}\ddot\theta_1$ [m/s²]"


def plot_traces(t: np.ndarray, traces: Mapping[str, np.ndarray], ylabel: str, title: str | None = None,
                xlabel: str = "time [s]", ax=None, styles: Sequence[str] | None = None):
    """Several time histories on one axis (one legend entry per key of ``traces``)."""
    if ax is None:
        fig, ax = plt.subplots(figsize=(6.4, 3.2), layout="constrained")
    else:
        fig = ax.figure
    for i, (name, y) in enumerate(traces.items()):
        ls = styles[i] if styles is not None else "-"
        ax.plot(t, y, ls, lw=1.0, label=name)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title, fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return fig, ax


def plot_rows(t: np.ndarray, rows: Sequence[tuple[str, Mapping[str, np.ndarray]]], xlabel: str = "time [s]",
              title: str | None = None, width: float = 6.4, height_per_row: float = 1.9):
    """Stacked axes sharing x; each row is ``(ylabel, {legend: y})``."""
    fig, axes = plt.subplots(len(rows), 1, sharex=True, figsize=(width, height_per_row * len(rows) + 0.5),
                             layout="constrained")
    axes = np.atleast_1d(axes)
    for ax, (ylabel, traces) in zip(axes, rows, strict=True):
        for name, y in traces.items():
            ax.plot(t, y, lw=0.9, label=name)
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        if len(traces) > 1:
            ax.legend(fontsize=7, loc="upper right")
    axes[-1].set_xlabel(xlabel)
    if title:
        fig.suptitle(title, fontsize=10)
    return fig, axes


def plot_rattle_panels(t: np.ndarray, q: np.ndarray, dq: np.ndarray, excitation: np.ndarray, force: np.ndarray,
                       half_backlash: float, title: str, excitation_label: str | None = None):
    """Four panels in the layout of Zhao (2002), Figs 4.11-4.18: q, dq/dt, excitation, contact force."""
    fig, axes = plt.subplots(2, 2, sharex=True, figsize=(8.0, 5.0), layout="constrained")
    ax = axes.ravel()
    ax[0].plot(t, q * 1e3, lw=0.7)
    for s in (-1.0, 1.0):
        ax[0].axhline(s * half_backlash * 1e3, color="0.5", ls="--", lw=0.8)
    ax[0].set_ylabel("relative displacement $q$ [mm]")
    ax[1].plot(t, dq, lw=0.7)
    ax[1].set_ylabel(r"relative velocity $\dot q$ [m/s]")
    ax[2].plot(t, excitation, lw=0.7)
    ax[2].set_ylabel(EXCITATION_LABEL if excitation_label is None else excitation_label)
    ax[3].plot(t, force, lw=0.7)
    ax[3].set_ylabel("contact force [N]")
    for a in ax:
        a.grid(alpha=0.3)
    for a in axes[-1]:
        a.set_xlabel("time [s]")
    fig.suptitle(title, fontsize=10)
    return fig, axes


def plot_bars(labels: Sequence[str], groups: Mapping[str, Sequence[float]], ylabel: str, log: bool = False,
              title: str | None = None):
    """Grouped bar chart, one group of bars per label."""
    fig, ax = plt.subplots(figsize=(6.4, 3.2), layout="constrained")
    x = np.arange(len(labels))
    w = 0.8 / max(len(groups), 1)
    for i, (name, vals) in enumerate(groups.items()):
        ax.bar(x + (i - (len(groups) - 1) / 2) * w, vals, width=w, label=name)
    ax.set_xticks(x, labels)
    ax.set_ylabel(ylabel)
    if log:
        ax.set_yscale("log")
    if title:
        ax.set_title(title, fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, axis="y")
    return fig, ax



# ------------------------------------------------------------------------------ the figures of the chapter
def plot_rigid_vs_flexible(baselines):
    """Figs 4.1/4.2: pair-2 pinion speed of the speed-1 baseline, flexible against rigid shafts."""
    m = baselines.motion
    return plot_traces(baselines.t, {"flexible shafts (29 DOF, 3 modes)": m["flexible"][2].omega,
                                     "rigid shafts (3 DOF)": m["rigid"][2].omega},
                       r"pair-2 pinion speed $\dot\theta$ [rad/s]",
                       title="speed 1 baseline: driving pinion of pair 2", styles=["-", "--"])


def plot_two_contact_ratios(cases):
    """Figs 4.3/4.4: the synthesised mesh stiffness of two contact ratios, two mesh periods each."""
    from rattle.viz.plots import plot_mesh_stiffness

    fig, axes = plt.subplots(1, 2, figsize=(10, 3.4), layout="constrained", sharey=True)
    for ax, m in zip(axes, cases.values(), strict=True):
        plot_mesh_stiffness(m, n_periods=2, ax=ax)
        ax.set_title(rf"$\varepsilon$ = {m.eps:.2f}: ripple {m.ripple():.0%}", fontsize=10)
    return fig, axes


def plot_laden_mesh(study):
    """Figs 4.5/4.6: output-shaft angle and speed with the mean and the synthesised laden stiffness."""
    out = study["out"]
    return plot_rows(study["t"], [
        ("output angle [rad]", {"constant": out["constant"][0], "time-varying": out["time-varying"][0]}),
        ("output speed [rad/s]", {"constant": out["constant"][1], "time-varying": out["time-varying"][1]}),
        ("speed difference [rad/s]", {"time-varying - constant": out["time-varying"][1] - out["constant"][1]}),
    ], title="speed 1 baseline, output shaft: constant vs time-varying laden mesh")


def plot_driving_gears(study):
    """Figs 4.9/4.10: angle deviation and speed fluctuation of the driving gears of pairs 2-5."""
    fl, dev, vel = study["motion"], study["dev"], study["vel"]
    return plot_rows(study["t"], [
        ("angle deviation [mrad]", {f"pair {p} ({fl[p].dof_name})": 1e3 * dev[p] for p in fl}),
        ("speed fluctuation [rad/s]", {f"pair {p}": vel[p] for p in fl}),
    ], title="speed 1, flexible baseline: driving gears of the unladen pairs")


def plot_rattle_pair(rattle, pair: int, ticks: Mapping[str, float] | None = None):
    """Figs 4.11-4.14: the decoupled rattle response of one pair of the first speed, in the thesis's layout.

    Panels: absolute rotation of the driving gear from rest, relative displacement, relative velocity and
    contact force.  ``ticks`` (``{"rotation" | "velocity" | "force": value}``) are legible levels of the
    thesis's figure, drawn as dotted lines at ``±value`` (the thesis's output-shaft rotations are negative: the
    opposite sign convention).
    """
    dec, j, g = rattle.solution, rattle.pairs.index(pair), rattle.gear_of[pair]
    theta = dec.y[:, g.dof] - dec.y[0, g.dof]
    fig, axes = plot_rattle_panels(dec.t, dec.extras["q"][:, j], dec.extras["dq"][:, j], theta,
                                   dec.extras["contact_force"][:, j], g.backlash,
                                   f"speed 1, pair {pair}: decoupled model, stiff ODE ({rattle.res[pair]['mode']})",
                                   excitation_label="driving-gear rotation from rest [rad]")
    panel = {"rotation": axes[1, 0], "velocity": axes[0, 1], "force": axes[1, 1]}
    for name, value in (ticks or {}).items():
        for sgn in (1.0, -1.0) if name != "rotation" else (1.0,):
            panel[name].axhline(sgn * abs(value), color="C3", ls=":", lw=1.2)
        panel[name].text(0.02, 0.92, f"Zhao (2002) Fig 4.{9 + pair} axis: {abs(value):g}", color="C3",
                         transform=panel[name].transAxes, fontsize=7, va="top")
    return fig, axes


def plot_rotations(rot, level: float):
    """Fig 4.9: rotation of the driving gears of pairs 2-5 from the start, in each configuration.

    ``rot`` maps a configuration name to :func:`rattle.thesis.nt350.pinion_rotations`; ``level`` is the
    largest legible angle tick of the thesis's pair-2 panel [rad].
    """
    fig, ax = plt.subplots(figsize=(6.4, 3.4), layout="constrained")
    for (name, r), ls in zip(rot.items(), ("-", "--", ":"), strict=False):
        for p, th in r["theta"].items():
            ax.plot(r["t"], th, ls, lw=1.0, color=f"C{p - 2}", label=f"pair {p}, {name}")
    ax.axhline(level, color="C3", ls=":", lw=1.2)
    ax.text(0.02, level, f"Zhao (2002) Fig 4.9 axis, pair 2: {level:g} rad", color="C3", fontsize=7,
            va="bottom", transform=ax.get_yaxis_transform())
    ax.set_xlabel("time [s]")
    ax.set_ylabel("rotation from the start [rad]")
    ax.legend(fontsize=7, ncol=2)
    ax.grid(alpha=0.3)
    return fig, ax


def plot_stiffness(st, e1_thesis: float, force_levels: Mapping[str, tuple[float, str]]):
    """E1 and peak contact force of pairs 2-5 against the unladen contact stiffness, log-log.

    The plausible range of a lightly loaded steel flank is shaded; the thesis's E1 of pair 2 and its force
    levels (``{label: (value [N], source)}``) are drawn as lines.
    """
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10.0, 3.8), layout="constrained")
    ks = st["k"]
    for p, v in st["pairs"].items():
        a1.loglog(ks, v["e1"], "o-", ms=3, lw=1.0, label=f"pair {p}")
        a2.loglog(ks, v["max_force_N"], "o-", ms=3, lw=1.0, label=f"pair {p}")
    for ax in (a1, a2):
        ax.axvspan(*st["plausible"], color="0.88", zorder=0, label="plausible steel flank")
        ax.set_xlabel("unladen contact stiffness k [N/m]")
        ax.grid(alpha=0.3, which="both")
    a1.axhline(e1_thesis, color="C3", ls=":", lw=1.2, label=f"Zhao (2002) Table 2.1, pair 2: {e1_thesis:g}")
    for (label, (value, source)), ls in zip(force_levels.items(), (":", "-."), strict=False):
        a2.axhline(value, color="C3", ls=ls, lw=1.2, label=f"{source}, {label}: {value:g} N")
    a1.set_ylabel("E1 [-]")
    a2.set_ylabel("peak contact force [N]")
    a1.legend(fontsize=7)
    a2.legend(fontsize=7)
    return fig, (a1, a2)


def plot_e1_bars(rattle, magnitude, thesis_range=(0.35, 0.87)):
    """E1 per pair of the first speed, five ways, on a log axis with the thesis range shaded."""
    pairs, res = rattle.pairs, rattle.res
    fig, ax = plot_bars([f"pair {p}" for p in pairs],
                        {"E1 uniform": [res[p]["e1_uniform"] for p in pairs],
                         "E1 thesis way": [res[p]["e1_thesis"] for p in pairs],
                         "sqrt form": [res[p]["e1_rms_form"] for p in pairs],
                         "flywheel-alone reference": [magnitude["e1_flywheel_alone_reference"][str(p)] for p in pairs],
                         "driving gear": [magnitude["driving_gear_e1"][str(p)] for p in pairs]},
                        "index [-]", log=True, title="speed 1: E1 per pair (thesis range 0.35-0.87 shaded)")
    ax.axhspan(*thesis_range, color="0.85", zorder=0)
    ax.set_ylim(0.2, 3e4)
    ax.legend(fontsize=7, ncol=3, loc="upper center")
    return fig, ax


def plot_unladen_mesh(study):
    """Figs 4.7/4.8: pair 2 with the harmonic drive, mean against synthesised unladen stiffness."""
    runs = study["runs"]
    return plot_rows(study["t"], [
        ("q [mm]", {k: 1e3 * v["sol"].y[:, 0] for k, v in runs.items()}),
        ("contact force [N]", {k: v["sol"].extras["force"] for k, v in runs.items()}),
    ], title=f"pair 2, harmonic drive: mean vs synthesised unladen stiffness (ripple {study['numbers']['ripple']:.0%})")


def plot_fet_vs_ode(study):
    """Figs 4.15-4.18: q of pair 2 by FET, by Radau with event restarts and exactly; the differences."""
    fet, ode, ref, fine, b = (study[k] for k in ("fet", "ode", "ref", "fine", "b"))
    grid = fet.t
    fig, axes = plt.subplots(2, 1, sharex=True, figsize=(6.4, 4.6), layout="constrained")
    axes[0].plot(fine.t, 1e3 * fine.y[:, 0], color="0.6", lw=2.5, label="exact")
    axes[0].plot(grid, 1e3 * ode.y[:, 0], "C1-", lw=1.0, label="Radau + events")
    axes[0].plot(grid, 1e3 * fet.y[:, 0], "C0.", ms=2.5, label="FET (element ends)")
    axes[0].set_ylabel("q [mm]")
    axes[0].legend(fontsize=8)
    axes[1].semilogy(grid, np.maximum(np.abs(fet.y[:, 0] - ref.y[:, 0]) / b, 1e-16), "C0", lw=0.8, label="FET - exact")
    axes[1].semilogy(grid, np.maximum(np.abs(ode.y[:, 0] - ref.y[:, 0]) / b, 1e-16), "C1", lw=0.8,
                     label="Radau - exact")
    axes[1].set_ylabel("|difference| / b")
    axes[1].set_xlabel("time [s]")
    axes[1].legend(fontsize=8)
    for ax in axes:
        ax.grid(alpha=0.3)
    return fig, axes
