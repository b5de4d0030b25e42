r"""Decoupled versus full model: the verification study of Zhao (2002), §2.5 (Figs 2.11–2.18, Table 2.1).

The thesis's central modelling claim is that the backlash of the unladen gears may be left out of
the baseline.  Two models of one engaged speed are compared:

*full* (:func:`rattle.models.full.build_full`)
    every unladen loose gear has its own DOF and its backlash contact, so each impact acts back on
    its driving member ("hit back");
*decoupled* (Zhao 2002, eqs 2.16–2.21)
    each loose gear is lumped onto the station of its driving member, reflected through the mesh
    (eq 2.19),

    .. math:: I_d \leftarrow I_d + I_g\,(r_{b,d}/r_{b,g})^2 ,

    the baseline is solved alone, and then the rattle SDOF of every unladen pair,

    .. math:: m_e\ddot q + f_n(q,\dot q) = m_e r_{b,d}\,\ddot\theta_d(t) + \tau_d/r_{b,g},
              \qquad m_e = I_g/r_{b,g}^2 ,

    is driven by the baseline's driving-member acceleration :math:`\ddot\theta_d(t)`.

The decoupled model is solved by the pipeline of :mod:`rattle.simulation.decoupled` in three variants:

``"decoupled"`` (sampled drive, LSODA)
    the baseline integrated with Radau, its driving acceleration sampled on a uniform grid and
    splined, every SDOF integrated with LSODA and located, restarted contact switches
    (:func:`rattle.solvers.pair_methods.solve_pair`) — the thesis's procedure (ODE solvers for both steps);
``"decoupled_exact"`` (sampled drive, exact SDOF)
    the same baseline samples as a :class:`~rattle.components.drives.PiecewiseLinearDrive`, every SDOF solved
    by the exact piecewise solver (:func:`rattle.solvers.exact.solve_pair_exact`);
``"decoupled_harmonic"`` (harmonic drive, exact SDOF)
    no baseline integration: the steady frequency response of the linearised rigid baseline
    (:func:`~rattle.simulation.drives.harmonic_response`) drives the exact SDOF; it omits the start-up transient.

Rattle index
------------
:math:`E_1 = \langle\ddot\theta_g^2\rangle_W/\langle\ddot\theta_f^2\rangle_W` (Zhao 2002, §4.5;
:func:`rattle.analysis.indices.e1`) over the window :math:`W` of ``n_periods`` whole excitation periods that
starts after ``settle_periods`` periods.  Two evaluations are reported:

* ``"thesis"`` — forward differences of the velocities on each solver's own grid and a plain sample
  mean (the thesis's procedure; grid dependent, see :mod:`rattle.analysis.indices`);
* ``"uniform"`` — the velocities resampled on a uniform grid of 65536 intervals per period, central
  differences and the trapezoid rule (the recommendation of book/parameters.md#readings-of-garbled-equations).

Because the rattle is chaotic, full and decoupled trajectories part after a few periods and only
statistics compare.  The standard error of each windowed E1 is estimated by batch means over single
periods, :math:`\mathrm{SE} = s(\langle\ddot\theta_g^2\rangle_k)/\sqrt{K}\,/\,\langle\ddot\theta_f^2\rangle_W`,
and that of a ratio by adding the relative errors of its two independent runs in quadrature.

References
----------
Zhao, W. (2002), *Modeling and Analysis of Gear Rattle in Automotive Transmissions*, PhD thesis,
U. Maryland, §2.5, eqs 2.12–2.21, Figs 2.11–2.18, Table 2.1; §4.5 (rattle indices).
"""


from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from rattle._validate import check_choice, check_positive
from rattle.analysis.impacts import driven_gear_acceleration, driven_gear_velocity, impact_statistics
from rattle.analysis.indices import DEFAULT_SAMPLES_PER_PERIOD, combine_rss, e1, mean_square
from rattle.analysis.modes import classify_rattle_mode
from rattle.errors import ParameterError
from rattle.models.baseline import DrivingGear, build_baseline
from rattle.models.full import FullModel, build_full
from rattle.simulation.baseline import simulate_baseline
from rattle.simulation.decoupled import (
    DRIVE_SAMPLE_DT,
    DecoupledPair,
    check_study_pair,
    decoupled_baseline,
    simulate_decoupled,
    solve_decoupled,
)
from rattle.simulation.four_dof import simulate_four_dof
from rattle.simulation.full import simulate_full_model
from rattle.solution import ContactEvent, Solution
from rattle.solvers.ode import solve_pair_ode
from rattle.transmission.spec import Transmission

#: Speed -> (pair, decoupled E1, full E1, printed ratio), as printed in Table 2.1 of Zhao (2002).
THESIS_TABLE_2_1: dict[int, tuple[int, float, float, float]] = {
    1: (2, 0.8741, 0.7904, 1.1059),
    2: (1, 0.5130, 0.4672, 1.0980),
    3: (1, 0.4387, 0.3948, 1.1112),
    4: (1, 0.3525, 0.3202, 1.1007),
    5: (1, 0.6932, 0.6325, 1.0959),
}

#: Which unladen pairs get their own DOF in the full model of :func:`compare_speed`: only the reported one (the
#: structure of Zhao 2002, Fig 2.11, applied to every speed) or all of them.
FREE_PAIRS = ("reported", "all")

#: E1 evaluations reported by the study (see the module docstring).
E1_METHODS = ("thesis", "uniform")

#: Largest step of the full model (:func:`rattle.simulation.full.simulate_full_model` default) [s], used for the
#: "matched" thesis-method SDOF.
MATCHED_MAX_STEP = 1.0e-4


# ------------------------------------------------------------------------------------ lumping (eq 2.19)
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


# -------------------------------------------------------------------------------------- hit back
@dataclass(frozen=True)
class HitBack:
    """How much the rattle impacts act back on the driving gear (full minus decoupled).

    Attributes
    ----------
    t_span : (float, float)
        Window compared [s].
    max_alpha_dec, max_alpha_diff : float
        ``max |alpha_dec|`` and ``max |alpha_full - alpha_dec|`` of the driving gear [rad/s²].
    rms_alpha_dec, rms_alpha_diff : float
        RMS of the same [rad/s²].
    max_ratio, rms_ratio : float
        ``max_alpha_diff / max_alpha_dec`` and ``rms_alpha_diff / rms_alpha_dec`` [-].
    max_theta_diff : float
        ``max |theta_full - theta_dec|`` [rad].
    max_omega_diff, ptp_omega_dec : float
        ``max |omega_full - omega_dec|`` and the peak-to-peak decoupled speed [rad/s].
    """

    t_span: tuple[float, float]
    max_alpha_dec: float
    max_alpha_diff: float
    rms_alpha_dec: float
    rms_alpha_diff: float
    max_ratio: float
    rms_ratio: float
    max_theta_diff: float
    max_omega_diff: float
    ptp_omega_dec: float

    def as_dict(self) -> dict[str, float]:
        """Plain dict (JSON-ready)."""
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in self.__dict__.items()}


def hit_back(full: Solution, decoupled: Solution, dof: int, n_dof: int,
             t_span: tuple[float, float] | None = None) -> HitBack:
    """Size of the hit-back spikes in the full model's driving-gear acceleration.

    Parameters
    ----------
    full, decoupled : Solution
        Same layout and the same output grid (e.g. :func:`rattle.simulation.four_dof.simulate_four_dof` with one
        ``t_eval``): ``y = [theta, theta']``, ``extras["alpha"]`` from the equations of motion.
    dof : int
        Column of the driving gear (1 = input shaft in the 4-DOF model).
    n_dof : int
        Number of angles in ``y`` (speeds follow).
    t_span : (float, float), optional
        Window [s]; default the whole grid.

    Returns
    -------
    HitBack
    """
    if full.t.shape != decoupled.t.shape or not np.allclose(full.t, decoupled.t, rtol=0, atol=1e-12):
        raise ParameterError("decoupled", "different output grid", "the same t as the full solution")
    t = full.t
    lo, hi = (float(t[0]), float(t[-1])) if t_span is None else (float(t_span[0]), float(t_span[1]))
    m = (t >= lo) & (t <= hi)
    if np.count_nonzero(m) < 2:
        raise ParameterError("t_span", t_span, "a window holding at least 2 output times")
    a_f, a_d = full.extras["alpha"][m, dof], decoupled.extras["alpha"][m, dof]
    diff = a_f - a_d
    rms = lambda x: float(np.sqrt(np.mean(x**2)))  # noqa: E731
    om_d = decoupled.y[m, n_dof + dof]
    return HitBack(
        t_span=(lo, hi),
        max_alpha_dec=float(np.max(np.abs(a_d))), max_alpha_diff=float(np.max(np.abs(diff))),
        rms_alpha_dec=rms(a_d), rms_alpha_diff=rms(diff),
        max_ratio=float(np.max(np.abs(diff)) / np.max(np.abs(a_d))), rms_ratio=rms(diff) / rms(a_d),
        max_theta_diff=float(np.max(np.abs(full.y[m, dof] - decoupled.y[m, dof]))),
        max_omega_diff=float(np.max(np.abs(full.y[m, n_dof + dof] - om_d))),
        ptp_omega_dec=float(np.ptp(om_d)),
    )


@dataclass(frozen=True)
class FourDofStudy:
    """The 4-DOF model of Zhao (2002), Fig 2.11, solved full and decoupled on one output grid.

    Attributes
    ----------
    full, decoupled : Solution
        From :func:`rattle.simulation.four_dof.simulate_four_dof`; ``y = [theta_1..4, theta'_1..4]`` (engine, input
        shaft = driving pinion, output shaft, loose 2nd gear).
    hit_back : HitBack
        Driving-gear (input shaft) comparison over the whole run.
    hit_back_steady : HitBack
        The same after the first ``settle`` seconds.
    inertia : LumpedInertia
        Driving-station inertia with and without the loose gear (eq 2.19).
    gear : DrivingGear
        Pair 2 as the full model sees it (base radii [m], stiffness [N/m], damping [N·s/m], ...).
    wall_full, wall_decoupled : float
        Wall-clock times of the two runs [s].
    """

    full: Solution
    decoupled: Solution
    hit_back: HitBack
    hit_back_steady: HitBack
    inertia: LumpedInertia
    gear: DrivingGear
    wall_full: float
    wall_decoupled: float

    DOF_NAMES = ("engine", "input", "output", "loose 2")


def four_dof_study(transmission: Transmission, t_end: float = 1.0, dt: float = 1.0e-5,
                   settle: float = 0.5) -> FourDofStudy:
    """Solve the 4-DOF model (speed 1, pair 2, rigid shafts) full and decoupled and compare them.

    Parameters
    ----------
    transmission : Transmission
    t_end : float
        Simulated time [s] (the thesis plotted 1 s).
    dt : float
        Output step [s]; small against the ~0.15 ms contact so the spikes are resolved.
    settle : float
        Start of the "steady" hit-back window [s].

    Returns
    -------
    FourDofStudy
    """
    t_end = check_positive("t_end", t_end, "s")
    dt = check_positive("dt", dt, "s")
    settle = check_positive("settle", settle, "s")
    if not settle < t_end:
        raise ParameterError("settle", settle, f"< t_end = {t_end:g} s")
    te = np.linspace(0.0, t_end, round(t_end / dt) + 1)
    w0 = time.perf_counter()
    full = simulate_four_dof(transmission, "full", (0.0, t_end), t_eval=te)
    w1 = time.perf_counter()
    dec = simulate_four_dof(transmission, "decoupled", (0.0, t_end), t_eval=te)
    w2 = time.perf_counter()
    return FourDofStudy(
        full=full, decoupled=dec, hit_back=hit_back(full, dec, 1, 4),
        hit_back_steady=hit_back(full, dec, 1, 4, (settle, t_end)),
        inertia=lumped_inertia(transmission, 1, 2), gear=build_full(transmission, 1, pairs=(2,)).gears[0],
        wall_full=w1 - w0, wall_decoupled=w2 - w1,
    )


# ---------------------------------------------------------------------------------- rattle index
@dataclass(frozen=True)
class _Window:
    period: float
    settle_periods: int
    n_periods: int

    @property
    def t_start(self) -> float:
        return self.settle_periods * self.period

    @property
    def t_end(self) -> float:
        return (self.settle_periods + self.n_periods) * self.period


@dataclass(frozen=True)
class _Signals:
    """Velocities of one driven gear and of the flywheel, each on its own grid [s, rad/s]."""

    t_g: np.ndarray
    v_g: np.ndarray
    t_f: np.ndarray
    v_f: np.ndarray


def _e1_window(sig: _Signals, win: _Window, method: str) -> float:
    return e1(sig.t_g, sig.v_g, sig.t_f, sig.v_f, period=win.period, t_start=win.t_start,
              n_periods=win.n_periods, kind="velocity", method=method)


def _per_period_ms(t: np.ndarray, x: np.ndarray, win: _Window, spp: int, kind: str = "velocity") -> np.ndarray:
    """Uniform mean square [rad²/s⁴] of one signal in each period of the window."""
    lo = max(0, int(np.searchsorted(t, win.t_start)) - 2)
    out = []
    for k in range(win.n_periods):
        ta = win.t_start + k * win.period
        i0 = max(lo, int(np.searchsorted(t, ta, side="right")) - 2)
        i1 = min(t.size, int(np.searchsorted(t, ta + win.period, side="left")) + 2)
        out.append(mean_square(t[i0:i1], x[i0:i1], period=win.period, t_start=ta, kind=kind,
                               samples_per_period=spp))
    return np.array(out)


def _se(ms_g: np.ndarray, ms_f: np.ndarray) -> float:
    """Batch-means standard error of ``mean(ms_g) / mean(ms_f)`` (one batch per period) [-]."""
    return float(np.std(ms_g, ddof=1) / math.sqrt(ms_g.size) / np.mean(ms_f))


def _window_grid(win: _Window, spp: int) -> np.ndarray:
    """``spp`` uniform intervals per period over the window [s]."""
    return np.linspace(win.t_start, win.t_end, win.n_periods * spp + 1)


def _periods_ms(pr: DecoupledPair, win: _Window, spp: int) -> np.ndarray:
    """Mean square of the driven-gear acceleration in each period of the window [rad²/s⁴].

    ``pr`` is the pipeline's SDOF sampled on :func:`_window_grid`; the acceleration comes from the
    equations of motion (``q''`` of the SDOF, the drive's ``theta_d''``).
    """
    s, rp = pr.solution, pr.rattle_pair
    _, a_g = driven_gear_acceleration(s, pr.driving_acceleration, r_driving=rp.base_radius_driving,
                                      r_driven=rp.base_radius_driven, q_ddot=pr.relative_acceleration)
    out = []
    for k in range(win.n_periods):
        rows = slice(k * spp, (k + 1) * spp + 1)
        out.append(mean_square(s.t[rows], a_g[rows], period=win.period, t_start=win.t_start + k * win.period,
                               kind="acceleration", samples_per_period=spp))
    return np.array(out)


def _pair_events(sol: Solution, pair: int) -> tuple[ContactEvent, ...]:
    pairs = sol.stats.get("event_pairs")
    if pairs is None:
        return sol.events
    return tuple(e for e, p in zip(sol.events, pairs, strict=True) if p == pair)


def _impacts(events: Sequence[ContactEvent], win: _Window) -> dict[str, Any]:
    span = (win.t_start, win.t_end)
    st = impact_statistics(list(events), t_span=span)
    mode = classify_rattle_mode(list(events), period=win.period, t_span=span)
    return {
        "impacts_per_period": st.n_impacts / win.n_periods, "drive": st.drive.n, "coast": st.coast.n,
        "mean_impact_speed": 0.0 if st.total.mean is None else st.total.mean, "mode": mode.label,
    }


#: Models of a :class:`SpeedComparison` and the E1 methods each one reports.
STUDY_MODELS = {
    "full": ("thesis", "uniform"),
    "decoupled": ("thesis", "uniform"),
    "decoupled_exact": ("uniform",),
    "decoupled_harmonic": ("uniform",),
}


@dataclass(frozen=True)
class SpeedComparison:
    """Decoupled versus full rattle index of one speed (one row of Table 2.1).

    Attributes
    ----------
    speed, pair : int
        Engaged speed and the reported unladen pair.
    pairs : tuple of int
        All unladen pairs, every one with its own DOF and backlash in the full model.
    period : float
        Excitation period [s].
    window : (float, float)
        Averaging window [s] (whole periods after ``settle_periods``).
    n_periods, settle_periods : int
        Periods averaged and skipped.
    e1 : dict
        ``e1[model][method][pair]`` for the models and methods of :data:`STUDY_MODELS`: ``"full"``,
        ``"decoupled"`` (baseline + LSODA SDOF at :func:`rattle.solvers.pair_methods.solve_pair` defaults),
        ``"decoupled_exact"`` (same baseline samples, exact SDOF), ``"decoupled_harmonic"``
        (steady frequency response + exact SDOF).
    e1_thesis_matched : float
        Thesis-method E1 of the reported pair, decoupled, with its SDOF integrated on the full model's
        step limits (LSODA, rtol 1e-7, max step 1e-4 s) [-].
    se : dict
        ``se[model][pair]``: batch-means standard error of the uniform E1 [-].
    per_period : dict
        ``per_period[model]``: uniform E1 of the reported pair in each period of the window [-].
    impacts : dict
        ``impacts[model][pair]``: impacts per period, drive/coast counts, mean impact speed [m/s], mode.
    inertia_ratio : float
        ``x = I_g (r_b,d/r_b,g)^2 / I_d``: reflected loose-gear inertia of the reported pair over the
        inertia of its driving station in the full model [-].  For impacts at equal speeds and rates,
        a two-body impact predicts ``E1_dec / E1_full`` between ``1 + x`` and ``(1 + x)^{3/2}``.
    driving_amplitude, flywheel_amplitude : float
        Steady acceleration amplitudes of the reported pair's driving member and of the flywheel from
        the frequency response of the lumped baseline [rad/s²].
    e1_locked : float
        E1 the reported gear would have if it were locked to its driver (no rattle):
        ``(r_b,d/r_b,g)^2 <theta_d''^2>/<theta_f''^2>`` from the steady frequency response [-].
    wall : dict
        Solve times [s]: ``full`` (all pairs coupled), ``baseline`` (stage 1 of the decoupled pipeline:
        lumped, Radau, sampled drive), ``sdof_ode``, ``sdof_exact`` (stage 2, all pairs, without dense
        output), ``harmonic`` (both stages: frequency response + exact SDOFs).
    """

    speed: int
    pair: int
    pairs: tuple[int, ...]
    period: float
    window: tuple[float, float]
    n_periods: int
    settle_periods: int
    e1: dict[str, dict[str, dict[int, float]]]
    e1_thesis_matched: float
    se: dict[str, dict[int, float]]
    per_period: dict[str, list[float]]
    impacts: dict[str, dict[int, dict[str, Any]]]
    inertia_ratio: float
    driving_amplitude: float
    flywheel_amplitude: float
    e1_locked: float
    wall: dict[str, float] = field(default_factory=dict)

    def value(self, model: str, method: str = "uniform") -> float:
        """E1 of the reported pair [-]."""
        return self.e1[model][method][self.pair]

    def rss(self, model: str, method: str = "uniform") -> float:
        """Root-sum-square of E1 over all unladen pairs (Zhao 2002, §4.5) [-]."""
        return combine_rss([self.e1[model][method][p] for p in self.pairs])

    def ratio(self, method: str = "uniform", decoupled: str = "decoupled") -> float:
        """Decoupled / full E1 of the reported pair [-]."""
        return self.value(decoupled, method) / self.value("full", method)

    def ratio_se(self, decoupled: str = "decoupled") -> float:
        """Standard error of the uniform ratio (relative errors of the two runs in quadrature) [-]."""
        d, f = self.value(decoupled), self.value("full")
        return self.ratio("uniform", decoupled) * math.hypot(self.se[decoupled][self.pair] / d,
                                                             self.se["full"][self.pair] / f)

    def rss_ratio(self, method: str = "uniform", decoupled: str = "decoupled") -> float:
        """Decoupled / full RSS index [-]."""
        return self.rss(decoupled, method) / self.rss("full", method)

    @property
    def decoupled_time(self) -> dict[str, float]:
        """Solve time of each decoupled variant, all unladen pairs [s]."""
        w = self.wall
        return {"ode": w["baseline"] + w["sdof_ode"], "exact": w["baseline"] + w["sdof_exact"],
                "harmonic": w["harmonic"]}


def compare_speed(
    transmission: Transmission,
    speed: int,
    pair: int | None = None,
    settle_periods: int = 6,
    n_periods: int = 20,
    samples_per_period: int = DEFAULT_SAMPLES_PER_PERIOD,
    exact_samples_per_period: int = 16384,
    rtol: float = 1e-7,
    free_pairs: str = "reported",
    initial: str | None = None,
    reuse: SpeedComparison | None = None,
) -> SpeedComparison:
    """Full and decoupled models of one speed (rigid shafts), E1 of every unladen pair.

    The full model has the reported pair (``free_pairs="reported"``, the structure of Fig 2.11 and, we read,
    of Table 2.1) or all unladen pairs (``"all"``) free with their backlash (:func:`rattle.models.full.build_full`);
    the decoupled baseline lumps all of them (eq 2.19).  Both start from the transmission's
    ``excitation.initial_state`` (or ``initial``) with every loose gear centred in its backlash and co-moving.

    Parameters
    ----------
    transmission : Transmission
    speed : int
        Engaged speed.
    pair : int, optional
        Reported pair; default the thesis's (:data:`THESIS_PAIRS`).
    settle_periods : int
        Excitation periods skipped before the window (start-up transient) [-].
    n_periods : int
        Periods averaged, >= 2 [-].
    samples_per_period : int
        Uniform intervals per period for the uniform E1 of the ODE solutions (velocities resampled
        and differentiated) [-].
    exact_samples_per_period : int
        Uniform samples per period of the exact solutions' equations-of-motion accelerations [-].
    rtol : float
        Relative tolerance of the full model (LSODA, :func:`rattle.simulation.full.simulate_full_model`) [-].
    free_pairs : {"reported", "all"}
        Unladen pairs with their own DOF in the full model (:data:`FREE_PAIRS`).
    initial : {"windup", "rest", "equilibrium"}, optional
        Start of both models (default the transmission's).
    reuse : SpeedComparison, optional
        A comparison of the same speed, pair and window whose decoupled results (which do not depend on
        ``free_pairs``) are taken over instead of being solved again; it must cover every pair of this full model.

    Returns
    -------
    SpeedComparison
    """
    sp, p = check_study_pair(transmission, speed, pair)
    if isinstance(settle_periods, bool) or not isinstance(settle_periods, int) or settle_periods < 0:
        raise ParameterError("settle_periods", settle_periods, "an integer >= 0")
    if isinstance(n_periods, bool) or not isinstance(n_periods, int) or n_periods < 2:
        raise ParameterError("n_periods", n_periods, "an integer >= 2 (standard error by batch means)")
    check_positive("rtol", rtol)
    check_choice("free_pairs", free_pairs, FREE_PAIRS)
    if reuse is not None and (reuse.speed, reuse.pair, reuse.settle_periods, reuse.n_periods) != (
            sp, p, settle_periods, n_periods):
        raise ParameterError("reuse", (reuse.speed, reuse.pair, reuse.settle_periods, reuse.n_periods),
                             f"a comparison of speed {sp}, pair {p}, {settle_periods} + {n_periods} periods")
    ex = transmission.excitation
    omega = ex.frequencies[int(np.argmax(ex.amplitudes))]
    win = _Window(2.0 * math.pi / omega, settle_periods, n_periods)
    span = (0.0, win.t_end)
    spp, spp_x = samples_per_period, exact_samples_per_period
    wall: dict[str, float] = {}
    e1s: dict[str, dict[str, dict[int, float]]] = {k: {m: {} for m in ms} for k, ms in STUDY_MODELS.items()}
    ses: dict[str, dict[int, float]] = {k: {} for k in STUDY_MODELS}
    per: dict[str, list[float]] = {}
    imp: dict[str, dict[int, dict[str, Any]]] = {k: {} for k in STUDY_MODELS}

    def store(key: str, pid: int, ms_g: np.ndarray, ms_f: np.ndarray) -> None:
        ses[key][pid] = _se(ms_g, ms_f)
        if pid == p:
            per[key] = [float(x) for x in ms_g / ms_f]

    # ---- full model: all unladen pairs free
    fm: FullModel = build_full(transmission, sp, pairs=None if free_pairs == "all" else (p,))
    w0 = time.perf_counter()
    sf = simulate_full_model(fm, span, rtol=rtol, initial=initial)
    wall["full"] = time.perf_counter() - w0
    nb, n = fm.baseline.n_dof, fm.n_dof
    pairs = fm.pairs
    v_f = sf.y[:, n + fm.baseline.engine_dof]
    ms_f_full = _per_period_ms(sf.t, v_f, win, spp)
    for j, pid in enumerate(pairs):
        sig = _Signals(sf.t, sf.y[:, n + nb + j], sf.t, v_f)
        for m in STUDY_MODELS["full"]:
            e1s["full"][m][pid] = _e1_window(sig, win, m)
        store("full", pid, _per_period_ms(sf.t, sig.v_g, win, spp), ms_f_full)
        imp["full"][pid] = _impacts(_pair_events(sf, pid), win)

    if reuse is not None:
        if not set(pairs) <= set(reuse.e1["decoupled"]["uniform"]):
            raise ParameterError("reuse", reuse.pairs, f"a comparison covering the pairs {pairs}")
        for key in STUDY_MODELS:
            if key != "full":
                e1s[key], ses[key], imp[key] = reuse.e1[key], reuse.se[key], reuse.impacts[key]
                per[key] = reuse.per_period[key]
        wall.update({k: v for k, v in reuse.wall.items() if k != "full"})
        gf = fm.baseline.driver(p)
        return SpeedComparison(
            speed=sp, pair=p, pairs=pairs, period=win.period, window=(win.t_start, win.t_end), n_periods=n_periods,
            settle_periods=settle_periods, e1=e1s, e1_thesis_matched=reuse.e1_thesis_matched, se=ses,
            per_period=per, impacts=imp, inertia_ratio=gf.driven_inertia * gf.ratio**2 / float(fm.baseline.M[
                gf.dof, gf.dof]), e1_locked=reuse.e1_locked, wall=wall, driving_amplitude=reuse.driving_amplitude,
            flywheel_amplitude=reuse.flywheel_amplitude)

    # ---- decoupled (the pipeline): lumped baseline, sampled driving accelerations
    base = build_baseline(transmission, sp)
    stage = decoupled_baseline(base, span, "sampled", sample_dt=DRIVE_SAMPLE_DT, initial=initial)
    wall["baseline"] = stage.wall
    sb = stage.solution
    sn = simulate_baseline(base, span, initial=initial)  # native grid: the flywheel signal of the thesis method
    n0 = base.n_dof
    v_f_base = sb.y[:, n0 + base.engine_dof]
    ms_f_base = _per_period_ms(sb.t, v_f_base, win, spp)
    grid_x = _window_grid(win, spp_x)
    wall["sdof_ode"] = wall["sdof_exact"] = 0.0
    e1_matched = math.nan
    for pid in pairs:
        po = stage.solve_pair(pid, "LSODA")  # cubic spline of the samples, solve_pair defaults
        wall["sdof_ode"] += po.wall
        so, rp = po.solution, po.rattle_pair
        radii = {"r_driving": rp.base_radius_driving, "r_driven": rp.base_radius_driven}
        _, v_g = driven_gear_velocity(so, po.motion.velocity, **radii)
        sig = _Signals(so.t, v_g, sn.t, sn.y[:, n0 + base.engine_dof])
        e1s["decoupled"]["thesis"][pid] = _e1_window(sig, win, "thesis")
        sig_u = _Signals(so.t, v_g, sb.t, v_f_base)
        e1s["decoupled"]["uniform"][pid] = _e1_window(sig_u, win, "uniform")
        store("decoupled", pid, _per_period_ms(so.t, v_g, win, spp), ms_f_base)
        imp["decoupled"][pid] = _impacts(so.events, win)
        if pid == p:  # the thesis method again, the SDOF on the full model's step limits
            sm = solve_pair_ode(rp, po.drive, span, (0.0, 0.0), method="LSODA", rtol=rtol,
                                max_step=MATCHED_MAX_STEP, contact_step_fraction=1.0)
            _, v_m = driven_gear_velocity(sm, po.motion.velocity, **radii)
            e1_matched = _e1_window(_Signals(sm.t, v_m, sn.t, sn.y[:, n0 + base.engine_dof]), win, "thesis")
        # exact SDOF on the same samples (piecewise linear); timed without output, then sampled on the window
        wall["sdof_exact"] += stage.solve_pair(pid, "exact").wall
        pe = stage.solve_pair(pid, "exact", t_eval=grid_x)
        ms_g = _periods_ms(pe, win, spp_x)
        e1s["decoupled_exact"]["uniform"][pid] = float(np.mean(ms_g) / np.mean(ms_f_base))
        store("decoupled_exact", pid, ms_g, ms_f_base)
        imp["decoupled_exact"][pid] = _impacts(pe.solution.events, win)

    # ---- decoupled, harmonic drive (steady frequency response) + exact SDOF
    w0 = time.perf_counter()
    harm = solve_decoupled(base, span, pairs, "harmonic", "exact")
    wall["harmonic"] = time.perf_counter() - w0
    hr = harm.baseline.response
    ms_f_harm = np.full(n_periods, hr.mean_square_acceleration(base.engine_dof))
    gf = fm.baseline.driver(p)
    x_ratio = gf.driven_inertia * gf.ratio**2 / float(fm.baseline.M[gf.dof, gf.dof])
    gd = base.driver(p)
    e1_locked = gd.ratio**2 * hr.mean_square_acceleration(gd.dof) / hr.mean_square_acceleration(base.engine_dof)
    for pid in pairs:
        ph = harm.baseline.solve_pair(pid, "exact", t_eval=grid_x)
        ms_g = _periods_ms(ph, win, spp_x)
        e1s["decoupled_harmonic"]["uniform"][pid] = float(np.mean(ms_g) / ms_f_harm[0])
        store("decoupled_harmonic", pid, ms_g, ms_f_harm)
        imp["decoupled_harmonic"][pid] = _impacts(ph.solution.events, win)
    return SpeedComparison(
        speed=sp, pair=p, pairs=pairs, period=win.period, window=(win.t_start, win.t_end), n_periods=n_periods,
        settle_periods=settle_periods, e1=e1s, e1_thesis_matched=e1_matched, se=ses, per_period=per,
        impacts=imp, inertia_ratio=x_ratio, e1_locked=float(e1_locked), wall=wall,
        driving_amplitude=math.sqrt(2.0 * hr.mean_square_acceleration(gd.dof)),
        flywheel_amplitude=math.sqrt(2.0 * hr.mean_square_acceleration(base.engine_dof)),
    )


@dataclass(frozen=True)
class Table21:
    """Our Table 2.1: one :class:`SpeedComparison` per speed.

    Attributes
    ----------
    rows : tuple of SpeedComparison
        In speed order.
    """

    rows: tuple[SpeedComparison, ...]

    def row(self, speed: int) -> SpeedComparison:
        """The row of ``speed``."""
        for r in self.rows:
            if r.speed == speed:
                return r
        raise ParameterError("speed", speed, f"one of {[r.speed for r in self.rows]}")

    def ratios(self, method: str = "uniform", decoupled: str = "decoupled") -> np.ndarray:
        """Decoupled / full E1 of the reported pair, per speed [-]."""
        check_choice("method", method, E1_METHODS)
        return np.array([r.ratio(method, decoupled) for r in self.rows])

    def to_json(self) -> dict[str, Any]:
        """JSON-ready table (the regression quantity ``table2_1``); no wall-clock times."""
        out: dict[str, Any] = {}
        for r in self.rows:
            d: dict[str, Any] = {"pair": r.pair, "unladen_pairs": list(r.pairs), "window_s": list(r.window),
                                 "n_periods": r.n_periods}
            for model, by_method in r.e1.items():
                for method, vals in by_method.items():
                    d[f"e1_{method}_{model}"] = vals[r.pair]
                    d[f"rss_{method}_{model}"] = combine_rss([vals[q] for q in r.pairs])
                d[f"se_uniform_{model}"] = r.se[model][r.pair]
                d[f"impacts_per_period_{model}"] = r.impacts[model][r.pair]["impacts_per_period"]
                # the mode label of a chaotic window flips under round-off (double-sided <-> irregular at
                # speed 1): the table carries the share of drive-side impacts, a statistic, instead
                imp = r.impacts[model][r.pair]
                d[f"drive_share_{model}"] = imp["drive"] / max(imp["drive"] + imp["coast"], 1)
            d["e1_thesis_decoupled_matched"] = r.e1_thesis_matched
            d["inertia_ratio"] = r.inertia_ratio
            d["e1_locked"] = r.e1_locked
            d["driving_amplitude"] = r.driving_amplitude
            d["flywheel_amplitude"] = r.flywheel_amplitude
            for model in ("full", "decoupled"):
                d[f"mean_impact_speed_{model}"] = r.impacts[model][r.pair]["mean_impact_speed"]
            for method in E1_METHODS:
                d[f"ratio_{method}"] = r.ratio(method)
                d[f"rss_ratio_{method}"] = r.rss_ratio(method)
            d["ratio_thesis_matched"] = r.e1_thesis_matched / r.value("full", "thesis")
            for key in ("exact", "harmonic"):
                d[f"ratio_uniform_{key}"] = r.ratio("uniform", f"decoupled_{key}")
                d[f"rss_ratio_uniform_{key}"] = r.rss_ratio("uniform", f"decoupled_{key}")
                d[f"ratio_uniform_{key}_se"] = r.ratio_se(f"decoupled_{key}")
            d["ratio_uniform_se"] = r.ratio_se()
            thesis = THESIS_TABLE_2_1.get(r.speed)
            if thesis is not None and thesis[0] == r.pair:
                d["thesis_decoupled"], d["thesis_full"], d["thesis_ratio"] = thesis[1], thesis[2], thesis[3]
            out[f"speed{r.speed}"] = d
        return out


def table_2_1(
    transmission: Transmission,
    speeds: Sequence[int] = (1, 2, 3, 4, 5),
    pairs: dict[int, int] | None = None,
    settle_periods: int = 6,
    n_periods: int = 20,
    samples_per_period: int = DEFAULT_SAMPLES_PER_PERIOD,
    free_pairs: str = "reported",
    reuse: Table21 | None = None,
    rtol: float = 1e-7,
) -> Table21:
    """Table 2.1 of Zhao (2002) with our models: decoupled and full E1 for every requested speed.

    Parameters
    ----------
    transmission : Transmission
    speeds : sequence of int
        Speeds (default all five).
    pairs : dict, optional
        ``speed -> pair`` reported; default :data:`THESIS_PAIRS` (speed 1 pair 2, speeds 2–5 pair 1).
    settle_periods, n_periods, samples_per_period, free_pairs, rtol
        As in :func:`compare_speed`.
    reuse : Table21, optional
        A table of the same speeds and windows whose decoupled results are taken over
        (:func:`compare_speed`'s ``reuse``).

    Returns
    -------
    Table21
    """
    try:
        sps = list(speeds)
    except TypeError:
        raise ParameterError("speeds", speeds, "a sequence of speeds") from None
    if not sps:
        raise ParameterError("speeds", speeds, "at least one speed")
    chosen = [check_study_pair(transmission, s, None if pairs is None else pairs.get(s)) for s in sps]  # all first
    check_choice("free_pairs", free_pairs, FREE_PAIRS)
    rows = [compare_speed(transmission, sp, p, settle_periods, n_periods, samples_per_period, rtol=rtol,
                          free_pairs=free_pairs, reuse=None if reuse is None else reuse.row(sp)) for sp, p in chosen]
    return Table21(tuple(rows))


# ------------------------------------------------------------------------------------------- timing
def _best(fn, repeats: int) -> float:
    best = math.inf
    for _ in range(repeats):
        w0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - w0)
    return best


def time_models(transmission: Transmission, speed: int = 1, t_end: float = 1.0, repeats: int = 3,
                pairs: Sequence[int] | None = None) -> dict[str, float]:
    """Best-of-``repeats`` wall-clock times [s] of the full and the decoupled models over ``(0, t_end)``.

    All unladen pairs of ``speed`` (or ``pairs``) rattle, rigid shafts, constant laden mesh.  Keys: ``full``
    (:func:`rattle.simulation.full.simulate_full_model`), ``decoupled_package``
    (:func:`rattle.simulation.decoupled.simulate_decoupled`), ``baseline`` (stage 1, sampled), ``sdof_ode`` and
    ``sdof_exact`` (stage 2 with LSODA or the exact solver), ``harmonic`` (frequency response + exact SDOFs).

    Parameters
    ----------
    transmission : Transmission
    speed : int
    t_end : float
        Simulated time [s].
    repeats : int
        Repetitions; the minimum is kept (the machine is shared).
    pairs : sequence of int, optional
        Unladen pairs (default all of the speed).

    Returns
    -------
    dict of float
        Times [s], plus the derived ``decoupled_ode``, ``decoupled_exact`` (baseline + SDOFs).
    """
    sp = transmission.check_speed(speed)
    t_end = check_positive("t_end", t_end, "s")
    if isinstance(repeats, bool) or not isinstance(repeats, int) or repeats < 1:
        raise ParameterError("repeats", repeats, "an integer >= 1")
    fm = build_full(transmission, sp, pairs=None if pairs is None else tuple(pairs))
    ps = fm.pairs
    span = (0.0, t_end)
    out = {"full": _best(lambda: simulate_full_model(fm, span), repeats)}
    out["decoupled_package"] = _best(lambda: simulate_decoupled(transmission, sp, ps, span), repeats)
    base = build_baseline(transmission, sp)
    holder: dict[str, Any] = {}

    def run_base() -> None:
        holder["stage"] = decoupled_baseline(base, span, "sampled", sample_dt=DRIVE_SAMPLE_DT)

    out["baseline"] = _best(run_base, repeats)
    stage = holder["stage"]

    def run_ode() -> None:
        solve_decoupled(stage, pairs=ps, method="LSODA")

    def run_exact() -> None:
        solve_decoupled(stage, pairs=ps, method="exact")

    def run_harmonic() -> None:
        solve_decoupled(base, span, ps, "harmonic", "exact")

    out["sdof_ode"] = _best(run_ode, repeats)
    out["sdof_exact"] = _best(run_exact, repeats)
    out["harmonic"] = _best(run_harmonic, repeats)
    out["decoupled_ode"] = out["baseline"] + out["sdof_ode"]
    out["decoupled_exact"] = out["baseline"] + out["sdof_exact"]
    return out


def peak_force_per_impact_speed(sol: Solution, column: int = 0) -> np.ndarray:
    """Peak contact force of every complete contact divided by its impact speed [N·s/m].

    For an undamped linear contact of stiffness ``k`` the peak force of an impact at relative speed
    ``v`` is ``v sqrt(k mu)``, with ``mu`` the effective mass the contact sees: ``m_e`` when the
    driving gear's motion is prescribed (decoupled), the two-body reduced mass when it recoils (full).
    The ratio of the two is therefore a direct, nearly trajectory-independent measure of the hit back.

    Parameters
    ----------
    sol : Solution
        Output on a fine grid with ``extras["contact_force"]`` (columns = pairs) and the pair's events
        in ``sol.events`` (one pair, e.g. the 4-DOF model).
    column : int
        Column of ``contact_force``.

    Returns
    -------
    ndarray
        One value per contact that starts and ends inside the output.
    """
    f = np.abs(np.asarray(sol.extras["contact_force"])[:, column])
    t = sol.t
    out = []
    start: ContactEvent | None = None
    for e in sol.events:
        if e.entered:
            start = e
        elif start is not None and e.side == start.side and start.velocity != 0.0:
            m = (t >= start.t) & (t <= e.t)
            if np.any(m):
                out.append(float(np.max(f[m])) / abs(start.velocity))
            start = None
    return np.array(out)

