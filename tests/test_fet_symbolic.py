"""Symbolic FET derivation (rattle.solvers.fet.symbolic): every identity must simplify to exact zero."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from rattle.errors import ParameterError
from rattle.solvers.fet import symbolic as fs

m, c, k = sp.symbols("m c k", positive=True)
h = sp.Symbol("h", positive=True)


def _is_zero(M) -> bool:
    return all(sp.simplify(e) == 0 for e in M)


def test_legendre_transform_and_hamiltonian():
    hq = fs.hamiltonian_quantities()
    q, p = sp.symbols("q p", real=True)
    assert sp.simplify(hq["H"] - (p**2 / (2 * m) + k * q**2 / 2)) == 0
    assert hq["legendre_check"] == 0
    assert sp.simplify(hq["p"] - m * sp.Symbol("qdot", real=True)) == 0


def test_weak_form_gives_the_equation_of_motion():
    sf = fs.strong_form()
    t = sp.Symbol("t", real=True)
    q, p, f = sp.Function("q")(t), sp.Function("p")(t), sp.Function("f")(t)
    g = sp.Symbol("g", real=True)
    assert sp.simplify(sf["kinematic"] - (sp.diff(q, t) - p / m)) == 0
    assert sp.simplify(sf["second_order"] - (m * sp.diff(q, t, 2) + c * sp.diff(q, t) + k * q + g - f)) == 0


@pytest.mark.parametrize("order", [1, 2, 3, 4])
def test_shape_functions_are_a_lagrange_basis(order):
    N = fs.shape_functions(order)
    xi = sp.Symbol("xi", real=True)
    nodes = [sp.Rational(j, order) for j in range(order + 1)]
    V = sp.Matrix([[N[j].subs(xi, x) for j in range(order + 1)] for x in nodes])
    assert V == sp.eye(order + 1)
    assert sp.expand(sum(N)) == 1  # partition of unity


@pytest.mark.parametrize("order", [1, 2, 3, 4])
def test_condensed_mixed_equals_primal_exactly(order):
    assert _is_zero(fs.condensation_residual(order))


@pytest.mark.parametrize("order", [2, 3, 4])
def test_condensed_mixed_with_lower_order_momentum_equals_primal(order):
    assert _is_zero(fs.condensation_residual(order, p_order=order - 1))


def test_condensed_equals_primal_two_dof_general_matrices():
    R = fs.condensation_residual(1, n_dof=2)
    assert R.shape == (4, 4) and _is_zero(R)


@pytest.mark.parametrize("order", [1, 2, 3])
def test_condensed_momentum_is_mass_times_nodal_derivative(order):
    P = fs.condensed_momentum(order)
    assert _is_zero(P - m * fs.derivative_matrix(order) / h)
    ids = fs.condensation_identities(order)
    assert _is_zero(ids["Ginv_B_minus_deriv"]) and _is_zero(ids["Bt_Ginv_B_minus_D"])


def test_element_integrals_k1_closed_form():
    ints = fs.element_integrals(1)
    assert ints["G"] == h * sp.Matrix([[sp.Rational(1, 3), sp.Rational(1, 6)], [sp.Rational(1, 6), sp.Rational(1, 3)]])
    assert ints["B"] == sp.Matrix([[-sp.Rational(1, 2), sp.Rational(1, 2)], [-sp.Rational(1, 2), sp.Rational(1, 2)]])
    assert ints["D"] == sp.Matrix([[1, -1], [-1, 1]]) / h


def test_consistent_a12_passes_patch_test_and_ocr_reading_fails():
    out = fs.ocr_a12_patch_test(2)
    assert _is_zero(out["consistent"])
    assert not _is_zero(out["ocr"])


def test_assembled_periodic_matrix_annihilates_rigid_motion():
    A = fs.assembled_matrix(2, 3, periodic=True).subs({c: 0, k: 0})
    ones = sp.ones(A.shape[0], 1)
    assert _is_zero(A * ones)
    assert A.shape == (6, 6) and A == A.T


@pytest.mark.parametrize("order", [1, 2])
def test_backlash_jacobian_event_term(order):
    bl = fs.backlash_load(order, side=1)
    assert _is_zero(bl["J_difference"])  # fixed-limit derivative = corrected eq 3.41
    chk = fs.backlash_event_term_check(order, side=1)
    assert _is_zero(chk["difference"])
    assert not _is_zero(chk["event_term"])


@pytest.mark.parametrize("order", [1, 2, 3, 4])
def test_cg_stability_function_is_pade(order):
    assert sp.simplify(fs.cg_stability_function(order) - fs.pade_exp(order)) == 0


def test_hlva_k1_is_newmark_beta_one_sixth():
    T = fs.hlva_transfer_matrix(1)
    Om = sp.Symbol("Omega", positive=True)
    assert sp.simplify(T.det() - 1) == 0
    assert sp.simplify(T.trace() - 2 * (1 - Om**2 / 3) / (1 + Om**2 / 6)) == 0
    # stability limit |tr T| = 2 at Omega = sqrt(12)
    assert sp.simplify(T.trace().subs(Om, sp.sqrt(12)) + 2) == 0


@pytest.mark.parametrize("order", [1, 2, 3, 4])
def test_numeric_matrices_equal_symbolic(order):
    hv = 0.37
    ints = fs.element_integrals(order)
    cg = fs.cg_element_matrices(order)
    ref = fs.reference_matrices(order)
    num = fs.numeric_element_matrices(order)(hv)
    for name, S in (("G", ints["G"]), ("B", ints["B"]), ("D", ints["D"]), ("Bc", cg["Bc"]), ("Gc", cg["Gc"])):
        exact = np.array(S.subs(h, sp.Rational(37, 100)).evalf(30).tolist(), dtype=float)
        np.testing.assert_allclose(num[name], exact, rtol=1e-14, atol=1e-14 * np.abs(exact).max())
    np.testing.assert_allclose(ref["G1"] * hv, num["G"], rtol=1e-14, atol=1e-16)


def test_bad_order_raises_parameter_error():
    for bad in (0, 5, 2.5, True, "2"):
        with pytest.raises(ParameterError):
            fs.shape_functions(bad)
    with pytest.raises(ParameterError):
        fs.reference_matrices(7)
