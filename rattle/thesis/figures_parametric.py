"""Figures of ``notebooks/ch5_parametric`` (Zhao 2002, ch. 5), drawn from the records of
:mod:`rattle.thesis.parametric`."""

from __future__ import annotations

import matplotlib.pyplot as plt


# ------------------------------------------------------------------------------ chapter 5
def plot_modes(m):
    """Figs 5.1-5.3: two settled modes (first three periods shown) and a start from rest, q against time."""
    b0 = m["backlash"]
    fig, axes = plt.subplots(3, 1, figsize=(7.0, 7.0), layout="constrained")
    for ax, (name, r) in zip(axes[:2], m["runs"].items(), strict=False):
        sel = r.t <= r.t[0] + 3 * r.period
        ax.plot(r.t[sel], r.q[sel] * 1e6, lw=0.8)
        for y in (b0, -b0):
            ax.axhline(y * 1e6, color="k", ls="--", lw=0.7)
        ax.set_title(f"{name}: classified {r.mode!r}, {r.n_drive} drive / {r.n_coast} coast impacts", fontsize=9)
        ax.set_ylabel("q [um]")
    start = m["start"]
    axes[2].plot(start.t, start.y[:, 0] * 1e6, lw=0.8)
    for y in (b0, -b0):
        axes[2].axhline(y * 1e6, color="k", ls="--", lw=0.7)
    axes[2].set_title(f"from rest, baseline drive {m['drive_amplitude']:.0f} rad/s² at 38.8 rad/s: per-period modes "
                      + ", ".join(m["per_period"].labels[:3]) + ", ...", fontsize=9)
    axes[2].set_ylabel("q [um]")
    axes[2].set_xlabel("time [s]")
    return fig, axes


def plot_sweeps(s, stops: dict[str, float | None], e1_axis: tuple[float, float], e1_axis_55: tuple[float, float]):
    """Figs 5.4/5.5: E1 against drag torque (three backlash values; the vehicle configuration dashed) on the
    thesis's drag axis 0-0.2 N·m, and against backlash (multiples of 1.25e-4 m) at zero drag.

    ``stops`` are the bisected drags that end impacts per configuration [N·m]; ``e1_axis`` and ``e1_axis_55``
    the legible index spans of the thesis's Figs 5.4 and 5.5, shaded.
    """
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10.0, 4.6), layout="constrained")
    for k, rows in s["drag_rows"].items():
        ax1.semilogy(s["drags"], [max(r.values["e1"], 1e-3) for r in rows], ".-", label=f"backlash {k}")
    if s["drag"].get("e1_vehicle") is not None:
        ax1.semilogy(s["drags"], [max(v, 1e-3) for v in s["drag"]["e1_vehicle"]], "k--", lw=1.0,
                     label="vehicle configuration, 100 %")
    ax1.axhspan(*e1_axis, color="C3", alpha=0.12, label="Zhao (2002) Fig 5.4 index axis")
    ax1.axvspan(0.15, 0.20, color="0.85", zorder=0, label="Zhao (2002) Figs 5.9/5.10: rattle ends")
    for (name, x), ls in zip(stops.items(), ("-", "--"), strict=False):
        if x is not None:
            ax1.axvline(x, color="k", ls=ls, lw=0.8)
            ax1.text(x, 0.98, f" {name}: {x:.3f}", transform=ax1.get_xaxis_transform(), fontsize=7, va="top")
    ax1.set_xlim(0.0, 0.2)
    ax1.set_xlabel("drag torque [N m]")
    ax1.set_ylabel("E1 [-]")
    ax1.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2)
    ax1.grid(alpha=0.3, which="both")
    ax2.plot(s["back_grid"] / 1.25e-4, [r.values["e1"] for r in s["back_rows"]], ".-", label="ours (drag 0)")
    ax2.axvline(1.0, color="C3", ls=":", lw=1.2, label="Zhao (2002) Fig 5.5: minimum at 1")
    ax2.set_xlim(0.9, 1.1)
    ax2.set_xlabel("backlash [x 1.25e-4 m]")
    ax2.set_ylabel("E1 [-] (drag 0)")
    ax2.set_title(f"Zhao (2002) Fig 5.5 index axis: {e1_axis_55[0]:g}-{e1_axis_55[1]:g}", fontsize=9)
    ax2.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2)
    ax2.grid(alpha=0.3)
    return fig, (ax1, ax2)


def plot_five_drags(five, backlash: float):
    """Figs 5.6-5.10: relative displacement at the thesis's five drags, one column per configuration."""
    names = list(five["runs"])
    fig, axes = plt.subplots(5, len(names), sharex="col", sharey=True, figsize=(4.2 * len(names), 8.0),
                             layout="constrained", squeeze=False)
    for j, name in enumerate(names):
        for i, r in enumerate(five["runs"][name]):
            ax = axes[i, j]
            sel = r.t <= r.t[0] + 3 * r.period
            ax.plot(r.t[sel] - r.t[0], r.q[sel] * 1e6, lw=0.7)
            for y in (backlash, -backlash):
                ax.axhline(y * 1e6, color="k", ls="--", lw=0.6)
            ax.set_title(f"{name}, drag {r.params['drag_torque']:.2f} N m (Fig 5.{6 + i}): {r.mode}", fontsize=8)
            ax.grid(alpha=0.3)
        axes[-1, j].set_xlabel("time in the settled window [s]")
    for i in range(5):
        axes[i, 0].set_ylabel("q [um]")
    return fig, axes
