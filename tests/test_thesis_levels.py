"""The thesis-level readings (rattle/data/thesis_levels.toml) are well formed and sit on their OCR lines."""

from __future__ import annotations

import tomllib
from collections import Counter
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
LEVELS = tomllib.loads((REPO / "rattle" / "data" / "thesis_levels.toml").read_text(encoding="utf-8"))["level"]
ITEMS = {i["id"] for i in tomllib.loads((REPO / "rattle" / "data" / "ledger_items.toml").read_text())["item"]}
OCR = REPO.parent / "shared" / "thesis" / "zhao2002.txt"
KINDS = {"printed": ("value",), "tick": ("value",), "axis": ("lo", "hi"), "claim": ("text",)}


def test_every_reading_is_well_formed_and_every_item_has_one():
    keys = Counter((lv["item"], lv["key"]) for lv in LEVELS)
    assert [k for k, n in keys.items() if n > 1] == []
    for lv in LEVELS:
        assert lv["item"] in ITEMS, lv["item"]
        assert lv["kind"] in KINDS, lv
        assert all(f in lv for f in KINDS[lv["kind"]]), lv
        assert lv["confidence"] in ("high", "medium", "low") and len(lv["ocr_text"]) <= 80
    assert {lv["item"] for lv in LEVELS} == ITEMS


@pytest.mark.skipif(not OCR.is_file(), reason="the thesis OCR text is not part of the repository")
def test_every_reading_sits_on_its_ocr_line():
    lines = OCR.read_text(encoding="utf-8", errors="replace").splitlines()
    bad = [f"{lv['item']}:{lv['key']} line {lv['ocr_line']}" for lv in LEVELS
           if not (1 <= lv["ocr_line"] <= len(lines) and lv["ocr_text"] in lines[lv["ocr_line"] - 1])]
    assert bad == []
