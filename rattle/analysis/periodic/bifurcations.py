"""Special points on a branch of periodic orbits: detection between points, refinement on the arc, switching.

Tests between consecutive points ``i, i+1`` of a :class:`~rattle.analysis.periodic.branch.Branch`:

``"fold"``
    sign change of the parameter component of the tangent; refined as the zero of
    ``det(Φ - I)`` (a multiplier through +1), fallback the tangent component itself.
``"period_doubling"``
    sign change of ``det(Φ + I)`` (a real multiplier through -1); refined likewise.  The period-``2N``
    branch is reached by :func:`switch_period_doubling`.
``"neimark_sacker"``
    a complex pair through ``|μ| = 1`` (``det Φ - 1``).  With damping, ``det Φ = exp(∫ tr) < 1``, so it is
    impossible for these oscillators; the test is kept as a check.
``"grazing"``
    the number of switches per period changes: the orbit has touched ``x = ±b`` tangentially, where the
    event structure changes.  The change is bracketed by bisection on the arc (the count is a step function)
    to ``1e-12`` in arclength and the orbit on the non-crossing side is returned (its ``graze_margin`` is the
    remaining gap).  ``details`` gives the boundary, and the impacts per period before and after; when the
    number of impacts changes, a companion point of kind ``"impact_change"`` is returned at the same place.

Refinement: a point of the arc is the solution on the plane ``t_i · (u - u_i) = s`` (``t_i`` the tangent at
point ``i``), so the refined points are exact orbits (residual below the corrector tolerance).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.optimize import brentq

from rattle.errors import ParameterError, SolverError

from .branch import Branch, OrbitResidual, branch_from_points
from .continuation import correct, pseudo_arclength, tangent
from .flow import FlowResult, period_map
from .orbit import Orbit, make_orbit

__all__ = ["SPECIAL_KINDS", "SpecialPoint", "analyse", "switch_period_doubling"]

#: Kinds of special point.
SPECIAL_KINDS = ("fold", "period_doubling", "neimark_sacker", "grazing", "impact_change")


@dataclass(frozen=True, eq=False)
class SpecialPoint:
    """A refined special point of a branch.

    Attributes
    ----------
    kind : str
        One of :data:`SPECIAL_KINDS`.
    value : float
        Parameter value at the point (units of the parameter).
    orbit : Orbit
        The orbit there.
    index : int
        The point lies between ``branch.orbits[index]`` and ``branch.orbits[index + 1]``.
    multipliers : ndarray of complex
        Floquet multipliers at the point.
    test_value : float
        Value of the defining test function at the refined point (0 up to the tolerance).
    refined : bool
        False if the refinement failed (then ``value`` is interpolated).
    details : dict
        Kind-specific data (fold: ``"parameter_extremum"`` ``"max"``/``"min"``; grazing: ``"boundary"``,
        ``"impacts_before"``, ``"impacts_after"``, ``"events_before"``, ``"events_after"``).
    """

    kind: str
    value: float
    orbit: Orbit | None
    index: int
    multipliers: np.ndarray
    test_value: float
    refined: bool
    details: dict[str, Any] = field(default_factory=dict)


def _det_minus(res: FlowResult) -> float:
    return float(np.linalg.det(res.monodromy - np.eye(2)))


def _det_plus(res: FlowResult) -> float:
    return float(np.linalg.det(res.monodromy + np.eye(2)))


class _Arc:
    """Points of the branch between ``i`` and ``i+1`` parametrised by ``s`` along the tangent at ``i``."""

    def __init__(self, br: Branch, i: int, tol: float = 1e-12):
        self.f: OrbitResidual = br.residual
        self.u0, self.u1, self.t = br.u[i], br.u[i + 1], br.tangents[i]
        self.s1 = float(self.t @ (self.u1 - self.u0))
        self.tol = tol
        self.cache: dict[float, tuple[np.ndarray, np.ndarray, FlowResult]] = {}

    def at(self, s: float) -> tuple[np.ndarray, np.ndarray, FlowResult]:
        if s not in self.cache:
            w = s / self.s1 if self.s1 != 0.0 else 0.0
            got = correct(self.f, self.u0 + w * (self.u1 - self.u0), self.t, float(self.t @ self.u0) + s,
                          tol=self.tol, max_iter=16)
            if got is None:
                raise SolverError("special point: corrector failed on the arc", {"s": s})
            self.cache[s] = (got[0], got[2], got[3])
        return self.cache[s]

    def orbit(self, s: float, info: dict[str, Any]) -> Orbit:
        u = self.at(s)[0]
        z, lam = self.f.unscale(u)
        return make_orbit(self.f.problem_at(lam), z, self.f.n_periods, self.f.t0, info)


def _root(arc: _Arc, test: Callable[[np.ndarray, np.ndarray, FlowResult], float]) -> tuple[float, float]:
    g0, g1 = test(*arc.at(0.0)), test(*arc.at(arc.s1))
    if g0 == 0.0:
        return 0.0, g0
    if g0 * g1 > 0.0:
        raise SolverError("special point: test function has no sign change on the arc", {"g": (g0, g1)})
    s = brentq(lambda ss: test(*arc.at(ss)), 0.0, arc.s1, xtol=1e-13, rtol=1e-14)
    return s, test(*arc.at(s))


def _point(kind: str, br: Branch, i: int, arc: _Arc | None, s: float | None, test_value: float,
           details: dict[str, Any]) -> SpecialPoint:
    if arc is None or s is None:
        o_a, o_b = br.orbits[i], br.orbits[i + 1]
        lam = 0.5 * (getattr(o_a.problem, br.parameter) + getattr(o_b.problem, br.parameter))
        return SpecialPoint(kind, lam, None, i, 0.5 * (o_a.multipliers + o_b.multipliers), test_value, False,
                            details)
    orb = arc.orbit(s, {"strategy": f"refined {kind}"})
    return SpecialPoint(kind, float(getattr(orb.problem, br.parameter)), orb, i, orb.multipliers, test_value, True,
                        details)


def _grazing(br: Branch, i: int) -> list[SpecialPoint]:
    a, b = br.orbits[i], br.orbits[i + 1]
    details: dict[str, Any] = {"events_before": len(a.events), "events_after": len(b.events),
                               "impacts_before": a.impacts, "impacts_after": b.impacts}
    try:
        arc = _Arc(br, i)
        n_lo, lo, hi = len(a.events), 0.0, arc.s1
        while hi - lo > 1e-12 * max(1.0, abs(arc.s1)):
            mid = 0.5 * (lo + hi)
            if len(arc.at(mid)[2].events) == n_lo:
                lo = mid
            else:
                hi = mid
        # the orbit on the side with fewer switches touches the boundary without crossing
        n_hi = len(arc.at(hi)[2].events)
        s = lo if n_lo <= n_hi else hi
        orb = arc.orbit(s, {"strategy": "refined grazing"})
        other = arc.orbit(hi if s == lo else lo, {})
        near = [(abs(g), lev) for _, g, lev in period_map(orb.problem, orb.z0, orb.n_periods, orb.t0,
                                                          monodromy=False).near_misses]
        details["boundary"] = min(near)[1] if near else float("nan")
        details["impacts_at"] = (orb.impacts, other.impacts)
        pts = [SpecialPoint("grazing", float(getattr(orb.problem, br.parameter)), orb, i, orb.multipliers,
                            orb.graze_margin, True, details)]
    except (SolverError, ParameterError) as exc:
        details["failure"] = str(exc)
        pts = [_point("grazing", br, i, None, None, float("nan"), details)]
    if a.impacts != b.impacts:
        p = pts[0]
        pts.append(SpecialPoint("impact_change", p.value, p.orbit, i, p.multipliers, p.test_value, p.refined,
                                dict(details)))
    return pts


def analyse(br: Branch) -> list[SpecialPoint]:
    """Detect and refine the special points of a branch (see the module docstring); sorted along the branch."""
    out: list[SpecialPoint] = []
    tl = br.tangents[:, 2]
    for i in range(len(br.orbits) - 1):
        a, b = br.orbits[i], br.orbits[i + 1]
        if tl[i] * tl[i + 1] < 0.0:
            det = {"parameter_extremum": "max" if tl[i] > 0.0 else "min"}
            try:
                arc = _Arc(br, i)
                try:
                    s, g = _root(arc, lambda u, J, r: _det_minus(r))
                except SolverError:
                    s, g = _root(arc, lambda u, J, r, t_ref=arc.t: float(tangent(J, t_ref)[2]))
                    det["refined_by"] = "tangent"
                out.append(_point("fold", br, i, arc, s, g, det))
            except (SolverError, ParameterError) as exc:
                det["failure"] = str(exc)
                out.append(_point("fold", br, i, None, None, float("nan"), det))
        dp_a = float(np.linalg.det(a.monodromy + np.eye(2)))
        dp_b = float(np.linalg.det(b.monodromy + np.eye(2)))
        if dp_a * dp_b < 0.0:
            try:
                arc = _Arc(br, i)
                s, g = _root(arc, lambda u, J, r: _det_plus(r))
                out.append(_point("period_doubling", br, i, arc, s, g, {}))
            except (SolverError, ParameterError) as exc:
                out.append(_point("period_doubling", br, i, None, None, float("nan"), {"failure": str(exc)}))
        complex_pair = np.iscomplexobj(a.multipliers) and abs(a.multipliers[0].imag) > 0 and \
            abs(b.multipliers[0].imag) > 0
        if complex_pair and (a.spectral_radius - 1.0) * (b.spectral_radius - 1.0) < 0.0:
            out.append(_point("neimark_sacker", br, i, None, None, float("nan"), {}))
        if len(a.events) != len(b.events):
            out.extend(_grazing(br, i))
    return out


def switch_period_doubling(br: Branch, point: SpecialPoint, *, bounds: tuple[float, float] | None = None,
                           h0: float = 0.02, h_max: float = 0.05, max_points: int = 400) -> Branch:
    """Continue the period-``2N`` branch born at a period-doubling point of ``br``.

    The predictor leaves the period-``N`` branch along the eigenvector of the multiplier -1 (the period-``2N``
    map has a pitchfork there); the new branch is followed away from the point until it meets the period-``N``
    branch again (within one step of another period doubling of ``br``, or of this one: a closed bubble), or
    leaves ``bounds``.

    Parameters
    ----------
    br : Branch
        Period-``N`` branch.
    point : SpecialPoint
        One of ``br.points("period_doubling")``, refined.
    bounds : (float, float), optional
        Parameter interval (default: that of ``br``'s values, widened by 10 %).
    h0, h_max, max_points :
        Continuation settings (scaled units).

    Returns
    -------
    Branch
        With ``n_periods = 2N``; its orbits are checked to have minimal period ``2N`` (``info["minimal"]``).

    Raises
    ------
    ParameterError
        ``point`` is not a refined period doubling.
    SolverError
        No period-``2N`` orbit near the point.
    """
    if not isinstance(point, SpecialPoint) or point.kind != "period_doubling" or point.orbit is None:
        raise ParameterError("point", point, "a refined period_doubling SpecialPoint of the branch")
    f1 = br.residual
    f2 = OrbitResidual(f1.problem, f1.parameter, 2 * f1.n_periods, f1.t0, f1.ps)
    orb = point.orbit
    lam = float(getattr(orb.problem, br.parameter))
    mu, vec = np.linalg.eig(orb.monodromy)
    e = np.real(vec[:, int(np.argmin(np.abs(mu + 1.0)))]) / f1.sc
    d = np.concatenate([e / np.linalg.norm(e), [0.0]])
    u_star = f1.scale(orb.z0, lam)
    vals = br.values
    if bounds is None:
        span = vals.max() - vals.min()
        bounds = (vals.min() - 0.1 * span, vals.max() + 0.1 * span)
    sc = f1.sc

    def period_n_gap(u: np.ndarray) -> float:
        z, lv = f2.unscale(u)
        zn = period_map(f2.problem_at(lv), z, f1.n_periods, f1.t0, monodromy=False).z
        return float(np.max(np.abs(zn - z) / sc))

    start = None
    for h in (0.05, 0.1, 0.02, 0.2):
        for sgn in (1.0, -1.0):
            got = correct(f2, u_star + sgn * h * d, sgn * d, float(sgn * d @ u_star) + h, tol=1e-11, max_iter=20)
            if got is not None and period_n_gap(got[0]) > 1e-6:
                start = (got[0], sgn * d)
                break
        if start is not None:
            break
    if start is None:
        raise SolverError("no period-2N orbit found next to the period doubling", {"value": lam})
    # the period-2N branch ends where it meets the period-N branch again (at another period doubling, or back
    # at this one: a closed bubble): there |P_N(z) - z| -> 0, linearly in the distance; stop one point after
    # a local minimum of that gap below one step (and well below its largest value on the branch)
    gaps: list[float] = []

    def stop(p: Any) -> bool:
        gaps.append(period_n_gap(p.u))
        if gaps[-1] < 1e-6:
            return True
        if len(gaps) < 4:
            return False
        g0, g1, g2 = gaps[-3:]
        return g1 < g0 and g1 < g2 and g1 < min(1.5 * p.step, 0.25 * max(gaps))

    pts, status = pseudo_arclength(f2, start[0], start[1], h0=h0, h_max=h_max, max_points=max_points,
                                   bounds=(bounds[0] / f1.ps, bounds[1] / f1.ps), stop=stop)
    new = branch_from_points(f2, pts, status)
    for o in new.orbits:
        o.info["minimal"] = o.minimal_periods()
    new.special_points = analyse(new)
    return new
