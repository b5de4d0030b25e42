"""Studies of the periodic-rattle chapter: orbit shares on a grid, folds against marching jumps, HB convergence.

Each function answers one question of the chapter *Periodic rattle* for the Kahraman-Singh oscillator
``x'' + 2ζ x' + f(x) = F_m + F_a cos Ωt`` (:func:`~rattle.analysis.periodic.problem.kahraman_singh`,
nondimensional: x in units of the half backlash b, time in ``1/ω_n``, Ω the frequency ratio):

* :func:`orbit_share` - how many of a grid of frequencies give a period-1 orbit from the default start;
* :func:`grazing_closed_form` - where the no-impact orbit touches the backlash, in closed form;
* :func:`fold_jump_checks` - each fold of a frequency response beside the jump of a marching sweep,
  bisected on the frequency;
* :func:`special_point_rows` - grazing and period-doubling points with their Floquet multipliers;
* :func:`hb_convergence` - harmonic-balance error against the number of harmonics;
* :func:`marching_response` - the brute-force up and down sweeps, timed.

The ``*_markdown`` helpers turn the results into tables for the chapter's prose.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from rattle.errors import ParameterError, SolverError

from ._checks import as_real
from .bifurcations import SpecialPoint
from .frf import FrequencyResponse, Jump, SweepResult, marching_sweep
from .harmonic_balance import hb_error, solve_harmonic_balance
from .orbit import REGIMES, Orbit
from .problem import PWLProblem, kahraman_singh
from .shooting import find_periodic_orbit

__all__ = [
    "ISSUE_GRID",
    "JumpCheck",
    "OrbitShare",
    "algebraic_slope",
    "fold_jump_checks",
    "grazing_closed_form",
    "hb_convergence",
    "jumps_markdown",
    "marching_response",
    "orbit_share",
    "shares_markdown",
    "special_point_rows",
    "special_points_markdown",
]

#: The frequencies Ω = 0.70, 0.72, ..., 1.30 [-] of the orbit-share check.
ISSUE_GRID = np.round(np.linspace(0.70, 1.30, 31), 2)


@dataclass(eq=False)
class OrbitShare:
    """Result of :func:`orbit_share`: per frequency, the regime of the orbit found or why there is none."""

    amplitude: float
    frequencies: np.ndarray
    regimes: list[str | None]  # None: no orbit
    residuals: np.ndarray  # max |P(z) - z| / scale of the orbit found (nan where none)
    failures: dict[float, str] = field(default_factory=dict)  # SolverError message per frequency
    exceptions: dict[float, str] = field(default_factory=dict)  # any other exception: its type name
    wall_time: float = 0.0

    @property
    def n_found(self) -> int:
        """Number of frequencies with an orbit."""
        return sum(r is not None for r in self.regimes)

    @property
    def share(self) -> float:
        """Share of the grid with an orbit [-]."""
        return self.n_found / len(self.regimes)

    @property
    def regime_counts(self) -> dict[str, int]:
        """Orbits per regime (every regime of :data:`~rattle.analysis.periodic.orbit.REGIMES`, zeros kept)."""
        return {k: sum(r == k for r in self.regimes) for k in REGIMES}


def orbit_share(amplitude: float, frequencies: ArrayLike = ISSUE_GRID, *, zeta: float = 0.05,
                mean_force: float = 0.1) -> OrbitShare:
    """Find a period-1 orbit from the default start (rest) at every frequency; count what comes back.

    A :class:`~rattle.errors.SolverError` counts as "not found"; any other exception is recorded by type
    name in ``exceptions`` (the robust solve should raise none).

    Parameters
    ----------
    amplitude : float
        ``F_a`` [-].
    frequencies : array_like
        Ω [-] (default :data:`ISSUE_GRID`).
    zeta, mean_force : float
        ``ζ`` and ``F_m`` [-] of :func:`~rattle.analysis.periodic.problem.kahraman_singh`.
    """
    tic = time.perf_counter()
    w = np.asarray(frequencies, dtype=float).ravel()
    if w.size == 0 or not np.all(np.isfinite(w)) or np.any(w <= 0.0):
        raise ParameterError("frequencies", frequencies, "one or more finite frequencies > 0")
    out = OrbitShare(float(amplitude), w, [], np.full(w.size, np.nan))
    for i, om in enumerate(w):
        problem = kahraman_singh(zeta=zeta, mean_force=mean_force, amplitude=amplitude, frequency=float(om))
        try:
            orb = find_periodic_orbit(problem)
        except SolverError as exc:
            out.regimes.append(None)
            out.failures[float(om)] = str(exc)
            continue
        except Exception as exc:  # counted: the chapter shows that there are none
            out.regimes.append(None)
            out.exceptions[float(om)] = type(exc).__name__
            continue
        out.regimes.append(orb.regime)
        out.residuals[i] = orb.residual
    out.wall_time = time.perf_counter() - tic
    return out


def grazing_closed_form(zeta: float, mean_force: float, amplitude: float) -> tuple[float, ...]:
    """Frequencies [-] where the no-impact (drive-side) orbit of the KS oscillator grazes the backlash.

    In contact ``x = b + F_m + A cos(Ωt - ψ)`` with ``A = F_a / sqrt((1 - Ω²)² + (2ζΩ)²)``; it touches
    ``x = b`` when ``A = F_m``, a quadratic in ``Ω²``:
    ``Ω⁴ - 2(1 - 2ζ²) Ω² + 1 - (F_a/F_m)² = 0``.  Returns the real positive roots, ascending (none when
    the amplitude never reaches ``F_m``).
    """
    zeta = as_real("zeta", zeta, lo=0.0)
    fm = as_real("mean_force", mean_force, lo=0.0, lo_open=True)
    fa = as_real("amplitude", amplitude, lo=0.0)
    a = 1.0 - 2.0 * zeta**2
    disc = a * a - (1.0 - (fa / fm) ** 2)
    if disc < 0.0:
        return ()
    roots = [a - math.sqrt(disc), a + math.sqrt(disc)]
    return tuple(sorted(math.sqrt(u) for u in roots if u > 1e-12))


def marching_response(problem: PWLProblem, omega_range: tuple[float, float], step: float
                      ) -> tuple[SweepResult, SweepResult, float]:
    """Up and down marching sweeps on the grid ``lo, lo + step, ..., hi``; returns them and their wall time [s]."""
    lo, hi = (float(v) for v in omega_range)
    step = as_real("step", step, lo=0.0, lo_open=True)
    if not 0.0 < lo < hi:
        raise ParameterError("omega_range", omega_range, "0 < lo < hi")
    grid = np.round(lo + step * np.arange(math.floor((hi - lo) / step + 1e-9) + 1), 9)
    tic = time.perf_counter()
    up = marching_sweep(problem, grid, direction="up")
    down = marching_sweep(problem, grid, direction="down")
    return up, down, time.perf_counter() - tic


@dataclass(frozen=True)
class JumpCheck:
    """A fold of the continuation beside the jump of a marching sweep (see :func:`fold_jump_checks`)."""

    direction: str  # "up" (fold at a maximum of Ω) or "down"
    fold: float  # fold frequency by continuation [-]
    multipliers: tuple[complex, ...]  # Floquet multipliers at the fold
    coarse: tuple[float, float]  # sweep bracket before bisection [-]
    bracket: tuple[float, float]  # bisected sweep bracket [-]
    refined: bool  # the bisection ran
    source: str  # "sweep" (the jump of the given sweep) or "local sweep" (a sweep from the fold's stable part)

    @property
    def contains(self) -> bool:
        """The fold lies in the bisected bracket."""
        lo, hi = sorted(self.bracket)
        return lo <= self.fold <= hi

    @property
    def width(self) -> float:
        """Width of the bisected bracket [-]."""
        return abs(self.bracket[1] - self.bracket[0])


def _bisect(problem: PWLProblem, sweep: SweepResult, jump: Jump, tol: float, maps: int) -> Jump:
    """Bisect one jump of ``sweep`` by a two-point sweep from its pre-jump state."""
    k = int(np.flatnonzero(np.isclose(sweep.frequencies, jump.bracket[0], rtol=0.0, atol=1e-12))[0])
    pair = [jump.bracket[0], jump.bracket[1]]
    sw = marching_sweep(problem, pair, direction=sweep.direction, z0=sweep.states[k], refine=True,
                        refine_tol=tol, refine_maps=maps)
    if len(sw.jumps) != 1:
        return jump
    return sw.jumps[0]


def _local_sweep(problem: PWLProblem, frf: FrequencyResponse, fold: SpecialPoint, direction: str, step: float,
                 n_before: int) -> SweepResult | None:
    """A short sweep towards ``fold`` that starts on the stable part of the branch that ends there."""
    br = next((b for b in frf.branches if any(p is fold for p in b.special_points)), None)
    if br is None:
        return None
    i = fold.index if br.orbits[fold.index].stable else fold.index + 1
    inc = -1 if i == fold.index else 1
    k = i
    while 0 <= k + inc < len(br) and br.orbits[k + inc].stable:
        k += inc
    width = abs(br.values[k] - fold.value)
    dw = min(step, width / 8.37)  # 8.37: not a divisor of the stable width, so no grid point falls on the fold
    sgn = 1.0 if direction == "up" else -1.0
    target = fold.value - sgn * min(n_before * dw, 0.9 * width)
    j = min(range(min(i, k), max(i, k) + 1), key=lambda m: abs(br.values[m] - target))
    w0 = float(br.values[j])
    grid = w0 + sgn * dw * np.arange(0, round(abs(fold.value - w0) / dw) + 3)
    return marching_sweep(problem, grid, direction=direction, z0=br.orbits[j].z0)


def fold_jump_checks(frf: FrequencyResponse, sweeps: Sequence[SweepResult] = (), *, tol: float = 1e-6,
                     maps: int = 6000, local_step: float = 0.001, n_before: int = 4) -> list[JumpCheck]:
    """Every fold of ``frf`` where a stable part ends, beside a marching jump bisected to ``tol``.

    The jump is the one of ``sweeps`` in the same direction whose bracket contains the fold; where no
    sweep jumps there (the sweep followed another attractor), a local sweep is started on the stable part
    that ends at the fold (``n_before`` steps of at most ``local_step`` before it).  The jump bracket is then
    narrowed by bisection on Ω (:func:`~rattle.analysis.periodic.frf.marching_sweep` with ``refine``); the
    fold is never used to place the bracket.

    The bisection marches from the last pre-jump state, so a large first step can leave the basin of the
    near-fold orbit before the fold is reached (KS, F_a = 0.1: with a local step of 0.005 the jump at the
    fold 0.458450, next to a grazing at 0.458609, was bracketed in [0.458512, 0.458590]); hence the small
    default ``local_step``.
    """
    tol = as_real("tol", tol, lo=0.0, lo_open=True)
    out = []
    for fold, direction in sorted(frf.jumps, key=lambda fj: fj[0].value):
        jump, sweep, source = None, None, "sweep"
        for sw in sweeps:
            if sw.direction != direction:
                continue
            for jp in sw.jumps:
                lo, hi = sorted(jp.bracket)
                if lo - 1e-9 <= fold.value <= hi + 1e-9 and jp.periods[0] == 1:
                    jump, sweep = jp, sw
        if jump is None:
            sweep, source = _local_sweep(frf.problem, frf, fold, direction, local_step, n_before), "local sweep"
            if sweep is None or not sweep.jumps:
                continue
            jump = min(sweep.jumps, key=lambda jp: abs(jp.frequency - fold.value))
        refined = _bisect(frf.problem, sweep, jump, tol, maps)
        out.append(JumpCheck(direction, float(fold.value), tuple(complex(m) for m in fold.multipliers),
                             tuple(sorted(jump.bracket)), tuple(sorted(refined.bracket)), refined.refined, source))
    return out


def special_point_rows(frf: FrequencyResponse, kinds: tuple[str, ...] = ("grazing", "period_doubling")
                       ) -> list[dict]:
    """The special points of ``kinds`` on all branches, by frequency: kind, Ω, multipliers, details."""
    rows = []
    for p in frf.special_points():
        if p.kind in kinds:
            mus = () if p.multipliers is None else tuple(complex(m) for m in p.multipliers)
            rows.append({"kind": p.kind, "value": float(p.value), "multipliers": mus, "refined": bool(p.refined),
                         "boundary": p.details.get("boundary"),
                         "impacts": (p.details.get("impacts_before"), p.details.get("impacts_after"))})
    return sorted(rows, key=lambda r: r["value"])


def hb_convergence(orbit: Orbit, harmonics: ArrayLike) -> dict[int, float | None]:
    """``max_t |x_HB - x| / b`` [-] for each number of harmonics (None where HB does not converge).

    HB is started from the exact orbit's own Fourier series so that it converges to the same orbit.
    """
    out: dict[int, float | None] = {}
    for H in np.asarray(harmonics, dtype=int).ravel():
        try:
            out[int(H)] = hb_error(solve_harmonic_balance(orbit.problem, int(H), guess=orbit), orbit)
        except SolverError:
            out[int(H)] = None
    return out


def algebraic_slope(errors: dict[int, float | None], h_min: int = 4) -> float:
    """Least-squares slope of log(error) against log(H) over ``H >= h_min`` (errors above 1e-13 only)."""
    pts = [(h, e) for h, e in errors.items() if h >= h_min and e is not None and e > 1e-13]
    if len(pts) < 2:
        raise ParameterError("errors", errors, f"two or more converged errors > 1e-13 with H >= {h_min}")
    h, e = np.log(np.array(pts, dtype=float)).T
    return float(np.polyfit(h, e, 1)[0])


# ---------------------------------------------------------------------------------------------- tables
def _mu(ms: tuple[complex, ...]) -> str:
    """Multipliers as text: a complex pair once as ``a ± bi``, real ones as numbers."""
    if len(ms) == 2 and abs(ms[0].imag) > 1e-9:
        return f"{ms[0].real:.4f} ± {abs(ms[0].imag):.4f}i"
    return ", ".join(f"{m.real:.6f}" for m in ms)


def shares_markdown(shares: list[OrbitShare]) -> str:
    """Table: amplitude, orbits found, share, regimes, solver failures, other exceptions."""
    lines = ["| $F_a$ | orbits found | share | no impact | single-sided | double-sided | SolverError "
             "| other exceptions |", "|---|---|---|---|---|---|---|---|"]
    for s in shares:
        c = s.regime_counts
        lines.append(f"| {s.amplitude:g} | {s.n_found}/{len(s.regimes)} | {s.share:.0%} | {c['no_impact']} | "
                     f"{c['single_sided']} | {c['double_sided']} | {len(s.failures)} | {len(s.exceptions)} |")
    return "\n".join(lines)


def jumps_markdown(checks: dict[float, list[JumpCheck]]) -> str:
    """Table: per amplitude, each fold (6 digits) and its multipliers beside the sweep's jump brackets."""
    lines = ["| $F_a$ | jump | fold Ω (continuation) | multipliers at the fold | sweep bracket | "
             "bisected bracket | fold inside |", "|---|---|---|---|---|---|---|"]
    for fa, rows in checks.items():
        for r in rows:
            src = " (local)" if r.source == "local sweep" else ""
            lines.append(f"| {fa:g} | {r.direction}{src} | {r.fold:.6f} | {_mu(r.multipliers)} | "
                         f"[{r.coarse[0]:.6f}, {r.coarse[1]:.6f}] | [{r.bracket[0]:.7f}, {r.bracket[1]:.7f}] | "
                         f"{'yes' if r.contains else 'no'} |")
    return "\n".join(lines)


def special_points_markdown(rows: dict[float, list[dict]], closed: dict[float, tuple[float, ...]]) -> str:
    """Table of grazing and period-doubling points; a grazing of the no-impact orbit gets its closed form."""
    lines = ["| $F_a$ | kind | Ω (continuation) | closed form | multipliers | impacts per period |",
             "|---|---|---|---|---|---|"]
    for fa, rs in rows.items():
        for r in rs:
            cf = ""
            if r["kind"] == "grazing":
                near = [w for w in closed.get(fa, ()) if abs(w - r["value"]) < 1e-6]
                cf = f"{near[0]:.9f}" if near else "—"
            imp = "" if r["impacts"][0] is None else f"{r['impacts'][0]} → {r['impacts'][1]}"
            lines.append(f"| {fa:g} | {r['kind'].replace('_', ' ')} | {r['value']:.9f} | {cf} | "
                         f"{_mu(r['multipliers'])} | {imp} |")
    return "\n".join(lines)
