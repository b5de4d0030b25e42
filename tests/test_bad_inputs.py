"""Bad and extreme inputs against every public entry point: nothing hangs, leaks or returns garbage.

Each case runs in a forked child process with a time limit (``TIME_LIMIT`` s) and an address-space limit
(``MEMORY_LIMIT`` bytes), so a hang or a runaway allocation fails this test instead of the machine.  A case
is one of:

* ``raises(ExcType, "name")``: the call must raise ``ExcType`` (a :class:`rattle.RattleError`) whose
  message names the parameter ``name`` (for a ParameterError: its ``.name`` contains it);
* ``accepts()``: valid input (numpy scalars and arrays where numbers and sequences are allowed, zero
  backlash, zero forcing...) must return, and every float in the result must be finite.

The table is organised by entry point; the case id says what is wrong.
"""

from __future__ import annotations

import math
import multiprocessing as mp
import os
import resource
import tempfile
import traceback
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest

TIME_LIMIT = 60.0  # per case [s] (generous for a loaded 2-core machine; a healthy case takes < 2 s)
MEMORY_LIMIT = 3 * 2**30  # per case [bytes]
REPO = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Case:
    id: str
    call: Callable[[], Any]
    expect: str  # "ParameterError" | "SolverError" | "accept"
    name: str = ""  # substring of the parameter name (or of the message for a SolverError)


def raises(exc: str, name: str):
    return lambda cid, call: Case(cid, call, exc, name)


def accepts():
    return lambda cid, call: Case(cid, call, "accept")


# ----------------------------------------------------------------------------------- fixtures (lazy)
def tr():
    from rattle import load_transmission

    return load_transmission()


def pair(**kw):
    from rattle import RattlePair

    base = dict(driven_inertia=1.05e-3, base_radius_driving=20.65e-3, base_radius_driven=43.72e-3,
                stiffness=2.39e8, half_backlash=1.25e-4, damping_ratio=0.05)
    base.update(kw)
    return RattlePair(**base)


def drive(**kw):
    from rattle import HarmonicDrive

    base = dict(amplitudes=[325.0], frequencies=[38.8])
    base.update(kw)
    return HarmonicDrive(**base)


def osc(omega=0.8, amp=0.02, zeta=0.05, damping=None):
    """The backlash oscillator x'' + 2ζx' + f(x) = 0.1 + amp cos(Ωt) (Kahraman-Singh, b = 1)."""
    from rattle import BacklashContact, BacklashOscillator

    c = 2 * zeta if damping is None else damping
    return BacklashOscillator(1.0, BacklashContact(1.0, 0.0, 1.0), forcing=lambda t: 0.1 + amp * np.cos(omega * t),
                              damping=c)


def events(n=3, period=0.1):
    """One drive-flank impact per period: enter, then leave 1 ms later."""
    from rattle import ContactEvent

    out = []
    for k in range(n):
        out += [ContactEvent(0.05 + period * k, 1, True, 0.01), ContactEvent(0.051 + period * k, 1, False, -0.008)]
    return out


def _write(text: str | bytes, suffix=".toml") -> str:
    fd, path = tempfile.mkstemp(suffix=suffix)
    with os.fdopen(fd, "wb") as fh:
        fh.write(text.encode("latin-1") if isinstance(text, str) else text)
    return path


def _toml_with(old: str, new: str) -> str:
    src = (REPO / "rattle" / "data" / "nt350.toml").read_text(encoding="utf-8")
    assert old in src, old
    return _write(src.replace(old, new, 1).encode("utf-8"))


# ----------------------------------------------------------------------------------- the table
def cases() -> list[Case]:
    import rattle as r
    from rattle.analysis.explorer import build_explorer, explore
    from rattle.analysis.indices import combine_rss, e1, e2
    from rattle.analysis.modes import classify_by_period, classify_rattle_mode
    from rattle.analysis.sweep import sweep
    from rattle.components.clutch import ClutchDamper
    from rattle.components.contact import BacklashContact
    from rattle.components.drives import HarmonicDrive, PiecewiseLinearDrive
    from rattle.components.excitation import EngineTorque
    from rattle.models.baseline import build_baseline
    from rattle.solvers.ode import solve_pair_ode
    from rattle.transmission import load_transmission, pair_mesh_stiffness

    P, S, A = (lambda n: raises("ParameterError", n)), (lambda n: raises("SolverError", n)), accepts()
    t_sig = np.linspace(0.0, 1.0, 2001)
    sig = np.sin(38.8 * t_sig)
    out: list[Case] = []

    def add(maker, cid, call):
        out.append(maker(cid, call))

    # ---- transmission loader
    add(P("path"), "load: a directory", lambda: load_transmission(tempfile.gettempdir()))
    add(P("path"), "load: missing file", lambda: load_transmission("/nonexistent/x.toml"))
    add(P("path"), "load: binary file", lambda: load_transmission(_write(b"\x00\xff\xfe\x89PNG\x00")))
    add(P("path"), "load: Latin-1 text", lambda: load_transmission(_write("name = 'caf\xe9'\n")))
    add(P("path"), "load: an open file object", lambda: load_transmission(open(os.devnull)))
    add(P("path"), "load: an int", lambda: load_transmission(3))
    add(P("path"), "load: bad TOML", lambda: load_transmission(_write("[engine\ninertia = ")))
    add(P("backlash"), "load: backlash 1 m",
        lambda: load_transmission(_toml_with("backlash = 1.25e-4", "backlash = 1.0")))
    add(P("backlash"), "load: negative backlash",
        lambda: load_transmission(_toml_with("backlash = 1.25e-4", "backlash = -1e-4")))
    add(P("inertia"), "load: engine inertia 0",
        lambda: load_transmission(_toml_with("[engine]\ninertia = 0.12", "[engine]\ninertia = 0.0")))
    add(P("inertia"), "load: engine inertia NaN",
        lambda: load_transmission(_toml_with("[engine]\ninertia = 0.12", "[engine]\ninertia = nan")))
    add(P("inertia"), "load: engine inertia a string",
        lambda: load_transmission(_toml_with("[engine]\ninertia = 0.12", "[engine]\ninertia = \"0.12\"")))
    add(P("unknown_key"), "load: unknown key",
        lambda: load_transmission(_toml_with("[engine]\n", "[engine]\nunknown_key = 1\n")))
    add(P("firing_order"), "load: firing order 0",
        lambda: load_transmission(_toml_with("[excitation]\n", "[excitation]\nfiring_order = 0\n")))
    add(A, "load: zero backlash is allowed", lambda: load_transmission(_toml_with("backlash = 1.25e-4",
                                                                                  "backlash = 0.0")).pair(2))
    # ---- transmission queries
    add(P("backlash"), "replace_pair: backlash 1 m (loader refuses it too)", lambda: tr().replace_pair(2, backlash=1.0))
    add(P("backlash"), "replace_pair: backlash NaN", lambda: tr().replace_pair(2, backlash=math.nan))
    add(P("drag_torque"), "replace_pair: drag a string", lambda: tr().replace_pair(2, drag_torque="0.1"))
    add(P("pair"), "replace_pair: pair 9", lambda: tr().replace_pair(9, backlash=1e-4))
    add(P("color"), "replace_pair: unknown field", lambda: tr().replace_pair(2, color=1))
    add(A, "speed: numpy int64", lambda: tr().speed(np.int64(2)).laden.pair)
    add(A, "speed: numpy int from arange", lambda: [tr().speed(s).laden.pair for s in np.arange(1, 6)])
    add(P("speed"), "speed: 0", lambda: tr().speed(0))
    add(P("speed"), "speed: 6", lambda: tr().speed(6))
    add(P("speed"), "speed: 1.5", lambda: tr().speed(1.5))
    add(P("speed"), "speed: '1'", lambda: tr().speed("1"))
    add(P("speed"), "speed: True", lambda: tr().speed(True))
    add(P("pair"), "pair: 0", lambda: tr().pair(0))
    add(A, "pair: numpy int", lambda: tr().pair(np.int32(3)).id)
    # ---- components
    add(P("amplitudes"), "EngineTorque: scalar amplitudes", lambda: EngineTorque(150.0, amplitudes=40.0,
                                                                                  frequencies=[38.8]))
    add(P("frequencies"), "EngineTorque: negative frequency", lambda: EngineTorque(150.0, [40.0], [-38.8]))
    add(P("mean"), "EngineTorque: NaN mean", lambda: EngineTorque(math.nan, [40.0], [38.8]))
    add(P("frequencies"), "EngineTorque: lengths differ", lambda: EngineTorque(150.0, [40.0, 5.0], [38.8]))
    add(A, "EngineTorque: numpy inputs", lambda: EngineTorque(np.float64(150.0), np.array([40.0]),
                                                               np.array([38.8])).torque(np.linspace(0, 1, 5)))
    add(P("stiffness"), "BacklashContact: k = 0", lambda: BacklashContact(0.0, 1.0, 1e-4))
    add(P("damping"), "BacklashContact: c < 0", lambda: BacklashContact(1e8, -1.0, 1e-4))
    add(P("half_backlash"), "BacklashContact: b < 0", lambda: BacklashContact(1e8, 1.0, -1e-4))
    add(P("half_backlash"), "BacklashContact: b NaN", lambda: BacklashContact(1e8, 1.0, math.nan))
    add(P("stiffness"), "BacklashContact: k a string", lambda: BacklashContact("1e8", 1.0, 1e-4))
    add(A, "BacklashContact: numpy scalars", lambda: BacklashContact(np.float64(1e8), np.float32(10.0),
                                                                      np.float64(1e-4)).force(2e-4, 0.0))
    add(P("k2"), "ClutchDamper: zero stage stiffness", lambda: ClutchDamper(900.0, 0.0, 450.0, 5000.0, 0.05, -0.05,
                                                                             -0.2))
    add(P("beta3"), "ClutchDamper: breakpoints out of order", lambda: ClutchDamper(900.0, 30.0, 450.0, 5000.0,
                                                                                    0.05, -0.2, -0.05))
    add(P("k1"), "ClutchDamper: NaN stiffness", lambda: ClutchDamper(math.nan, 30.0, 450.0, 5000.0, 0.05, -0.05,
                                                                      -0.2))
    add(P("frequencies"), "HarmonicDrive: lengths differ", lambda: HarmonicDrive([1.0, 2.0], [38.8]))
    add(P("frequencies"), "HarmonicDrive: zero frequency", lambda: HarmonicDrive([1.0], [0.0]))
    add(P("amplitudes"), "HarmonicDrive: NaN amplitude", lambda: HarmonicDrive([math.nan], [38.8]))
    add(P("amplitudes"), "HarmonicDrive: strings", lambda: HarmonicDrive(["a"], [38.8]))
    add(P("offset"), "HarmonicDrive: offset inf", lambda: HarmonicDrive([1.0], [38.8], offset=math.inf))
    add(A, "HarmonicDrive: numpy arrays", lambda: HarmonicDrive(np.array([1.0]), np.array([38.8]))(np.float64(0.1)))
    add(P("times"), "PiecewiseLinearDrive: unsorted times", lambda: PiecewiseLinearDrive([0.0, 0.2, 0.1], [1, 2, 3]))
    add(P("values"), "PiecewiseLinearDrive: NaN value", lambda: PiecewiseLinearDrive([0.0, 0.1], [1.0, math.nan]))
    add(P("times"), "PiecewiseLinearDrive: one point", lambda: PiecewiseLinearDrive([0.0], [1.0]))
    add(P("values"), "PiecewiseLinearDrive: lengths differ", lambda: PiecewiseLinearDrive([0.0, 0.1], [1.0]))
    add(P("pair"), "pair_mesh_stiffness: None", lambda: pair_mesh_stiffness(None))
    # ---- rattle pair
    add(P("driven_inertia"), "RattlePair: inertia 0", lambda: pair(driven_inertia=0.0))
    add(P("base_radius_driving"), "RattlePair: negative radius", lambda: pair(base_radius_driving=-0.02))
    add(P("half_backlash"), "RattlePair: NaN backlash", lambda: pair(half_backlash=math.nan))
    add(P("damping_ratio"), "RattlePair: both dampings", lambda: pair(damping_coefficient=10.0))
    add(P("damping_ratio"), "exact: overdamped contact (ζ = 1.5)", lambda: r.solve_pair_exact(
        pair(damping_ratio=1.5), drive(), (0.0, 0.01)))
    add(P("stiffness"), "RattlePair: stiffness a list", lambda: pair(stiffness=[1.0, 2.0]))
    add(P("drag_torque"), "RattlePair: drag NaN", lambda: pair(drag_torque=math.nan))
    add(A, "RattlePair: numpy scalars", lambda: pair(driven_inertia=np.float64(1e-3), half_backlash=np.float32(1e-4),
                                                    stiffness=np.float64(2e8)).effective_mass)
    # ---- exact solver
    add(A, "exact: zero backlash is the linear limit", lambda: r.solve_pair_exact(
        pair(half_backlash=0.0), drive(), (0.0, 0.05)).y)
    add(A, "exact: zero backlash, zero drive", lambda: r.solve_pair_exact(
        pair(half_backlash=0.0), drive(amplitudes=[0.0]), (0.0, 0.01)).y)
    add(P("t_span"), "exact: reversed span", lambda: r.solve_pair_exact(pair(), drive(), (0.1, 0.0)))
    add(P("t_span"), "exact: NaN span", lambda: r.solve_pair_exact(pair(), drive(), (0.0, math.nan)))
    add(P("t_span"), "exact: infinite span", lambda: r.solve_pair_exact(pair(), drive(), (0.0, math.inf)))
    add(P("t_span"), "exact: a scalar span", lambda: r.solve_pair_exact(pair(), drive(), 0.1))
    add(A, "exact: numpy span", lambda: r.solve_pair_exact(pair(), drive(), np.array([0.0, 0.02])).y)
    add(P("y0"), "exact: y0 of length 3", lambda: r.solve_pair_exact(pair(), drive(), (0.0, 0.1), (0.0, 0.0, 0.0)))
    add(P("y0"), "exact: NaN y0", lambda: r.solve_pair_exact(pair(), drive(), (0.0, 0.1), (math.nan, 0.0)))
    add(P("t_eval"), "exact: t_eval outside the span", lambda: r.solve_pair_exact(pair(), drive(), (0.0, 0.1),
                                                                                  t_eval=[0.0, 0.2]))
    add(P("t_eval"), "exact: t_eval unsorted", lambda: r.solve_pair_exact(pair(), drive(), (0.0, 0.1),
                                                                          t_eval=[0.05, 0.01]))
    add(P("max_switches"), "exact: max_switches '10'", lambda: r.solve_pair_exact(pair(), drive(), (0.0, 0.1),
                                                                                  max_switches="10"))
    add(P("max_switches"), "exact: max_switches 0", lambda: r.solve_pair_exact(pair(), drive(), (0.0, 0.1),
                                                                               max_switches=0))
    add(P("max_switches"), "exact: max_switches True", lambda: r.solve_pair_exact(pair(), drive(), (0.0, 0.1),
                                                                                  max_switches=True))
    add(S("max_switches"), "exact: switch limit reached", lambda: r.solve_pair_exact(pair(), drive(), (0.0, 10.0),
                                                                                     max_switches=20))
    # a start on the contact boundary at rest under zero forcing at t0 (sin drive, no drag): round-off keeps
    # the state on the boundary; without the grazing limit the loop crawled on until memory ran out.  The
    # start is exact only unperturbed (RATTLE_PERTURB would move it off the boundary): the perturbation is off
    add(S("progress"), "exact: start on the boundary at rest, zero forcing at t0", lambda: _unperturbed(
        lambda: r.solve_pair_exact(pair(), drive(), (0.0, 0.2), (1.25e-4, 0.0))))
    add(S("progress"), "exact: start on the coast boundary at rest, zero forcing at t0", lambda: _unperturbed(
        lambda: r.solve_pair_exact(pair(), drive(), (0.0, 0.2), (-1.25e-4, 0.0))))
    add(A, "exact: start just inside the boundary at rest", lambda: r.solve_pair_exact(
        pair(), drive(), (0.0, 0.2), (1.25e-4 * (1 - 1e-12), 0.0)).y)
    add(P("pair"), "exact: pair None", lambda: r.solve_pair_exact(None, drive(), (0.0, 0.1)))
    add(P("drive"), "exact: drive a function", lambda: r.solve_pair_exact(pair(), math.sin, (0.0, 0.1)))
    add(P("t_eval"), "exact: 1e9 output times", lambda: r.solve_pair_exact(pair(), drive(), (0.0, 1.0),
                                                                          t_eval=np.broadcast_to(0.5, (10**9,))))
    add(A, "exact: t_eval numpy float32", lambda: r.solve_pair_exact(
        pair(), drive(), (0.0, 0.05), t_eval=np.linspace(0, 0.05, 11, dtype=np.float32)).y)
    # ---- ODE path
    add(P("method"), "ode: unknown method", lambda: r.solve_pair(pair(), drive(), (0.0, 0.01), method="Euler"))
    add(P("rtol"), "ode: rtol 0", lambda: r.solve_pair(pair(), drive(), (0.0, 0.01), method="LSODA", rtol=0.0))
    add(P("max_switches"), "ode: max_switches '10'", lambda: solve_pair_ode(
        pair(), drive(), (0.0, 0.01), max_switches="10"))
    add(S("max_switches"), "ode: switch limit (not chattering)", lambda: solve_pair_ode(
        pair(), drive(), (0.0, 1.0), max_switches=5))
    add(P("stiffness"), "ode: negative k(t)", lambda: r.solve_pair(
        pair(stiffness=lambda t: -2.39e8 + 0.0 * np.asarray(t), reference_stiffness=2.39e8), drive(), (0.0, 0.05),
        method="LSODA"))
    add(A, "ode: drive written with math.sin (scalar only)", lambda: r.solve_pair(
        pair(), lambda t: 325.0 * math.sin(38.8 * t), (0.0, 0.01), method="LSODA").y)
    add(P("max_step"), "ode: max_step 0", lambda: r.solve_pair(pair(), drive(), (0.0, 0.01), method="LSODA",
                                                               max_step=0.0))
    add(A, "solve_pair: every method on the same span", lambda: [r.solve_pair(pair(), drive(), (0.0, 0.005),
                                                                              method=m).n_switches
                                                                 for m in ("exact", "LSODA", "Radau")])
    # ---- FET
    add(P("h"), "fet: h = 1e-9 (1e10 elements)", lambda: r.solve_fet(osc(), (0.0, 10.0), [0.0, 0.0], h=1e-9))
    add(P("n_elements"), "fet: 1e9 elements", lambda: r.solve_fet(osc(), (0.0, 10.0), [0.0, 0.0],
                                                                  n_elements=10**9, mesh="fixed"))
    add(P("order"), "fet: order 7", lambda: r.solve_fet(osc(), (0.0, 1.0), [0.0, 0.0], order=7, h=0.1))
    add(P("form"), "fet: unknown form", lambda: r.solve_fet(osc(), (0.0, 1.0), [0.0, 0.0], form="dg", h=0.1))
    add(P("h"), "fet: thesis form past its stability limit (ωh = 4)", lambda: r.solve_fet(
        r.LinearSystem(1.0, 0.0, 16.0), (0.0, 10.0), [1.0, 0.0], form="thesis", order=2, h=1.0, mesh="fixed"))
    add(P("y0"), "fet: NaN y0", lambda: r.solve_fet(osc(), (0.0, 1.0), [math.nan, 0.0], h=0.1))
    add(P("system"), "fet: system None", lambda: r.solve_fet(None, (0.0, 1.0), [0.0, 0.0], h=0.1))
    add(P("pair"), "solve_pair_fet: None", lambda: r.solve_pair_fet(None, drive(), (0.0, 0.01)))
    add(P("mass"), "LinearSystem: negative mass", lambda: r.LinearSystem(-1.0, 0.0, 1.0))
    add(P("mass"), "BacklashOscillator: zero mass", lambda: r.BacklashOscillator(0.0, BacklashContact(1.0, 0.0, 1.0)))
    # ---- FET periodic (globalised shooting)
    for w in np.round(np.arange(0.70, 1.3001, 0.05), 2):
        add(A, f"fet periodic: shooting from rest at Ω = {w}", (lambda w=w: r.solve_fet_periodic(
            osc(omega=float(w)), 2 * math.pi / float(w), h=0.3, method="shooting").y))
    add(A, "fet periodic: zero forcing amplitude (static contact equilibrium)", lambda: r.solve_fet_periodic(
        osc(amp=0.0), 2 * math.pi / 0.8, h=0.3, method="shooting").y)
    add(S("orbit"), "fet periodic: undamped linear resonance, shooting", lambda: r.solve_fet_periodic(
        r.LinearSystem(1.0, 0.0, 1.0, forcing=lambda t: np.cos(t)), 2 * math.pi, h=0.2, method="shooting"))
    add(S("orbit"), "fet periodic: undamped linear resonance, global", lambda: r.solve_fet_periodic(
        r.LinearSystem(1.0, 0.0, 1.0, forcing=lambda t: np.cos(t)), 2 * math.pi, n_elements=20, method="global"))
    add(P("period"), "fet periodic: period 0", lambda: r.solve_fet_periodic(osc(), 0.0, h=0.3))
    add(P("max_iter"), "fet periodic: max_iter 0", lambda: r.solve_fet_periodic(osc(), 2 * math.pi / 0.8, h=0.3,
                                                                                 max_iter=0))
    # ---- baseline / full / decoupled
    add(P("speed"), "build_baseline: speed 0", lambda: build_baseline(tr(), 0))
    add(P("shafts"), "build_baseline: shafts 'soft'", lambda: build_baseline(tr(), 1, shafts="soft"))
    add(P("n_modes"), "build_baseline: n_modes 0", lambda: build_baseline(tr(), 1, shafts="flexible", n_modes=0))
    add(P("n_modes"), "build_baseline: n_modes 10000", lambda: build_baseline(tr(), 1, shafts="flexible",
                                                                             n_modes=10_000))
    add(A, "build_baseline: numpy speed", lambda: build_baseline(tr(), np.int64(2)).n_dof)
    add(P("max_step"), "simulate_baseline: max_step 0", lambda: r.simulate_baseline(build_baseline(tr(), 1), (0, 0.1),
                                                                                   max_step=0.0))
    add(P("t_span"), "simulate_baseline: reversed span", lambda: r.simulate_baseline(build_baseline(tr(), 1), (1, 0)))
    add(P("y0"), "simulate_baseline: y0 wrong length", lambda: r.simulate_baseline(build_baseline(tr(), 1), (0, 0.1),
                                                                                  y0=np.zeros(3)))
    add(P("y0"), "simulate_baseline: NaN y0", lambda: r.simulate_baseline(build_baseline(tr(), 1), (0, 0.1),
                                                                         y0=np.full(6, math.nan)))
    add(P("method"), "simulate_baseline: method 'Euler'", lambda: r.simulate_baseline(build_baseline(tr(), 1),
                                                                                     (0, 0.1), method="Euler"))
    add(P("t_eval"), "simulate_baseline: 1e9 output times", lambda: r.simulate_baseline(
        build_baseline(tr(), 1), (0, 1.0), t_eval=np.broadcast_to(0.5, (10**9,))))
    add(P("q0"), "simulate_full: q0 wrong length", lambda: r.simulate_full(tr(), 1, (2, 3), (0, 0.01),
                                                                           q0=[0.0, 0.0, 0.0]))
    add(P("q0"), "simulate_full: NaN q0", lambda: r.simulate_full(tr(), 1, (2,), (0, 0.01), q0=[math.nan]))
    add(P("pairs"), "simulate_full: pair 1 is laden in speed 1", lambda: r.simulate_full(tr(), 1, (1,), (0, 0.01)))
    add(P("q0"), "simulate_decoupled: NaN q0", lambda: r.simulate_decoupled(tr(), 1, (2,), (0, 0.01), q0=[math.nan]))
    add(P("sample_dt"), "simulate_decoupled: sample_dt 1e-12 (1e12 samples)", lambda: r.simulate_decoupled(
        tr(), 1, (2,), (0, 1.0), sample_dt=1e-12))
    add(P("max_step"), "simulate_decoupled: max_step 0", lambda: r.simulate_decoupled(tr(), 1, (2,), (0, 0.01),
                                                                                     max_step=0.0))
    add(P("variant"), "simulate_four_dof: variant 'half'", lambda: r.simulate_four_dof(tr(), "half", (0, 0.01)))
    # ---- indices
    add(P("samples_per_period"), "e1: 1e9 samples per period", lambda: e1(
        t_sig, sig, t_sig, sig, period=2 * math.pi / 38.8, kind="velocity", method="uniform",
        samples_per_period=10**9))
    add(P("period"), "e1: period 1e-9 s (1e9 periods)", lambda: e1(t_sig, sig, t_sig, sig, period=1e-9,
                                                                     kind="velocity"))
    add(P("period"), "e1: period 0", lambda: e1(t_sig, sig, t_sig, sig, period=0.0, kind="velocity"))
    add(P("x"), "e1: signal length differs", lambda: e1(t_sig, sig[:-1], t_sig, sig, period=0.16, kind="velocity"))
    add(P("x"), "e1: NaN in the signal", lambda: e1(t_sig, np.where(t_sig > 0.5, math.nan, sig), t_sig, sig,
                                                    period=0.16, kind="velocity"))
    add(P("t"), "e1: times not increasing", lambda: e1(t_sig[::-1], sig, t_sig, sig, period=0.16, kind="velocity"))
    add(A, "e1: huge but finite signals (no overflow)", lambda: e1(t_sig, 1e200 * sig, t_sig, 1e200 * sig,
                                                                   period=2 * math.pi / 38.8, kind="velocity"))
    add(A, "e1: numpy scalar period", lambda: e1(t_sig, sig, t_sig, sig, period=np.float64(2 * math.pi / 38.8),
                                                 kind="velocity"))
    add(P("period"), "e2: negative period", lambda: e2(t_sig, sig, t_sig, sig, period=-0.1))
    add(A, "combine_rss: [1e200, 1e200] is finite", lambda: combine_rss([1e200, 1e200]))
    add(A, "combine_rss: numpy array", lambda: combine_rss(np.array([3.0, 4.0])))
    add(P("values"), "combine_rss: empty", lambda: combine_rss([]))
    add(P("values"), "combine_rss: NaN", lambda: combine_rss([1.0, math.nan]))
    add(P("values"), "combine_rss: negative", lambda: combine_rss([1.0, -1.0]))
    add(P("values"), "combine_rss: strings", lambda: combine_rss(["1"]))
    add(A, "impact_statistics: numpy t_span", lambda: r.impact_statistics(events(), t_span=np.array([0.0, 0.5])))
    add(P("t_span"), "impact_statistics: reversed span", lambda: r.impact_statistics(events(), t_span=(0.5, 0.0)))
    # ---- modes
    add(P("period"), "classify_by_period: period 1e-6 over 1 s (1e6 periods)", lambda: classify_by_period(
        events(), period=1e-6, t_span=(0.0, 1.0)))
    add(P("period"), "classify_by_period: period 0", lambda: classify_by_period(events(), period=0.0,
                                                                               t_span=(0.0, 1.0)))
    add(P("block"), "classify_by_period: block 0", lambda: classify_by_period(events(), period=0.1, t_span=(0, 1),
                                                                             block=0))
    add(P("t_span"), "classify_rattle_mode: reversed span", lambda: classify_rattle_mode(events(), period=0.1,
                                                                                        t_span=(1.0, 0.0)))
    add(P("period"), "classify_rattle_mode: NaN period", lambda: classify_rattle_mode(events(), period=math.nan,
                                                                                     t_span=(0.0, 1.0)))
    add(A, "classify_rattle_mode: numpy period and span", lambda: classify_rattle_mode(
        events(), period=np.float64(0.1), t_span=np.array([0.0, 0.4])).label)
    # ---- sweep
    add(P("grid"), "sweep: scalar grid value", lambda: sweep(lambda x: x, {"x": 1.0}, lambda v: {"v": v}))
    add(P("grid"), "sweep: a string is not a sequence of points", lambda: sweep(lambda x: x, {"x": "1e-4"},
                                                                               lambda v: {"v": v}))
    add(P("grid"), "sweep: key both fixed and swept", lambda: sweep(lambda x: x, {"x": [1, 2]}, lambda v: {"v": v},
                                                                   fixed={"x": 3}))
    add(P("grid"), "sweep: empty grid", lambda: sweep(lambda x: x, {}, lambda v: {"v": v}))
    add(A, "sweep: a point raising ZeroDivisionError is a failed row", lambda: [
        row.status for row in sweep(lambda x: 1.0 / x, {"x": [0.0, 1.0]}, lambda v: {"v": v})])
    add(A, "sweep: numpy grid values", lambda: [row.status for row in sweep(lambda x: x, {"x": np.arange(3)},
                                                                            lambda v: {"v": float(v)})])
    add(P("time_limit"), "sweep: time limit 0", lambda: sweep(lambda x: x, {"x": [1]}, lambda v: {"v": v},
                                                              time_limit=0.0))
    # ---- explorer and maps
    add(P("backlash"), "explore: zero backlash", lambda: explore(
        build_explorer(), backlash=0.0))
    add(P("drag_torque"), "explore: negative drag", lambda: explore(
        build_explorer(), drag_torque=-0.1))
    add(P("samples_per_period"), "explore: 1e9 samples per period", lambda: explore(
        build_explorer(), samples_per_period=10**9))
    add(P("n_periods"), "explore: n_periods 0", lambda: explore(
        build_explorer(), n_periods=0))
    add(P("n_periods"), "explore: 1e7 periods", lambda: explore(
        build_explorer(), n_periods=10**7))
    add(P("pair"), "build_explorer: pair 1 is laden in speed 1", lambda: build_explorer(pair=1))
    add(P("speed"), "build_explorer: speed 9", lambda: build_explorer(speed=9))
    add(A, "build_explorer: numpy speed and pair", lambda: build_explorer(
        speed=np.int64(1), pair=np.int64(3)).pair)
    # ---- perturbation switch
    add(P("RATTLE_PERTURB"), "RATTLE_PERTURB=abc", lambda: _with_env("RATTLE_PERTURB", "abc",
                                                                    lambda: r.solve_pair_exact(pair(), drive(),
                                                                                               (0.0, 0.01))))
    add(P("RATTLE_PERTURB"), "RATTLE_PERTURB=1 (not a probe of round-off)", lambda: _with_env(
        "RATTLE_PERTURB", "1", lambda: r.solve_pair_exact(pair(), drive(), (0.0, 0.01))))
    return out


def _unperturbed(fn: Callable[[], Any]) -> Any:
    """``fn()`` with the optional initial-state perturbation (``RATTLE_PERTURB``) switched off."""
    from rattle.perturb import suspended

    with suspended():
        return fn()


def _with_env(key: str, value: str, fn: Callable[[], Any]) -> Any:
    os.environ[key] = value
    try:
        return fn()
    finally:
        os.environ.pop(key, None)


def _floats(obj: Any, depth: int = 0) -> list[float]:
    """Every float reachable in a result (arrays, sequences, Solution fields), for the finiteness check."""
    if depth > 4:
        return []
    if isinstance(obj, float | np.floating):
        return [float(obj)]
    if isinstance(obj, np.ndarray):
        return obj.astype(float).ravel().tolist() if obj.dtype.kind in "fiu" else []
    if isinstance(obj, list | tuple):
        return [x for item in obj[:1000] for x in _floats(item, depth + 1)]
    for attr in ("y", "t", "values"):
        if hasattr(obj, attr):
            return _floats(getattr(obj, attr), depth + 1)
    return []


def _run_case(index: int, queue: Any) -> None:
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))
    from rattle.errors import ParameterError, RattleError

    case = cases()[index]
    try:
        res = case.call()
    except RattleError as exc:
        queue.put(("raised", type(exc).__name__, getattr(exc, "name", None) if isinstance(exc, ParameterError)
                   else None, str(exc)[:2000]))
        return
    except MemoryError as exc:
        queue.put(("leaked", "MemoryError", None, f"MemoryError: {exc}"))
        return
    except Exception as exc:
        queue.put(("leaked", type(exc).__name__, None, traceback.format_exc()[-2000:]))
        return
    vals = _floats(res)
    queue.put(("returned", "", None, "finite" if all(math.isfinite(v) for v in vals) else
               f"non-finite values: {[v for v in vals if not math.isfinite(v)][:5]}"))


CASE_IDS = [c.id for c in cases()]


@pytest.mark.parametrize("index", range(len(CASE_IDS)), ids=CASE_IDS)
def test_bad_input(index):
    case = cases()[index]
    ctx = mp.get_context("fork")
    queue = ctx.Queue()
    proc = ctx.Process(target=_run_case, args=(index, queue))
    proc.start()
    proc.join(TIME_LIMIT)
    if proc.is_alive():
        proc.kill()
        proc.join()
        pytest.fail(f"{case.id}: still running after {TIME_LIMIT:.0f} s (a hang)")
    assert not queue.empty(), f"{case.id}: the child died (exit code {proc.exitcode})"
    kind, exc_name, param, message = queue.get()
    if case.expect == "accept":
        assert kind == "returned", f"{case.id}: valid input refused: {exc_name}: {message}"
        assert message == "finite", f"{case.id}: {message}"
        return
    assert kind != "leaked", f"{case.id}: leaked {exc_name} instead of {case.expect}:\n{message}"
    assert kind == "raised", f"{case.id}: returned ({message}) instead of raising {case.expect}"
    assert exc_name == case.expect, f"{case.id}: raised {exc_name} ({message}), expected {case.expect}"
    where = param if (case.expect == "ParameterError" and param) else message
    assert case.name.lower() in str(where).lower(), f"{case.id}: the error does not name {case.name!r}: {message}"


def test_the_table_is_large_and_covers_every_entry_point():
    ids = " ".join(CASE_IDS)
    assert len(CASE_IDS) >= 150, len(CASE_IDS)
    for entry in ("load", "replace_pair", "speed", "EngineTorque", "BacklashContact", "ClutchDamper", "HarmonicDrive",
                  "PiecewiseLinearDrive", "pair_mesh_stiffness", "RattlePair", "exact", "ode", "fet", "fet periodic",
                  "build_baseline", "simulate_baseline", "simulate_full", "simulate_decoupled", "simulate_four_dof",
                  "e1", "combine_rss", "impact_statistics", "classify_by_period", "classify_rattle_mode", "sweep",
                  "explore", "build_explorer", "RATTLE_PERTURB"):
        assert entry in ids, entry
