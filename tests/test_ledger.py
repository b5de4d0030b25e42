"""The reproduction ledger: registry, verdict helpers and page rendering."""

import json

import pytest

from rattle.errors import ParameterError
from rattle.thesis.ledger import LedgerRow, load_items, render_page, verdict_claim, verdict_close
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


def test_page_from_report_rows(tmp_path):
    rep = Report("nb", tmp_path / "nb")
    rep.row("Fig 2.2", "computed it", "two pulses", "2 pulses", verdict_claim(True, "two maxima"))
    rep.row("Table 2.1", "ratios", "1.1", "1.0", verdict_close(1.0, 1.1, rtol=0.05, partly_rtol=0.2))
    rep.write()
    page = render_page(tmp_path)
    assert "31 thesis items; 2 with computed rows (1 reproduced, 1 partly); 29 not built yet" in page
    assert "| Fig 2.2 | computed it | two pulses | 2 pulses | **reproduced** |" in page
    assert "- **Table 2.1** (partly) [nb]: relative difference 9.09%" in page
    assert page.count("*not built yet*") == 29


def test_unknown_row_id_is_rejected(tmp_path):
    (tmp_path / "nb").mkdir()
    row = {"id": "Fig 9.9", "computed": "", "thesis": "", "ours": "", "verdict": "shown", "reason": "", "notebook": ""}
    (tmp_path / "nb" / "ledger.json").write_text(json.dumps([row]))
    with pytest.raises(ParameterError) as err:
        render_page(tmp_path)
    assert "Fig 9.9" in str(err.value)
