"""Reading helpers of the transmission description: a table that tracks which keys were used, and
range checks that name the key, its value and the allowed range."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from rattle.errors import ParameterError

DEG = math.pi / 180.0


MM = 1.0e-3


MISSING = object()


# --------------------------------------------------------------------------------------------- reading helpers
class Table:
    """One TOML table being read: typed accessors that record the keys used, then reject the rest."""

    def __init__(self, data: Any, path: str):
        if not isinstance(data, Mapping):
            raise ParameterError(path or "<root>", data, "a TOML table")
        self.data = data
        self.path = path
        self.used: set[str] = set()

    def name(self, key: str) -> str:
        return f"{self.path}.{key}" if self.path else key

    def has(self, key: str) -> bool:
        return key in self.data

    def raw(self, key: str, allowed: str, default: Any = MISSING) -> Any:
        self.used.add(key)
        if key not in self.data:
            if default is MISSING:
                raise ParameterError(self.name(key), "<missing>", f"required; {allowed}")
            return default
        return self.data[key]

    def real(
        self,
        key: str,
        unit: str,
        *,
        lo: float | None = None,
        hi: float | None = None,
        lo_open: bool = False,
        hi_open: bool = False,
        default: Any = MISSING,
    ) -> float:
        allowed = range_text(lo, hi, lo_open, hi_open, unit)
        v = self.raw(key, allowed, default)
        return check_real_in(self.name(key), v, allowed, lo, hi, lo_open, hi_open)

    def integer(self, key: str, lo: int, hi: int | None = None, default: Any = MISSING) -> int:
        allowed = f"an integer >= {lo}" if hi is None else f"an integer in {lo}..{hi}"
        v = self.raw(key, allowed, default)
        if isinstance(v, bool) or not isinstance(v, int) or v < lo or (hi is not None and v > hi):
            raise ParameterError(self.name(key), v, allowed)
        return int(v)

    def string(self, key: str, choices: tuple[str, ...] | None = None, default: Any = MISSING) -> str:
        allowed = "a string" if choices is None else "one of " + ", ".join(repr(c) for c in choices)
        v = self.raw(key, allowed, default)
        if not isinstance(v, str) or (choices is not None and v not in choices):
            raise ParameterError(self.name(key), v, allowed)
        return v

    def boolean(self, key: str, default: Any = MISSING) -> bool:
        v = self.raw(key, "true or false", default)
        if not isinstance(v, bool):
            raise ParameterError(self.name(key), v, "true or false")
        return v

    def real_list(self, key: str, unit: str, *, lo: float | None = None, lo_open: bool = False,
                  default: Any = MISSING) -> tuple[float, ...]:
        allowed = "an array of reals, each " + range_text(lo, None, lo_open, False, unit)
        v = self.raw(key, allowed, default)
        if not isinstance(v, list | tuple):
            raise ParameterError(self.name(key), v, allowed)
        return tuple(
            check_real_in(f"{self.name(key)}[{i}]", x, allowed, lo, None, lo_open, False) for i, x in enumerate(v)
        )

    def table(self, key: str) -> Table:
        v = self.raw(key, "a TOML table [" + self.name(key) + "]")
        return Table(v, self.name(key))

    def tables(self, key: str) -> list[Table]:
        allowed = "an array of tables [[" + self.name(key) + "]]"
        v = self.raw(key, allowed)
        if not isinstance(v, list) or not v or not all(isinstance(x, Mapping) for x in v):
            raise ParameterError(self.name(key), v, allowed + ", at least one")
        return [Table(x, f"{self.name(key)}[{i}]") for i, x in enumerate(v)]

    def done(self) -> None:
        unknown = [k for k in self.data if k not in self.used]
        if unknown:
            k = unknown[0]
            known = ", ".join(sorted(self.used))
            raise ParameterError(self.name(k), self.data[k], f"a known key of [{self.path or '<root>'}]: {known}")


def range_text(lo: float | None, hi: float | None, lo_open: bool, hi_open: bool, unit: str) -> str:
    u = f" {unit}" if unit else ""
    if lo is not None and hi is not None:
        return f"a real in {'(' if lo_open else '['}{lo:g}, {hi:g}{')' if hi_open else ']'}{u}"
    if lo is not None:
        return f"a real {'>' if lo_open else '>='} {lo:g}{u}"
    if hi is not None:
        return f"a real {'<' if hi_open else '<='} {hi:g}{u}"
    return f"a finite real{u}"


def check_real_in(name: str, v: Any, allowed: str, lo: float | None, hi: float | None,
                lo_open: bool, hi_open: bool) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float):
        raise ParameterError(name, v, allowed)
    x = float(v)
    if not math.isfinite(x):
        raise ParameterError(name, v, allowed)
    if lo is not None and not (x > lo if lo_open else x >= lo):
        raise ParameterError(name, v, allowed)
    if hi is not None and not (x < hi if hi_open else x <= hi):
        raise ParameterError(name, v, allowed)
    return x


def stiffness_choice(t: Table, key: str) -> str | float:
    allowed = "'iso6336' or a real > 0 N/m"
    v = t.raw(key, allowed, "iso6336")
    if isinstance(v, str):
        if v != "iso6336":
            raise ParameterError(t.name(key), v, allowed)
        return v
    return check_real_in(t.name(key), v, allowed, 0.0, None, True, False)



#: Allowed ranges of the per-pair fields that :meth:`~rattle.transmission.Transmission.replace_pair` may change:
#: ``(lo, hi, lo_open, hi_open, unit)``, the same as the loader applies to the file (one source of truth).
PAIR_FIELD_RANGES: dict[str, tuple[float, float | None, bool, bool, str]] = {
    "backlash": (0.0, 1e-3, False, False, "m"),
    "drag_torque": (0.0, 100.0, False, False, "N·m"),
    "laden_stiffness": (0.0, None, True, False, "N/m"),
    "unladen_stiffness": (0.0, None, True, False, "N/m"),
    "inertia_input": (0.0, None, False, False, "kg·m²"),
    "inertia_output": (0.0, None, False, False, "kg·m²"),
}
