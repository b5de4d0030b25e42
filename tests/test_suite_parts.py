"""The pytest runs a whole-suite session starts in the background (``tests/conftest.py``: ``RUNS``).

* the exact-solver tests with numba's JIT off (``NUMBA_DISABLE_JIT=1`` over ``tests/test_exact.py``): the
  compiled kernels are written as plain Python (``rattle._jit``) and must give the same results as such;
* the second unit-test process (``PART_B_FILES``): a whole-suite run hands its heaviest unit-test files to
  it, beside this one.  Run alone (or with any selection) those files are collected here and that test skips.

Each test fails with the run's own report when any of its tests fails.
"""

from __future__ import annotations

import re
import subprocess

from conftest import PART_B_FILES


def _assert_passed(proc: subprocess.CompletedProcess, what: str, at_least: int) -> None:
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, f"{what} failed:\n{out[-12000:]}"
    passed = re.search(r"(\d+) passed", out)
    assert passed and int(passed.group(1)) >= at_least, out[-3000:]  # the tests ran: not an empty collection


def test_exact_solver_tests_pass_with_numba_jit_disabled(exact_tests_without_jit):
    _assert_passed(exact_tests_without_jit, "NUMBA_DISABLE_JIT=1 pytest tests/test_exact.py", 20)


def test_second_unit_test_process_passes(unit_tests_part_b):
    _assert_passed(unit_tests_part_b, f"the second unit-test process ({', '.join(PART_B_FILES)})", 100)
