r"""Fast interactive explorer of one rattle pair driven by the decoupled baseline (Zhao 2002, §2.5).

Fast path (a few tens of milliseconds per parameter set):

1. the decoupled pipeline's harmonic drive (:func:`rattle.simulation.decoupled.decoupled_baseline`,
   ``"harmonic"``): the rigid baseline of the speed, linearised at its cruise operating point, answers
   the engine harmonic :math:`\tau_a\sin\omega t` with its steady frequency response
   (:func:`rattle.simulation.decoupled.harmonic_response`), which gives the driving-gear and flywheel
   accelerations as pure sines — exact while the clutch stays in one stage
   (``ExplorerResult.linear``);
2. the pipeline's stage 2 (:meth:`rattle.simulation.decoupled.DecoupledBaseline.solve_pair`, exact
   method): the rattle SDOF of the pair (eq 2.10/2.11) with the chosen drag torque, backlash and
   contact damping, solved by the exact piecewise solver for ``settle_periods + n_periods``
   excitation periods from a centred start;
3. the driven-gear acceleration :math:`\ddot\theta_g = (r_{b,d}\ddot\theta_d - \ddot q)/r_{b,g}`
   (:func:`rattle.analysis.impacts.driven_gear_acceleration`), with :math:`\ddot q = u - f_n/m_e` from
   the equations of motion, is sampled on a uniform grid over the last ``n_periods`` periods, and
   :math:`E_1` (:func:`rattle.analysis.indices.e1`, ``"uniform"``, accelerations), the impact
   statistics (:func:`rattle.analysis.impacts.impact_statistics`) and the mode are computed there.

:class:`ExplorerView` draws the result on one reused Agg figure (lines updated in place, long
lines thinned to a min/max envelope that keeps every impact spike) and returns PNG bytes;
:func:`explorer_widget` wires sliders to it (``ipywidgets`` is imported only there).
"""


from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from rattle._validate import MAX_SAMPLES, check_count, check_int, check_nonnegative, check_positive, check_range
from rattle.analysis.impacts import driven_gear_acceleration, impact_statistics
from rattle.analysis.indices import e1
from rattle.analysis.modes import classify_rattle_mode
from rattle.errors import ParameterError
from rattle.models.baseline import BaselineModel, DrivingGear, build_baseline
from rattle.models.pair import RattlePair
from rattle.simulation.decoupled import DecoupledPair, check_study_pair, decoupled_baseline
from rattle.simulation.drives import HarmonicResponse
from rattle.transmission.load import load_transmission
from rattle.transmission.spec import Transmission

#: Slider name -> (label, min, max, step, unit factor to SI) used by :func:`explorer_widget`.
SLIDERS: dict[str, tuple[str, float, float, float, float]] = {
    "drag_torque": ("drag [N·m]", 0.0, 0.1, 0.001, 1.0),
    "backlash": ("b [µm]", 25.0, 250.0, 5.0, 1e-6),
    "amplitude": ("τa [N·m]", 0.0, 80.0, 1.0, 1.0),
    "frequency": ("ω [rad/s]", 20.0, 300.0, 1.0, 1.0),
    "damping_ratio": ("ζ mesh [-]", 0.005, 0.3, 0.005, 1.0),
}


@dataclass(frozen=True, eq=False)
class ExplorerModel:
    """The fixed part of the explorer: baseline of one speed and the driving gear of one pair.

    Attributes
    ----------
    transmission : Transmission
    speed, pair : int
    baseline : BaselineModel
        Rigid baseline (all unladen gears lumped, eq 2.19).
    driver : DrivingGear
        The pair's driving member (radii [m], loose inertia [kg·m²], stiffness [N/m], ...).
    defaults : dict
        Default slider values in SI: drag torque [N·m], half backlash [m], torque amplitude [N·m],
        frequency [rad/s], contact damping ratio [-].
    """

    transmission: Transmission
    speed: int
    pair: int
    baseline: BaselineModel
    driver: DrivingGear
    defaults: dict[str, float]


def build_explorer(transmission: Transmission | None = None, speed: int = 1, pair: int | None = 2) -> ExplorerModel:
    """Assemble the explorer's baseline (rigid shafts, constant laden mesh) for one speed and pair.

    Parameters
    ----------
    transmission : Transmission, optional
        Default: the shipped reconstructed NT350-like set.
    speed : int
        Engaged speed.
    pair : int, optional
        Unladen pair (default 2, the thesis's speed-1 pair; None: the thesis's pair of ``speed``).

    Returns
    -------
    ExplorerModel
    """
    tr = load_transmission() if transmission is None else transmission
    sp, p = check_study_pair(tr, speed, pair)
    base = build_baseline(tr, sp, shafts="rigid")
    d = base.driver(p)
    ex = tr.excitation
    j = int(np.argmax(ex.amplitudes))
    defaults = {"drag_torque": d.drag_torque, "backlash": d.backlash, "amplitude": float(ex.amplitudes[j]),
                "frequency": float(ex.frequencies[j]), "damping_ratio": tr.mesh.damping_ratio}
    return ExplorerModel(tr, sp, p, base, d, defaults)


@dataclass(frozen=True, eq=False)
class ExplorerResult:
    """One explorer evaluation.

    Attributes
    ----------
    params : dict
        Inputs in SI (see :func:`explore`).
    period : float
        Excitation period [s].
    t : ndarray
        Uniform sample times over the averaging window [s].
    q, dq : ndarray
        Relative displacement [m] and velocity [m/s].
    force : ndarray
        Contact force [N].
    alpha_driven, alpha_driving : ndarray
        Driven (loose) and driving gear angular accelerations [rad/s²].
    e1 : float
        Rattle index E1 over the window [-].
    impacts_per_period : float
        Contact entries per period [-].
    n_drive, n_coast : int
        Impacts on each flank in the window.
    mode : str
        Rattle mode (:func:`rattle.analysis.modes.classify_rattle_mode`).
    max_force : float
        ``max |f_n|`` [N].
    linear : bool
        True when the clutch wind-up stays in one stage, so the harmonic drive is exact.
    response : HarmonicResponse
        Baseline frequency response used.
    wall : float
        Compute time of this evaluation [s].
    pipeline : DecoupledPair or None
        The decoupled pipeline's result it was computed from (harmonic drive, exact SDOF).
    """

    params: dict[str, float]
    period: float
    t: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    force: np.ndarray
    alpha_driven: np.ndarray
    alpha_driving: np.ndarray
    e1: float
    impacts_per_period: float
    n_drive: int
    n_coast: int
    mode: str
    max_force: float
    linear: bool
    response: HarmonicResponse
    wall: float
    pipeline: DecoupledPair | None = None


def explore(
    model: ExplorerModel,
    drag_torque: float | None = None,
    backlash: float | None = None,
    amplitude: float | None = None,
    frequency: float | None = None,
    damping_ratio: float | None = None,
    settle_periods: int = 2,
    n_periods: int = 6,
    samples_per_period: int = 8192,
) -> ExplorerResult:
    """Rattle response and indices of the explorer's pair for one parameter set (fast path above).

    Parameters
    ----------
    model : ExplorerModel
        From :func:`build_explorer`.
    drag_torque : float, optional
        Drag on the loose gear ``tau_d >= 0`` [N·m].
    backlash : float, optional
        Half free play ``b > 0`` [m].
    amplitude : float, optional
        Engine torque fluctuation ``tau_a >= 0`` [N·m] (the mean torque and operating point stay).
    frequency : float, optional
        Excitation frequency ``omega > 0`` [rad/s].
    damping_ratio : float, optional
        Contact damping ratio of the unladen mesh, ``0 <= zeta < 1`` [-].
    settle_periods, n_periods : int
        Periods skipped (from a centred, co-moving start) and averaged [-].
    samples_per_period : int
        Uniform samples per period for the index and the plot [-].

    Returns
    -------
    ExplorerResult
        Omitted parameters take ``model.defaults``.

    Examples
    --------
    >>> res = explore(build_explorer(), drag_torque=0.2, n_periods=2, samples_per_period=1024)
    >>> res.linear, res.n_coast
    (True, 0)
    """
    w0 = time.perf_counter()
    if not isinstance(model, ExplorerModel):
        raise ParameterError("model", type(model).__name__, "an ExplorerModel from build_explorer")
    dfl = model.defaults
    tau_d = check_nonnegative("drag_torque", dfl["drag_torque"] if drag_torque is None else drag_torque, "N·m")
    b = check_positive("backlash", dfl["backlash"] if backlash is None else backlash, "m")
    amp = check_nonnegative("amplitude", dfl["amplitude"] if amplitude is None else amplitude, "N·m")
    omega = check_positive("frequency", dfl["frequency"] if frequency is None else frequency, "rad/s")
    zeta = check_range("damping_ratio", dfl["damping_ratio"] if damping_ratio is None else damping_ratio,
                       0.0, 1.0, hi_open=True)
    settle_periods = check_int("settle_periods", settle_periods, 0, 10_000)
    n_periods = check_int("n_periods", n_periods, 1, 10_000)
    samples_per_period = check_int("samples_per_period", samples_per_period, 64)
    check_count("samples_per_period", samples_per_period, n_periods * samples_per_period, MAX_SAMPLES,
                "samples (n_periods x samples_per_period)")
    d = model.driver
    pair = RattlePair(d.driven_inertia, d.rb_driving, d.rb_driven, d.stiffness, b, damping_ratio=zeta,
                      drag_torque=tau_d)
    period = 2.0 * math.pi / omega
    t0, t1 = settle_periods * period, (settle_periods + n_periods) * period
    t = np.linspace(t0, t1, n_periods * samples_per_period + 1)
    stage = decoupled_baseline(model.baseline, (0.0, t1), "harmonic", amplitudes=[amp], frequencies=[omega],
                               phases=[0.0])
    pr = stage.solve_pair(model.pair, "exact", (0.0, 0.0), t, rattle_pair=pair)
    hr, sol, f = stage.response, pr.solution, pr.force
    a_d = pr.driving_acceleration
    _, a_g = driven_gear_acceleration(sol, a_d, r_driving=d.rb_driving, r_driven=d.rb_driven,
                                      q_ddot=pr.relative_acceleration)
    a_f = hr.acceleration(model.baseline.engine_dof, t)
    if amp > 0.0:
        index = e1(t, a_g, t, a_f, period=period, t_start=t0, n_periods=n_periods, kind="acceleration",
                   method="uniform", samples_per_period=samples_per_period)
    else:
        index = 0.0  # no excitation: no flywheel reference; a drag-loaded gear at rest has no rattle either
    st = impact_statistics(sol.events, t_span=(t0, t1))
    mode = classify_rattle_mode(sol, period=period, t_span=(t0, t1)).label
    return ExplorerResult(
        params={"drag_torque": tau_d, "backlash": b, "amplitude": amp, "frequency": omega, "damping_ratio": zeta},
        period=period, t=t, q=sol.y[:, 0], dq=sol.y[:, 1], force=f, alpha_driven=a_g, alpha_driving=a_d,
        e1=float(index), impacts_per_period=st.n_impacts / n_periods, n_drive=st.drive.n, n_coast=st.coast.n,
        mode=mode, max_force=float(np.max(np.abs(f))), linear=hr.linear, response=hr,
        wall=time.perf_counter() - w0, pipeline=pr,
    )


def random_settings(n: int, seed: int = 0) -> list[dict[str, float]]:
    """``n`` slider settings drawn uniformly over the ranges of :data:`SLIDERS` (SI units).

    Parameters
    ----------
    n : int
        Number of settings.
    seed : int
        Seed of :func:`numpy.random.default_rng`.
    """
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ParameterError("n", n, "an integer >= 1")
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        out.append({name: float(rng.uniform(lo, hi)) * unit for name, (_l, lo, hi, _s, unit) in SLIDERS.items()})
    return out

