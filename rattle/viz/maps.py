"""Figures of a rattle map: E1 and the rattle mode over engine speed × torque amplitude, one panel per pair."""

from __future__ import annotations

from typing import Any

import numpy as np

from rattle.analysis.maps import RattleMap
from rattle.errors import ParameterError

__all__ = ["MODE_MARKERS", "plot_drag_backlash", "plot_map_overview", "plot_map_speed", "plot_rattle_boundaries"]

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


def _slice(rows: list[dict[str, Any]], key_values: dict[str, float]) -> list[dict[str, Any]]:
    return [r for r in rows if all(r[k] == v for k, v in key_values.items())]


def _grid(rows: list[dict[str, Any]], field: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(rpm, amplitude, values[amp, rpm])`` of ``field`` over engine speed × torque amplitude (NaN: failed)."""
    rpm = np.unique([r["engine_speed_rpm"] for r in rows])
    amp = np.unique([r["torque_amplitude"] for r in rows])
    out = np.full((amp.size, rpm.size), np.nan)
    for r in rows:
        if r["status"] == "ok":
            out[int(np.searchsorted(amp, r["torque_amplitude"])), int(np.searchsorted(rpm, r["engine_speed_rpm"]))] = (
                float(r[field]))
    return rpm, amp, out


def plot_map_overview(rmap: RattleMap, *, title: str = "", mark: tuple[float, float] | None = None,
                      dpi: int = 150) -> Any:
    """E1 of every unladen pair of every speed of a map: one row of panels per speed, one panel per pair.

    Colour: E1 (log scale, one scale for all panels); white line: the rattle boundary (half an impact per
    period, interpolated), hatched side without impacts.  The grid's smallest drag, the backlash scale
    nearest 1 and the first damping ratio are shown.

    Parameters
    ----------
    rmap : RattleMap
        A map over engine speed × torque amplitude (at least 2 × 2 values).
    title : str
        Figure title.
    mark : (float, float), optional
        An operating point to mark on every panel, ``(engine speed [rpm], torque amplitude [N·m])``.
    dpi : int
        Figure resolution [dots per inch].

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.colors import LogNorm
    from matplotlib.figure import Figure

    rows = rmap.rows
    if not rows:
        raise ParameterError("rmap", "an empty map", "a map with at least one row")
    drag = float(min(r["drag_torque"] for r in rows))
    scale = _nearest(np.array([r["backlash_scale"] for r in rows]), 1.0)
    rows = _slice(rows, {"drag_torque": drag, "backlash_scale": scale, "damping_ratio": rows[0]["damping_ratio"]})
    speeds = sorted({r["speed"] for r in rows})
    pairs = {s: sorted({r["pair"] for r in rows if r["speed"] == s}) for s in speeds}
    n_col = max(len(p) for p in pairs.values())
    e1 = np.array([r["e1"] for r in rows if r["status"] == "ok"], dtype=float)
    pos = e1[np.isfinite(e1) & (e1 > 0)]
    n_rpm, n_amp = len({r["engine_speed_rpm"] for r in rows}), len({r["torque_amplitude"] for r in rows})
    if pos.size == 0 or n_rpm < 2 or n_amp < 2:
        raise ParameterError("rmap", "fewer than 2 x 2 operating points with E1 > 0",
                             "a map over engine speed x torque amplitude")
    norm = LogNorm(vmin=max(float(pos.min()), 1e-3), vmax=max(float(pos.max()), 1e-2))
    fig = Figure(figsize=(2.5 * n_col + 1.4, 2.1 * len(speeds) + 0.8), dpi=dpi, layout="constrained")
    axes = fig.subplots(len(speeds), n_col, sharex=True, sharey=True, squeeze=False)
    mesh = None
    for i, s in enumerate(speeds):
        for j in range(n_col):
            ax = axes[i, j]
            if j >= len(pairs[s]):
                ax.set_axis_off()
                continue
            p = pairs[s][j]
            sel = _slice(rows, {"speed": s, "pair": p})
            rpm, amp, val = _grid(sel, "e1")
            _, _, imp = _grid(sel, "impacts_per_period")
            ax.set_facecolor(ZERO_COLOR)
            mesh = ax.pcolormesh(rpm, amp, np.where(val > 0, val, np.nan), norm=norm, cmap="viridis",
                                 shading="nearest")
            if np.nanmax(imp) > 0.5 > np.nanmin(imp):
                ax.contour(rpm, amp, imp, levels=[0.5], colors="w", linewidths=1.2)
                ax.contourf(rpm, amp, imp, levels=[-1.0, 0.5], colors="none", hatches=["////"])
            if mark is not None:
                ax.plot(*mark, marker="*", ms=10, color="r", mec="w", ls="none")
            ax.set_title(f"speed {s}, pair {p}", fontsize=9)
            if i == len(speeds) - 1:
                ax.set_xlabel("engine speed [rpm]")
            if j == 0:
                ax.set_ylabel("τa [N·m]")
    if mesh is not None:
        fig.colorbar(mesh, ax=axes.ravel().tolist(), label="E1 [-]", shrink=0.6)
    fig.suptitle(f"{title} (drag {drag:g} N·m; white line: rattle boundary, hatched: no impact)".strip(), fontsize=10)
    return fig


def plot_rattle_boundaries(panels: dict[str, dict[str, RattleMap]], speed: int, pair: int, *,
                           mark: tuple[float, float] | None = None, dpi: int = 150) -> Any:
    """The rattle boundary (half an impact per period) of one pair over engine speed × amplitude, map by map.

    Parameters
    ----------
    panels : dict
        Panel title -> {legend label -> RattleMap} (e.g. one panel of maps at several drag torques, one of
        maps at several backlash tolerances); each map's smallest drag, backlash scale nearest 1 and
        first damping ratio are drawn.
    speed, pair : int
        The pair shown.
    mark : (float, float), optional
        An operating point to mark, ``(engine speed [rpm], torque amplitude [N·m])``.
    dpi : int
        Figure resolution [dots per inch].

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    fig = Figure(figsize=(4.2 * len(panels) + 0.4, 4.2), dpi=dpi, layout="constrained")
    axes = fig.subplots(1, len(panels), sharey=True, squeeze=False)[0]
    for ax, (title, maps_by_label) in zip(axes, panels.items(), strict=True):
        handles = []
        for k, (label, rmap) in enumerate(maps_by_label.items()):
            rows = [r for r in rmap.rows if r["speed"] == speed and r["pair"] == pair]
            if not rows:
                raise ParameterError("panels", f"{title}: {label}", f"maps with speed {speed}, pair {pair}")
            drag = float(min(r["drag_torque"] for r in rows))
            scale = _nearest(np.array([r["backlash_scale"] for r in rows]), 1.0)
            rpm, amp, imp = _grid(_slice(rows, {"drag_torque": drag, "backlash_scale": scale}), "impacts_per_period")
            color = f"C{k % 10}"
            if np.nanmax(imp) > 0.5 > np.nanmin(imp):
                ax.contour(rpm, amp, imp, levels=[0.5], colors=color, linewidths=1.5)
            handles.append(Line2D([], [], color=color, lw=1.5, label=label))
        if mark is not None:
            ax.plot(*mark, marker="*", ms=12, color="r", mec="w", ls="none")
            handles.append(Line2D([], [], marker="*", ms=10, color="r", ls="none", label="thesis operating point"))
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("engine speed [rpm]")
        ax.legend(handles=handles, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.18), ncol=2,
                  frameon=False)
    axes[0].set_ylabel("torque fluctuation τa [N·m]")
    fig.suptitle(f"rattle boundary (half an impact per period) of speed {speed}, pair {pair}", fontsize=10)
    return fig
