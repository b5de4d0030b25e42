"""numba's ``njit`` when numba is installed and usable, otherwise a stand-in that leaves functions as they are.

The compiled kernels (``rattle.solvers._exact_kernel``, ``rattle.solvers._batch_kernel``,
``rattle.analysis._modes_kernel``) are written once, as plain Python on scalars and numpy arrays; with
numba they are compiled (``cache=True``), without it, or with ``NUMBA_DISABLE_JIT=1``, they run as
they are, with the same results.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

try:
    from numba import njit
except Exception:  # numba missing or unusable: the same functions, interpreted

    def njit(*args: Any, **kwargs: Any) -> Callable[[Callable[..., Any]], Callable[..., Any]]:  # type: ignore[no-redef]
        """Stand-in for ``numba.njit(cache=True)``: returns the function unchanged."""
        return lambda f: f


def is_compiled(function: Any) -> bool:
    """True when ``function`` is a numba dispatcher (compiled), False when it runs as plain Python."""
    return hasattr(function, "py_func")


__all__ = ["is_compiled", "njit"]
