"""Sphinx extension of the book build: each script of a page is included once.

sphinx-thebe registers its inline configuration script (``const THEBE_JS_URL = ...``) once per read
phase; in a Jupyter Book 1 build the read phase runs twice, so every page declared the constants twice and
the browser logged ``SyntaxError: Identifier 'THEBE_JS_URL' has already been declared``.  This handler
drops repeated script entries (same source and same body) from every page's context.
"""

from __future__ import annotations

from typing import Any


def _dedupe_scripts(app: Any, pagename: str, templatename: str, context: dict, doctree: Any) -> None:
    scripts = context.get("script_files")
    if not scripts:
        return
    seen, kept = set(), []
    for js in scripts:
        # an inline script is registered once with filename None and once with "" (before and after the
        # builder exists), so Sphinx's own check sees two different assets: compare the file name as text
        name = getattr(js, "filename", js) or ""
        key = (str(name), repr(sorted(getattr(js, "attributes", {}).items())))
        if key not in seen:
            seen.add(key)
            kept.append(js)
    context["script_files"] = kept


def setup(app: Any) -> dict[str, Any]:
    app.connect("html-page-context", _dedupe_scripts, priority=900)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
