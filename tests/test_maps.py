"""Rattle maps: grid parsing, the command line on a second gearbox, failed cases kept, executors agree."""

from __future__ import annotations

import csv
import json
import math
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

from rattle import load_transmission
from rattle.analysis import maps
from rattle.analysis.explorer import build_explorer, explore
from rattle.analysis.maps import MAP_COLUMNS, MapGrid, map_cases, parse_values, rattle_map
from rattle.errors import ParameterError, SolverError

REPO = Path(__file__).resolve().parents[1]
GEARBOX_B = REPO / "tests" / "data" / "gearbox_b.toml"


@pytest.fixture(scope="module")
def tr_b():
    return load_transmission(GEARBOX_B)


@pytest.mark.parametrize(("text", "expect"), [
    ("800:4000:3", [800.0, 2400.0, 4000.0]), ("0.1", [0.1]), ("1,2,5", [1.0, 2.0, 5.0]), ([3.0, 4.0], [3.0, 4.0]),
])
def test_parse_values(text, expect):
    assert parse_values(text, "x", "-").tolist() == pytest.approx(expect)


@pytest.mark.parametrize("text", ["", "1:2", "1:2:0", "1:2:2.5", "a,b", "1:x:3", "nan", "1::3"])
def test_parse_values_rejects_malformed_text_naming_the_option(text):
    with pytest.raises(ParameterError, match="--drag"):
        parse_values(text, "--drag", "N·m")


def test_grid_checks_ranges_and_size(tr_b):
    with pytest.raises(ParameterError, match="engine_speed_rpm"):
        MapGrid(speeds=(1,), engine_speed_rpm="0:100:3", torque_amplitude="40", drag_torque="0")
    with pytest.raises(ParameterError, match="damping_ratio"):
        MapGrid(speeds=(1,), engine_speed_rpm="800", torque_amplitude="40", drag_torque="0", damping_ratio="1.2")
    with pytest.raises(ParameterError, match="speed"):
        map_cases(tr_b, MapGrid(speeds=(7,), engine_speed_rpm="800", torque_amplitude="40", drag_torque="0"))
    big = MapGrid(speeds=(1,), engine_speed_rpm="800:4000:1000", torque_amplitude="0:80:100", drag_torque="0:1:20")
    with pytest.raises(ParameterError, match="at most"):
        map_cases(tr_b, big)


def test_map_rows_equal_explore_per_case(tr_b):
    """Each row is the explorer's answer for that pair and operating point (no mixing of cases)."""
    grid = MapGrid(speeds=(1, 3), engine_speed_rpm="150,900", torque_amplitude="20,60", drag_torque="0,0.05")
    rmap = rattle_map(tr_b, grid, batch_size=5)
    assert len(rmap.rows) == sum(len(tr_b.speed(s).unladen) for s in (1, 3)) * 8
    for row in rmap.rows[::7]:
        mdl = build_explorer(tr_b, row["speed"], row["pair"])
        setting = {"drag_torque": row["drag_torque"], "backlash": row["backlash"], "amplitude": row["torque_amplitude"],
                   "frequency": row["excitation_frequency"], "damping_ratio": row["damping_ratio"]}
        res = explore(mdl, **setting, settle_periods=2, n_periods=6, samples_per_period=32768)
        assert row["mode"] == res.mode and row["impacts_per_period"] == res.impacts_per_period
        # E1 integrated by the batch vs sampled by explore: within explore's sampling error at 32768 samples
        # per period (tests/test_batch.py measures it: < 1e-3 at 65536), and the same alone as in its batch
        assert row["e1"] == pytest.approx(res.e1, rel=1e-2, abs=1e-12)
        assert maps.explore_batch(mdl, [setting])[0]["e1"] == row["e1"]
    # the firing frequency follows from the crank speed and the engine's order
    assert rmap.rows[0]["excitation_frequency"] == pytest.approx(2 * 2 * math.pi * 150 / 60)


def test_a_failing_case_is_a_row_and_the_others_survive(tr_b, monkeypatch):
    """Per-case path: a bug injected into explore for some cases."""
    real = maps.explore

    def flaky(model, **kw):
        if kw["drag_torque"] == 0.05 and kw["amplitude"] == 60.0:
            raise ZeroDivisionError("injected bug")
        return real(model, **kw)

    monkeypatch.setattr(maps, "explore", flaky)
    grid = MapGrid(speeds=(1,), engine_speed_rpm="150", torque_amplitude="20,60", drag_torque="0,0.05")
    rmap = rattle_map(tr_b, grid, method="explore")
    failed = [r for r in rmap.rows if r["status"] == "failed"]
    assert len(failed) == len(tr_b.speed(1).unladen) and all("ZeroDivisionError" in r["message"] for r in failed)
    assert all(r["status"] == "ok" and math.isfinite(r["e1"]) for r in rmap.rows if r not in failed)
    assert rmap.meta["n_failed"] == len(failed)


def test_batch_path_keeps_a_failing_case_as_a_row(tr_b, monkeypatch):
    """Batch path: the batch solve returns an error for some cases (as it does for a failing case)."""
    real = maps.window_statistics_rows

    def flaky(par, st, windows, **kw):
        res = real(par, st, windows, **kw)
        for i in range(par.shape[0]):
            if par[i, 9] > 0.0:  # the constant excitation: the drag's share, nonzero for drag 0.05 only
                res.errors[i] = SolverError("injected failure")
        return res

    monkeypatch.setattr(maps, "window_statistics_rows", flaky)
    grid = MapGrid(speeds=(1,), engine_speed_rpm="150", torque_amplitude="20,60", drag_torque="0,0.05")
    rmap = rattle_map(tr_b, grid)
    failed = [r for r in rmap.rows if r["status"] == "failed"]
    assert len(failed) == 2 * len(tr_b.speed(1).unladen)
    assert all(r["drag_torque"] == 0.05 and "SolverError: injected failure" in r["message"] for r in failed)
    assert all(r["status"] == "ok" and math.isfinite(r["e1"]) for r in rmap.rows if r not in failed)


def test_executor_and_batching_do_not_change_the_rows(tr_b):
    grid = MapGrid(speeds=(2,), engine_speed_rpm="150,600", torque_amplitude="30,70", drag_torque="0,0.02")
    a = rattle_map(tr_b, grid, batch_size=100)
    with ThreadPoolExecutor(max_workers=2) as ex:
        b = rattle_map(tr_b, grid, executor=ex, batch_size=3)
    assert a.rows == b.rows


def test_two_worker_dask_cluster_gives_the_same_csv(tr_b, tmp_path, capsys):
    """The command line in this process and on a local 2-worker dask.distributed cluster: identical CSV.

    The dask run goes through ``python -m rattle`` in a child process (workers spawned from a clean
    interpreter); the reference runs :func:`rattle.cli.main` in this process (the real entry point is
    tested as a subprocess in :func:`test_command_line_writes_csv_json_and_figures`).
    """
    from rattle import cli

    args = [str(GEARBOX_B), "--speeds", "1,4", "--engine-speed", "150:900:3", "--torque-amplitude", "20,60",
            "--drag", "0,0.05", "--quiet", "--batch-size", "7"]
    assert cli.main(["map", *args, "--out", str(tmp_path / "local")]) == 0, capsys.readouterr().err[-3000:]
    p2 = subprocess.run([sys.executable, "-m", "rattle", "map", *args, "--out", str(tmp_path / "dask"),
                         "--workers", "2"], cwd=REPO, capture_output=True, text=True, timeout=600)
    assert p2.returncode == 0, p2.stderr[-3000:]
    assert (tmp_path / "local" / "map.csv").read_text() == (tmp_path / "dask" / "map.csv").read_text()


def test_command_line_writes_csv_json_and_figures(tmp_path):
    out = tmp_path / "map"
    proc = subprocess.run(
        [sys.executable, "-m", "rattle", "map", str(GEARBOX_B), "--speeds", "1,2", "--engine-speed", "100:4000:4",
         "--torque-amplitude", "0:80:3", "--drag", "0,0.1", "--backlash-scale", "0.9,1.1", "--out", str(out)],
        cwd=REPO, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "rattle map" in proc.stderr  # the progress bar
    with (out / "map.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert list(rows[0]) == list(MAP_COLUMNS)
    assert len(rows) == 2 * 4 * 4 * 3 * 2 * 2  # speeds x unladen pairs x rpm x amplitude x drag x backlash
    assert {r["status"] for r in rows} == {"ok"}
    assert {r["mode"] for r in rows} >= {"no impact", "double-sided"}
    meta = json.loads((out / "map.json").read_text())
    assert meta["transmission"]["name"].startswith("Test gearbox B") and len(meta["transmission"]["sha256"]) == 64
    assert meta["rattle_version"] and meta["n_cases"] == len(rows)
    for s in (1, 2):
        assert (out / f"map_speed{s}.png").stat().st_size > 10_000


def test_command_line_reports_bad_input_and_exits_1(tmp_path, capsys):
    proc = subprocess.run([sys.executable, "-m", "rattle", "map", str(GEARBOX_B), "--engine-speed", "800:4000",
                           "--torque-amplitude", "40", "--drag", "0", "--out", str(tmp_path)],
                          cwd=REPO, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 1 and "engine_speed_rpm" in proc.stderr and "start:stop:count" in proc.stderr
    from rattle import cli

    with pytest.raises(SystemExit) as done:  # argparse's --help: the same parser, in this process
        cli.main(["map", "--help"])
    assert done.value.code == 0
    help_text = capsys.readouterr().out
    for option in ("--speeds", "--engine-speed", "--torque-amplitude", "--drag", "--backlash-scale",
                   "--damping-ratio", "--out", "--workers", "--scheduler"):
        assert option in help_text


def _rows(spec):
    """Map rows from (speed, pair, rpm, amplitude, impacts_per_period, mode) tuples (other columns fixed)."""
    out = []
    for sp, pr, rpm, amp, imp, mode in spec:
        row = {k: 0 for k in MAP_COLUMNS}
        row.update(speed=sp, pair=pr, engine_speed_rpm=rpm, torque_amplitude=amp, drag_torque=0.05, backlash_scale=1.0,
                   damping_ratio=0.05, e1=1.0 + imp, impacts_per_period=imp, mode=mode, status="ok")
        out.append(row)
    return maps.RattleMap(out, {})


def test_map_statistics_and_share_table_count_what_they_say():
    # column (1, 2, 800): the same impacts at both amplitudes; column (1, 2, 900): more impacts at 40 N·m
    rmap = _rows([(1, 2, 800, 20, 1.0, "single-sided"), (1, 2, 800, 40, 1.0, "single-sided"),
                  (1, 2, 900, 20, 1.0, "double-sided"), (1, 2, 900, 40, 3.0, "double-sided"),
                  (1, 3, 800, 20, 0.0, "no impact"), (1, 3, 800, 40, 2.0, "double-sided")])
    st = maps.map_statistics(rmap)
    assert st["n_cases"] == 6 and st["share_with_impacts"] == 5 / 6
    assert st["mode_shares"] == {"single-sided": 2 / 5, "double-sided": 3 / 5}
    assert st["amplitude_independent"] == 1 / 2  # (1, 3, 800) has no impact at 20 N·m: not counted
    table = maps.share_table_markdown({"a": rmap}).splitlines()
    assert table[2:] == ["| 1 | 2 | 100% (double-sided) |", "| 1 | 3 | 50% (double-sided) |"]


def test_grid_pairs_select_the_unladen_pairs_asked_for(tr_b):
    g = MapGrid(speeds=(1, 2), engine_speed_rpm="800,900", torque_amplitude="40", drag_torque="0", pairs=(3,))
    cases = map_cases(tr_b, g)
    expect = sum(1 for s in (1, 2) for r in tr_b.speed(s).unladen if r.pair == 3) * 2
    assert expect > 0 and len(cases) == expect and {c.pair for c in cases} == {3}
    with pytest.raises(ParameterError, match="pairs"):
        map_cases(tr_b, MapGrid(speeds=(1,), engine_speed_rpm="800", torque_amplitude="40", drag_torque="0",
                                pairs=(99,)))


def test_overview_and_boundary_figures_draw_one_panel_per_pair():
    from rattle.viz.maps import plot_map_overview, plot_rattle_boundaries

    spec = [(s, p, rpm, amp, float(rpm < 900 and amp > 10), "double-sided" if rpm < 900 else "no impact")
            for s, pairs in ((1, (2, 3)), (2, (1,))) for p in pairs for rpm in (800, 900, 1000) for amp in (0, 20, 40)]
    rmap = _rows(spec)
    fig = plot_map_overview(rmap, title="test")
    visible = [ax for ax in fig.axes if ax.get_visible() and ax.axison and ax.get_label() != "<colorbar>"]
    assert len(visible) == 3  # speed 1: pairs 2 and 3; speed 2: pair 1 (its second slot switched off)
    fig = plot_rattle_boundaries({"left": {"a": rmap}, "right": {"b": rmap, "c": rmap}}, 1, 2, mark=(850, 30))
    assert len([ax for ax in fig.axes if ax.get_legend() is not None]) == 2
    with pytest.raises(ParameterError, match="panels"):
        plot_rattle_boundaries({"x": {"a": rmap}}, 3, 9)
