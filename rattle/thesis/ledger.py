"""The reproduction ledger: one row per thesis figure, table or claim.

Notebooks compute :class:`LedgerRow` objects (through the verdict helpers
below, never by typing a verdict) and write them to ``ledger.json`` in their
output directory.  :func:`render_page` merges all rows with the registry of
thesis items (``rattle/data/ledger_items.toml``) into the Markdown page of the
book; items no notebook has computed yet are listed as *not built yet*.
"""


from __future__ import annotations

import json
import tomllib
from dataclasses import asdict, dataclass
from importlib import resources
from pathlib import Path

from rattle._validate import check_choice
from rattle.errors import ParameterError

#: Allowed verdicts.  "shown" is for schematics/derivations with nothing numeric to compare.
VERDICTS = ("reproduced", "partly", "not reproduced", "shown")


@dataclass(frozen=True)
class LedgerItem:
    """A thesis item that needs a row (id as in ``shared/spec/figures.md``)."""

    id: str
    chapter: int
    shows: str
    claim: str


@dataclass(frozen=True)
class LedgerRow:
    """One computed row of the ledger.

    Attributes
    ----------
    id : str
        Thesis item id, e.g. ``"Fig 2.12"`` (must be in the registry).
    computed : str
        What we computed.
    thesis : str
        The thesis value or claim.
    ours : str
        Our value(s), formatted from the computed numbers.
    verdict : str
        One of :data:`VERDICTS`, produced by a verdict helper.
    reason : str
        Why, in particular for anything other than "reproduced".
    notebook : str
        Where the row was computed.
    """

    id: str
    computed: str
    thesis: str
    ours: str
    verdict: str
    reason: str = ""
    notebook: str = ""

    def __post_init__(self) -> None:
        check_choice("verdict", self.verdict, VERDICTS)


def load_items() -> list[LedgerItem]:
    """The registry of thesis items, in thesis order."""
    text = resources.files("rattle").joinpath("data/ledger_items.toml").read_text(encoding="utf-8")
    return [LedgerItem(**item) for item in tomllib.loads(text)["item"]]


def verdict_close(ours: float, thesis: float, rtol: float, partly_rtol: float | None = None) -> tuple[str, str]:
    """Verdict for a number compared with a printed thesis number.

    Parameters
    ----------
    ours, thesis : float
        Our value and the thesis's value (same unit).
    rtol : float
        Relative difference up to which the item counts as reproduced [-].
    partly_rtol : float, optional
        Relative difference up to which it counts as partly reproduced [-].

    Returns
    -------
    verdict, reason : str
    """
    if thesis == 0.0:
        raise ParameterError("thesis", thesis, "non-zero (relative comparison)")
    rel = abs(ours - thesis) / abs(thesis)
    if rel <= rtol:
        return "reproduced", f"relative difference {rel:.2%} <= {rtol:.0%}"
    if partly_rtol is not None and rel <= partly_rtol:
        return "partly", f"relative difference {rel:.2%} in ({rtol:.0%}, {partly_rtol:.0%}]"
    return "not reproduced", f"relative difference {rel:.2%} > {(partly_rtol or rtol):.0%}"


def verdict_claim(holds: bool, test: str, partly: bool = False) -> tuple[str, str]:
    """Verdict for a qualitative claim checked by a computed boolean ``test`` description."""
    if holds:
        return "reproduced", f"test passed: {test}"
    if partly:
        return "partly", f"test partly passed: {test}"
    return "not reproduced", f"test failed: {test}"


def read_rows(results: Path) -> list[LedgerRow]:
    """All rows found in ``results/*/ledger.json``."""
    rows: list[LedgerRow] = []
    for path in sorted(Path(results).glob("*/ledger.json")):
        rows.extend(LedgerRow(**r) for r in json.loads(path.read_text()))
    return rows


def _cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def render_page(results: Path) -> str:
    """Markdown of the ledger page from the rows under ``results`` (one directory per notebook)."""
    items = load_items()
    known = {it.id for it in items}
    rows = read_rows(results)
    unknown = sorted({r.id for r in rows} - known)
    if unknown:
        raise ParameterError("ledger row id", unknown, "ids of rattle/data/ledger_items.toml")
    by_id: dict[str, list[LedgerRow]] = {}
    for r in rows:
        by_id.setdefault(r.id, []).append(r)
    counts = {v: 0 for v in VERDICTS}
    for r in rows:
        counts[r.verdict] += 1
    missing = sum(1 for it in items if it.id not in by_id)
    lines = [
        "# Reproduction ledger",
        "",
        "Every figure, table and equation group of Zhao (2002) has a row here. The page is generated at build",
        "time from the JSON that each chapter notebook writes; no verdict is typed by hand. Verdicts on",
        "reconstructed parameters are verdicts on trends, ratios and orders of magnitude (see the introduction).",
        "",
        f"**Summary:** {len(items)} thesis items; {len(items) - missing} with computed rows "
        f"({', '.join(f'{n} {v}' for v, n in counts.items() if n)}); {missing} not built yet.",
        "",
    ]
    for chapter in sorted({it.chapter for it in items}):
        lines += [f"## Chapter {chapter}", "", "| item | what we computed | thesis | ours | verdict |",
                  "|---|---|---|---|---|"]
        reasons = []
        for it in (i for i in items if i.chapter == chapter):
            if it.id not in by_id:
                lines.append(f"| {_cell(it.id)} | {_cell(it.shows)} | {_cell(it.claim)} | - | *not built yet* |")
                continue
            for r in by_id[it.id]:
                cells = [r.id, r.computed, r.thesis, r.ours]
                lines.append("| " + " | ".join(_cell(c) for c in cells) + f" | **{r.verdict}** |")
                src = f" [{r.notebook}]" if r.notebook else ""
                reasons.append(f"- **{_cell(r.id)}** ({r.verdict}){_cell(src)}: {_cell(r.reason or '-')}")
        lines.append("")
        if reasons:
            lines += [f"How each chapter-{chapter} verdict was decided:", "", *reasons, ""]
    return "\n".join(lines) + "\n"


def rows_to_json(rows: list[LedgerRow]) -> str:
    """Serialise rows for ``ledger.json``."""
    return json.dumps([asdict(r) for r in rows], indent=1)

