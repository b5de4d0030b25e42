"""The interactive explorers of the chapters: figures that redraw in place and their ipywidgets panels.

* :class:`ExplorerView` and :func:`explorer_widget`: the rattle explorer of one unladen pair (relative
  displacement, contact force, gear accelerations), also drawn by the dashboard of ``make app``;
* :func:`engine_torque_explorer`: sliders for the mean and the fluctuation of the engine torque, and
  :func:`engine_torque_gallery`, the same figure precomputed for a few settings, which is what the static book
  can show honestly in place of sliders that cannot recompute without a kernel.

Every axis of an explorer keeps its limits while a slider moves unless the new data would be clipped or would
fill less than a third of the axis (:func:`sticky_limits`), so a change is seen as a change of the curve, not
of the scale.
"""

from __future__ import annotations

import io
import itertools
import math
import time
from typing import Any

import numpy as np

from rattle.analysis.explorer import SLIDERS, ExplorerModel, ExplorerResult, build_explorer, explore
from rattle.components.excitation import EngineTorque

#: Name -> (label, min, max, step) [N·m] of each slider of the engine-torque explorer.
TORQUE_SLIDERS = {"mean": ("mean [N·m]", 10.0, 200.0, 5.0), "amplitude": ("fluct. [N·m]", 0.0, 80.0, 2.0)}


def nice_ceil(x: float) -> float:
    """The smallest number of the form 1, 2, 2.5 or 5 times a power of ten that is >= ``x`` (> 0).

    Examples
    --------
    >>> nice_ceil(0.7), nice_ceil(3.1), nice_ceil(430.0), nice_ceil(2500.0)
    (1.0, 5.0, 500.0, 2500.0)
    """
    if not (math.isfinite(x) and x > 0):
        return 1.0
    decade = 10.0 ** math.floor(math.log10(x))
    for m in (1.0, 2.0, 2.5, 5.0, 10.0):
        if m * decade >= x * (1.0 - 1e-12):
            return m * decade
    return 10.0 * decade  # pragma: no cover - the loop always returns


def sticky_limits(current: tuple[float, float] | None, lo: float, hi: float, *, symmetric: bool = False,
                  minimum: float = 0.0, fill: float = 1.0 / 3.0, headroom: float = 1.1) -> tuple[float, float]:
    """Axis limits for data in ``[lo, hi]`` that change only when they must.

    The current limits are kept while they contain the data and the data spans at least ``fill`` of them;
    otherwise new limits are made: zero included, ``headroom`` beyond the data, rounded out by
    :func:`nice_ceil` (symmetric about zero if ``symmetric``, at least ``+-minimum``).

    Parameters
    ----------
    current : (float, float) or None
        The limits shown now (None: none yet).
    lo, hi : float
        Extent of the new data (same unit as the axis).
    symmetric : bool
        Limits of the form ``(-m, m)``.
    minimum : float
        Smallest half-range of a symmetric axis (e.g. 1.3 keeps the backlash lines of ``q/b`` in view).
    fill : float
        Smallest share of the current span the data must fill to keep the current limits [-].
    headroom : float
        Factor between the data extent and the new limits [-].

    Examples
    --------
    >>> sticky_limits(None, -0.4, 3.1)
    (-0.5, 5.0)
    >>> sticky_limits((-0.5, 5.0), -0.3, 2.9)  # fits and fills: unchanged
    (-0.5, 5.0)
    >>> sticky_limits((-0.5, 5.0), -0.3, 6.0)  # would clip: grows
    (-0.5, 10.0)
    """
    lo, hi = float(np.nan_to_num(lo)), float(np.nan_to_num(hi))
    if symmetric:
        m = max(abs(lo), abs(hi), minimum)
        lo, hi = -m, m
    lo, hi = min(lo, 0.0), max(hi, 0.0)
    if current is not None:
        c_lo, c_hi = current
        if c_lo <= lo and hi <= c_hi and (hi - lo) >= fill * (c_hi - c_lo):
            return (float(c_lo), float(c_hi))
    if symmetric:
        m = nice_ceil(max(hi, minimum / headroom) * headroom)
        return (-m, m)
    new_lo = -nice_ceil(-lo * headroom) if lo < 0 else 0.0
    new_hi = nice_ceil(hi * headroom) if hi > 0 else 0.0
    if new_hi - new_lo <= 0:
        return (-1.0, 1.0)
    return (new_lo, new_hi)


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

    Redraws are blitted: each axes' frame (background, grid, ticks, labels) is cached per set of its limits
    and only the curves and what lies above them are drawn again, in the order of a normal draw, so a redraw
    is that draw pixel for pixel at about a third of its cost.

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
        self._limits: dict[int, tuple[float, float]] = {}  # y-limits shown, kept while the data fits them
        # Blitting: the figure is cut into one horizontal band per axes.  Each band's frame -- what a normal
        # draw puts below the curves: background, grid, ticks and their labels, axis labels -- is drawn once
        # per set of that axes' limits and cached.  A redraw restores the bands, then draws everything from
        # the curves' z-order up (curves, flank lines, spines, legend; then the title) in the order of a
        # normal draw, so the composition is that draw pixel for pixel.
        self._overlay = {ax: [a for a in ax.get_children() if a.get_zorder() >= 2] for ax in self.axes}
        for artists in self._overlay.values():
            for artist in artists:
                artist.set_animated(True)
        self.title.set_animated(True)
        self._frames: list[dict[tuple[float, ...], Any]] = [{} for _ in self.axes]
        self.frames_drawn = 0  # bands drawn from scratch so far (the rest were restored from the cache)

    def update(self, res: ExplorerResult) -> bytes:
        """Redraw for ``res`` (lines updated in place) and return the PNG bytes."""
        x = res.t / res.period
        b = res.params["backlash"]
        for line, y in ((self.l_q, res.q / b), (self.l_f, res.force), (self.l_a, res.alpha_driven),
                        (self.l_d, res.alpha_driving)):
            line.set_data(*_envelope(x, y, self.n_bins))
        ax_q, ax_f, ax_a = self.axes
        qb = res.q / b
        alpha = np.concatenate([res.alpha_driven, res.alpha_driving])
        for ax, y, sym, minimum in ((ax_q, qb, True, 1.3), (ax_f, res.force, False, 0.0), (ax_a, alpha, True, 0.0)):
            ax.set_ylim(sticky_limits(self._limits.get(id(ax)), float(np.min(y)), float(np.max(y)),
                                      symmetric=sym, minimum=minimum))
            self._limits[id(ax)] = ax.get_ylim()
        ax_q.set_xlim(x[0], x[-1])
        p = res.params
        warn = "" if res.linear else "  [clutch leaves its stage: harmonic drive approximate]"
        self.title.set_text(
            f"E1 = {res.e1:.4g}   {res.impacts_per_period:.1f} impacts/period "
            f"({res.n_drive} drive, {res.n_coast} coast)   mode: {res.mode}   max|f| = {res.max_force:.0f} N\n"
            f"τd = {p['drag_torque']:.3f} N·m, b = {p['backlash'] * 1e6:.0f} µm, τa = {p['amplitude']:.0f} N·m, "
            f"ω = {p['frequency']:.0f} rad/s, ζ = {p['damping_ratio']:.3f}{warn}")
        return self._render_png()

    #: Frames kept per band (oldest dropped first).
    MAX_FRAMES = 24

    def _band_boxes(self) -> list[Any]:
        """Display-space box of each axes' band: full width, cut halfway through the gaps between axes."""
        from matplotlib.transforms import Bbox

        w, h = self.canvas.get_width_height()
        pos = [ax.get_position() for ax in self.axes]
        edges = [1.0] + [0.5 * (upper.y0 + lower.y1) for upper, lower in itertools.pairwise(pos)] + [0.0]
        rows = [round((1.0 - e) * h) for e in edges]  # buffer rows, top down
        return [Bbox.from_extents(0, h - rows[i + 1], w, h - rows[i]) for i in range(len(self.axes))]

    def _render_png(self, *, full: bool = False) -> bytes:
        """Compose the cached band frames (a band is redrawn only for limits not seen before) and the overlay
        (curves and what lies above them); PNG bytes.  ``full`` is a normal draw of the whole figure instead,
        nothing animated: the reference the composition must equal."""
        if full:
            animated = [a for artists in self._overlay.values() for a in artists] + [self.title]
            for a in animated:
                a.set_animated(False)
            try:
                self.canvas.draw()
                return self._png()
            finally:
                for a in animated:
                    a.set_animated(True)
        renderer = self.canvas.get_renderer()
        buf = np.asarray(self.canvas.buffer_rgba())
        h = buf.shape[0]
        face = (255 * np.array(self.fig.get_facecolor())).astype(np.uint8)
        for ax, box, cache in zip(self.axes, self._band_boxes(), self._frames, strict=True):
            key = self._frame_key(ax)
            if key in cache:
                self.canvas.restore_region(cache[key])
                continue
            buf[h - round(box.y1):h - round(box.y0)] = face
            ax.draw(renderer)  # animated artists are left out
            self.frames_drawn += 1
            if len(cache) >= self.MAX_FRAMES:
                cache.pop(next(iter(cache)))
            cache[key] = self.canvas.copy_from_bbox(box)
        for ax in self.axes:  # the order of a normal draw: by z-order, then as added
            for artist in sorted(self._overlay[ax], key=lambda a: a.get_zorder()):
                ax.draw_artist(artist)
        self.fig.draw_artist(self.title)
        return self._png()

    def _png(self) -> bytes:
        from PIL import Image

        out = io.BytesIO()
        Image.frombuffer("RGBA", self.canvas.get_width_height(), self.canvas.buffer_rgba(), "raw", "RGBA", 0, 1
                         ).save(out, format="png", compress_level=1)
        return out.getvalue()

    @staticmethod
    def _frame_key(ax: Any) -> tuple[float, ...]:
        return (*ax.get_xlim(), *ax.get_ylim())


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



# ============================================================================ engine-torque explorer
def torque_limits() -> tuple[float, float]:
    """Fixed torque axis of the engine-torque explorer and gallery [N·m]: every slider setting fits.

    Examples
    --------
    >>> torque_limits()
    (-100.0, 300.0)
    """
    (_, m_lo, m_hi, _), (_, _, a_hi, _) = TORQUE_SLIDERS["mean"], TORQUE_SLIDERS["amplitude"]
    step, pad = 50.0, 10.0  # round to 50 N·m with at least 10 N·m to spare
    return (step * math.floor((m_lo - a_hi - pad) / step), step * math.ceil((m_hi + a_hi + pad) / step))


def _engine(mean: float, amplitude: float, frequency: float) -> EngineTorque:
    return EngineTorque(mean=mean, amplitudes=(amplitude,), frequencies=(frequency,))


def engine_torque_explorer(frequency: float = 38.8) -> Any:
    """Sliders for the mean engine torque and its fluctuation amplitude [N·m], redrawing Fig 2.2's analogue.

    The torque axis is fixed (:func:`torque_limits`), so moving a slider moves the curve, not the scale.
    Python callbacks need a live kernel (JupyterLab: ``make lab``); the static book shows
    :func:`engine_torque_gallery` instead.

    Parameters
    ----------
    frequency : float
        Excitation frequency [rad/s].

    Returns
    -------
    ipywidgets.interactive
    """
    import ipywidgets as widgets
    import matplotlib.pyplot as plt

    from rattle.viz.plots import plot_engine_torque

    limits = torque_limits()

    def redraw(mean: float = 150.0, amplitude: float = 40.0) -> None:
        plot_engine_torque(_engine(mean, amplitude, frequency), n_samples=361, ylim=limits)
        plt.show()

    sliders = {name: widgets.FloatSlider(value=value, min=lo, max=hi, step=step, description=label,
                                         continuous_update=False, style={"description_width": "90px"})
               for (name, (label, lo, hi, step)), value in zip(TORQUE_SLIDERS.items(), (150.0, 40.0), strict=True)}
    return widgets.interactive(redraw, **sliders)


def engine_torque_gallery(means: tuple[float, ...] = (50.0, 100.0, 150.0, 200.0),
                          amplitudes: tuple[float, ...] = (0.0, 20.0, 40.0, 80.0), *, mean: float = 150.0,
                          amplitude: float = 40.0, frequency: float = 38.8, n_samples: int = 361):
    """The engine-torque explorer precomputed for a few settings: what the static book shows for its sliders.

    Panel (a) varies the fluctuation amplitude at ``mean``, panel (b) the mean at ``amplitude``; both on the
    explorer's fixed torque axis (:func:`torque_limits`).

    Parameters
    ----------
    means, amplitudes : tuple of float
        Settings of panels (b) and (a) [N·m] (within the sliders' ranges, :data:`TORQUE_SLIDERS`).
    mean, amplitude : float
        The value held fixed in panels (a) and (b) [N·m].
    frequency : float
        Excitation frequency [rad/s].
    n_samples : int
        Samples over one revolution.

    Returns
    -------
    (Figure, ndarray of Axes)
    """
    import matplotlib.pyplot as plt

    from rattle._validate import check_range

    for name, values in (("mean", (*means, mean)), ("amplitude", (*amplitudes, amplitude))):
        _, lo, hi, _ = TORQUE_SLIDERS[name]
        for v in values:
            check_range(name, v, lo, hi)
    base = _engine(mean, amplitude, frequency)
    t_rev = base.revolution_period(2)
    t = np.linspace(0.0, t_rev, n_samples)
    crank = np.degrees(base.crank_speed(2) * t)
    fig, axes = plt.subplots(1, 2, figsize=(9.0, 3.4), sharey=True, layout="constrained")
    cases = ((axes[0], [(mean, a) for a in amplitudes], "amplitude", f"(a) mean {mean:g} N·m"),
             (axes[1], [(m, amplitude) for m in means], "mean", f"(b) fluctuation {amplitude:g} N·m"))
    for ax, settings, varied, title in cases:
        for i, (m, a) in enumerate(settings):
            value = a if varied == "amplitude" else m
            ax.plot(crank, _engine(m, a, frequency).torque(t), color=f"C{i}", lw=1.5,
                    label=f"{varied} {value:g} N·m")
        ax.set_title(title, fontsize=9)
        ax.set_xlim(0, 360)
        ax.set_xticks(np.arange(0, 361, 90))
        ax.set_xlabel("crank angle [deg]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper right", ncol=2)
    axes[0].set_ylim(*torque_limits())
    axes[0].set_ylabel("engine torque [N·m]")
    return fig, axes
