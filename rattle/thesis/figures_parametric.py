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
    axes[2].set_title("from rest, rigid-estimate drive 325 sin(38.8 t) rad/s²: per-period modes "
                      + ", ".join(m["per_period"].labels[:3]) + ", ...", fontsize=9)
    axes[2].set_ylabel("q [um]")
    axes[2].set_xlabel("time [s]")
    return fig, axes


def plot_sweeps(s):
    """Figs 5.4/5.5: E1 against drag torque for three backlash values, and against backlash at zero drag."""
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10.0, 3.6), layout="constrained")
    for k, rows in s["drag_rows"].items():
        ax1.semilogy(s["drags"], [r.values["e1"] for r in rows], ".-", label=f"backlash {k}")
    ax1.set_xlabel("drag torque [N m]")
    ax1.set_ylabel("E1 [-]")
    ax1.legend(fontsize=8)
    ax1.grid(alpha=0.3, which="both")
    ax2.plot(s["back_grid"] / s["b0"] * 100, [r.values["e1"] for r in s["back_rows"]], ".-")
    ax2.set_xlabel("backlash [% of 1.25e-4 m]")
    ax2.set_ylabel("E1 [-] (drag 0)")
    ax2.grid(alpha=0.3)
    return fig, (ax1, ax2)
