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

from rattle._version import __version__
from rattle.analysis.explorer import build_explorer, explore
from rattle.errors import ParameterError, RattleError
from rattle.transmission import Transmission

__all__ = [
    "MAP_COLUMNS",
    "MAX_CASES",
    "MapCase",
    "MapGrid",
    "RattleMap",
    "evaluate_batch",
    "map_cases",
    "parse_values",
    "rattle_map",
]

#: Columns of ``map.csv``, in order (units in the names; SI except rpm).
MAP_COLUMNS = (
    "speed", "pair", "engine_speed_rpm", "excitation_frequency", "torque_amplitude", "drag_torque", "backlash",
    "backlash_scale", "damping_ratio", "e1", "impacts_per_period", "n_drive", "n_coast", "max_force", "mode",
    "linear", "status", "message",
)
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
    """

    speeds: tuple[int, ...]
    engine_speed_rpm: tuple[float, ...]
    torque_amplitude: tuple[float, ...]
    drag_torque: tuple[float, ...]
    backlash_scale: tuple[float, ...] = (1.0,)
    damping_ratio: tuple[float | None, ...] = (None,)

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
    n_pairs = {s: len(transmission.speed(s).unladen) for s in grid.speeds}
    total = sum(n_pairs.values()) * grid.n_points
    if total > MAX_CASES:
        raise ParameterError("grid", f"{total} cases", f"at most {MAX_CASES} cases (pairs x operating points)")
    ex = transmission.excitation
    out = []
    for s in grid.speeds:
        for role in transmission.speed(s).unladen:
            pair = transmission.pair(role.pair)
            zeta_default = transmission.mesh.damping_ratio
            for rpm, amp, drag, scale, zeta in itertools.product(grid.engine_speed_rpm, grid.torque_amplitude,
                                                                 grid.drag_torque, grid.backlash_scale,
                                                                 grid.damping_ratio):
                out.append(MapCase(s, role.pair, rpm, ex.firing_frequency(rpm), amp, drag,
                                   pair.backlash * scale, scale, zeta_default if zeta is None else float(zeta)))
    return out


def _row(case: MapCase, **values: Any) -> dict[str, Any]:
    row = {k: v for k, v in dataclasses.asdict(case).items()}
    row.update({"e1": math.nan, "impacts_per_period": math.nan, "n_drive": 0, "n_coast": 0, "max_force": math.nan,
                "mode": "", "linear": False, "status": "ok", "message": ""})
    row.update(values)
    return {k: row[k] for k in MAP_COLUMNS}


def evaluate_batch(transmission: Transmission, cases: Sequence[MapCase], *, settle_periods: int = 2,
                   n_periods: int = 6, samples_per_period: int = 1024) -> list[dict[str, Any]]:
    """Rows of a batch of cases (one per case, in order); a failing case becomes a ``failed`` row.

    Each case runs :func:`rattle.analysis.explorer.explore` (baseline frequency response, exact SDOF
    from a centred start, E1 on ``samples_per_period`` uniform samples over ``n_periods`` periods
    after ``settle_periods``).  The explorer model (rigid baseline of the speed) is built once per
    (speed, pair) in the batch.
    """
    models: dict[tuple[int, int], Any] = {}
    rows = []
    for case in cases:
        try:
            key = (case.speed, case.pair)
            if key not in models:
                models[key] = build_explorer(transmission, case.speed, case.pair)
            res = explore(models[key], drag_torque=case.drag_torque, backlash=case.backlash,
                          amplitude=case.torque_amplitude, frequency=case.excitation_frequency,
                          damping_ratio=case.damping_ratio, settle_periods=settle_periods, n_periods=n_periods,
                          samples_per_period=samples_per_period)
            rows.append(_row(case, e1=res.e1, impacts_per_period=res.impacts_per_period, n_drive=res.n_drive,
                             n_coast=res.n_coast, max_force=res.max_force, mode=res.mode, linear=res.linear))
        except RattleError as exc:
            rows.append(_row(case, status="failed", message=f"{type(exc).__name__}: {exc}"))
        except Exception as exc:  # any bug of one case stays a visible row, never a lost map
            rows.append(_row(case, status="failed", message=f"unexpected {type(exc).__name__}: {exc}"))
    return rows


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
        Passed to :func:`evaluate_batch`.
    progress : callable, optional
        Called with the number of cases finished after each batch (e.g. ``tqdm.update``).

    Returns
    -------
    RattleMap
        Rows in the order of :func:`map_cases`, whatever the executor.
    """
    for name, v, lo in (("batch_size", batch_size, 1), ("settle_periods", settle_periods, 0),
                        ("n_periods", n_periods, 1), ("samples_per_period", samples_per_period, 64)):
        if isinstance(v, bool) or not isinstance(v, int | np.integer) or v < lo:
            raise ParameterError(name, v, f"an integer >= {lo}")
    w0 = time.perf_counter()
    cases = map_cases(transmission, grid)
    kw = {"settle_periods": int(settle_periods), "n_periods": int(n_periods),
          "samples_per_period": int(samples_per_period)}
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
