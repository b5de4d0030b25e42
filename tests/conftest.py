"""Shared fixtures: the repository on sys.path, and one cheap-setting book build per session."""

from __future__ import annotations

import os
import subprocess
import sys
import threading
from pathlib import Path

import matplotlib
import pytest

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
matplotlib.use("Agg")  # this process only; never exported to kernels (it would drop every figure)

CI_ROOT = REPO / "_build" / "ci"


#: Seed of the suite's own perturbed regression run: not one of the baselines' seeds (1-7), so the run is
#: an out-of-sample draw of the spread the statistical tolerances were derived from.
SUITE_SEED = 1000
PERTURBED_ROOT = REPO / "_build" / "ci-perturbed"


def _book_command() -> list[str]:
    return [sys.executable, str(REPO / "tools" / "book.py"), "--mode", "ci", "--root", str(CI_ROOT)]


def _perturbed_command() -> list[str]:
    return [sys.executable, str(REPO / "tools" / "book.py"), "--mode", "ci", "--results-only",
            str(PERTURBED_ROOT / "results"), "--perturb", "1e-12", "--seed", str(SUITE_SEED)]


#: The line of ``tools/book.py``'s output that says every notebook of the CI build has run (Sphinx is next).
NOTEBOOKS_DONE = "[book] running jupyter-book"


class _Background:
    """The session's two book runs (the CI build, then the perturbed run) in background threads.

    The CI build starts as soon as the tests are collected, while the unit tests run; the perturbed run
    starts when the CI build's notebooks are done, so its notebooks overlap the CI build's Sphinx step (and
    the numba cache the CI build wrote is there to load).  The tests that need them are moved to the end of
    the session; a fixture waits for its run.  ``RATTLE_REUSE_BOOK=1`` reuses existing results instead.
    """

    def __init__(self) -> None:
        self.done = {"book": threading.Event(), "perturbed": threading.Event()}
        self.notebooks_done = threading.Event()  # the CI build's notebooks have run
        self.result: dict[str, subprocess.CompletedProcess | None] = {"book": None, "perturbed": None}
        self.threads: dict[str, threading.Thread] = {}
        self.procs: dict[str, subprocess.Popen] = {}
        self.stopped = False

    def stop(self) -> None:
        """Stop the runs still going when the session ends early (``-x``, Ctrl-C): no orphaned build."""
        self.stopped = True
        self.notebooks_done.set()
        for proc in list(self.procs.values()):
            if proc.poll() is None:
                proc.terminate()
                try:
                    proc.wait(timeout=30)
                except subprocess.TimeoutExpired:
                    proc.kill()

    def _run(self, name: str, after_book_notebooks: bool) -> None:
        if after_book_notebooks:
            self.notebooks_done.wait()
        if not self.stopped:
            env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"}
            cmd = _book_command() if name == "book" else _perturbed_command()
            proc = subprocess.Popen(cmd, cwd=REPO, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                    text=True)
            self.procs[name] = proc
            err_lines: list[str] = []
            drain = threading.Thread(target=lambda: err_lines.extend(proc.stderr), daemon=True)
            drain.start()
            out_lines = []
            for line in proc.stdout:
                out_lines.append(line)
                if name == "book" and line.startswith(NOTEBOOKS_DONE):
                    self.notebooks_done.set()
            proc.wait()
            drain.join()
            self.result[name] = subprocess.CompletedProcess(cmd, proc.returncode, "".join(out_lines),
                                                            "".join(err_lines))
        if name == "book":
            self.notebooks_done.set()  # also when the build failed before its Sphinx step
        self.done[name].set()

    def start(self, runs: list[str]) -> None:
        for name in runs:
            if name not in self.threads:
                chained = name == "perturbed" and "book" in runs
                self.threads[name] = threading.Thread(target=self._run, args=(name, chained), name=f"{name}-run",
                                                      daemon=True)
                self.threads[name].start()

    def wait(self, name: str) -> None:
        if name not in self.threads:  # not started at collection (e.g. a single test run directly): run it now
            self.start([name])
        self.done[name].wait()
        proc = self.result[name]
        if proc is not None and proc.returncode != 0:
            pytest.fail(f"{name} run failed (rc={proc.returncode}):\n{proc.stdout[-5000:]}\n{proc.stderr[-5000:]}")


_BACKGROUND = _Background()
_REUSE = bool(os.environ.get("RATTLE_REUSE_BOOK"))


@pytest.hookimpl(trylast=True)
def pytest_collection_modifyitems(session, config, items) -> None:
    """Run the tests that need a book run last, and start the runs they need in the background now."""
    def needs(item, fixture: str) -> bool:
        return fixture in getattr(item, "fixturenames", ())

    pert = [i for i in items if needs(i, "perturbed_results")]
    book = [i for i in items if needs(i, "book_build") and i not in pert]
    rest = [i for i in items if i not in book and i not in pert]
    items[:] = rest + book + pert
    runs = [name for name, sel in (("book", book), ("perturbed", pert)) if sel]
    if runs and not _REUSE:
        _BACKGROUND.start(runs)


def pytest_sessionfinish(session, exitstatus) -> None:
    _BACKGROUND.stop()


@pytest.fixture(scope="session")
def book_build() -> Path:
    """Build the whole book once at the notebooks' CI setting; return the build directory.

    The build executes every notebook of ``_toc.yml`` with papermill (``mode="ci"``), writes
    their numbers/figures/ledger rows to ``_build/ci/_build/results`` and runs Sphinx with
    ``-W -n --keep-going`` (started in the background at collection, see :class:`_Background`).
    Set ``RATTLE_REUSE_BOOK=1`` to reuse an existing CI build while iterating on tests.
    """
    build_dir = CI_ROOT / "_build"
    if not (_REUSE and (build_dir / "html" / "index.html").exists()):
        _BACKGROUND.wait("book")
    return build_dir


@pytest.fixture(scope="session")
def perturbed_results() -> Path:
    """The notebooks executed at the CI setting with ``RATTLE_PERTURB=1e-12`` (seed 1000); their results.

    This is what another CPU's round-off does to chaotic runs, made visible on this machine: the
    regression must pass on it too.  ``RATTLE_REUSE_BOOK=1`` reuses an existing run.
    """
    out = PERTURBED_ROOT / "results"
    if not (_REUSE and out.exists()):
        _BACKGROUND.wait("perturbed")
    return out


@pytest.fixture(scope="session")
def built_book(book_build: Path) -> Path:
    """The HTML directory of the session's book build."""
    return book_build / "html"


@pytest.fixture(scope="session")
def book_results(book_build: Path) -> Path:
    """Per-notebook results (numbers.json, ledger.json, PNG figures) of the session's book build."""
    return book_build / "results"
