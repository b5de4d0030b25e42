"""The reproduction ledger: one row per computed comparison with a thesis figure, table or claim.

Each row sets a *thesis level* (a number the thesis prints, or the largest legible tick of one of its plot
axes, with the line of the OCR text it was read from and a reading confidence) beside *our level*, gives
the factor ours/thesis, names the claim and the computed test of it, and carries a verdict that is
**computed** from the test outcome and the factor (:func:`decide`), never typed:

=========================  ==========================================================================
verdict                    when
=========================  ==========================================================================
reproduced                 a result whose test passed and whose level (if the claim states one) is in band
partly                     the test passed only in part, or the level is only within the wider band
not reproduced             the test failed, or the claimed level is outside the wider band
implemented as printed     a check of an input, an identity or a construction passed (not a reproduction)
shown                      a schematic: there is nothing to compare
=========================  ==========================================================================

The thesis items and their levels live in ``rattle/data/ledger_items.toml``; notebooks make rows through
:class:`rattle.thesis.chapter.Chapter` and write them to ``ledger.json``; :func:`render_page` merges the
rows of every notebook with the registry into the ledger page of the book (items that no notebook
computes yet are listed as *not built yet*).
"""


from __future__ import annotations

import json
import math
import re
import tomllib
from dataclasses import asdict, dataclass, fields
from functools import lru_cache
from importlib import resources
from pathlib import Path

from rattle._validate import check_choice
from rattle.errors import ParameterError

#: Every verdict a row can carry.
VERDICTS = ("reproduced", "partly", "not reproduced", "implemented as printed", "shown")
#: Verdicts that count as a reproduction attempt (results), weakest last.
RESULT_VERDICTS = ("reproduced", "partly", "not reproduced")
#: What a row checks: a result of the thesis, or an input / identity / construction, or a schematic.
KINDS = ("result", "input", "identity", "construction", "schematic")
#: Kinds whose passing check is "implemented as printed".
AS_PRINTED_KINDS = ("input", "identity", "construction")
#: How the factor ours/thesis enters the verdict: not at all, relative closeness, or order of magnitude.
RULES = ("none", "close", "order")
#: How well the thesis level could be read from the OCR.
CONFIDENCES = ("high", "medium", "low")
#: ``rule = "order"``: factor in [1/ORDER_FULL, ORDER_FULL] is in band, in [1/ORDER_PARTLY, ORDER_PARTLY] partly.
ORDER_FULL = 3.0
ORDER_PARTLY = 10.0


@dataclass(frozen=True)
class ThesisLevel:
    """A level of the thesis that a row compares with.

    Attributes
    ----------
    name : str
        Key of the level within its item (e.g. ``"alpha"``).
    value : float or None
        The printed number or axis tick, in ``unit``; ``None`` for a statement without a number.
    unit : str
        Unit of ``value`` (``"-"`` for a ratio).
    reads : str
        What the number is, in our words (e.g. "largest legible tick of the acceleration axis").
    ocr : str
        The characters of the OCR line that carry the number (checked by the test suite).
    line : int
        Line of ``zhao2002.txt`` (the project's OCR of the thesis) where ``ocr`` occurs.
    confidence : {"high", "medium", "low"}
        How sure the reading is: a printed number in text or table is high, an axis tick medium, a
        garbled or inferred one low.
    rule : {"none", "close", "order"}
        How the factor ours/thesis enters the verdict (see :func:`level_score`).
    rtol, partly_rtol : float
        Relative bands of ``rule = "close"`` [-].
    """

    name: str
    value: float | None
    unit: str
    reads: str
    ocr: str
    line: int
    confidence: str
    rule: str = "none"
    rtol: float = 0.1
    partly_rtol: float = 0.3

    def __post_init__(self) -> None:
        check_choice("confidence", self.confidence, CONFIDENCES)
        check_choice("rule", self.rule, RULES)
        if self.rule != "none" and not self.value:
            raise ParameterError(f"level {self.name!r} value", self.value, "a non-zero number when rule != 'none'")

    def label(self) -> str:
        """Short text of the level for the ledger table, e.g. ``"4000 rad/s² (l. 1627, medium)"``."""
        head = self.reads if self.value is None else f"{self.value:g} {self.unit}".rstrip(" -")
        return f"{head} (l. {self.line}, {self.confidence})"


@dataclass(frozen=True)
class LedgerItem:
    """A thesis item that needs a row: a figure, a table, an equation group or a section.

    ``kind`` is the default kind of its rows and ``levels`` the thesis levels its rows may compare with.
    """

    id: str
    chapter: int
    shows: str
    claim: str
    kind: str = "result"
    levels: tuple[ThesisLevel, ...] = ()

    def level(self, name: str) -> ThesisLevel:
        """The level called ``name``."""
        for lv in self.levels:
            if lv.name == name:
                return lv
        raise ParameterError(f"level of {self.id}", name, f"one of {[lv.name for lv in self.levels]}")


def anchor_of(item_id: str) -> str:
    """Sphinx label of the place in a chapter where an item is computed, e.g. ``"zhao-fig-2-13-2-14"``.

    Examples
    --------
    >>> anchor_of("Fig 2.13/2.14")
    'zhao-fig-2-13-2-14'
    >>> anchor_of("§3.4")
    'zhao-sec-3-4'
    """
    slug = re.sub(r"[^a-z0-9]+", "-", item_id.lower().replace("§", "sec ")).strip("-")
    return f"zhao-{slug}"


def level_score(level: ThesisLevel | None, factor: float | None) -> tuple[int, str]:
    """Score of a level comparison: 2 in band, 1 in the wider band, 0 outside; and why.

    ``rule = "order"``: in band when ``1/3 <= factor <= 3``, partly within a factor 10.  ``rule = "close"``:
    in band when ``|factor - 1| <= rtol``, partly within ``partly_rtol``.  No level, or ``rule = "none"``
    (the claim does not state the level; the factor is shown for comparison only): 2.

    Examples
    --------
    >>> lv = ThesisLevel("a", 4000.0, "rad/s²", "tick", "4000", 1, "medium", rule="order")
    >>> level_score(lv, 0.015)[0], level_score(lv, 0.5)[0], level_score(lv, 0.2)[0]
    (0, 2, 1)
    """
    if level is None or level.rule == "none":
        return 2, "level not part of the claim" if level is not None and factor is not None else ""
    if factor is None or not math.isfinite(factor):
        return 0, f"no factor ours/thesis for a claimed level ({level.rule})"
    if level.rule == "order":
        f = abs(factor)
        if 1.0 / ORDER_FULL <= f <= ORDER_FULL:
            return 2, f"factor {_num(factor)} within the same order (1/{ORDER_FULL:g} to {ORDER_FULL:g})"
        if 1.0 / ORDER_PARTLY <= f <= ORDER_PARTLY:
            return 1, f"factor {_num(factor)} within a factor {ORDER_PARTLY:g} only"
        return 0, f"factor {_num(factor)} beyond a factor {ORDER_PARTLY:g}"
    dev = abs(factor - 1.0)
    if dev <= level.rtol:
        return 2, f"factor {_num(factor)} within {level.rtol:.0%} of 1"
    if dev <= level.partly_rtol:
        return 1, f"factor {_num(factor)} within {level.partly_rtol:.0%} of 1 only"
    return 0, f"factor {_num(factor)} more than {level.partly_rtol:.0%} from 1"


def decide(kind: str, holds: bool, partly: bool = False, level: ThesisLevel | None = None,
           factor: float | None = None) -> tuple[str, str]:
    """The verdict of a row from its kind, the outcome of its test and the factor ours/thesis.

    Parameters
    ----------
    kind : str
        One of :data:`KINDS`.
    holds : bool
        The row's test passed.
    partly : bool, optional
        The test passed in part (only read when ``holds`` is false).
    level, factor : optional
        The thesis level compared with and ours/thesis (see :func:`level_score`).

    Returns
    -------
    verdict, reason : str

    Examples
    --------
    >>> decide("identity", True)[0], decide("schematic", False)[0]
    ('implemented as printed', 'shown')
    >>> decide("result", True)[0], decide("result", False, partly=True)[0], decide("result", False)[0]
    ('reproduced', 'partly', 'not reproduced')
    """
    check_choice("kind", kind, KINDS)
    if kind == "schematic":
        return "shown", "schematic: nothing to compare"
    test = "test passed" if holds else ("test partly passed" if partly else "test failed")
    if kind in AS_PRINTED_KINDS:
        if holds:
            return "implemented as printed", f"{test}: a check of an {kind}, not a reproduction"
        return "not reproduced", f"{test}: the {kind} does not match the thesis"
    s_test = 2 if holds else (1 if partly else 0)
    s_level, why = level_score(level, factor)
    verdict = RESULT_VERDICTS[2 - min(s_test, s_level)]
    return verdict, "; ".join(s for s in (test, why) if s)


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
        The thesis level as shown in the table (``"-"`` when the item has no level to compare with).
    ours : str
        Our level, formatted from the computed numbers.
    verdict : str
        One of :data:`VERDICTS`; when ``holds`` is set it must equal :func:`decide`'s.
    reason : str
        How the verdict was decided.
    notebook : str
        Where the row was computed.
    claim : str
        The claim of the thesis that the row tests (our paraphrase).
    kind : str
        One of :data:`KINDS`.
    test : str
        The computed test, in words.
    holds, partly : bool
        Its outcome (``holds=None``: a row made without a test, e.g. by :meth:`Report.row`).
    level : str
        Name of the thesis level in the registry ("" when none).
    thesis_value : float or None
        The thesis level [``unit``].
    unit : str
        Unit of ``thesis_value`` and ``ours_value``.
    ocr_line : int or None
        Line of the OCR text the level was read from.
    confidence : str
        Reading confidence of the level.
    rule : str
        How the factor entered the verdict (:data:`RULES`).
    ours_value : float or None
        Our level [``unit``].
    factor : float or None
        ``ours_value / thesis_value``.
    anchor : str
        Sphinx label of the section of the chapter that computes the row (:func:`anchor_of`).
    """

    id: str
    computed: str
    thesis: str
    ours: str
    verdict: str
    reason: str = ""
    notebook: str = ""
    claim: str = ""
    kind: str = "result"
    test: str = ""
    holds: bool | None = None
    partly: bool = False
    level: str = ""
    thesis_value: float | None = None
    unit: str = ""
    ocr_line: int | None = None
    confidence: str = ""
    rule: str = "none"
    ours_value: float | None = None
    factor: float | None = None
    anchor: str = ""

    def __post_init__(self) -> None:
        check_choice("verdict", self.verdict, VERDICTS)
        check_choice("kind", self.kind, KINDS)
        check_choice("rule", self.rule, RULES)
        if self.holds is not None:
            lv = item(self.id).level(self.level) if self.level else None
            expected = decide(self.kind, self.holds, self.partly, lv, self.factor)[0]
            if self.verdict != expected:
                raise ParameterError(f"verdict of {self.id}", self.verdict, f"the computed verdict {expected!r}")


def _level_from_toml(d: dict) -> ThesisLevel:
    return ThesisLevel(**{"value": None, **d})


def load_items() -> list[LedgerItem]:
    """The registry of thesis items, in thesis order."""
    return list(_registry())


@lru_cache(maxsize=1)
def _registry() -> tuple[LedgerItem, ...]:
    text = resources.files("rattle").joinpath("data/ledger_items.toml").read_text(encoding="utf-8")
    out = []
    for entry in tomllib.loads(text)["item"]:
        levels = tuple(_level_from_toml(lv) for lv in entry.pop("level", []))
        check_choice(f"kind of {entry['id']}", entry.get("kind", "result"), KINDS)
        out.append(LedgerItem(**entry, levels=levels))
    return tuple(out)


def item(item_id: str) -> LedgerItem:
    """The registry entry of ``item_id``."""
    for it in load_items():
        if it.id == item_id:
            return it
    raise ParameterError("ledger item id", item_id, "an id of rattle/data/ledger_items.toml")


def make_row(item_id: str, *, computed: str, test: str, holds: bool, partly: bool = False,
             ours: float | None = None, ours_text: str = "", level: str | None = None, kind: str | None = None,
             claim: str | None = None, notebook: str = "") -> LedgerRow:
    """A row of item ``item_id`` with its verdict computed from the test outcome and the factor ours/thesis.

    Parameters
    ----------
    item_id : str
        Registry id.
    computed, test : str
        What we computed, and the test of the claim, in words.
    holds, partly : bool
        Outcome of the test.
    ours : float, optional
        Our level in the unit of the thesis level ``level``.
    ours_text : str
        Our level(s) as shown in the table (default: ``ours`` with its unit).
    level : str, optional
        Name of the item's thesis level to compare with (default: the item's first level, if any).
    kind, claim : str, optional
        Override the item's kind and claim.
    notebook : str
        Where the row is computed.

    Examples
    --------
    >>> r = make_row("Table 2.1", computed="ratio", test="ratio > 1", holds=True, ours=1.08)
    >>> r.verdict, round(r.factor, 3), r.ocr_line
    ('reproduced', 0.977, 1775)
    """
    it = item(item_id)
    lv = it.level(level) if level else (it.levels[0] if it.levels else None)
    kind = kind or it.kind
    factor = None
    if lv is not None and lv.value and ours is not None:
        factor = float(ours) / lv.value
    verdict, reason = decide(kind, bool(holds), bool(partly), lv, factor)
    if not ours_text:
        ours_text = "-" if ours is None else f"{_num(ours)} {lv.unit if lv else ''}".rstrip(" -")
    return LedgerRow(
        id=it.id, computed=computed, thesis=lv.label() if lv else "-", ours=ours_text, verdict=verdict,
        reason=reason, notebook=notebook, claim=claim or it.claim, kind=kind, test=test, holds=bool(holds),
        partly=bool(partly), level=lv.name if lv else "", thesis_value=lv.value if lv else None,
        unit=lv.unit if lv else "", ocr_line=lv.line if lv else None, confidence=lv.confidence if lv else "",
        rule=lv.rule if lv else "none", ours_value=None if ours is None else float(ours), factor=factor,
        anchor=anchor_of(it.id),
    )


# -------------------------------------------------------------------------------------- legacy helpers
def verdict_close(ours: float, thesis: float, rtol: float, partly_rtol: float | None = None) -> tuple[str, str]:
    """Verdict for a number compared with a printed thesis number (legacy rows of :meth:`Report.row`).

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
    """Verdict for a qualitative claim checked by a computed boolean ``test`` description (legacy rows)."""
    if holds:
        return "reproduced", f"test passed: {test}"
    if partly:
        return "partly", f"test partly passed: {test}"
    return "not reproduced", f"test failed: {test}"


# -------------------------------------------------------------------------------------- the page
_FIELDS = {f.name for f in fields(LedgerRow)}


def read_rows(results: Path) -> list[LedgerRow]:
    """All rows found in ``results/*/ledger.json``."""
    rows: list[LedgerRow] = []
    for path in sorted(Path(results).glob("*/ledger.json")):
        rows.extend(read_notebook_rows(path.parent))
    return rows


def read_notebook_rows(directory: Path) -> list[LedgerRow]:
    """The rows of one notebook's results directory (``directory/ledger.json``; none when it is absent)."""
    path = Path(directory) / "ledger.json"
    if not path.exists():
        return []
    return [LedgerRow(**{k: v for k, v in r.items() if k in _FIELDS}) for r in json.loads(path.read_text())]


def item_verdict(rows: list[LedgerRow]) -> str:
    """The verdict of an item from its rows: the weakest result verdict, else "implemented as printed", else
    "shown".

    Examples
    --------
    >>> mk = lambda v: LedgerRow("Fig 2.2", "", "", "", v)
    >>> item_verdict([mk("reproduced"), mk("partly"), mk("implemented as printed")])
    'partly'
    >>> item_verdict([mk("shown"), mk("implemented as printed")])
    'implemented as printed'
    """
    verdicts = [r.verdict for r in rows]
    results = [v for v in verdicts if v in RESULT_VERDICTS]
    if results:
        return max(results, key=RESULT_VERDICTS.index)
    return "implemented as printed" if "implemented as printed" in verdicts else "shown"


def summary_counts(items: list[LedgerItem], rows: list[LedgerRow]) -> tuple[dict[str, int], dict[str, int]]:
    """Counts per verdict over the items (one verdict each, "not built yet" included) and over the rows.

    The item counts add up to the number of items and the row counts to the number of rows.
    """
    by_id: dict[str, list[LedgerRow]] = {}
    for r in rows:
        by_id.setdefault(r.id, []).append(r)
    per_item = {v: 0 for v in (*VERDICTS, "not built yet")}
    for it in items:
        per_item[item_verdict(by_id[it.id]) if it.id in by_id else "not built yet"] += 1
    per_row = {v: 0 for v in VERDICTS}
    for r in rows:
        per_row[r.verdict] += 1
    assert sum(per_item.values()) == len(items) and sum(per_row.values()) == len(rows)
    return per_item, per_row


def _cell(text: object) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def _num(x: float) -> str:
    """A number with 3 significant digits, in plain or scientific notation as fits."""
    x = float(x)
    if x != 0.0 and (abs(x) >= 1e5 or abs(x) < 1e-3):
        return f"{x:.3g}"
    return f"{x:.4g}" if abs(x) >= 1000 else f"{x:.3g}"


def _counts_text(counts: dict[str, int]) -> str:
    return ", ".join(f"{n} {v}" for v, n in counts.items() if n)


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
    per_item, per_row = summary_counts(items, rows)
    n_result_items = sum(per_item[v] for v in RESULT_VERDICTS)
    lines = [
        "# Reproduction ledger",
        "",
        "Every figure, table and equation group of Zhao (2002) has an entry here. The page is generated at build",
        "time from the JSON that each chapter notebook writes: each row sets a level of the thesis (a printed",
        "number or the largest legible tick of a plot axis, with the line of the OCR text it was read from and",
        "how sure the reading is) beside ours, gives the factor ours/thesis and a verdict computed from the",
        "factor and the outcome of the row's test (`rattle.thesis.ledger.decide`); no verdict is typed by hand.",
        "A check of an input, an identity or a construction is *implemented as printed*, which is not a",
        "reproduction; a schematic is *shown*. Where a claim states a level, the factor must lie within the",
        f"same order (1/{ORDER_FULL:g} to {ORDER_FULL:g}) or close to 1, as the row says; otherwise the level is",
        "shown for comparison only. Our parameters are reconstructed ({doc}`parameters`), so levels that",
        "depend on the proprietary data are argued in the chapters.",
        "",
        "Every row is computed in the book's primary configuration, the thesis's own (no vehicle inertia on the",
        "output shaft, the mean torque reacted there, a start from rest at the clutch's static wind-up): the",
        "thesis's Fig 2.13 (pinion rotation and speed from rest) and Figs 5.6–5.10 (modes over tenths of a",
        "newton-metre of drag) rule out a vehicle inertia on the output shaft. Where that choice decides a",
        "verdict, the chapter shows the vehicle configuration beside it ({doc}`intro`).",
        "",
        f"**Items:** {len(items)} thesis items: {_counts_text(per_item)}. An item takes the weakest verdict of",
        f"its result rows; {n_result_items} items have results to compare.",
        "",
        f"**Rows:** {len(rows)} computed rows: {_counts_text(per_row)}.",
        "",
    ]
    for chapter in sorted({it.chapter for it in items}):
        lines += [f"## Chapter {chapter}", "",
                  "| item | thesis level | ours | ours / thesis | verdict |", "|---|---|---|---|---|"]
        reasons = []
        for it in (i for i in items if i.chapter == chapter):
            if it.id not in by_id:
                lines.append(f"| {_cell(it.id)} | - | - | - | *not built yet* |")
                reasons.append(f"- **{_cell(it.id)}** (not built yet): claim: {_cell(it.claim)}.")
                continue
            for r in by_id[it.id]:
                ref = f"{{ref}}`{_cell(r.id)} <{r.anchor}>`" if r.anchor else _cell(r.id)
                factor = "-" if r.factor is None else _num(r.factor)
                lines.append(f"| {ref} | {_cell(r.thesis)} | {_cell(r.ours)} | {factor} | **{r.verdict}** |")
                src = f" [{r.notebook}]" if r.notebook else ""
                what = (f"claim: {r.claim or it.claim}; computed: {r.computed}"
                        + (f"; test: {r.test}" if r.test else ""))
                reasons.append(f"- **{_cell(r.id)}** ({r.verdict}){_cell(src)}: {_cell(what)}. "
                               f"Verdict: {_cell(r.reason or '-')}.")
        lines.append("")
        if reasons:
            lines += [f"The claims, and how each chapter-{chapter} verdict was decided:", "", *reasons, ""]
    return "\n".join(lines) + "\n"


def _box_table(rows: list[LedgerRow], link: bool) -> list[str]:
    lines = ["| item | Zhao (2002) | ours | ours / thesis | verdict |", "|---|---|---|---|---|"]
    for r in rows:
        ref = f"{{ref}}`{_cell(r.id)} <{r.anchor}>`" if (link and r.anchor) else _cell(r.id)
        factor = "-" if r.factor is None else _num(r.factor)
        lines.append(f"| {ref} | {_cell(r.thesis)} | {_cell(r.ours)} | {factor} | **{r.verdict}** |")
    return lines


def render_chapter_box(rows: list[LedgerRow]) -> str:
    """MyST of a chapter's "ours vs Zhao (2002)" box: its verdict counts and its result rows.

    ``tools/book.py`` puts it under the title of each chapter page at build, from the rows the chapter
    computed, so the page opens with its results. Rows that only check an input, an identity or a
    construction are counted, not listed. An empty string when the chapter has no rows.

    Examples
    --------
    >>> row = LedgerRow("Fig 2.2", "f", "1 N", "1.1 N", "reproduced", factor=1.1)
    >>> print(render_chapter_box([row]).splitlines()[0])
    :::{admonition} Ours vs Zhao (2002): 1 reproduced
    """
    if not rows:
        return ""
    counts = {v: 0 for v in VERDICTS}
    for r in rows:
        counts[r.verdict] += 1
    shown = [r for r in rows if r.verdict in RESULT_VERDICTS]
    lines = [f":::{{admonition}} Ours vs Zhao (2002): {_counts_text(counts)}", ":class: tip", ""]
    if shown:
        lines += ["The comparisons this page computes (thesis level, ours, their factor and the computed",
                  "verdict; the {doc}`/book/ledger` explains each verdict):", "", *_box_table(shown, link=True), ""]
    n_printed = counts["implemented as printed"] + counts["shown"]
    if n_printed:
        which = f"{n_printed} further row(s)" if shown else f"This page's {n_printed} row(s)"
        lines += [f"{which} check an input, an identity or a construction, or show a schematic:",
                  "*implemented as printed* / *shown*, which the {doc}`/book/ledger` does not count as reproduced.",
                  ""]
    lines.append(":::")
    return "\n".join(lines) + "\n"


def render_summary(results: Path, headline: tuple[str, ...] = ()) -> str:
    """MyST of the book-wide summary for the introduction: item and row counts per verdict, and the rows of
    the ``headline`` items (thesis level, ours, factor, verdict), all from the computed rows under ``results``.
    """
    items = load_items()
    rows = read_rows(results)
    per_item, per_row = summary_counts(items, rows)
    lines = [f"Of the {len(items)} thesis items, {_counts_text(per_item)} (an item takes the weakest verdict",
             f"of its rows); over the {len(rows)} computed rows: {_counts_text(per_row)}.", ""]
    head = [r for h in headline for r in rows if r.id == h]
    if head:
        lines += ["The results that decide the configuration question:", "", *_box_table(head, link=True), ""]
    return "\n".join(lines) + "\n"


def rows_to_json(rows: list[LedgerRow]) -> str:
    """Serialise rows for ``ledger.json``."""
    return json.dumps([asdict(r) for r in rows], indent=1)


__all__ = [
    "AS_PRINTED_KINDS",
    "CONFIDENCES",
    "KINDS",
    "RESULT_VERDICTS",
    "RULES",
    "VERDICTS",
    "LedgerItem",
    "LedgerRow",
    "ThesisLevel",
    "anchor_of",
    "decide",
    "item",
    "item_verdict",
    "level_score",
    "load_items",
    "make_row",
    "read_rows",
    "render_page",
    "rows_to_json",
    "summary_counts",
    "verdict_claim",
    "verdict_close",
]
