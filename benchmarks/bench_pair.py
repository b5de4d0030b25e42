"""Benchmark: exact piecewise rattle solver vs SciPy integrators on the speed-1, pair-2 case.

Model: ``m_e q'' + f_n(q, q') = m_e r_b1 θ1''(t)`` (Zhao 2002, eq 2.10/2.11), the
reconstructed NT350 pair 2 (parameters.md §4.3: I = 1.05e-3 kg·m², r_b = 20.65 /
43.72 mm, k = 2.39e8 N/m, ζ = 0.05, b = 1.25e-4 m, no drag), driven by
``θ1'' = 325 sin(38.8 t)`` rad/s² (rigid-driveline estimate, see
:data:`rattle.models.pair.THESIS_DRIVE_AMPLITUDE`), from rest.

Every solver runs in the same process on the same output grid.  Timing is
wall-clock, best of N rounds, with the runs *interleaved* (one run of every
solver per round) so that load from other jobs on the shared machine hits all of
them alike; the exact solvers, ~1000× faster, are run ``exact_inner`` times in a
row per round and their time for that round is the *mean* of those calls (so
they get no more chances at a quiet moment than the SciPy runs).  The error of a
run is ``max |q − q_exact| / b`` on the output grid.

SciPy variants, all at the project's default absolute tolerances
``rtol · (b, b ω_n)`` (:func:`rattle.solvers.ode.default_atol`):

* ``plain``: :func:`scipy.integrate.solve_ivp` on the non-smooth right-hand side
  with ``t_eval`` (and the analytic Jacobian for the implicit methods), nothing
  else: what a user would call;
* ``naive``: the same plus non-terminal events that record the switches
  (:func:`solve_naive` below, the same output as the exact solver; it was
  ``solve_pair_ode(locate_switches=False)`` and lives here because only the benchmark
  and the test that shows how much worse it is need it);
* ``+events``: region-wise smooth right-hand sides with located and restarted
  switches (``rattle.solvers.solve(problem, method)``, :mod:`rattle.solvers.piecewise`),
  the accurate way to use SciPy here.

The exact solver is timed compiled (numba, the default) and as its plain-Python fallback
(``accelerate=False``: the same kernel run as plain Python, what runs without numba) and with
its general certified march (``search="march"``).

The targets of the issue (the fastest accurate solver, here the exact one, at
least 50× faster than SciPy LSODA and 1000× faster than SciPy Radau, both at
rtol 1e-6) are checked against each variant separately.

Run ``.venv/bin/python benchmarks/bench_pair.py [--quick] [--periods N]``; results
go to ``benchmarks/results/bench_pair.json``.
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

from rattle.conventions import COAST, DRIVE, FREE  # noqa: E402
from rattle.errors import SolverError  # noqa: E402
from rattle.models.pair import THESIS_DRIVE_FREQUENCY, RattlePair, RattleProblem, thesis_drive, thesis_pair  # noqa: E402
from rattle.perturb import perturb_state  # noqa: E402
from rattle.solution import ContactEvent, Solution  # noqa: E402
from rattle.solvers import solve  # noqa: E402
from rattle.solvers.exact import solve_pair_exact  # noqa: E402
from rattle.solvers.ode import default_atol  # noqa: E402

TARGET_LSODA = 50.0  # exact must be at least this many times faster than SciPy LSODA (rtol 1e-6)
TARGET_RADAU = 1000.0  # ... and than SciPy Radau (rtol 1e-6)
ACCURATE = 1e-6  # "accurate" means max |q - q_exact| <= ACCURATE * b


def _plain_solve_ivp(method: str, rtol: float, span: tuple[float, float], t_eval: np.ndarray) -> Any:
    """``solve_ivp`` on the non-smooth right-hand side, as a user would write it."""
    pair, drive = thesis_pair(), thesis_drive()
    b, c, k, m = pair.half_backlash, pair.damping, float(pair.stiffness), pair.effective_mass
    r1 = pair.base_radius_driving
    (amp,), (w,) = drive.amplitudes.tolist(), drive.frequencies.tolist()
    assert not drive.phases.any() and drive.offset == 0.0 and pair.drag_torque == 0.0  # u = r1 A sin(w t)
    sin = math.sin

    def fun(t: float, y: np.ndarray) -> list[float]:
        q, v = y[0], y[1]
        if q > b:
            f = k * (q - b) + c * v
        elif q < -b:
            f = k * (q + b) + c * v
        else:
            f = 0.0
        return [v, r1 * amp * sin(w * t) - f / m]

    j_contact = np.array([[0.0, 1.0], [-k / m, -c / m]])
    j_free = np.array([[0.0, 1.0], [0.0, 0.0]])

    def jac(t: float, y: np.ndarray) -> np.ndarray:
        return j_contact if abs(y[0]) > b else j_free

    kw = {"jac": jac} if method in ("LSODA", "Radau", "BDF") else {}
    sol = solve_ivp(fun, span, [0.0, 0.0], method=method, rtol=rtol, atol=default_atol(pair, rtol), t_eval=t_eval, **kw)
    if sol.status < 0:
        raise RuntimeError(sol.message)
    return sol


def solve_naive(
    pair: RattlePair,
    drive: Callable[[Any], Any],
    t_span: tuple[float, float],
    y0: tuple[float, float] = (0.0, 0.0),
    method: str = "LSODA",
    rtol: float = 1e-8,
    atol: float | Sequence[float] | None = None,
    t_eval: np.ndarray | None = None,
    max_step: float | None = None,
) -> Solution:
    """The non-smooth right-hand side integrated straight through the switches (the naive baseline).

    ``solve_ivp`` on ``q'' = u(t) - f_n(q, q')/m_e`` with the law of eq 2.11 switched inside the
    right-hand side (and the analytic Jacobian of the region for the implicit methods); the switches are
    only recorded, by non-terminal events on ``q = ±b``.  Same call and output layout as
    :func:`rattle.solvers.ode.solve_pair_ode`, with ``solver = method + "-naive"``.

    Parameters
    ----------
    pair : RattlePair
        The gear pair.
    drive : callable
        ``θ1''(t)`` [rad/s²].
    t_span : (float, float)
        Start and end time [s].
    y0 : (float, float), optional
        Initial ``(q [m], q' [m/s])`` (perturbed by ``RATTLE_PERTURB`` as in the package).
    method : str, optional
        A ``solve_ivp`` method.
    rtol : float, optional
        Relative tolerance [-].
    atol : float or (float, float), optional
        Absolute tolerances [m, m/s]; default ``rtol · (b, b ω_n)``.
    t_eval : ndarray, optional
        Output times [s].
    max_step : float, optional
        Step cap [s].

    Returns
    -------
    Solution
        ``t`` [s], ``y``, the recorded switches, ``extras`` ``force`` [N], ``drive`` [m/s²], ``region``.
    """
    t0 = time.perf_counter()
    b, c, inv_m = pair.half_backlash, pair.damping, 1.0 / pair.effective_mass
    q0, v0 = (float(x) for x in perturb_state(y0, pair.state_scale))
    r1, a_drag = pair.base_radius_driving, pair.drag_acceleration
    scalar = getattr(drive, "scalar", None)
    drive_s = scalar() if callable(scalar) else (lambda t: float(drive(t)))

    def k_of(t: float) -> float:
        return float(pair.stiffness_at(t))

    def fun(t: float, y: np.ndarray) -> list[float]:
        q, v = y[0], y[1]
        if q > b:
            f = k_of(t) * (q - b) + c * v
        elif q < -b:
            f = k_of(t) * (q + b) + c * v
        else:
            f = 0.0
        return [v, r1 * drive_s(t) + a_drag - f * inv_m]

    def jac(t: float, y: np.ndarray) -> np.ndarray:
        if abs(y[0]) > b:
            return np.array([[0.0, 1.0], [-k_of(t) * inv_m, -c * inv_m]])
        return np.array([[0.0, 1.0], [0.0, 0.0]])

    def ev_up(t: float, y: np.ndarray) -> float:
        return y[0] - b

    def ev_low(t: float, y: np.ndarray) -> float:
        return y[0] + b

    kwargs: dict[str, Any] = {"rtol": rtol, "atol": default_atol(pair, rtol) if atol is None else atol}
    if max_step is not None:
        kwargs["max_step"] = max_step
    if method in ("LSODA", "Radau", "BDF"):
        kwargs["jac"] = jac
    sol = solve_ivp(fun, t_span, [q0, v0], method=method, t_eval=t_eval, events=[ev_up, ev_low], **kwargs)
    if sol.status < 0 or not np.all(np.isfinite(sol.y)):
        raise SolverError(f"solve_ivp({method}) failed: {sol.message}", {"message": sol.message})
    evs = []
    for side, idx in ((DRIVE, 0), (COAST, 1)):
        for tt, yy in zip(sol.t_events[idx], sol.y_events[idx], strict=True):
            v = float(yy[1])
            evs.append(ContactEvent(float(tt), side, side * v > 0, v))
    evs.sort(key=lambda e: e.t)
    y = sol.y.T
    r = np.where(y[:, 0] > b, DRIVE, np.where(y[:, 0] < -b, COAST, FREE))
    a = np.asarray(drive(sol.t), dtype=float) * np.ones_like(sol.t)
    f = np.where(r == FREE, 0.0, np.asarray(pair.stiffness_at(sol.t)) * (y[:, 0] - r * b) + c * y[:, 1])
    extras = {"force": f, "drive": r1 * a + a_drag, "driving_acceleration": a, "region": r}
    stats = {"nfev": int(sol.nfev), "njev": int(sol.njev), "nlu": int(sol.nlu), "n_segments": 1, "n_restarts": 0,
             "n_switches": len(evs), "method": method, "wall_time": time.perf_counter() - t0}
    return Solution(sol.t, y, tuple(evs), solver=method + "-naive", stats=stats, extras=extras)


def run_benchmark(
    n_periods: float = 5.0,
    repeats: int = 3,
    include_radau: bool = True,
    rtols: Sequence[float] = (1e-6, 1e-8, 1e-10, 1e-12),
    n_out: int = 2001,
    exact_inner: int = 20,
) -> dict[str, Any]:
    """Time the exact solver and SciPy solvers on the speed-1 pair-2 case.

    Parameters
    ----------
    n_periods : float, optional
        Horizon in excitation periods ``2π/38.8`` s [-].
    repeats : int, optional
        Rounds; each solver's time is its best over the rounds [-].
    include_radau : bool, optional
        Also time Radau (slow).
    rtols : sequence of float, optional
        Relative tolerances for the event-restart LSODA and DOP853 runs [-].
    n_out : int, optional
        Number of uniform output times [-].
    exact_inner : int, optional
        Consecutive calls of each exact solver per round, timed together (mean) [-].

    Returns
    -------
    dict
        ``horizon_s``, ``runs`` (name, rtol, time_s [s], error_over_b [-], n_switches,
        same_switches, nfev), ``exact`` (time per call and per switch), ``ratios`` and
        ``targets`` (measured ratio, target, met).
    """
    pair, drive = thesis_pair(), thesis_drive()
    b = pair.half_backlash
    horizon = n_periods * 2.0 * math.pi / THESIS_DRIVE_FREQUENCY
    t_eval = np.linspace(0.0, horizon, n_out)
    span = (0.0, horizon)

    problem = RattleProblem(pair, drive, span)

    def ode(method: str, rtol: float, locate: bool) -> Callable[[], Any]:
        if locate:
            return lambda: solve(problem, method, t_eval=t_eval, rtol=rtol)
        return lambda: solve_naive(pair, drive, span, method=method, rtol=rtol, t_eval=t_eval)

    jobs: list[tuple[str, float | None, Callable[[], Any]]] = [
        ("exact", None, lambda: solve(problem, "exact", t_eval=t_eval)),
        ("exact (march)", None, lambda: solve_pair_exact(pair, drive, span, t_eval=t_eval, search="march")),
        ("exact (python)", None, lambda: solve_pair_exact(pair, drive, span, t_eval=t_eval, accelerate=False)),
        ("LSODA plain", 1e-6, lambda: _plain_solve_ivp("LSODA", 1e-6, span, t_eval)),
        ("LSODA naive", 1e-6, ode("LSODA", 1e-6, False)),
    ]
    jobs += [("LSODA+events", r, ode("LSODA", r, True)) for r in rtols]
    jobs += [("DOP853+events", r, ode("DOP853", r, True)) for r in rtols]
    if include_radau:
        jobs += [
            ("Radau plain", 1e-6, lambda: _plain_solve_ivp("Radau", 1e-6, span, t_eval)),
            ("Radau naive", 1e-6, ode("Radau", 1e-6, False)),
            ("Radau+events", 1e-6, ode("Radau", 1e-6, True)),
            ("Radau+events", 1e-10, ode("Radau", 1e-10, True)),
        ]
    best = [math.inf] * len(jobs)
    outs: list[Any] = [None] * len(jobs)
    for _ in range(repeats):  # interleaved rounds
        for i, (name, _rtol, fn) in enumerate(jobs):
            n = exact_inner if name.startswith("exact") else 1
            t0 = time.perf_counter()
            for _ in range(n):
                outs[i] = fn()
            best[i] = min(best[i], (time.perf_counter() - t0) / n)  # exact: mean of n calls, best round

    ref = outs[0]
    ref_seq = [(e.side, e.entered) for e in ref.events]
    runs: list[dict[str, Any]] = []
    for (name, rtol, _fn), dt, sol in zip(jobs, best, outs, strict=True):
        y = sol.y[:, 0] if hasattr(sol, "events") else sol.y[0]
        row: dict[str, Any] = {
            "name": name,
            "rtol": rtol,
            "time_s": dt,
            "error_over_b": float(np.max(np.abs(y - ref.y[:, 0])) / b),
            "n_switches": None,
            "same_switches": None,
            "nfev": int(sol.stats.get("nfev", 0)) if hasattr(sol, "stats") else int(sol.nfev),
        }
        if hasattr(sol, "events"):
            row["n_switches"] = sol.n_switches
            row["same_switches"] = [(e.side, e.entered) for e in sol.events] == ref_seq
        runs.append(row)

    t_ex = best[0]

    def find(name: str, rtol: float) -> dict[str, Any] | None:
        return next((r for r in runs if r["name"] == name and r["rtol"] == rtol), None)

    ratios: dict[str, float] = {}
    for key in ("LSODA plain", "LSODA naive", "LSODA+events", "Radau plain", "Radau naive", "Radau+events"):
        r = find(key, 1e-6)
        if r is not None:
            ratios[f"{key} rtol=1e-6 / exact"] = r["time_s"] / t_ex
    accurate = [r for r in runs if not r["name"].startswith("exact") and r["error_over_b"] <= ACCURATE]
    fastest_ode = min(accurate, key=lambda r: r["time_s"]) if accurate else None
    if fastest_ode is not None:
        ratios["fastest accurate SciPy run / exact"] = fastest_ode["time_s"] / t_ex

    targets = {}
    for method, target in (("LSODA", TARGET_LSODA), ("Radau", TARGET_RADAU)):
        variants = [find(f"{method} plain", 1e-6), find(f"{method} naive", 1e-6), find(f"{method}+events", 1e-6)]
        for label, r in zip(("plain solve_ivp", "naive, switches recorded", "event restarts"), variants, strict=True):
            if r is not None:
                ratio = r["time_s"] / t_ex
                targets[f"vs {method} rtol=1e-6 ({label})"] = {"ratio": ratio, "target": target, "met": ratio >= target}

    n_sw = ref.n_switches
    return {
        "case": "speed-1 pair-2, theta'' = 325 sin(38.8 t) rad/s^2, from rest, b = 1.25e-4 m, zeta = 0.05",
        "horizon_s": horizon,
        "n_periods": n_periods,
        "n_out": n_out,
        "repeats": repeats,
        "exact_inner": exact_inner,
        "accuracy_threshold_over_b": ACCURATE,
        "exact": {
            "time_s": t_ex,
            "n_switches": n_sw,
            "time_per_switch_s": t_ex / max(n_sw, 1),
            "march_time_s": best[1],
            "march_time_per_switch_s": best[1] / max(n_sw, 1),
            "python_time_s": best[2],
            "python_time_per_switch_s": best[2] / max(n_sw, 1),
        },
        "fastest_accurate_scipy": None
        if fastest_ode is None
        else f"{fastest_ode['name']} rtol={fastest_ode['rtol']:g}",
        "runs": runs,
        "ratios": ratios,
        "targets": targets,
        "machine": {
            "python": platform.python_version(),
            "platform": platform.platform(),
            "processor": platform.machine(),
        },
    }


def _print(res: dict[str, Any]) -> None:
    print(f"case: {res['case']}")
    print(
        f"horizon: {res['horizon_s']:.4f} s ({res['n_periods']:g} drive periods), {res['n_out']} output times, "
        f"best of {res['repeats']} interleaved rounds (exact: mean of {res['exact_inner']} calls per round)"
    )
    print(f"{'solver':<16}{'rtol':>8}{'time [ms]':>12}{'max|dq|/b':>12}{'switches':>10}{'same':>6}{'nfev':>9}")
    for r in res["runs"]:
        rt = "-" if r["rtol"] is None else f"{r['rtol']:.0e}"
        sw = "-" if r["n_switches"] is None else str(r["n_switches"])
        same = "-" if r["same_switches"] is None else ("yes" if r["same_switches"] else "no")
        row = f"{r['name']:<16}{rt:>8}{r['time_s'] * 1e3:>12.3f}{r['error_over_b']:>12.2e}"
        print(f"{row}{sw:>10}{same:>6}{r['nfev']:>9d}")
    ex = res["exact"]
    print(
        f"exact: {ex['time_s'] * 1e3:.3f} ms per call, {ex['time_per_switch_s'] * 1e6:.2f} us per switch "
        f"(general march: {ex['march_time_s'] * 1e3:.3f} ms, {ex['march_time_per_switch_s'] * 1e6:.2f} us per switch; "
        f"plain-Python kernel: {ex['python_time_s'] * 1e3:.3f} ms, {ex['python_time_per_switch_s'] * 1e6:.2f} us)"
    )
    print(f"fastest SciPy run with error <= {res['accuracy_threshold_over_b']:g}·b: {res['fastest_accurate_scipy']}")
    for k, v in res["ratios"].items():
        print(f"ratio {k}: {v:.0f}x")
    for k, v in res["targets"].items():
        verdict = "MET" if v["met"] else "NOT MET"
        print(f"target {k}: measured {v['ratio']:.0f}x, target >= {v['target']:g}x -> {verdict}")


def main(argv: Sequence[str] | None = None) -> int:
    """Command-line entry point; returns the exit status."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="short horizon, one round, rtols 1e-6 and 1e-10")
    ap.add_argument("--periods", type=float, default=None, help="horizon in drive periods (default 5; quick 0.5)")
    ap.add_argument("--repeats", type=int, default=None, help="interleaved rounds (default 3; quick 1)")
    ap.add_argument("--out", type=Path, default=REPO / "benchmarks" / "results" / "bench_pair.json")
    args = ap.parse_args(argv)
    if args.quick:
        res = run_benchmark(n_periods=args.periods or 0.5, repeats=args.repeats or 1, rtols=(1e-6, 1e-10))
    else:
        res = run_benchmark(n_periods=args.periods or 5.0, repeats=args.repeats or 3)
    _print(res)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(res, indent=2) + "\n")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
