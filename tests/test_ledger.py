"""The reproduction ledger: registry, verdict helpers and page rendering."""

import json

import pytest

from rattle.errors import ParameterError
from rattle.thesis.ledger import (
    VERDICTS,
    LedgerRow,
    load_items,
    make_row,
    render_page,
    summary_counts,
    verdict_claim,
    verdict_close,
)
from rattle.thesis.report import Report


def test_registry_covers_every_figures_md_item():
    ids = [it.id for it in load_items()]
    assert len(ids) == len(set(ids)) == 31
    for must in ("Fig 2.2", "Table 2.1", "eqs 3.30-3.43", "Fig 4.15-4.18", "Fig 5.6-5.10"):
        assert must in ids


def test_verdict_helpers():
    assert verdict_close(1.10, 1.1059, rtol=0.01)[0] == "reproduced"
    assert verdict_close(1.05, 1.1059, rtol=0.01, partly_rtol=0.1)[0] == "partly"
    assert verdict_close(2.0, 1.1059, rtol=0.01, partly_rtol=0.1)[0] == "not reproduced"
    assert verdict_claim(True, "x")[0] == "reproduced"
    assert verdict_claim(False, "x", partly=True)[0] == "partly"
    with pytest.raises(ParameterError):
        verdict_close(1.0, 0.0, rtol=0.1)
    with pytest.raises(ParameterError):
        LedgerRow("Fig 2.2", "c", "t", "o", verdict="great")


def _page(tmp_path):
    rep = Report("nb", tmp_path / "nb")
    rep.add_row(make_row("Fig 2.2", computed="computed it", test="two maxima", holds=True, ours=0.267))
    rep.add_row(make_row("Table 2.1", computed="ratios", test="ratio > 1", holds=False, partly=True, ours=1.0))
    rep.add_row(make_row("Table 2.1", computed="timing", test="faster", holds=True, level="time"))
    rep.add_row(make_row("Fig 2.1", computed="schematic", test="drawn", holds=True))
    rep.write()
    return render_page(tmp_path)


def test_page_from_report_rows(tmp_path):
    page = _page(tmp_path)
    assert ("31 thesis items: 1 partly, 1 implemented as printed, 1 shown, 28 not built yet" in page)
    assert "**Rows:** 4 computed rows: 1 reproduced, 1 partly, 1 implemented as printed, 1 shown." in page
    assert ("| {ref}`Fig 2.2 <zhao-fig-2-2>` | 0.25 (l. 927, high) | 0.267 | 1.07 | "
            "**implemented as printed** |") in page
    assert "| 1.1059 (l. 1775, high) | 1 | 0.904 | **partly** |" in page
    assert ("- **Table 2.1** (partly) [nb]: claim: Ratios 1.1059, 1.0980, 1.1112, 1.1007, 1.0959: decoupled about "
            "10 % higher for every speed; hours of computing become minutes; computed: ratios; test: ratio > 1. "
            "Verdict: test partly passed; factor 0.904 within 10% of 1 only.") in page
    assert page.count("*not built yet*") == 28


def test_summary_counts_add_up(tmp_path):
    _page(tmp_path)
    from rattle.thesis.ledger import read_rows

    items, rows = load_items(), read_rows(tmp_path)
    per_item, per_row = summary_counts(items, rows)
    assert sum(per_item.values()) == len(items) and sum(per_row.values()) == len(rows)
    assert set(per_row) == set(VERDICTS)
    # an item takes the weakest of its result rows: Table 2.1 has one partly and one reproduced row
    assert per_item["partly"] == 1 and per_row["reproduced"] == 1


def test_legacy_rows_render(tmp_path):
    rep = Report("nb", tmp_path / "nb")
    rep.row("Fig 2.2", "computed it", "two pulses", "2 pulses", verdict_claim(True, "two maxima"))
    rep.write()
    page = render_page(tmp_path)
    assert "| {ref}`Fig 2.2 <zhao-fig-2-2>`" not in page  # no anchor recorded by a legacy row
    assert "| Fig 2.2 |" in page and "**reproduced**" in page


def test_unknown_row_id_is_rejected(tmp_path):
    (tmp_path / "nb").mkdir()
    row = {"id": "Fig 9.9", "computed": "", "thesis": "", "ours": "", "verdict": "shown", "reason": "", "notebook": ""}
    (tmp_path / "nb" / "ledger.json").write_text(json.dumps([row]))
    with pytest.raises(ParameterError) as err:
        render_page(tmp_path)
    assert "Fig 9.9" in str(err.value)


def test_typed_verdict_in_json_is_rejected(tmp_path):
    row = make_row("Fig 4.5/4.6", computed="c", test="t", holds=False)
    data = {**row.__dict__, "verdict": "reproduced"}
    (tmp_path / "nb").mkdir()
    (tmp_path / "nb" / "ledger.json").write_text(json.dumps([data]))
    with pytest.raises(ParameterError):
        render_page(tmp_path)


def test_chapter_box_lists_results_and_counts_the_rest(tmp_path):
    from rattle.thesis.ledger import read_notebook_rows, render_chapter_box, render_summary

    _page(tmp_path)
    rows = read_notebook_rows(tmp_path / "nb")
    box = render_chapter_box(rows)
    assert box.startswith(":::{admonition} Ours vs Zhao (2002): 1 reproduced, 1 partly, 1 implemented as printed, "
                          "1 shown")
    # the two result rows of Table 2.1 are listed, the as-printed Fig 2.2 and the schematic only counted
    assert box.count("{ref}`Table 2.1 <zhao-table-2-1>`") == 2 and "Fig 2.2 <" not in box
    assert "2 further row(s)" in box and box.rstrip().endswith(":::")
    assert render_chapter_box([]) == ""
    assert read_notebook_rows(tmp_path / "absent") == []
    summary = render_summary(tmp_path, ("Table 2.1",))
    assert "Of the 31 thesis items, 1 partly, 1 implemented as printed, 1 shown, 28 not built yet" in summary
    assert "over the 4 computed rows: 1 reproduced, 1 partly, 1 implemented as printed, 1 shown." in summary
    assert summary.count("| {ref}`Table 2.1") == 2
