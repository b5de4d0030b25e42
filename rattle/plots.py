"""Figure functions shared by the notebooks and the figure tests.

Every function takes model objects or results, draws on a new figure and
returns ``(fig, axes)``; nothing here computes physics.  Axes are labelled in
SI units (angles of the clutch in degrees, as in the thesis figure).
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from rattle.clutch import ClutchDamper
from rattle.excitation import EngineTorque

__all__ = ["plot_clutch_characteristic", "plot_engine_torque"]


def plot_engine_torque(tau: EngineTorque, n_samples: int = 721, order: int = 2):
    """Engine torque over one crankshaft revolution (analogue of Zhao 2002, Fig 2.2).

    Parameters
    ----------
    tau : EngineTorque
        The excitation.
    n_samples : int
        Number of samples over the revolution.
    order : int
        Engine order of the fundamental (2 for a four-stroke four-cylinder engine).
    """
    t_rev = tau.revolution_period(order)
    t = np.linspace(0.0, t_rev, n_samples)
    crank_deg = np.degrees(tau.crank_speed(order) * t)
    fig, ax = plt.subplots(figsize=(6.4, 3.4), layout="constrained")
    ax.plot(crank_deg, tau.torque(t), color="C0", label=r"$\tau(t)$")
    ax.axhline(tau.mean, color="0.4", ls="--", lw=1, label=rf"mean $\tau_m$ = {tau.mean:g} N·m")
    ax.set_xlim(0, 360)
    ax.set_xticks(np.arange(0, 361, 90))
    ax.set_xlabel("crank angle over one engine revolution [deg]")
    ax.set_ylabel("engine torque [N·m]")
    ax.set_title(f"one revolution = {t_rev * 1e3:.0f} ms at the implied crank speed")
    ax.legend(loc="lower right", fontsize=8)
    ax.grid(alpha=0.3)
    return fig, ax


def plot_clutch_characteristic(clutch: ClutchDamper, delta_range_deg: tuple[float, float] = (-20.0, 20.0),
                               n_samples: int = 801):
    """Clutch-damper torque against wind-up angle (analogue of Zhao 2002, Fig 2.12)."""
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
    ax.set_xlabel(r"wind-up angle $\theta_1-\theta_2$ [deg]  (coast $<0<$ drive)")
    ax.set_ylabel("clutch torque [N·m]")
    ax.legend(fontsize=8, loc="upper left")
    ax.grid(alpha=0.3)
    return fig, ax
