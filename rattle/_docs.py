"""Shared numpy-style docstring fragments, in the manner of ``scipy._lib.doccer``.

A parameter block that several functions document the same way is written once, as a fragment, and
placed in each docstring by a line that holds only ``%(name)s``; :class:`DocFiller` substitutes it at
import time, indented like that line, so that ``help()``, doctest and Sphinx autodoc see the complete
docstring.

Examples
--------
>>> docs = DocFiller(q='''q : float
...     Displacement [m].''')
>>> @docs
... def f(q):
...     '''Twice ``q``.
...
...     Parameters
...     ----------
...     %(q)s
...     '''
...     return 2 * q
>>> print(f.__doc__.splitlines()[4])
    q : float
"""

from __future__ import annotations

import inspect
import re
from collections.abc import Callable
from typing import TypeVar

F = TypeVar("F", bound=Callable[..., object])

_PLACEHOLDER = re.compile(r"^(?P<indent>[ \t]*)%\((?P<name>\w+)\)s[ \t]*$", re.MULTILINE)


class DocFiller:
    """Decorator that fills ``%(name)s`` lines of a docstring with the named fragments.

    Parameters
    ----------
    **fragments : str
        Docstring text per name, written without its common indentation (it is removed in any case).

    Raises
    ------
    KeyError
        At decoration, for a placeholder that names no fragment.
    """

    def __init__(self, **fragments: str) -> None:
        self.fragments = {name: inspect.cleandoc(text) for name, text in fragments.items()}

    def fill(self, doc: str) -> str:
        """``doc`` with every placeholder line replaced by its fragment, indented like the placeholder."""

        def replace(m: re.Match[str]) -> str:
            indent = m.group("indent")
            return "\n".join(indent + line if line else line for line in self.fragments[m.group("name")].splitlines())

        return _PLACEHOLDER.sub(replace, doc)

    def __call__(self, obj: F) -> F:
        if obj.__doc__:  # None under python -OO
            obj.__doc__ = self.fill(obj.__doc__)
        return obj
