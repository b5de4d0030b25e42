"""Baseline (laden) torsional model of one speed: rigid or flexible shafts.

Governing equations (Zhao 2002, §2.4.1, eq 2.9), physical coordinates
``theta`` [rad] in the sign convention of :mod:`rattle.conventions`:

.. math::

    M\\ddot\\theta + C\\dot\\theta + K\\theta
      + \\tau_{cl}(\\theta_e - \\theta_h)\\,(e_e - e_h)
      + \\big(k(\\phi) - \\bar k\\big)\\,g\\,g^{\\mathsf T}\\theta
      = \\tau(t)\\,e_e + f_0 .

* ``K`` holds the shaft segments and the laden mesh at its mean stiffness
  ``\\bar k\\,g g^T``, where ``g`` is the line-of-action vector of the laden pair:
  ``g^T\\theta = r_{b,in}\\theta_{in} - r_{b,out}\\theta_{out}`` = mesh deflection [m]
  (Zhao 2002, §2.4.1: the linear mesh stiffness enters ``K`` as
  ``k [r_1^2, -r_1 r_2; -r_1 r_2, r_2^2]``).  With ``mesh="time-varying"`` the
  stiffness follows Cai's synthesized ``k(\\phi)`` (:mod:`rattle.components.mesh`) in the
  pinion angle ``\\phi``.
* ``\\tau_{cl}`` is the four-stage clutch damper (:mod:`rattle.components.clutch`, eq 2.13)
  between the engine/flywheel ``e`` and the clutch hub ``h``.
* ``\\tau(t)`` is the engine torque (:mod:`rattle.components.excitation`, eq 4.12).
* Each unladen pair's loose gear is lumped onto the shaft station of its fixed
  (driving) partner, reflected by the mesh (eq 2.19):
  ``I_{drive} \\leftarrow I_{drive} + I_{loose}(r_{b,drive}/r_{b,loose})^2``; its drag
  torque reaches the driving station as ``-\\tau_d\\,r_{b,drive}/r_{b,loose}``.
* ``f_0`` holds these drag reactions and the road load ``-T_{road}`` on the
  output-shaft station where the driveline is lumped.

How the mean torque is reacted (book/parameters.md#driveline-and-vehicle, [A]).  The thesis's 3-DOF model
has no ground, so 150 N·m would accelerate the whole chain.  By default
(``driveline.road_load = "cruise"``) the vehicle inertia is lumped at the output
shaft and a constant road-load torque equal to the mean engine torque reflected
to the output shaft (minus the drag reactions) balances it: steady cruise.
The model then still has a rigid-body mode ``r`` (``K r = 0``); the mean load is
self-balanced (``r^T f_mean = 0``) and the default initial state is the static
operating point (clutch wound up to ``tau_cl(Delta) = tau_m``, meshes and shafts
preloaded) turning at the mean engine speed ``Omega_0``.  With ``road_load =
"none"`` (the thesis literally) or any other value, the chain accelerates at
``a = r^T f_mean / r^T M r`` and the "static" shape is the quasi-static one in
that accelerating frame.

Damping (book/parameters.md#damping, [A]): ``"modal"`` builds ``C = M Phi diag(2 zeta omega) Phi^T M``
from the elastic modes of the system linearised at the operating point (the
clutch at its tangent stiffness there), so the rigid-body rotation is undamped
and cruise is steady; ``"rayleigh"`` uses ``alpha M + beta K`` fitted to the first
two elastic modes (the thesis's wording), whose mass part also brakes the
rigid-body rotation.

Flexible shafts (Zhao 2002, §4.2; the thesis used 29 DOF and its first three
modes).  Each shaft is cut at its stations (clutch hub / final drive, gears,
synchronisers) and every segment into ``elements_per_segment`` elements, with
the bare shaft inertia lumped at the nodes.  The clutch is the one nonlinear
element, so the reduction keeps it exact: a Craig-Bampton reduction of the
transmission side with the clutch hub as boundary (the engine stays a physical
coordinate too).  The basis is ``T = [e_e, psi_h, phi_1..phi_n, chi_1..]``:
the hub constraint mode ``psi_h`` (here the rigid rotation of the gear train),
the first ``n`` fixed-interface modes ``phi`` and static-correction vectors
``chi = K_II^{-1} f`` for the loads applied inside the shafts (the mean load,
the laden mesh line of action and, in the full model, the unladen contact
forces), M-orthogonalised.  So the reduced model is exact in statics and for
the clutch, and converges in ``n``.  ``theta = T z``; the reduced equations are
``T^T(...)T``.  ``n_modes=None`` keeps all physical DOFs.

References
----------
Zhao, W. (2002), *Modeling and Analysis of Gear Rattle in Automotive
Transmissions*, PhD thesis, U. Maryland, §2.4-2.5, §4.2, eqs 2.9, 2.12-2.20.
Craig, R. R. & Bampton, M. C. C. (1968), AIAA J. 6(7), 1313-1319.
"""


from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.linalg as sla
from numpy.typing import ArrayLike

from rattle._validate import check_choice
from rattle.components.mesh import MeshStiffness
from rattle.errors import ParameterError, SolverError
from rattle.transmission.mesh_of import pair_mesh_stiffness
from rattle.transmission.spec import INITIAL_STATES, MeshRole, Transmission

_RIGID_TOL = 1e-6  # modes below this fraction of the highest frequency count as rigid-body


# ------------------------------------------------------------------------------------------- data types
@dataclass(frozen=True)
class DrivingGear(MeshRole):
    """The driving member of one unladen pair and what the rattle SDOF needs from it.

    Its :class:`~rattle.transmission.spec.MeshRole` in the speed (``pair``, ``laden`` False, the shafts
    ``driving`` and ``driven``, the base radii, ``driven_inertia``, ``teeth_driving`` and
    ``effective_mass``), and:

    Attributes
    ----------
    dof : int
        Physical DOF index of the driving member's station.
    dof_name : str
        Its name.
    backlash : float
        Half free play ``b`` [m].
    drag_torque : float
        ``tau_d`` [N·m].
    stiffness : float
        Mean unladen mesh stiffness [N/m].
    damping : float
        Contact damping ``c = 2 zeta sqrt(k m_e)`` [N·s/m].
    lumped : bool
        True when the loose gear's inertia is reflected into ``M`` (baseline); False when it has its
        own DOF (full model).
    """

    dof: int
    dof_name: str
    backlash: float
    drag_torque: float
    stiffness: float
    damping: float
    lumped: bool

    @property
    def ratio(self) -> float:
        """``r_b,driving / r_b,driven`` [-]: loose-gear speed over driving speed when in mesh."""
        return self.rb_driving / self.rb_driven


@dataclass(frozen=True)
class LadenMesh:
    """The laden pair of the speed.

    Attributes
    ----------
    pair : int
        Pair id.
    dof_driving, dof_driven : int
        Physical DOFs of the input-shaft and output-shaft members.
    rb_driving, rb_driven : float
        Base radii [m].
    stiffness : float
        Mean stiffness ``kbar`` [N/m].
    variation : MeshStiffness or None
        Cai's synthesized stiffness (``mesh="time-varying"``), phase from the driving angle.
    """

    pair: int
    dof_driving: int
    dof_driven: int
    rb_driving: float
    rb_driven: float
    stiffness: float
    variation: MeshStiffness | None


@dataclass(frozen=True, eq=False)
class BaselineModel:
    """Assembled baseline of one speed (build with :func:`build_baseline`).

    Attributes
    ----------
    transmission : Transmission
        Source description.
    speed : int
        Engaged speed.
    shafts : str
        ``"rigid"`` or ``"flexible"``.
    mesh : str
        ``"constant"`` or ``"time-varying"`` laden mesh.
    n_modes : int or None
        Fixed-interface modes kept (flexible, reduced); None if not reduced.
    dof_names : tuple of str
        Physical DOFs.
    M, K, C : ndarray, shape (n, n)
        Physical inertia [kg·m²], linear stiffness without the clutch [N·m/rad], damping [N·m·s/rad].
    K_linear : ndarray, shape (n, n)
        ``K`` plus the clutch's tangent stiffness at the operating point [N·m/rad].
    engine_dof, hub_dof, vehicle_dof : int
        Engine/flywheel, clutch hub and driveline-lumping DOFs.
    clutch : ClutchDamper
        Clutch law.
    engine_torque : EngineTorque
        Excitation.
    load : ndarray, shape (n,)
        Constant torques [N·m] (road load, drag reactions of lumped loose gears).
    road_load : float
        Road-load torque at the output shaft [N·m].
    laden : LadenMesh
        Laden pair.
    drivers : tuple of DrivingGear
        One per unladen pair of the speed.
    rigid_mode : ndarray, shape (n,)
        Rigid-body rotation ``r`` (engine entry 1), ``K r = 0``.
    mean_acceleration : float
        Mean acceleration of the rigid-body mode [rad/s²] (0 in cruise).
    theta_static : ndarray, shape (n,)
        (Quasi-)static operating point under the mean loads, engine angle 0 [rad].
    mean_speed : float
        Engine speed of the default initial state ``Omega_0`` [rad/s].
    basis : ndarray, shape (n, m)
        ``theta = basis @ z`` (identity when not reduced).
    coordinate_names : tuple of str
        Names of the ``m`` coordinates ``z``.
    damping_model : str
        ``"modal"`` or ``"rayleigh"``.
    """

    transmission: Transmission
    speed: int
    shafts: str
    mesh: str
    n_modes: int | None
    dof_names: tuple[str, ...]
    M: np.ndarray
    K: np.ndarray
    C: np.ndarray
    K_linear: np.ndarray
    engine_dof: int
    hub_dof: int
    vehicle_dof: int
    clutch: Any
    engine_torque: Any
    load: np.ndarray
    road_load: float
    laden: LadenMesh
    drivers: tuple[DrivingGear, ...]
    rigid_mode: np.ndarray
    mean_acceleration: float
    theta_static: np.ndarray
    mean_speed: float
    basis: np.ndarray
    coordinate_names: tuple[str, ...]
    damping_model: str
    station_dofs: dict[str, int] = field(default_factory=dict)

    # ------------------------------------------------------------------------------ derived matrices
    @property
    def n_dof(self) -> int:
        """Number of physical DOFs."""
        return len(self.dof_names)

    @property
    def n_coordinates(self) -> int:
        """Number of integrated coordinates ``z`` (= n_dof when not reduced)."""
        return self.basis.shape[1]

    @property
    def reduced(self) -> bool:
        """True for a modally reduced flexible model."""
        return self.n_modes is not None

    @property
    def mesh_vector(self) -> np.ndarray:
        """Line-of-action vector ``g``: laden mesh deflection ``q = g @ theta`` [m/rad]."""
        g = np.zeros(self.n_dof)
        g[self.laden.dof_driving] += self.laden.rb_driving
        g[self.laden.dof_driven] -= self.laden.rb_driven
        return g

    @property
    def Mr(self) -> np.ndarray:
        """Reduced inertia ``T^T M T``."""
        return self.basis.T @ self.M @ self.basis

    @property
    def Kr(self) -> np.ndarray:
        """Reduced linear stiffness ``T^T K T`` (no clutch)."""
        return self.basis.T @ self.K @ self.basis

    @property
    def Cr(self) -> np.ndarray:
        """Reduced damping ``T^T C T``."""
        return self.basis.T @ self.C @ self.basis

    def driver(self, pair: int) -> DrivingGear:
        """The driving member of unladen pair ``pair``."""
        for d in self.drivers:
            if d.pair == pair:
                return d
        raise ParameterError("pair", pair, f"an unladen pair of speed {self.speed}: "
                             f"{[d.pair for d in self.drivers]}")

    @property
    def static_windup(self) -> float:
        """Clutch wind-up ``theta_e - theta_h`` at the operating point [rad]."""
        return float(self.theta_static[self.engine_dof] - self.theta_static[self.hub_dof])

    def initial_state(self, kind: str | None = None) -> np.ndarray:
        """Physical initial state ``[theta, theta']``.

        Parameters
        ----------
        kind : {"equilibrium", "windup", "rest"}, optional
            ``"equilibrium"``: the static operating point, all members turning with the rigid-body
            mode at ``mean_speed`` (engine speed); ``"windup"``: the same static shape (clutch wound up
            to carry the mean torque, meshes preloaded) at rest, the start of Zhao (2002), §4.6;
            ``"rest"``: everything zero.  Default: the transmission's ``excitation.initial_state``.
        """
        kind = self.transmission.excitation.initial_state if kind is None else kind
        check_choice("initial", kind, INITIAL_STATES)
        if kind == "rest":
            return np.zeros(2 * self.n_dof)
        speed = self.mean_speed if kind == "equilibrium" else 0.0
        return np.concatenate([self.theta_static, speed * self.rigid_mode])

    def to_coordinates(self, theta: ArrayLike) -> np.ndarray:
        """Coordinates ``z`` with ``basis @ z = theta`` (least squares when reduced)."""
        th = np.asarray(theta, dtype=float)
        if not self.reduced:
            return th.copy()
        z, *_ = np.linalg.lstsq(self.basis, th, rcond=None)
        return z


# ------------------------------------------------------------------------------------------ clutch helper
class PiecewiseLinearLaw:
    """Scalar-fast evaluation of a continuous piecewise-linear law taken from a ClutchDamper.

    The knots are the damper's breakpoints; values and stage slopes come from the damper's own
    ``torque``/``stiffness`` methods, so the formula stays in :mod:`rattle.components.clutch`.
    """

    def __init__(self, damper: Any):
        knots = sorted(float(b) for b in damper.breakpoints)
        self.knots = knots
        self.values = [float(damper.torque(b)) for b in knots]
        probes = [knots[0] - 1.0] + [0.5 * (a + b) for a, b in itertools.pairwise(knots)]
        probes.append(knots[-1] + 1.0)
        self.slopes = [float(damper.stiffness(p)) for p in probes]  # len(knots) + 1

    def _seg(self, d: float) -> int:
        i = 0
        for kn in self.knots:
            if d > kn:
                i += 1
        return i

    def value(self, d: float) -> float:
        i = self._seg(d)
        j = min(i, len(self.knots) - 1) if i > 0 else 0
        return self.values[j] + self.slopes[i] * (d - self.knots[j])

    def slope(self, d: float) -> float:
        return self.slopes[self._seg(d)]

    def energy(self, d: float) -> float:
        """``int_0^d tau(x) dx`` [J] (exact for the piecewise-linear law)."""
        pts = [0.0] + [k for k in self.knots if min(0.0, d) < k < max(0.0, d)] + [d]
        pts = sorted(pts) if d >= 0 else sorted(pts, reverse=True)
        e = 0.0
        for a, b in itertools.pairwise(pts):
            e += 0.5 * (self.value(a) + self.value(b)) * (b - a)
        return e


# ---------------------------------------------------------------------------------------------- modal
def modal_analysis(M: ArrayLike, K: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Undamped natural frequencies and mass-normalised modes of ``K phi = omega^2 M phi``.

    Parameters
    ----------
    M : array_like, shape (n, n)
        Symmetric positive-definite inertia [kg·m²].
    K : array_like, shape (n, n)
        Symmetric positive-semidefinite stiffness [N·m/rad].

    Returns
    -------
    omega : ndarray, shape (n,)
        Circular frequencies [rad/s], ascending (rigid-body modes 0).
    modes : ndarray, shape (n, n)
        Columns with ``phi^T M phi = 1``.
    """
    Ma = np.atleast_2d(np.asarray(M, dtype=float))
    Ka = np.atleast_2d(np.asarray(K, dtype=float))
    if Ma.shape != Ka.shape or Ma.shape[0] != Ma.shape[1]:
        raise ParameterError("K", Ka.shape, f"a square matrix of the shape of M {Ma.shape}")
    try:
        w2, phi = sla.eigh(Ka, Ma)
    except np.linalg.LinAlgError:
        raise ParameterError("M", "not positive definite", "a symmetric positive-definite matrix") from None
    scale = max(float(np.max(np.abs(w2))), 1e-300)
    w2 = np.where(np.abs(w2) < _RIGID_TOL**2 * scale, 0.0, w2)
    if np.any(w2 < 0):
        raise ParameterError("K", "indefinite", "a positive-semidefinite stiffness matrix")
    return np.sqrt(w2), phi


def natural_frequencies(model: BaselineModel, reduced: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Natural frequencies and modes of the baseline linearised at its operating point.

    Parameters
    ----------
    model : BaselineModel
        The model; the clutch enters at its tangent stiffness at the static wind-up.
    reduced : bool
        False: the physical (full-order) system; True: the reduced coordinates ``z``.

    Returns
    -------
    omega : ndarray
        [rad/s], ascending; the first is the rigid-body mode (0).
    modes : ndarray
        Mass-normalised mode shapes (physical, or in ``z`` when ``reduced``).
    """
    if reduced:
        T = model.basis
        return modal_analysis(T.T @ model.M @ T, T.T @ model.K_linear @ T)
    return modal_analysis(model.M, model.K_linear)


def _modal_damping(M: np.ndarray, K: np.ndarray, zeta: float, model: str) -> np.ndarray:
    omega, phi = modal_analysis(M, K)
    elastic = omega > 0
    if model == "modal":
        w = omega[elastic]
        P = M @ phi[:, elastic]
        return (P * (2.0 * zeta * w)) @ P.T
    w = omega[elastic]
    if w.size < 2:
        return 2.0 * zeta / w[0] * K if w.size else np.zeros_like(M)
    w1, w2 = w[0], w[1]
    alpha = 2.0 * zeta * w1 * w2 / (w1 + w2)
    beta = 2.0 * zeta / (w1 + w2)
    return alpha * M + beta * K


# ------------------------------------------------------------------------------------------- assembly
@dataclass
class _Layout:
    names: list[str]
    station_dof: dict[str, int]
    inertia: np.ndarray
    springs: list[tuple[int, int, float]]


def _layout(tr: Transmission, shafts: str) -> _Layout:
    names = ["engine"]
    station_dof: dict[str, int] = {}
    inertia = [tr.engine_inertia]
    springs: list[tuple[int, int, float]] = []
    for sname in ("input", "output"):
        spec = tr.shaft(sname)
        st = tr.stations(sname)
        span = st[-1].position - st[0].position
        if shafts == "rigid":
            idx = len(names)
            names.append(sname)
            inertia.append(spec.inertia)
            for s in st:
                station_dof[s.name] = idx
            continue
        segs = tr.segments(sname)
        ne = tr.elements_per_segment
        first = len(names)
        names.append(st[0].name)
        inertia.append(0.0)
        station_dof[st[0].name] = first
        prev = first
        node = 0
        for seg, right in zip(segs, st[1:], strict=True):
            le = seg.length / ne
            ke = seg.stiffness * ne
            for e in range(ne):
                if e < ne - 1:
                    node += 1
                    names.append(f"{sname}/node {node}")
                else:
                    names.append(right.name)
                    station_dof[right.name] = len(names) - 1
                inertia.append(0.0)
                cur = len(names) - 1
                ie = spec.inertia * le / span
                inertia[prev] += 0.5 * ie
                inertia[cur] += 0.5 * ie
                springs.append((prev, cur, ke))
                prev = cur
    return _Layout(names, station_dof, np.array(inertia, dtype=float), springs)


def _static_shape(K: np.ndarray, law: PiecewiseLinearLaw, e: int, h: int, p: np.ndarray) -> np.ndarray:
    """Solve ``K theta + tau_cl(theta_e - theta_h)(e_e - e_h) = p`` (p self-balanced), theta_e = 0."""
    n = K.shape[0]
    theta = np.zeros(n)
    free = np.array([i for i in range(n) if i != e])
    hist = []
    for _ in range(60):
        d = theta[e] - theta[h]
        r = K @ theta - p
        r[e] += law.value(d)
        r[h] -= law.value(d)
        res = float(np.max(np.abs(r[free])))
        hist.append(res)
        if res <= 1e-10 * max(1.0, float(np.max(np.abs(p)))):
            return theta
        Kt = K.copy()
        kc = law.slope(d)
        Kt[e, e] += kc
        Kt[h, h] += kc
        Kt[e, h] -= kc
        Kt[h, e] -= kc
        theta[free] -= np.linalg.solve(Kt[np.ix_(free, free)], r[free])
    raise SolverError("static equilibrium (Newton on the clutch law) did not converge",
                      {"residual_history": hist})


def _reduction_basis(M: np.ndarray, K: np.ndarray, e: int, h: int, n_modes: int,
                     patterns: list[np.ndarray]) -> tuple[np.ndarray, list[str]]:
    n = M.shape[0]
    interior = np.array([i for i in range(n) if i not in (e, h)])
    Kii = K[np.ix_(interior, interior)]
    Mii = M[np.ix_(interior, interior)]
    n_int = interior.size
    if isinstance(n_modes, bool) or not isinstance(n_modes, int) or not 1 <= n_modes <= n_int:
        raise ParameterError("n_modes", n_modes, f"None or an integer in 1..{n_int}")
    cols = []
    c = np.zeros(n)
    c[e] = 1.0
    cols.append(c)
    psi = np.zeros(n)
    psi[h] = 1.0
    psi[interior] = -np.linalg.solve(Kii, K[np.ix_(interior, [h])]).ravel()
    cols.append(psi)
    names = ["engine", "hub"]
    _, phi = sla.eigh(Kii, Mii, subset_by_index=[0, n_modes - 1])
    vecs = [phi[:, j] / math.sqrt(phi[:, j] @ Mii @ phi[:, j]) for j in range(n_modes)]
    names += [f"mode {j + 1}" for j in range(n_modes)]
    k_static = 0
    for f in patterns:
        fi = f[interior]
        if not np.any(fi):
            continue
        x = np.linalg.solve(Kii, fi)
        ref = math.sqrt(float(x @ Mii @ x))
        for v in vecs:
            x = x - (v @ Mii @ x) * v
        nrm = math.sqrt(max(float(x @ Mii @ x), 0.0))
        if nrm <= 1e-8 * ref:
            continue
        vecs.append(x / nrm)
        k_static += 1
        names.append(f"static {k_static}")
    for v in vecs:
        col = np.zeros(n)
        col[interior] = v
        cols.append(col)
    return np.column_stack(cols), names


def assemble_baseline(
    tr: Transmission,
    speed: int,
    shafts: str = "rigid",
    n_modes: int | None = 3,
    mesh: str = "constant",
    free_pairs: tuple[int, ...] = (),
) -> BaselineModel:
    cfg = tr.speed(speed)
    check_choice("shafts", shafts, ("rigid", "flexible"))
    check_choice("mesh", mesh, ("constant", "time-varying"))
    lay = _layout(tr, shafts)
    n = len(lay.names)
    Mdiag = lay.inertia.copy()
    sd = lay.station_dof
    hub = sd["input/clutch"]
    veh = sd["output/final drive"]
    Mdiag[hub] += tr.clutch.hub_inertia
    Mdiag[veh] += tr.driveline.inertia_at_output
    for s in tr.synchronizers:
        Mdiag[sd[f"{s.shaft}/sync {s.name}"]] += s.inertia
    for p in tr.pairs:  # fixed members on their own stations
        Mdiag[sd[f"{p.fixed}/pair {p.id}"]] += p.inertia(p.fixed)
    lp = tr.pair(cfg.laden.pair)
    Mdiag[sd[f"{lp.loose}/pair {lp.id}"]] += lp.inertia(lp.loose)  # locked by the synchroniser
    load = np.zeros(n)
    drivers = []
    zeta_c = tr.mesh.damping_ratio
    for role in cfg.unladen:
        p = tr.pair(role.pair)
        dof = sd[f"{role.driving}/pair {p.id}"]
        lumped = role.pair not in free_pairs
        if lumped:
            Mdiag[dof] += role.driven_inertia * role.reflection
            load[dof] -= p.drag_torque * role.rb_driving / role.rb_driven
        k_u = p.unladen_stiffness
        drivers.append(DrivingGear(
            **vars(role), dof=dof, dof_name=lay.names[dof], backlash=p.backlash, drag_torque=p.drag_torque,
            stiffness=k_u, damping=2.0 * zeta_c * math.sqrt(k_u * role.effective_mass), lumped=lumped,
        ))
    M = np.diag(Mdiag)
    K = np.zeros((n, n))
    for i, j, k in lay.springs:
        K[i, i] += k
        K[j, j] += k
        K[i, j] -= k
        K[j, i] -= k
    din, dout = sd[f"input/pair {lp.id}"], sd[f"output/pair {lp.id}"]
    g = np.zeros(n)
    g[din] += cfg.laden.rb_driving
    g[dout] -= cfg.laden.rb_driven
    kbar = lp.laden_stiffness
    K += kbar * np.outer(g, g)
    variation = None
    if mesh == "time-varying":
        variation = pair_mesh_stiffness(lp, "laden", member="input", normalization=tr.mesh.normalization)
    laden = LadenMesh(lp.id, din, dout, cfg.laden.rb_driving, cfg.laden.rb_driven, kbar, variation)

    # rigid-body mode: input side turns at 1, output side at rb_in / rb_out of the laden pair
    r = np.ones(n)
    out_ratio = cfg.laden.rb_driving / cfg.laden.rb_driven
    for i, nm in enumerate(lay.names):
        if nm.startswith("output"):
            r[i] = out_ratio
    # drags of loose gears with their own DOF act on them; their reaction enters the cruise balance
    free_drag_power = sum(d.drag_torque * r[d.dof] * d.ratio for d in drivers if not d.lumped)
    dl = tr.driveline
    ex = tr.excitation
    if dl.road_load == "cruise":
        road = (ex.mean_torque + float(r @ load) - free_drag_power) / r[veh]
    elif dl.road_load == "none":
        road = 0.0
    else:
        road = float(dl.road_load)
    load[veh] -= road
    f_mean = load.copy()
    f_mean[0] += ex.mean_torque
    mrr = float(r @ M @ r) + sum(d.driven_inertia * (r[d.dof] * d.ratio) ** 2 for d in drivers if not d.lumped)
    # cruise balances the mean load by construction: keep its rigid-body acceleration exactly 0
    a0 = 0.0 if dl.road_load == "cruise" else (float(r @ f_mean) - free_drag_power) / mrr
    p_def = f_mean - a0 * (M @ r)
    for d in drivers:
        if not d.lumped:  # the free loose gear is pushed along by its mesh: reaction on the driving station
            p_def[d.dof] -= d.rb_driving * (d.driven_inertia * r[d.dof] * d.ratio * a0 + d.drag_torque) / d.rb_driven
    damper = tr.clutch_damper()
    law = PiecewiseLinearLaw(damper)
    theta_s = _static_shape(K, law, 0, hub, p_def)
    k_cl = law.slope(theta_s[0] - theta_s[hub])
    K_lin = K.copy()
    K_lin[0, 0] += k_cl
    K_lin[hub, hub] += k_cl
    K_lin[0, hub] -= k_cl
    K_lin[hub, 0] -= k_cl
    C = _modal_damping(M, K_lin, tr.damping.ratio, tr.damping.model)

    if shafts == "flexible" and n_modes is not None:
        patterns = [p_def, g] + [_unit(n, d.dof) for d in drivers if not d.lumped]
        basis, cnames = _reduction_basis(M, K, 0, hub, n_modes, patterns)
        cnames[1] = lay.names[hub]
        nm = n_modes
    else:
        basis = np.eye(n)
        cnames = list(lay.names)
        nm = None
    return BaselineModel(
        transmission=tr, speed=cfg.speed, shafts=shafts, mesh=mesh, n_modes=nm, dof_names=tuple(lay.names),
        M=M, K=K, C=C, K_linear=K_lin, engine_dof=0, hub_dof=hub, vehicle_dof=veh, clutch=damper,
        engine_torque=tr.engine_torque(), load=load, road_load=road, laden=laden, drivers=tuple(drivers),
        rigid_mode=r, mean_acceleration=a0, theta_static=theta_s, mean_speed=ex.mean_engine_speed,
        basis=basis, coordinate_names=tuple(cnames), damping_model=tr.damping.model, station_dofs=dict(sd),
    )


def _unit(n: int, i: int) -> np.ndarray:
    v = np.zeros(n)
    v[i] = 1.0
    return v


def build_baseline(
    transmission: Transmission,
    speed: int,
    shafts: str = "rigid",
    n_modes: int | None = 3,
    mesh: str = "constant",
) -> BaselineModel:
    """Assemble the laden baseline model of one speed.

    Parameters
    ----------
    transmission : Transmission
        Validated description (:func:`rattle.transmission.load.load_transmission`).
    speed : int
        Engaged speed, 1..n.
    shafts : {"rigid", "flexible"}
        ``"rigid"``: three DOFs (engine/flywheel; clutch hub + input shaft + its gears; output shaft
        + its gears + lumped driveline).  ``"flexible"``: shafts cut at their stations into
        ``elements_per_segment`` elements each (29 DOFs for the shipped set).
    n_modes : int or None
        Flexible only: fixed-interface modes kept in the Craig-Bampton reduction (module docstring);
        None keeps every physical DOF.  Ignored for rigid shafts.
    mesh : {"constant", "time-varying"}
        Laden mesh stiffness: its mean, or Cai's synthesized ``k(phi)``.

    Returns
    -------
    BaselineModel

    Examples
    --------
    >>> from rattle.transmission import load_transmission
    >>> m = build_baseline(load_transmission(), 1)
    >>> m.dof_names, [d.pair for d in m.drivers]
    (('engine', 'input', 'output'), [2, 3, 4, 5])
    """
    if not isinstance(transmission, Transmission):
        raise ParameterError("transmission", type(transmission).__name__, "a rattle.transmission.spec.Transmission")
    return assemble_baseline(transmission, speed, shafts, n_modes, mesh, ())


def static_equilibrium(model: BaselineModel) -> dict[str, float]:
    """The operating point: clutch wind-up [rad] and torque [N·m], laden mesh deflection [m] and force [N].

    Parameters
    ----------
    model : BaselineModel

    Returns
    -------
    dict
        ``windup``, ``clutch_torque``, ``mesh_deflection``, ``mesh_force``, ``road_load``,
        ``mean_acceleration``.
    """
    th = model.theta_static
    d = model.static_windup
    q = float(model.mesh_vector @ th)
    return {
        "windup": d,
        "clutch_torque": float(model.clutch.torque(d)),
        "mesh_deflection": q,
        "mesh_force": model.laden.stiffness * q,
        "road_load": model.road_load,
        "mean_acceleration": model.mean_acceleration,
    }


# ---------------------------------------------------------------------------------------- integration
class BaselineDynamics:
    """Reduced first-order system ``y = [z, z']`` of a baseline model (fast scalar path)."""

    def __init__(self, model: BaselineModel):
        T = model.basis
        self.model = model
        self.T = T
        self.m = T.shape[1]
        Mr = T.T @ model.M @ T
        self.Minv = np.linalg.inv(Mr)
        self.AK = self.Minv @ (T.T @ model.K @ T)
        self.AC = self.Minv @ (T.T @ model.C @ T)
        self.a_load = self.Minv @ (T.T @ model.load)
        ce = T[model.engine_dof]  # engine row
        ch = T[model.hub_dof]
        self.cl_vec = ce - ch  # Delta = cl_vec @ z
        self.m_cl = self.Minv @ self.cl_vec
        self.m_tau = self.Minv @ ce
        self.law = PiecewiseLinearLaw(model.clutch)
        self.tau = model.engine_torque
        self.tv = model.laden.variation
        if self.tv is not None:
            g = model.mesh_vector
            self.g_r = T.T @ g
            self.m_g = self.Minv @ self.g_r
            self.phi_row = T[model.laden.dof_driving]
            self.kbar = model.laden.stiffness
        self.nfev = 0
        self.njev = 0

    def torque(self, t: float) -> float:
        return float(self.tau.torque(t))

    def accel(self, t: float, z: np.ndarray, v: np.ndarray) -> np.ndarray:
        d = float(self.cl_vec @ z)
        a = self.a_load + self.torque(t) * self.m_tau - self.AK @ z - self.AC @ v - self.law.value(d) * self.m_cl
        if self.tv is not None:
            phi = float(self.phi_row @ z)
            a = a - (self.tv.angle_scalar(phi) - self.kbar) * float(self.g_r @ z) * self.m_g
        return a

    def accel_many(self, t: np.ndarray, Z: np.ndarray, V: np.ndarray) -> np.ndarray:
        """Vectorised ``accel`` over rows of ``Z``, ``V`` (shape (n_t, m)) at times ``t``."""
        d = Z @ self.cl_vec
        tcl = np.asarray(self.model.clutch.torque(d), dtype=float)
        A = (self.a_load[None, :] + np.asarray(self.tau.torque(t), dtype=float)[:, None] * self.m_tau[None, :]
             - Z @ self.AK.T - V @ self.AC.T - tcl[:, None] * self.m_cl[None, :])
        if self.tv is not None:
            dk = np.asarray(self.tv.at_angle(Z @ self.phi_row), dtype=float) - self.kbar
            A = A - (dk * (Z @ self.g_r))[:, None] * self.m_g[None, :]
        return A

    def fun(self, t: float, y: np.ndarray) -> np.ndarray:
        self.nfev += 1
        m = self.m
        return np.concatenate([y[m:], self.accel(t, y[:m], y[m:])])

    def jac(self, t: float, y: np.ndarray) -> np.ndarray:
        self.njev += 1
        m = self.m
        z = y[:m]
        kc = self.law.slope(float(self.cl_vec @ z))
        Jk = self.AK + kc * np.outer(self.m_cl, self.cl_vec)
        if self.tv is not None:
            dk = self.tv.angle_scalar(float(self.phi_row @ z)) - self.kbar
            Jk = Jk + dk * np.outer(self.m_g, self.g_r)
        J = np.zeros((2 * m, 2 * m))
        J[:m, m:] = np.eye(m)
        J[m:, :m] = -Jk
        J[m:, m:] = -self.AC
        return J

