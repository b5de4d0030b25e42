"""Command line of the package: ``python -m rattle map TRANSMISSION.toml ...`` writes a rattle map.

    python -m rattle map TRANSMISSION.toml --speeds 1,2,3,4,5 --engine-speed 800:4000:33 \\
        --torque-amplitude 0:80:9 --drag 0:0.2:5 [--backlash-scale 0.9:1.1:3] [--damping-ratio 0.05] \\
        --out DIR [--pairs P,Q] [--workers N | --scheduler ADDRESS] [--method batch|explore]

Ranges are ``start:stop:count`` (inclusive), lists ``a,b,c`` or single values, in the units of the
book's conventions page: engine speed in rpm at the crank (the firing frequency is the engine's
``excitation.firing_order`` times the crank speed), torques in N·m, the backlash as a factor on each
pair's half backlash.  Output: ``DIR/map.csv`` (one row per case and unladen pair), ``DIR/map.json`` (inputs,
package version, the transmission's name and SHA-256) and ``DIR/map_speed<k>.png``.  A failed case is a row
with ``status = failed``; the command exits 0 when the map was written (1 on bad input, with the message).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from rattle.errors import RattleError

__all__ = ["main"]


def _executor(args: argparse.Namespace) -> tuple[Any, Any]:
    """(executor, closer) for --workers / --scheduler; (None, None) in this process."""
    if args.workers is None and args.scheduler is None:
        return None, None
    from dask.distributed import Client, LocalCluster

    if args.scheduler is not None:
        client = Client(args.scheduler)
        return client.get_executor(), client.close
    cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True, dashboard_address=None)
    client = Client(cluster)

    def close() -> None:
        client.close()
        cluster.close()

    return client.get_executor(), close


def cmd_map(args: argparse.Namespace) -> int:
    from rattle.analysis.maps import MapGrid, map_cases, rattle_map
    from rattle.transmission import load_transmission
    from rattle.viz.maps import plot_map_speed

    tr = load_transmission(args.transmission)
    grid = MapGrid(speeds=args.speeds, engine_speed_rpm=args.engine_speed, torque_amplitude=args.torque_amplitude,
                   drag_torque=args.drag, backlash_scale=args.backlash_scale,
                   damping_ratio=(None,) if args.damping_ratio is None else args.damping_ratio,
                   pairs=args.pairs)
    n = len(map_cases(tr, grid))
    executor, close = _executor(args)
    bar = None
    if not args.quiet:
        from tqdm import tqdm

        bar = tqdm(total=n, unit="case", file=sys.stderr, desc="rattle map")
    try:
        rmap = rattle_map(tr, grid, executor=executor, batch_size=args.batch_size, settle_periods=args.settle_periods,
                          n_periods=args.periods, samples_per_period=args.samples_per_period, method=args.method,
                          progress=None if bar is None else bar.update)
    finally:
        if bar is not None:
            bar.close()
        if close is not None:
            close()
    paths = rmap.write(args.out)
    for s in grid.speeds:
        fig = plot_map_speed(rmap, s)
        fig.savefig(Path(args.out) / f"map_speed{s}.png")
    print(f"wrote {paths['csv']} ({len(rmap.rows)} rows, {rmap.meta['n_failed']} failed), {paths['json']} and "
          f"{len(grid.speeds)} figures in {rmap.meta['wall_time_s']:.1f} s")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m rattle", description="Gear-rattle tools of the rattle package.")
    sub = parser.add_subparsers(dest="command", required=True)
    m = sub.add_parser("map", help="rattle map of a transmission over an operating grid",
                       description=(__doc__ or "").split("\n\n", 1)[1],
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    m.add_argument("transmission", type=Path, help="transmission description (TOML, see rattle/data/nt350.toml)")
    m.add_argument("--speeds", default="1,2,3,4,5", help="engaged speeds, e.g. 1,2,3 (default: 1,2,3,4,5)")
    m.add_argument("--engine-speed", required=True, help="crank speeds [rpm], e.g. 800:4000:33")
    m.add_argument("--torque-amplitude", required=True, help="amplitude of the firing harmonic [N·m], e.g. 0:80:9")
    m.add_argument("--drag", required=True, help="drag torque on the loose gear [N·m], e.g. 0:0.2:5")
    m.add_argument("--backlash-scale", default="1", help="factor on each pair's half backlash [-] (default 1)")
    m.add_argument("--damping-ratio", default=None, help="mesh damping ratio [-] (default: the file's)")
    m.add_argument("--pairs", default=None, help="only these gear pairs, where unladen, e.g. 2,3 (default: all)")
    m.add_argument("--out", type=Path, required=True, help="output folder (created)")
    group = m.add_mutually_exclusive_group()
    group.add_argument("--workers", type=int, default=None, help="local dask.distributed cluster of N workers")
    group.add_argument("--scheduler", default=None, help="address of an existing dask scheduler (tcp://host:port)")
    m.add_argument("--batch-size", type=int, default=256, help="cases per batch, the unit of work (default 256)")
    m.add_argument("--settle-periods", type=int, default=2, help="excitation periods skipped (default 2)")
    m.add_argument("--periods", type=int, default=6, help="excitation periods averaged (default 6)")
    m.add_argument("--samples-per-period", type=int, default=1024,
                   help="uniform samples per period for E1 with --method explore (default 1024; the batch "
                        "kernel integrates E1 without samples)")
    m.add_argument("--method", choices=("batch", "explore"), default="batch",
                   help="batch: the batch kernel (default); explore: the explorer case by case (reference)")
    m.add_argument("--quiet", action="store_true", help="no progress bar")
    m.set_defaults(func=cmd_map)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the command line; return the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if getattr(args, "workers", None) is not None and args.workers < 1:
        parser.error(f"--workers: {args.workers}; allowed: an integer >= 1")
    try:
        return int(args.func(args))
    except RattleError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
