"""The book builds from the committed sources with zero warnings and holds every page of _toc.yml."""

from __future__ import annotations

import json
import re
import subprocess

import nbformat
import pytest

from tools.book import REPO, toc_files, toc_notebooks

pytestmark = pytest.mark.book


def test_build_has_no_warnings(book_build):
    log = (book_build / "sphinx.log").read_text()
    assert "build succeeded" in log, log[-3000:]
    warnings = [ln for ln in log.splitlines() if "WARNING" in ln and "IPKernelApp" not in ln]
    assert warnings == []
    assert json.loads((book_build / "build.json").read_text())["warnings"] == 0


@pytest.mark.parametrize("page", toc_files())
def test_every_toc_page_is_built(built_book, page):
    html = built_book / f"{page}.html"
    assert html.exists(), f"{page} missing from the build"
    text = html.read_text()
    if (REPO / f"{page}.ipynb").exists():
        images = re.findall(r'<img[^>]+src="([^"]+\.png)"', text)
        assert images, f"{page}: executed notebook has no figure"
        for src in images:
            assert (html.parent / src).resolve().exists(), f"{page}: image {src} missing"
        assert "output traceback" not in text and "Traceback (most recent call last)" not in text


def test_index_redirects_to_intro(built_book):
    assert "book/intro.html" in (built_book / "index.html").read_text()


def test_ledger_lists_every_thesis_item(built_book, book_results):
    from rattle.thesis.ledger import load_items, read_rows

    text = (built_book / "book" / "ledger.html").read_text()
    for item in load_items():
        assert item.id.replace("&", "&amp;") in text, f"ledger page lacks {item.id}"
    rows = read_rows(book_results)
    assert rows, "no notebook wrote ledger rows"
    assert "not built yet" in text or len({r.id for r in rows}) == len(load_items())


@pytest.mark.parametrize("name", toc_notebooks())
def test_notebook_committed_without_outputs(name):
    nb = nbformat.read(REPO / f"{name}.ipynb", as_version=4)
    dirty = [i for i, c in enumerate(nb.cells) if c.cell_type == "code" and (c.outputs or c.execution_count)]
    assert dirty == [], f"{name}.ipynb: cells {dirty} have outputs; strip them (the build executes notebooks)"
    assert "widgets" not in nb.metadata, f"{name}.ipynb carries saved widget state"


@pytest.mark.parametrize("name", toc_notebooks())
def test_notebook_has_parameters_cell_with_ci_setting(name):
    nb = nbformat.read(REPO / f"{name}.ipynb", as_version=4)
    params = [c for c in nb.cells if "parameters" in c.metadata.get("tags", [])]
    assert len(params) == 1, f"{name}: exactly one cell tagged 'parameters' expected"
    src = params[0].source
    assert re.search(r"^mode\s*=\s*\"full\"", src, re.M), "parameters cell must default to mode = \"full\""
    assert "\"ci\"" in src and re.search(r"^output_dir\s*=", src, re.M)


def test_notebooks_tracked_by_git_are_in_toc():
    tracked = subprocess.run(["git", "ls-files", "*.ipynb"], cwd=REPO, capture_output=True, text=True).stdout.split()
    in_toc = {f"{n}.ipynb" for n in toc_notebooks()}
    assert set(tracked) <= in_toc, f"notebooks outside _toc.yml: {set(tracked) - in_toc}"


def test_ledger_links_reach_the_chapter_sections(built_book):
    """Every ledger row links to the labelled section of the chapter that computes it (``zhao-...`` ids)."""
    ledger = built_book / "book" / "ledger.html"
    links = re.findall(r'href="([^"#]+)#(zhao-[\w-]+)"', ledger.read_text())
    assert links, "the ledger page has no links to chapter sections"
    for page, anchor in links:
        target = (ledger.parent / page).resolve()
        assert target.exists(), f"{page} missing"
        assert f'id="{anchor}"' in target.read_text(), f"{page} has no element with id {anchor}"


def test_parameter_page_is_built(built_book):
    text = (built_book / "book" / "parameters.html").read_text()
    for section in ("engine-excitation", "clutch-damper", "shafts-and-stations", "gear-pairs-and-meshes",
                    "synchronisers", "driveline-and-vehicle", "damping"):
        assert f'id="{section}"' in text, f"parameters page lacks section {section}"
