"""Figure functions shared by the notebooks and the figure tests.

Every function takes model objects or results, draws on a new figure and
returns ``(fig, axes)``; nothing here computes physics.  Axes are labelled in
SI units (angles of the clutch in degrees, as in the thesis figure).
"""


from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from rattle.components.clutch import ClutchDamper
from rattle.components.excitation import EngineTorque

#: Colours of the contact regions (+1 drive, 0 separated, -1 coast) in every figure.
REGION_COLORS = {1: "C3", 0: "0.55", -1: "C0"}


def plot_engine_torque(tau: EngineTorque, n_samples: int = 721, order: int = 2, *, ax=None,
                       ylim: tuple[float, float] | None = None, fluctuation_levels: dict[str, float] | None = None,
                       source: str = ""):
    """Engine torque over one crankshaft revolution (analogue of Zhao 2002, Fig 2.2).

    Parameters
    ----------
    tau : EngineTorque
        The excitation.
    n_samples : int
        Number of samples over the revolution.
    order : int
        Engine order of the fundamental (2 for a four-stroke four-cylinder engine).
    ax : matplotlib Axes, optional
        Draw here (default: a new figure).
    ylim : (float, float), optional
        Fixed torque limits [N·m] (default: matplotlib's).
    fluctuation_levels : dict of str to float, optional
        Thesis levels of the fluctuation, label -> share of the mean [-]: drawn as dotted lines at
        ``mean * (1 +- share)``, labelled with ``source``.
    source : str
        Where ``fluctuation_levels`` come from (e.g. "Zhao (2002), §2.2.1").
    """
    t_rev = tau.revolution_period(order)
    t = np.linspace(0.0, t_rev, n_samples)
    crank_deg = np.degrees(tau.crank_speed(order) * t)
    if ax is None:
        fig, ax = plt.subplots(figsize=(6.4, 3.6), layout="constrained")
    else:
        fig = ax.figure
    ax.plot(crank_deg, tau.torque(t), color="C0", lw=1.8, label=r"ours: $\tau(t)$, eq 4.12")
    ax.axhline(tau.mean, color="0.4", ls="--", lw=1, label=rf"mean $\tau_m$ = {tau.mean:g} N·m")
    for i, (label, share) in enumerate((fluctuation_levels or {}).items()):
        color = f"C{i + 1}"
        for sign in (1.0, -1.0):
            ax.axhline(tau.mean * (1.0 + sign * share), color=color, ls=":", lw=1.3,
                       label=f"{source}: ±{share:.0%} ({label})" if sign > 0 else None)
    ax.set_xlim(0, 360)
    ax.set_xticks(np.arange(0, 361, 90))
    if ylim is not None:
        ax.set_ylim(*ylim)
    ax.set_xlabel("crank angle over one engine revolution [deg]")
    ax.set_ylabel("engine torque [N·m]")
    ax.set_title(f"one revolution = {t_rev * 1e3:.0f} ms at the implied crank speed", fontsize=9)
    ax.grid(alpha=0.3)
    if fluctuation_levels:
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    else:
        ax.legend(loc="upper right", fontsize=8)
    return fig, ax


def plot_clutch_characteristic(clutch: ClutchDamper, delta_range_deg: tuple[float, float] = (-20.0, 20.0),
                               n_samples: int = 801, *, thesis_angles: dict[str, float] | None = None):
    """Clutch-damper torque against wind-up angle (analogue of Zhao 2002, Fig 2.12).

    ``thesis_angles`` (label -> angle [deg]) are legible angles of the thesis figure, drawn as labelled
    vertical bands (e.g. ``{"Zhao (2002) Fig 2.12: coast end": -13.0}``).
    """
    d_deg = np.linspace(*delta_range_deg, n_samples)
    torque = clutch.torque(np.radians(d_deg))
    fig, ax = plt.subplots(figsize=(6.4, 3.6), layout="constrained")
    stage = clutch.stage(np.radians(d_deg))
    names = {1: "K1 drive", 2: "K2 idle", 3: "K3 coast", 4: "K4 coast stop"}
    for s in (4, 3, 2, 1):
        m = stage == s
        ax.plot(d_deg[m], torque[m], lw=2, label=f"{names[s]} ({getattr(clutch, f'k{s}'):g} N·m/rad)")
    for b in clutch.breakpoints:
        ax.axvline(np.degrees(b), color="0.6", ls=":", lw=1)
    ax.axhline(0.0, color="0.3", lw=0.6)
    for label, angle in (thesis_angles or {}).items():
        ax.axvspan(angle - 0.5, angle + 0.5, color="k", alpha=0.12, label=label)
    ax.set_xlabel(r"wind-up angle $\theta_1-\theta_2$ [deg]  (coast $<0<$ drive)")
    ax.set_ylabel("clutch torque [N·m]")
    ax.legend(fontsize=8, loc="upper left")
    ax.grid(alpha=0.3)
    return fig, ax


def plot_powertrain_schematic(transmission, speed: int, ax=None):
    """Side view of the two-shaft gearbox as the model sees it (analogue of Zhao 2002, Figs 2.1, 2.4, 2.6).

    Gears are drawn as rectangles of their pitch diameter and face width at their axial stations:
    filled = fixed to its shaft, hatched = loose (floats through its backlash); the laden pair of
    ``speed`` is red, unladen pairs blue.  Synchronisers are diamonds; the engine/flywheel and clutch
    sit at the input end, the lumped final drive (differential, CV joints, drive shafts) at the output end.
    """
    cfg = transmission.speed(speed)
    a = transmission.centre_distance * 1e3
    if ax is None:
        fig, ax = plt.subplots(figsize=(7.5, 4.2), layout="constrained")
    else:
        fig = ax.figure
    pos = [p.position * 1e3 for p in transmission.pairs]
    x_in_end = transmission.input_shaft.end_position * 1e3
    x_out_end = transmission.output_shaft.end_position * 1e3
    x_lo, x_hi = min([*pos, x_in_end, x_out_end]), max([*pos, x_in_end, x_out_end])
    for shaft, y, x_end in (("input", a, x_in_end), ("output", 0.0, x_out_end)):
        xs = [*pos, x_end, *(s.position * 1e3 for s in transmission.synchronizers if s.shaft == shaft)]
        ax.plot([min(xs) - 5, max(xs) + 5], [y, y], color="k", lw=2.5)
    for p in transmission.pairs:
        g = p.geometry
        x = p.position * 1e3
        w = p.face_width * 1e3
        laden = p.id == cfg.laden.pair
        color = "C3" if laden else "C0"
        for shaft, y0, r in (("input", a, g.pitch_radius_input * 1e3), ("output", 0.0, g.pitch_radius_output * 1e3)):
            loose = p.loose == shaft
            ax.add_patch(plt.Rectangle((x - w / 2, y0 - r), w, 2 * r, facecolor="white" if loose else color,
                                       edgecolor=color, hatch="///" if loose else None, lw=1.2, alpha=0.9))
        ax.text(x, -max(g.pitch_radius_output * 1e3, 5) - 6, f"{p.id}", ha="center", va="top", fontsize=9,
                color=color, fontweight="bold" if laden else "normal")
    for s in transmission.synchronizers:
        y = a if s.shaft == "input" else 0.0
        ax.plot([s.position * 1e3], [y], marker="D", ms=8, color="C2", mec="k", zorder=5)
    span = x_hi - x_lo
    ax.annotate("engine + flywheel\n+ clutch damper", xy=(x_in_end, a), xytext=(x_in_end - 0.2 * span, a + 0.45 * a),
                ha="center", va="bottom", fontsize=8, arrowprops={"arrowstyle": "->", "lw": 1})
    ax.annotate("final drive (differential,\nCV joints, drive shafts)", xy=(x_out_end, 0),
                xytext=(x_out_end - 0.2 * span, -0.75 * a),
                ha="center", va="center", fontsize=8, arrowprops={"arrowstyle": "->", "lw": 1})
    ax.plot([], [], "s", color="C3", label=f"laden pair (speed {speed})")
    ax.plot([], [], "s", color="C0", label="unladen pair, fixed member")
    ax.plot([], [], "s", mfc="white", mec="C0", label="loose member (floats)")
    ax.plot([], [], "D", color="C2", mec="k", label="synchroniser")
    ax.set_xlim(x_lo - 0.35 * (x_hi - x_lo), x_hi + 0.35 * (x_hi - x_lo))
    ax.set_ylim(-a * 0.95, a * 1.9)
    ax.set_xlabel("axial position [mm]")
    ax.set_ylabel("radial position [mm]\n(output axis 0, input axis at centre distance)")
    ax.legend(fontsize=7, loc="upper right", ncol=2)
    ax.set_title(f"{transmission.name}: speed {speed} engaged", fontsize=10)
    return fig, ax


def plot_mesh_stiffness(mesh, n_periods: float = 2.0, n_samples: int = 2001, ax=None, label: str | None = None,
                        thesis_ticks: tuple[float, float, str] | None = None):
    """Synthesized mesh stiffness over ``n_periods`` base pitches (analogue of Zhao 2002, Fig 2.3 / 4.3).

    ``mesh`` is a :class:`rattle.components.mesh.MeshStiffness`; the x axis is the phase ``s`` in base pitches
    (1 = one mesh period), with the number of tooth pairs in contact on the right axis.  ``thesis_ticks``
    ``(lo, hi, label)`` draws the legible tick span of the thesis figure as a band on the stiffness axis.
    """
    s = np.linspace(0.0, n_periods, n_samples)
    if ax is None:
        fig, ax = plt.subplots(figsize=(6.4, 3.4), layout="constrained")
    else:
        fig = ax.figure
    k = np.asarray(mesh.at_phase(s), dtype=float)
    ax.plot(s, k / 1e6, color="C0", label=label or rf"$K(s)$, $\varepsilon$ = {mesh.eps:.2f}")
    ax.axhline(mesh.mean / 1e6, color="C0", ls="--", lw=1, label=f"mean {mesh.mean / 1e6:.0f} N/µm")
    if thesis_ticks is not None:
        ax.axhspan(thesis_ticks[0], thesis_ticks[1], color="C1", alpha=0.12, label=thesis_ticks[2])
    ax2 = ax.twinx()
    ax2.step(s, mesh.pairs_in_contact(s), where="post", color="0.5", lw=0.8)
    ax2.set_ylabel("tooth pairs in contact", color="0.4")
    ax2.set_ylim(0, np.ceil(mesh.eps) + 2)
    ax.set_xlabel("mesh phase $s$ [base pitches]")
    ax.set_ylabel("mesh stiffness [N/µm]")
    ax.legend(fontsize=8, loc="lower left")
    ax.grid(alpha=0.3)
    return fig, ax


def plot_contact_law(contact, ax=None, q_range: float = 3.0):
    """Contact force of an unladen pair against q at zero velocity: dead zone of width 2b (Fig 2.7b, 2.10)."""
    b = contact.half_backlash
    q = np.linspace(-q_range * b, q_range * b, 1201)
    if ax is None:
        fig, ax = plt.subplots(figsize=(5.0, 3.4), layout="constrained")
    else:
        fig = ax.figure
    f = np.asarray(contact.force(q, np.zeros_like(q)), dtype=float)
    region = np.asarray(contact.region(q))
    for side, name in ((-1, "coast side $q<-b$"), (0, "separation $|q|\\leq b$"), (1, "drive side $q>b$")):
        m = region == side
        ax.plot(q[m] * 1e6, f[m], color=REGION_COLORS[side], lw=2, label=name)
    ax.axvspan(-b * 1e6, b * 1e6, color="0.9")
    ax.set_xlabel("relative displacement $q$ [µm]")
    ax.set_ylabel("contact force $f_n$ [N]")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return fig, ax


def plot_stiffness_characteristics(clutch: ClutchDamper, contact, mesh):
    """The three stiffness characteristics of the powertrain side by side (analogue of Zhao 2002, Fig 2.7)."""
    fig, axes = plt.subplots(1, 3, figsize=(11.0, 3.3), layout="constrained")
    d = np.radians(np.linspace(-20.0, 20.0, 801))
    axes[0].plot(np.degrees(d), clutch.torque(d), color="C1")
    axes[0].set_xlabel("clutch wind-up [deg]")
    axes[0].set_ylabel("torque [N·m]")
    axes[0].set_title("(a) clutch: multi-stage", fontsize=9)
    axes[0].grid(alpha=0.3)
    plot_contact_law(contact, ax=axes[1])
    axes[1].set_title("(b) unladen pair: dead zone 2b", fontsize=9)
    plot_mesh_stiffness(mesh, ax=axes[2])
    axes[2].set_title("(c) laden pair: time-varying", fontsize=9)
    return fig, axes


def plot_contact_regimes(solution, half_backlash: float, t_window: tuple[float, float] | None = None):
    """Relative displacement and contact force of a rattle-pair run, coloured by contact region (Fig 2.10).

    ``solution`` is a :class:`rattle.Solution` of a rattle pair with ``extras["force"]``.
    """
    t, q = solution.t, solution.y[:, 0]
    f = solution.extras.get("force")
    m = np.ones_like(t, dtype=bool) if t_window is None else (t >= t_window[0]) & (t <= t_window[1])
    region = np.where(q > half_backlash, 1, np.where(q < -half_backlash, -1, 0))
    fig, axes = plt.subplots(2, 1, figsize=(7.0, 4.6), sharex=True, layout="constrained")
    for side, name in ((1, "drive-side contact"), (0, "separated"), (-1, "coast-side contact")):
        sel = m & (region == side)
        axes[0].plot(t[sel], q[sel] * 1e6, ".", ms=1.5, color=REGION_COLORS[side], label=name)
        if f is not None:
            axes[1].plot(t[sel], np.asarray(f)[sel], ".", ms=1.5, color=REGION_COLORS[side])
    for y in (half_backlash, -half_backlash):
        axes[0].axhline(y * 1e6, color="k", ls="--", lw=0.8)
    axes[0].set_ylabel("$q$ [µm]")
    axes[0].legend(fontsize=8, markerscale=6, loc="upper right")
    axes[1].set_ylabel("contact force [N]")
    axes[1].set_xlabel("time [s]")
    for ax in axes:
        ax.grid(alpha=0.3)
    return fig, axes



def plot_perturbation_growth(growth, period: float):
    """Worst-case growth ``|Δq|_max / δ`` of an initial perturbation against time in drive periods (log axis).

    ``growth`` is a :class:`rattle.analysis.sensitivity.PerturbationGrowth`; ``period`` the drive period [s].
    """
    fig, ax = plt.subplots(figsize=(6.4, 3.2), layout="constrained")
    ax.semilogy(growth.t / period, np.maximum(growth.growth, 1.0))
    ax.set_xlabel("time [drive periods]")
    ax.set_ylabel(r"growth $|\Delta q|_{\max}/\delta$")
    ax.grid(alpha=0.3, which="both")
    return fig, ax
