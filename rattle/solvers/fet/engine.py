"""The FET element engine: element matrices, Newton solves, aligned and fixed-mesh marches, monodromy."""

from __future__ import annotations

import itertools
import math
from typing import Any

import numpy as np
import scipy.sparse as sps
import scipy.sparse.linalg as spla

from rattle.errors import SolverError
from rattle.solution import ContactEvent
from rattle.solvers.fet.floquet import backlash_saltation
from rattle.solvers.fet.symbolic import reference_matrices
from rattle.solvers.fet.systems import Problem, kron_dofs

MAX_NEWTON = 40


# ============================================================================ engine
class Engine:
    """Element matrices, element solves and marches of one (problem, form, order)."""

    def __init__(self, problem: Problem, form: str, order: int):
        self.p = problem
        self.form = form
        self.k = k = order
        self.nn = k + 1
        n = problem.n
        ref = reference_matrices(order)
        self.ref = ref
        x, w = np.polynomial.legendre.leggauss(k + 1)
        self.xg = 0.5 * (x + 1.0)
        self.wg = 0.5 * w
        self.xg.setflags(write=False)
        V = np.vander(self.xg, k + 1, increasing=True)
        self.Ng = V @ ref["N_mono"]
        self.psig = V[:, :k] @ ref["psi_mono"]
        self.N_mono = np.array(ref["N_mono"])
        self.psi_mono = np.array(ref["psi_mono"])
        self.to_bern = np.array(ref["to_bernstein"])
        self.I = np.eye(n)
        self._cache: dict[Any, tuple] = {}
        self._mcache: dict[Any, tuple] = {}
        self.condensed_momentum = False
        self.saltation = True
        self.stops: np.ndarray | None = None
        nn = self.nn
        if form == "thesis":
            self.nz = nn * n
            self.q_idx = np.arange(nn * n).reshape(nn, n)  # Z = Q (node-major)
        else:
            self.nz = 2 * nn * n
            self.q_idx = np.arange(nn * n).reshape(nn, n)
            self.v_idx = nn * n + np.arange(nn * n).reshape(nn, n)
            self.known = np.concatenate([self.q_idx[0], self.v_idx[0]])
            self.unknown = np.setdiff1d(np.arange(self.nz), self.known)
            self.end = np.concatenate([self.q_idx[k], self.v_idx[k]])
        self._coef: dict[int, tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = {}
        self.xgrid = np.linspace(0.0, 1.0, 4 * k + 1)
        self.Vgrid = np.vander(self.xgrid, k + 1, increasing=True)

    # ------------------------------------------------------------ shape functions
    def _dvander(self, xi: np.ndarray) -> np.ndarray:
        k = self.k
        out = np.zeros((xi.size, k + 1))
        for p in range(1, k + 1):
            out[:, p] = p * xi ** (p - 1)
        return out

    def N_at(self, xi: np.ndarray) -> np.ndarray:
        return np.vander(np.atleast_1d(xi), self.k + 1, increasing=True) @ self.N_mono

    def dN_at(self, xi: np.ndarray) -> np.ndarray:
        return self._dvander(np.atleast_1d(xi)) @ self.N_mono

    def psi_at(self, xi: np.ndarray) -> np.ndarray:
        return np.vander(np.atleast_1d(xi), self.k, increasing=True) @ self.psi_mono

    # ---------------------------------------------------------- element matrices
    def matrices(self, s: int, t: float, h: float) -> tuple[np.ndarray, np.ndarray]:
        """Full element matrix and load-weight matrix of the linear law of region ``s``.

        Returns ``(E, W)``: thesis ``E = A`` (nn n × nn n) and the rows of ``A Q + W F``;
        cg ``E`` (2k n × 2 nn n) and the rows of ``E Z + W F`` (``F`` = forcing samples).
        """
        key = ("m", s, h)
        cacheable = s == 0 or self.p.time_invariant
        if cacheable and key in self._mcache:
            return self._mcache[key]
        out = self._matrices(s, t, h)
        if cacheable:
            if len(self._mcache) > 64:
                self._mcache.clear()
            self._mcache[key] = out
        return out

    def _coefficients(self, s: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Time-invariant parts of region ``s``: ``E(h) = Em1/h + E0 + h E1`` and ``W(h) = h W1``."""
        c = self._coef.get(s)
        if c is not None:
            return c
        p, ref, n = self.p, self.ref, self.p.n
        contact = p.backlash and s != 0
        C = p.C0 + (p.c if contact else 0.0)
        K = p.K0 + (p.kc if (contact and p.kfun is None) else 0.0)
        w = self.wg
        if self.form == "thesis":
            Em1 = kron_dofs(np.array(ref["D1"]), p.M)
            E0 = -kron_dofs(np.array(ref["B1"]), C)
            E1 = -kron_dofs(np.array(ref["G1"]), K)
            W1 = kron_dofs(self.Ng.T * w, self.I)
        else:
            k = self.k
            Bc, Gc = np.array(ref["Bc1"]), np.array(ref["Gc1"])
            z = np.zeros((k * n, (k + 1) * n))
            Em1 = np.zeros((2 * k * n, 2 * (k + 1) * n))
            E0 = np.block([[kron_dofs(Bc, self.I), z], [z, kron_dofs(Bc, p.M)]])
            E1 = np.block([[z, -kron_dofs(Gc, self.I)], [kron_dofs(Gc, K), kron_dofs(Gc, C)]])
            W1 = np.zeros((2 * k * n, (k + 1) * n))
            W1[k * n:] = -kron_dofs(self.psig.T * w, self.I)
        c = (Em1, E0, E1, W1)
        self._coef[s] = c
        return c

    def _matrices(self, s: int, t: float, h: float) -> tuple[np.ndarray, np.ndarray]:
        p = self.p
        Em1, E0, E1, W1 = self._coefficients(s)
        E = E0 + h * E1
        if self.form == "thesis":
            E = E + Em1 / h
        if p.backlash and s != 0 and p.kfun is not None:  # time-varying mesh stiffness k(t)
            kt = p.kt(t + h * self.xg)
            if self.form == "thesis":
                E = E - h * (self.Ng.T * (self.wg * kt)) @ self.Ng
            else:
                k = self.k
                E = E.copy()
                E[k:, : self.nn] += h * (self.psig.T * (self.wg * kt)) @ self.Ng
        return E, h * W1

    def samples(self, s: int, t: float, h: float) -> np.ndarray:
        """Forcing samples of region ``s`` at the Gauss points, flattened (g, dof) [N]."""
        p = self.p
        tg = t + h * self.xg
        F = p.forcing(tg)
        if p.backlash and s != 0 and p.b != 0.0:
            F = F + (s * p.b) * p.kt(tg).reshape(-1, 1)
        return F.ravel()

    def operator(self, s: int, t: float, h: float, cache: bool = True) -> tuple[np.ndarray, ...]:
        """IVP operator of a linear element: ``Z = Ty y0 + Tf F``, ``y1 = Sy y0 + Sf F``."""
        key = (s, h)
        cache = cache and self.p.time_invariant
        if cache:
            op = self._cache.get(key)
            if op is not None:
                return op
        E, W = self.matrices(s, t, h)
        n, k, nn = self.p.n, self.k, self.nn
        if self.form == "thesis":
            A = E
            r = slice(0, k * n)
            X = np.linalg.inv(A[r, n:])
            Ty = np.zeros((nn * n, 2 * n))
            Ty[:n, :n] = self.I
            Ty[n:, :n] = -X @ A[r, :n]
            Ty[n:, n:] = -X[:, :n]
            Tf = np.zeros((nn * n, W.shape[1]))
            Tf[n:] = -X @ W[r]
            last = slice(k * n, nn * n)
            Sy = np.vstack([Ty[last], A[last] @ Ty])
            Sf = np.vstack([Tf[last], A[last] @ Tf + W[last]])
        else:
            known, unknown = self.known, self.unknown
            X = np.linalg.inv(E[:, unknown])
            Ty = np.zeros((self.nz, 2 * n))
            Ty[known] = np.eye(2 * n)
            Ty[unknown] = -X @ E[:, known]
            Tf = np.zeros((self.nz, W.shape[1]))
            Tf[unknown] = -X @ W
            Sy, Sf = Ty[self.end], Tf[self.end]
        op = (Ty, Tf, Sy, Sf)
        if cache:
            if len(self._cache) > 64:
                self._cache.clear()
            self._cache[key] = op
        return op

    # ------------------------------------------------------------ state helpers
    def velocity(self, y: np.ndarray) -> np.ndarray:
        """Velocity part of an internal state (thesis: p̂ → M⁻¹p̂)."""
        n = self.p.n
        return self.p.Minv @ y[n:] if self.form == "thesis" else y[n:]

    def to_qv(self, y: np.ndarray) -> np.ndarray:
        n = self.p.n
        return np.concatenate([y[:n], self.velocity(y)])

    def from_qv(self, y: np.ndarray) -> np.ndarray:
        n = self.p.n
        return np.concatenate([y[:n], self.p.M @ y[n:]]) if self.form == "thesis" else np.array(y, dtype=float)

    # ------------------------------------------------------------- event search
    def first_exit(self, qn: np.ndarray, s: int) -> tuple[float, int] | None:
        """First ξ in (0, 1] where the element polynomial leaves region ``s``, and the new region.

        Bernstein hull test first (no exit possible if the hull stays inside); otherwise the
        polynomial is sampled on a grid, the first outward sign change is refined by a
        safeguarded Newton iteration, and grid cells with an interior maximum of the outward
        distance are checked too, so that a short excursion between two samples is not missed.
        """
        b = self.p.b
        beta = self.to_bern @ qn  # Bernstein coefficients: their hull bounds q_h on the element
        if s == 0:
            if beta.max() <= b and beta.min() >= -b:
                return None
            levels = ((b, 1, 1.0), (-b, -1, -1.0))  # (level, new region, outward direction of q)
        else:
            if (s * beta).min() >= b:
                return None
            levels = ((s * b, 0, -float(s)),)
        a = self.N_mono @ qn  # monomial coefficients, increasing powers
        qg = self.Vgrid @ a
        best: tuple[float, int] | None = None
        for level, new, direction in levels:
            xi = _first_crossing(a, qg, self.xgrid, level, direction)
            if xi is not None and (best is None or xi < best[0]):
                best = (xi, new)
        return best

    def all_switches(self, qn: np.ndarray) -> list[float]:
        """Every ξ in (0, 1) where the polynomial crosses ±b (for the fixed mesh)."""
        b = self.p.b
        a = self.N_mono @ qn
        out = []
        for level in (b, -b):
            c = a.copy()
            c[0] -= level
            out.extend(x for x in _real_roots01(c) if 1e-13 < x < 1.0 - 1e-13)
        return sorted(out)

    # ============================================================ aligned march
    def march_aligned(self, t0: float, t1: float, y0: np.ndarray, h: float, h_free: float,
                      monodromy: bool = False, max_elements: int = 10_000_000, dense: bool = False):
        p = self.p
        n = p.n
        t = t0
        y = np.array(y0, dtype=float)
        s = p.region(y[0], self.velocity(y)[0]) if p.backlash else 0
        ts, ys, events = [t0], [y.copy()], []
        dense_t: list[np.ndarray] = []
        dense_y: list[np.ndarray] = []
        Phi = np.eye(2 * n) if monodromy else None
        n_el = 0
        n_cut = 0
        tiny_cuts = 0
        tiny = 1e-14 * max(abs(t0), abs(t1), t1 - t0)
        next_bp = self._next_breakpoint(t, t1)
        while t1 - t > tiny:
            hh = h if s != 0 or not p.backlash else h_free
            t_end = min(t + hh, t1, next_bp)
            he = t_end - t
            Ty, Tf, Sy, Sf = self.operator(s, t, he)
            F = self.samples(s, t, he)
            Z = Ty @ y + Tf @ F
            ex = self.first_exit(Z[: self.nn], s) if p.backlash and p.b > 0.0 else None
            event = None
            if ex is None:
                y_new = Sy @ y + Sf @ F
            else:
                xi, new_s = ex
                level = p.b if (new_s == 1 or (s == 1 and new_s == 0)) else -p.b
                direction = 1.0 if (new_s == 1 or s == -1) else -1.0
                he, Z, y_new, (Ty, Tf, Sy, Sf) = self._cut(s, t, he, xi, y, level, direction)
                y_new[0] = level
                event = (new_s, level)
                n_cut += 1
            if dense:
                dense_t.append(t + he * self.ref["nodes"][1:-1])
                dense_y.append(self._interior(Z, he))
            if monodromy:
                Phi = Sy @ Phi
            if ex is None:
                t = t_end  # exactly (stops, breakpoints and t1 are hit without round-off)
                if t_end == next_bp:
                    next_bp = self._next_breakpoint(t, t1)
            else:
                t = t + he
                tiny_cuts = tiny_cuts + 1 if he < 1e-9 * h else 0
                if tiny_cuts > 100:
                    raise SolverError("FET march: contact switches accumulate (chattering or grazing contact)",
                                      {"t": t, "n_events": len(events) + 1, "region": s})
            if self.condensed_momentum:
                y_new[n:] = self._condensed_end_momentum(Z, he)
            y = y_new
            if event is not None:
                new_s, level = event
                v = float(self.velocity(y)[0])
                entered = new_s != 0
                side = new_s if entered else s
                events.append(ContactEvent(t=t, side=int(side), entered=entered, velocity=v))
                if monodromy and self.saltation:
                    Phi = backlash_saltation(entered, p.c, p.m, momentum=self.form == "thesis") @ Phi
                s = new_s
                next_bp = self._next_breakpoint(t, t1)
            ts.append(t)
            ys.append(y.copy())
            n_el += 1
            if n_el > max_elements:
                raise SolverError("FET march: more elements than max_elements (chattering contact or h too small?)",
                                  {"t": t, "n_elements": n_el, "n_events": len(events)})
        return {"t": np.array(ts), "y": np.array(ys), "events": events, "monodromy": Phi, "n_elements": n_el,
                "n_cut": n_cut, "dense": (dense_t, dense_y)}

    def _condensed_end_momentum(self, Z: np.ndarray, h: float) -> np.ndarray:
        """``M q̇_h`` at the right end of the element (the OCR's boundary term; thesis form only)."""
        n, k = self.p.n, self.k
        Q = Z[: self.nn * n].reshape(self.nn, n)
        return self.p.M @ ((np.array(self.ref["deriv"])[k] @ Q) / h)

    def _next_breakpoint(self, t: float, t1: float) -> float:
        bp = self.p.breakpoints(t, t1)
        bp = bp[bp > t]
        nxt = float(bp.min()) if bp.size else math.inf
        if self.stops is not None:
            j = int(np.searchsorted(self.stops, t, side="right"))
            if j < self.stops.size:
                nxt = min(nxt, float(self.stops[j]))
        return nxt

    def _interior(self, Z: np.ndarray, h: float) -> np.ndarray:
        """(q, v) at the interior Lagrange nodes of an element (for dense output)."""
        n, k = self.p.n, self.k
        Q = Z[self.q_idx[1:k].ravel()].reshape(k - 1, n)
        if self.form == "cg":
            V = Z[self.v_idx[1:k].ravel()].reshape(k - 1, n)
        else:
            Qall = Z[: self.nn * n].reshape(self.nn, n)
            V = (np.array(self.ref["deriv"])[1:k] @ Qall) / h
        return np.hstack([Q, V])

    def _cut(self, s: int, t: float, h_full: float, xi: float, y: np.ndarray, level: float, direction: float):
        """Shorten the element so that its end value lies on the switch level (to round-off).

        Newton on the element length ``h*`` with ``dq_end/dh* ≈ q'_end`` (quadratic-like
        convergence from the polynomial root ``ξ h``); a bracketing search is the fallback.
        ``direction`` is +1 when the exit is upward through ``level``, -1 when downward.
        """

        def solve(he):
            op = self.operator(s, t, he, cache=False)
            F = self.samples(s, t, he)
            return op[0] @ y + op[1] @ F, op[2] @ y + op[3] @ F, op

        he = xi * h_full
        history = []
        best = None
        for _ in range(10):
            Z, y1, op = solve(he)
            phi = y1[0] - level
            history.append((float(he), float(phi)))
            scale = max(abs(level), float(np.max(np.abs(Z[: self.nn]))))
            if best is None or abs(phi) < abs(best[0]):
                best = (phi, he, Z, y1, op)
            if abs(phi) <= 2e-15 * scale:
                return he, Z, y1, op
            v = float(self.velocity(y1)[0])
            if v == 0.0 or not np.isfinite(v):
                break
            step = -phi / v
            if abs(step) <= 1e-12 * he:  # stagnation at round-off
                return best[1], best[2], best[3], best[4]
            he_new = he + step
            if not (0.0 < he_new <= h_full * (1 + 1e-12)):
                break
            he = min(he_new, h_full)
        if best is not None and abs(best[0]) <= 1e-13 * max(abs(level), 1e-300):
            return best[1], best[2], best[3], best[4]
        # fallback: first inside -> outside sign change on a grid, then Brent
        from scipy.optimize import brentq

        def phi_of(he):
            return solve(he)[1][0] - level

        grid = np.unique(np.concatenate([np.linspace(0.0, h_full, 17)[1:], [hh for hh, _ in history if hh > 0]]))
        lo = None
        for hh in grid:
            ph = direction * phi_of(hh)
            if ph < 0.0:
                lo = hh
            elif lo is not None or ph > 0.0:
                a = lo if lo is not None else 1e-9 * h_full
                if direction * phi_of(a) >= 0.0:
                    break
                he = brentq(phi_of, a, hh, xtol=1e-15 * h_full, rtol=4 * np.finfo(float).eps)
                Z, y1, op = solve(he)
                return he, Z, y1, op
        raise SolverError("FET: could not locate a contact switch inside an element",
                          {"t": t, "h": h_full, "xi_guess": xi, "history": history, "level": level})

    # ================================================ piecewise (fixed-mesh) element
    def residual(self, t: float, h: float, Z: np.ndarray, jacobian: str = "consistent"):
        """Element residual and Jacobian with the backlash load integrated piecewise (eqs 3.30-3.43).

        Returns ``(R, J, switches)``; thesis rows are ``A Q + P + G`` (all k+1 node rows),
        cg rows are the 2k test rows.  ``switches`` lists (ξ*, entering, side).
        """
        p = self.p
        E, W = self.matrices(0, t, h)
        F = self.samples(0, t, h)
        R = E @ Z + W @ F
        J = E.copy()
        switches: list[tuple[float, bool, int]] = []
        if not p.backlash:
            return R, J, switches
        qn = Z[: self.nn]
        b = p.b
        cuts = [0.0, *self.all_switches(qn), 1.0] if b > 0.0 else [0.0, 1.0]
        a = self.N_mono @ qn
        xgs, wgs = self.xg, self.wg
        regions = []
        for xa, xb in itertools.pairwise(cuts):
            qm = _horner(a, 0.5 * (xa + xb))
            regions.append(1 if b == 0.0 else (1 if qm > b else (-1 if qm < -b else 0)))
        for j, (xa, xb) in enumerate(itertools.pairwise(cuts)):
            s = regions[j]
            if s == 0 or xb <= xa:
                continue
            xi = xa + (xb - xa) * xgs
            wq = (xb - xa) * wgs * h  # dt weights
            Nq = self.N_at(xi)
            dNq = self.dN_at(xi) / h
            kq = p.kt(t + h * xi)
            q = Nq @ qn
            if self.form == "thesis":
                g = kq * (q - s * b) + p.c * (dNq @ qn)
                R = R - Nq.T @ (wq * g)
                J = J - (Nq.T * (wq * kq)) @ Nq - p.c * (Nq.T * wq) @ dNq
            else:
                vn = Z[self.v_idx[:, 0]]
                g = kq * (q - s * b) + p.c * (Nq @ vn)
                psq = self.psi_at(xi)
                k = self.k
                R[k:] += psq.T @ (wq * g)
                J[k:, : self.nn] += (psq.T * (wq * kq)) @ Nq
                J[k:, self.nn:] += p.c * (psq.T * wq) @ Nq
            # moving limits: event-time terms (contact-only damping makes g jump by c·velocity)
            for lim, is_lower in ((xa, True), (xb, False)):
                if lim in (0.0, 1.0):
                    continue
                switches.append((lim, is_lower, s))
                if jacobian != "consistent" or p.c == 0.0:
                    continue
                Nl = self.N_at(np.array([lim]))[0]
                dql = float(self.dN_at(np.array([lim]))[0] @ qn) / h
                if dql == 0.0:
                    continue
                sign = -1.0 if is_lower else 1.0
                if self.form == "thesis":
                    J = J + sign * p.c * np.outer(Nl, Nl)
                else:
                    vl = float(Nl @ Z[self.v_idx[:, 0]])
                    psl = self.psi_at(np.array([lim]))[0]
                    J[self.k:, : self.nn] += -sign * p.c * (vl / dql) * np.outer(psl, Nl)
        switches.sort()
        return R, J, switches

    def fixed_step(self, t: float, h: float, y: np.ndarray, jacobian: str, tol: float):
        """One element of the fixed mesh: linear fast path, else Newton with piecewise integration."""
        p = self.p
        n, k, nn = p.n, self.k, self.nn
        s = p.region(y[0], self.velocity(y)[0]) if p.backlash else 0
        Ty, Tf, Sy, Sf = self.operator(s, t, h)
        F = self.samples(s, t, h)
        Z = Ty @ y + Tf @ F
        if not p.backlash or self.first_exit(Z[:nn], s) is None:
            return Z, Sy @ y + Sf @ F, 0, []
        # Newton on the unknown nodal values
        if self.form == "thesis":
            rows = np.arange(k * n)
            unknown = np.arange(n, nn * n)
        else:
            rows = np.arange(2 * k * n)
            unknown = self.unknown
        hist = []
        nq = k * n  # the first k n unknowns are nodal displacements (both forms)
        qs = max(float(np.max(np.abs(Z[: nn * n]))), p.b, 1e-300)
        vs = max(float(np.max(np.abs(Z[nn * n:]))), 1e-300) if self.form == "cg" else 1.0
        it = 0
        for it in range(1, MAX_NEWTON + 1):  # noqa: B007 (it is returned)
            R, J, sw = self.residual(t, h, Z, jacobian)
            Rr = R[rows].copy()
            if self.form == "thesis":
                Rr[:n] += y[n:]
            hist.append(float(np.max(np.abs(Rr))))
            dZ = np.linalg.solve(J[np.ix_(rows, unknown)], -Rr)
            Z[unknown] += dZ
            ok = np.max(np.abs(dZ[:nq])) <= tol * qs
            if self.form == "cg":
                ok = ok and np.max(np.abs(dZ[nq:])) <= tol * vs
            if ok:
                R, J, sw = self.residual(t, h, Z, jacobian)
                break
        else:
            raise SolverError("FET fixed mesh: Newton did not converge on an element",
                              {"t": t, "h": h, "residual_history": hist})
        if self.form == "thesis":
            y1 = np.concatenate([Z[k * n: nn * n], R[k * n: nn * n]])
        else:
            y1 = np.concatenate([Z[self.q_idx[k]], Z[self.v_idx[k]]])
        return Z, y1, it, sw

    def element_transfer(self, t: float, h: float, J: np.ndarray) -> np.ndarray:
        """Transfer matrix ∂y_{i+1}/∂y_i of one element from its (consistent) Jacobian."""
        n, k, nn = self.p.n, self.k, self.nn
        if self.form == "thesis":
            r = slice(0, k * n)
            Ju = J[r, n:]
            rhs = np.zeros((k * n, 2 * n))
            rhs[:, :n] = -J[r, :n]
            rhs[:n, n:] = -np.eye(n)
            dQu = np.linalg.solve(Ju, rhs)
            dQ = np.vstack([np.hstack([np.eye(n), np.zeros((n, n))]), dQu])
            last = slice(k * n, nn * n)
            return np.vstack([dQ[last], J[last] @ dQ])
        known, unknown = self.known, self.unknown
        dZu = np.linalg.solve(J[:, unknown], -J[:, known])
        dZ = np.zeros((self.nz, 2 * n))
        dZ[known] = np.eye(2 * n)
        dZ[unknown] = dZu
        end = np.concatenate([self.q_idx[k], self.v_idx[k]])
        return dZ[end]

    def march_fixed(self, nodes: np.ndarray, y0: np.ndarray, jacobian: str, tol: float, monodromy: bool = False):
        p = self.p
        y = np.array(y0, dtype=float)
        ys = [y.copy()]
        events = []
        n_newton = 0
        n_nonlinear = 0
        Phi = np.eye(2 * p.n) if monodromy else None
        s_prev = p.region(y[0], self.velocity(y)[0]) if p.backlash else 0
        for ta, tb in itertools.pairwise(nodes):
            h = tb - ta
            Z, y1, its, sw = self.fixed_step(ta, h, y, jacobian, tol)
            n_newton += its
            n_nonlinear += its > 0
            if monodromy:
                if its == 0:
                    Phi = self.operator(p.region(y[0], self.velocity(y)[0]) if p.backlash else 0, ta, h)[2] @ Phi
                else:
                    _, J, _ = self.residual(ta, h, Z, jacobian)
                    Phi = self.element_transfer(ta, h, J) @ Phi
            for xi, is_lower, side in sw:
                te = ta + xi * h
                if self.form == "thesis":
                    v = float(self.dN_at(np.array([xi]))[0] @ Z[: self.nn]) / h
                else:
                    v = float(self.N_at(np.array([xi]))[0] @ Z[self.v_idx[:, 0]])
                events.append(ContactEvent(t=te, side=int(side), entered=bool(is_lower), velocity=v))
            # a switch exactly at a node
            s_new = p.region(y1[0], self.velocity(y1)[0]) if p.backlash else 0
            if p.backlash and not sw and s_new != s_prev:
                entered = s_new != 0
                events.append(ContactEvent(t=tb, side=int(s_new if entered else s_prev), entered=entered,
                                           velocity=float(self.velocity(y1)[0])))
            s_prev = s_new
            if self.condensed_momentum:
                y1[p.n:] = self._condensed_end_momentum(Z, h)
            y = y1
            ys.append(y.copy())
        events.sort(key=lambda e: e.t)
        return {"t": np.array(nodes), "y": np.array(ys), "events": events, "monodromy": Phi,
                "n_newton": n_newton, "n_nonlinear": n_nonlinear}

    # =========================================================== global periodic
    def periodic_global(self, nodes: np.ndarray, X0: np.ndarray, jacobian: str, tol: float, max_iter: int):
        """Assemble every element of one period with periodic BCs and solve by sparse Newton (eq 3.27).

        Elements whose polynomial stays inside one contact region (Bernstein hull test) are
        linear and evaluated in one batch per region; only elements that contain a switch
        go through the piecewise integration of :meth:`residual`.
        """
        p = self.p
        n, k, nn = p.n, self.k, self.nn
        ne = nodes.size - 1
        n_nodes = ne * k
        per_node = n if self.form == "thesis" else 2 * n
        n_unk = n_nodes * per_node
        g = (np.arange(ne)[:, None] * k + np.arange(nn)[None, :]) % n_nodes  # (ne, nn) global nodes
        if self.form == "thesis":
            MAP = (g[:, :, None] * n + np.arange(n)[None, None, :]).reshape(ne, -1)
            RIDX = MAP
        else:
            qpart = (g[:, :, None] * 2 * n + np.arange(n)[None, None, :]).reshape(ne, -1)
            MAP = np.hstack([qpart, qpart + n])
            RIDX = np.arange(ne * 2 * k * n).reshape(ne, 2 * k * n)
        hs = np.diff(nodes)
        uniform = bool(np.allclose(hs, hs[0], rtol=1e-12, atol=0.0))
        tg = nodes[:-1, None] + hs[:, None] * self.xg[None, :]
        F0 = p.forcing(tg.ravel()).reshape(ne, -1)  # (ne, ng n): the forcing never changes in Newton
        KB = (p.b * p.kt(tg.ravel()).reshape(ne, -1)) if p.backlash else None
        nrow = RIDX.shape[1]
        rr = np.repeat(RIDX[:, :, None], MAP.shape[1], axis=2)
        cc = np.repeat(MAP[:, None, :], nrow, axis=1)

        def classify(Zall):
            if not p.backlash:
                return np.zeros(ne, dtype=int)
            if p.b == 0.0:
                return np.ones(ne, dtype=int)
            beta = Zall[:, :nn] @ self.to_bern.T
            reg = np.full(ne, 2)  # 2: may contain a switch
            reg[np.all(beta >= p.b, axis=1)] = 1
            reg[np.all(beta <= -p.b, axis=1)] = -1
            reg[np.all(np.abs(beta) <= p.b, axis=1)] = 0
            return reg

        def evaluate(X):
            Zall = X[MAP]
            reg = classify(Zall)
            Rall = np.empty((ne, nrow))
            Jall = np.empty((ne, nrow, MAP.shape[1]))
            for s in (-1, 0, 1):
                sel = np.nonzero(reg == s)[0]
                if sel.size == 0:
                    continue
                Fs = F0[sel] + (s * KB[sel] if (p.backlash and s != 0) else 0.0)
                if uniform and (s == 0 or p.time_invariant):
                    E, W = self.matrices(s, nodes[0], hs[0])
                    Rall[sel] = Zall[sel] @ E.T + Fs @ W.T
                    Jall[sel] = E
                else:
                    for j, e in enumerate(sel):
                        E, W = self._matrices(s, nodes[e], hs[e])
                        Rall[e] = E @ Zall[e] + W @ Fs[j]
                        Jall[e] = E
            for e in np.nonzero(reg == 2)[0]:
                Re, Je, _ = self.residual(nodes[e], hs[e], Zall[e], jacobian)
                Rall[e] = Re
                Jall[e] = Je
            R = np.bincount(RIDX.ravel(), weights=Rall.ravel(), minlength=n_unk)
            J = sps.csc_matrix((Jall.ravel(), (rr.ravel(), cc.ravel())), shape=(n_unk, n_unk))
            return R, J, Jall

        X = np.array(X0, dtype=float)
        hist, steps = [], []
        converged = False
        it = 0
        R, J, Jall = evaluate(X)
        for it in range(1, max_iter + 1):  # noqa: B007 (it is returned)
            rn = float(np.max(np.abs(R)))
            hist.append(rn)
            try:
                dX = spla.splu(J).solve(-R)
            except RuntimeError as err:
                raise SolverError("FET periodic: singular global Jacobian",
                                  {"residual_history": hist, "error": str(err)}) from None
            lam = 1.0
            for _ in range(10):  # backtracking on the residual norm
                Xt = X + lam * dX
                Rt, Jt, Jallt = evaluate(Xt)
                if float(np.max(np.abs(Rt))) <= (1 - 1e-4 * lam) * rn or rn == 0.0:
                    break
                lam *= 0.5
            X, R, J, Jall = Xt, Rt, Jt, Jallt
            step = float(np.max(np.abs(dX)))
            steps.append(step)
            if step <= tol * max(float(np.abs(X).max()), 1e-300):
                converged = True
                break
        if not converged:
            raise SolverError("FET periodic: no periodic orbit found (Newton did not converge)",
                              {"residual_history": hist, "step_history": steps, "iterations": max_iter})
        hist.append(float(np.max(np.abs(R))))
        return X, list(Jall), list(MAP), {"residual_history": hist, "step_history": steps, "newton_iterations": it}


def _horner(c: np.ndarray, x: float) -> float:
    r = 0.0
    for a in c[::-1]:
        r = r * x + a
    return float(r)


def _first_crossing(a: np.ndarray, qg: np.ndarray, xg: np.ndarray, level: float, direction: float) -> float | None:
    """First ξ in (0, 1] where ``direction·(q(ξ) − level)`` becomes positive (``q`` monomial coeffs ``a``).

    ``qg`` holds q on the grid ``xg``.  A sign change on the grid is refined by Newton's method kept
    inside its bracket; a grid cell whose neighbours are both inside but whose interior maximum of the
    outward distance is positive (a short excursion) is found by maximising on that cell.
    """
    d = direction * (qg - level)
    c = [direction * float(x) for x in a]
    c[0] -= direction * level
    deg = len(c) - 1
    dc = [p * c[p] for p in range(1, deg + 1)]
    ddc = [p * dc[p] for p in range(1, deg)]

    def ev(coef: list[float], x: float) -> float:
        r = 0.0
        for v in reversed(coef):
            r = r * x + v
        return r

    # the first sample (ξ = 0) is the element's start: right after a switch it lies on the level and may be
    # outside by round-off, which is not a crossing; the search starts at the second sample
    out = np.nonzero(d[1:] > 0.0)[0] + 1
    j_end = int(out[0]) if out.size else xg.size  # first grid sample outside
    lo_hi = None
    tol_near = 1e-3 * (abs(level) + float(np.max(np.abs(qg))))
    for j in range(1, min(j_end, xg.size - 1)):
        if d[j] >= d[j - 1] and d[j] >= d[j + 1] and d[j] > -tol_near:
            # possible excursion in (x_{j-1}, x_{j+1}): maximise the distance by Newton on its slope
            x0, x1, x = float(xg[j - 1]), float(xg[j + 1]), float(xg[j])
            for _ in range(30):
                cv = ev(ddc, x) if ddc else 0.0
                if cv >= 0.0:
                    break
                xn = x - ev(dc, x) / cv
                if not (x0 <= xn <= x1) or abs(xn - x) <= 1e-15:
                    x = min(max(xn, x0), x1)
                    break
                x = xn
            if ev(c, x) > 0.0 and x > x0:
                lo_hi = (x0, x)
                break
    if lo_hi is None:
        if j_end >= xg.size:
            return None
        lo_hi = (float(xg[j_end - 1]), float(xg[j_end]))
    lo, hi = lo_hi
    flo, fhi = ev(c, lo), ev(c, hi)
    if flo > 0.0:  # outside already at the cell start (round-off right after a switch)
        return None if lo == 0.0 else lo
    x = lo - flo * (hi - lo) / (fhi - flo) if fhi != flo else 0.5 * (lo + hi)
    for _ in range(60):  # Newton kept inside the bracket, bisection as the fallback
        f = ev(c, x)
        if f > 0.0:
            hi = x
        elif f < 0.0:
            lo = x
        else:
            break
        g = ev(dc, x)
        xn = x - f / g if g != 0.0 else 0.5 * (lo + hi)
        if not (lo <= xn <= hi):
            xn = 0.5 * (lo + hi)
        if abs(xn - x) <= 2e-16 * max(1.0, abs(x)) or hi - lo <= 4e-16:
            x = xn
            break
        x = xn
    return float(x) if x > 1e-12 else None


def _real_roots01(c: np.ndarray) -> list[float]:
    """Real roots in (1e-12, 1] of the polynomial with increasing-power coefficients ``c``, polished."""
    deg = c.size - 1
    while deg > 0 and c[deg] == 0.0:
        deg -= 1
    if deg < 1:
        return []
    cc = c[: deg + 1]
    if deg == 1:
        r = [-cc[0] / cc[1]]
    elif deg == 2:
        a2, a1, a0 = cc[2], cc[1], cc[0]
        disc = a1 * a1 - 4 * a2 * a0
        if disc < 0:
            return []
        qq = -0.5 * (a1 + math.copysign(math.sqrt(disc), a1))
        r = [qq / a2] + ([a0 / qq] if qq != 0 else [])
    else:
        comp = np.zeros((deg, deg))
        comp[0, :] = -cc[deg - 1::-1] / cc[deg]
        comp[np.arange(1, deg), np.arange(deg - 1)] = 1.0
        ev = np.linalg.eigvals(comp)
        scale = max(1.0, float(np.max(np.abs(ev))))
        r = [float(z.real) for z in ev if abs(z.imag) <= 1e-7 * scale]
    out = []
    dc = cc[1:] * np.arange(1, deg + 1)
    for x in r:
        if not (-1e-9 < x < 1.0 + 1e-9):
            continue
        for _ in range(3):  # Newton polish
            d = _horner(dc, x)
            if d == 0.0:
                break
            x = x - _horner(cc, x) / d
        if 1e-12 < x <= 1.0 + 1e-12:
            out.append(float(min(x, 1.0)))
    return sorted(out)

