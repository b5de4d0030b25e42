"""Property tests (hypothesis) of the invariants of the rattle pair and its solvers.

* the contact law is odd: ``f(−q, −q') = −f(q, q')``, zero inside the gap, continuous in ``q`` at ``±b``;
* the exact solution balances energy over any span: kinetic energy change = work of the drive − damping loss
  (in the frame of the driving gear, per unit effective mass);
* ``b → 0`` tends to the linear oscillator (the linear limit), at first order in ``b``;
* on an insensitive horizon (the first impacts) every method finds the same switch sequence.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from scipy.integrate import simpson

from rattle import BacklashContact, HarmonicDrive, RattlePair, solve_pair, solve_pair_exact
from rattle.perturb import suspended

SETTINGS = settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])

stiffness = st.floats(1e6, 1e9)
damping = st.floats(0.0, 500.0)
backlash = st.floats(1e-6, 5e-4)


@SETTINGS
@given(k=stiffness, c=damping, b=backlash, q=st.floats(-1e-3, 1e-3), v=st.floats(-1.0, 1.0))
def test_contact_law_is_odd_and_zero_in_the_gap(k, c, b, q, v):
    law = BacklashContact(k, c, b)
    f, g = float(law.force(q, v)), float(law.force(-q, -v))
    assert math.isclose(f, -g, rel_tol=1e-12, abs_tol=1e-300)
    if abs(q) <= b:
        assert f == 0.0
    # continuous in q at the flanks when the contact is not moving apart (no damping jump at rest)
    assert abs(float(law.force(b * (1 + 1e-12), 0.0))) <= k * b * 1e-11 + 1e-300


def _pair(b: float, zeta: float, drag: float = 0.0) -> RattlePair:
    return RattlePair(1.05e-3, 20.65e-3, 43.72e-3, stiffness=2.39e8, half_backlash=b, damping_ratio=zeta,
                      drag_torque=drag)


@SETTINGS
@given(b=st.floats(2e-5, 3e-4), zeta=st.floats(0.0, 0.3), amp=st.floats(50.0, 2000.0), w=st.floats(100.0, 400.0))
def test_exact_solution_balances_energy(b, zeta, amp, w):
    """½ m (v1² − v0²) = ∫ m u q' dt − ∫ f q' dt over the span (drive work minus contact work).

    The contact force jumps at an entry (the damping term c q'), so the integrals are taken segment by
    segment between switches (Simpson's rule on 101 points inside each), never across a switch.
    """
    pair, drive = _pair(b, zeta), HarmonicDrive([amp], [w])
    span = (0.0, 2 * 2 * math.pi / w)
    with suspended():
        coarse = solve_pair_exact(pair, drive, span)
        edges = np.unique(np.concatenate([[span[0]], [e.t for e in coarse.events], [span[1]]]))
        period = 2 * math.pi / pair.natural_frequency
        pieces = [np.linspace(ta + 1e-12 * (tb - ta), tb - 1e-12 * (tb - ta),
                              2 * max(50, math.ceil(100 * (tb - ta) / period)) + 1)
                  for ta, tb in itertools.pairwise(edges) if tb > ta]
        t = np.concatenate(pieces)
        sol = solve_pair_exact(pair, drive, span, t_eval=t)
    m = pair.effective_mass
    power_in, power_c = m * sol.extras["drive"] * sol.y[:, 1], sol.extras["force"] * sol.y[:, 1]
    work_in = work_c = scale = 0.0
    i = 0
    for piece in pieces:
        sl = slice(i, i + piece.size)
        work_in += simpson(power_in[sl], x=piece)
        work_c += simpson(power_c[sl], x=piece)
        scale += simpson(np.abs(power_in[sl]), x=piece) + simpson(np.abs(power_c[sl]), x=piece)
        i += piece.size
    v = sol.y[:, 1]
    lhs = 0.5 * m * (v[-1] ** 2 - v[0] ** 2)
    assert abs(lhs - (work_in - work_c)) <= 1e-6 * scale + 1e-300


@SETTINGS
@given(zeta=st.floats(0.02, 0.3), amp=st.floats(1e3, 2e5), frac=st.floats(0.2, 0.9))
def test_small_backlash_tends_to_the_linear_limit_at_first_order(zeta, amp, frac):
    w = frac * _pair(0.0, zeta).natural_frequency
    drive = HarmonicDrive([amp], [w])
    t = np.linspace(0.0, 10 * 2 * math.pi / w, 2001)
    with suspended():
        lin = solve_pair_exact(_pair(0.0, zeta), drive, (t[0], t[-1]), t_eval=t).y[:, 0]
        errs = [np.abs(solve_pair_exact(_pair(b, zeta), drive, (t[0], t[-1]), t_eval=t).y[:, 0] - lin).max()
                for b in (1e-9, 1e-10)]
    assert errs[1] <= 0.2 * errs[0] + 1e-3 * np.abs(lin).max()  # ~10x smaller for 10x smaller b
    assert errs[1] < 1e-2 * np.abs(lin).max() + 1e-9


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])  # ~4 s per draw
@given(zeta=st.floats(0.02, 0.2), drag=st.floats(0.0, 0.01), amp=st.floats(300.0, 800.0))
def test_every_method_finds_the_same_first_impacts(zeta, drag, amp):
    """Over the first drive period (insensitive: a 1e-12 m perturbation grows < 10x) the switch sequences agree.

    A grazing impact (relative speed far below the typical one) makes any horizon sensitive: such draws are
    left out (``assume``); the solvers' handling of grazing is tested in their own modules.
    """
    pair, drive = _pair(1.25e-4, zeta, drag), HarmonicDrive([amp], [38.8])
    span = (0.0, 2 * math.pi / 38.8)
    with suspended():
        ref = solve_pair(pair, drive, span, method="exact")
        n = min(len(ref.events), 12)
        speeds = [abs(e.velocity) for e in ref.events[:n] if e.entered]
        assume(speeds and min(speeds) > 0.05 * max(speeds))
        for method in ("LSODA", "Radau", "fet"):
            sol = solve_pair(pair, drive, span, method=method, rtol=1e-10)
            assert [(e.side, e.entered) for e in sol.events[:n]] == [(e.side, e.entered) for e in ref.events[:n]]
            for a, e in zip(sol.events[:n], ref.events[:n], strict=True):
                assert abs(a.t - e.t) < 1e-6 * span[1]
