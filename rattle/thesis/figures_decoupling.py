"""Figures of the decoupled-versus-full study (analogues of Zhao 2002, Figs 2.11, 2.13–2.18, Table 2.1).

Every function takes results of :mod:`rattle.thesis.decoupling`, draws on a new figure and returns
``(fig, axes)``; nothing here computes physics.  Side-by-side figures put the decoupled model in the
left column and the full model in the right one, as the thesis's figure pairs do.
"""


from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from rattle.thesis.decoupling import FourDofStudy, Table21

_COLS = (("decoupled", "C0"), ("full", "C3"))


def _side_by_side(study: FourDofStudy, rows: list[tuple[str, str, callable]], title: str, share: tuple[bool, ...]):
    """Grid of ``len(rows)`` x 2 panels; ``rows`` = (ylabel, key, f(solution) -> y)."""
    fig, axes = plt.subplots(len(rows), 2, figsize=(10.0, 2.0 + 1.7 * len(rows)), sharex=True, layout="constrained")
    sols = {"decoupled": study.decoupled, "full": study.full}
    for i, (label, _key, fn) in enumerate(rows):
        ys = {}
        for j, (name, color) in enumerate(_COLS):
            sol = sols[name]
            y = fn(sol)
            ys[name] = y
            axes[i, j].plot(sol.t, y, color=color, lw=0.7)
            axes[i, j].grid(alpha=0.3)
        axes[i, 0].set_ylabel(label)
        if share[i]:
            lo = min(float(np.min(v)) for v in ys.values())
            hi = max(float(np.max(v)) for v in ys.values())
            pad = 0.05 * (hi - lo if hi > lo else 1.0)
            for j in range(2):
                axes[i, j].set_ylim(lo - pad, hi + pad)
    for j, (name, _) in enumerate(_COLS):
        axes[0, j].set_title(f"{name} model", fontsize=10)
        axes[-1, j].set_xlabel("time [s]")
    fig.suptitle(title, fontsize=10)
    return fig, axes


def plot_driving_gear(study: FourDofStudy):
    """Driving pinion (input shaft) angle, speed and acceleration, decoupled vs full (Figs 2.13/2.14)."""
    rows = [
        (r"$\theta_2$ [rad]", "theta", lambda s: s.y[:, 1]),
        (r"$\dot\theta_2$ [rad/s]", "omega", lambda s: s.y[:, 5]),
        (r"$\ddot\theta_2$ [rad/s²]", "alpha", lambda s: s.extras["alpha"][:, 1]),
    ]
    return _side_by_side(study, rows, "driving gear of pair 2 (2nd pinion on the input shaft), speed 1",
                         (True, True, False))


def plot_driven_gear(study: FourDofStudy):
    """Loose 2nd gear angle, speed and acceleration, decoupled vs full (Figs 2.15/2.16)."""
    rows = [
        (r"$\theta_4$ [rad]", "theta", lambda s: s.y[:, 3]),
        (r"$\dot\theta_4$ [rad/s]", "omega", lambda s: s.y[:, 7]),
        (r"$\ddot\theta_4$ [rad/s²]", "alpha", lambda s: s.extras["alpha"][:, 3]),
    ]
    return _side_by_side(study, rows, "driven (loose) gear of pair 2, speed 1", (True, True, True))


def plot_rattle_results(study: FourDofStudy):
    """Relative displacement, relative velocity, excitation and contact force (Figs 2.17/2.18).

    The excitation is ``r_b,d theta_2''`` [m/s²] along the line of action (no drag).
    """
    r_driving = study.gear.rb_driving
    rows = [
        ("$q$ [µm]", "q", lambda s: s.extras["q"][:, 0] * 1e6),
        (r"$\dot q$ [m/s]", "dq", lambda s: s.extras["dq"][:, 0]),
        (r"excitation $r_{b,d}\ddot\theta_2$ [m/s²]", "u", lambda s: r_driving * s.extras["alpha"][:, 1]),
        ("contact force [N]", "f", lambda s: s.extras["contact_force"][:, 0]),
    ]
    return _side_by_side(study, rows, "rattle response of pair 2, speed 1", (True, True, False, True))


def plot_hit_back(study: FourDofStudy, zoom: float = 4.0e-3):
    """The hit back: full minus decoupled driving-gear acceleration, and a zoom on its largest spike.

    Parameters
    ----------
    study : FourDofStudy
    zoom : float
        Width of the zoom window [s].
    """
    t = study.full.t
    a_f, a_d = study.full.extras["alpha"][:, 1], study.decoupled.extras["alpha"][:, 1]
    diff = a_f - a_d
    hb = study.hit_back
    fig, axes = plt.subplots(1, 2, figsize=(11.0, 3.4), layout="constrained", width_ratios=(2.2, 1.0))
    axes[0].plot(t, diff, color="C3", lw=0.6, label=r"$\ddot\theta_{2,full}-\ddot\theta_{2,dec}$")
    axes[0].plot(t, a_d, color="C0", lw=1.2, label=r"$\ddot\theta_{2,dec}$")
    axes[0].set_xlabel("time [s]")
    axes[0].set_ylabel("driving-gear acceleration [rad/s²]")
    axes[0].set_title(f"max ratio {hb.max_ratio:.1f}, RMS ratio {hb.rms_ratio:.2f} (difference / decoupled level)",
                      fontsize=9)
    axes[0].legend(fontsize=8, loc="upper right")
    k = int(np.argmax(np.abs(diff)))
    m = np.abs(t - t[k]) <= zoom / 2
    axes[1].plot((t[m] - t[k]) * 1e3, a_f[m], color="C3", lw=1.0, label="full")
    axes[1].plot((t[m] - t[k]) * 1e3, a_d[m], color="C0", lw=1.0, label="decoupled")
    ax2 = axes[1].twinx()
    ax2.plot((t[m] - t[k]) * 1e3, study.full.extras["contact_force"][m, 0], color="0.5", lw=0.8, ls="--")
    ax2.set_ylabel("contact force, full [N]", color="0.4")
    axes[1].set_xlabel(f"time - {t[k]:.4f} s [ms]")
    axes[1].set_title("largest spike", fontsize=9)
    axes[1].legend(fontsize=8, loc="lower left")
    for ax in axes:
        ax.grid(alpha=0.3)
    return fig, axes


def plot_four_dof_schematic(study: FourDofStudy | None = None):
    """Lumped-parameter sketch of the 4-DOF model (analogue of Zhao 2002, Fig 2.11), full and decoupled.

    With ``study`` the inertias of eq 2.19 are printed under the sketch.
    """
    fig, axes = plt.subplots(1, 2, figsize=(11.0, 3.2), layout="constrained")

    def box(ax, x, y, w, h, text, fc="white", hatch=None):
        ax.add_patch(plt.Rectangle((x - w / 2, y - h / 2), w, h, fc=fc, ec="k", lw=1.2, hatch=hatch))
        ax.text(x, y, text, ha="center", va="center", fontsize=8)

    def spring(ax, x0, x1, y, label, zigzag=True):
        xs = np.linspace(x0, x1, 41)
        ys = y + (0.06 * np.sign(np.sin(np.linspace(0, 10 * np.pi, 41))) if zigzag else 0.0 * xs)
        ax.plot(xs, ys, color="k", lw=1)
        ax.text(0.5 * (x0 + x1), y + 0.12, label, ha="center", va="bottom", fontsize=7)

    for ax, full in zip(axes, (False, True), strict=True):
        box(ax, 0.0, 0.0, 0.9, 0.7, "flywheel\n$I_{11}$\n" + r"$\tau(t)$", fc="0.92")
        spring(ax, 0.45, 1.35, 0.0, "clutch $\\tau_{cl}$ (eq 2.13)")
        box(ax, 1.8, 0.0, 0.9, 0.7, "input shaft\n$I_{22}$" + ("" if full else "\n$+I_{44}(r_{b12}/r_{b22})^2$"),
            fc="0.92")
        spring(ax, 2.25, 3.15, 0.0, "laden mesh $k_1$")
        box(ax, 3.6, 0.0, 0.9, 0.7, "output shaft\n$I_{33}$ + final drive", fc="0.92")
        ax.annotate("", xy=(4.4, 0.0), xytext=(4.05, 0.0), arrowprops={"arrowstyle": "<-", "lw": 1})
        ax.text(4.45, 0.0, "road\nload", va="center", fontsize=7)
        if full:
            box(ax, 1.8, -1.2, 1.4, 0.55, "loose 2nd gear $I_{44}$", fc="white")
            ax.plot([1.8, 1.8], [-0.35, -0.62], color="k", lw=1)
            ax.plot([1.62, 1.98], [-0.62, -0.62], color="k", lw=1)
            ax.plot([1.62, 1.98], [-0.78, -0.78], color="k", lw=1)
            ax.plot([1.8, 1.8], [-0.78, -0.9], color="k", lw=1)
            ax.text(2.05, -0.7, "backlash $\\pm b$, $k$, $c$ (eq 2.15)", fontsize=7, va="center")
            ax.set_title("full model (eq 2.12): 4 DOF, impacts act back on the input shaft", fontsize=9)
        else:
            ax.text(1.8, -1.05, "then, separately: rattle SDOF (eq 2.21)\n"
                    r"$m_e\ddot q + f_n = m_e r_{b12}\ddot\theta_2(t)$", ha="center", fontsize=8)
            ax.set_title("decoupled model (eqs 2.19-2.21): 3-DOF baseline + SDOF", fontsize=9)
        ax.set_xlim(-0.6, 4.9)
        ax.set_ylim(-1.7, 0.8)
        ax.set_aspect("equal")
        ax.axis("off")
    if study is not None:
        li = study.inertia
        fig.text(0.5, 0.01, f"input shaft: $I_{{22}}$ = {li.station_full * 1e3:.4f}e-3 kg·m² (full); "
                 f"$I_{{44}}(r_{{b12}}/r_{{b22}})^2$ = {li.reflected * 1e3:.4f}e-3; "
                 f"lumped {li.lumped * 1e3:.4f}e-3 kg·m²",
                 ha="center", fontsize=8)
    return fig, axes


def plot_table_2_1(table: Table21, others: dict | None = None):
    """Decoupled / full E1 ratios per speed (ours, both methods, with standard errors) next to the thesis's.

    ``others`` (label -> :class:`Table21`, e.g. all pairs free, the vehicle configuration) adds their ODE-SDOF
    ratios as markers with standard-error bars (at the speeds each has, a subset of ``table``'s).  The right
    panel shows the per-period E1 of the reported pair (uniform), decoupled and full.
    """
    from rattle.thesis.decoupling import THESIS_TABLE_2_1

    speeds = [r.speed for r in table.rows]
    x = np.arange(len(speeds))
    fig, axes = plt.subplots(1, 2, figsize=(11.0, 4.4), layout="constrained")
    ax = axes[0]
    w = 0.2
    thesis = [THESIS_TABLE_2_1[s][3] if s in THESIS_TABLE_2_1 else np.nan for s in speeds]
    ax.bar(x - 1.5 * w, thesis, w, color="0.6", label="thesis (Table 2.1)")
    for k, (key, label, color) in enumerate((("decoupled", "ours: ODE SDOF", "C0"),
                                             ("decoupled_exact", "ours: exact SDOF", "C2"),
                                             ("decoupled_harmonic", "ours: harmonic + exact", "C1"))):
        ratios = table.ratios("uniform", key)
        se = [r.ratio_se(key) for r in table.rows]
        ax.bar(x + (k - 0.5) * w, ratios, w, yerr=se, capsize=2, color=color, label=label)
    hi_other = []
    for k, (label, tab) in enumerate((others or {}).items()):
        q = tab.ratios("uniform")
        hi_other.extend(q)
        at = np.array([speeds.index(r.speed) for r in tab.rows])  # a variant may have fewer speeds
        ax.errorbar(at + 2.5 * w + 0.12 * k, q, yerr=[r.ratio_se() for r in tab.rows], fmt="DsPX"[k % 4], ms=4,
                    color=f"C{4 + k}", capsize=2, lw=0.8, label=f"ours: {label}")
    ax.axhline(1.0, color="k", lw=0.8)
    ax.axhspan(1.05, 1.15, color="C1", alpha=0.08, lw=0)
    ax.set_xticks(x, [f"speed {s}\npair {r.pair}" for s, r in zip(speeds, table.rows, strict=True)], fontsize=8)
    ax.set_ylabel("E1 decoupled / E1 full [-]")
    lo = min(0.9, float(np.nanmin(table.ratios("uniform"))) - 0.05)
    top = float(np.nanmax([*thesis, *table.ratios("uniform"), *table.ratios("uniform", "decoupled_harmonic"),
                           *hi_other]))
    ax.set_ylim(min([lo, *(v - 0.05 for v in hi_other)]), max(1.25, top + 0.08))
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=3)
    ax.set_title("uniform E1 ratio (bars: ±1 standard error); band 1.05-1.15", fontsize=9)
    ax.grid(alpha=0.3, axis="y")
    ax = axes[1]
    for i, r in enumerate(table.rows):
        for key, color, dx in (("decoupled", "C0", -0.15), ("full", "C3", 0.15)):
            vals = np.array(r.per_period[key]) / r.value("full")
            ax.plot(np.full(vals.size, i + dx), vals, "o", ms=2.5, color=color, alpha=0.6,
                    label=None if i else f"{key}, per period")
    ax.axhline(1.0, color="k", lw=0.8)
    ax.set_xticks(x, [f"speed {s}" for s in speeds], fontsize=8)
    ax.set_ylabel("period E1 / windowed full E1 [-]")
    ax.set_title("scatter of the period-by-period index (chaos vs periodic orbits)", fontsize=9)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3, axis="y")
    return fig, axes



def plot_driving_gear_configs(studies: dict, levels: dict):
    """Figs 2.13/2.14 in both configurations: pinion rotation from rest, speed and acceleration.

    Columns are the configurations (``studies``: name -> :class:`FourDofStudy`), the full model drawn under the
    decoupled one in every panel; the thesis's legible axis levels are drawn as dashed lines.

    Parameters
    ----------
    studies : dict
        Configuration name -> study (e.g. ``{"thesis": ..., "vehicle": ...}``).
    levels : dict
        Thesis levels to draw: ``"theta"`` (largest legible angle tick [rad]), ``"omega"`` (``(lo, hi)`` of the
        legible speed ticks [rad/s]), ``"alpha"`` (``(lo, hi)`` acceleration ticks [rad/s²]); each value a
        ``(numbers, source)`` pair.
    """
    names = list(studies)
    fig, axes = plt.subplots(3, len(names), figsize=(5.2 * len(names), 7.4), sharex=True, layout="constrained",
                             squeeze=False)
    rows = (("rotation from the start [rad]", lambda s: s.y[:, 1] - s.y[0, 1], "theta"),
            ("speed [rad/s]", lambda s: s.y[:, 5], "omega"),
            ("acceleration [rad/s²]", lambda s: s.extras["alpha"][:, 1], "alpha"))
    for j, name in enumerate(names):
        st = studies[name]
        for i, (label, fn, key) in enumerate(rows):
            ax = axes[i, j]
            ax.plot(st.full.t, fn(st.full), color="C3", lw=0.6, label="full")
            ax.plot(st.decoupled.t, fn(st.decoupled), color="C0", lw=1.0, label="decoupled")
            vals, source = levels[key]
            for v in np.atleast_1d(vals):
                ax.axhline(float(v), color="k", ls="--", lw=0.9)
            ax.text(0.01, 0.97, source, transform=ax.transAxes, fontsize=7, va="top", color="0.25",
                    bbox={"fc": "white", "ec": "none", "alpha": 0.8, "pad": 1.0})
            ax.grid(alpha=0.3)
            if j == 0:
                ax.set_ylabel(label)
        axes[0, j].set_title(f"{name} configuration", fontsize=10)
        axes[-1, j].set_xlabel("time [s]")
    for i in range(3):
        lo = min(ax.get_ylim()[0] for ax in axes[i])
        hi = max(ax.get_ylim()[1] for ax in axes[i])
        for ax in axes[i]:
            ax.set_ylim(lo, hi)
    axes[0, 0].legend(fontsize=8, loc="lower right")
    fig.suptitle("driving pinion of pair 2 (input shaft), speed 1, from rest: ours against Zhao (2002) "
                 "Figs 2.13/2.14 axes (dashed)", fontsize=10)
    return fig, axes
