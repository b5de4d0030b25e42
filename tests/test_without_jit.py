"""The exact solver without numba: ``NUMBA_DISABLE_JIT=1`` over ``tests/test_exact.py``.

The compiled kernels are written as plain Python (``rattle._jit``); with the JIT off they run as such.  The
run starts in the background at the beginning of the session (``tests/conftest.py``) and this test reads its
outcome, so a machine without a working numba is covered by the same suite.
"""

from __future__ import annotations

import re


def test_exact_solver_tests_pass_with_numba_jit_disabled(exact_tests_without_jit):
    proc = exact_tests_without_jit
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out[-5000:]
    passed = re.search(r"(\d+) passed", out)
    assert passed and int(passed.group(1)) >= 20, out[-2000:]  # the file's tests ran, not an empty collection
