"""Figures of frequency responses: stable/unstable branches, folds and jumps, marching sweeps (matplotlib)."""

from __future__ import annotations

from typing import Any

import numpy as np

from rattle.analysis.periodic.frf import FrequencyResponse, SweepResult
from rattle.analysis.periodic.harmonic_balance import HBBranch

__all__ = ["mark_special_points", "plot_branch_multipliers", "plot_frequency_response", "plot_hb_convergence"]


def _runs(mask: np.ndarray) -> list[slice]:
    """Maximal runs of True in ``mask`` as slices (each extended by one point to close gaps)."""
    out, start = [], None
    for i, m in enumerate(mask):
        if m and start is None:
            start = i
        if not m and start is not None:
            out.append(slice(max(start - 1, 0), i + 1))
            start = None
    if start is not None:
        out.append(slice(max(start - 1, 0), len(mask)))
    return out


def plot_frequency_response(frf: FrequencyResponse, sweeps: list[SweepResult] | None = None,
                            hb: list[HBBranch] | None = None, ax: Any = None, quantity: str = "extrema",
                            title: str | None = None) -> Any:
    """Plot ``x_max`` and ``x_min`` (or ``x_rms``) against frequency.

    Stable parts solid, unstable dashed, folds (jumps) as markers, sweeps as symbols (up ▲, down ▼), HB
    branches thin grey.  Returns the axes.
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(8, 5))
    first = {"stable": True, "unstable": True}
    for br in frf.branches:
        w = br.values
        st = br.stable
        curves = [br.x_max, br.x_min] if quantity == "extrema" else [br.x_rms]
        for y in curves:
            for sl in _runs(st):
                ax.plot(w[sl], y[sl], "-", color="C0", lw=1.8, label="stable (continuation)" if first["stable"]
                        else None)
                first["stable"] = False
            for sl in _runs(~st):
                ax.plot(w[sl], y[sl], "--", color="C3", lw=1.4,
                        label="unstable (continuation)" if first["unstable"] else None)
                first["unstable"] = False
    for k, (p, _direction) in enumerate(frf.jumps):
        o = p.orbit
        if o is None:
            continue
        ys = [o.x_max, o.x_min] if quantity == "extrema" else [o.x_rms]
        ax.plot([p.value] * len(ys), ys, "o", mfc="none", mec="k", ms=8,
                label="fold (jump)" if k == 0 else None)
        ax.axvline(p.value, color="0.7", lw=0.6, zorder=0)
    for sw in sweeps or []:
        mk, col = ("^", "C2") if sw.direction == "up" else ("v", "C1")
        ys = [sw.x_max, sw.x_min] if quantity == "extrema" else [sw.x_rms]
        for j, y in enumerate(ys):
            ax.plot(sw.frequencies, y, mk, color=col, ms=3.5, alpha=0.8,
                    label=f"marching sweep {sw.direction}" if j == 0 else None)
    for j, b in enumerate(hb or []):
        ax.plot(b.frequencies, b.x_max, "-", color="0.5", lw=0.8, label=f"HB H={b.n_harmonics}" if j == 0 else None)
        ax.plot(b.frequencies, b.x_min, "-", color="0.5", lw=0.8)
    ax.set_xlabel("excitation frequency Ω")
    ax.set_ylabel("x_max, x_min" if quantity == "extrema" else "x_rms")
    if title:
        ax.set_title(title)
    ax.legend(fontsize=8, loc="best")
    return ax


#: Marker of each special-point kind in :func:`mark_special_points`.
_MARKS = {"grazing": ("D", "C4", "grazing"), "period_doubling": ("s", "C5", "period doubling")}


def mark_special_points(ax: Any, frf: FrequencyResponse, kinds: tuple[str, ...] = ("grazing", "period_doubling")
                        ) -> Any:
    """Mark the special points of ``kinds`` at the orbit's ``x_max`` on frequency-response axes; returns ``ax``."""
    seen: set[str] = set()
    for p in frf.special_points():
        if p.kind not in kinds or p.orbit is None:
            continue
        mk, col, lab = _MARKS.get(p.kind, ("x", "k", p.kind))
        ax.plot([p.value], [p.orbit.x_max], mk, color=col, ms=6, mfc="none", mew=1.4,
                label=lab if p.kind not in seen else None, zorder=5)
        seen.add(p.kind)
    ax.legend(fontsize=8, loc="best")
    return ax


def plot_branch_multipliers(frf: FrequencyResponse, ax: Any = None, title: str | None = None) -> Any:
    """Stability map: the moduli of both Floquet multipliers along every branch against frequency, unit circle
    dashed, folds (solid red) and period doublings (dotted brown) as vertical lines.  Returns the axes."""
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(8, 3.5))
    for j, br in enumerate(frf.branches):
        mu = np.abs(np.asarray(br.multipliers))
        order = np.sort(mu, axis=1)
        ax.plot(br.values, order[:, 1], "-", color="C0", lw=1.3, label="larger |μ|" if j == 0 else None)
        ax.plot(br.values, order[:, 0], "-", color="C2", lw=0.9, label="smaller |μ|" if j == 0 else None)
    ax.axhline(1.0, color="k", ls="--", lw=0.8, label="|μ| = 1")
    for p in frf.special_points():
        if p.kind in ("fold", "period_doubling"):
            ax.axvline(p.value, color="C3" if p.kind == "fold" else "C5", lw=0.6 if p.kind == "fold" else 1.2,
                       ls="-" if p.kind == "fold" else ":", alpha=0.8)
    ax.set_yscale("log")
    ax.set_xlabel("excitation frequency Ω")
    ax.set_ylabel("|Floquet multiplier|")
    if title:
        ax.set_title(title)
    ax.legend(fontsize=8, loc="best")
    return ax


def plot_hb_convergence(curves: dict[str, dict[int, float | None]], ax: Any = None) -> Any:
    """HB error against the number of harmonics, one curve per orbit (log-log; failures left out)."""
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(6, 4))
    for name, errs in curves.items():
        hs = [h for h, e in errs.items() if e is not None]
        ax.loglog(hs, [max(errs[h], 1e-17) for h in hs], "o-", ms=4, label=name)
    ax.set_xlabel("number of harmonics H")
    ax.set_ylabel("max |x_HB − x_shooting| / b")
    ax.grid(True, which="major", alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    return ax
