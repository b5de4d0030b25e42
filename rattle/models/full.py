"""Full coupled model: the baseline plus every unladen gear with its own DOF and backlash contact.

Governing equations (Zhao 2002, §2.5.1, eq 2.12, written in the sign
convention of :mod:`rattle.conventions`).  The baseline of :mod:`rattle.models.baseline`
is kept, except that each selected unladen pair ``j`` is no longer lumped onto
its driving station ``d_j``: its loose gear gets an angle ``psi_j``.  With

.. math::

    q_j = r_{b,d,j}\\,\\theta_{d_j} - r_{b,g,j}\\,\\psi_j ,\\qquad
    f_j = \\begin{cases} k_j(q_j - b_j) + c_j\\dot q_j & q_j > b_j\\\\
                         0 & |q_j| \\le b_j\\\\
                         k_j(q_j + b_j) + c_j\\dot q_j & q_j < -b_j \\end{cases}
    \\quad\\text{(eq 2.11, 2.15)}

the equations are

.. math::

    M\\ddot\\theta + C\\dot\\theta + K\\theta + \\tau_{cl}(\\theta_e-\\theta_h)(e_e-e_h)
      = \\tau(t) e_e + f_0 - \\sum_j f_j\\,r_{b,d,j}\\,e_{d_j},\\qquad
    I_j\\ddot\\psi_j = f_j\\,r_{b,g,j} - \\tau_{d,j} .

For the 4-DOF model of Zhao (2002), Fig 2.11 (speed 1, rattle pair 2, rigid
shafts) these are exactly eq 2.12 with ``q`` of opposite sign.  The decoupled
variant (§2.5.1, eqs 2.16-2.21) lumps the loose gear (eq 2.19), solves the
baseline alone and then the SDOF of each pair

.. math::

    m_e\\ddot q + f(q, \\dot q) = m_e r_{b,d}\\ddot\\theta_d(t) + \\tau_d / r_{b,g},
    \\qquad m_e = I_j / r_{b,g}^2 ,

driven by the baseline's driving-member acceleration (eq 2.10/2.21).

Contact switches are located by the event-restart integrator of
:mod:`rattle.solvers.piecewise` (:class:`FullDynamics` is one of its gap systems) and the
integration restarts at each one with the law of the new region, so no step
ever spans a discontinuity of the contact force (the damping term jumps by
``c q'`` at a switch).  The clutch law is continuous (only its slope changes), so
its stage changes are not located.  A double crossing inside one step (a graze)
is recovered from the extremum of its gap beyond the flank; ``max_step`` (default
1e-4 s, below the ~1.5e-4 s half period of a contact) keeps one extremum per step.
With ``b_j = 0`` the law is linear and no events are needed.
"""


from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from rattle.components.contact import BacklashContact
from rattle.conventions import FREE
from rattle.errors import ParameterError
from rattle.models.baseline import (
    BaselineDynamics,
    BaselineModel,
    DrivingGear,
    assemble_baseline,
)
from rattle.transmission.spec import Transmission


@dataclass(frozen=True, eq=False)
class FullModel:
    """Baseline plus loose gears with backlash (build with :func:`build_full`).

    Attributes
    ----------
    baseline : BaselineModel
        The baseline with the selected pairs *not* lumped (their inertia and drag are on the loose DOFs).
    gears : tuple of DrivingGear
        The selected unladen pairs (driving station, radii, loose inertia, backlash, stiffness, ...).
    contacts : tuple of BacklashContact
        Contact law of each selected pair.
    dof_names : tuple of str
        Physical DOFs: the baseline's, then ``"loose <pair>"`` for each selected pair.
    """

    baseline: BaselineModel
    gears: tuple[DrivingGear, ...]
    contacts: tuple[BacklashContact, ...]
    dof_names: tuple[str, ...]

    @property
    def pairs(self) -> tuple[int, ...]:
        """Ids of the pairs with their own DOF."""
        return tuple(g.pair for g in self.gears)

    @property
    def n_dof(self) -> int:
        """Physical DOFs (baseline + loose gears)."""
        return self.baseline.n_dof + len(self.gears)

    @property
    def rigid_mode(self) -> np.ndarray:
        """Rigid-body rotation over the physical DOFs (loose gears turning in mesh)."""
        r = self.baseline.rigid_mode
        return np.concatenate([r, [r[g.dof] * g.ratio for g in self.gears]])

    @property
    def M(self) -> np.ndarray:
        """Physical inertia matrix [kg·m²]."""
        nb = self.baseline.n_dof
        M = np.zeros((self.n_dof, self.n_dof))
        M[:nb, :nb] = self.baseline.M
        for j, g in enumerate(self.gears):
            M[nb + j, nb + j] = g.driven_inertia
        return M

    def gap_matrix(self) -> np.ndarray:
        """``G`` with ``q = G @ theta_full`` [m/rad], shape (n_pairs, n_dof)."""
        nb = self.baseline.n_dof
        G = np.zeros((len(self.gears), self.n_dof))
        for j, g in enumerate(self.gears):
            G[j, g.dof] = g.rb_driving
            G[j, nb + j] = -g.rb_driven
        return G

    def static_gap(self) -> np.ndarray:
        """Default initial ``q`` of each pair [m]: resting on the flank that carries its static force.

        A pair whose static contact force (drag plus the loose gear's share of the mean
        acceleration) is zero starts in the middle of its backlash (``q = 0``).
        """
        out = []
        a0 = self.baseline.mean_acceleration
        r = self.baseline.rigid_mode
        for g in self.gears:
            f = (g.driven_inertia * r[g.dof] * g.ratio * a0 + g.drag_torque) / g.rb_driven
            if f == 0.0 and g.backlash > 0.0:
                out.append(0.0)
            else:
                out.append(math.copysign(g.backlash, f) + f / g.stiffness)
        return np.array(out)

    def initial_state(self, kind: str | None = None, q0: ArrayLike | None = None) -> np.ndarray:
        """Physical initial state ``[theta, psi, theta', psi']``.

        Parameters
        ----------
        kind : {"equilibrium", "windup", "rest"}, optional
            Baseline initial state (see :meth:`BaselineModel.initial_state`); default the transmission's
            ``excitation.initial_state``, as for the baseline and the decoupled model.
        q0 : float or array_like, optional
            Initial gap of each pair [m]; default :meth:`static_gap` (``"equilibrium"``, ``"windup"``: the
            static shape) or 0 (``"rest"``).  Loose gears start with ``q' = 0``.
        """
        if kind is None:
            kind = self.baseline.transmission.excitation.initial_state
        yb = self.baseline.initial_state(kind)
        nb = self.baseline.n_dof
        th, om = yb[:nb], yb[nb:]
        p = len(self.gears)
        if q0 is None:
            q = self.static_gap() if kind != "rest" else np.zeros(p)
        else:
            try:
                arr = np.asarray(q0, dtype=float)
            except (TypeError, ValueError):
                raise ParameterError("q0", q0, f"a float or {p} initial gaps [m], one per pair") from None
            if arr.ndim > 1 or arr.size not in (1, p) or not np.all(np.isfinite(arr)):
                raise ParameterError("q0", q0, f"a finite float or {p} finite initial gaps [m], one per pair")
            q = np.broadcast_to(arr.reshape(-1), (p,)).copy()
        psi = np.array([(g.rb_driving * th[g.dof] - qj) / g.rb_driven for g, qj in zip(self.gears, q, strict=True)])
        dpsi = np.array([g.rb_driving * om[g.dof] / g.rb_driven for g in self.gears])
        return np.concatenate([th, psi, om, dpsi])


def check_pairs(tr: Transmission, speed: int, pairs: Any) -> tuple[int, ...]:
    cfg = tr.speed(speed)
    unl = tuple(r.pair for r in cfg.unladen)
    if pairs is None:
        return unl
    try:
        ps = tuple(pairs)
    except TypeError:
        ps = (pairs,)
    if not ps or any(isinstance(x, bool) or not isinstance(x, int) or x not in unl for x in ps) \
            or len(set(ps)) != len(ps):
        raise ParameterError("pairs", pairs, f"None or distinct unladen pairs of speed {speed}: {list(unl)}")
    return tuple(sorted(ps))


def build_full(
    transmission: Transmission,
    speed: int,
    pairs: tuple[int, ...] | None = None,
    shafts: str = "rigid",
    n_modes: int | None = 3,
    mesh: str = "constant",
) -> FullModel:
    """Assemble the full coupled model of one speed.

    Parameters
    ----------
    transmission : Transmission
        Validated description.
    speed : int
        Engaged speed.
    pairs : tuple of int, optional
        Unladen pairs that get their own DOF and backlash (default: all four); the others stay lumped.
    shafts, n_modes, mesh
        As in :func:`rattle.models.baseline.build_baseline` (``mesh`` is the laden pair's stiffness; the
        unladen contacts use their constant mean stiffness).

    Returns
    -------
    FullModel
    """
    if not isinstance(transmission, Transmission):
        raise ParameterError("transmission", type(transmission).__name__, "a rattle.transmission.spec.Transmission")
    ps = check_pairs(transmission, speed, pairs)
    base = assemble_baseline(transmission, speed, shafts, n_modes, mesh, ps)
    gears = tuple(base.driver(p) for p in ps)
    contacts = tuple(BacklashContact(g.stiffness, g.damping, g.backlash) for g in gears)
    names = base.dof_names + tuple(f"loose {g.pair}" for g in gears)
    return FullModel(baseline=base, gears=gears, contacts=contacts, dof_names=names)


# ------------------------------------------------------------------------------------------ dynamics
class FullDynamics:
    """First-order system ``y = [x, x']``, ``x = [z, psi]``, with one smooth law per region set.

    A gap system of :func:`rattle.solvers.piecewise.integrate_piecewise`: ``b`` (half backlashes
    [m]), ``fun(regime)``, ``jac(regime)``, ``gaps(y) -> (q [m], q' [m/s])`` with ``q = H x``, and
    ``pair_ids`` (the pair id of each gap, the ``ContactEvent.pair`` of its switches).
    """

    def __init__(self, model: FullModel):
        base = model.baseline
        self.model = model
        self.pair_ids = model.pairs
        self.bd = BaselineDynamics(base)  # reuses the baseline's reduced matrices and clutch law
        T = base.basis
        m = T.shape[1]
        p = len(model.gears)
        N = m + p
        self.m, self.p, self.N = m, p, N
        Mx = np.zeros((N, N))
        Mx[:m, :m] = T.T @ base.M @ T
        self.Kx = np.zeros((N, N))
        self.Kx[:m, :m] = T.T @ base.K @ T
        self.Cx = np.zeros((N, N))
        self.Cx[:m, :m] = T.T @ base.C @ T
        H = np.zeros((p, N))
        F0 = np.zeros(N)
        F0[:m] = T.T @ base.load
        for j, g in enumerate(model.gears):
            Mx[m + j, m + j] = g.driven_inertia
            H[j, :m] = g.rb_driving * T[g.dof]
            H[j, m + j] = -g.rb_driven
            F0[m + j] = -g.drag_torque
        self.Mx, self.H, self.F0 = Mx, H, F0
        self.Minv = np.linalg.inv(Mx)
        ex = np.zeros(N)
        ex[:m] = T[base.engine_dof]
        cl = np.zeros(N)
        cl[:m] = T[base.engine_dof] - T[base.hub_dof]
        self.cl_vec = cl
        self.m_tau = self.Minv @ ex
        self.m_cl = self.Minv @ cl
        self.k = np.array([g.stiffness for g in model.gears])
        self.c = np.array([g.damping for g in model.gears])
        self.b = np.array([g.backlash for g in model.gears])
        self.tv = base.laden.variation
        if self.tv is not None:
            gr = np.zeros(N)
            gr[:m] = T.T @ base.mesh_vector
            self.g_r = gr
            self.m_g = self.Minv @ gr
            self.phi_row = np.zeros(N)
            self.phi_row[:m] = T[base.laden.dof_driving]
            self.kbar = base.laden.stiffness
        self._cache: dict[tuple[int, ...], tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
        self.law = self.bd.law
        self.nfev = 0
        self.njev = 0

    def matrices(self, reg: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        out = self._cache.get(reg)
        if out is None:
            on = np.array([r != FREE for r in reg], dtype=float)
            kd, cd = self.k * on, self.c * on
            off = np.array(reg, dtype=float) * self.b
            AK = self.Minv @ (self.Kx + self.H.T @ (kd[:, None] * self.H))
            AC = self.Minv @ (self.Cx + self.H.T @ (cd[:, None] * self.H))
            a0 = self.Minv @ (self.F0 + self.H.T @ (kd * off))
            out = (AK, AC, a0)
            self._cache[reg] = out
        return out

    def accel(self, t: float, x: np.ndarray, v: np.ndarray, reg: tuple[int, ...]) -> np.ndarray:
        AK, AC, a0 = self.matrices(reg)
        d = float(self.cl_vec @ x)
        a = a0 + self.bd.torque(t) * self.m_tau - AK @ x - AC @ v - self.law.value(d) * self.m_cl
        if self.tv is not None:
            dk = self.tv.angle_scalar(float(self.phi_row @ x)) - self.kbar
            a = a - dk * float(self.g_r @ x) * self.m_g
        return a

    def accel_many(self, t: np.ndarray, X: np.ndarray, V: np.ndarray, regime: np.ndarray) -> np.ndarray:
        """Vectorised ``accel`` over rows (each row with its own region set)."""
        out = np.zeros_like(X)
        d = X @ self.cl_vec
        common = (np.asarray(self.bd.tau.torque(t), dtype=float)[:, None] * self.m_tau[None, :]
                  - np.asarray(self.bd.model.clutch.torque(d), dtype=float)[:, None] * self.m_cl[None, :])
        if self.tv is not None:
            dk = np.asarray(self.tv.at_angle(X @ self.phi_row), dtype=float) - self.kbar
            common = common - (dk * (X @ self.g_r))[:, None] * self.m_g[None, :]
        keys = [tuple(int(r) for r in row) for row in regime]
        for reg in set(keys):
            sel = np.array([k == reg for k in keys])
            AK, AC, a0 = self.matrices(reg)
            out[sel] = a0[None, :] - X[sel] @ AK.T - V[sel] @ AC.T + common[sel]
        return out

    def fun(self, reg: tuple[int, ...]):
        N = self.N

        def f(t: float, y: np.ndarray) -> np.ndarray:
            self.nfev += 1
            return np.concatenate([y[N:], self.accel(t, y[:N], y[N:], reg)])

        return f

    def jac(self, reg: tuple[int, ...]):
        N = self.N
        AK, AC, _ = self.matrices(reg)
        J0 = np.zeros((2 * N, 2 * N))
        J0[:N, N:] = np.eye(N)
        J0[N:, N:] = -AC

        def j(t: float, y: np.ndarray) -> np.ndarray:
            self.njev += 1
            x = y[:N]
            kc = self.law.slope(float(self.cl_vec @ x))
            J = J0.copy()
            Jk = AK + kc * np.outer(self.m_cl, self.cl_vec)
            if self.tv is not None:
                dk = self.tv.angle_scalar(float(self.phi_row @ x)) - self.kbar
                Jk = Jk + dk * np.outer(self.m_g, self.g_r)
            J[N:, :N] = -Jk
            return J

        return j

    def gaps(self, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Gaps ``q = H x`` [m] and their rates ``q' = H x'`` [m/s] of every pair."""
        N = self.N
        return self.H @ y[:N], self.H @ y[N:]

