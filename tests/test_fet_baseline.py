"""FET on the multi-DOF baseline: the linearised speed-1 baseline marched by cG(3) against the nonlinear ODE path.

At the thesis's operating point the clutch damper stays on its drive stage K1 (wind-up 9.5-15.8 deg, beta1 =
3 deg), so the baseline is exactly linear about the static operating point: the FET solution of
``M x'' + C x' + K_lin x = (tau(t) - tau_m) e_engine`` must equal the deviation of the nonlinear baseline
(``rattle.simulate_baseline``, Radau at rtol 1e-11) from the steadily rotating operating point.
"""

import numpy as np

from rattle import build_baseline, load_transmission, simulate_baseline
from rattle.solvers.fet.solve import solve_fet
from rattle.solvers.fet.systems import LinearSystem


def test_fet_linear_baseline_matches_nonlinear_ode():
    model = build_baseline(load_transmission(), 1, shafts="rigid")
    n, horizon = model.n_dof, 0.3
    t = np.linspace(0.0, horizon, 601)
    ode = simulate_baseline(model, (0.0, horizon), t_eval=t, method="Radau", rtol=1e-11, atol=1e-13)
    windup = ode.y[:, model.engine_dof] - ode.y[:, model.hub_dof]
    assert windup.min() > model.clutch.beta1, "premise: the clutch stays on its linear drive stage"
    v0 = model.initial_state()[n:]  # the configured start: at rest (thesis) or in steady cruise
    deviation = ode.y[:, :n] - model.theta_static - t[:, None] * v0[None, :]

    tau = model.engine_torque
    e = np.zeros(n)
    e[model.engine_dof] = 1.0
    system = LinearSystem(model.M, model.C, model.K_linear, forcing=lambda tt: np.outer(tau.torque(tt) - tau.mean, e))
    fet = solve_fet(system, (0.0, horizon), np.zeros(2 * n), form="cg", order=3, n_elements=600)
    assert np.allclose(fet.t, t)
    assert np.abs(deviation).max() > 0.1  # the response is not trivially small [rad]
    np.testing.assert_allclose(fet.y[:, :n], deviation, rtol=0, atol=1e-8)
