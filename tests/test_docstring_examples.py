"""Every ``Examples`` block in the package's docstrings runs and prints what it says (doctest)."""

from __future__ import annotations

import doctest
import importlib
import pkgutil

import pytest

import rattle

# rattle.__main__ runs the command line when imported: its behaviour is tested in tests/test_maps.py
MODULES = sorted(m.name for m in pkgutil.walk_packages(rattle.__path__, prefix="rattle.")
                 if m.name != "rattle.__main__")


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE, verbose=False)
    assert result.failed == 0, f"{result.failed} of {result.attempted} doctest examples failed in {name}"
