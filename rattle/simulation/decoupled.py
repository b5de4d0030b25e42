r"""The decoupled pipeline (Zhao 2002, §2.5.1): the baseline with every loose gear lumped, then each
unladen pair's rattle SDOF driven by its driving gear's motion.

Stage 1 — the driving-gear motion (:func:`decoupled_baseline`, a :class:`DecoupledBaseline`)
    The baseline with every unladen loose gear lumped on its driving station (eq 2.19) gives each
    driving gear's acceleration :math:`\ddot\theta_d(t)`, either

    ``"sampled"``
        integrated by a stiff SciPy solver (:func:`rattle.simulation.baseline.simulate_baseline`), its
        equations-of-motion acceleration sampled every ``sample_dt``: a
        :class:`~rattle.components.drives.PiecewiseLinearDrive` for the exact solver, a cubic
        :class:`SampledDrive` for the ODE solvers (which would otherwise restart at every knot); or
    ``"harmonic"``
        the steady frequency response of the baseline linearised at its operating point
        (:func:`harmonic_response`), a :class:`~rattle.components.drives.HarmonicDrive`: exact while the
        clutch stays in one stage (:attr:`HarmonicResponse.linear`), no start-up transient.

Stage 2 — the rattle SDOF of each pair (:meth:`DecoupledBaseline.solve_pair`, a :class:`DecoupledPair`)
    .. math:: m_e\ddot q + f_n(q,\dot q) = m_e r_{b,d}\,\ddot\theta_d(t) + \tau_d/r_{b,g},
              \qquad m_e = I_g/r_{b,g}^2 ,

    solved by any method of :func:`rattle.solvers.pair_methods.solve_pair` (``"exact"`` by default,
    or ``"LSODA"``, ``"Radau"``, ...).

:func:`solve_decoupled` runs both stages for several pairs (a :class:`DecoupledResult`), and
:func:`simulate_decoupled` lays the result out like :func:`rattle.simulation.full.simulate_full` so the
two models compare column by column.  The thesis's studies (:mod:`rattle.thesis.decoupling`) and the
explorer (:mod:`rattle.analysis.explorer`) are built on the same two stages.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from numbers import Integral
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from rattle._validate import MAX_SAMPLES, check_choice, check_count, check_positive
from rattle.components.drives import HarmonicDrive, PiecewiseLinearDrive
from rattle.errors import ParameterError, SolverError
from rattle.models.baseline import BaselineModel, DrivingGear, build_baseline
from rattle.models.full import build_full, check_pairs
from rattle.models.pair import RattlePair
from rattle.simulation.baseline import (
    DrivingGearMotion,
    check_output_times,
    check_solver_args,
    driving_gear_motion,
    simulate_baseline,
)
from rattle.simulation.drives import HarmonicMotion, HarmonicResponse, SampledDrive, harmonic_response
from rattle.solution import Solution
from rattle.solvers.pair_methods import solve_pair
from rattle.transmission.spec import Transmission

#: The unladen pair the thesis reported for each speed (Table 2.1).
THESIS_PAIRS: dict[int, int] = {1: 2, 2: 1, 3: 1, 4: 1, 5: 1}

#: Sampling step of the baseline's driving acceleration fed to the decoupled SDOFs [s] (the studies' default).
DRIVE_SAMPLE_DT = 1.0e-4

#: Driving-gear motions of stage 1 (module docstring).
DRIVES = ("sampled", "harmonic")

#: The interpolations of a sampled drive — ``"auto"`` is linear for the exact solver, cubic for the ODE solvers.
INTERPOLATIONS = ("auto", "linear", "cubic")

#: SDOF methods of stage 2 (those of :func:`rattle.solvers.pair_methods.solve_pair`).
SDOF_METHODS = ("exact", "LSODA", "Radau", "BDF", "DOP853", "RK45")

#: Absolute tolerance of the ODE SDOFs of :func:`simulate_decoupled` on ``(q [m], q' [m/s])``.
SDOF_ATOL = (1e-12, 1e-9)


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
    if isinstance(pair, bool) or not isinstance(pair, Integral) or int(pair) not in unl:
        raise ParameterError("pair", pair, f"an unladen pair of speed {sp}: {unl}")
    pair = int(pair)
    return sp, pair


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
@dataclass(frozen=True, eq=False)
class DecoupledBaseline:
    """Stage 1 of the decoupled pipeline: the lumped baseline and the motion of every driving gear.

    Built by :func:`decoupled_baseline`; :meth:`solve_pair` runs stage 2 for one pair.

    Attributes
    ----------
    model : BaselineModel
        The baseline (every unladen loose gear lumped, eq 2.19).
    drive : {"sampled", "harmonic"}
        How the driving-gear motion was obtained (module docstring).
    t_span : (float, float)
        Interval of the SDOFs [s] (sampled: the baseline's integration interval).
    solution : Solution or None
        Sampled: the baseline run (:func:`rattle.simulation.baseline.simulate_baseline`) at the sample
        grid and any extra output times; None for the harmonic drive.
    sample_rows : ndarray of int or None
        Sampled: rows of ``solution`` on the uniform sample grid of the drive.
    response : HarmonicResponse or None
        Harmonic: the frequency response; None for the sampled drive.
    wall : float
        Compute time of the stage [s].
    """

    model: BaselineModel
    drive: str
    t_span: tuple[float, float]
    solution: Solution | None
    sample_rows: np.ndarray | None
    response: HarmonicResponse | None
    wall: float
    _cache: dict[Any, Any] = field(default_factory=dict, repr=False)

    @property
    def sample_solution(self) -> Solution:
        """Sampled drive: the baseline on the uniform sample grid only (``y``, ``extras["alpha"]``)."""
        if self.solution is None or self.sample_rows is None:
            raise ParameterError("drive", self.drive, "'sampled' (a harmonic stage has no baseline run)")
        sol, rows = self.solution, self.sample_rows
        if rows.size == sol.t.size:
            return sol
        if "samples" not in self._cache:
            self._cache["samples"] = Solution(t=sol.t[rows], y=sol.y[rows], solver=sol.solver,
                                              extras={"alpha": sol.extras["alpha"][rows]})
        return self._cache["samples"]

    def motion(self, pair: int) -> DrivingGearMotion | HarmonicMotion:
        """Angle [rad], speed [rad/s] and acceleration [rad/s²] of the driving member of ``pair``.

        Sampled: a :class:`~rattle.simulation.baseline.DrivingGearMotion` (samples and interpolants);
        harmonic: a :class:`HarmonicMotion`.
        """
        key = ("motion", pair)
        if key not in self._cache:
            g = self.model.driver(pair)
            if self.response is not None:
                self._cache[key] = HarmonicMotion(pair=g.pair, dof=g.dof, dof_name=g.dof_name, response=self.response)
            else:
                self._cache[key] = driving_gear_motion(self.sample_solution, self.model, pair)
        return self._cache[key]

    def acceleration_drive(self, pair: int, interpolation: str = "linear") -> Any:
        """The driving-gear acceleration of ``pair`` as a drive object for the SDOF solvers [rad/s²].

        Parameters
        ----------
        pair : int
            Unladen pair.
        interpolation : {"linear", "cubic"}
            Sampled drive only: :class:`~rattle.components.drives.PiecewiseLinearDrive` (exact solver) or
            :class:`SampledDrive` (ODE solvers); ignored for the harmonic drive.

        Returns
        -------
        HarmonicDrive, PiecewiseLinearDrive or SampledDrive
        """
        check_choice("interpolation", interpolation, ("linear", "cubic"))
        g = self.model.driver(pair)
        if self.response is not None:
            return self.response.acceleration_drive(g.dof)
        s = self.sample_solution
        alpha = s.extras["alpha"][:, g.dof]
        return PiecewiseLinearDrive(s.t, alpha) if interpolation == "linear" else SampledDrive(s.t, alpha)

    def solve_pair(
        self,
        pair: int,
        method: str = "exact",
        y0: tuple[float, float] = (0.0, 0.0),
        t_eval: ArrayLike | None = None,
        *,
        rattle_pair: RattlePair | None = None,
        interpolation: str = "auto",
        rtol: float | None = None,
        atol: float | Sequence[float] | None = None,
        max_step: float | None = None,
    ) -> DecoupledPair:
        """Stage 2 for one pair: its rattle SDOF over :attr:`t_span` driven by its driving gear.

        Parameters
        ----------
        pair : int
            Unladen pair.
        method : str
            Any method of :func:`rattle.solvers.pair_methods.solve_pair` (:data:`SDOF_METHODS`).
        y0 : (float, float)
            Initial ``(q [m], q' [m/s])``; default centred in the backlash and co-moving.
        t_eval : array_like, optional
            Output times [s] (default: the solver's own grid).
        rattle_pair : RattlePair, optional
            The SDOF; default :func:`rattle_pair_of` the gear (e.g. a changed backlash or drag instead).
        interpolation : {"auto", "linear", "cubic"}
            Sampled drive: ``"auto"`` is linear for ``method="exact"``, cubic for the ODE methods.
        rtol, atol, max_step : optional
            Passed to :func:`rattle.solvers.pair_methods.solve_pair` (ODE methods) when given [-, (m, m/s), s].

        Returns
        -------
        DecoupledPair
        """
        check_choice("method", method, SDOF_METHODS)
        check_choice("interpolation", interpolation, INTERPOLATIONS)
        g = self.model.driver(pair)
        if rattle_pair is not None and not isinstance(rattle_pair, RattlePair):
            raise ParameterError("rattle_pair", type(rattle_pair).__name__, "a RattlePair")
        rp = rattle_pair_of(g) if rattle_pair is None else rattle_pair
        kind = interpolation if interpolation != "auto" else ("linear" if method == "exact" else "cubic")
        options = {k: v for k, v in (("rtol", rtol), ("atol", atol), ("max_step", max_step)) if v is not None}
        w0 = time.perf_counter()
        drive = self.acceleration_drive(pair, kind)
        sol = solve_pair(rp, drive, self.t_span, y0, method=method, t_eval=t_eval, **options)
        return DecoupledPair(pair=g.pair, gear=g, rattle_pair=rp, drive=drive, solution=sol, method=method,
                             wall=time.perf_counter() - w0, baseline=self)


@dataclass(frozen=True, eq=False)
class DecoupledPair:
    """Stage 2 of the decoupled pipeline for one unladen pair: its rattle SDOF and its driving gear.

    Attributes
    ----------
    pair, gear, rattle_pair : int, DrivingGear, RattlePair
        Pair id, its driving member in the baseline, the SDOF solved.
    drive : HarmonicDrive, PiecewiseLinearDrive or SampledDrive
        Driving-gear acceleration fed to the solver [rad/s²].
    solution : Solution
        The SDOF (:func:`rattle.solvers.pair_methods.solve_pair`): ``t`` [s], ``y = (q [m], q' [m/s])``,
        ``extras`` ``force`` [N], ``drive`` [m/s²], ``driving_acceleration`` [rad/s²], ``region``, and the
        contact events.
    method, wall : str, float
        SDOF method; solve time, drive construction included [s].
    baseline : DecoupledBaseline
        Stage 1 that drove it.
    """

    pair: int
    gear: DrivingGear
    rattle_pair: RattlePair
    drive: HarmonicDrive | PiecewiseLinearDrive | SampledDrive
    solution: Solution
    method: str
    wall: float
    baseline: DecoupledBaseline = field(repr=False)

    @property
    def motion(self) -> DrivingGearMotion | HarmonicMotion:
        """The driving gear's angle [rad], speed [rad/s], acceleration [rad/s²] (:meth:`DecoupledBaseline.motion`)."""
        return self.baseline.motion(self.pair)

    @cached_property
    def driving_acceleration(self) -> np.ndarray:
        """``theta_d''`` fed to the SDOF at ``solution.t`` [rad/s²] (the drive the solver saw)."""
        s = self.solution
        a = s.extras.get("driving_acceleration")
        return np.asarray(self.drive(s.t) if a is None else a, dtype=float).reshape(-1)

    @cached_property
    def force(self) -> np.ndarray:
        """Contact force ``f_n(q, q')`` at ``solution.t`` [N] (:meth:`BacklashContact.force`, eq 2.11)."""
        rp, s = self.rattle_pair, self.solution
        k = rp.stiffness_at(s.t) if rp.time_varying else None
        return np.asarray(rp.contact.force(s.y[:, 0], s.y[:, 1], k), dtype=float).reshape(-1)

    @cached_property
    def relative_acceleration(self) -> np.ndarray:
        """``q'' = u(t) - f_n / m_e`` at ``solution.t`` from the SDOF's equation of motion [m/s²]."""
        u = np.asarray(self.solution.extras["drive"], dtype=float).reshape(-1)
        return u - self.force / self.rattle_pair.effective_mass


def decoupled_baseline(
    model: BaselineModel,
    t_span: tuple[float, float],
    drive: str = "sampled",
    *,
    sample_dt: float = DRIVE_SAMPLE_DT,
    t_eval: ArrayLike | None = None,
    method: str = "Radau",
    rtol: float = 1e-8,
    atol: float | None = None,
    initial: str | None = None,
    y0: ArrayLike | None = None,
    amplitudes: Sequence[float] | None = None,
    frequencies: Sequence[float] | None = None,
    phases: Sequence[float] | None = None,
) -> DecoupledBaseline:
    """Stage 1 of the decoupled pipeline: every driving gear's motion from the lumped baseline.

    Parameters
    ----------
    model : BaselineModel
        The baseline with every unladen loose gear lumped (:func:`rattle.models.baseline.build_baseline`).
    t_span : (float, float)
        Interval [s] (sampled: integrated; harmonic: the default interval of the SDOFs).
    drive : {"sampled", "harmonic"}
        Sampled EOM accelerations of the integrated baseline, or its steady frequency response.
    sample_dt : float
        Sampled: step of the uniform sample grid of the drive [s].
    t_eval : array_like, optional
        Sampled: further output times of the baseline run [s] (e.g. a simulation's output grid).
    method, rtol, atol, initial, y0
        Sampled: passed to :func:`rattle.simulation.baseline.simulate_baseline` (``solve_ivp`` method,
        tolerances [-, (rad, rad/s)], default initial state or a physical ``[theta, theta']``
        [rad, rad/s], e.g. :meth:`HarmonicResponse.steady_state` for a start without transient).
    amplitudes, frequencies, phases : sequence of float, optional
        Harmonic: engine-torque harmonics [N·m], [rad/s], [rad] (:func:`harmonic_response`); default the
        model's.

    Returns
    -------
    DecoupledBaseline

    Examples
    --------
    >>> from rattle.transmission import load_transmission
    >>> st = decoupled_baseline(build_baseline(load_transmission(), 1), (0.0, 0.02), "harmonic")
    >>> type(st.acceleration_drive(2)).__name__, st.motion(2).dof_name
    ('HarmonicDrive', 'input')
    """
    if not isinstance(model, BaselineModel):
        raise ParameterError("model", type(model).__name__, "a BaselineModel from build_baseline")
    check_choice("drive", drive, DRIVES)
    t0, t1 = check_solver_args(t_span, method, rtol, atol)
    w0 = time.perf_counter()
    if drive == "harmonic":
        hr = harmonic_response(model, amplitudes, frequencies, phases)
        return DecoupledBaseline(model=model, drive=drive, t_span=(t0, t1), solution=None, sample_rows=None,
                                 response=hr, wall=time.perf_counter() - w0)
    dt = check_positive("sample_dt", sample_dt, "s")
    tf = np.linspace(t0, t1, max(math.ceil((t1 - t0) / dt), 4) + 1)
    extra = check_output_times(t_eval, t0, t1)
    grid = tf if extra is None else np.union1d(tf, extra)
    sol = simulate_baseline(model, (t0, t1), t_eval=grid, method=method, rtol=rtol, atol=atol, initial=initial, y0=y0)
    rows = np.arange(tf.size) if grid is tf else np.searchsorted(sol.t, tf)
    return DecoupledBaseline(model=model, drive=drive, t_span=(t0, t1), solution=sol, sample_rows=rows,
                             response=None, wall=time.perf_counter() - w0)


@dataclass(frozen=True, eq=False)
class DecoupledResult:
    """Both stages of the decoupled pipeline for several unladen pairs (:func:`solve_decoupled`).

    Attributes
    ----------
    baseline : DecoupledBaseline
        Stage 1.
    pairs : tuple of DecoupledPair
        Stage 2, in pair order; ``result[pair]`` picks one.
    """

    baseline: DecoupledBaseline
    pairs: tuple[DecoupledPair, ...]

    def __getitem__(self, pair: int) -> DecoupledPair:
        for p in self.pairs:
            if p.pair == pair:
                return p
        raise ParameterError("pair", pair, f"one of {list(self.pair_ids)}")

    @property
    def pair_ids(self) -> tuple[int, ...]:
        """The pairs solved."""
        return tuple(p.pair for p in self.pairs)


def solve_decoupled(
    model: BaselineModel | DecoupledBaseline,
    t_span: tuple[float, float] | None = None,
    pairs: Sequence[int] | None = None,
    drive: str | None = None,
    method: str = "exact",
    *,
    y0: tuple[float, float] | Mapping[int, tuple[float, float]] = (0.0, 0.0),
    t_eval: ArrayLike | None = None,
    rattle_pairs: Mapping[int, RattlePair] | None = None,
    interpolation: str = "auto",
    rtol: float | None = None,
    atol: float | Sequence[float] | None = None,
    max_step: float | None = None,
    **baseline_options: Any,
) -> DecoupledResult:
    """The decoupled pipeline: lumped baseline, then the rattle SDOF of every requested pair.

    Parameters
    ----------
    model : BaselineModel or DecoupledBaseline
        The lumped baseline (stage 1 is then run by :func:`decoupled_baseline`), or a stage 1 already run
        (reused, e.g. to solve the same drive with several methods).
    t_span : (float, float), optional
        Interval [s]; required with a BaselineModel (with a DecoupledBaseline its own is used).
    pairs : sequence of int, optional
        Unladen pairs (default all of the speed).
    drive : {"sampled", "harmonic"}, optional
        Stage 1 drive (default ``"sampled"``; with a DecoupledBaseline it must match the stage's).
    method : str
        SDOF method of :func:`rattle.solvers.pair_methods.solve_pair`: ``"exact"`` (default), ``"LSODA"``,
        ``"Radau"``, ``"BDF"``, ``"DOP853"``, ``"RK45"``.
    y0 : (float, float) or dict
        Initial ``(q [m], q' [m/s])`` of every pair, or ``pair -> (q, q')``; default centred, co-moving.
    t_eval : array_like, optional
        SDOF output times [s].
    rattle_pairs : dict, optional
        ``pair -> RattlePair`` replacing the SDOF built from the gear.
    interpolation, rtol, atol, max_step
        As in :meth:`DecoupledBaseline.solve_pair`.
    **baseline_options
        With a BaselineModel: the keywords of :func:`decoupled_baseline`, those that clash with the SDOF's
        prefixed ``baseline_`` (``baseline_method``, ``baseline_rtol``, ``baseline_atol``,
        ``baseline_t_eval``, ``baseline_y0``; ``sample_dt``, ``initial``, ``amplitudes``, ``frequencies``,
        ``phases`` as they are).

    Returns
    -------
    DecoupledResult

    Examples
    --------
    >>> from rattle.transmission import load_transmission
    >>> base = build_baseline(load_transmission(), 1)
    >>> res = solve_decoupled(base, (0.0, 0.05), pairs=(2,), drive="harmonic")
    >>> res.pair_ids, res[2].solution.solver, res[2].solution.impacts[0].side
    ((2,), 'exact', 1)
    """
    if isinstance(model, DecoupledBaseline):
        if baseline_options:
            raise ParameterError("baseline_options", sorted(baseline_options), "none with a DecoupledBaseline")
        if drive is not None and drive != model.drive:
            raise ParameterError("drive", drive, f"{model.drive!r}, the drive of the DecoupledBaseline given")
        stage = model
    else:
        if t_span is None:
            raise ParameterError("t_span", None, "(t0, t1) [s] with t1 > t0 (required with a BaselineModel)")
        renamed = {"baseline_method": "method", "baseline_rtol": "rtol", "baseline_atol": "atol",
                   "baseline_t_eval": "t_eval", "baseline_y0": "y0"}
        opts = {renamed.get(k, k): v for k, v in baseline_options.items()}
        stage = decoupled_baseline(model, t_span, "sampled" if drive is None else drive, **opts)
    ids = [d.pair for d in stage.model.drivers] if pairs is None else list(pairs)
    if not ids or len(set(ids)) != len(ids):
        raise ParameterError("pairs", pairs, "distinct unladen pairs")
    out = []
    for pid in ids:
        y = y0[pid] if isinstance(y0, Mapping) else y0
        rp = None if rattle_pairs is None else rattle_pairs.get(pid)
        out.append(stage.solve_pair(pid, method, y, t_eval, rattle_pair=rp, interpolation=interpolation,
                                    rtol=rtol, atol=atol, max_step=max_step))
    return DecoupledResult(baseline=stage, pairs=tuple(out))


# ------------------------------------------------------------------------------ the full-model layout
def _driven(r_driving: float, r_driven: float, driving: np.ndarray, relative: np.ndarray) -> np.ndarray:
    """Loose-gear angle, speed or acceleration from its driver's and the gap's: ``(r_b,d x_d - x_q) / r_b,g``."""
    return (r_driving * driving - relative) / r_driven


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
    initial: str | None = None,
    q0: ArrayLike | None = None,
    max_events: int = 1_000_000,
    sample_dt: float = 1e-5,
    baseline_method: str = "Radau",
) -> Solution:
    """Decoupled model (Zhao 2002, §2.5.1) laid out like the full model: :func:`solve_decoupled`, sampled drive.

    The baseline (every unladen gear lumped, eq 2.19) is integrated once, its EOM acceleration sampled
    every ``sample_dt`` and at the output times; each pair's SDOF is then solved by ``method`` from the
    full model's default gap, driven by those samples of its driving station's ``theta_d''(t)``.

    Parameters
    ----------
    transmission, speed, pairs, t_span, shafts, n_modes, mesh
        As in :func:`rattle.simulation.full.simulate_full`.
    t_eval : array_like, optional
        Common output times [s]; default a uniform 1e-4 s grid.
    method : str
        SDOF method of :func:`rattle.solvers.pair_methods.solve_pair`: ``"LSODA"`` (default, the thesis's
        ODE route, cubic spline of the samples), ``"exact"`` (piecewise-linear samples), ``"Radau"``, ...
    rtol : float
        Relative tolerance of the baseline and of the ODE SDOFs [-].
    atol : float, optional
        Absolute tolerance of the baseline (default 1e-10 rad, 1e-8 rad/s); the ODE SDOFs use
        :data:`SDOF_ATOL` (1e-12 m, 1e-9 m/s).
    max_step : float
        Largest step of the ODE SDOFs [s] (further capped by the solver within contacts).
    initial, q0
        As in :func:`rattle.simulation.full.simulate_full_model`: baseline initial state; initial gaps [m]
        (default the full model's static gap for ``"equilibrium"`` and ``"windup"``, else 0), every ``q' = 0``.
    max_events : int
        Cap on the contact switches of any one pair.
    sample_dt : float
        Grid [s] on which the driving acceleration is sampled for the SDOFs.
    baseline_method : str
        ``solve_ivp`` method of the baseline (Radau by default, as in
        :func:`rattle.simulation.baseline.simulate_baseline`).

    Returns
    -------
    Solution
        Same layout as :func:`rattle.simulation.full.simulate_full` for the same ``pairs`` (baseline angles,
        loose-gear angles rebuilt as ``psi = (r_b,d theta_d - q) / r_b,g``, then speeds), so the two
        compare column by column; ``extras`` ``alpha`` (baseline EOM and ``psi''`` from the SDOF's EOM),
        ``q``, ``dq``, ``contact_force`` (eq 2.11), ``regime``, ``engine_torque``, ``clutch_windup``,
        ``clutch_torque``, ``mesh_force``; ``stats["baseline_wall_time"]`` and ``stats["sdof_wall_time"]``
        split the cost.

    Examples
    --------
    >>> from rattle.transmission import load_transmission
    >>> sol = simulate_decoupled(load_transmission(), 1, pairs=(2,), t_span=(0.0, 0.02), method="exact")
    >>> sol.y.shape[1], sol.stats["dof_names"]
    (8, ('engine', 'input', 'output', 'loose 2'))
    """
    if not isinstance(transmission, Transmission):
        raise ParameterError("transmission", type(transmission).__name__, "a rattle.transmission.spec.Transmission")
    ps = check_pairs(transmission, speed, pairs)
    t0, t1 = check_solver_args(t_span, baseline_method, rtol, atol)
    check_choice("method", method, SDOF_METHODS)
    if isinstance(max_step, bool) or not isinstance(max_step, int | float) or not max_step > 0:
        raise ParameterError("max_step", max_step, "a real > 0 s (inf allowed)")
    if isinstance(max_events, bool) or not isinstance(max_events, int) or max_events < 1:
        raise ParameterError("max_events", max_events, "an integer >= 1")
    check_positive("sample_dt", sample_dt, "s")
    check_count("sample_dt", sample_dt, (t1 - t0) / sample_dt, MAX_SAMPLES, "drive samples",
                "a step in s (1e-5 s is the default)?")
    if q0 is not None:
        try:
            q0_arr = np.asarray(q0, dtype=float)
        except (TypeError, ValueError):
            raise ParameterError("q0", q0, f"a float or {len(ps)} initial gaps [m]") from None
        if q0_arr.ndim > 1 or q0_arr.size not in (1, len(ps)) or not np.all(np.isfinite(q0_arr)):
            raise ParameterError("q0", q0, f"a finite float or {len(ps)} finite initial gaps [m], one per pair")
    if t_eval is None:
        check_count("t_span", t_span, (t1 - t0) / 1e-4, MAX_SAMPLES, "output times (one per 0.1 ms)")
        te = np.linspace(t0, t1, max(round((t1 - t0) / 1e-4) + 1, 2))
    else:
        te = check_output_times(t_eval, t0, t1)
    full_like = build_full(transmission, speed, ps, shafts, n_modes, mesh)
    base = build_baseline(transmission, speed, shafts, n_modes, mesh)
    stage = decoupled_baseline(base, (t0, t1), "sampled", sample_dt=sample_dt, t_eval=te, method=baseline_method,
                               rtol=rtol, atol=atol, initial=initial)
    bsol = stage.solution
    rows = np.searchsorted(bsol.t, te)
    nb = base.n_dof
    theta, omega, alpha = bsol.y[rows, :nb], bsol.y[rows, nb:], bsol.extras["alpha"][rows]
    if q0 is None:
        kind = transmission.excitation.initial_state if initial is None else initial
        q_start = full_like.static_gap() if kind in ("equilibrium", "windup") else np.zeros(len(ps))
    else:
        q_start = np.broadcast_to(np.asarray(q0, dtype=float), (len(ps),))
    ode = {} if method == "exact" else {"rtol": rtol, "atol": SDOF_ATOL,
                                        "max_step": None if math.isinf(max_step) else max_step}
    cols: dict[str, list[np.ndarray]] = {k: [] for k in ("psi", "dpsi", "ddpsi", "q", "dq", "f", "r")}
    events = []
    counts = {"nfev": 0, "njev": 0, "nlu": 0, "n_segments": 0}
    t_sdof = 0.0
    for j, pid in enumerate(ps):
        pr = stage.solve_pair(pid, method, (float(q_start[j]), 0.0), te, **ode)
        s, g = pr.solution, pr.gear
        if s.t.shape != te.shape:
            raise SolverError("SDOF output grid mismatch", {"pair": pid})
        if len(s.events) > max_events:
            raise SolverError(f"more than max_events = {max_events} contact switches",
                              {"pair": pid, "n_events": len(s.events)})
        q, dq = s.y[:, 0], s.y[:, 1]
        cols["psi"].append(_driven(g.rb_driving, g.rb_driven, theta[:, g.dof], q))
        cols["dpsi"].append(_driven(g.rb_driving, g.rb_driven, omega[:, g.dof], dq))
        cols["ddpsi"].append(_driven(g.rb_driving, g.rb_driven, alpha[:, g.dof], pr.relative_acceleration))
        cols["q"].append(q)
        cols["dq"].append(dq)
        cols["f"].append(pr.force)
        cols["r"].append(np.asarray(s.extras["region"], dtype=float).reshape(-1))
        events += [(e, pid) for e in s.events]
        for k in counts:
            counts[k] += int(s.stats.get(k, 0))
        t_sdof += pr.wall
    a = {k: np.column_stack(v) for k, v in cols.items()}
    events.sort(key=lambda e: e[0].t)
    windup = theta[:, base.engine_dof] - theta[:, base.hub_dof]
    extras = {
        "alpha": np.hstack([alpha, a["ddpsi"]]),
        "q": a["q"], "dq": a["dq"], "contact_force": a["f"], "regime": a["r"],
        "engine_torque": base.engine_torque.torque(te),
        "clutch_windup": windup,
        "clutch_torque": np.asarray(base.clutch.torque(windup), dtype=float),
        "mesh_force": base.laden.stiffness * (theta @ base.mesh_vector),
    }
    bst = bsol.stats
    stats = {"nfev": int(bst["nfev"]) + counts["nfev"], "njev": int(bst["njev"]) + counts["njev"],
             "nlu": int(bst["nlu"]) + counts["nlu"], "n_segments": counts["n_segments"], "n_events": len(events),
             "event_pairs": tuple(e[1] for e in events), "wall_time": stage.wall + t_sdof,
             "baseline_wall_time": stage.wall, "sdof_wall_time": t_sdof, "pairs": ps,
             "dof_names": full_like.dof_names}
    return Solution(t=te, y=np.hstack([theta, a["psi"], omega, a["dpsi"]]), events=tuple(e[0] for e in events),
                    solver=method, stats=stats, extras=extras)
