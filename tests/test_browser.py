"""The built book, as an offline reader's browser shows it (headless Chromium, network off).

Needs the session fixture ``built_book`` (tests/conftest.py): a pathlib.Path to the
``_build/html`` directory of the whole book, built once per session.  Every page
listed in ``_toc.yml`` is loaded once in Chromium inside ``unshare --net`` (DOM
after JavaScript + a screenshot, see tools/browser.py); the tests below check that
result.  Screenshots are kept in ``<built_book>/../browser/`` for a look.

    .venv/bin/pytest -m browser tests/test_browser.py
"""

from __future__ import annotations

import base64
import dataclasses
import re
import sys
from concurrent.futures import ThreadPoolExecutor
from functools import cache
from pathlib import Path
from urllib.parse import unquote, urlsplit

import pytest
import yaml

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

from tools import browser  # noqa: E402

pytestmark = pytest.mark.browser

TOC = REPO / "_toc.yml"
WINDOW = (1024, 1280)  # screenshot size: modest, but the first screen of every page
BUDGET_MS = 5000  # virtual time for MathJax and the widget manager
MIN_GRAY_STD = 0.02  # std of the gray levels: a white page has 0, one word on white ~0.006, a short book page ~0.05
MIN_INK_FRACTION = 0.002  # share of pixels far from the background colour: one word ~0.0001, a short page ~0.008
SCHEME_RE = re.compile(r"^[a-zA-Z][a-zA-Z0-9+.-]*:")
# console messages that are JavaScript errors of the page
JS_ERROR_RE = re.compile(r"Uncaught|blocked by CORS policy|Refused to (load|execute)|ChunkLoadError")
# ... except these known, harmless ones (none: the thebe config script that sphinx-thebe used to declare
# twice per page is deduplicated by tools/sphinx_page_assets.py)
KNOWN_JS_ERRORS: tuple[re.Pattern[str], ...] = ()
# a Markdown table's separator row (| --- | :--: |): in the rendered text it means a table was not rendered
TABLE_SEPARATOR_RE = re.compile(r"^\s*\|?\s*:?-{3,}:?\s*(\|\s*:?-{3,}:?\s*)+\|?\s*$", re.M)
RAW_TABLE_TEXT_RE = re.compile(r"\|\s*:?-{3,}:?\s*\|")
WIDGET_STATE = "application/vnd.jupyter.widget-state+json"
WIDGET_VIEW = "application/vnd.jupyter.widget-view+json"


# ---------------------------------------------------------------- the pages of _toc.yml


def toc_docnames(toc_file: Path = TOC) -> list[str]:
    """Docnames (no suffix) of root + every ``file:`` entry in chapters/sections/parts, in order."""
    data = yaml.safe_load(toc_file.read_text())
    names: list[str] = []

    def add(name: str) -> None:
        name = re.sub(r"\.(md|ipynb|rst)$", "", str(name).strip().lstrip("./"))
        if name not in names:
            names.append(name)

    def walk(node) -> None:
        if isinstance(node, list):
            for item in node:
                walk(item)
        elif isinstance(node, dict):
            if "file" in node:
                add(node["file"])
            for key in ("parts", "chapters", "sections", "subtrees", "entries"):
                if key in node:
                    walk(node[key])

    add(data["root"])
    walk(data)
    return names


def _page_params():
    if not TOC.is_file():
        return [pytest.param("<no _toc.yml>", marks=pytest.mark.skip(reason=f"{TOC} does not exist"))]
    return toc_docnames()


PAGES = _page_params()


# ---------------------------------------------------------------- rendering, once per page


@dataclasses.dataclass
class Page:
    docname: str
    html_file: Path
    static: object | None = None  # BeautifulSoup of the file as built
    dom: object | None = None  # BeautifulSoup of the DOM after JavaScript ran
    dom_text: str = ""
    png: Path | None = None
    run: browser.PageRun | None = None
    error: str | None = None
    _visible: str | None = dataclasses.field(default=None, repr=False)

    def main(self, soup):
        """The page's own content (sphinx-book-theme's article), else <main>, else <body>."""
        return soup.select_one("article.bd-article") or soup.select_one("main") or soup.body or soup

    def visible_main_text(self) -> str:
        """:func:`_visible_text` of the rendered page's own content (computed once: the API page is large)."""
        if self._visible is None:
            self._visible = _visible_text(self.main(self.dom))
        return self._visible


def _soup(text: str):
    from bs4 import BeautifulSoup

    return BeautifulSoup(text, "html.parser")


@pytest.fixture(scope="session")
def chromium():
    """Chromium path; fails if it cannot be installed, skips if it cannot run without network."""
    try:
        exe = browser.ensure_chromium()
    except browser.NetworkIsolationUnavailable as exc:  # pragma: no cover - subclass, checked first
        pytest.skip(str(exc))
    except browser.BrowserUnavailable as exc:
        pytest.fail(f"headless Chromium unavailable: {exc}", pytrace=False)
    try:
        browser.netless_prefix()
    except browser.NetworkIsolationUnavailable as exc:
        pytest.skip(f"cannot run Chromium with the network off: {exc}")
    return exe


@pytest.fixture(scope="session")
def pages(built_book, chromium) -> dict[str, Page]:
    """Every _toc.yml page, loaded once in offline Chromium (2 at a time: the machine has 2 cores)."""
    html_dir = Path(built_book)
    shots = html_dir.parent / "browser"
    shots.mkdir(parents=True, exist_ok=True)
    names = toc_docnames() if TOC.is_file() else []

    def load(name: str) -> Page:
        page = Page(name, html_dir / f"{name}.html")
        if not page.html_file.is_file():
            page.error = f"{page.html_file} was not built"
            return page
        page.static = _soup(page.html_file.read_text(encoding="utf-8"))
        png = shots / (name.replace("/", "__") + ".png")
        try:
            dom, page.png, page.run = browser.render(
                page.html_file, png, window=WINDOW, budget_ms=BUDGET_MS, log_console=True, log_files=True
            )
        except browser.BrowserError as exc:
            page.error = str(exc)
            return page
        page.dom = _soup(dom)
        page.dom_text = dom
        return page

    with ThreadPoolExecutor(max_workers=2) as pool:
        return dict(zip(names, pool.map(load, names), strict=True))


@pytest.fixture
def page(pages, request) -> Page:
    p = pages[request.param]
    if p.error:
        pytest.fail(p.error, pytrace=False)
    return p


def _params():
    return pytest.mark.parametrize("page", PAGES, indirect=True)


# ---------------------------------------------------------------- helpers


def _local_target(page_file: Path, ref: str) -> tuple[Path, str] | None:
    """(file, fragment) a relative href/src points to, or None for external / same-page refs."""
    ref = ref.strip()
    if not ref or SCHEME_RE.match(ref) or ref.startswith("//"):
        return None
    parts = urlsplit(ref)
    if not parts.path:
        return page_file, unquote(parts.fragment)
    target = (page_file.parent / unquote(parts.path)).resolve()
    if ref.split("#")[0].split("?")[0].endswith("/") or target.is_dir():
        target = target / "index.html"
    return target, unquote(parts.fragment)


@cache
def _ids(html_file: Path) -> frozenset[str]:
    return _ids_of(_soup(html_file.read_text(encoding="utf-8", errors="replace")))


def _ids_of(soup) -> frozenset[str]:
    ids = {tag["id"] for tag in soup.find_all(id=True)}
    ids |= {tag["name"] for tag in soup.find_all("a", attrs={"name": True})}
    return frozenset(ids)


def _visible_text(node) -> str:
    """Text of a DOM subtree without code, scripts, styles and MathJax's own output."""
    import copy

    node = copy.copy(node)
    for tag in node.select(
        "script, style, pre, code, textarea, .highlight, .cell_input, mjx-container, mjx-assistive-mml, "
        "svg, .widget-subarea, .jupyter-widgets"
    ):
        tag.decompose()
    return node.get_text(" ")


# math markup in a source: $..$, $$..$$, \(..\), \[..\], \begin{...}; code is removed first
_SRC_MATH_RE = re.compile(r"\$\$.+?\$\$|(?<![\\$\w])\$(?=\S)[^$\n]+?(?<=\S)\$(?!\w)|\\\(|\\\[|\\begin\{", re.S)
_CODE_RE = re.compile(r"^(```|~~~).*?^\1[^\n]*$|`[^`\n]+`", re.S | re.M)
# delimiters MathJax would have consumed: left in the rendered text, the formula is raw
_RAW_MATH_RE = re.compile(r"\\\(|\\\)|\\\[|\\\]|\$\$|(?<![\\$\w])\$(?=[^\s$])[^$\n]{1,200}?(?<=[^\s$])\$(?!\w)")


def _source_file(docname: str) -> Path | None:
    for suffix in (".md", ".ipynb", ".rst"):
        if (REPO / f"{docname}{suffix}").is_file():
            return REPO / f"{docname}{suffix}"
    return None


def source_has_math(docname: str) -> bool:
    """Does the page's source contain math (markdown text, or a notebook's text/latex output)?"""
    src = _source_file(docname)
    if src is None:
        return False
    if src.suffix == ".ipynb":
        import json

        nb = json.loads(src.read_text(encoding="utf-8"))
        texts = []
        for cell in nb.get("cells", []):
            if cell.get("cell_type") == "markdown":
                texts.append("".join(cell.get("source", "")))
            for out in cell.get("outputs", []) or []:
                if "text/latex" in (out.get("data") or {}):
                    return True
        text = "\n".join(texts)
    else:
        text = src.read_text(encoding="utf-8")
    return bool(_SRC_MATH_RE.search(_CODE_RE.sub(" ", text)))


def _image_bytes(page: Page, src: str) -> tuple[str, bytes]:
    if src.startswith("data:"):
        head, _, data = src.partition(",")
        raw = base64.b64decode(data) if head.endswith(";base64") else unquote(data).encode()
        return "inline " + head[:40], raw
    target = _local_target(page.html_file, src)
    assert target is not None, f"<img src={src!r}> is not a local file: an offline reader gets no image"
    path = target[0]
    assert path.is_file(), f"<img src={src!r}>: {path} does not exist"
    return str(path), path.read_bytes()


def _check_image(name: str, raw: bytes) -> None:
    import io

    assert raw, f"{name}: empty image"
    if raw.startswith(b"\x89PNG\r\n\x1a\n"):
        import matplotlib.image as mpimg

        arr = mpimg.imread(io.BytesIO(raw), format="png")
        assert arr.ndim in (2, 3) and arr.shape[0] > 0 and arr.shape[1] > 0, f"{name}: bad PNG {arr.shape}"
    elif raw.lstrip()[:5] in (b"<?xml", b"<svg ", b"<svg>", b"<!DOC") or b"<svg" in raw[:2048]:
        import xml.etree.ElementTree as ET

        root = ET.fromstring(raw)
        assert root.tag.rsplit("}", 1)[-1] == "svg", f"{name}: root element is <{root.tag}>, not <svg>"
    elif raw[:3] == b"\xff\xd8\xff" or raw[:6] in (b"GIF87a", b"GIF89a"):
        pass  # JPEG / GIF: valid signature is all we check
    else:
        pytest.fail(f"{name}: neither PNG nor SVG (starts with {raw[:16]!r})", pytrace=False)


# ---------------------------------------------------------------- tests, per page


@_params()
def test_page_loads_with_its_title(page: Page):
    assert page.dom_text.strip(), "empty DOM dump"
    h1 = page.main(page.static).find("h1")
    assert h1 is not None, f"{page.html_file} has no <h1> in its content"
    title = " ".join(h1.get_text(" ").replace("#", " ").split())
    assert title, "empty <h1>"
    dom_h1 = [" ".join(t.get_text(" ").replace("#", " ").split()) for t in page.main(page.dom).find_all("h1")]
    assert dom_h1, "no <h1> in the DOM after JavaScript ran"
    # MathJax may rewrite math inside a heading; compare the plain words
    words = re.sub(r"\W+", " ", title).split()[:6]
    assert any(all(w in t for w in words) for t in dom_h1), f"<h1> {title!r} not in the rendered page: {dom_h1}"


@_params()
def test_images_exist_and_are_valid(page: Page):
    imgs = page.main(page.dom).find_all("img")
    for img in imgs:
        src = img.get("src", "")
        assert src, f"<img> without src: {img}"
        if src.startswith("blob:"):
            # drawn by the ipywidgets manager from saved widget state (an Image widget's bytes or an
            # Output widget's PNG): the image must be embedded in the page's widget state (so it shows offline)
            state = page.html_file.read_text(encoding="utf-8")
            embedded = '"ImageModel"' in state or '"image/png"' in state
            assert "application/vnd.jupyter.widget-state+json" in state and embedded, (
                f"<img src={src!r}> is a blob but the page embeds no widget image"
            )
            continue
        name, raw = _image_bytes(page, src)
        _check_image(name, raw)


@_params()
def test_math_is_typeset(page: Page):
    main = page.main(page.dom)
    static_math = page.main(page.static).select(".math")
    has_math = bool(static_math) or source_has_math(page.docname)
    containers = main.find_all("mjx-container")
    if has_math:
        assert containers, (
            f"the source has math but MathJax typeset nothing ({len(static_math)} math elements in the HTML): "
            "is mathjax_path vendored and loadable offline?"
        )
        untypeset = [el for el in main.select(".math") if el.find("mjx-container") is None]
        assert not untypeset, f"{len(untypeset)} math elements not typeset, e.g. {untypeset[0].get_text()[:80]!r}"
        errors = main.select("mjx-merror, [data-mjx-error]")
        assert not errors, f"MathJax errors: {[e.get('data-mjx-error') or e.get_text()[:80] for e in errors]}"
    raw = _RAW_MATH_RE.findall(page.visible_main_text())
    assert not raw, f"raw math delimiters left in the rendered text: {raw[:5]}"


@_params()
def test_page_is_not_blank(page: Page):
    import matplotlib.image as mpimg
    import numpy as np

    assert page.png is not None and page.png.is_file(), "no screenshot"
    img = mpimg.imread(page.png)
    assert img.shape[0] >= WINDOW[1] // 2 and img.shape[1] >= WINDOW[0] // 2, f"screenshot is {img.shape}"
    gray = img[..., :3].mean(axis=2) if img.ndim == 3 else img
    std = float(gray.std())
    background = float(np.median(gray))
    ink = float((np.abs(gray - background) > 0.25).mean())
    assert std > MIN_GRAY_STD and ink > MIN_INK_FRACTION, (
        f"screenshot {page.png} looks blank: gray std {std:.4f} (min {MIN_GRAY_STD}), "
        f"ink fraction {ink:.4f} (min {MIN_INK_FRACTION})"
    )


@_params()
def test_internal_links_resolve(page: Page):
    bad = []
    own_ids = _ids_of(page.static)  # the page's own anchors, from the soup already parsed
    refs = [("a", a.get("href")) for a in page.static.find_all("a", href=True)]
    refs += [("link", t.get("href")) for t in page.static.find_all("link", href=True)]
    refs += [(t.name, t.get("src")) for t in page.static.find_all(["script", "img", "iframe", "source"], src=True)]
    for tag, ref in refs:
        target = _local_target(page.html_file, ref)
        if target is None:
            continue
        path, fragment = target
        if not path.is_file():
            bad.append(f"<{tag}> {ref!r} -> {path} (missing)")
        elif fragment and path.suffix == ".html" and fragment not in (
                own_ids if path in (page.html_file, page.html_file.resolve()) else _ids(path)):
            bad.append(f"<{tag}> {ref!r} -> no id {fragment!r} in {path.name}")
    assert not bad, f"{len(bad)} broken relative references:\n  " + "\n  ".join(bad[:20])


@_params()
def test_everything_loaded_is_local_and_exists(page: Page):
    """Offline, the page may only use local files, and every file it asks for must be there."""
    missing = [str(p) for p in page.run.loaded_files if not p.exists()]
    assert not missing, f"the page requested files that do not exist: {missing[:10]}"
    remote = []
    for tag, attr in (("script", "src"), ("img", "src"), ("iframe", "src"), ("link", "href")):
        for el in page.dom.find_all(tag, attrs={attr: True}):
            if tag == "link" and not set(el.get("rel") or []) & {"stylesheet", "preload", "modulepreload", "icon"}:
                continue
            if re.match(r"^(https?:)?//", el[attr]):
                remote.append(f"<{tag} {attr}={el[attr]!r}>")
    assert not remote, f"remote assets (not available offline): {remote[:10]}"


@_params()
def test_no_javascript_errors(page: Page):
    errors = [
        msg for msg in page.run.console if JS_ERROR_RE.search(msg) and not any(k.search(msg) for k in KNOWN_JS_ERRORS)
    ]
    assert not errors, f"{len(errors)} JavaScript errors in the console:\n  " + "\n  ".join(errors[:10])


@_params()
def test_widgets_are_rendered(page: Page):
    import json

    states = page.static.find_all("script", type=WIDGET_STATE)
    if not states:
        pytest.skip("no ipywidgets state on this page")
    models = {}
    for s in states:
        models.update(json.loads(s.string or "{}").get("state", {}))
    views = page.static.find_all("script", type=WIDGET_VIEW)
    view_ids = [json.loads(v.string or "{}").get("model_id") for v in views]
    view_ids = [m for m in view_ids if m in models]
    assert view_ids, "widget state embedded but no widget-view script refers to it"

    dom = page.dom
    widgets = dom.select(".jupyter-widgets")
    assert widgets, "no .jupyter-widgets element: the widget manager (require.js + embed-amd.js) did not run"
    rendered = [
        v
        for v in dom.find_all("script", type=WIDGET_VIEW)
        if (prev := v.find_previous_sibling()) is not None
        and "widget-subarea" in (prev.get("class") or [])
        and prev.find(class_="jupyter-widgets") is not None
    ]
    assert len(rendered) >= len(view_ids), f"{len(rendered)} of {len(view_ids)} widget views rendered"
    if any(m.get("model_name", "").endswith("SliderModel") for m in models.values()):
        assert dom.select(".widget-slider"), "state has a slider model but no .widget-slider was rendered"
    # (".jupyter-widgets-disconnected" is normal: a static page has no kernel)
    errors = dom.select(".jupyter-widgets-error-widget")
    assert not errors, f"{len(errors)} widgets rendered as ErrorWidgetView: {[e.get_text()[:120] for e in errors]}"


def emitted_tables(stage: Path, docname: str) -> int:
    """Markdown tables the staged page emits: in markdown text, and in a notebook's Markdown outputs."""
    import json

    for suffix in (".md", ".ipynb"):
        src = stage / f"{docname}{suffix}"
        if src.is_file():
            break
    else:
        return 0
    if src.suffix == ".md":
        return len(TABLE_SEPARATOR_RE.findall(_CODE_RE.sub(" ", src.read_text(encoding="utf-8"))))
    n = 0
    for cell in json.loads(src.read_text(encoding="utf-8")).get("cells", []):
        if cell.get("cell_type") == "markdown":
            n += len(TABLE_SEPARATOR_RE.findall(_CODE_RE.sub(" ", "".join(cell.get("source", "")))))
        for out in cell.get("outputs", []) or []:
            md = (out.get("data") or {}).get("text/markdown")
            if md:
                n += len(TABLE_SEPARATOR_RE.findall("".join(md) if isinstance(md, list) else md))
    return n


@_params()
def test_tables_are_rendered(page: Page, built_book):
    """Every Markdown table the page emits is an HTML table; no raw `| --- |` text is left."""
    stage = Path(built_book).parent / "stage"
    main = page.main(page.dom)
    n_html = len(main.select("table"))
    n_src = emitted_tables(stage, page.docname)
    assert n_html >= n_src, f"{page.docname}: {n_src} Markdown tables emitted, {n_html} <table> elements rendered"
    raw = RAW_TABLE_TEXT_RE.findall(page.visible_main_text())
    assert not raw, f"{page.docname}: raw table markup in the rendered text: {raw[:3]}"
