"""Sphinx extension of the book build: cross-references of the API page resolved the way a reader means them.

The package's numpy-style docstrings name other objects by their short name (``:func:`explore```,
``:class:`Solution```) or by their public path (``rattle.ContactEvent``, re-exported by ``rattle/__init__``),
and napoleon turns type fields such as ``array of shape (n, 2)`` or ``{"equilibrium", "windup"}`` into
``py:class`` references.  Sphinx resolves a reference only by its exact documented path, so every one of
these would be a nitpick warning (and the build treats warnings as errors).

On a missing ``py`` reference this handler

1. looks the target up by its last dotted component among the objects the API page documents and links it
   when exactly one object of a compatible kind has that name (several: the one in the module the
   reference comes from, else the first in module order);
2. for a ``py:class`` target that is not a Python name at all (a shape, a literal, a number: napoleon's
   parse of a type field) renders it as plain text;
3. otherwise leaves it to Sphinx, which warns: a genuinely broken reference still fails the build.
"""

from __future__ import annotations

import re
from typing import Any

from docutils import nodes

_NAME = re.compile(r"^~?[A-Za-z_][A-Za-z0-9_.]*$")
#: Object types a role may point at, by role.
_COMPATIBLE = {
    "class": {"class", "exception", "data", "attribute"},
    "exc": {"exception", "class"},
    "func": {"function", "method", "class", "staticmethod", "classmethod"},
    "meth": {"method", "function", "property", "classmethod", "staticmethod", "attribute"},
    "attr": {"attribute", "property", "data"},
    "data": {"data", "attribute"},
    "const": {"data", "attribute"},
    "obj": None,
    "mod": {"module"},
}
#: Words of napoleon-parsed type fields that are prose, not names (``float or None``, ``array of shape``).
_PROSE = {"of", "or", "and", "shape", "optional", "default", "callable", "array_like", "array-like", "sequence",
          "n", "mapping", "iterable", "length", "same", "as", "like", "scalar", "number", "the", "one", "each"}


def _resolve(app: Any, env: Any, node: Any, contnode: Any) -> Any:
    if node.get("refdomain") != "py":
        return None
    role, target = node.get("reftype"), str(node.get("reftarget", ""))
    if not _NAME.match(target) or target.lower() in _PROSE:
        if role == "class":
            return nodes.Text(contnode.astext())
        return None
    domain = env.get_domain("py")
    short = target.lstrip("~").split(".")[-1]
    kinds = _COMPATIBLE.get(role)
    tail = target.lstrip("~").split(".")
    candidates = []
    for name, obj in domain.objects.items():
        if name.split(".")[-1] != short or (kinds is not None and obj.objtype not in kinds):
            continue
        parts = name.split(".")
        if len(tail) > 1 and parts[-len(tail) + 1:] != tail[1:] and tail[0] not in ("rattle",):
            continue  # a dotted target such as Report.row must match its class too
        candidates.append((name, obj))
    if not candidates:
        if role == "class" and "." not in target and target[:1].islower():
            return nodes.Text(contnode.astext())  # a parameter name in a type field (``t_a``, ``region``)
        return None
    here = node.get("py:module") or ""
    candidates.sort(key=lambda c: (not c[0].startswith(here + ".") if here else True, c[0].count("."), c[0]))
    name, obj = candidates[0]
    from sphinx.util.nodes import make_refnode

    return make_refnode(app.builder, node["refdoc"], obj.docname, obj.node_id, contnode, name)


def setup(app: Any) -> dict[str, Any]:
    app.connect("missing-reference", _resolve, priority=900)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
