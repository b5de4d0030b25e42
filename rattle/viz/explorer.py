"""The interactive rattle explorer: a figure that redraws in place and its ipywidgets panel."""

from __future__ import annotations

import io
import time
from typing import Any

import numpy as np

from rattle.analysis.explorer import SLIDERS, ExplorerModel, ExplorerResult, build_explorer, explore


def _envelope(t: np.ndarray, y: np.ndarray, n_bins: int) -> tuple[np.ndarray, np.ndarray]:
    """Min/max envelope of ``y`` in ``n_bins`` bins (2 points per bin), keeping every spike visible."""
    if y.size <= 2 * n_bins:
        return t, y
    m = (y.size // n_bins) * n_bins
    yb = y[:m].reshape(n_bins, -1)
    tb = t[:m].reshape(n_bins, -1)
    i_lo, i_hi = yb.argmin(axis=1), yb.argmax(axis=1)
    rows = np.arange(n_bins)
    first = np.where(i_lo < i_hi, i_lo, i_hi)
    second = np.where(i_lo < i_hi, i_hi, i_lo)
    tt = np.column_stack([tb[rows, first], tb[rows, second]]).ravel()
    yy = np.column_stack([yb[rows, first], yb[rows, second]]).ravel()
    return tt, yy


class ExplorerView:
    """A reused three-panel Agg figure of an :class:`ExplorerResult` (q, contact force, driven accel).

    Parameters
    ----------
    figsize : (float, float)
        Figure size [in].
    dpi : int
        Resolution of the PNG [dots per inch].
    n_bins : int
        Envelope bins per line (each bin draws its minimum and maximum).
    """

    def __init__(self, figsize: tuple[float, float] = (8.0, 5.6), dpi: int = 72, n_bins: int = 600):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        self.fig = Figure(figsize=figsize, dpi=dpi)
        self.canvas = FigureCanvasAgg(self.fig)
        self.n_bins = n_bins
        self.axes = self.fig.subplots(3, 1, sharex=True)
        self.fig.subplots_adjust(left=0.11, right=0.98, bottom=0.09, top=0.88, hspace=0.12)  # fixed: no layout engine
        ax_q, ax_f, ax_a = self.axes
        (self.l_q,) = ax_q.plot([], [], color="C0", lw=0.8)
        self.l_bp = ax_q.axhline(1.0, color="k", ls="--", lw=0.7)
        self.l_bm = ax_q.axhline(-1.0, color="k", ls="--", lw=0.7)
        (self.l_f,) = ax_f.plot([], [], color="C3", lw=0.8)
        (self.l_a,) = ax_a.plot([], [], color="C2", lw=0.8, label="driven (loose) gear")
        (self.l_d,) = ax_a.plot([], [], color="0.3", lw=1.2, label="driving gear")
        ax_q.set_ylabel("$q/b$ [-]")
        ax_f.set_ylabel("contact force [N]")
        ax_a.set_ylabel(r"$\ddot\theta$ [rad/s²]")
        ax_a.set_xlabel("time [excitation periods]")
        ax_a.legend(fontsize=8, loc="upper right")
        from matplotlib.ticker import MaxNLocator

        for ax in self.axes:
            ax.yaxis.set_major_locator(MaxNLocator(4))
            ax.xaxis.set_major_locator(MaxNLocator(8, integer=True))
            ax.grid(alpha=0.3)
        self.title = self.fig.suptitle("", fontsize=9)

    def update(self, res: ExplorerResult) -> bytes:
        """Redraw for ``res`` (lines updated in place) and return the PNG bytes."""
        x = res.t / res.period
        b = res.params["backlash"]
        for line, y in ((self.l_q, res.q / b), (self.l_f, res.force), (self.l_a, res.alpha_driven),
                        (self.l_d, res.alpha_driving)):
            line.set_data(*_envelope(x, y, self.n_bins))
        for ax in self.axes:
            ax.relim()
            ax.autoscale_view()
        self.axes[0].set_xlim(x[0], x[-1])
        p = res.params
        warn = "" if res.linear else "  [clutch leaves its stage: harmonic drive approximate]"
        self.title.set_text(
            f"E1 = {res.e1:.4g}   {res.impacts_per_period:.1f} impacts/period "
            f"({res.n_drive} drive, {res.n_coast} coast)   mode: {res.mode}   max|f| = {res.max_force:.0f} N\n"
            f"τd = {p['drag_torque']:.3f} N·m, b = {p['backlash'] * 1e6:.0f} µm, τa = {p['amplitude']:.0f} N·m, "
            f"ω = {p['frequency']:.0f} rad/s, ζ = {p['damping_ratio']:.3f}{warn}")
        buf = io.BytesIO()
        self.canvas.print_png(buf)
        return buf.getvalue()


def explorer_widget(model: ExplorerModel | None = None, **explore_kwargs: Any) -> Any:
    """Sliders for drag torque, backlash, excitation amplitude and frequency and mesh damping.

    Each change re-runs :func:`explore` and redraws one reused figure into an ``ipywidgets.Image``.

    Parameters
    ----------
    model : ExplorerModel, optional
        Default :func:`build_explorer` (speed 1, pair 2).
    **explore_kwargs
        Passed to :func:`explore` (``settle_periods``, ``n_periods``, ``samples_per_period``).

    Returns
    -------
    ipywidgets.VBox
        The sliders, the image and a status line; ``box.redraw()`` redraws and returns
        ``(compute_s, total_s)``; ``box.last`` holds the last :class:`ExplorerResult`.
    """
    import ipywidgets as widgets

    mdl = build_explorer() if model is None else model
    view = ExplorerView()
    sliders = {}
    for name, (label, lo, hi, step, unit) in SLIDERS.items():
        value = min(max(mdl.defaults[name] / unit, lo), hi)
        sliders[name] = widgets.FloatSlider(value=value, min=lo, max=hi, step=step, description=label,
                                            continuous_update=False, readout_format=".3g",
                                            style={"description_width": "90px"},
                                            layout=widgets.Layout(width="420px"))
    image = widgets.Image(format="png")
    status = widgets.HTML()
    box = widgets.VBox([widgets.HBox([widgets.VBox(list(sliders.values())[:3]),
                                      widgets.VBox(list(sliders.values())[3:])]), image, status])

    def redraw(*_: Any) -> tuple[float, float]:
        w0 = time.perf_counter()
        kw = {n: s.value * SLIDERS[n][4] for n, s in sliders.items()}
        res = explore(mdl, **kw, **explore_kwargs)
        w1 = time.perf_counter()
        image.value = view.update(res)
        w2 = time.perf_counter()
        status.value = f"<small>compute {1e3 * (w1 - w0):.0f} ms, compute + draw {1e3 * (w2 - w0):.0f} ms</small>"
        box.last = res
        return w1 - w0, w2 - w0

    for s in sliders.values():
        s.observe(redraw, names="value")
    box.sliders = sliders
    box.view = view
    box.redraw = redraw
    redraw()
    return box


def time_redraws(model: ExplorerModel, settings: list[dict[str, float]], view: ExplorerView | None = None,
                 **explore_kwargs: Any) -> dict[str, np.ndarray]:
    """Wall-clock time of the explorer's fast path for each setting [s].

    Parameters
    ----------
    model : ExplorerModel
    settings : list of dict
        Keyword arguments of :func:`explore` (e.g. from :func:`random_settings`).
    view : ExplorerView, optional
        Reused figure (created if omitted; its first draw is made before timing).
    **explore_kwargs
        Passed to :func:`explore`.

    Returns
    -------
    dict of ndarray
        ``compute`` (:func:`explore` only) and ``total`` (compute + redraw to PNG) [s], one per setting.
    """
    v = ExplorerView() if view is None else view
    v.update(explore(model, **explore_kwargs))  # warm-up: fonts, caches
    comp, tot = [], []
    for kw in settings:
        w0 = time.perf_counter()
        res = explore(model, **kw, **explore_kwargs)
        w1 = time.perf_counter()
        v.update(res)
        w2 = time.perf_counter()
        comp.append(w1 - w0)
        tot.append(w2 - w0)
    return {"compute": np.array(comp), "total": np.array(tot)}

