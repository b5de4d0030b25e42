"""The FET studies of the book's chapter 3 (Zhao 2002, ch. 3): model problems, convergence studies, energy
histories, the symbolic checks of the derivation, periodic orbits and Floquet multipliers, the figures, and
what ``notebooks/ch3_fet`` records (``record_*``, through a :class:`rattle.thesis.chapter.Chapter`)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from rattle._validate import check_choice
from rattle.analysis.convergence import fitted_rate
from rattle.perturb import perturb_state, suspended
from rattle.solvers.fet.solve import solve_fet, solve_fet_periodic
from rattle.solvers.fet.systems import BacklashOscillator, LinearSystem, Problem

# ======================================================== verification problems (closed forms)
#: Canonical problems of :func:`convergence_study` (nondimensional; see its docstring).
STUDY_CASES = ("linear_ivp", "linear_periodic", "backlash_aligned", "backlash_fixed")


_LIN = {"m": 1.0, "c": 0.1, "k": 1.0, "F0": 0.2, "F": 0.5, "w": 0.7, "t1": 20.0, "y0": (1.0, 0.0)}


_RAT = {"zeta": 0.1, "Fm": 0.05, "Fa": 0.2, "Omega": 0.5}


def _linear_exact(t: np.ndarray, y0: tuple[float, float] | None) -> np.ndarray:
    """Closed form of ``m x'' + c x' + k x = F0 + F cos wt`` (transient when ``y0`` is given)."""
    m, c, k, F0, F, w = (_LIN[s] for s in ("m", "c", "k", "F0", "F", "w"))
    D = (k - m * w * w) ** 2 + (c * w) ** 2
    Xc, Xs = F * (k - m * w * w) / D, F * c * w / D
    x = F0 / k + Xc * np.cos(w * t) + Xs * np.sin(w * t)
    v = -Xc * w * np.sin(w * t) + Xs * w * np.cos(w * t)
    if y0 is not None:
        wn, z = math.sqrt(k / m), c / (2 * math.sqrt(k * m))
        wd = wn * math.sqrt(1 - z * z)
        a = y0[0] - (F0 / k + Xc)
        b = (y0[1] - Xs * w + z * wn * a) / wd
        e, cs, sn = np.exp(-z * wn * t), np.cos(wd * t), np.sin(wd * t)
        x = x + e * (a * cs + b * sn)
        v = v + e * (-z * wn * (a * cs + b * sn) + wd * (-a * sn + b * cs))
    return np.column_stack([x, v])


def study_system(case: str) -> tuple[Any, dict[str, float]]:
    """The model of a :data:`STUDY_CASES` problem and its parameters.

    ``linear_*``: ``x'' + 0.1 x' + x = 0.2 + 0.5 cos 0.7t`` (ζ = 0.05); IVP on [0, 20] from
    ``(1, 0)``, or the periodic steady state.  ``backlash_*``: the nondimensional rattle oscillator
    ``x'' + f_n(x, x') = 0.05 + 0.2 cos 0.5t`` with ``b = 1``, contact stiffness 1 and contact-only
    damping ζ = 0.1 (eq 2.11), over two forcing periods from rest.
    """
    check_choice("case", case, STUDY_CASES)
    if case.startswith("linear"):
        sysm = LinearSystem(_LIN["m"], _LIN["c"], _LIN["k"],
                            forcing=lambda t: _LIN["F0"] + _LIN["F"] * np.cos(_LIN["w"] * t))
        return sysm, dict(_LIN)
    from rattle.components.drives import HarmonicDrive
    from rattle.models.pair import RattlePair

    pair = RattlePair(1.0, 1.0, 1.0, stiffness=1.0, half_backlash=1.0, damping_coefficient=2 * _RAT["zeta"])
    drive = HarmonicDrive([_RAT["Fa"]], [_RAT["Omega"]], phases=[math.pi / 2], offset=_RAT["Fm"])
    return BacklashOscillator.from_pair(pair, drive), {**_RAT, "pair": pair, "drive": drive}


def convergence_study(case: str, form: str, order: int, sizes: ArrayLike, **kwargs: Any) -> dict[str, Any]:
    """Nodal error against the closed form for a sequence of element sizes, and the measured order.

    Parameters
    ----------
    case : str
        One of :data:`STUDY_CASES` (see :func:`study_system`).
    form : {"thesis", "cg"}
        Formulation.
    order : int
        Element order 1..4.
    sizes : array_like
        Number of elements (``linear_*``) or element lengths ``h`` [time units] (``backlash_*``).
    **kwargs
        Passed to :func:`solve_fet` (e.g. ``momentum="condensed"``; IVP cases only).

    Returns
    -------
    dict
        ``h`` (element lengths), ``error`` (max nodal error in ``(x, x')``, nondimensional),
        ``rate`` (least-squares slope of log error against log h over the errors above the round-off
        floor, see :func:`fitted_rate`), ``fitted`` (which sizes entered the fit) and ``switches``.

    Examples
    --------
    >>> round(convergence_study("linear_ivp", "cg", 2, [40, 80])["rate"], 1)
    4.0
    """
    sysm, par = study_system(case)
    sizes = np.asarray(sizes, dtype=float)
    hs, errs, sw, peak = [], [], [], 0.0
    # RATTLE_PERTURB (rattle.perturb) moves the study's initial state once; every solve and its reference
    # then start from that same state, so the errors measure the discretisation only
    scale = Problem(sysm).state_scale()
    with suspended():
        if case == "linear_ivp":
            y0 = perturb_state(par["y0"], scale)
            for ne in sizes.astype(int):
                sol = solve_fet(sysm, (0.0, par["t1"]), y0, form=form, order=order, n_elements=int(ne),
                                mesh="fixed", **kwargs)
                errs.append(float(np.abs(sol.y - _linear_exact(sol.t, y0)).max()))
                hs.append(par["t1"] / ne)
                sw.append(0)
                peak = max(peak, float(np.abs(sol.y).max()))
        elif case == "linear_periodic":
            T = 2 * math.pi / par["w"]
            for ne in sizes.astype(int):
                sol = solve_fet_periodic(sysm, T, form=form, order=order, n_elements=int(ne))
                errs.append(float(np.abs(sol.y - _linear_exact(sol.t, None)).max()))
                hs.append(T / ne)
                sw.append(0)
                peak = max(peak, float(np.abs(sol.y).max()))
        else:
            from rattle.solvers.exact import solve_pair_exact

            t1 = 2 * 2 * math.pi / par["Omega"]
            y0 = perturb_state((0.0, 0.0), scale)
            ex = solve_pair_exact(par["pair"], par["drive"], (0.0, t1), tuple(y0))
            mesh = "aligned" if case == "backlash_aligned" else "fixed"
            for hh in sizes:
                sol = solve_fet(sysm, (0.0, t1), y0, form=form, order=order, h=float(hh), mesh=mesh, **kwargs)
                errs.append(float(np.abs(sol.y[-1] - ex.y[-1]).max()))
                hs.append(float(hh))
                sw.append(sol.n_switches)
            peak = float(np.abs(ex.y).max())
    rate, used = fitted_rate(hs, errs, peak)
    return {"h": hs, "error": errs, "rate": rate, "switches": sw, "fitted": used}


def energy_history(form: str, order: int, n_steps: int, omega_h: float = 0.5) -> np.ndarray:
    """Relative energy error ``|E_n/E_0 − 1|`` of the undamped oscillator ``x'' + x = 0`` from ``(1, 0)``.

    Parameters
    ----------
    form : {"thesis", "cg"}
        Formulation.
    order : int
        Element order 1..4.
    n_steps : int
        Number of elements.
    omega_h : float, optional
        ``ω h`` [-].

    Returns
    -------
    ndarray, shape (n_steps + 1,)
    """
    sol = solve_fet(LinearSystem(1.0, 0.0, 1.0), (0.0, n_steps * omega_h), (1.0, 0.0), form=form, order=order,
                    h=omega_h)
    E = 0.5 * (sol.y[:, 0] ** 2 + sol.y[:, 1] ** 2)
    return np.abs(E / E[0] - 1.0)



# ======================================================== the checks and studies of notebooks/ch3_fet
def _all_zero(exprs) -> bool:
    import sympy as sp

    return all(sp.simplify(e) == 0 for e in exprs)


def weak_form_check() -> dict[str, Any]:
    """Zhao (2002), eqs 3.2-3.12: the mixed weak form, its Euler-Lagrange equations, and whether they return
    the equation of motion ``m q'' + c q' + k q + g - f = 0`` (``ok``)."""
    import sympy as sp

    from rattle.solvers.fet import symbolic as fs

    hq, wf, sf = fs.hamiltonian_quantities(), fs.mixed_weak_form(), fs.strong_form()
    t = wf["t"]
    m, c, k = sp.symbols("m c k", positive=True)
    q, f = sp.Function("q")(t), sp.Function("f")(t)
    eom = m * sp.diff(q, t, 2) + c * sp.diff(q, t) + k * q + sp.Symbol("g", real=True) - f
    ok = bool(sp.simplify(sf["second_order"] - eom) == 0 and hq["legendre_check"] == 0)
    return {"hamiltonian": hq, "weak_form": wf, "strong_form": sf, "ok": ok}


def condensation_checks(orders) -> dict[str, Any]:
    """Eqs 3.23-3.26: condensed mixed minus primal element matrix is zero for each order (equal-order and one
    degree less in ``p``), and for a general symmetric 2-DOF system at ``k = 1``."""
    from rattle.solvers.fet import symbolic as fs

    zero = {}
    for order in orders:
        zero[order] = _all_zero(fs.condensation_residual(order))
        if order > 1:
            zero[order] = zero[order] and _all_zero(fs.condensation_residual(order, p_order=order - 1))
    return {"per_order": zero, "two_dof": _all_zero(fs.condensation_residual(1, n_dof=2))}


def event_term_check() -> dict[str, Any]:
    """Eqs 3.30-3.43: the backlash load of one drive-side sub-interval (``k = 1``) and the identity total derivative
    = fixed-limit part + event-time term (``ok``)."""
    from rattle.solvers.fet import symbolic as fs

    bl, ev = fs.backlash_load(1, side=1), fs.backlash_event_term_check(1, side=1)
    return {"load": bl, "event": ev, "ok": _all_zero(ev["difference"]) and all(e == 0 for e in bl["J_difference"])}


def ocr_checks() -> dict[str, Any]:
    """The evidence for the consistent readings of §3.3: the patch test of ``A12`` (k = 2), the nodal order of the
    thesis form with the reaction against the condensed end momentum, and Newton iterations on the periodic rattle
    orbit with and without the event-time term of the Jacobian."""
    from rattle.solvers.fet import symbolic as fs

    patch = fs.ocr_a12_patch_test(2)
    patch_ok = _all_zero(patch["consistent"]) and not _all_zero(patch["ocr"])
    cond = {str(o): convergence_study("linear_ivp", "thesis", o, [40, 80, 160], momentum="condensed")["rate"]
            for o in (2, 3, 4)}
    react_sizes = {2: [40, 80, 160], 3: [20, 40, 80], 4: [10, 20, 40]}
    react = {str(o): convergence_study("linear_ivp", "thesis", o, react_sizes[o])["rate"] for o in (2, 3, 4)}
    osc, rp = study_system("backlash_aligned")
    period = 2 * np.pi / rp["Omega"]
    orbit = solve_fet_periodic(osc, period, form="cg", order=4, h=0.3, method="shooting")
    newton = {jac: solve_fet_periodic(osc, period, form="thesis", order=3, n_elements=200, method="global",
                                      y_guess=orbit, jacobian=jac).stats["newton_iterations"]
              for jac in ("consistent", "thesis")}
    table = "\n".join([
        "| check | consistent reading | literal reading |", "|---|---|---|",
        f"| patch test residual, k = 2 | {'0' if patch_ok else 'nonzero'} | nonzero |",
        "| nodal order of the thesis form, k = 2, 3, 4 (reaction vs condensed end momentum) | "
        f"{', '.join(f'{v:.2f}' for v in react.values())} | {', '.join(f'{v:.2f}' for v in cond.values())} |",
        "| Newton iterations, periodic rattle orbit, fixed mesh (with vs without the event term) | "
        f"{newton['consistent']} | {newton['thesis']} |"])
    return {"patch": patch, "patch_ok": patch_ok, "condensed_rates": cond, "reaction_rates": react,
            "newton_iterations": newton, "table": table}


#: Element counts (linear cases) and lengths (backlash cases) of the convergence studies, per order.
LINEAR_SIZES = {1: [100, 200, 400], 2: [40, 80, 160], 3: [20, 40, 80], 4: [10, 20, 40]}
PERIODIC_SIZES = {1: [40, 80, 160], 2: [10, 20, 40], 3: [5, 10, 20], 4: [4, 8, 16]}


def convergence_rates(ci: bool) -> dict[str, Any]:
    """All convergence studies of the chapter (both forms, k = 1..4 on the linear problems, k = 2..4 aligned and
    k = 2, 3 on the fixed mesh with backlash): ``studies`` keyed ``(case, form, order)``, the measured ``rates``
    and a Markdown ``table`` of them."""
    from rattle.solvers.fet import FORMS
    from rattle.solvers.fet.symbolic import ORDERS

    n = 4 if ci else 5
    bl_sizes = {2: np.geomspace(0.4, 0.1, n), 3: np.geomspace(0.8, 0.2, n), 4: np.geomspace(0.8, 0.3, n)}
    fixed_sizes = np.geomspace(0.4, 0.05, 3 if ci else 4)
    studies = {}
    for form in FORMS:
        for order in ORDERS:
            studies[("linear_ivp", form, order)] = convergence_study("linear_ivp", form, order, LINEAR_SIZES[order])
            studies[("linear_periodic", form, order)] = convergence_study("linear_periodic", form, order,
                                                                          PERIODIC_SIZES[order])
        for order in (2, 3, 4):
            studies[("backlash_aligned", form, order)] = convergence_study("backlash_aligned", form, order,
                                                                           bl_sizes[order])
        for order in (2, 3):
            studies[("backlash_fixed", form, order)] = convergence_study("backlash_fixed", form, order, fixed_sizes)
    rates = {case: {form: {str(o): studies[(case, form, o)]["rate"] for (cs, fm, o) in studies
                           if cs == case and fm == form} for form in FORMS}
             for case in ("linear_ivp", "linear_periodic", "backlash_aligned", "backlash_fixed")}
    lines = ["| problem | form | " + " | ".join(f"k = {o}" for o in ORDERS) + " |", "|---" * (2 + len(ORDERS)) + "|"]
    for case, r in rates.items():
        for form in FORMS:
            cells = [f"{r[form][str(o)]:.2f}" if str(o) in r[form] else "—" for o in ORDERS]
            lines.append(f"| {case} | {form} | " + " | ".join(cells) + " |")
    return {"studies": studies, "rates": rates, "table": "\n".join(lines)}


def energy_study(n_steps: int) -> dict[str, Any]:
    """Energy error of the undamped oscillator over ``n_steps`` elements (ω h = 0.5) for five form/order cases:
    the histories and the regression record ``numbers`` (largest error overall, in the first and last quarter)."""
    hist, numbers = {}, {}
    for form, order in (("thesis", 1), ("thesis", 2), ("cg", 1), ("cg", 2), ("cg", 3)):
        dev = energy_history(form, order, n_steps)
        hist[f"{form}_k{order}"] = dev
        numbers[f"{form}_k{order}"] = {"max": float(dev.max()), "last_quarter_max": float(dev[-dev.size // 4:].max()),
                                       "first_quarter_max": float(dev[: dev.size // 4].max())}
    return {"histories": hist, "numbers": numbers}


def floquet_linear() -> dict[str, dict[str, float]]:
    """Floquet multipliers and Liouville determinant of the damped linear oscillator, FET (k = 4) global and
    shooting, both forms, against the closed form."""
    from rattle.solvers.fet import FORMS

    lin, lp = study_system("linear_periodic")
    period = 2 * np.pi / lp["w"]
    zeta = lp["c"] / (2 * np.sqrt(lp["k"] * lp["m"]))
    lam = -zeta + 1j * np.sqrt(1 - zeta**2)
    mu_exact = np.sort_complex(np.exp(np.array([lam, np.conj(lam)]) * period))
    out = {}
    for form in FORMS:
        for method, kw in (("global", {"n_elements": 16}), ("shooting", {"h": period / 16})):
            s = solve_fet_periodic(lin, period, form=form, order=4, method=method, **kw)
            out[f"linear_{form}_{method}"] = {
                "multiplier_error": float(np.abs(np.sort_complex(s.stats["floquet_multipliers"]) - mu_exact).max()),
                "det_rel_error": float(abs(np.linalg.det(s.stats["monodromy"]) / np.exp(-lp["c"] / lp["m"] * period)
                                           - 1)),
            }
    return out


def rattle_orbit(n_march_periods: int = 45) -> dict[str, Any]:
    """The stable period-one orbit of the nondimensional rattle oscillator: found by Newton on the initial state
    (cG, k = 4, shooting), its multipliers against central differences of the exact solver and Liouville's formula,
    the distance of a march from rest after each period, and the fixed-mesh global solve of the thesis form."""
    from rattle.solvers.exact import solve_pair_exact
    from rattle.solvers.fet.floquet import contact_time, finite_difference_monodromy

    osc, rp = study_system("backlash_aligned")
    period = 2 * np.pi / rp["Omega"]
    per = solve_fet_periodic(osc, period, form="cg", order=4, h=0.3, method="shooting", y_guess=[0.0, 0.0])
    y_star = per.y[0]
    phi = finite_difference_monodromy(
        lambda y: solve_pair_exact(rp["pair"], rp["drive"], (0.0, period), tuple(y)).y[-1], y_star, 1e-6)
    mu_exact = np.sort_complex(np.linalg.eigvals(phi))
    mu = np.sort_complex(per.stats["floquet_multipliers"])
    tc = contact_time(per.events, 0.0, period, abs(y_star[0]) > 1.0)
    liouville = float(abs(np.linalg.det(per.stats["monodromy"]) / np.exp(-2 * rp["zeta"] * tc) - 1))
    t_periods = period * np.arange(1, n_march_periods + 1)
    march = solve_fet(osc, (0.0, t_periods[-1]), (0.0, 0.0), form="cg", order=4, h=0.3, stops=t_periods)
    drift = np.abs(march.y[np.searchsorted(march.t, t_periods)] - y_star).max(axis=1)
    glob = solve_fet_periodic(osc, period, form="thesis", order=3, n_elements=200, method="global", y_guess=per)
    numbers = {"newton_iterations": per.stats["newton_iterations"], "switches": per.n_switches,
               "multipliers_abs": np.abs(mu).tolist(),
               "multiplier_error_vs_exact_fd": float(np.abs(mu - mu_exact).max()),
               "liouville_rel_error": liouville, "contact_time": tc, "march_minus_direct": float(drift[-1]),
               "global_fixed_minus_shooting": float(np.abs(glob.y[0] - y_star).max())}
    one = solve_fet(osc, (0.0, period), y_star, form="cg", order=4, h=0.1, dense=True)
    return {"orbit": per, "one_period": one, "drift": drift, "mu": mu, "numbers": numbers, "system": (osc, rp)}


def saltation_study(ci: bool) -> dict[str, float]:
    """With a time-varying mesh stiffness the aligned march needs saltation matrices: multipliers with and without
    them against the fixed-mesh global solve (which gets the effect through the event-time Jacobian term)."""
    from rattle.components.contact import BacklashContact

    rp = study_system("backlash_aligned")[1]
    period = 2 * np.pi / rp["Omega"]
    tv = BacklashOscillator(1.0, BacklashContact(1.0, 2 * rp["zeta"], 1.0),
                            forcing=lambda t: rp["Fm"] + rp["Fa"] * np.cos(rp["Omega"] * t),
                            mesh_stiffness=lambda t: 1.0 + 0.5 * np.cos(rp["Omega"] * t + 0.3))
    with_s = solve_fet_periodic(tv, period, form="cg", order=4, h=0.2, method="shooting")
    without_s = solve_fet_periodic(tv, period, form="cg", order=4, h=0.2, method="shooting", saltation=False)
    fixed = solve_fet_periodic(tv, period, form="thesis", order=3, n_elements=200 if ci else 400, method="global",
                               y_guess=with_s)
    mu_fixed = np.sort_complex(fixed.stats["floquet_multipliers"])
    return {
        "with_minus_fixed_mesh": float(np.abs(np.sort_complex(with_s.stats["floquet_multipliers"]) - mu_fixed).max()),
        "without_minus_fixed_mesh": float(np.abs(np.sort_complex(without_s.stats["floquet_multipliers"])
                                                 - mu_fixed).max()),
    }


def strategy_study(ci: bool) -> dict[str, Any]:
    """§3.4: the speed-1 pair-2 rattle SDOF by FET (k = 4) and by Radau with event restarts, against the exact
    solution (nondimensional errors in q/b and q'/(b ω_n)) and their switch counts."""
    from rattle.models.pair import thesis_drive, thesis_pair
    from rattle.solvers.exact import solve_pair_exact
    from rattle.solvers.fet.solve import solve_pair_fet
    from rattle.solvers.pair_methods import solve_pair

    pair, drive = thesis_pair(), thesis_drive()
    span = (0.0, 0.04 if ci else 0.16)
    ex = solve_pair_exact(pair, drive, span)
    b, wn = pair.half_backlash, pair.natural_frequency
    sol_fet = solve_pair_fet(pair, drive, span, order=4)
    sol_ode = solve_pair(pair, drive, span, method="Radau", rtol=1e-10)

    def nd_error(sol):
        ref = solve_pair_exact(pair, drive, span, t_eval=sol.t)
        err_q = np.abs(sol.y[:, 0] - ref.y[:, 0]).max() / b
        return float(max(err_q, np.abs(sol.y[:, 1] - ref.y[:, 1]).max() / (b * wn)))

    return {"switches_exact": ex.n_switches, "switches_fet": sol_fet.n_switches, "switches_ode": sol_ode.n_switches,
            "error_fet": nd_error(sol_fet), "error_ode": nd_error(sol_ode)}


# ======================================================== what the chapter records
def record_weak_form(ch, check: dict[str, Any]) -> None:
    """Regression quantity ``symbolic_weak_form_recovers_eom`` and the ledger row of eqs 3.2-3.12 (an identity)."""
    ch.result("eqs 3.2-3.12", ours=check["ok"], key="symbolic_weak_form_recovers_eom", glue="fet_weak",
              computed="Lagrangian, Legendre transform, mixed weak form and its Euler-Lagrange equations with sympy",
              test="sympy simplification of (derived equation - equation of motion) is 0", holds=check["ok"],
              ours_text="weak form integrated by parts returns m q'' + c q' + k q + g - f = 0 and q' = p/m exactly")


def record_symbolic(ch, condensation: dict[str, Any], event_ok: bool, pade: dict[str, Any]) -> None:
    """Prose values of the symbolic checks of sections 5, 7 and 9 (condensation, event term, Padé)."""
    ch.glue("fet_cond_orders", ", ".join(f"{o}: {v}" for o, v in condensation["per_order"].items()))
    ch.glue("fet_cond_2dof", condensation["two_dof"])
    ch.glue("fet_event_ok", event_ok)
    ch.glue("fet_pade", pade["ok"])
    ch.glue("fet_unstable", pade["unstable_from"], ".3f")


def record_rates(ch, conv: dict[str, Any], ocr: dict[str, Any], condensation: dict[str, Any], event_ok: bool,
                 pade_ok: bool) -> None:
    """Regression records ``symbolic``, ``rates``, ``newton_iterations_fixed_mesh_periodic``; the ledger rows of
    eqs 3.13-3.29 and 3.30-3.43 (constructions) and the prose values."""
    from rattle.solvers.fet import FORMS
    from rattle.solvers.fet.symbolic import ORDERS

    rates, studies, newton = conv["rates"], conv["studies"], ocr["newton_iterations"]
    zero = condensation["per_order"]
    ch.add("symbolic", {"condensed_equals_primal": all(zero.values()) and condensation["two_dof"],
                        "event_term_identity": event_ok, "consistent_a12_passes_patch_test": ocr["patch_ok"],
                        "cg_stability_is_pade": pade_ok})
    ch.add("rates", {**rates, "condensed_boundary_momentum": ocr["condensed_rates"]})
    ch.add("newton_iterations_fixed_mesh_periodic", newton)
    ch.markdown("fet_ocr_table", ocr["table"])
    ch.markdown("fet_rates_table", conv["table"])
    linear_ok = all(abs(rates[c][f][str(o)] - 2 * o) < 0.2 for c in ("linear_ivp", "linear_periodic")
                    for f in FORMS for o in ORDERS)
    fixed_rate = max(rates["backlash_fixed"][f][str(o)] for f in FORMS for o in (2, 3))
    fixed_errors = [studies[("backlash_fixed", f, o)]["error"] for f in FORMS for o in (2, 3)]
    fixed_ok = all(np.all(np.diff(e) < 0) and e[-1] < 1e-5 for e in fixed_errors) and 1.5 < min(
        rates["backlash_fixed"][f][str(o)] for f in FORMS for o in (2, 3))
    join = ", ".join
    th_ivp = join(f"{rates['linear_ivp']['thesis'][str(o)]:.2f}" for o in ORDERS)
    cg_ivp = join(f"{rates['linear_ivp']['cg'][str(o)]:.2f}" for o in ORDERS)
    cg_al = join(f"{rates['backlash_aligned']['cg'][str(o)]:.2f}" for o in (2, 3, 4))
    ch.glue_many({"th_ivp": th_ivp, "cg_ivp": cg_ivp, "cg_al": cg_al}, None, "fet_")
    ch.glue("fet_fixed_rate", fixed_rate, ".1f")
    ch.glue_many({"newton_consistent": newton["consistent"], "newton_thesis": newton["thesis"]}, None, "fet_")
    ch.result("eqs 3.13-3.29", ours=float(np.mean([rates["linear_ivp"]["cg"][str(o)] / (2 * o) for o in ORDERS])),
              glue="fet_elements", fmt=".3f",
              computed="Lagrange elements k = 1..4 derived with sympy; condensation, assembly; IVP and periodic solves",
              test=("condensed - primal simplifies to 0; the consistent element passes the patch test; nodal order "
                    "within 0.2 of 2k for k = 1..4, IVP and periodic, both forms"),
              holds=all(zero.values()) and ocr["patch_ok"] and linear_ok,
              ours_text=(f"re-derived; condensed mixed = primal exactly; consistent A12 = +int N^T N' dt and reaction "
                         f"momentum; measured nodal orders k = 1..4: thesis form {th_ivp}, cG {cg_ivp} (IVP)"))
    ch.result("eqs 3.30-3.43", ours=fixed_rate, fmt=".1f", glue="fet_backlash",
              computed="backlash load and Jacobian integrated over contact sub-intervals located inside each element",
              test=("the piecewise-integrated fixed-mesh scheme converges monotonically (order > 1.5, final error "
                    "< 1e-5) and the Jacobian identity with the event-time term holds"),
              holds=fixed_ok and event_ok,
              ours_text=(f"fixed mesh as printed: converges, order {fixed_rate:.1f} at most for k = 2, 3; elements "
                         f"aligned on the switches restore 2k (cG k = 2, 3, 4: {cg_al}); eq 3.41 lacks the event-time "
                         f"term (Newton {newton['thesis']} vs {newton['consistent']} iterations)"))


def record_floquet(ch, linear: dict[str, Any], orbit: dict[str, Any], saltation: dict[str, float]) -> None:
    """Regression record ``floquet`` and the prose values of the periodic-orbit section."""
    n = orbit["numbers"]
    ch.add("floquet", {**linear, "rattle": n, "saltation_time_varying_k": saltation})
    ch.glue("fl_lin_err", max(v["multiplier_error"] for v in linear.values()), ".1e")
    ch.glue("fl_lin_det", max(v["det_rel_error"] for v in linear.values()), ".1e")
    ch.glue_many({"newton": n["newton_iterations"], "switches": n["switches"]}, None, "fl_")
    ch.glue("fl_mu", ", ".join(f"{x:.4f}" for x in n["multipliers_abs"]))
    ch.glue_many({k: n[k] for k in ("multiplier_error_vs_exact_fd", "liouville_rel_error", "march_minus_direct",
                                    "global_fixed_minus_shooting")}, ".1e", "fl_")
    ch.glue_many(saltation, ".1e", "fl_salt_")


def record_strategy(ch, s: dict[str, Any]) -> None:
    """Regression record ``strategy`` and the ledger row of §3.4."""
    ch.add("strategy", s)
    agree = (s["switches_fet"] == s["switches_ode"] == s["switches_exact"]
             and max(s["error_fet"], s["error_ode"]) < 1e-4)
    ch.glue_many({"fet": s["error_fet"], "ode": s["error_ode"]}, ".1e", "st_err_")
    ch.glue("st_switches", s["switches_exact"])
    ch.result("§3.4", ours=max(s["error_fet"], s["error_ode"]), fmt=".1e", glue="st_row",
              computed=("rattle SDOF of the speed-1 pair-2 case by a stiff ODE solver (Radau, event restarts) and "
                        "by FET"),
              test="same switch sequence and both within 1e-4 (nondimensional) of the exact solution", holds=agree,
              ours_text=(f"both paths available; {s['switches_exact']} switches in both; errors vs the exact solution "
                         f"{s['error_fet']:.1e} (FET) and {s['error_ode']:.1e} (Radau)"))


def record_summary(ch) -> str:
    """Glue ``fet_summary``: what the chapter finds, from the records ``symbolic_weak_form_recovers_eom``,
    ``symbolic``, ``rates``, ``newton_iterations_fixed_mesh_periodic`` and ``strategy`` already in ``ch``
    (Markdown for a ``{glue:md}`` directive under the page's title)."""
    from rattle.solvers.fet import FORMS
    from rattle.solvers.fet.symbolic import ORDERS

    n = ch.report.numbers
    sym, rates, newton, st = (n[k] for k in ("symbolic", "rates", "newton_iterations_fixed_mesh_periodic",
                                             "strategy"))
    linear = [rates[c][f][str(o)] / (2 * o) for c in ("linear_ivp", "linear_periodic") for f in FORMS for o in ORDERS]
    fixed = max(rates["backlash_fixed"][f][str(o)] for f in FORMS for o in (2, 3))
    aligned = min(rates["backlash_aligned"]["cg"][str(o)] / (2 * o) for o in (2, 3, 4))

    def verb(ok: bool, yes: str, no: str) -> str:
        return yes if ok else no

    text = ("**What this page finds.** Re-derived with sympy, the mixed weak form of Zhao (2002), §3.3 "
            + verb(n["symbolic_weak_form_recovers_eom"], "returns", "does not return")
            + " the equation of motion exactly, once the damaged readings of the scan are corrected (section 8). "
            "Condensing the momentum " + verb(sym["condensed_equals_primal"], "turns the mixed form exactly into",
                                              "does not turn the mixed form into")
            + " the primal form of Hamilton's law, so the locking argument that motivates the mixed form "
            f"(§3.3.2) does not arise here. On linear problems both the thesis form and cG(k) reach "
            f"{min(linear):.2f}–{max(linear):.2f} of the expected nodal order 2k (k = 1…{max(ORDERS)}); with "
            f"backlash the thesis's fixed mesh converges at only about order {fixed:.1f}, while elements aligned "
            f"on the contact switches keep at least {aligned:.2f} of 2k. The Jacobian of eq 3.41 lacks an "
            f"event-time term: Newton needs {newton['thesis']} iterations without it and {newton['consistent']} "
            f"with it. On the speed-1, pair-2 case of §3.4 the FET and a stiff ODE solver (Radau) follow the exact "
            f"solution to {st['error_fet']:.1e} and {st['error_ode']:.1e} with the same {st['switches_exact']} "
            "contact switches, as the thesis says both paths work; their cost is compared in "
            "`benchmarks/bench_fet.py`, not on this page.")
    ch.markdown("fet_summary", text)
    return text


# ======================================================== figures
def plot_shape_functions():
    """Lagrange shape functions of orders 1-4 on one element (eq 3.13)."""
    import matplotlib.pyplot as plt
    import sympy as sp

    from rattle.solvers.fet import symbolic as fs

    xi = sp.Symbol("xi", real=True)
    xx = np.linspace(0.0, 1.0, 201)
    fig, axes = plt.subplots(1, 4, figsize=(10, 2.6), sharey=True, layout="constrained")
    for ax, order in zip(axes, fs.ORDERS, strict=True):
        for j, nj in enumerate(fs.shape_functions(order)):
            ax.plot(xx, sp.lambdify(xi, nj, "numpy")(xx) * np.ones_like(xx), label=f"$N_{j}$")
        ax.set_title(f"k = {order}")
        ax.set_xlabel(r"$\xi = (t - t_i)/h$")
        ax.axhline(0.0, color="0.7", lw=0.8)
    axes[0].set_ylabel("shape function")
    return fig, axes


def plot_convergence(conv: dict[str, Any]):
    """Max nodal error against element length for the linear IVP, the periodic case and backlash (log-log)."""
    import matplotlib.pyplot as plt
    from matplotlib.ticker import LogLocator

    from rattle.solvers.fet.symbolic import ORDERS

    studies = conv["studies"]
    fig, axes = plt.subplots(1, 3, figsize=(11, 4.4), layout="constrained")
    for ax, case, title in zip(axes, ("linear_ivp", "linear_periodic", "backlash_aligned"),
                               ("linear IVP", "linear periodic", "backlash, aligned vs fixed"), strict=True):
        for form, ls in (("thesis", "-"), ("cg", "--")):
            for order in ORDERS:
                st = studies.get((case, form, order))
                if st is None:
                    continue
                ax.loglog(st["h"], st["error"], ls, marker="o", ms=3, color=f"C{order - 1}",
                          label=f"{form} k={order} ({st['rate']:.1f})")
        ax.set_title(title)
        ax.set_xlabel("element length h")
    for order in (2, 3):
        st = studies[("backlash_fixed", "thesis", order)]
        axes[2].loglog(st["h"], st["error"], ":", marker="s", ms=3, color=f"C{order + 4}",
                       label=f"thesis k={order}, fixed mesh ({st['rate']:.1f})")
    axes[0].set_ylabel("max nodal error (nondimensional)")
    for ax in axes:  # after the last loglog call, which resets the formatters: only decade labels
        ax.xaxis.set_major_locator(LogLocator(base=10.0, numticks=4))
        ax.xaxis.set_minor_formatter(plt.NullFormatter())
        ax.grid(True, which="major", lw=0.4)
        ax.grid(True, which="minor", lw=0.2, alpha=0.5)
        ax.legend(fontsize=6.5, ncol=2, loc="upper center", bbox_to_anchor=(0.5, -0.2), frameon=False)
    return fig, axes


def plot_energy(energy: dict[str, Any]):
    """Relative energy error per element of the undamped oscillator (log axis), every tenth element."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 3.4), layout="constrained")
    for (name, dev), col in zip(energy["histories"].items(), ("C0", "C1", "C2", "C3", "C4"), strict=True):
        steps = np.arange(dev.size)
        form, order = name.split("_k")
        ax.semilogy(steps[1::10], np.maximum(dev[1::10], 1e-17), color=col, lw=0.8, label=f"{form} k={order}")
    ax.set_xlabel("element")
    ax.set_ylabel(r"$|E/E_0 - 1|$")
    ax.legend(fontsize=7, ncol=2)
    return fig, ax


def plot_periodic_orbit(orbit: dict[str, Any]):
    """The rattle orbit over one period (impacts and separations marked), its phase portrait, and the distance of
    the march from rest to the directly computed orbit with the decay ``|mu|^n`` of the largest multiplier."""
    import matplotlib.pyplot as plt

    one, per, drift, mu = orbit["one_period"], orbit["orbit"], orbit["drift"], orbit["mu"]
    fig, axes = plt.subplots(1, 3, figsize=(11, 3.3), layout="constrained")
    axes[0].plot(one.t, one.y[:, 0], color="C0")
    for lvl in (1.0, -1.0):
        axes[0].axhline(lvl, color="0.5", ls="--", lw=0.8)
    for e in per.events:
        axes[0].plot(e.t, np.sign(e.side) * 1.0, "o" if e.entered else "x", color="C3", ms=4)
    axes[0].set_xlabel("t (nondimensional)")
    axes[0].set_ylabel("q / b")
    axes[0].set_title("periodic orbit (o impact, x separation)")
    axes[1].plot(one.y[:, 0], one.y[:, 1], color="C0")
    axes[1].axvspan(-1.0, 1.0, color="0.9")
    axes[1].set_xlabel("q / b")
    axes[1].set_ylabel("dq/dt")
    axes[1].set_title("phase portrait")
    n_per = np.arange(1, drift.size + 1)
    axes[2].semilogy(n_per, np.maximum(drift, 1e-16), marker=".", color="C2", label="march from rest")
    axes[2].semilogy(n_per, np.max(np.abs(mu)) ** n_per * drift[0] / np.max(np.abs(mu)), ":", color="0.4",
                     label=r"$|\mu|^n$")
    axes[2].set_xlabel("period")
    axes[2].set_ylabel("distance to the direct solution")
    axes[2].legend(fontsize=7)
    return fig, axes


def pade_check(orders) -> dict[str, Any]:
    """cG(k): the stability function equals the (k, k) Padé approximant of exp(z) for each order (``ok``); and the
    step ``omega h`` above which the thesis form with k = 1 is unstable (trace of its transfer matrix = -2)."""
    import sympy as sp

    from rattle.solvers.fet import symbolic as fs

    ok = all(sp.simplify(fs.cg_stability_function(o) - fs.pade_exp(o)) == 0 for o in orders)
    t1 = fs.hlva_transfer_matrix(1)
    limit = float(sp.nsolve(t1.trace() + 2, sp.Symbol("Omega", positive=True), 3.4))
    return {"ok": ok, "transfer_k1": t1, "unstable_from": limit}
