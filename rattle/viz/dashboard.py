"""The rattle explorer as a dashboard: any speed and unladen pair, live sliders, one reused figure.

Served by Voilà (``make app``, the notebook ``app/rattle_explorer.ipynb`` calls :func:`dashboard`) or run
in JupyterLab (``make lab``).  Every slider change recomputes the pair's rattle response on the fast path
of :func:`rattle.analysis.explorer.explore` (baseline frequency response -> exact piecewise SDOF -> E1)
and redraws the figure of :class:`rattle.viz.explorer.ExplorerView`.  The status line states the
inputs and the results in words and in ``data-*`` attributes (what the browser test reads).
"""

from __future__ import annotations

import html
import math
import time
from typing import Any

from rattle.analysis.explorer import ExplorerResult, build_explorer, explore
from rattle.components.excitation import FIRING_ORDER_I4
from rattle.transmission import Transmission, load_transmission
from rattle.viz.explorer import ExplorerView

__all__ = ["DASHBOARD_SLIDERS", "dashboard", "status_html"]

#: Slider name -> (label, min, max, step, factor to SI): the explorer's inputs in the units a reader uses.
DASHBOARD_SLIDERS: dict[str, tuple[str, float, float, float, float]] = {
    "frequency": ("excitation ω [rad/s]", 20.0, 400.0, 0.2, 1.0),
    "amplitude": ("torque fluct. τa [N·m]", 0.0, 80.0, 1.0, 1.0),
    "drag_torque": ("drag τd [N·m]", 0.0, 0.3, 0.005, 1.0),
    "backlash": ("half backlash b [µm]", 25.0, 250.0, 5.0, 1e-6),
    "damping_ratio": ("mesh damping ζ [-]", 0.005, 0.3, 0.005, 1.0),
}


def status_html(res: ExplorerResult, crank_order: float, seconds: float) -> str:
    """The status line of a result: inputs, E1, impacts, mode, and the time of the update.

    Parameters
    ----------
    res : ExplorerResult
        The evaluation shown.
    crank_order : float
        Excitation order of the engine (firing pulses per crank revolution) [-]: the crank speed in rpm
        is ``60 ω / (2π · order)``.
    seconds : float
        Compute + draw time [s].
    """
    p = res.params
    rpm = 60.0 * p["frequency"] / (2.0 * math.pi * crank_order)
    attrs = {
        "data-frequency": f"{p['frequency']:.6g}", "data-amplitude": f"{p['amplitude']:.6g}",
        "data-drag": f"{p['drag_torque']:.6g}", "data-backlash": f"{p['backlash']:.6g}",
        "data-damping": f"{p['damping_ratio']:.6g}", "data-e1": f"{res.e1:.6g}", "data-mode": res.mode,
        "data-impacts": f"{res.impacts_per_period:.6g}",
    }
    attr_text = " ".join(f'{k}="{html.escape(v)}"' for k, v in attrs.items())
    warn = "" if res.linear else " (clutch leaves its stage: the harmonic drive is approximate)"
    return (f'<div class="rattle-status" {attr_text}>'
            f"ω = {p['frequency']:.1f} rad/s (crank {rpm:.0f} rpm), τa = {p['amplitude']:.0f} N·m, "
            f"τd = {p['drag_torque']:.3f} N·m, b = {p['backlash'] * 1e6:.0f} µm, ζ = {p['damping_ratio']:.3f}"
            f"<br><b>E1 = {res.e1:.4g}</b>, {res.impacts_per_period:.1f} impacts per period "
            f"({res.n_drive} drive, {res.n_coast} coast), mode: <b>{html.escape(res.mode)}</b>, "
            f"max |f| = {res.max_force:.0f} N{warn} &nbsp; <small>[{1e3 * seconds:.0f} ms]</small></div>")


def dashboard(transmission: Transmission | None = None, speed: int = 1, pair: int | None = 2,
              **explore_kwargs: Any) -> Any:
    """The explorer dashboard: speed and pair menus, five sliders, the figure and a status line.

    Parameters
    ----------
    transmission : Transmission, optional
        Default: the shipped description.
    speed : int
        Engaged speed at start.
    pair : int, optional
        Unladen pair at start (None: the first unladen pair of ``speed``).
    **explore_kwargs
        Passed to :func:`rattle.analysis.explorer.explore` (``settle_periods``, ``n_periods``,
        ``samples_per_period``).

    Returns
    -------
    ipywidgets.VBox
        With ``.redraw()`` (recompute and draw; returns the compute + draw time [s]), ``.sliders``,
        ``.speed``, ``.pair`` and ``.last`` (the shown :class:`ExplorerResult`).
    """
    import ipywidgets as widgets

    tr = load_transmission() if transmission is None else transmission
    order = float(FIRING_ORDER_I4)
    kw = {"n_periods": 6, "samples_per_period": 2048, **explore_kwargs}
    view = ExplorerView(figsize=(8.5, 5.6), dpi=96)
    speeds = list(range(1, tr.n_speeds + 1))
    speed_menu = widgets.Dropdown(options=speeds, value=speed, description="speed",
                                  layout=widgets.Layout(width="160px"))
    pair_menu = widgets.Dropdown(description="pair", layout=widgets.Layout(width="160px"))
    sliders = {name: widgets.FloatSlider(min=lo, max=hi, step=step, description=label, continuous_update=False,
                                         readout_format=".4g", style={"description_width": "150px"},
                                         layout=widgets.Layout(width="460px"))
               for name, (label, lo, hi, step, _u) in DASHBOARD_SLIDERS.items()}
    image = widgets.Image(format="png", layout=widgets.Layout(max_width="820px"))
    status = widgets.HTML()
    state: dict[str, Any] = {"model": None, "busy": False}

    def unladen(sp: int) -> list[int]:
        return [role.pair for role in tr.speed(sp).unladen]

    def load_model() -> None:
        mdl = build_explorer(tr, speed_menu.value, pair_menu.value)
        state["model"] = mdl
        state["busy"] = True
        try:
            for name, (_l, lo, hi, _s, unit) in DASHBOARD_SLIDERS.items():
                sliders[name].value = min(max(mdl.defaults[name] / unit, lo), hi)
        finally:
            state["busy"] = False

    def redraw(*_: Any) -> float:
        if state["busy"]:
            return 0.0
        w0 = time.perf_counter()
        values = {n: s.value * DASHBOARD_SLIDERS[n][4] for n, s in sliders.items()}
        res = explore(state["model"], **values, **kw)
        image.value = view.update(res)
        dt = time.perf_counter() - w0
        status.value = status_html(res, order, dt)
        box.last = res
        return dt

    def on_speed(change: dict) -> None:
        state["busy"] = True
        try:
            opts = unladen(change["new"])
            pair_menu.options = opts
            pair_menu.value = opts[0]
        finally:
            state["busy"] = False
        load_model()
        redraw()

    def on_pair(change: dict) -> None:
        if state["busy"]:
            return
        load_model()
        redraw()

    pair_menu.options = unladen(speed)
    pair_menu.value = pair if pair in pair_menu.options else pair_menu.options[0]
    names = list(sliders)
    controls = widgets.HBox([widgets.VBox([speed_menu, pair_menu]),
                             widgets.VBox([sliders[n] for n in names[:3]]),
                             widgets.VBox([sliders[n] for n in names[3:]])])
    box = widgets.VBox([controls, status, image])
    load_model()
    for s in sliders.values():
        s.observe(redraw, names="value")
    speed_menu.observe(on_speed, names="value")
    pair_menu.observe(on_pair, names="value")
    box.redraw, box.sliders, box.speed, box.pair, box.view = redraw, sliders, speed_menu, pair_menu, view
    redraw()
    return box
