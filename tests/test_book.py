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
    """Every chapter notebook is a page; ``app/`` holds the dashboard (``make app``), not a page."""
    tracked = subprocess.run(["git", "ls-files", "*.ipynb"], cwd=REPO, capture_output=True, text=True).stdout.split()
    tracked = [t for t in tracked if not t.startswith("app/")]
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


#: What must never reach a built page: an absolute path of the build machine, or an object's repr.
LEAKS = {
    "absolute path": re.compile(r"(?<![\w.:/])/(?:work|home|tmp|root|Users|private|var/folders)/[\w.+-]+"),
    "object repr": re.compile(r"&lt;[\w.]+ object at 0x[0-9a-f]+&gt;|<[\w.]+ object at 0x[0-9a-f]+>"),
}


def _page_text(html: str) -> str:
    """The page's visible text and attributes, without its scripts (MathJax, require.js configuration)."""
    return re.sub(r"<script\b.*?</script>", "", html, flags=re.S)


@pytest.mark.parametrize("page", toc_files())
def test_pages_leak_no_paths_or_reprs(built_book, page):
    text = _page_text((built_book / f"{page}.html").read_text())
    for what, pattern in LEAKS.items():
        found = sorted(set(pattern.findall(text)))
        assert not found, f"{page}: {what} in the built page: {found[:5]}"


def test_leak_patterns_catch_what_they_should():
    assert LEAKS["absolute path"].search("<pre>saved to /work/main/_build/x.png</pre>")
    assert LEAKS["absolute path"].search("'/tmp/rk-abc/k'")
    assert not LEAKS["absolute path"].search('<a href="https://example.org/work/x">')
    assert not LEAKS["absolute path"].search('src="../_static/work/x.png"')
    assert LEAKS["object repr"].search("&lt;rattle.models.pair.RattlePair object at 0x7f00&gt;")


@pytest.mark.parametrize("name", toc_notebooks())
def test_chapter_opens_with_its_results_box(built_book, book_results, name):
    """Every chapter that computes ledger rows shows them in a box under its title (generated at staging)."""
    from rattle.thesis.ledger import read_notebook_rows

    rows = read_notebook_rows(book_results / name.split("/")[-1])
    if not rows:
        pytest.skip(f"{name} computes no ledger rows")
    text = (built_book / f"{name}.html").read_text()
    body = text[text.index("<article"):]  # the page itself (the print table of contents above has an <h2>)
    assert "Ours vs Zhao (2002)" in body, f"{name}: no results box"
    assert "<h2" not in body or body.index("Ours vs Zhao (2002)") < body.index("<h2"), \
        f"{name}: the results box is not above the first section"


def test_api_page_documents_the_public_names(built_book):
    import rattle

    text = (built_book / "book" / "api.html").read_text()
    objects = {n: getattr(rattle, n) for n in rattle.__all__}
    documented = [f"{o.__module__}.{o.__qualname__}" for o in objects.values() if hasattr(o, "__qualname__")]
    missing = [name for name in documented if f'id="{name}"' not in text]
    assert len(documented) > 30 and not missing, f"public names without an entry on the API page: {missing}"
    for name in ("rattle.solvers.pair_methods.solve", "rattle.transmission.load.load_transmission",
                 "rattle.analysis.indices.e1"):
        assert f'id="{name}"' in text, f"the API page has no entry {name}"
