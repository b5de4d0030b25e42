"""Rattle maps of a gearbox: which loose gears rattle, how hard and in which mode, over an operating grid.

A map evaluates, for every engaged speed and every unladen pair of it, the rattle SDOF of the pair on
the explorer's fast path (:mod:`rattle.analysis.explorer`): the rigid baseline of the speed linearised at
its operating point answers the engine's firing harmonic ``τa sin ωt`` with its frequency response, the
driving gear's acceleration drives the pair's rattle SDOF (exact piecewise solution), and the rattle
index E1, the impacts per period and the rattle mode are taken over the averaging window.

The grid is engine speed [rpm at the crank; the firing frequency is ``firing_order · 2π · rpm/60``] ×
torque fluctuation amplitude [N·m] × drag torque [N·m] × backlash scale [-, times each pair's backlash]
× mesh damping ratio [-].  Cases are evaluated in batches (the unit of work): in this process, or on any
``concurrent.futures``-style executor (a ``dask.distributed`` client's executor included).  A case that
fails becomes a row with ``status = "failed"`` and the message; the other rows are never lost.
Results do not depend on how the cases are batched or on the number of workers.
"""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
import json
import math
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from rattle._validate import check_int, check_nonnegative, check_positive, check_range
from rattle._version import __version__
from rattle.analysis.explorer import ExplorerModel, build_explorer, explore
from rattle.analysis.modes import classify_impacts_batch
from rattle.errors import ParameterError, RattleError
from rattle.simulation.drives import harmonic_response
from rattle.solvers.batch import harmonic_rows, window_statistics_rows
from rattle.transmission import Transmission

__all__ = [
    "MAP_COLUMNS",
    "MAX_CASES",
    "METHODS",
    "MapCase",
    "MapGrid",
    "RattleMap",
    "compare_paths",
    "evaluate_batch",
    "explore_batch",
    "map_cases",
    "map_statistics",
    "parse_values",
    "rattle_map",
    "read_map",
    "share_table_markdown",
    "summary_markdown",
]

#: Columns of ``map.csv``, in order (units in the names; SI except rpm).
MAP_COLUMNS = (
    "speed", "pair", "engine_speed_rpm", "excitation_frequency", "torque_amplitude", "drag_torque", "backlash",
    "backlash_scale", "damping_ratio", "e1", "impacts_per_period", "n_drive", "n_coast", "max_force", "mode",
    "linear", "status", "message",
)
#: Evaluation paths of :func:`evaluate_batch`: ``"batch"`` (:func:`explore_batch`, the batch kernel) and
#: ``"explore"`` (:func:`rattle.analysis.explorer.explore` case by case, the reference).
METHODS = ("batch", "explore")
#: Largest map accepted (cases x pairs), checked before anything is computed.
MAX_CASES = 5_000_000


def parse_values(text: str | Sequence[float] | float, name: str, unit: str, *, lo: float | None = None,
                 integer: bool = False) -> np.ndarray:
    """Values of a grid axis: ``"start:stop:count"`` (inclusive, evenly spaced), ``"a,b,c"`` or one value.

    Parameters
    ----------
    text : str or sequence of float or float
        The axis.
    name : str
        Parameter name for messages (e.g. ``"--engine-speed"``).
    unit : str
        Its unit, for messages.
    lo : float, optional
        Smallest allowed value (inclusive).
    integer : bool
        Values must be integers.

    Returns
    -------
    ndarray, shape (n,)

    Raises
    ------
    ParameterError
        Malformed text, a count < 1, a non-finite value or one below ``lo``.

    Examples
    --------
    >>> parse_values("800:4000:5", "--engine-speed", "rpm").tolist()
    [800.0, 1600.0, 2400.0, 3200.0, 4000.0]
    >>> parse_values("1,2,5", "--speeds", "-", integer=True).tolist()
    [1.0, 2.0, 5.0]
    """
    allowed = f"'start:stop:count', 'a,b,c' or a number [{unit}]"
    try:
        if isinstance(text, str):
            parts = text.strip().split(":")
            if len(parts) == 3:
                a, b, n = float(parts[0]), float(parts[1]), parts[2]
                count = int(n)
                if count < 1 or str(count) != n.strip():
                    raise ValueError
                vals = np.linspace(a, b, count)
            elif len(parts) == 1 and parts[0]:
                vals = np.array([float(v) for v in parts[0].split(",")], dtype=float)
            else:
                raise ValueError
        else:
            vals = np.atleast_1d(np.asarray(text, dtype=float)).reshape(-1)
    except (TypeError, ValueError):
        raise ParameterError(name, text, allowed) from None
    if vals.size == 0 or not np.all(np.isfinite(vals)):
        raise ParameterError(name, text, allowed)
    if lo is not None and np.any(vals < lo):
        raise ParameterError(name, text, f"values >= {lo:g} {unit}")
    if integer and np.any(vals != np.round(vals)):
        raise ParameterError(name, text, f"integers [{unit}]")
    return vals


@dataclass(frozen=True)
class MapGrid:
    """The operating grid of a rattle map.

    Attributes
    ----------
    speeds : tuple of int
        Engaged speeds.
    engine_speed_rpm : tuple of float
        Crank speeds [rpm] (> 0).
    torque_amplitude : tuple of float
        Amplitudes of the firing harmonic of the engine torque ``τa`` [N·m] (>= 0).
    drag_torque : tuple of float
        Drag torques on the loose gear [N·m] (>= 0; None in a field means each pair's own value).
    backlash_scale : tuple of float
        Factors on each pair's half backlash [-] (> 0).
    damping_ratio : tuple of float or None
        Contact damping ratios of the unladen meshes [-] in ``[0, 1)``; None: the transmission's.
    pairs : tuple of int or None
        Only these gear pairs, where they are unladen (None: every unladen pair of each speed).
    """

    speeds: tuple[int, ...]
    engine_speed_rpm: tuple[float, ...]
    torque_amplitude: tuple[float, ...]
    drag_torque: tuple[float, ...]
    backlash_scale: tuple[float, ...] = (1.0,)
    damping_ratio: tuple[float | None, ...] = (None,)
    pairs: tuple[int, ...] | None = None

    def __post_init__(self) -> None:
        def axis(name: str, values: Any, lo: float, lo_open: bool, unit: str) -> tuple[float, ...]:
            arr = parse_values(values, name, unit, lo=lo)
            if lo_open and np.any(arr <= lo):
                raise ParameterError(name, values, f"values > {lo:g} {unit}")
            return tuple(float(v) for v in arr)

        sp = parse_values(self.speeds, "speeds", "-", lo=1, integer=True)
        object.__setattr__(self, "speeds", tuple(int(v) for v in sp))
        object.__setattr__(self, "engine_speed_rpm", axis("engine_speed_rpm", self.engine_speed_rpm, 0.0, True, "rpm"))
        object.__setattr__(self, "torque_amplitude", axis("torque_amplitude", self.torque_amplitude, 0.0, False, "N·m"))
        object.__setattr__(self, "drag_torque", axis("drag_torque", self.drag_torque, 0.0, False, "N·m"))
        object.__setattr__(self, "backlash_scale", axis("backlash_scale", self.backlash_scale, 0.0, True, "-"))
        if tuple(self.damping_ratio) != (None,):
            z = axis("damping_ratio", self.damping_ratio, 0.0, False, "-")
            if any(v >= 1.0 for v in z):
                raise ParameterError("damping_ratio", self.damping_ratio, "values in [0, 1)")
            object.__setattr__(self, "damping_ratio", z)
        if self.pairs is not None:
            pr = parse_values(self.pairs, "pairs", "-", lo=1, integer=True)
            object.__setattr__(self, "pairs", tuple(int(v) for v in pr))

    @property
    def n_points(self) -> int:
        """Operating points per speed (before multiplying by the unladen pairs) [-]."""
        return (len(self.engine_speed_rpm) * len(self.torque_amplitude) * len(self.drag_torque)
                * len(self.backlash_scale) * len(self.damping_ratio))


@dataclass(frozen=True)
class MapCase:
    """One case of a map: one unladen pair at one operating point (SI, engine speed in rpm)."""

    speed: int
    pair: int
    engine_speed_rpm: float
    excitation_frequency: float
    torque_amplitude: float
    drag_torque: float
    backlash: float
    backlash_scale: float
    damping_ratio: float


def map_cases(transmission: Transmission, grid: MapGrid) -> list[MapCase]:
    """Every case of ``grid`` (speed-major, then pair, engine speed, amplitude, drag, backlash, damping).

    Raises
    ------
    ParameterError
        A speed the transmission does not have, or more than :data:`MAX_CASES` cases.
    """
    if not isinstance(transmission, Transmission):
        raise ParameterError("transmission", type(transmission).__name__, "a rattle.transmission.Transmission")
    roles = {s: [r for r in transmission.speed(s).unladen if grid.pairs is None or r.pair in grid.pairs]
             for s in grid.speeds}
    if grid.pairs is not None and not any(roles.values()):
        raise ParameterError("pairs", grid.pairs, "pairs that are unladen in at least one of the speeds "
                             f"{list(grid.speeds)}")
    total = sum(len(v) for v in roles.values()) * grid.n_points
    if total > MAX_CASES:
        raise ParameterError("grid", f"{total} cases", f"at most {MAX_CASES} cases (pairs x operating points)")
    ex = transmission.excitation
    out = []
    for s in grid.speeds:
        for role in roles[s]:
            pair = transmission.pair(role.pair)
            zeta_default = transmission.mesh.damping_ratio
            for rpm, amp, drag, scale, zeta in itertools.product(grid.engine_speed_rpm, grid.torque_amplitude,
                                                                 grid.drag_torque, grid.backlash_scale,
                                                                 grid.damping_ratio):
                out.append(MapCase(s, role.pair, rpm, ex.firing_frequency(rpm), amp, drag,
                                   pair.backlash * scale, scale, zeta_default if zeta is None else float(zeta)))
    return out


_CASE_FIELDS = tuple(f.name for f in dataclasses.fields(MapCase))
_RESULT_DEFAULTS = {"e1": math.nan, "impacts_per_period": math.nan, "n_drive": 0, "n_coast": 0, "max_force": math.nan,
                    "mode": "", "linear": False, "status": "ok", "message": ""}


def _row(case: MapCase, **values: Any) -> dict[str, Any]:
    row = {k: getattr(case, k) for k in _CASE_FIELDS}
    row.update(_RESULT_DEFAULTS)
    row.update(values)
    return {k: row[k] for k in MAP_COLUMNS}


def explore_batch(model: ExplorerModel, settings: Sequence[dict[str, float]], *, settle_periods: int = 2,
                  n_periods: int = 6, n_peak: int = 32) -> list[dict[str, Any] | RattleError]:
    """:func:`rattle.analysis.explorer.explore`'s indices for many settings of one model, in one compiled batch.

    The same model as ``explore`` (the baseline's frequency response to ``τa sin ωt``, the pair's exact
    SDOF from a centred start over ``settle_periods + n_periods`` periods, E1, impacts and mode over the
    last ``n_periods``), evaluated by :func:`rattle.solvers.batch.window_statistics_batch`: the exact
    solver's switch loop over the whole batch (compiled with numba when available), with E1 *integrated*
    over the closed-form segments instead of sampled.  The driven gear's acceleration is
    ``θg'' = (g - u_d)/r_b2`` with ``g = f_n/m_e`` the contact acceleration and ``u_d = τ_d/(r_b2 m_e)``
    the drag's, so ``<θg''²> = (∫g² - 2u_d∫g + u_d² L)/(r_b2² L)`` over the window of length ``L``, and
    the flywheel's ``<θf''²>`` is the harmonic response's mean square.  The switches, impacts and mode
    equal ``explore``'s; E1 differs from ``explore``'s by the sampling error of its uniform grid, which
    falls as ``1/samples_per_period`` (``tests/test_batch.py``); ``max_force`` is the peak of the
    closed form (:class:`~rattle.solvers.batch.WindowStatistics`), at least the sampled one.

    Parameters
    ----------
    model : ExplorerModel
        From :func:`rattle.analysis.explorer.build_explorer`.
    settings : sequence of dict
        Each with any of ``drag_torque`` [N·m], ``backlash`` (half) [m], ``amplitude`` [N·m],
        ``frequency`` [rad/s], ``damping_ratio`` [-]; omitted keys take ``model.defaults``.
    settle_periods, n_periods : int
        As in ``explore``.
    n_peak : int
        Points per contact oscillation of the peak-force search.

    Returns
    -------
    list of dict or RattleError
        Per setting: ``e1``, ``impacts_per_period``, ``n_drive``, ``n_coast``, ``max_force`` [N], ``mode``,
        ``linear``; or the error of that setting (bad input, solver failure).
    """
    if not isinstance(model, ExplorerModel):
        raise ParameterError("model", type(model).__name__, "an ExplorerModel from build_explorer")
    settle_periods = check_int("settle_periods", settle_periods, 0, 10_000)
    n_periods = check_int("n_periods", n_periods, 1, 10_000)
    dfl, d = model.defaults, model.driver
    responses: dict[tuple[float, float], tuple[bool, float, float, float]] = {}
    out: list[dict[str, Any] | RattleError | None] = [None] * len(settings)
    todo: list[tuple[int, tuple[float, float]]] = []
    cols: list[tuple[float, ...]] = []  # b, zeta, drag, drive amplitude, frequency, phase, period
    for i, st in enumerate(settings):
        try:
            tau_d = check_nonnegative("drag_torque", st.get("drag_torque", dfl["drag_torque"]), "N·m")
            b = check_positive("backlash", st.get("backlash", dfl["backlash"]), "m")
            amp = check_nonnegative("amplitude", st.get("amplitude", dfl["amplitude"]), "N·m")
            omega = check_positive("frequency", st.get("frequency", dfl["frequency"]), "rad/s")
            zeta = check_range("damping_ratio", st.get("damping_ratio", dfl["damping_ratio"]), 0.0, 1.0,
                               hi_open=True)
            key = (amp, omega)
            if key not in responses:
                hr = harmonic_response(model.baseline, [amp], [omega], [0.0])
                drv = hr.acceleration_drive(d.dof)
                responses[key] = (hr.linear, float(drv.amplitudes[0]), float(drv.phases[0]),
                                  hr.mean_square_acceleration(model.baseline.engine_dof))
        except RattleError as exc:
            out[i] = exc
            continue
        todo.append((i, key))
        _lin, a_drv, ph_drv, _ms = responses[key]
        cols.append((b, zeta, tau_d, a_drv, omega, ph_drv, 2.0 * math.pi / omega))
    if not todo:
        return [o for o in out if o is not None]
    b_, zeta_, drag_, a_, w_, ph_, period_ = (np.array(c) for c in zip(*cols, strict=True))
    t0 = settle_periods * period_
    t1 = (settle_periods + n_periods) * period_
    par, st0, errors = harmonic_rows(d.driven_inertia, d.rb_driving, d.rb_driven, d.stiffness, b_, zeta_, drag_, a_,
                                     w_, ph_, t1)
    win = np.column_stack((t0, t1))
    res = window_statistics_rows(par, st0, win, n_peak=n_peak, errors=errors)
    modes = classify_impacts_batch(res.entries, res.offsets, periods=period_, t_spans=win)
    m_e = d.driven_inertia / d.rb_driven**2
    u_d = drag_ / (d.rb_driven * m_e)  # the drag's share of the excitation [m/s²] (RattlePair.drag_acceleration)
    length = t1 - t0
    ms_g = (res.integral_square - 2.0 * u_d * res.integral + u_d * u_d * length) / (d.rb_driven**2 * length)
    for k, (i, key) in enumerate(todo):
        err = res.errors[k]
        if err is not None:
            out[i] = err
            continue
        linear, _a, _ph, ms_f = responses[key]
        n_drive, n_coast = int(res.n_drive[k]), int(res.n_coast[k])
        out[i] = {"e1": float(ms_g[k] / ms_f) if key[0] > 0.0 else 0.0,  # as explore: no excitation, no E1
                  "impacts_per_period": (n_drive + n_coast) / n_periods, "n_drive": n_drive, "n_coast": n_coast,
                  "max_force": float(res.peak[k]) * m_e, "mode": modes[k], "linear": linear}
    return [o for o in out if o is not None]


def _failed(case: MapCase, exc: BaseException) -> dict[str, Any]:
    prefix = "" if isinstance(exc, RattleError) else "unexpected "
    return _row(case, status="failed", message=f"{prefix}{type(exc).__name__}: {exc}")


def evaluate_batch(transmission: Transmission, cases: Sequence[MapCase], *, settle_periods: int = 2,
                   n_periods: int = 6, samples_per_period: int = 1024, method: str = "batch") -> list[dict[str, Any]]:
    """Rows of a batch of cases (one per case, in order); a failing case becomes a ``failed`` row.

    ``method="batch"`` (default): :func:`explore_batch` per (speed, pair) of the batch, one compiled batch
    solve of the SDOFs with E1 integrated over the closed-form segments; ``"explore"``:
    :func:`rattle.analysis.explorer.explore` case by case, E1 on ``samples_per_period`` uniform samples
    (the reference: the same switches, impacts and modes; E1 within its sampling error,
    ``tests/test_batch.py``).  Both: the baseline's frequency response, the exact SDOF from a centred
    start, indices over ``n_periods`` periods after ``settle_periods``.  The explorer model (rigid baseline
    of the speed) is built once per (speed, pair) in the batch.
    """
    if method not in METHODS:
        raise ParameterError("method", method, "one of " + ", ".join(map(repr, METHODS)))
    models: dict[tuple[int, int], Any] = {}
    rows: list[dict[str, Any] | None] = [None] * len(cases)
    groups: dict[tuple[int, int], list[int]] = {}
    for i, case in enumerate(cases):
        key = (case.speed, case.pair)
        try:
            if key not in models:
                models[key] = build_explorer(transmission, case.speed, case.pair)
        except Exception as exc:  # a bad pair is a failed row, never a lost map
            rows[i] = _failed(case, exc)
            continue
        groups.setdefault(key, []).append(i)
    kw = {"settle_periods": settle_periods, "n_periods": n_periods}
    for key, idx in groups.items():
        if method == "batch":
            sets = [{"drag_torque": cases[i].drag_torque, "backlash": cases[i].backlash,
                     "amplitude": cases[i].torque_amplitude, "frequency": cases[i].excitation_frequency,
                     "damping_ratio": cases[i].damping_ratio} for i in idx]
            try:
                res: list[Any] = explore_batch(models[key], sets, **kw)  # E1 integrated: no samples
            except Exception as exc:  # any bug of a batch stays visible rows, never a lost map
                res = [exc] * len(idx)
            for i, r in zip(idx, res, strict=True):
                rows[i] = _failed(cases[i], r) if isinstance(r, BaseException) else _row(cases[i], **r)
            continue
        for i in idx:
            case = cases[i]
            try:
                ex = explore(models[key], drag_torque=case.drag_torque, backlash=case.backlash,
                             amplitude=case.torque_amplitude, frequency=case.excitation_frequency,
                             damping_ratio=case.damping_ratio, samples_per_period=samples_per_period, **kw)
                rows[i] = _row(case, e1=ex.e1, impacts_per_period=ex.impacts_per_period, n_drive=ex.n_drive,
                               n_coast=ex.n_coast, max_force=ex.max_force, mode=ex.mode, linear=ex.linear)
            except Exception as exc:  # any bug of one case stays a visible row, never a lost map
                rows[i] = _failed(case, exc)
    return [r for r in rows if r is not None]


def _batches(cases: list[MapCase], size: int) -> Iterator[list[MapCase]]:
    for i in range(0, len(cases), size):
        yield cases[i:i + size]


@dataclass(frozen=True)
class RattleMap:
    """A computed map: one row per case (see :data:`MAP_COLUMNS`) and what produced it.

    Attributes
    ----------
    rows : list of dict
    meta : dict
        Inputs (grid, settings), the package version, the transmission's name, source and hash, counts
        of ok/failed rows, and the wall time [s].
    """

    rows: list[dict[str, Any]]
    meta: dict[str, Any]

    def column(self, name: str) -> np.ndarray:
        """One column as an array."""
        if name not in MAP_COLUMNS:
            raise ParameterError("name", name, "one of " + ", ".join(MAP_COLUMNS))
        return np.array([r[name] for r in self.rows])

    def write(self, out_dir: str | Path) -> dict[str, Path]:
        """Write ``map.csv`` and ``map.json`` into ``out_dir`` (created); return their paths."""
        import csv

        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        csv_path, json_path = out / "map.csv", out / "map.json"
        with csv_path.open("w", newline="", encoding="utf-8") as fh:
            w = csv.DictWriter(fh, fieldnames=list(MAP_COLUMNS))
            w.writeheader()
            for r in self.rows:
                w.writerow({k: (f"{v:.10g}" if isinstance(v, float) else v) for k, v in r.items()})
        json_path.write_text(json.dumps(self.meta, indent=1, default=str), encoding="utf-8")
        return {"csv": csv_path, "json": json_path}


def transmission_hash(transmission: Transmission) -> str:
    """SHA-256 of the description's source file (or of its repr when it was built from a dict)."""
    src = Path(transmission.source)
    data = src.read_bytes() if src.is_file() else repr(transmission).encode()
    return hashlib.sha256(data).hexdigest()


def rattle_map(
    transmission: Transmission,
    grid: MapGrid,
    *,
    executor: Executor | None = None,
    batch_size: int = 256,
    settle_periods: int = 2,
    n_periods: int = 6,
    samples_per_period: int = 1024,
    progress: Callable[[int], Any] | None = None,
    method: str = "batch",
) -> RattleMap:
    """Evaluate a map, batch by batch, in this process or on ``executor``.

    Parameters
    ----------
    transmission : Transmission
    grid : MapGrid
    executor : concurrent.futures.Executor, optional
        Anything with ``submit(fn, *args, **kwargs) -> future`` (e.g. ``ProcessPoolExecutor`` or a
        ``dask.distributed.Client().get_executor()``); None: this process.
    batch_size : int
        Cases per batch (the unit of work) [-].
    settle_periods, n_periods, samples_per_period : int
        Passed to :func:`evaluate_batch` (``samples_per_period``: E1's samples of ``method="explore"``;
        the batch kernel integrates E1 without samples).
    progress : callable, optional
        Called with the number of cases finished after each batch (e.g. ``tqdm.update``).
    method : {"batch", "explore"}
        Evaluation path of :func:`evaluate_batch` (default the batch kernel).

    Returns
    -------
    RattleMap
        Rows in the order of :func:`map_cases`, whatever the executor.
    """
    for name, v, lo in (("batch_size", batch_size, 1), ("settle_periods", settle_periods, 0),
                        ("n_periods", n_periods, 1), ("samples_per_period", samples_per_period, 64)):
        if isinstance(v, bool) or not isinstance(v, int | np.integer) or v < lo:
            raise ParameterError(name, v, f"an integer >= {lo}")
    if method not in METHODS:
        raise ParameterError("method", method, "one of " + ", ".join(map(repr, METHODS)))
    w0 = time.perf_counter()
    cases = map_cases(transmission, grid)
    kw = {"settle_periods": int(settle_periods), "n_periods": int(n_periods),
          "samples_per_period": int(samples_per_period), "method": method}
    batches = list(_batches(cases, int(batch_size)))
    results: list[list[dict[str, Any]] | None] = [None] * len(batches)
    if executor is None:
        for i, b in enumerate(batches):
            results[i] = evaluate_batch(transmission, b, **kw)
            if progress is not None:
                progress(len(b))
    else:
        futures = {executor.submit(evaluate_batch, transmission, b, **kw): i for i, b in enumerate(batches)}
        pending = set(futures)
        while pending:
            done = [f for f in pending if f.done()]
            if not done:
                time.sleep(0.05)
                continue
            for f in done:
                pending.discard(f)
                i = futures[f]
                try:
                    results[i] = f.result()
                except Exception as exc:  # a lost worker: its cases become failed rows
                    results[i] = [_row(c, status="failed", message=f"batch failed: {type(exc).__name__}: {exc}")
                                  for c in batches[i]]
                if progress is not None:
                    progress(len(batches[i]))
    rows = [r for batch in results for r in (batch or [])]
    n_failed = sum(1 for r in rows if r["status"] != "ok")
    meta = {
        "rattle_version": __version__, "transmission": {"name": transmission.name,
                                                              "source": transmission.source,
                                                              "sha256": transmission_hash(transmission)},
        "grid": dataclasses.asdict(grid), "settings": {**kw, "batch_size": int(batch_size)},
        "firing_order": transmission.excitation.firing_order, "n_cases": len(rows), "n_failed": n_failed,
        "wall_time_s": time.perf_counter() - w0, "columns": list(MAP_COLUMNS),
        "units": {"engine_speed_rpm": "rpm", "excitation_frequency": "rad/s", "torque_amplitude": "N·m",
                  "drag_torque": "N·m", "backlash": "m (half backlash)", "max_force": "N", "e1": "-"},
    }
    return RattleMap(rows, meta)


def read_map(out_dir: str | Path) -> RattleMap:
    """Read a map written by :meth:`RattleMap.write` (or the command line) back from ``out_dir``."""
    import csv

    out = Path(out_dir)
    csv_path, json_path = out / "map.csv", out / "map.json"
    if not csv_path.is_file() or not json_path.is_file():
        raise ParameterError("out_dir", str(out_dir), "a folder holding map.csv and map.json")
    ints = {"speed", "pair", "n_drive", "n_coast"}
    text = {"mode", "status", "message"}
    rows = []
    with csv_path.open(newline="", encoding="utf-8") as fh:
        for r in csv.DictReader(fh):
            row: dict[str, Any] = {}
            for k in MAP_COLUMNS:
                v = r[k]
                row[k] = v if k in text else (v == "True" if k == "linear" else (int(v) if k in ints else float(v)))
            rows.append(row)
    return RattleMap(rows, json.loads(json_path.read_text(encoding="utf-8")))


def summary_markdown(rmap: RattleMap, label: str) -> str:
    """A Markdown table per (speed, pair): cases, share with impacts, largest E1 and the modes seen."""
    groups: dict[tuple[int, int], list[dict[str, Any]]] = {}
    for r in rmap.rows:
        groups.setdefault((r["speed"], r["pair"]), []).append(r)
    lines = [f"| {label}: speed | pair | cases | with impacts | largest E1 [-] | modes (cases) | failed |",
             "|---|---|---|---|---|---|---|"]
    for (s, p), rows in sorted(groups.items()):
        ok = [r for r in rows if r["status"] == "ok"]
        hit = sum(1 for r in ok if r["impacts_per_period"] > 0)
        e1s = [r["e1"] for r in ok if math.isfinite(r["e1"])]
        modes: dict[str, int] = {}
        for r in ok:
            modes[r["mode"]] = modes.get(r["mode"], 0) + 1
        mtext = ", ".join(f"{m} ({n})" for m, n in sorted(modes.items(), key=lambda kv: -kv[1]))
        lines.append(f"| {s} | {p} | {len(rows)} | {hit / max(len(ok), 1):.0%} | "
                     f"{max(e1s, default=math.nan):.3g} | {mtext} | {len(rows) - len(ok)} |")
    return "\n".join(lines)


def map_statistics(rmap: RattleMap) -> dict[str, Any]:
    """Summary numbers of a map (its rows with ``status = "ok"``).

    Returns
    -------
    dict
        ``n_cases``; ``share_with_impacts`` [-]; ``mode_shares`` (mode -> share of the cases with impacts);
        ``amplitude_independent`` [-]: of the operating columns (speed, pair, engine speed, drag, backlash,
        damping) with impacts at every torque amplitude > 0, the share whose impacts per period are the same
        at every amplitude, a sign that the impacts are the loose gear settling onto a flank after the
        centred start rather than rattle driven by the firing harmonic.
    """
    ok = [r for r in rmap.rows if r["status"] == "ok"]
    hit = [r for r in ok if r["impacts_per_period"] > 0]
    counts: dict[str, int] = {}
    for r in hit:
        counts[r["mode"]] = counts.get(r["mode"], 0) + 1
    modes = {m: n / len(hit) for m, n in counts.items()}
    cols: dict[tuple[Any, ...], list[float]] = {}
    for r in ok:
        if r["torque_amplitude"] > 0.0:
            key = tuple(r[k] for k in ("speed", "pair", "engine_speed_rpm", "drag_torque", "backlash_scale",
                                       "damping_ratio"))
            cols.setdefault(key, []).append(r["impacts_per_period"])
    rattling = [v for v in cols.values() if len(v) > 1 and min(v) > 0]
    same = sum(1 for v in rattling if max(v) == min(v))
    return {"n_cases": len(ok), "share_with_impacts": len(hit) / max(len(ok), 1), "mode_shares": modes,
            "amplitude_independent": same / len(rattling) if rattling else 0.0}


def share_table_markdown(maps_by_label: dict[str, RattleMap]) -> str:
    """A Markdown table: per (speed, pair), the share of each map's operating points with impacts and its
    commonest mode among them (of equally common modes, the first in alphabetical order)."""
    labels = list(maps_by_label)
    stats: dict[tuple[int, int], dict[str, str]] = {}
    for label, rmap in maps_by_label.items():
        groups: dict[tuple[int, int], list[dict[str, Any]]] = {}
        for r in rmap.rows:
            if r["status"] == "ok":
                groups.setdefault((r["speed"], r["pair"]), []).append(r)
        for key, rows in groups.items():
            hit = [r["mode"] for r in rows if r["impacts_per_period"] > 0]
            top = min(set(hit), key=lambda m: (-hit.count(m), m)) if hit else "–"  # ties: alphabetical
            stats.setdefault(key, {})[label] = f"{len(hit) / len(rows):.0%} ({top})"
    head = "| speed | pair | " + " | ".join(f"{lab}: with impacts (commonest mode)" for lab in labels) + " |"
    lines = [head, "|---|---|" + "---|" * len(labels)]
    for (sp, pr), row in sorted(stats.items()):
        lines.append(f"| {sp} | {pr} | " + " | ".join(row.get(lab, "–") for lab in labels) + " |")
    return "\n".join(lines)


def compare_paths(transmission: Transmission, cases: Sequence[MapCase], *, fine_samples_per_period: int = 32768,
                  **kw: Any) -> dict[str, Any]:
    """Rows of ``cases`` by the batch kernel and by ``explore`` case by case: differences and cases/second.

    ``explore`` runs twice: at ``kw``'s ``samples_per_period`` (default 1024, the map's reference path,
    timed) and at ``fine_samples_per_period``, where its sampled E1 is close to the integral the batch
    computes.

    Returns
    -------
    dict
        ``n_cases``; ``max_rel_e1`` and ``median_rel_e1`` (batch vs explore at the coarse grid, over rows
        with E1 > 0: explore's sampling error), ``max_rel_e1_fine`` and ``median_rel_e1_fine`` (at the fine
        grid), ``fine_samples_per_period``; ``n_impacts_differ``, ``n_modes_differ``, ``n_status_differ``;
        ``cases_per_s_batch``, ``cases_per_s_explore`` [1/s] (wall time in this process).
    """
    w = time.perf_counter()
    a = evaluate_batch(transmission, cases, method="batch", **kw)
    wa = time.perf_counter() - w
    w = time.perf_counter()
    b = evaluate_batch(transmission, cases, method="explore", **kw)
    wb = time.perf_counter() - w
    fine = evaluate_batch(transmission, cases, method="explore",
                          **{**kw, "samples_per_period": int(fine_samples_per_period)})

    def rel(ref: list[dict[str, Any]]) -> list[float]:
        return [abs(x["e1"] - y["e1"]) / y["e1"] for x, y in zip(a, ref, strict=True)
                if y["status"] == "ok" and x["status"] == "ok" and y["e1"] > 0]

    r, rf = rel(b), rel(fine)
    pairs = list(zip(a, b, strict=True))
    return {"n_cases": len(cases), "max_rel_e1": max(r, default=0.0),
            "median_rel_e1": float(np.median(r)) if r else 0.0, "max_rel_e1_fine": max(rf, default=0.0),
            "median_rel_e1_fine": float(np.median(rf)) if rf else 0.0,
            "fine_samples_per_period": int(fine_samples_per_period),
            "n_impacts_differ": sum(x["impacts_per_period"] != y["impacts_per_period"] for x, y in pairs),
            "n_modes_differ": sum(x["mode"] != y["mode"] for x, y in pairs),
            "n_status_differ": sum(x["status"] != y["status"] for x, y in pairs),
            "cases_per_s_batch": len(cases) / wa, "cases_per_s_explore": len(cases) / wb}
