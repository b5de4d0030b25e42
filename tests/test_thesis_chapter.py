"""The chapter helper, the ledger row type, the chapter notebooks' shape and the parameter page.

* :class:`rattle.thesis.chapter.Chapter`: one call records the regression number, the ledger row (verdict
  computed from the test and the factor ours/thesis) and the glued value for the prose;
* the notebooks read as narrative: at most 150 code lines each, bookkeeping out of sight, no computed prose in
  code cells, a label for every ledger item;
* ``book/parameters.md`` agrees with ``rattle/data/nt350.toml`` value by value and tag by tag;
* the thesis levels of the ledger registry sit on the OCR lines they cite (when the OCR text is present).
"""

from __future__ import annotations

import json
import math
import os
import re
import tomllib
from pathlib import Path

import nbformat
import pytest

from rattle.errors import ParameterError
from rattle.thesis.chapter import Chapter, fmt_value
from rattle.thesis.ledger import (
    LedgerRow,
    ThesisLevel,
    anchor_of,
    decide,
    level_score,
    load_items,
    make_row,
    read_rows,
)

REPO = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((REPO / "notebooks").glob("*.ipynb"))
TOML = REPO / "rattle" / "data" / "nt350.toml"
PAGE = REPO / "book" / "parameters.md"
#: The project's OCR text of the thesis (outside the repository; the level test is skipped without it).
OCR = Path(os.environ.get("RATTLE_THESIS_OCR", REPO.parent / "shared" / "thesis" / "zhao2002.txt"))
MAX_CODE_LINES = 150
MAX_SHOWN_LINE = 100


# ------------------------------------------------------------------------------------------ chapter helper
def test_result_records_number_row_and_prose(tmp_path):
    ch = Chapter("nb", tmp_path / "nb", mode="ci")
    r = ch.result("Fig 2.17/2.18", key="rattle.max_abs_force_N.decoupled", ours=235.0, fmt=".0f", glue="force",
                  computed="contact force", test="force in 30..300 N", holds=True)
    assert r.value == 235.0 and r.text == "235"
    assert ch.report.numbers == {"rattle": {"max_abs_force_N": {"decoupled": 235.0}}}
    assert r.row.verdict == "reproduced" and math.isclose(r.row.factor, 2.35)
    assert r.row.thesis_value == 100.0 and r.row.ocr_line == 1763 and r.row.rule == "order"
    assert r.row.anchor == "zhao-fig-2-17-2-18" and r.row.notebook == "nb"
    assert ch.glued == {"force": "235", "force_verdict": "reproduced"}
    ch.write()
    (row,) = read_rows(tmp_path)
    assert row == r.row
    assert json.loads((tmp_path / "nb" / "numbers.json").read_text())["rattle"]["max_abs_force_N"]["decoupled"] == 235.0


def test_level_outside_band_fails_a_passing_test(tmp_path):
    ch = Chapter("nb", tmp_path)
    r = ch.result("Fig 2.13/2.14", ours=71.0, computed="acceleration", test="motion alike", holds=True)
    assert r.row.verdict == "not reproduced" and "beyond a factor 10" in r.row.reason
    r = ch.result("Fig 2.13/2.14", ours=1000.0, computed="acceleration", test="motion alike", holds=True)
    assert r.row.verdict == "partly"


def test_add_merges_nested_keys_and_glue_names_are_unique(tmp_path):
    ch = Chapter("nb", tmp_path)
    ch.add("a", {"x": 1, "y": {"z": 2}})
    ch.add("a.y.w", 3)
    ch.add("a", {"y": {"v": 4}})
    assert ch.report.numbers == {"a": {"x": 1, "y": {"z": 2, "w": 3, "v": 4}}}
    ch.glue("g", 1.5, ".2f")
    with pytest.raises(ValueError):
        ch.glue("g", 2)
    with pytest.raises(ParameterError):
        Chapter("nb", tmp_path, mode="fast")
    assert Chapter("nb", tmp_path, mode="full").pick(full=1, ci=2) == 1
    assert fmt_value(0.25, ".0%") == "25%" and fmt_value(True) == "True"


@pytest.mark.parametrize("page_figures", ["1", "0"])
def test_figure_writes_the_regression_png_and_glues_a_page_rendering_unless_switched_off(
        tmp_path, monkeypatch, page_figures):
    import matplotlib.pyplot as plt
    from IPython.display import Image

    monkeypatch.setenv("RATTLE_PAGE_FIGURES", page_figures)
    ch = Chapter("demo", tmp_path, mode="ci")
    fig, ax = plt.subplots(figsize=(2, 1))
    ax.plot([0, 1], [0, 1])
    ch.figure(fig, "line", glue=True)
    assert (tmp_path / "line.png").stat().st_size > 0  # the regression PNG either way
    assert not plt.fignum_exists(fig.number)  # closed either way
    if page_figures == "1":
        assert isinstance(ch.glued["line"], Image) and ch.glued["line"].data[:8] == b"\x89PNG\r\n\x1a\n"
    else:
        assert ch.glued["line"] is None
    with pytest.raises(ValueError, match="used twice"):
        ch.figure(plt.subplots()[0], "line", glue=True)


def test_kinds_give_their_verdicts(tmp_path):
    ch = Chapter("nb", tmp_path)
    assert ch.result("Fig 2.1", ours=5, computed="c", test="t", holds=False).row.verdict == "shown"
    assert ch.result("eq 4.12", ours=150.0, computed="c", test="t", holds=True).row.verdict == "implemented as printed"
    assert ch.result("eq 4.12", ours=150.0, computed="c", test="t", holds=False).row.verdict == "not reproduced"
    r = ch.result("Fig 5.5", ours=97.0, computed="c", test="t", holds=True)  # close rule: 3 % off, rtol 2.5 %
    assert r.row.verdict == "partly"


# ------------------------------------------------------------------------------------------ ledger rows
def test_decide_and_level_score():
    lv = ThesisLevel("r", 1.1059, "-", "ratio", "1.1059", 1775, "high", rule="close", rtol=0.05, partly_rtol=0.1)
    assert level_score(lv, 1.02)[0] == 2 and level_score(lv, 0.93)[0] == 1 and level_score(lv, 0.8)[0] == 0
    assert level_score(None, None)[0] == 2
    assert decide("result", True, level=lv, factor=0.8)[0] == "not reproduced"
    assert decide("result", False, partly=True, level=lv, factor=1.0)[0] == "partly"
    assert decide("construction", True)[0] == "implemented as printed"
    with pytest.raises(ParameterError):
        decide("opinion", True)
    with pytest.raises(ParameterError):
        ThesisLevel("x", None, "", "", "", 1, "high", rule="order")
    with pytest.raises(ParameterError):
        ThesisLevel("x", 1.0, "", "", "", 1, "certain")


def test_a_typed_verdict_that_contradicts_the_test_is_rejected():
    row = make_row("Fig 4.5/4.6", computed="c", test="t", holds=True)
    fields = {**row.__dict__, "verdict": "not reproduced"}
    with pytest.raises(ParameterError):
        LedgerRow(**fields)
    assert LedgerRow(**row.__dict__) == row


def test_registry_levels_and_anchors():
    items = load_items()
    anchors = [anchor_of(it.id) for it in items]
    assert len(set(anchors)) == len(items)
    for it in items:
        names = [lv.name for lv in it.levels]
        assert len(names) == len(set(names)), it.id
        for lv in it.levels:
            assert lv.line > 0 and lv.ocr, (it.id, lv.name)


@pytest.mark.skipif(not OCR.exists(), reason=f"thesis OCR text not found at {OCR} (set RATTLE_THESIS_OCR)")
def test_every_thesis_level_sits_on_its_ocr_line():
    lines = OCR.read_text(errors="ignore").splitlines()
    for it in load_items():
        for lv in it.levels:
            assert lv.ocr in lines[lv.line - 1], f"{it.id} {lv.name}: {lv.ocr!r} not on OCR line {lv.line}"


# ------------------------------------------------------------------------------------------ notebooks
def _code_cells(nb):
    return [c for c in nb.cells if c.cell_type == "code" and "parameters" not in c.metadata.get("tags", [])]


def code_lines(path: Path) -> int:
    """Non-blank lines of the code cells, the parameters cell excluded."""
    nb = nbformat.read(path, as_version=4)
    return sum(1 for c in _code_cells(nb) for line in c.source.splitlines() if line.strip())


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_notebook_reads_as_narrative(path):
    nb = nbformat.read(path, as_version=4)
    assert code_lines(path) <= MAX_CODE_LINES
    for i, cell in enumerate(_code_cells(nb)):
        tags = set(cell.metadata.get("tags", []))
        src = cell.source
        assert "print(" not in src and "Markdown(" not in src, f"{path.stem} cell {i}: prose composed in code"
        if "ch.write()" in src or re.search(r"\brecord_\w+\(", src):
            assert tags & {"remove-cell", "remove-input"}, f"{path.stem} cell {i}: bookkeeping cell is shown"
        if not tags & {"remove-cell", "remove-input"}:
            long = [line for line in src.splitlines() if len(line) > MAX_SHOWN_LINE]
            assert not long, f"{path.stem} cell {i}: line over {MAX_SHOWN_LINE} characters: {long[0]}"


def test_every_ledger_item_has_one_label_in_one_notebook():
    labels: dict[str, list[str]] = {}
    for path in NOTEBOOKS:
        nb = nbformat.read(path, as_version=4)
        for cell in nb.cells:
            if cell.cell_type == "markdown":
                for label in re.findall(r"^\((zhao-[\w-]+)\)=$", cell.source, re.M):
                    labels.setdefault(label, []).append(path.stem)
    anchors = {anchor_of(it.id) for it in load_items()}
    assert set(labels) <= anchors, set(labels) - anchors
    assert anchors <= set(labels), f"items without a label in any chapter: {sorted(anchors - set(labels))}"
    assert all(len(v) == 1 for v in labels.values()), {k: v for k, v in labels.items() if len(v) > 1}


# ------------------------------------------------------------------------------------------ parameter page
TAG = re.compile(r"\[(T-ocr|T|P-v|P-m|R|A)\]")


def toml_entries() -> dict[str, tuple[str, set[str]]]:
    """Every ``key = value`` of the data file: dotted key (``pairs[2].loose``) -> (literal, source tags)."""
    out, path, counts = {}, "", {}
    for line in TOML.read_text().splitlines():
        s = line.strip()
        if m := re.match(r"^\[\[(\w+)\]\]$", s):
            counts[m.group(1)] = counts.get(m.group(1), -1) + 1
            path = f"{m.group(1)}[{counts[m.group(1)]}]"
        elif m := re.match(r"^\[([\w.]+)\]$", s):
            path = m.group(1)
        elif (m := re.match(r"^(\w+)\s*=\s*(.*?)\s*(#.*)?$", s)) and not s.startswith("#"):
            out[f"{path}.{m.group(1)}" if path else m.group(1)] = (m.group(2), set(TAG.findall(m.group(3) or "")))
    return out


def page_entries() -> dict[str, tuple[str, set[str]]]:
    """Every value cell of the page's tables: dotted key -> (literal, source tags); array rows expanded."""
    out = {}
    header = None
    for line in PAGE.read_text().splitlines():
        if not line.startswith("|"):
            header = None
            continue
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if header is None:
            header = cells
            continue
        if set(line) <= set("|-: ") or "key" not in header:
            continue
        key = cells[header.index("key")].strip("`")
        tags = set(TAG.findall(cells[header.index("source")]))
        if "value" in header:
            out[key] = (cells[header.index("value")].strip("`"), tags)
        else:
            first, last = header.index("key") + 1, header.index("unit")
            for i, cell in enumerate(cells[first:last]):
                out[key.replace("[]", f"[{i}]")] = (cell.strip("`"), tags)
    return out


def _value(literal: str):
    return tomllib.loads(f"v = {literal}")["v"]


def test_parameter_page_matches_the_data_file():
    data, page = toml_entries(), page_entries()
    ids = {"pairs": [f"pair {data.pop(f'pairs[{i}].id')[0]}" for i in range(5)],
           "synchronizers": [data.pop(f"synchronizers[{i}].name")[0].strip('"') for i in range(3)]}
    data = {k: v for k, v in data.items() if k not in ("schema_version", "name", "description")}
    for name, heads in ids.items():  # the array tables name their columns after the entries
        assert re.search(r"\| key \| " + r" \| ".join(map(re.escape, heads)) + r" \|", PAGE.read_text()), name
    assert set(page) == set(data), {"missing on the page": sorted(set(data) - set(page)),
                                    "not in the file": sorted(set(page) - set(data))}
    for key, (literal, _) in data.items():
        shown, _ = page[key]
        assert _value(shown) == _value(literal), f"{key}: page {shown}, file {literal}"
    # array rows show the union of the tags over their entries
    union: dict[str, set[str]] = {}
    for key, (_, tags) in data.items():
        union.setdefault(re.sub(r"\[\d+\]", "[]", key), set()).update(tags)
    for key, (_, shown_tags) in page.items():
        assert shown_tags == union[re.sub(r"\[\d+\]", "[]", key)], f"{key}: source tags differ"
    assert all(union.values()), [k for k, v in union.items() if not v]


def test_citations_of_the_data_file_point_at_sections_of_the_page():
    sections = {re.sub(r"[^a-z0-9]+", "-", h.lower()).strip("-")
                for h in re.findall(r"^## (.+)$", PAGE.read_text(), re.M)}
    cited = set(re.findall(r"book/parameters\.md#([\w-]+)", TOML.read_text()))
    assert cited and cited <= sections, cited - sections
    assert "dossier" not in TOML.read_text() and "shared/spec" not in TOML.read_text()


# ------------------------------------------------------------------------------------------ chapter studies
def test_chapter_two_studies():
    from rattle.components.excitation import EngineTorque
    from rattle.thesis import powertrain
    from rattle.transmission.load import load_transmission

    s = powertrain.engine_study(EngineTorque.thesis(), 721)
    assert s["pulses_per_revolution"] == 2 and math.isclose(s["torque_mean_Nm"], 150.0, rel_tol=1e-3)
    table, layout = powertrain.layout_table(load_transmission())
    assert layout["n_pairs"] == 5 and layout["unladen_per_speed"] == [4] and table.count("\n") == 6


def test_chapter_four_mesh_cases():
    from rattle.thesis import nt350

    cases = nt350.two_contact_ratios()
    assert cases["high"].ripple() < cases["low"].ripple()
    assert math.isclose(cases["low"].mean, 2.0e8, rel_tol=1e-9)
