"""The decoupled pipeline (Zhao 2002, §2.5.1): the baseline with every loose gear lumped, then each
unladen pair's rattle SDOF driven by its driving gear's motion."""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline

from rattle._validate import check_positive
from rattle.components.contact import BacklashContact
from rattle.components.drives import HarmonicDrive
from rattle.conventions import FREE
from rattle.errors import ParameterError, SolverError
from rattle.models.baseline import (
    BaselineDynamics,
    BaselineModel,
    DrivingGear,
    assemble_baseline,
    build_baseline,
)
from rattle.models.full import build_full, check_pairs
from rattle.models.pair import RattlePair
from rattle.perturb import mechanical_scale, perturb_state
from rattle.simulation.baseline import check_output_times, check_solver_args
from rattle.simulation.full import IMPLICIT_METHODS, check_common, initial_regime, integrate_contacts
from rattle.solution import ContactEvent, Solution
from rattle.transmission.spec import Transmission

#: The unladen pair the thesis reported for each speed (Table 2.1).
THESIS_PAIRS: dict[int, int] = {1: 2, 2: 1, 3: 1, 4: 1, 5: 1}

class _UniformSpline:
    """Scalar-fast cubic spline on a uniform grid (coefficients from SciPy's CubicSpline)."""

    def __init__(self, t: np.ndarray, values: np.ndarray):
        cs = CubicSpline(t, values)
        self.t0 = float(t[0])
        self.h = float(t[1] - t[0])
        self.n = t.size - 1
        self.c = [list(map(float, row)) for row in cs.c]

    def __call__(self, t: float) -> float:
        i = int((t - self.t0) / self.h)
        i = 0 if i < 0 else (self.n - 1 if i >= self.n else i)
        dx = t - (self.t0 + i * self.h)
        c0, c1, c2, c3 = self.c
        return ((c0[i] * dx + c1[i]) * dx + c2[i]) * dx + c3[i]


class _SdofDynamics:
    """Rattle SDOF ``m_e q'' + f(q, q') = m_e r_b,d theta_d''(t) + tau_d / r_b,g`` with state ``[q, q']``."""

    def __init__(self, gear: DrivingGear, accel: Any):
        self.g = gear
        self.me = gear.effective_mass
        self.k = np.array([gear.stiffness])
        self.c = np.array([gear.damping])
        self.b = np.array([gear.backlash])
        self.accel_d = accel
        self.drag = gear.drag_torque / gear.rb_driven
        self.nfev = 0
        self.njev = 0

    def rhs(self, t: float, q: float, dq: float, side: int) -> float:
        f = 0.0 if side == FREE else self.k[0] * (q - side * self.b[0]) + self.c[0] * dq
        return self.g.rb_driving * self.accel_d(t) + (self.drag - f) / self.me

    def fun(self, reg: tuple[int, ...]):
        side = reg[0]

        def f(t: float, y: np.ndarray) -> np.ndarray:
            self.nfev += 1
            return np.array([y[1], self.rhs(t, y[0], y[1], side)])

        return f

    def jac(self, reg: tuple[int, ...]):
        on = reg[0] != FREE
        J = np.array([[0.0, 1.0], [-self.k[0] / self.me if on else 0.0, -self.c[0] / self.me if on else 0.0]])

        def j(t: float, y: np.ndarray) -> np.ndarray:
            self.njev += 1
            return J

        return j

    def gaps(self, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return y[:1], y[1:2]


def simulate_decoupled(
    transmission: Transmission,
    speed: int,
    pairs: tuple[int, ...] | None = None,
    t_span: tuple[float, float] = (0.0, 1.0),
    t_eval: ArrayLike | None = None,
    shafts: str = "rigid",
    n_modes: int | None = 3,
    mesh: str = "constant",
    method: str = "LSODA",
    rtol: float = 1e-7,
    atol: float | None = None,
    max_step: float = 1e-4,
    initial: str = "equilibrium",
    q0: ArrayLike | None = None,
    max_events: int = 1_000_000,
    sample_dt: float = 1e-5,
    baseline_method: str = "Radau",
) -> Solution:
    """Decoupled model (Zhao 2002, §2.5.1): lumped baseline first, then each pair's rattle SDOF.

    The baseline (every unladen gear lumped, eq 2.19) is integrated with dense output; each pair's
    SDOF is then driven by the exact EOM acceleration of its driving station, ``theta_d''(t)``.

    Parameters
    ----------
    transmission, speed, pairs, t_span, shafts, n_modes, mesh
        As in :func:`simulate_full`.
    t_eval : array_like, optional
        Common output times [s]; default a uniform 1e-4 s grid.
    method, rtol, atol, max_step, initial, q0, max_events
        As in :func:`simulate_full_model` (``atol`` applies to the baseline; the SDOFs use
        1e-12 m and 1e-9 m/s).
    sample_dt : float
        Grid [s] on which the driving acceleration is sampled from the baseline's dense output and
        splined for the SDOFs.
    baseline_method : str
        ``solve_ivp`` method of the baseline step (Radau by default, as in
        :func:`rattle.simulation.baseline.simulate_baseline`; ``method`` is used for the SDOFs).

    Returns
    -------
    Solution
        Same layout as :func:`simulate_full` for the same ``pairs`` (baseline angles, loose-gear angles
        rebuilt as ``psi = (r_b,d theta_d - q) / r_b,g``, then speeds), so the two compare column by
        column; ``stats["baseline_wall_time"]`` and ``stats["sdof_wall_time"]`` split the cost.
    """
    if not isinstance(transmission, Transmission):
        raise ParameterError("transmission", type(transmission).__name__, "a rattle.transmission.spec.Transmission")
    ps = check_pairs(transmission, speed, pairs)
    t0, t1 = check_solver_args(t_span, method, rtol, atol)
    check_solver_args(t_span, baseline_method, rtol, atol)
    check_common(max_step, max_events)
    check_positive("sample_dt", sample_dt, "s")
    if t_eval is None:
        n_out = round((t1 - t0) / 1e-4) + 1
        te = np.linspace(t0, t1, max(n_out, 2))
    else:
        te = check_output_times(t_eval, t0, t1)
    full_like = build_full(transmission, speed, ps, shafts, n_modes, mesh)
    base = assemble_baseline(transmission, speed, shafts, n_modes, mesh, ())
    dyn = BaselineDynamics(base)
    nb, mz = base.n_dof, dyn.m
    yb = base.initial_state(initial)
    yb = perturb_state(yb, mechanical_scale(yb, nb))
    yz = np.concatenate([base.to_coordinates(yb[:nb]), base.to_coordinates(yb[nb:])])
    atol_v = np.concatenate([np.full(mz, 1e-10), np.full(mz, 1e-8)]) if atol is None else atol
    start = time.perf_counter()
    bsol = solve_ivp(dyn.fun, (t0, t1), yz, method=baseline_method,
                     jac=dyn.jac if baseline_method in IMPLICIT_METHODS else None, rtol=rtol, atol=atol_v,
                     dense_output=True)
    t_base = time.perf_counter() - start
    if bsol.status < 0:
        raise SolverError(f"baseline integration failed: {bsol.message}", {"t": float(bsol.t[-1])})
    dense = bsol.sol
    T = base.basis
    Z = dense(te)
    zt, vt = Z[:mz].T, Z[mz:].T
    at = dyn.accel_many(te, zt, vt)
    theta, omega, alpha = zt @ T.T, vt @ T.T, at @ T.T
    # the SDOFs are driven by the EOM acceleration sampled on a fine uniform grid and splined
    n_fine = max(math.ceil((t1 - t0) / sample_dt), 4) + 1
    tf = np.linspace(t0, t1, n_fine)
    Zf = dense(tf)
    alpha_f = dyn.accel_many(tf, Zf[:mz].T, Zf[mz:].T) @ T.T

    q_start = full_like.static_gap() if (q0 is None and initial == "equilibrium") else \
        (np.zeros(len(ps)) if q0 is None else np.broadcast_to(np.asarray(q0, dtype=float), (len(ps),)))
    p = len(ps)
    psi, dpsi, ddpsi = np.zeros((te.size, p)), np.zeros((te.size, p)), np.zeros((te.size, p))
    qa, dqa, fa, ra = (np.zeros((te.size, p)) for _ in range(4))
    events: list[tuple[ContactEvent, int]] = []
    nfev = njev = nlu = nseg = 0
    start = time.perf_counter()
    for j, pid in enumerate(ps):
        g = base.driver(pid)
        sd = _SdofDynamics(g, _UniformSpline(tf, alpha_f[:, g.dof]))
        y0 = perturb_state([float(q_start[j]), 0.0], (g.backlash if g.backlash > 0.0 else 1e-6, 0.0))
        reg0 = initial_regime(y0[:1], sd.b)
        out = integrate_contacts(sd, y0, reg0, t0, t1, te, method, rtol, np.array([1e-12, 1e-9]), max_step,
                                  max_events)
        if out["t"].shape != te.shape:
            raise SolverError("SDOF output grid mismatch", {"pair": pid})
        qj, dqj = out["y"][:, 0], out["y"][:, 1]
        rj = out["regime"][:, 0]
        law = BacklashContact(g.stiffness, g.damping, g.backlash)
        fj = np.where(rj != FREE, law.stiffness * (qj - rj * law.half_backlash) + law.damping * dqj, 0.0)
        ddq = np.array([sd.rhs(float(ti), qi, vi, int(ri)) for ti, qi, vi, ri in zip(te, qj, dqj, rj, strict=True)])
        psi[:, j] = (g.rb_driving * theta[:, g.dof] - qj) / g.rb_driven
        dpsi[:, j] = (g.rb_driving * omega[:, g.dof] - dqj) / g.rb_driven
        ddpsi[:, j] = (g.rb_driving * alpha[:, g.dof] - ddq) / g.rb_driven
        qa[:, j], dqa[:, j], fa[:, j], ra[:, j] = qj, dqj, fj, rj
        events += [(e, pid) for e in out["events"]]
        nfev += sd.nfev
        njev += sd.njev
        nlu += out["nlu"]
        nseg += out["n_segments"]
    t_sdof = time.perf_counter() - start
    events.sort(key=lambda e: e[0].t)
    windup = theta[:, base.engine_dof] - theta[:, base.hub_dof]
    extras = {
        "alpha": np.hstack([alpha, ddpsi]),
        "q": qa, "dq": dqa, "contact_force": fa, "regime": ra,
        "engine_torque": base.engine_torque.torque(te),
        "clutch_windup": windup,
        "clutch_torque": np.asarray(base.clutch.torque(windup), dtype=float),
        "mesh_force": base.laden.stiffness * (theta @ base.mesh_vector),
    }
    stats = {"nfev": int(bsol.nfev) + nfev, "njev": int(bsol.njev) + njev, "nlu": int(bsol.nlu) + nlu,
             "n_segments": nseg, "n_events": len(events), "event_pairs": tuple(e[1] for e in events),
             "wall_time": t_base + t_sdof, "baseline_wall_time": t_base, "sdof_wall_time": t_sdof, "pairs": ps,
             "dof_names": full_like.dof_names}
    return Solution(t=te, y=np.hstack([theta, psi, omega, dpsi]), events=tuple(e[0] for e in events),
                    solver=method, stats=stats, extras=extras)


#: Sampling step of the baseline's driving acceleration fed to the decoupled SDOFs [s].
DRIVE_SAMPLE_DT = 1.0e-4


# ------------------------------------------------------------------------------------------ inputs
def check_study_pair(transmission: Transmission, speed: Any, pair: Any = None) -> tuple[int, int]:
    """Validate a (speed, unladen pair) choice; ``pair=None`` means the thesis's pair of that speed.

    Parameters
    ----------
    transmission : Transmission
        The gearbox.
    speed : int
        Engaged speed, 1..n.
    pair : int, optional
        An unladen pair of ``speed``; default :data:`THESIS_PAIRS` ``[speed]``.

    Returns
    -------
    (int, int)
        ``(speed, pair)``.

    Raises
    ------
    ParameterError
        ``speed`` not a speed of the gearbox, or ``pair`` not unladen in it (the message names it).

    Examples
    --------
    >>> from rattle.transmission import load_transmission
    >>> check_study_pair(load_transmission(), 3)
    (3, 1)
    """
    if not isinstance(transmission, Transmission):
        raise ParameterError("transmission", type(transmission).__name__, "a rattle.transmission.spec.Transmission")
    sp = transmission.check_speed(speed)
    unl = [r.pair for r in transmission.speed(sp).unladen]
    if pair is None:
        pair = THESIS_PAIRS.get(sp, unl[0])
    if isinstance(pair, bool) or not isinstance(pair, int) or pair not in unl:
        raise ParameterError("pair", pair, f"an unladen pair of speed {sp}: {unl}")
    return sp, pair


@dataclass(frozen=True)
class LumpedInertia:
    """Inertia of a driving station with and without its loose gear lumped on it (eq 2.19).

    Attributes
    ----------
    speed, pair : int
        Engaged speed and unladen pair.
    dof_name : str
        Baseline DOF of the driving member (e.g. ``"input"``).
    station_full : float
        Inertia of that DOF in the full model, without the loose gear [kg·m²] (``I22`` of eq 2.12).
    loose : float
        Loose-gear inertia ``I_g`` [kg·m²] (``I44``).
    ratio : float
        ``r_b,driving / r_b,driven`` [-].
    reflected : float
        ``I_g (r_b,d / r_b,g)^2`` [kg·m²].
    lumped : float
        Inertia of that DOF in the decoupled (lumped) baseline [kg·m²].
    """

    speed: int
    pair: int
    dof_name: str
    station_full: float
    loose: float
    ratio: float
    reflected: float
    lumped: float


def lumped_inertia(transmission: Transmission, speed: int, pair: int | None = None) -> LumpedInertia:
    """The driving-station inertia of the full model and of the decoupled baseline (Zhao 2002, eq 2.19).

    The full model is built with only ``pair`` free (the 4-DOF model of Fig 2.11 for speed 1, pair 2),
    so ``lumped - station_full`` is the reflected inertia of that one loose gear.

    Parameters
    ----------
    transmission : Transmission
    speed : int
    pair : int, optional
        Default: the thesis's pair of ``speed``.

    Returns
    -------
    LumpedInertia

    Examples
    --------
    >>> from rattle.transmission import load_transmission
    >>> li = lumped_inertia(load_transmission(), 1, 2)
    >>> li.dof_name, round(li.reflected / li.station_full, 3)
    ('input', 0.078)
    """
    sp, p = check_study_pair(transmission, speed, pair)
    full = build_full(transmission, sp, pairs=(p,))
    lumped = build_baseline(transmission, sp)
    g = full.baseline.driver(p)
    return LumpedInertia(
        speed=sp, pair=p, dof_name=g.dof_name, station_full=float(full.baseline.M[g.dof, g.dof]),
        loose=g.driven_inertia, ratio=g.ratio, reflected=g.driven_inertia * g.ratio**2,
        lumped=float(lumped.M[g.dof, g.dof]),
    )


def rattle_pair_of(gear: DrivingGear) -> RattlePair:
    """The rattle SDOF (:class:`~rattle.models.pair.RattlePair`) of an unladen pair of a baseline model.

    Parameters
    ----------
    gear : DrivingGear
        From ``model.driver(pair)``.

    Returns
    -------
    RattlePair
        Same loose inertia [kg·m²], base radii [m], mean stiffness [N/m], contact damping [N·s/m],
        half backlash [m] and drag torque [N·m] as the full model's contact.
    """
    return RattlePair(
        driven_inertia=gear.driven_inertia, base_radius_driving=gear.rb_driving, base_radius_driven=gear.rb_driven,
        stiffness=gear.stiffness, half_backlash=gear.backlash, damping_coefficient=gear.damping,
        drag_torque=gear.drag_torque,
    )


# ------------------------------------------------------------------------------------ drives
class SampledDrive:
    """Driving-gear acceleration given on a uniform grid, as a cubic spline with a fast scalar path.

    For the ODE solvers of :func:`rattle.solvers.pair_methods.solve_pair`: smooth (no restarts at the knots, unlike a
    :class:`~rattle.components.drives.PiecewiseLinearDrive`) and cheap to evaluate one time at a time.

    Parameters
    ----------
    t : array_like, shape (n,)
        Uniform, increasing times [s], n >= 4.
    alpha : array_like, shape (n,)
        Acceleration at ``t`` [rad/s²].
    """

    def __init__(self, t: ArrayLike, alpha: ArrayLike):
        tt = np.asarray(t, dtype=float)
        aa = np.asarray(alpha, dtype=float)
        if tt.ndim != 1 or tt.size < 4 or aa.shape != tt.shape:
            raise ParameterError("t", f"array of shape {tt.shape}", "a 1-D grid of >= 4 times matching alpha")
        h = np.diff(tt)
        if not (np.all(h > 0) and np.allclose(h, h[0], rtol=1e-6, atol=0.0)):
            raise ParameterError("t", "non-uniform grid", "uniformly spaced, increasing times [s]")
        self._spline = CubicSpline(tt, aa)
        self.t0 = float(tt[0])
        self.h = float(h[0])
        self.n = tt.size - 1
        self._c = [list(map(float, row)) for row in self._spline.c]

    def __call__(self, t: ArrayLike) -> np.ndarray | float:
        """Acceleration at ``t`` [rad/s²] (vectorised)."""
        out = np.asarray(self._spline(np.asarray(t, dtype=float)), dtype=float)
        return float(out) if out.ndim == 0 else out

    def scalar(self):
        t0, h, n = self.t0, self.h, self.n
        c0, c1, c2, c3 = self._c

        def f(t: float) -> float:
            i = int((t - t0) / h)
            i = 0 if i < 0 else (n - 1 if i >= n else i)
            dx = t - (t0 + i * h)
            return ((c0[i] * dx + c1[i]) * dx + c2[i]) * dx + c3[i]

        return f


@dataclass(frozen=True)
class HarmonicResponse:
    """Steady response of the linearised baseline to the engine-torque harmonics.

    ``theta_d(t) = Re(sum_j X[j, d] e^{i omega_j t})``; accelerations are ``-omega_j^2`` times that.

    Attributes
    ----------
    model : BaselineModel
        The baseline.
    frequencies : ndarray, shape (n_h,)
        ``omega_j`` [rad/s].
    X : ndarray of complex, shape (n_h, n_dof)
        Complex angle amplitudes [rad] (phase of ``e^{i omega t}``).
    """

    model: BaselineModel
    frequencies: np.ndarray
    X: np.ndarray

    def dof(self, name_or_index: str | int) -> int:
        """Physical DOF index of a name (``"engine"``, ``"input"``, ...) or an index."""
        if isinstance(name_or_index, str):
            names = self.model.dof_names
            if name_or_index not in names:
                raise ParameterError("dof", name_or_index, "one of " + ", ".join(names))
            return names.index(name_or_index)
        return int(name_or_index)

    def acceleration_drive(self, dof: str | int) -> HarmonicDrive:
        """Acceleration of one DOF as a :class:`~rattle.components.drives.HarmonicDrive` [rad/s²]."""
        i = self.dof(dof)
        z = -(self.frequencies**2) * self.X[:, i]  # Re(z e^{iwt}) = |z| sin(wt + arg z + pi/2)
        return HarmonicDrive(np.abs(z), self.frequencies, np.angle(z) + 0.5 * math.pi)

    def acceleration(self, dof: str | int, t: ArrayLike) -> np.ndarray:
        """Acceleration of one DOF at ``t`` [rad/s²]."""
        return np.asarray(self.acceleration_drive(dof)(np.asarray(t, dtype=float)), dtype=float)

    def velocity(self, dof: str | int, t: ArrayLike) -> np.ndarray:
        """Fluctuating part of the speed of one DOF at ``t`` [rad/s] (no mean speed)."""
        i = self.dof(dof)
        tt = np.asarray(t, dtype=float)
        w = self.frequencies
        z = 1j * w * self.X[:, i]
        return np.real(np.exp(1j * np.multiply.outer(tt, w)) @ z)

    def mean_square_acceleration(self, dof: str | int) -> float:
        """``<theta''^2>`` over whole periods of a single harmonic (or distinct harmonics) [rad²/s⁴]."""
        i = self.dof(dof)
        return float(0.5 * np.sum(np.abs(self.frequencies**2 * self.X[:, i]) ** 2))

    def windup_range(self) -> tuple[float, float]:
        """Bounds of the clutch wind-up over the steady cycle [rad] (sum of the harmonic amplitudes)."""
        m = self.model
        d = np.abs(self.X[:, m.engine_dof] - self.X[:, m.hub_dof]).sum()
        return m.static_windup - float(d), m.static_windup + float(d)

    @property
    def linear(self) -> bool:
        """True when the wind-up stays inside the clutch stage of the operating point (response exact)."""
        lo, hi = self.windup_range()
        knots = sorted(float(b) for b in self.model.clutch.breakpoints)
        w0 = self.model.static_windup
        below = max([k for k in knots if k <= w0], default=-math.inf)
        above = min([k for k in knots if k > w0], default=math.inf)
        return below < lo and hi < above


def harmonic_response(
    model: BaselineModel,
    amplitudes: Sequence[float] | None = None,
    frequencies: Sequence[float] | None = None,
    phases: Sequence[float] | None = None,
) -> HarmonicResponse:
    """Frequency response of the baseline, linearised at its operating point, to engine harmonics.

    Solves ``(K_lin - omega_j^2 M + i omega_j C) X_j = e_e A_j e^{i(phi_j - pi/2)}`` for each
    harmonic ``A_j sin(omega_j t + phi_j)`` [N·m] of the engine torque (physical matrices, clutch at
    its tangent stiffness at the static wind-up).  While the wind-up stays in one clutch stage
    (:attr:`HarmonicResponse.linear`) this is the exact steady state of the rigid baseline with a
    constant laden mesh.

    Parameters
    ----------
    model : BaselineModel
        From :func:`rattle.models.baseline.build_baseline`.
    amplitudes, frequencies, phases : sequence of float, optional
        Harmonics [N·m], [rad/s], [rad]; default those of the model's engine torque.

    Returns
    -------
    HarmonicResponse

    Examples
    --------
    >>> from rattle.models.baseline import build_baseline
    >>> from rattle.transmission import load_transmission
    >>> hr = harmonic_response(build_baseline(load_transmission(), 1))
    >>> hr.linear, round(float(hr.acceleration_drive("input").amplitudes[0]), 1)
    (True, 57.1)
    """
    if not isinstance(model, BaselineModel):
        raise ParameterError("model", type(model).__name__, "a BaselineModel")
    ex = model.transmission.excitation
    amps = np.asarray(ex.amplitudes if amplitudes is None else amplitudes, dtype=float)
    freqs = np.asarray(ex.frequencies if frequencies is None else frequencies, dtype=float)
    ph = np.asarray((ex.phases if amplitudes is None else np.zeros_like(amps)) if phases is None else phases,
                    dtype=float)
    if amps.ndim != 1 or freqs.shape != amps.shape or ph.shape != amps.shape:
        raise ParameterError("frequencies", freqs.tolist(), f"one frequency and phase per amplitude ({amps.size})")
    if not np.all(np.isfinite(amps)) or not np.all(np.isfinite(ph)):
        raise ParameterError("amplitudes", amps.tolist(), "finite amplitudes [N·m] and phases [rad]")
    if not np.all(np.isfinite(freqs)) or np.any(freqs <= 0):
        raise ParameterError("frequencies", freqs.tolist(), "every value > 0 rad/s")
    n = model.n_dof
    X = np.zeros((amps.size, n), dtype=complex)
    for j, (a, w, p) in enumerate(zip(amps, freqs, ph, strict=True)):
        rhs = np.zeros(n, dtype=complex)
        rhs[model.engine_dof] = a * np.exp(1j * (p - 0.5 * math.pi))  # a sin(wt + p) = Re(a e^{i(p - pi/2)} e^{iwt})
        X[j] = np.linalg.solve(model.K_linear - w * w * model.M + 1j * w * model.C, rhs)
    return HarmonicResponse(model=model, frequencies=freqs, X=X)

