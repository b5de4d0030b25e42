"""What a notebook hands to the regression suite and the ledger: numbers, figures, ledger rows.

Each chapter notebook makes one :class:`Report`, adds its key numbers, saves
its figures and ledger rows through it, and calls :meth:`Report.write` at the
end.  Files written to ``output_dir``:

* ``numbers.json`` -- nested dict of key numbers (compared with baselines by
  ``tools/regression.py`` with the tolerance class of each quantity, ``tests/baselines/tolerances.toml``);
* ``<figure>.png`` -- each figure (compared by image RMS);
* ``<table>.json`` -- named tables (e.g. ``table2_1.json``), regression-compared like the numbers
  under the key prefix ``<table>.``;
* ``timings.json`` -- wall-clock times (machine-dependent, reported but never regression-compared);
* ``ledger.json`` -- the ledger rows (rendered on the ledger page);
* ``perturbation.json`` -- the run's ``RATTLE_PERTURB`` size and seed and how many initial states it
  perturbed (:func:`rattle.perturb.record`; never regression-compared).
"""


from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from rattle import perturb
from rattle.thesis.ledger import LedgerRow, rows_to_json


def _merge(into: dict, new: dict) -> None:
    """Merge the nested dict ``new`` into ``into`` (new values win)."""
    for k, v in new.items():
        if isinstance(v, dict) and isinstance(into.get(k), dict):
            _merge(into[k], v)
        else:
            into[k] = v


def _plain(value: Any) -> Any:
    """Convert numpy scalars/arrays to JSON-ready Python values; reject NaN/inf."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple | np.ndarray):
        return [_plain(v) for v in np.asarray(value, dtype=object).tolist()] if isinstance(value, np.ndarray) else [
            _plain(v) for v in value
        ]
    if isinstance(value, bool | np.bool_):
        return bool(value)
    if isinstance(value, int | np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        x = float(value)
        if not math.isfinite(x):
            raise ValueError(f"non-finite number {x!r} cannot be a regression quantity")
        return x
    if isinstance(value, str):
        return value
    raise TypeError(f"unsupported value type {type(value).__name__} in report")


class Report:
    """Collects a notebook's numbers, figures and ledger rows.

    Parameters
    ----------
    notebook : str
        Notebook name (stem), recorded in each ledger row.
    output_dir : str or Path or None
        Where to write; ``None`` means ``results/<notebook>`` below the
        current directory.
    """

    def __init__(self, notebook: str, output_dir: str | Path | None = None):
        self.notebook = notebook
        self.output_dir = Path(output_dir) if output_dir is not None else Path("results") / notebook
        self.output_dir.mkdir(parents=True, exist_ok=True)
        self.numbers: dict[str, Any] = {}
        self.rows: list[LedgerRow] = []
        self.figures: list[str] = []
        self.tables: dict[str, Any] = {}
        self.timings: dict[str, float] = {}

    def add(self, key: str, value: Any) -> Any:
        """Record a key number (or nested dict / list of numbers); returns ``value``.

        A dotted ``key`` (``"shafts.rms_rel_diff"``) sets one entry of a nested dict, and a dict added under
        an existing dict is merged into it, so a quantity can be recorded where it is computed.
        """
        *parents, leaf = key.split(".")
        node = self.numbers
        for name in parents:
            node = node.setdefault(name, {})
            if not isinstance(node, dict):
                raise ValueError(f"{key!r}: {name!r} already holds a number, not a dict")
        new = _plain(value)
        if isinstance(new, dict) and isinstance(node.get(leaf), dict):
            _merge(node[leaf], new)
        else:
            node[leaf] = new
        return value

    def table(self, name: str, data: Any) -> Any:
        """Record a named table written to ``<name>.json`` (regression-compared); returns ``data``."""
        if name in ("numbers", "ledger", "timings", "timing"):
            raise ValueError(f"table name {name!r} is reserved")
        self.tables[name] = _plain(data)
        return data

    def timing(self, key: str, seconds: float) -> float:
        """Record a wall-clock time [s] (written to ``timings.json``, not regression-compared)."""
        self.timings[key] = _plain(float(seconds))
        return seconds

    def figure(self, fig, name: str, dpi: int = 80) -> Path:
        """Save a matplotlib figure as ``<name>.png`` (fixed dpi so image baselines are comparable)."""
        path = self.output_dir / f"{name}.png"
        fig.savefig(path, dpi=dpi)
        self.figures.append(path.name)
        return path

    def row(self, id: str, computed: str, thesis: str, ours: str, verdict: tuple[str, str]) -> LedgerRow:
        """Add a ledger row without a thesis level (legacy form); ``verdict`` is the (verdict, reason) pair of
        :func:`rattle.thesis.ledger.verdict_claim` or :func:`~rattle.thesis.ledger.verdict_close`.

        Chapters use :meth:`rattle.thesis.chapter.Chapter.result`, which computes the verdict from a test and
        the factor ours/thesis.
        """
        r = LedgerRow(id=id, computed=computed, thesis=thesis, ours=ours, verdict=verdict[0], reason=verdict[1],
                      notebook=self.notebook)
        self.rows.append(r)
        return r

    def add_row(self, row: LedgerRow) -> LedgerRow:
        """Add a computed ledger row (e.g. from :func:`rattle.thesis.ledger.make_row`), tagged with this notebook."""
        row = replace(row, notebook=self.notebook)
        self.rows.append(row)
        return row

    def write(self) -> Path:
        """Write ``numbers.json``, the tables, ``timings.json``, ``ledger.json`` and ``perturbation.json``;
        return the output directory."""
        (self.output_dir / "numbers.json").write_text(json.dumps(self.numbers, indent=1, sort_keys=True))
        (self.output_dir / "ledger.json").write_text(rows_to_json(self.rows))
        for name, data in self.tables.items():
            (self.output_dir / f"{name}.json").write_text(json.dumps(data, indent=1, sort_keys=True))
        (self.output_dir / "timings.json").write_text(json.dumps(self.timings, indent=1, sort_keys=True))
        (self.output_dir / "perturbation.json").write_text(json.dumps(perturb.record(), indent=1))
        return self.output_dir

