"""Generate the book's API reference page: every module of ``rattle``, by layer, with Sphinx autodoc.

``tools/book.py`` writes the page into the stage at every build, so it always lists the package as it is.
The page opens with the public names of ``rattle/__init__.py``; then one section per layer (the order of
``tests/test_layers.py``), one ``automodule`` per module with its public members.
"""

from __future__ import annotations

import importlib
import pkgutil
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

#: (title, module prefix, one line) per layer, lowest first.
LAYERS = (
    ("Base", ("rattle.conventions", "rattle.errors", "rattle.perturb", "rattle.solution"),
     "units and signs, exceptions, the optional initial-state perturbation, the one result type"),
    ("Components", ("rattle.components",), "physics laws and drive signals"),
    ("Transmission", ("rattle.transmission",), "the validated gearbox description"),
    ("Models", ("rattle.models",), "equations of motion, no integration"),
    ("Solvers", ("rattle.solvers",), "integrate a model"),
    ("Simulation", ("rattle.simulation",), "model pipelines"),
    ("Analysis", ("rattle.analysis",), "what a solution means"),
    ("Figures", ("rattle.viz",), "figure functions and the explorer"),
    ("Reproduction layer", ("rattle.thesis",), "the chapters' studies, figures, ledger"),
)


def modules() -> list[str]:
    """Public modules of the package (no ``_private`` module), sorted."""
    sys.path.insert(0, str(REPO))
    import rattle

    names = [m.name for m in pkgutil.walk_packages(rattle.__path__, "rattle.")]
    return sorted(n for n in names if not any(part.startswith("_") for part in n.split(".")))


def render() -> str:
    """The page's MyST source."""
    import rattle

    mods = modules()
    lines = ["# API reference", "",
             "The package `rattle`, generated from its docstrings at every build (units in brackets, SI).",
             "The data flow runs down the layers below; a module imports only from its own layer or lower",
             "ones (enforced by `tests/test_layers.py`).", "", "## Public names", "",
             "The names `from rattle import ...` gives; each is documented in its module below.", ""]
    lines += [", ".join(f"`{n}`" for n in sorted(rattle.__all__)), "",
              "```{eval-rst}", ".. automodule:: rattle", "```", ""]
    for title, prefixes, what in LAYERS:
        members = [m for m in mods if any(m == p or m.startswith(p + ".") for p in prefixes)]
        if not members:
            continue
        lines += [f"## {title}", "", f"{what[0].upper()}{what[1:]}.", ""]
        for m in members:
            mod = importlib.import_module(m)
            # a package's docstring only: its names are documented in the module that defines them
            opts = [] if hasattr(mod, "__path__") else ["   :members:", "   :show-inheritance:"]
            lines += [f"### `{m}`", "", "```{eval-rst}", f".. automodule:: {m}", *opts, "```", ""]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    print(render())
