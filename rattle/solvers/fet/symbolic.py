"""Symbolic derivation of the finite element in time (FET) of Zhao (2002), §3.3, with sympy.

Governing equation (Zhao 2002, eq 3.2), ``n`` degrees of freedom:

.. math::

    M\\ddot q + C\\dot q + K q + g(t, q, \\dot q) = f(t).

The functions below rebuild every step of the chapter so that a notebook can display
them and a test can check them:

* Lagrangian, Legendre transform, Hamiltonian and non-conservative force
  (eqs 3.8-3.11): :func:`hamiltonian_quantities`;
* the mixed weak form of Hamilton's principle (eq 3.12) and the strong form it
  implies: :func:`mixed_weak_form`, :func:`strong_form`;
* Lagrange shape functions of order ``k`` on one element (eqs 3.13-3.15):
  :func:`shape_functions`;
* the element integrals and the mixed element matrices A11, A12, A21, A22
  (eqs 3.16-3.22, with the consistent signs, ``A12 = +∫NᵀṄ dt``):
  :func:`element_integrals`, :func:`mixed_element_matrices`;
* condensation of the momentum (eqs 3.23-3.26) and the proof that the condensed
  equal-order matrix *is* the primal (HLVA) matrix: :func:`condensed_matrix`,
  :func:`primal_matrix`, :func:`condensation_residual`;
* assembly over elements (eqs 3.27-3.29): :func:`assembled_matrix`;
* the backlash load and its Jacobian integrated over a contact sub-interval
  (eqs 3.30-3.43), including the event-time term the thesis omits:
  :func:`backlash_load`, :func:`backlash_event_term_check`;
* the continuous-Galerkin mixed form cG(k) (continuous P_k trial, discontinuous
  P_{k-1} test): :func:`cg_element_matrices`, :func:`cg_stability_function`.

Numbers for the solver come from the same expressions: :func:`reference_matrices`
turns the exact rational matrices of the unit element into float arrays (cached);
:func:`numeric_element_matrices` lambdifies the ``h``-dependent element matrices.
:mod:`rattle.solvers.fet` uses the former, and the tests compare both with the
symbolic matrices.

Notation: one element ``[t_i, t_i + h]`` with local coordinate ``ξ = (t - t_i)/h``
in ``[0, 1]``; ``N = [N_0 ... N_k]`` is the row of Lagrange polynomials on the
equispaced nodes ``ξ_j = j/k``; ``G = ∫NᵀN dt``, ``B = ∫NᵀṄ dt``,
``D = ∫ṄᵀṄ dt``.  Vectors of nodal values are ordered node by node (all DOFs
of node 0, then node 1, ...), as in eq 3.29, so a matrix acting on DOFs ``X``
and on time nodes ``Y`` is written ``Y ⊗ X``.

References
----------
Zhao, W. (2002), *Modeling and Analysis of Gear Rattle in Automotive
Transmissions*, PhD thesis, University of Maryland, §3.3 (eqs 3.2-3.43).
Borri, M., Mello, F., Atluri, S. N. (1990), Comput. Mech. 7:49-76.
Bailey, C. D. (1975), AIAA J. 13:1154-1157.
Hulme, B. L. (1972), Math. Comp. 26:415-426.
"""


from __future__ import annotations

from functools import cache
from typing import Any

import numpy as np

from rattle.errors import ParameterError

#: Element orders supported everywhere (polynomial degree of the trial functions).
ORDERS = (1, 2, 3, 4)


def _sp():
    import sympy

    return sympy


def check_order(order: Any, name: str = "order") -> int:
    """Return ``order`` as an int if it is one of :data:`ORDERS`, else raise :class:`ParameterError`."""
    if isinstance(order, bool) or not isinstance(order, int | np.integer) or int(order) not in ORDERS:
        raise ParameterError(name, order, "an integer element order in 1..4")
    return int(order)


# --------------------------------------------------------------------------- symbols
def _symbols():
    sp = _sp()
    t, h, xi = sp.symbols("t h xi", real=True)
    h = sp.Symbol("h", positive=True)
    m, c, k = sp.symbols("m c k", positive=True)
    return sp, t, h, xi, m, c, k


# ----------------------------------------------------------- 3.8-3.12 weak form
def hamiltonian_quantities() -> dict[str, Any]:
    """Lagrangian, momentum, Hamiltonian and non-conservative force (Zhao 2002, eqs 3.8-3.11), SDOF.

    Returns
    -------
    dict
        ``L``, ``p`` (= ∂L/∂q̇), ``H`` (= p q̇ − L expressed in p), ``Q`` (non-conservative
        force in terms of p), ``dH_dp``, ``dH_dq`` as sympy expressions in the symbols
        ``q, qdot, p, m, c, k`` and the functions ``f(t)``, ``g``.  ``legendre_check``
        is ``H - (p q̇ - L)`` at ``q̇ = p/m``, simplified (zero).
    """
    sp = _sp()
    q, qd, p = sp.symbols("q qdot p", real=True)
    m, c, k = sp.symbols("m c k", positive=True)
    t = sp.Symbol("t", real=True)
    f = sp.Function("f")(t)
    g = sp.Symbol("g", real=True)
    L = sp.Rational(1, 2) * m * qd**2 - sp.Rational(1, 2) * k * q**2
    p_of_qd = sp.diff(L, qd)
    qd_of_p = sp.solve(sp.Eq(p, p_of_qd), qd)[0]
    H = sp.expand((p * qd - L).subs(qd, qd_of_p))
    Q = f - g - c * qd_of_p
    return {
        "L": L,
        "p": p_of_qd,
        "qdot_of_p": qd_of_p,
        "H": H,
        "Q": Q,
        "dH_dp": sp.diff(H, p),
        "dH_dq": sp.diff(H, q),
        "legendre_check": sp.simplify(H - (sp.Rational(1, 2) * p**2 / m + sp.Rational(1, 2) * k * q**2)),
    }


def mixed_weak_form() -> dict[str, Any]:
    """Integrand and boundary term of the mixed weak form (Zhao 2002, eq 3.12, consistent reading), SDOF.

    .. math::

        \\int_{t_i}^{t_{i+1}} \\big[\\delta\\dot q\\,p + \\delta p\\,\\dot q - \\delta p\\,p/m
        - \\delta q\\,k q + \\delta q\\,(f - g - c\\,p/m)\\big]\\,dt
        = \\big[\\delta q\\,\\hat p\\big]_{t_i}^{t_{i+1}}

    Returns
    -------
    dict
        ``integrand`` (sympy expression in the functions q(t), p(t), δq(t), δp(t)),
        ``boundary`` (the right-hand side, with the independent boundary momentum
        ``p̂``) and the functions themselves (``q``, ``p``, ``dq``, ``dp``, ``f``).
    """
    sp = _sp()
    t = sp.Symbol("t", real=True)
    m, c = sp.symbols("m c", positive=True)
    g = sp.Symbol("g", real=True)
    q, p, dq, dp, f = (sp.Function(n)(t) for n in ("q", "p", "delta_q", "delta_p", "f"))
    hq = hamiltonian_quantities()
    H = hq["H"].subs({sp.Symbol("q", real=True): q, sp.Symbol("p", real=True): p})
    dH = sp.diff(H, p) * dp + sp.diff(H, q) * dq  # first variation of H (eq 3.11)
    Q = f - g - c * p / m
    integrand = sp.diff(dq, t) * p + dp * sp.diff(q, t) - dH + dq * Q
    ti, ti1 = sp.symbols("t_i t_i+1", real=True)
    ph0, ph1 = sp.symbols("phat_i phat_i+1", real=True)
    boundary = dq.subs(t, ti1) * ph1 - dq.subs(t, ti) * ph0
    return {"integrand": sp.expand(integrand), "boundary": boundary, "q": q, "p": p, "dq": dq, "dp": dp, "f": f,
            "t": t}


def strong_form() -> dict[str, Any]:
    """Euler-Lagrange equations implied by :func:`mixed_weak_form` (integration by parts of δq̇ p).

    Returns
    -------
    dict
        ``kinematic``: coefficient of δp (``q̇ − p/m``, must vanish);
        ``dynamic``: coefficient of δq (``−ṗ − k q − c p/m − g + f``, must vanish);
        ``natural_bc``: the boundary condition ``p(t_i^±) = p̂_i``;
        ``second_order``: the dynamic equation with ``p = m q̇`` substituted
        (``m q̈ + c q̇ + k q + g − f``).
    """
    sp = _sp()
    wf = mixed_weak_form()
    t, q, p, dq, dp = wf["t"], wf["q"], wf["p"], wf["dq"], wf["dp"]
    # ∫ δq̇ p = [δq p] − ∫ δq ṗ
    integrand = wf["integrand"].subs(sp.diff(dq, t) * p, 0) - dq * sp.diff(p, t)
    integrand = sp.expand(integrand)
    kin = sp.simplify(integrand.coeff(dp))
    dyn = sp.simplify(integrand.coeff(dq))
    m = sp.Symbol("m", positive=True)
    second = sp.expand(-dyn.subs(p, m * sp.diff(q, t)).doit())
    phat = sp.Symbol("phat_i", real=True)
    return {"kinematic": kin, "dynamic": dyn, "natural_bc": sp.Eq(p, phat), "second_order": second}


# ---------------------------------------------------- 3.13-3.15 shape functions
@cache
def _lagrange(order: int, n_nodes: int | None = None):
    """Lagrange polynomials in ξ on equispaced nodes (``n_nodes`` defaults to order + 1)."""
    sp = _sp()
    xi = sp.Symbol("xi", real=True)
    n = order + 1 if n_nodes is None else n_nodes
    if n == 1:
        return sp.Matrix([[sp.Integer(1)]]), xi
    nodes = [sp.Rational(j, n - 1) for j in range(n)]
    N = []
    for j, xj in enumerate(nodes):
        expr = sp.Integer(1)
        for m_, xm in enumerate(nodes):
            if m_ != j:
                expr *= (xi - xm) / (xj - xm)
        N.append(sp.expand(expr))
    return sp.Matrix([N]), xi


def shape_functions(order: int, in_time: bool = False):
    """Row of Lagrange shape functions ``N = [N_0 ... N_k]`` on one element (Zhao 2002, eq 3.13).

    Parameters
    ----------
    order : int
        Polynomial degree ``k`` in 1..4 (``k + 1`` equispaced nodes, both element ends included).
    in_time : bool, optional
        If True, return the functions of ``t`` on ``[t_i, t_i + h]`` instead of ``ξ`` on ``[0, 1]``.

    Returns
    -------
    sympy.Matrix, shape (1, k+1)

    Examples
    --------
    >>> shape_functions(1)
    Matrix([[1 - xi, xi]])
    """
    sp = _sp()
    order = check_order(order)
    N, xi = _lagrange(order)
    if not in_time:
        return N
    t, ti, h = sp.Symbol("t", real=True), sp.Symbol("t_i", real=True), sp.Symbol("h", positive=True)
    return N.subs(xi, (t - ti) / h)


def derivative_matrix(order: int):
    """Nodal derivative operator 𝔇 on the unit element: ``dN/dξ = N 𝔇`` exactly (ξ in [0, 1]).

    Returns
    -------
    sympy.Matrix, shape (k+1, k+1)
        Column ``m`` holds the values of ``dN_m/dξ`` at the nodes.  In time ``Ṅ = N 𝔇 / h``.
    """
    sp = _sp()
    order = check_order(order)
    N, xi = _lagrange(order)
    nodes = [sp.Rational(j, order) for j in range(order + 1)]
    dN = N.diff(xi)
    return sp.Matrix([[dN[m_].subs(xi, x) for m_ in range(order + 1)] for x in nodes])


def _int(expr, lo=0, hi=1):
    """Exact ∫_lo^hi expr dξ of a polynomial in ξ (coefficients may be symbolic), via sympy.Poly."""
    sp = _sp()
    xi = sp.Symbol("xi", real=True)
    P = sp.Poly(sp.expand(expr), xi).integrate()
    return sp.expand(P.as_expr().subs(xi, hi) - P.as_expr().subs(xi, lo))


def _integrate01(expr_matrix):
    return expr_matrix.applyfunc(_int)


def _zero(expr):
    """Exact simplification of a rational expression (cancel, then simplify if needed)."""
    sp = _sp()
    e = sp.cancel(sp.together(expr))
    return e if e == 0 else sp.simplify(e)


@cache
def element_integrals(order: int) -> dict[str, Any]:
    """Element integrals ``G = ∫NᵀN dt``, ``B = ∫NᵀṄ dt``, ``D = ∫ṄᵀṄ dt`` (exact, in ``h``).

    Zhao (2002), eqs 3.16-3.21; the matrices every FET element is made of.

    Returns
    -------
    dict of sympy.Matrix, each shape (k+1, k+1)
        ``G`` [s], ``B`` [-], ``D`` [1/s] as functions of the element length ``h``.

    Examples
    --------
    >>> element_integrals(1)["D"]
    Matrix([
    [ 1/h, -1/h],
    [-1/h,  1/h]])
    """
    sp = _sp()
    order = check_order(order)
    h = sp.Symbol("h", positive=True)
    N, xi = _lagrange(order)
    dN = N.diff(xi)  # dN/dξ; dN/dt = dN/dξ / h, dt = h dξ
    G1 = _integrate01(N.T * N)
    B1 = _integrate01(N.T * dN)
    D1 = _integrate01(dN.T * dN)
    return {"G": h * G1, "B": B1, "D": D1 / h}


# ------------------------------------------------ 3.16-3.26 mixed element matrices
def _p_basis(order: int, p_order: int | None):
    """Shape functions of the momentum field (order k, or k-1)."""
    if p_order is None or p_order == order:
        return _lagrange(order)
    if p_order != order - 1:
        raise ParameterError("p_order", p_order, f"{order} or {order - 1} (the order of q, or one less)")
    return _lagrange(order - 1, order)  # k equispaced nodes (a constant for k = 1)


def mixed_element_matrices(order: int, p_order: int | None = None, ocr_a12: bool = False) -> dict[str, Any]:
    """Mixed element matrices A11, A12, A21, A22 of the SDOF (Zhao 2002, eqs 3.18-3.21, consistent signs).

    From the weak form of :func:`mixed_weak_form` with ``q = N Q``, ``p = N̄ P``,
    ``δq = N δQ``, ``δp = N̄ δP``::

        A11 = -(1/m) ∫N̄ᵀN̄ dt      A12 = +∫N̄ᵀṄ dt
        A21 = ∫ṄᵀN̄ dt - (c/m) ∫NᵀN̄ dt     A22 = -k ∫NᵀN dt

    so that ``[A11 A12; A21 A22] [P; Q] + [0; G + P_f] = [0; B]`` (eq 3.20).

    Parameters
    ----------
    order : int
        Degree ``k`` of q (1..4).
    p_order : int, optional
        Degree of the momentum field: ``k`` (default, the thesis's equal order) or ``k - 1``.
    ocr_a12 : bool, optional
        Use the OCR reading of eq 3.21, ``A12 = -∫NᵀN dt`` (inconsistent; for the errata table).

    Returns
    -------
    dict of sympy.Matrix
        ``A11, A12, A21, A22`` in the symbols ``m, c, k, h``.

    Examples
    --------
    >>> mixed_element_matrices(1)["A12"]
    Matrix([
    [-1/2, 1/2],
    [-1/2, 1/2]])
    """
    sp = _sp()
    order = check_order(order)
    h = sp.Symbol("h", positive=True)
    m, c, k = sp.symbols("m c k", positive=True)
    N, xi = _lagrange(order)
    Nb, xi_b = _p_basis(order, p_order)
    Nb = Nb.subs(xi_b, xi)
    dN = N.diff(xi) / h
    A11 = -(h / m) * _integrate01(Nb.T * Nb)
    A12 = -h * _integrate01(Nb.T * N) if ocr_a12 else h * _integrate01(Nb.T * dN)
    A21 = h * _integrate01(dN.T * Nb) - (c / m) * h * _integrate01(N.T * Nb)
    A22 = -k * h * _integrate01(N.T * N)
    return {"A11": A11, "A12": A12, "A21": A21, "A22": A22}


def condensed_momentum(order: int, p_order: int | None = None):
    """Element momentum after condensation, ``P = -A11⁻¹ A12 Q`` (Zhao 2002, eq 3.24).

    Returns
    -------
    sympy.Matrix
        The matrix multiplying ``Q``; it equals ``m 𝔇 / h`` (nodal values of ``m q̇_h``),
        i.e. the condensed momentum is exactly ``m q̇_h``.
    """
    A = mixed_element_matrices(order, p_order)
    return (-A["A11"].inv() * A["A12"]).applyfunc(lambda e: _sp().factor(_sp().cancel(e)))


def condensed_matrix(order: int, p_order: int | None = None, ocr_a12: bool = False):
    """Condensed element matrix ``A_e = A22 - A21 A11⁻¹ A12`` (Zhao 2002, eq 3.25-3.26), SDOF."""
    sp = _sp()
    A = mixed_element_matrices(order, p_order, ocr_a12)
    return (A["A22"] - A["A21"] * A["A11"].inv() * A["A12"]).applyfunc(lambda e: sp.factor(sp.cancel(e)))


def primal_matrix(order: int):
    """Matrix of Hamilton's law of varying action (HLVA), ``m D - c B - k G`` (SDOF).

    From ``∫(δq̇ m q̇ - δq c q̇ - δq k q - δq g + δq f) dt = [δq p̂]``.
    """
    sp = _sp()
    m, c, k = sp.symbols("m c k", positive=True)
    ints = element_integrals(order)
    return m * ints["D"] - c * ints["B"] - k * ints["G"]


def condensation_residual(order: int, n_dof: int = 1, p_order: int | None = None):
    """``condensed - primal``, simplified; the zero matrix proves that the two forms coincide.

    Parameters
    ----------
    order : int
        Element order (1..4).
    n_dof : int, optional
        1 (symbols ``m, c, k``) or 2 (general symmetric 2x2 ``M, C, K``; keep ``order <= 2``
        for speed).  Nodal vectors are node-major (eq 3.29), so ``M ⊗ X`` is written
        ``kron(X, M)``.
    p_order : int, optional
        Degree of the momentum field (``order`` or ``order - 1``).

    Returns
    -------
    sympy.Matrix
        Zero matrix of shape ``(n (k+1), n (k+1))``.

    Examples
    --------
    >>> condensation_residual(2).is_zero_matrix
    True
    """
    sp = _sp()
    order = check_order(order)
    if n_dof == 1:
        return (condensed_matrix(order, p_order) - primal_matrix(order)).applyfunc(_zero)
    if n_dof != 2:
        raise ParameterError("n_dof", n_dof, "1 or 2")
    h = sp.Symbol("h", positive=True)

    def sym(name):
        a, b, d = sp.symbols(f"{name}11 {name}12 {name}22", real=True)
        return sp.Matrix([[a, b], [b, d]])

    M, C, K = sym("m"), sym("c"), sym("k")
    Minv = M.inv()
    N, xi = _lagrange(order)
    Nb, xi_b = _p_basis(order, p_order)
    Nb = Nb.subs(xi_b, xi)
    dN = N.diff(xi) / h
    Gbb = h * _integrate01(Nb.T * Nb)
    Bbn = h * _integrate01(Nb.T * dN)
    Bnb = h * _integrate01(dN.T * Nb)
    Gnb = h * _integrate01(N.T * Nb)
    ints = element_integrals(order)
    kron = sp.kronecker_product
    A11 = -kron(Gbb, Minv)
    A12 = kron(Bbn, sp.eye(2))
    A21 = kron(Bnb, sp.eye(2)) - kron(Gnb, C * Minv)
    A22 = -kron(ints["G"], K)
    cond = A22 - A21 * A11.inv() * A12
    primal = kron(ints["D"], M) - kron(ints["B"], C) - kron(ints["G"], K)
    return (cond - primal).applyfunc(_zero)


def condensation_identities(order: int) -> dict[str, Any]:
    """The two time-factor identities behind condensed = primal, each returned as a (zero) difference.

    ``G⁻¹ B - 𝔇/h`` (the L2 projection of Ṅ onto P_k is Ṅ itself) and
    ``Bᵀ G⁻¹ B - D``.  With the Kronecker rule ``(X⊗Y)(U⊗V) = XU⊗YV`` they prove
    the identity for any ``n``-DOF system with constant, invertible ``M``.
    """
    sp = _sp()
    ints = element_integrals(order)
    h = sp.Symbol("h", positive=True)
    Dm = derivative_matrix(order)
    Ginv = ints["G"].inv()
    return {
        "Ginv_B_minus_deriv": (Ginv * ints["B"] - Dm / h).applyfunc(_zero),
        "Bt_Ginv_B_minus_D": (ints["B"].T * Ginv * ints["B"] - ints["D"]).applyfunc(_zero),
    }


def ocr_a12_patch_test(order: int) -> dict[str, Any]:
    """Patch test of the OCR reading ``A12 = -∫NᵀN dt`` against the consistent ``+∫NᵀṄ dt``.

    Free particle (``c = k = 0``, ``f = g = 0``), exact motion ``q = t``, ``p = m``.  A
    consistent element reproduces it: ``A_e Q = B`` with ``B = (-m, 0, ..., 0, m)``.

    Returns
    -------
    dict
        ``consistent`` and ``ocr``: residual vectors ``A_e Q - B`` (sympy), the first
        zero, the second not; ``ocr_momentum``: the condensed momentum of the OCR form
        (``m`` times the *displacement* nodal values, dimensionally wrong).
    """
    sp = _sp()
    order = check_order(order)
    h, m = sp.Symbol("h", positive=True), sp.Symbol("m", positive=True)
    ti = sp.Symbol("t_i", real=True)
    Q = sp.Matrix([ti + h * sp.Rational(j, order) for j in range(order + 1)])
    Bv = sp.zeros(order + 1, 1)
    Bv[0], Bv[-1] = -m, m
    out = {}
    for name, ocr in (("consistent", False), ("ocr", True)):
        Ae = condensed_matrix(order, ocr_a12=ocr).subs({sp.Symbol("c", positive=True): 0,
                                                        sp.Symbol("k", positive=True): 0})
        out[name] = (Ae * Q - Bv).applyfunc(lambda e: sp.factor(sp.cancel(e)))
    A = mixed_element_matrices(order, ocr_a12=True)
    out["ocr_momentum"] = (-A["A11"].inv() * A["A12"]).applyfunc(sp.cancel)
    return out


# --------------------------------------------------------------- 3.27-3.29 assembly
def assembled_matrix(order: int, n_elements: int, periodic: bool = False):
    """Global matrix ``A = Σ_e L_eᵀ A_e L_e`` of the SDOF primal/condensed form (Zhao 2002, eqs 3.27-3.28).

    Parameters
    ----------
    order : int
        Element order (1..4).
    n_elements : int
        Number of equal elements (>= 1; use few for display).
    periodic : bool, optional
        Identify the last node with the first (periodic boundary conditions, the
        boundary momenta then cancel); otherwise the nodes run 0..n_elements*k.

    Returns
    -------
    sympy.Matrix
        Banded (with corner blocks when periodic) global matrix in ``m, c, k, h``.
    """
    sp = _sp()
    order = check_order(order)
    if not isinstance(n_elements, int) or n_elements < 1 or (periodic and n_elements * order < 2):
        raise ParameterError("n_elements", n_elements, "an integer >= 1 (>= 2 nodes when periodic)")
    Ae = primal_matrix(order)
    n_nodes = n_elements * order + (0 if periodic else 1)
    A = sp.zeros(n_nodes, n_nodes)
    for e in range(n_elements):
        idx = [(e * order + j) % n_nodes for j in range(order + 1)]
        for a, ia in enumerate(idx):
            for b_, ib in enumerate(idx):
                A[ia, ib] += Ae[a, b_]
    return A.applyfunc(sp.expand)


# ------------------------------------------------------- 3.30-3.43 backlash load
def backlash_load(order: int, side: int = 1) -> dict[str, Any]:
    """Backlash load ``G_j = -∫ Nᵀ g dt`` over one contact sub-interval and its Jacobian (eqs 3.33-3.41).

    In contact on ``side`` (+1 drive, ``q > b``; -1 coast, ``q < -b``),
    ``g = k_c (q - side·b) + c q̇`` with ``q = N Q``; the sub-interval is
    ``[ξ_a, ξ_b]`` of the element (ξ = (t - t_i)/h).  The damping term acts on ``Ṅ Q``
    (the OCR's ``∫NᵀcNq`` is read as ``∫Nᵀ c Ṅ Q``).

    Returns
    -------
    dict
        ``G``: load vector (sympy, in ``Q_0..Q_k, k_c, c, b, h, xi_a, xi_b``);
        ``J_fixed``: ``∂G/∂Q`` with the limits held fixed (corrected eq 3.41:
        ``-∫Nᵀ(k_c N + c Ṅ) dt``); ``Q``: the nodal symbols.
    """
    sp = _sp()
    order = check_order(order)
    if side not in (1, -1):
        raise ParameterError("side", side, "+1 (drive) or -1 (coast)")
    h = sp.Symbol("h", positive=True)
    kc, c, b = sp.symbols("k_c c b", positive=True)
    xa, xb = sp.symbols("xi_a xi_b", real=True)
    N, xi = _lagrange(order)
    Q = sp.Matrix(sp.symbols(f"Q0:{order + 1}", real=True))
    q = (N * Q)[0]
    qdot = sp.diff(q, xi) / h
    g = kc * (q - side * b) + c * qdot
    G = (-(N.T * g) * h).applyfunc(lambda e: _int(e, xa, xb))
    J_fixed = G.jacobian(Q)
    dN = N.diff(xi) / h
    J_thesis = (-(N.T * (kc * N + c * dN)) * h).applyfunc(lambda e: _int(e, xa, xb))
    return {"G": G, "J_fixed": J_fixed, "J_corrected_3_41": J_thesis, "Q": Q,
            "J_difference": (J_fixed - J_thesis).applyfunc(_zero)}


def backlash_event_term_check(order: int = 1, side: int = 1) -> dict[str, Any]:
    """The event-time term of the exact Jacobian when the contact-only damping makes the force jump.

    Take a contact sub-interval ``[ξ*, 1]`` that *starts* at the switch ``ξ*(Q)`` where
    ``q_h = side·b``.  Differentiating ``G(Q) = -∫_{ξ*}^{1} Nᵀ g dt`` with the moving limit
    gives the fixed-limit Jacobian plus ``-c N(ξ*)ᵀ N(ξ*)`` (``+c NᵀN`` when the contact
    *ends* at ``ξ*``).  The thesis's eq 3.41 keeps only the first part.

    Returns
    -------
    dict
        ``difference``: total derivative (chain rule through ξ*) minus
        (fixed-limit part + event term), simplified; zero.  ``event_term``: the term.
    """
    sp = _sp()
    order = check_order(order)
    bl = backlash_load(order, side)
    G, Q = bl["G"], bl["Q"]
    xa, xb = sp.symbols("xi_a xi_b", real=True)
    c = sp.Symbol("c", positive=True)
    N, xi = _lagrange(order)
    Gs = G.subs(xb, 1)
    # ξ*(Q) implicitly from q_h(ξ*) = side b:  dξ*/dQ = -N(ξ*) / (dq_h/dξ)(ξ*)
    qh = (N * Q)[0]
    dqh = sp.diff(qh, xi).subs(xi, xa)
    dxi_dQ = -N.subs(xi, xa) / dqh
    total = Gs.jacobian(Q) + Gs.diff(xa) * dxi_dQ
    event = -c * N.subs(xi, xa).T * N.subs(xi, xa)
    # on the switch, q_h(ξ*) = side b: eliminate b
    b = sp.Symbol("b", positive=True)
    diff = (total - Gs.jacobian(Q) - event).subs(b, side * qh.subs(xi, xa))
    return {"difference": diff.applyfunc(_zero), "event_term": event}


# --------------------------------------------------------------------- cG(k) form
@cache
def _legendre_tests(order: int):
    """Shifted Legendre polynomials ψ_j(ξ) = P_j(2ξ − 1), j = 0..k−1 (the discontinuous P_{k−1} tests)."""
    sp = _sp()
    xi = sp.Symbol("xi", real=True)
    return sp.Matrix([[sp.expand(sp.legendre(j, 2 * xi - 1)) for j in range(order)]]), xi


def cg_element_matrices(order: int) -> dict[str, Any]:
    """Element matrices of the continuous-Galerkin mixed form cG(k).

    Trial: ``q_h, p_h`` continuous P_k (the Lagrange ``N``); tests: discontinuous
    P_{k-1} (shifted Legendre ``ψ``).  Element equations (``v_h = M⁻¹ p_h``)::

        ∫ψᵀ(q̇_h - v_h) dt = 0,     ∫ψᵀ(M v̇_h + C v_h + K q_h + g - f) dt = 0

    i.e. ``Bc Q - Gc V = 0`` and ``Bc⊗M V + Gc⊗C V + Gc⊗K Q + ∫ψᵀ(g - f) = 0``.

    Returns
    -------
    dict of sympy.Matrix, each shape (k, k+1)
        ``Bc = ∫ψᵀṄ dt`` [-] and ``Gc = ∫ψᵀN dt`` [s]; ``psi`` the test row.
    """
    sp = _sp()
    order = check_order(order)
    h = sp.Symbol("h", positive=True)
    N, xi = _lagrange(order)
    psi, _ = _legendre_tests(order)
    return {"Bc": _integrate01(psi.T * N.diff(xi)), "Gc": h * _integrate01(psi.T * N), "psi": psi}


def cg_stability_function(order: int):
    """Stability function ``R(z)`` of cG(k) for ``y' = λ y`` (``z = λh``): ``y_h(t_i + h) = R(z) y_h(t_i)``.

    Equals the (k, k) Padé approximant of ``e^z`` (:func:`pade_exp`), hence A-stable
    and ``|R(iy)| = 1`` (no numerical damping of undamped oscillations).

    Examples
    --------
    >>> cg_stability_function(1)
    -(z + 2)/(z - 2)
    """
    sp = _sp()
    order = check_order(order)
    z = sp.Symbol("z")
    N, xi = _lagrange(order)
    psi, _ = _legendre_tests(order)
    Y = sp.Matrix(sp.symbols(f"Y0:{order + 1}"))
    yh = (N * Y)[0]
    eqs = [_int(psi[j] * (sp.diff(yh, xi) - z * yh)) for j in range(order)]
    sol = sp.solve([e.subs(Y[0], 1) for e in eqs], list(Y[1:]), dict=True)[0]
    return sp.factor(sp.simplify(sol[Y[order]]))


def pade_exp(order: int):
    """The (k, k) Padé approximant of ``e^z``: ``P(z)/P(-z)`` with the classical coefficients."""
    sp = _sp()
    z = sp.Symbol("z")
    k = order
    P = sum(sp.factorial(2 * k - j) * sp.factorial(k) / (sp.factorial(2 * k) * sp.factorial(j) * sp.factorial(k - j))
            * z**j for j in range(k + 1))
    return sp.factor(P / P.subs(z, -z))


def hlva_transfer_matrix(order: int):
    """One-element transfer matrix of the primal/HLVA form with reaction momentum, undamped SDOF.

    ``(q_{i+1}, p̂_{i+1}/(mω)) = T(Ω) (q_i, p̂_i/(mω))`` with ``Ω = ωh``; ``det T = 1``
    (symplectic), stable while ``|tr T| <= 2``.  For k = 1 ``tr T = 2(1 - Ω²/3)/(1 + Ω²/6)``
    (Newmark β = 1/6), unstable from ``Ω = √12``.

    Returns
    -------
    sympy.Matrix, shape (2, 2)
        In the symbol ``Omega``.
    """
    sp = _sp()
    order = check_order(order)
    Om = sp.Symbol("Omega", positive=True)
    ints = element_integrals(order)
    h = sp.Symbol("h", positive=True)
    # m = 1, ω = 1 after scaling: A = D - G, with h = Ω
    A = (ints["D"] - ints["G"]).subs(h, Om)
    k = order
    q0, p0 = sp.symbols("q0 p0")
    rows = A[:k, :]
    Qu = sp.Matrix(sp.symbols(f"Q1:{k + 1}"))
    Q = sp.Matrix([q0, *Qu])
    rhs = sp.zeros(k, 1)
    rhs[0] = -p0
    sol = sp.solve(list(rows * Q - rhs), list(Qu), dict=True)[0]
    Qs = Q.subs(sol)
    p1 = (A[k, :] * Qs)[0]
    q1 = Qs[k]
    T = sp.Matrix([[sp.diff(q1, q0), sp.diff(q1, p0)], [sp.diff(p1, q0), sp.diff(p1, p0)]])
    return T.applyfunc(lambda e: sp.factor(sp.cancel(e)))


# ------------------------------------------------------------- numbers for solvers
@cache
def reference_matrices(order: int) -> dict[str, np.ndarray]:
    """Float versions of the exact unit-element matrices (generated once with sympy, cached).

    Parameters
    ----------
    order : int
        Element order ``k`` (1..4).

    Returns
    -------
    dict of ndarray (read-only)
        ``G1 = ∫₀¹NᵀN dξ``, ``B1 = ∫₀¹NᵀN' dξ``, ``D1 = ∫₀¹N'ᵀN' dξ`` (each (k+1, k+1));
        ``Bc1 = ∫₀¹ψᵀN' dξ``, ``Gc1 = ∫₀¹ψᵀN dξ`` (each (k, k+1)); ``N_mono`` and ``psi_mono``
        (monomial coefficients: ``N(ξ) = [1, ξ, ..., ξ^k] @ N_mono``); ``deriv`` (𝔇);
        ``to_bernstein`` (Lagrange nodal values → Bernstein coefficients on [0, 1]);
        ``nodes``.  On an element of length ``h``: ``G = h G1``, ``B = B1``, ``D = D1/h``.

    Examples
    --------
    >>> reference_matrices(1)["G1"].tolist()
    [[0.3333333333333333, 0.16666666666666666], [0.16666666666666666, 0.3333333333333333]]
    """
    sp = _sp()
    order = check_order(order)
    N, xi = _lagrange(order)
    psi, _ = _legendre_tests(order)
    h = sp.Symbol("h", positive=True)
    ints = element_integrals(order)
    cg = cg_element_matrices(order)

    def mono(row, deg):
        return np.array([[float(sp.Poly(e, xi).coeff_monomial(xi**p)) for e in row] for p in range(deg + 1)])

    k = order
    # Bernstein: q(ξ) = Σ β_j C(k,j) ξ^j (1-ξ)^{k-j}; nodal values = Bmat β
    nodes = [sp.Rational(j, k) for j in range(k + 1)]
    Bmat = sp.Matrix([[sp.binomial(k, j) * x**j * (1 - x) ** (k - j) for j in range(k + 1)] for x in nodes])
    out = {
        "G1": np.array((ints["G"] / h).evalf(17).tolist(), dtype=float),
        "B1": np.array(ints["B"].evalf(17).tolist(), dtype=float),
        "D1": np.array((ints["D"] * h).evalf(17).tolist(), dtype=float),
        "Bc1": np.array(cg["Bc"].evalf(17).tolist(), dtype=float),
        "Gc1": np.array((cg["Gc"] / h).evalf(17).tolist(), dtype=float),
        "N_mono": mono(list(N), k),
        "psi_mono": mono(list(psi), k - 1) if k > 1 else np.ones((1, 1)),
        "deriv": np.array(derivative_matrix(k).evalf(17).tolist(), dtype=float),
        "to_bernstein": np.array(Bmat.inv().evalf(17).tolist(), dtype=float),
        "nodes": np.array([float(x) for x in nodes]),
    }
    for arr in out.values():
        arr.setflags(write=False)
    return out


@cache
def numeric_element_matrices(order: int):
    """Lambdified element matrices of length ``h``: ``f(h) -> {"G", "B", "D", "Bc", "Gc"}`` (float arrays).

    Generated once from :func:`element_integrals` and :func:`cg_element_matrices` with
    ``sympy.lambdify`` and cached.
    """
    sp = _sp()
    order = check_order(order)
    h = sp.Symbol("h", positive=True)
    ints = element_integrals(order)
    cg = cg_element_matrices(order)
    mats = {"G": ints["G"], "B": ints["B"], "D": ints["D"], "Bc": cg["Bc"], "Gc": cg["Gc"]}
    funcs = {name: sp.lambdify(h, M, modules="numpy") for name, M in mats.items()}
    shapes = {name: M.shape for name, M in mats.items()}

    def evaluate(hval: float) -> dict[str, np.ndarray]:
        return {name: np.broadcast_to(np.asarray(f(float(hval)), dtype=float), shapes[name]).copy()
                for name, f in funcs.items()}

    return evaluate

