"""Shared fixtures: the repository on sys.path, and one cheap-setting book build per session."""

from __future__ import annotations

import os
import subprocess
import sys
import threading
from pathlib import Path

#: One BLAS/OpenMP thread per process (unless set): the suite runs several processes side by side on few
#: cores, where a second BLAS thread only spins (4 CI-setting runs of ch4_nt350 on 2 cores: 13 % less CPU).
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import matplotlib  # noqa: E402
import pytest  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
matplotlib.use("Agg")  # this process only; never exported to kernels (it would drop every figure)

CI_ROOT = REPO / "_build" / "ci"


#: The session's CI build runs perturbed (:mod:`rattle.perturb`): relative size 1e-12 and seed 1000, not one
#: of the baselines' seeds (1-7), so its regression is an out-of-sample draw of the spread the statistical
#: tolerances were derived from; this is what another CPU's round-off does to the chaotic runs.  A
#: ``RATTLE_PERTURB``/``RATTLE_PERTURB_SEED`` set by the caller wins (``RATTLE_PERTURB=0``: a plain build).
SUITE_PERTURB = "1e-12"
SUITE_SEED = "1000"


def suite_perturbation() -> tuple[str, str]:
    """``(RATTLE_PERTURB, RATTLE_PERTURB_SEED)`` of the session's CI build (see :data:`SUITE_PERTURB`)."""
    return (os.environ.get("RATTLE_PERTURB", "").strip() or SUITE_PERTURB,
            os.environ.get("RATTLE_PERTURB_SEED", "").strip() or SUITE_SEED)


def _book_command() -> list[str]:
    size, seed = suite_perturbation()
    return [sys.executable, str(REPO / "tools" / "book.py"), "--mode", "ci", "--root", str(CI_ROOT),
            "--perturb", size, "--seed", seed]


def _nojit_command() -> list[str]:
    return [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", str(REPO / "tests" / "test_exact.py")]


#: Unit-test files that a whole-suite session runs in a second pytest process (``unit_b`` in :data:`RUNS`),
#: side by side with this one: the unit tests are otherwise one serial chain, the longest in the session on
#: two cores.  The heaviest files (dask and command-line subprocesses, the dashboard, the 5-speed pipelines,
#: the notebook runner's own test); none needs a book run.  ``tests/test_suite_parts.py`` reports the second
#: process's outcome.
PART_B_FILES = ("test_maps.py", "test_decoupling.py", "test_app.py", "test_baseline.py", "test_properties.py",
                "test_table_runs.py", "test_full.py", "test_fet_symbolic.py", "test_batch.py",
                "test_periodic_studies.py", "test_book_tool.py")


def _part_b_command() -> list[str]:
    return [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "--durations=5",
            *(str(REPO / "tests" / f) for f in PART_B_FILES)]


#: The session's background runs: command and extra environment.  All run side by side from the start of
#: the session, beside the unit tests, so that no core idles while any of them has work.
RUNS = {
    "book": (_book_command, {}),
    "nojit": (_nojit_command, {"NUMBA_DISABLE_JIT": "1"}),
    "unit_b": (_part_b_command, {}),
}


class _Background:
    """The session's background runs (:data:`RUNS`: the perturbed CI build, the exact-solver tests without
    numba's JIT, the second unit-test process), side by side in background threads.

    All start at the beginning of the session when it runs the whole suite (:func:`pytest_configure`),
    otherwise as soon as the tests are collected, while the unit tests run.  The tests that need them are
    moved to the end of the session; a fixture waits for its run.  ``RATTLE_REUSE_BOOK=1`` reuses existing
    book results instead.
    """

    def __init__(self) -> None:
        self.done = {name: threading.Event() for name in RUNS}
        self.result: dict[str, subprocess.CompletedProcess | None] = dict.fromkeys(RUNS)
        self.threads: dict[str, threading.Thread] = {}
        self.procs: dict[str, subprocess.Popen] = {}
        self.stopped = False

    def stop(self) -> None:
        """Stop the runs still going when the session ends early (``-x``, Ctrl-C): no orphaned build."""
        self.stopped = True
        for proc in list(self.procs.values()):
            if proc.poll() is None:
                proc.terminate()
                try:
                    proc.wait(timeout=30)
                except subprocess.TimeoutExpired:
                    proc.kill()

    def _run(self, name: str) -> None:
        if not self.stopped:
            command, extra = RUNS[name]
            env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"} | extra
            cmd = command()
            proc = subprocess.Popen(cmd, cwd=REPO, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                    text=True)
            self.procs[name] = proc
            err_lines: list[str] = []
            drain = threading.Thread(target=lambda: err_lines.extend(proc.stderr), daemon=True)
            drain.start()
            out = proc.stdout.read()
            proc.wait()
            drain.join()
            self.result[name] = subprocess.CompletedProcess(cmd, proc.returncode, out, "".join(err_lines))
        self.done[name].set()

    def start(self, runs: list[str]) -> None:
        for name in runs:
            if name not in self.threads:
                self.threads[name] = threading.Thread(target=self._run, args=(name,), name=f"{name}-run",
                                                      daemon=True)
                self.threads[name].start()

    def wait(self, name: str, fail: bool = True) -> None:
        if name not in self.threads:  # not started at collection (e.g. a single test run directly): run it now
            self.start([name])
        self.done[name].wait()
        proc = self.result[name]
        if fail and proc is not None and proc.returncode != 0:
            pytest.fail(f"{name} run failed (rc={proc.returncode}):\n{proc.stdout[-5000:]}\n{proc.stderr[-5000:]}")


_BACKGROUND = _Background()
_REUSE = bool(os.environ.get("RATTLE_REUSE_BOOK"))


def _runs_whole_suite(config) -> bool:
    """True when this session runs every test: no paths other than ``tests``, no ``-k``/``-m``/``--lf``/``--co``."""
    opt = config.option
    if getattr(opt, "keyword", "") or getattr(opt, "markexpr", "") or getattr(opt, "lf", False) \
            or getattr(opt, "collectonly", False) or getattr(opt, "deselect", None):
        return False
    tests_dir = (REPO / "tests").resolve()
    args = [Path(a.split("::")[0]) for a in config.args] or [tests_dir]
    return all((Path(config.invocation_params.dir) / a).resolve() in (tests_dir, REPO) for a in args)


#: True when this session runs the whole suite and has handed :data:`PART_B_FILES` to a second process.
_SPLIT = {"on": False}


def pytest_configure(config) -> None:
    """Start the background runs now when the whole suite runs: collection takes ~10 s of one core."""
    if _runs_whole_suite(config) and not hasattr(config, "workerinput"):
        _SPLIT["on"] = True
        _BACKGROUND.start(["nojit", "unit_b"] if _REUSE else list(RUNS))


def pytest_ignore_collect(collection_path, config):
    """In a split whole-suite session, the second process runs :data:`PART_B_FILES`; this one skips them."""
    if _SPLIT["on"] and collection_path.name in PART_B_FILES and collection_path.parent == REPO / "tests":
        return True
    return None


def pytest_terminal_summary(terminalreporter) -> None:
    """The second unit-test process's own summary line, under this session's."""
    proc = _BACKGROUND.result.get("unit_b")
    if proc is not None:
        lines = [line for line in proc.stdout.splitlines() if " passed" in line or " failed" in line]
        terminalreporter.write_line(f"second unit-test process ({len(PART_B_FILES)} files): "
                                    + (lines[-1].strip("= ") if lines else f"rc={proc.returncode}"))


@pytest.hookimpl(trylast=True)
def pytest_collection_modifyitems(session, config, items) -> None:
    """Run the tests that need a book run last, and start the runs they need in the background now."""
    def needs(item, fixture: str) -> bool:
        return fixture in getattr(item, "fixturenames", ())

    book = [i for i in items if needs(i, "book_build")]
    nojit = [i for i in items if needs(i, "exact_tests_without_jit") or needs(i, "unit_tests_part_b")]
    rest = [i for i in items if i not in book and i not in nojit]
    items[:] = rest + book + nojit  # the book tests first: the other runs may still be going
    _BACKGROUND.start((["book"] if book and not _REUSE else []) + (["nojit"] if nojit else []))


def pytest_sessionfinish(session, exitstatus) -> None:
    _BACKGROUND.stop()


@pytest.fixture(scope="session")
def book_build() -> Path:
    """Build the whole book once at the notebooks' CI setting, perturbed; return the build directory.

    The build executes every notebook of ``_toc.yml`` with papermill (``mode="ci"``) and with
    ``RATTLE_PERTURB=1e-12``, seed 1000 (:data:`SUITE_PERTURB`), writes their numbers/figures/ledger rows
    to ``_build/ci/_build/results`` and runs Sphinx with ``-W -n --keep-going`` (started in the
    background at the start of the session, see :class:`_Background`).
    Set ``RATTLE_REUSE_BOOK=1`` to reuse an existing CI build while iterating on tests.
    """
    build_dir = CI_ROOT / "_build"
    if not (_REUSE and (build_dir / "html" / "index.html").exists()):
        _BACKGROUND.wait("book")
    return build_dir


@pytest.fixture(scope="session")
def exact_tests_without_jit() -> subprocess.CompletedProcess:
    """``NUMBA_DISABLE_JIT=1 pytest tests/test_exact.py``, run in the background from the start of the session.

    The compiled kernels are plain Python functions; with the JIT off they run as such and must give the
    same results (the portability check of the optional accelerator).
    """
    _BACKGROUND.wait("nojit", fail=False)
    return _BACKGROUND.result["nojit"]


@pytest.fixture(scope="session")
def unit_tests_part_b() -> subprocess.CompletedProcess:
    """The second unit-test process of a split whole-suite session (:data:`PART_B_FILES`); skips otherwise."""
    if not _SPLIT["on"]:
        pytest.skip("the suite is not split (not a whole-suite session): those files run in this process")
    _BACKGROUND.wait("unit_b", fail=False)
    return _BACKGROUND.result["unit_b"]


@pytest.fixture(scope="session")
def built_book(book_build: Path) -> Path:
    """The HTML directory of the session's book build."""
    return book_build / "html"


@pytest.fixture(scope="session")
def book_results(book_build: Path) -> Path:
    """Per-notebook results (numbers.json, ledger.json, PNG figures) of the session's book build."""
    return book_build / "results"
