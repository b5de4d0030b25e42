"""The package's layers, enforced on the source: imports go down the layer order, no cycles, no private names.

Layer order, lowest first (a module may import only from its own layer or lower ones)::

    base         conventions, errors, _validate, _docs, _jit, perturb,  units, signs, exceptions, checks, docstring
                 solution                                            fragments, the optional compiler, result type
    components   excitation, clutch, mesh, contact, drives           physics laws and drive signals
    transmission transmission (+ data/)                              the validated gearbox description
    models       baseline, pair, full                                equations of motion, no integration
    solvers      solve, ode, exact, fet                              integrate a model
    simulation   baseline, full, decoupled                           the model pipelines (baseline -> rattle pairs)
    analysis     indices, impacts, modes, sweep, explorer, ...       what the results mean
    viz          figure functions                                    matplotlib lives here and above
    thesis       the reproduction: studies, ledger, chapter helpers  the core never imports it
    cli          the command line (python -m rattle)                 the package's own application

``rattle/__init__.py`` (the public API) may import anything.  The test reads the source with ``ast``: it
fails on an import against the order, on an import cycle between modules, and on a private name (leading
underscore) imported from another module (tests excepted).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "rattle"

#: (layer, module prefixes relative to ``rattle.``), lowest first.
LAYERS: list[tuple[str, tuple[str, ...]]] = [
    ("base", ("_version", "_docs", "_jit", "conventions", "errors", "_validate", "perturb", "solution")),
    ("components", ("components",)),
    ("transmission", ("transmission",)),
    ("models", ("models",)),
    ("solvers", ("solvers",)),
    ("simulation", ("simulation",)),
    ("analysis", ("analysis",)),
    ("viz", ("viz",)),
    ("thesis", ("thesis",)),
    ("cli", ("cli", "__main__")),
]


def module_name(path: Path) -> str:
    rel = path.relative_to(PACKAGE.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def layer_of(module: str) -> int | None:
    """Index of the layer of ``rattle.<...>`` (None for the package itself)."""
    if module == "rattle":
        return None
    sub = module.removeprefix("rattle.")
    for i, (_, prefixes) in enumerate(LAYERS):
        if any(sub == p or sub.startswith(p + ".") for p in prefixes):
            return i
    raise AssertionError(f"module {module} is in no layer: add it to LAYERS in {__file__}")


def modules() -> dict[str, Path]:
    return {module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def imports_of(path: Path, module: str) -> list[tuple[str, list[str], int]]:
    """(imported rattle module, names taken, line) for every import of a rattle module in ``path``."""
    tree = ast.parse(path.read_text(), filename=str(path))
    out = []
    pkg = module if path.name == "__init__.py" else module.rpartition(".")[0]
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name == "rattle" or alias.name.startswith("rattle."):
                    out.append((alias.name, [], node.lineno))
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = pkg.split(".")
                base = base[: len(base) - (node.level - 1)]
                target = ".".join([*base, node.module] if node.module else base)
            else:
                target = node.module or ""
            if target == "rattle" or target.startswith("rattle."):
                out.append((target, [a.name for a in node.names], node.lineno))
    return out


def resolve(target: str, names: list[str], known: dict[str, Path]) -> list[str]:
    """The modules an import reaches: ``from rattle.x import y`` is module ``rattle.x.y`` when that exists."""
    mods = [f"{target}.{n}" for n in names if f"{target}.{n}" in known]
    return mods or [target]


def edges() -> list[tuple[str, str, list[str], int]]:
    known = modules()
    out = []
    for mod, path in known.items():
        for target, names, line in imports_of(path, mod):
            for dst in resolve(target, names, known):
                out.append((mod, dst, names, line))
    return out


def test_every_module_has_a_layer():
    for mod in modules():
        layer_of(mod)


def test_imports_follow_the_layer_order():
    bad = []
    for src, dst, _, line in edges():
        ls, ld = layer_of(src), layer_of(dst)
        if ls is None:  # rattle/__init__.py: the public API re-exports from every layer
            continue
        if ld is None:
            bad.append(f"{src}:{line} imports the package root (import the defining module instead)")
        elif ld > ls:
            bad.append(f"{src}:{line} ({LAYERS[ls][0]}) imports {dst} ({LAYERS[ld][0]}), a higher layer")
    assert bad == [], "\n".join(bad)


def test_no_import_cycles():
    graph: dict[str, set[str]] = {}
    for src, dst, _, _ in edges():
        if src != dst and layer_of(src) is not None:
            graph.setdefault(src, set()).add(dst)
    state: dict[str, int] = {}
    cycles = []

    def visit(node: str, stack: list[str]) -> None:
        state[node] = 1
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                cycles.append(" -> ".join([*stack[stack.index(nxt):], nxt]))
            elif nxt not in state:
                visit(nxt, [*stack, nxt])
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            visit(node, [node])
    # a package's __init__ importing its own submodules is not a cycle of logic: drop those
    cycles = [c for c in cycles if not all(part.startswith(c.split(" -> ")[0]) for part in c.split(" -> "))]
    assert cycles == [], "\n".join(cycles)


def test_no_private_names_across_modules():
    """A private function, class or constant stays in its module; a private *module* (``_validate``,
    ``solvers/_exact_kernel``) is package-internal and may be imported by the package."""
    known = modules()
    bad = []
    for src, dst, names, line in edges():
        if src == dst:
            continue
        for n in names:
            private_module = dst.endswith(f".{n}") and dst in known
            if n.startswith("_") and not n.startswith("__") and not private_module:
                bad.append(f"{src}:{line} imports the private name {n} from {dst}")
    assert bad == [], "\n".join(bad)


@pytest.mark.parametrize("limit", [900])
def test_no_module_longer_than_the_limit(limit):
    long = {m: n for m, p in modules().items() if (n := len(p.read_text().splitlines())) > limit}
    assert long == {}, long
