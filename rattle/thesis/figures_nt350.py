"""Figure layouts of the NT350 chapter (Zhao 2002, ch. 4): traces, rows, rattle panels, bars."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import matplotlib.pyplot as plt
import numpy as np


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
                       half_backlash: float, title: str, excitation_label: str = r"$r_{b,1}\ddot\theta_1$ [m/s²]"):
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
    ax[2].set_ylabel(excitation_label)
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

