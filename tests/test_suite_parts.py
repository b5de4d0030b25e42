"""The second unit-test process of a whole-suite session (``tests/conftest.py``: ``PART_B_FILES``).

A whole-suite run hands its heaviest unit-test files to a second pytest process that starts with the session
and runs beside it; this test fails with that process's report when any of its tests fails.  Run alone (or
with any selection), those files are collected here as usual and this test skips.
"""

from __future__ import annotations

import re

from conftest import PART_B_FILES


def test_second_unit_test_process_passes(unit_tests_part_b):
    proc = unit_tests_part_b
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, f"the second unit-test process ({', '.join(PART_B_FILES)}) failed:\n{out[-12000:]}"
    passed = re.search(r"(\d+) passed", out)
    assert passed and int(passed.group(1)) >= 100, out[-3000:]  # the files' tests ran, not an empty collection
