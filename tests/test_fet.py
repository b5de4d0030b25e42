"""FET solver (rattle.solvers.fet): orders, energy, Floquet multipliers, periodic orbits, failures.

Every expected value comes from a closed form (damped-oscillator formulas, matrix
exponentials, Liouville's formula, a manufactured solution, the exact piecewise
rattle solver), never from the FET code itself.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import expm

from rattle.analysis.convergence import fitted_rate
from rattle.components.contact import BacklashContact
from rattle.components.drives import HarmonicDrive
from rattle.errors import ParameterError, SolverError
from rattle.models.pair import RattlePair
from rattle.solvers import fet
from rattle.solvers.exact import solve_pair_exact
from rattle.solvers.fet import engine as fet_engine
from rattle.solvers.fet.solve import element_matrices, solve_fet, solve_fet_periodic
from rattle.solvers.fet.symbolic import cg_element_matrices, primal_matrix
from rattle.solvers.fet.systems import FORMS, BacklashOscillator, LinearSystem

# ------------------------------------------------------------------ linear SDOF, closed form
M_, C_, K_ = 1.0, 0.1, 1.0  # ζ = 0.05, ω_n = 1
F0, FA, W = 0.2, 0.5, 0.7


def _linear() -> LinearSystem:
    return LinearSystem(M_, C_, K_, forcing=lambda t: F0 + FA * np.cos(W * t))


def _steady(t):
    D = (K_ - M_ * W**2) ** 2 + (C_ * W) ** 2
    Xc, Xs = FA * (K_ - M_ * W**2) / D, FA * C_ * W / D
    x = F0 / K_ + Xc * np.cos(W * t) + Xs * np.sin(W * t)
    v = -Xc * W * np.sin(W * t) + Xs * W * np.cos(W * t)
    return x, v


def _transient(t, x0, v0):
    z, wn = C_ / (2 * math.sqrt(K_ * M_)), math.sqrt(K_ / M_)
    wd = wn * math.sqrt(1 - z * z)
    xp0, vp0 = _steady(0.0)
    a = x0 - xp0
    b = (v0 - vp0 + z * wn * a) / wd
    e = np.exp(-z * wn * t)
    cs, sn = np.cos(wd * t), np.sin(wd * t)
    xp, vp = _steady(t)
    return xp + e * (a * cs + b * sn), vp + e * (-z * wn * (a * cs + b * sn) + wd * (-a * sn + b * cs))


def _rates(errs, hs):
    e, hh = np.asarray(errs), np.asarray(hs)
    return np.log(e[:-1] / e[1:]) / np.log(hh[:-1] / hh[1:])


def _fitted_rate(errs, hs, scale=1.0):
    """Least-squares slope of log(error) against log(h), over the errors above the round-off floor."""
    return fitted_rate(hs, errs, scale)[0]


def test_fitted_rate_leaves_out_the_roundoff_floor():
    h = np.array([0.4, 0.2, 0.1, 0.05])
    err = 1e-3 * (h / 0.4) ** 6
    err[-1] = 3e-12  # a round-off floor point (exact value would be 2.4e-8 * ... = 2.4e-9 -> replaced)
    rate, used = fitted_rate(h, err, scale=1.0)
    assert used == [True, True, True, False] and abs(rate - 6.0) < 1e-9
    # with the floor point kept the slope would be visibly wrong: the rule matters
    assert abs(float(np.polyfit(np.log(h), np.log(err), 1)[0]) - 6.0) > 0.5
    with pytest.raises(ParameterError, match="round-off floor"):
        fitted_rate(h, [1e-3, 1e-13, 1e-14, 1e-15], scale=1.0)


ELEMENTS = {1: [200, 400, 800], 2: [40, 80, 160], 3: [20, 40, 80], 4: [10, 20, 40]}


@pytest.mark.parametrize("form", FORMS)
@pytest.mark.parametrize("order", [1, 2, 3, 4])
def test_ivp_nodal_order_linear_sdof(form, order):
    errs = []
    for ne in ELEMENTS[order]:
        sol = solve_fet(_linear(), (0.0, 20.0), [1.0, 0.0], form=form, order=order, n_elements=ne, mesh="fixed")
        x, v = _transient(sol.t, 1.0, 0.0)
        errs.append(max(np.abs(sol.y[:, 0] - x).max(), np.abs(sol.y[:, 1] - v).max()))
    rates = _rates(errs, [1 / n for n in ELEMENTS[order]])
    assert np.all(np.abs(rates - 2 * order) < 0.2), (errs, rates)


PERIODIC_ELEMENTS = {1: [40, 80, 160], 2: [10, 20, 40], 3: [5, 10, 20], 4: [4, 8, 16]}


@pytest.mark.parametrize("form", FORMS)
@pytest.mark.parametrize("order", [1, 2, 3, 4])
def test_periodic_nodal_order_linear_sdof(form, order):
    errs = []
    for ne in PERIODIC_ELEMENTS[order]:
        sol = solve_fet_periodic(_linear(), 2 * np.pi / W, form=form, order=order, n_elements=ne)
        x, v = _steady(sol.t)
        errs.append(max(np.abs(sol.y[:, 0] - x).max(), np.abs(sol.y[:, 1] - v).max()))
    rates = _rates(errs, [1 / n for n in PERIODIC_ELEMENTS[order]])
    assert np.all(np.abs(rates - 2 * order) < 0.2), (errs, rates)


@pytest.mark.parametrize("order", [2, 3, 4])
def test_condensed_boundary_momentum_loses_the_order(order):
    # literal reading of the boundary term (p_h = m q̇_h at the element end instead of the reaction p̂)
    errs, nes = [], [40, 80, 160]
    for ne in nes:
        sol = solve_fet(_linear(), (0.0, 20.0), [1.0, 0.0], form="thesis", order=order, n_elements=ne,
                        mesh="fixed", momentum="condensed")
        x, v = _transient(sol.t, 1.0, 0.0)
        errs.append(max(np.abs(sol.y[:, 0] - x).max(), np.abs(sol.y[:, 1] - v).max()))
    assert abs(_rates(errs, [1 / n for n in nes])[-1] - (order - 1)) < 0.2, errs
    with pytest.raises(ParameterError):
        solve_fet(_linear(), (0.0, 1.0), [0.0, 0.0], form="cg", h=0.1, momentum="condensed")


# ------------------------------------------------------------------------ 2-DOF, matrix exponential
def test_mdof_ivp_order_against_matrix_exponential():
    M = np.array([[2.0, 0.3], [0.3, 1.0]])
    C = np.array([[0.1, -0.02], [-0.02, 0.05]])
    K = np.array([[3.0, -1.0], [-1.0, 1.5]])
    fc = np.array([0.4, -0.1])
    w = 1.3
    sys2 = LinearSystem(M, C, K, forcing=lambda t: np.outer(np.cos(w * t), fc))
    Mi = np.linalg.inv(M)
    A = np.zeros((6, 6))
    A[:2, 2:4] = np.eye(2)
    A[2:4, :2], A[2:4, 2:4], A[2:4, 4] = -Mi @ K, -Mi @ C, Mi @ fc
    A[4, 5], A[5, 4] = -w, w
    y0 = np.array([0.1, -0.2, 0.0, 0.3])
    t1 = 10.0
    exact = (expm(A * t1) @ np.concatenate([y0, [1.0, 0.0]]))[:4]
    for form in FORMS:
        for order, nes in ((2, [20, 40]), (3, [10, 20])):
            errs = [np.abs(solve_fet(sys2, (0.0, t1), y0, form=form, order=order, n_elements=ne).y[-1] - exact).max()
                    for ne in nes]
            rate = _rates(errs, [1 / n for n in nes])[0]
            assert abs(rate - 2 * order) < 0.2, (form, order, errs)


def test_mdof_periodic_steady_state_and_liouville():
    M = np.array([[2.0, 0.3], [0.3, 1.0]])
    C = np.array([[0.1, -0.02], [-0.02, 0.05]])
    K = np.array([[3.0, -1.0], [-1.0, 1.5]])
    fc, w = np.array([0.4, -0.1]), 1.3
    sys2 = LinearSystem(M, C, K, forcing=lambda t: np.outer(np.cos(w * t), fc))
    X = np.linalg.solve(K - w**2 * M + 1j * w * C, fc)  # q = Re(X e^{iwt})
    T = 2 * np.pi / w
    for form in FORMS:
        sol = solve_fet_periodic(sys2, T, form=form, order=4, n_elements=24)
        z = np.exp(1j * w * sol.t)[:, None]
        exact = np.hstack([(X * z).real, (1j * w * X * z).real])
        assert np.abs(sol.y - exact).max() < 1e-8
        liouville = math.exp(-np.trace(np.linalg.solve(M, C)) * T)
        assert abs(np.linalg.det(sol.stats["monodromy"]) / liouville - 1) < 1e-8


# --------------------------------------------------------------------- time-varying mesh stiffness
def test_time_varying_stiffness_manufactured_solution():
    # permanent drive-side contact: q = b + A(1 + 0.5 sin t) > b, k(t) = 1 + 0.3 cos 2t
    b, A, cc = 1.0, 0.4, 0.1

    def q(t):
        return b + A * (1 + 0.5 * np.sin(t))

    def qd(t):
        return 0.5 * A * np.cos(t)

    def kt(t):
        return 1.0 + 0.3 * np.cos(2 * t)

    def force(t):
        return -0.5 * A * np.sin(t) + kt(t) * (q(t) - b) + cc * qd(t)

    osc = BacklashOscillator(1.0, BacklashContact(1.0, cc, b), forcing=force, mesh_stiffness=kt)
    t1 = 12.0
    for form, mesh in (("thesis", "aligned"), ("cg", "aligned"), ("thesis", "fixed"), ("cg", "fixed")):
        for order, hs in ((2, [0.4, 0.2]), (3, [0.8, 0.4])):
            errs = []
            for hh in hs:
                sol = solve_fet(osc, (0.0, t1), [q(0.0), qd(0.0)], form=form, order=order, h=hh, mesh=mesh)
                assert sol.n_switches == 0
                errs.append(max(abs(sol.y[-1, 0] - q(t1)), abs(sol.y[-1, 1] - qd(t1))))
            assert abs(_rates(errs, hs)[0] - 2 * order) < 0.2, (form, order, errs)
    # Liouville with k(t): det Φ = exp(-c T / m) over the period 2π
    per = solve_fet_periodic(osc, 2 * np.pi, form="cg", order=4, n_elements=24,
                             y_guess=lambda t: np.column_stack([q(t) + 0.05, 0 * t]))
    assert abs(np.linalg.det(per.stats["monodromy"]) / math.exp(-cc * 2 * np.pi) - 1) < 1e-9
    assert np.abs(per.y[:, 0] - q(per.t)).max() < 1e-8


# --------------------------------------------------------------------------------- energy
def _energy_run(form, order, n_steps=20_000, wh=0.5):
    sys0 = LinearSystem(1.0, 0.0, 1.0)
    sol = solve_fet(sys0, (0.0, n_steps * wh), [1.0, 0.0], form=form, order=order, h=wh)
    E = 0.5 * sol.y[:, 1] ** 2 + 0.5 * sol.y[:, 0] ** 2
    return np.abs(E / E[0] - 1.0)


def test_energy_bounded_for_thesis_form():
    dev = _energy_run("thesis", 2)
    q = dev.size // 4
    assert dev.max() < 1e-3  # bounded oscillation (prototype: 8.9e-5 at ωh = 0.5)
    assert dev[-q:].max() <= 1.2 * dev[:q].max()  # no growth over 20 000 steps
    assert dev.max() > 1e-7  # it does oscillate: not the exact conservation of cG


@pytest.mark.parametrize("order", [1, 2, 3])
def test_energy_conserved_for_cg_form(order):
    assert _energy_run("cg", order).max() < 1e-10


# ---------------------------------------------------------------------------- Floquet, linear
@pytest.mark.parametrize("form", FORMS)
@pytest.mark.parametrize("method", ["global", "shooting"])
def test_floquet_multipliers_linear_damped_oscillator(form, method):
    T = 2 * np.pi / W
    kw = {"n_elements": 16} if method == "global" else {"h": T / 16}
    sol = solve_fet_periodic(_linear(), T, form=form, order=4, method=method, **kw)
    z, wn = C_ / (2 * math.sqrt(K_ * M_)), math.sqrt(K_ / M_)
    lam = -z * wn + 1j * wn * math.sqrt(1 - z * z)
    mu = np.sort_complex(sol.stats["floquet_multipliers"])
    exact = np.sort_complex(np.array([np.exp(lam * T), np.exp(np.conj(lam) * T)]))
    assert np.abs(mu - exact).max() < 1e-8
    assert abs(np.linalg.det(sol.stats["monodromy"]) / math.exp(-C_ / M_ * T) - 1.0) < 1e-8


# ------------------------------------------------------------------------------ backlash cases
ZETA, FM, FAMP, OMEGA = 0.1, 0.05, 0.2, 0.5  # stable double-sided rattle orbit, |μ| ≈ 0.49


def _rattle():
    pair = RattlePair(1.0, 1.0, 1.0, stiffness=1.0, half_backlash=1.0, damping_coefficient=2 * ZETA)
    drive = HarmonicDrive([FAMP], [OMEGA], phases=[np.pi / 2], offset=FM)  # F_m + F_a cos Ωt
    return pair, drive, BacklashOscillator.from_pair(pair, drive)


# five element lengths per order in the asymptotic range; with aligned elements the cut elements
# change irregularly with h, so the rate is the least-squares slope over the five
BACKLASH_H = {2: np.geomspace(0.4, 0.1, 5), 3: np.geomspace(0.8, 0.2, 5), 4: np.geomspace(0.8, 0.3, 5)}


@pytest.mark.parametrize("form", FORMS)
@pytest.mark.parametrize("order", [2, 3, 4])
def test_backlash_order_restored_on_aligned_elements(form, order):
    pair, drive, osc = _rattle()
    t1 = 4 * np.pi / OMEGA
    ex = solve_pair_exact(pair, drive, (0.0, t1), (0.0, 0.0))
    errs = []
    for hh in BACKLASH_H[order]:
        sol = solve_fet(osc, (0.0, t1), [0.0, 0.0], form=form, order=order, h=hh)
        assert sol.n_switches == ex.n_switches
        errs.append(np.abs(sol.y[-1] - ex.y[-1]).max())
    rate = _fitted_rate(errs, BACKLASH_H[order], np.abs(ex.y).max())
    assert abs(rate - 2 * order) < 0.2, (errs, rate)
    ev_err = max(abs(a.t - e.t) for a, e in zip(sol.events, ex.events, strict=True))
    assert ev_err < 10 * errs[-1] + 1e-12


def test_fixed_mesh_converges_but_below_2k():
    pair, drive, osc = _rattle()
    t1 = 4 * np.pi / OMEGA
    ex = solve_pair_exact(pair, drive, (0.0, t1), (0.0, 0.0))
    hs = [0.2, 0.05]
    errs = [np.abs(solve_fet(osc, (0.0, t1), [0.0, 0.0], form="thesis", order=3, h=hh, mesh="fixed").y[-1]
                   - ex.y[-1]).max() for hh in hs]
    assert errs[1] < errs[0] / 8  # it converges ...
    assert _rates(errs, hs)[0] < 5.0  # ... but the switches inside elements cost the order 2k = 6


def test_periodic_rattle_orbit_direct_equals_long_time_march():
    _, _, osc = _rattle()
    T = 2 * np.pi / OMEGA
    per = solve_fet_periodic(osc, T, form="cg", order=4, h=0.3, method="shooting", y_guess=[0.0, 0.0])
    assert per.n_switches == 4 and {e.side for e in per.events} == {1, -1}
    march = solve_fet(osc, (0.0, 45 * T), [0.0, 0.0], form="cg", order=4, h=0.3)
    assert np.abs(march.y[-1] - per.y[0]).max() < 1e-8  # nondimensional (b = 1, ω_n = 1)
    # the thesis's assembled fixed-mesh form finds the same orbit (order ~3, so looser)
    glob = solve_fet_periodic(osc, T, form="thesis", order=3, n_elements=200, method="global", y_guess=per)
    assert np.abs(glob.y[0] - per.y[0]).max() < 1e-6


def test_rattle_floquet_liouville_and_exact_monodromy():
    pair, drive, osc = _rattle()
    T = 2 * np.pi / OMEGA
    per = solve_fet_periodic(osc, T, form="cg", order=4, h=0.3, method="shooting")
    # Liouville: tr ∂F/∂y = -c/m in contact, 0 in free flight; saltation matrices have det 1
    t_contact = 0.0
    t_in = 0.0 if abs(per.y[0, 0]) > 1.0 else None  # in contact at t = 0?
    for e in per.events:
        if e.entered:
            t_in = e.t
        else:
            t_contact += e.t - t_in
    if per.events[-1].entered:
        t_contact += T - t_in
    assert 0.2 * T < t_contact < 0.8 * T
    c_over_m = 2 * ZETA
    assert abs(np.linalg.det(per.stats["monodromy"]) / math.exp(-c_over_m * t_contact) - 1) < 1e-8
    # monodromy of the exact solver by central differences on the orbit
    y0 = per.y[0]

    def flow(y):
        return solve_pair_exact(pair, drive, (0.0, T), tuple(y)).y[-1]

    d = 1e-6
    Phi = np.column_stack([(flow(y0 + d * e) - flow(y0 - d * e)) / (2 * d) for e in np.eye(2)])
    mu_ex = np.sort_complex(np.linalg.eigvals(Phi))
    assert np.abs(np.sort_complex(per.stats["floquet_multipliers"]) - mu_ex).max() < 1e-6


def _dop853_flow(force, kt, c, b, T):
    """Independent reference flow over [0, T] of the backlash SDOF with k(t): DOP853, restarted at each switch."""
    from scipy.integrate import solve_ivp

    def flow(y0):
        t, y = 0.0, np.array(y0, dtype=float)
        s = 1 if y[0] > b else (-1 if y[0] < -b else 0)
        while t < T:
            def rhs(t, y, s=s):
                return [y[1], force(t) - ((kt(t) * (y[0] - s * b) + c * y[1]) if s else 0.0)]

            if s == 0:
                events = [lambda t, y: y[0] - b, lambda t, y: y[0] + b]
                events[0].direction, events[1].direction = 1, -1
            else:
                events = [lambda t, y, s=s: s * y[0] - b]
                events[0].direction = -1
            for e in events:
                e.terminal = True
            sol = solve_ivp(rhs, (t, T), y, method="DOP853", rtol=1e-13, atol=1e-14, events=events)
            y, t = sol.y[:, -1].copy(), sol.t[-1]
            if sol.status == 1:
                if s == 0:
                    s = 1 if y[0] > 0 else -1
                    y[0] = s * b
                else:
                    y[0], s = s * b, 0
        return y

    return flow


def test_saltation_needed_for_time_varying_mesh_stiffness():
    # with k(t) the contact flow no longer commutes with the saltation similarity, so multipliers
    # without saltation are wrong; the reference is an ODE solve with finite differences
    T, b, c = 2 * np.pi / OMEGA, 1.0, 2 * ZETA

    def kt(t):
        return 1.0 + 0.5 * np.cos(OMEGA * t + 0.3)

    def force(t):
        return FM + FAMP * np.cos(OMEGA * t)

    osc = BacklashOscillator(1.0, BacklashContact(1.0, c, b), forcing=force, mesh_stiffness=kt)
    per = solve_fet_periodic(osc, T, form="cg", order=4, h=0.2, method="shooting")
    assert per.n_switches == 4
    flow = _dop853_flow(force, kt, c, b, T)
    y0, d = per.y[0], 1e-5
    Phi = np.column_stack([(flow(y0 + d * e) - flow(y0 - d * e)) / (2 * d) for e in np.eye(2)])
    mu_ref = np.sort_complex(np.linalg.eigvals(Phi))
    err = np.abs(np.sort_complex(per.stats["floquet_multipliers"]) - mu_ref).max()
    assert err < 1e-7
    bad = solve_fet_periodic(osc, T, form="cg", order=4, h=0.2, method="shooting", saltation=False)
    assert np.abs(np.sort_complex(bad.stats["floquet_multipliers"]) - mu_ref).max() > 1e3 * err


def test_thesis_case_dimensional_against_exact():
    pair = RattlePair(1.05e-3, 20.65e-3, 43.72e-3, stiffness=2.39e8, half_backlash=1.25e-4, damping_ratio=0.05)
    drive = HarmonicDrive([325.0], [38.8])
    span = (0.0, 0.05)
    ex = solve_pair_exact(pair, drive, span)
    sol = fet.solve_pair_fet(pair, drive, span, order=4)
    b, wn = pair.half_backlash, pair.natural_frequency
    assert sol.n_switches == ex.n_switches > 10
    assert abs(sol.y[-1, 0] - ex.y[-1, 0]) / b < 1e-6 and abs(sol.y[-1, 1] - ex.y[-1, 1]) / (b * wn) < 1e-6
    assert all(a.side == e.side and a.entered == e.entered for a, e in zip(sol.events, ex.events, strict=True))


# --------------------------------------------------------------------------- failures, input checks
def test_global_newton_failure_raises_with_residual_history():
    _, _, osc = _rattle()
    T = 2 * np.pi / OMEGA
    with pytest.raises(SolverError) as info:
        solve_fet_periodic(osc, T, form="thesis", order=2, n_elements=60, method="global",
                           y_guess=lambda t: np.column_stack([2.0 + 0 * t, 0 * t]), max_iter=2)
    hist = info.value.diagnostics["residual_history"]
    assert len(hist) == 2 and all(np.isfinite(hist))


def test_fixed_mesh_newton_failure_raises(monkeypatch):
    _, _, osc = _rattle()
    monkeypatch.setattr(fet_engine, "MAX_NEWTON", 1)
    with pytest.raises(SolverError) as info:
        solve_fet(osc, (0.0, 20.0), [0.0, 0.0], form="cg", order=3, h=0.3, mesh="fixed")
    assert len(info.value.diagnostics["residual_history"]) == 1


def test_bad_inputs_raise_parameter_error():
    sys1 = _linear()
    for bad in (0, 5, 2.5, True):
        with pytest.raises(ParameterError):
            solve_fet(sys1, (0.0, 1.0), [0.0, 0.0], order=bad, h=0.1)
    for bad in (0.0, -0.1, float("nan")):
        with pytest.raises(ParameterError):
            solve_fet(sys1, (0.0, 1.0), [0.0, 0.0], h=bad)
    with pytest.raises(ParameterError):
        solve_fet(sys1, (0.0, 1.0), [0.0, 0.0], n_elements=0, mesh="fixed")
    for nodes in ([0.0, 0.5, 0.4, 1.0], [0.0, 0.5, 0.9], [0.0]):
        with pytest.raises(ParameterError):
            solve_fet(sys1, (0.0, 1.0), [0.0, 0.0], nodes=nodes, mesh="fixed")
    with pytest.raises(ParameterError):
        solve_fet(sys1, (0.0, 1.0), [0.0, 0.0], h=0.1, form="mixed")
    with pytest.raises(ParameterError):
        solve_fet(sys1, (0.0, 1.0), [0.0, 0.0], h=0.1, mesh="adaptive")
    with pytest.raises(ParameterError):
        solve_fet(sys1, (1.0, 0.0), [0.0, 0.0], h=0.1)
    with pytest.raises(ParameterError):
        solve_fet_periodic(sys1, 1.0, order=6, n_elements=10)
    with pytest.raises(ParameterError):
        solve_fet_periodic(sys1, -1.0, n_elements=10)
    with pytest.raises(ParameterError):
        LinearSystem([[1.0, 0.0], [0.0, -1.0]], 0.0, 0.0)


@pytest.mark.parametrize("order", [1, 2, 3, 4])
def test_solver_element_matrices_equal_symbolic(order):
    import sympy as sp

    mv, cv, kv, hv = 0.7, 0.3, 2.1, 0.45
    sym = primal_matrix(order).subs({sp.Symbol("m", positive=True): mv, sp.Symbol("c", positive=True): cv,
                                     sp.Symbol("k", positive=True): kv, sp.Symbol("h", positive=True): hv})
    exact = np.array(sym.evalf(30).tolist(), dtype=float)
    E = element_matrices(LinearSystem(mv, cv, kv), "thesis", order, hv)["E"]
    np.testing.assert_allclose(E, exact, rtol=1e-14, atol=1e-14 * np.abs(exact).max())
    cg = cg_element_matrices(order)
    Bc = np.array(cg["Bc"].evalf(30).tolist(), dtype=float)
    Gc = np.array(cg["Gc"].subs(sp.Symbol("h", positive=True), hv).evalf(30).tolist(), dtype=float)
    exact_cg = np.block([[Bc, -Gc], [kv * Gc, mv * Bc + cv * Gc]])
    Ecg = element_matrices(LinearSystem(mv, cv, kv), "cg", order, hv)["E"]
    np.testing.assert_allclose(Ecg, exact_cg, rtol=1e-14, atol=1e-14 * np.abs(exact_cg).max())
