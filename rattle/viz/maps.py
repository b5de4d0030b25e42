"""Figures of a rattle map: E1 and the rattle mode over engine speed × torque amplitude, one panel per pair."""

from __future__ import annotations

from typing import Any

import numpy as np

from rattle.analysis.maps import RattleMap
from rattle.errors import ParameterError

__all__ = ["MODE_MARKERS", "plot_drag_backlash", "plot_map_speed"]

#: Marker of each rattle mode on the map (drawn at the operating point).
MODE_MARKERS = {"no impact": ("o", "none"), "single-sided": ("^", "k"), "double-sided": ("s", "k"),
                "irregular": ("x", "k")}
#: Colour of cells where E1 is 0 (the loose gear never touches a flank and feels no drag).
ZERO_COLOR = "0.88"


def _nearest(values: np.ndarray, target: float) -> float:
    u = np.unique(values)
    return float(u[np.argmin(np.abs(u - target))])


def plot_map_speed(rmap: RattleMap, speed: int, *, drag_torque: float | None = None,
                   backlash_scale: float = 1.0, damping_ratio: float | None = None,
                   mark: tuple[float, float] | None = None, dpi: int = 150) -> Any:
    """E1 (colour, log scale) and mode (markers) of every unladen pair of one speed.

    Parameters
    ----------
    rmap : RattleMap
    speed : int
        Engaged speed.
    drag_torque, backlash_scale, damping_ratio : float, optional
        The slice of the other grid axes shown (nearest grid value); default the smallest drag, the
        backlash scale nearest 1 and the first damping ratio.
    mark : (float, float), optional
        An operating point to mark, ``(engine speed [rpm], torque amplitude [N·m])``.
    dpi : int
        Figure resolution [dots per inch].

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.colors import LogNorm
    from matplotlib.figure import Figure

    rows = [r for r in rmap.rows if r["speed"] == speed]
    if not rows:
        raise ParameterError("speed", speed, f"one of {sorted({r['speed'] for r in rmap.rows})}")
    col = {k: np.array([r[k] for r in rows]) for k in rows[0]}
    drag = float(np.min(col["drag_torque"])) if drag_torque is None else _nearest(col["drag_torque"], drag_torque)
    scale = _nearest(col["backlash_scale"], backlash_scale)
    zeta = float(col["damping_ratio"][0]) if damping_ratio is None else _nearest(col["damping_ratio"], damping_ratio)
    sel = (col["drag_torque"] == drag) & (col["backlash_scale"] == scale) & (col["damping_ratio"] == zeta)
    pairs = sorted(set(col["pair"][sel].tolist()))
    rpm, amp = np.unique(col["engine_speed_rpm"][sel]), np.unique(col["torque_amplitude"][sel])
    e1_all = col["e1"][sel & (col["status"] == "ok")].astype(float)
    pos = e1_all[np.isfinite(e1_all) & (e1_all > 0)]
    norm = LogNorm(vmin=max(pos.min(), 1e-3), vmax=max(pos.max(), 1e-2)) if pos.size else None
    n = len(pairs)
    fig = Figure(figsize=(3.4 * n + 1.2, 3.4), dpi=dpi, layout="constrained")
    axes = fig.subplots(1, n, sharey=True, squeeze=False)[0]
    mesh = None
    for ax, p in zip(axes, pairs, strict=True):
        grid = np.full((amp.size, rpm.size), np.nan)
        modes: dict[str, list[tuple[float, float]]] = {}
        for r in rows:
            if r["pair"] != p or r["drag_torque"] != drag or r["backlash_scale"] != scale \
                    or r["damping_ratio"] != zeta:
                continue
            i, j = int(np.searchsorted(amp, r["torque_amplitude"])), int(np.searchsorted(rpm, r["engine_speed_rpm"]))
            if r["status"] == "ok" and np.isfinite(r["e1"]) and r["e1"] > 0:
                grid[i, j] = r["e1"]
            modes.setdefault(r["mode"] if r["status"] == "ok" else "failed", []).append(
                (r["engine_speed_rpm"], r["torque_amplitude"]))
        if rpm.size > 1 and amp.size > 1:
            ax.set_facecolor(ZERO_COLOR)
            mesh = ax.pcolormesh(rpm, amp, grid, norm=norm, cmap="viridis", shading="nearest")
        for mode, pts in modes.items():
            marker, color = MODE_MARKERS.get(mode, ("*", "r"))
            xy = np.array(pts)
            ax.scatter(xy[:, 0], xy[:, 1], marker=marker, s=14, facecolors=color,
                       edgecolors="0.4" if color == "none" else None, linewidths=0.6, label=mode)
        if mark is not None:
            ax.plot(*mark, marker="*", ms=12, color="r", mec="w", ls="none", label="thesis operating point")
        ax.set_title(f"pair {p}")
        ax.set_xlabel("engine speed [rpm]")
    axes[0].set_ylabel("torque fluctuation τa [N·m]")
    if mesh is not None:
        fig.colorbar(mesh, ax=axes.tolist(), label="E1 [-]")
    handles, labels = axes[-1].get_legend_handles_labels()
    uniq = dict(zip(labels, handles, strict=True))
    fig.legend(list(uniq.values()), list(uniq.keys()), loc="outside lower center", ncol=len(uniq), fontsize=8)
    fig.suptitle(f"speed {speed}: drag {drag:g} N·m, backlash × {scale:g}, mesh damping ζ = {zeta:g} "
                 "(grey: E1 = 0)", fontsize=10)
    return fig


def plot_drag_backlash(rmap: RattleMap, speed: int, pair: int, *, engine_speed_rpm: float | None = None,
                       torque_amplitude: float | None = None, dpi: int = 150) -> Any:
    """E1 (colour, log scale) and mode (markers) of one pair over drag torque × backlash scale.

    Parameters
    ----------
    rmap : RattleMap
    speed, pair : int
        Engaged speed and unladen pair.
    engine_speed_rpm, torque_amplitude : float, optional
        The operating point shown (nearest grid value; default the first).
    dpi : int
        Figure resolution [dots per inch].

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.colors import LogNorm
    from matplotlib.figure import Figure

    rows = [r for r in rmap.rows if r["speed"] == speed and r["pair"] == pair]
    if not rows:
        raise ParameterError("pair", pair, f"a pair of speed {speed} in the map")
    col = {k: np.array([r[k] for r in rows]) for k in rows[0]}
    rpm = float(col["engine_speed_rpm"][0]) if engine_speed_rpm is None else _nearest(col["engine_speed_rpm"],
                                                                                     engine_speed_rpm)
    amp = float(col["torque_amplitude"][0]) if torque_amplitude is None else _nearest(col["torque_amplitude"],
                                                                                     torque_amplitude)
    sel = [r for r in rows if r["engine_speed_rpm"] == rpm and r["torque_amplitude"] == amp]
    drag = np.unique([r["drag_torque"] for r in sel])
    scale = np.unique([r["backlash_scale"] for r in sel])
    grid = np.full((scale.size, drag.size), np.nan)
    modes: dict[str, list[tuple[float, float]]] = {}
    for r in sel:
        i, j = int(np.searchsorted(scale, r["backlash_scale"])), int(np.searchsorted(drag, r["drag_torque"]))
        if r["status"] == "ok" and np.isfinite(r["e1"]) and r["e1"] > 0:
            grid[i, j] = r["e1"]
        modes.setdefault(r["mode"] if r["status"] == "ok" else "failed", []).append(
            (r["drag_torque"], r["backlash_scale"]))
    pos = grid[np.isfinite(grid)]
    fig = Figure(figsize=(5.6, 3.8), dpi=dpi, layout="constrained")
    ax = fig.subplots()
    ax.set_facecolor(ZERO_COLOR)
    if pos.size and drag.size > 1 and scale.size > 1:
        norm = LogNorm(vmin=max(pos.min(), 1e-3), vmax=max(pos.max(), 1e-2))
        mesh = ax.pcolormesh(drag, scale, grid, norm=norm, cmap="viridis", shading="nearest")
        fig.colorbar(mesh, ax=ax, label="E1 [-]")
    for mode, pts in modes.items():
        marker, color = MODE_MARKERS.get(mode, ("*", "r"))
        xy = np.array(pts)
        ax.scatter(xy[:, 0], xy[:, 1], marker=marker, s=18, facecolors=color,
                   edgecolors="0.4" if color == "none" else None, linewidths=0.6, label=mode)
    ax.set_xlabel("drag torque on the loose gear τd [N·m]")
    ax.set_ylabel("backlash scale [-] (× the pair's backlash)")
    ax.legend(fontsize=8, loc="upper right")
    ax.set_title(f"speed {speed}, pair {pair}: {rpm:.0f} rpm, τa = {amp:g} N·m (grey: E1 = 0)", fontsize=10)
    return fig
