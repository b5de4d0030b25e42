"""The chapter helper: what a chapter notebook records, in one object.

A chapter notebook makes one :class:`Chapter` from its ``parameters`` cell and then, for each thesis item,
calls :meth:`Chapter.result` once.  That one call

* stores our value as a regression quantity under its dotted key (``numbers.json``, compared with the
  baselines by ``tools/regression.py``),
* makes the ledger row: the thesis level of the item (``rattle/data/ledger_items.toml``), our level, the
  factor ours/thesis and the verdict computed from it and the outcome of the test
  (:func:`rattle.thesis.ledger.make_row`),
* and glues the formatted value and the verdict for the prose (myst-nb ``glue``; a markdown cell writes
  ``{glue:text}`name``` and ``{glue:text}`name_verdict```).

Everything else a notebook records goes through the same object: other regression quantities
(:meth:`Chapter.add`), tables, timings, figures, glued values and glued Markdown (tables, paragraphs that the
chapter modules compose from results, rendered with the ``{glue:md}`` directive and ``:format: myst``).
:meth:`Chapter.write` writes the files (see :mod:`rattle.thesis.report`).

Examples
--------
>>> import tempfile
>>> ch = Chapter("demo", tempfile.mkdtemp(), mode="ci")
>>> ch.pick(full=60, ci=4)
4
>>> r = ch.result("Table 2.1", key="summary.ratio", ours=1.08, fmt=".3f", glue="ratio",
...               computed="E1 ratio, speed 1", test="ratio above 1", holds=True)
>>> r.value, r.text, r.row.verdict, round(r.row.factor, 3)
(1.08, '1.080', 'reproduced', 0.977)
>>> ch.report.numbers
{'summary': {'ratio': 1.08}}
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from numbers import Real
from pathlib import Path
from typing import Any

from rattle._validate import check_choice
from rattle.thesis.ledger import LedgerRow, make_row
from rattle.thesis.report import Report

#: The two settings of every chapter notebook: the book's, and the cheap one of the regression suite.
MODES = ("full", "ci")

#: Environment variable that switches the page renderings of glued figures off (``0``): set by
#: ``tools/book.py --results-only`` (the perturbed regression runs), which build no pages.  The regression
#: PNGs are written either way.
ENV_PAGE_FIGURES = "RATTLE_PAGE_FIGURES"


def page_figures_wanted() -> bool:
    """False when :data:`ENV_PAGE_FIGURES` is ``0``: no page will show the glued figures."""
    return os.environ.get(ENV_PAGE_FIGURES, "1").strip() != "0"


@dataclass(frozen=True)
class Result:
    """What :meth:`Chapter.result` returns: the regression value, the ledger row and the text for prose."""

    value: Any
    row: LedgerRow
    text: str


def _in_kernel() -> bool:
    try:
        from IPython import get_ipython
    except ImportError:  # pragma: no cover - IPython ships with the environment
        return False
    shell = get_ipython()
    return shell is not None and shell.__class__.__name__ == "ZMQInteractiveShell"


def fmt_value(value: Any, fmt: str | None = None) -> str:
    """``value`` as text: ``format(value, fmt)``, or ``str`` when ``fmt`` is None (``"{...}"`` templates work too).

    Examples
    --------
    >>> fmt_value(0.0312, ".1%"), fmt_value(3, None), fmt_value(2.5, "{:.1f} N")
    ('3.1%', '3', '2.5 N')
    """
    if fmt is None:
        return str(value)
    if "{" in fmt:
        return fmt.format(value)
    return format(value, fmt)


class Chapter:
    """The record of one chapter notebook: regression numbers, ledger rows, figures and glued prose values.

    Parameters
    ----------
    notebook : str
        Notebook name (stem), recorded in each ledger row.
    output_dir : str or Path or None
        Where the files go (``None``: ``results/<notebook>``), the ``output_dir`` of the parameters cell.
    mode : {"full", "ci"}
        The ``mode`` of the parameters cell.
    """

    def __init__(self, notebook: str, output_dir: str | Path | None = None, mode: str = "full"):
        self.mode = check_choice("mode", mode, MODES)
        self.report = Report(notebook, output_dir)
        self.glued: dict[str, Any] = {}

    @property
    def notebook(self) -> str:
        return self.report.notebook

    @property
    def output_dir(self) -> Path:
        return self.report.output_dir

    def pick(self, full: Any, ci: Any) -> Any:
        """The value of a setting for this chapter's mode."""
        return full if self.mode == "full" else ci

    # ------------------------------------------------------------------ recording
    def add(self, key: str, value: Any) -> Any:
        """A regression quantity (or nested dict of them) under a dotted key; returns ``value``."""
        return self.report.add(key, value)

    def table(self, name: str, data: Any) -> Any:
        """A named regression table (``<name>.json``)."""
        return self.report.table(name, data)

    def timing(self, key: str, seconds: float) -> float:
        """A wall-clock time [s] (``timings.json``, never regression-compared)."""
        return self.report.timing(key, seconds)

    def timings(self, times: dict[str, float], prefix: str = "") -> None:
        """Several wall-clock times [s]."""
        for k, v in times.items():
            self.report.timing(f"{prefix}{k}", v)

    #: Resolution of the figures on the book's pages [dots per inch] (the regression PNGs keep their own).
    PAGE_DPI = 160

    def figure(self, fig, name: str, *, glue: bool = False) -> None:
        """Save ``fig`` (a figure, or the ``(fig, axes)`` pair of a plot function) as ``<name>.png``.

        The regression suite compares that file.  With ``glue=True`` the figure is also glued under
        ``name`` at :attr:`PAGE_DPI` for a numbered, captioned ``{glue:figure}`` in the chapter's prose,
        and closed (so the cell shows nothing); otherwise the notebook shows it at the end of the cell.
        With ``RATTLE_PAGE_FIGURES=0`` (:data:`ENV_PAGE_FIGURES`) the page rendering is skipped: the name is
        reserved and the figure closed, but nothing is glued.
        """
        if isinstance(fig, tuple):
            fig = fig[0]
        self.report.figure(fig, name)
        if glue:
            import matplotlib.pyplot as plt

            page = None  # RATTLE_PAGE_FIGURES=0: the name is reserved, nothing rendered
            if page_figures_wanted():
                # glued as PNG bytes, so the page gets the figure whatever matplotlib backend the kernel has
                # (a figure object is only rendered where the inline backend registered its formatter)
                import io

                from IPython.display import Image

                buf = io.BytesIO()
                fig.savefig(buf, format="png", dpi=self.PAGE_DPI, bbox_inches="tight")
                page = Image(data=buf.getvalue(), format="png")
            self._glue(name, page)
            plt.close(fig)

    def glue(self, name: str, value: Any, fmt: str | None = None) -> str:
        """Glue ``value`` (formatted with ``fmt``) for ``{glue:text}`name``` in the chapter's prose; returns it."""
        text = fmt_value(value, fmt)
        self._glue(name, text)
        return text

    def glue_many(self, values: dict[str, Any], fmt: str | None = None, prefix: str = "") -> dict[str, str]:
        """Glue several values with one format."""
        return {k: self.glue(prefix + k, v, fmt) for k, v in values.items()}

    def markdown(self, name: str, text: str) -> str:
        """Glue Markdown (a table or a paragraph composed from results) for the ``{glue:md}`` directive."""
        from IPython.display import Markdown

        self._glue(name, Markdown(text))
        return text

    def _glue(self, name: str, obj: Any) -> None:
        if name in self.glued:
            raise ValueError(f"glue key {name!r} used twice in {self.notebook}")
        self.glued[name] = obj
        if _in_kernel():
            from myst_nb import glue

            glue(name, obj, display=False)

    def result(self, item: str, *, ours: Any, computed: str, test: str, holds: bool, partly: bool = False,
               key: str | None = None, glue: str | None = None, fmt: str | None = None, level: str | None = None,
               kind: str | None = None, ours_text: str | None = None, ours_level: float | None = None) -> Result:
        """Record one result with its thesis counterpart: regression number, ledger row, text for prose.

        Parameters
        ----------
        item : str
            Thesis item id of ``rattle/data/ledger_items.toml``.
        ours : number or dict or list
            Our value; stored as a regression quantity under ``key`` (unless ``key`` is None).
        computed, test : str
            What we computed and the test of the thesis's claim, in words.
        holds, partly : bool
            Outcome of the test.
        key : str, optional
            Dotted regression key (``"shafts.rms_rel_diff"``).
        glue : str, optional
            Glue name: the formatted value goes to ``glue`` and the verdict to ``glue + "_verdict"``.
        fmt : str, optional
            Format of the value for prose and, without ``ours_text``, for the ledger table.
        level : str, optional
            Name of the item's thesis level to compare with (default: its first).
        kind : str, optional
            Override the item's kind (``"result"``, ``"construction"``, ...).
        ours_text : str, optional
            Our level(s) as shown in the ledger table.
        ours_level : float, optional
            Our number in the unit of the thesis level, when ``ours`` is not that number.

        Returns
        -------
        Result
        """
        if key is not None:
            self.add(key, ours)
        text = fmt_value(ours, fmt)
        number = ours_level if ours_level is not None else (ours if _is_number(ours) else None)
        row = make_row(item, computed=computed, test=test, holds=holds, partly=partly, ours=number,
                       ours_text=ours_text or (text if fmt is not None else ""), level=level, kind=kind,
                       notebook=self.notebook)
        row = self.report.add_row(row)
        if glue is not None:
            self._glue(glue, text)
            self._glue(f"{glue}_verdict", row.verdict)
        return Result(ours, row, text)

    def write(self) -> Path:
        """Write ``numbers.json``, the tables, ``timings.json`` and ``ledger.json``; return the directory."""
        return self.report.write()


def show_math(lhs: str, rhs: Any = None) -> None:
    """Display ``lhs = rhs`` in the notebook, ``rhs`` (a sympy expression) printed as LaTeX; ``lhs`` alone if
    ``rhs`` is None."""
    from IPython.display import Math, display

    if rhs is None:
        display(Math(lhs))
        return
    import sympy as sp

    display(Math(f"{lhs} = {sp.latex(rhs)}"))


def _is_number(x: Any) -> bool:
    return isinstance(x, Real) and not isinstance(x, bool)
