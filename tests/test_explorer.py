"""Fast explorer of the speed-1, pair-2 rattle pair (rattle.analysis.explorer)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rattle.analysis.explorer import SLIDERS, build_explorer, explore, random_settings
from rattle.analysis.impacts import driven_gear_acceleration, impact_statistics
from rattle.analysis.modes import DOUBLE_SIDED, NO_IMPACT, SINGLE_SIDED
from rattle.errors import ParameterError
from rattle.models.pair import RattlePair
from rattle.simulation.baseline import simulate_baseline
from rattle.simulation.decoupled import decoupled_baseline, solve_decoupled
from rattle.viz.explorer import ExplorerView, explorer_widget


@pytest.fixture(scope="module")
def model():
    return build_explorer()


@pytest.fixture(scope="module")
def default(model):
    return explore(model)


def test_fast_path_drive_matches_a_long_baseline_simulation(model, default):
    """The harmonic driving-gear and flywheel accelerations equal the baseline's steady state.

    Rigid speed-1 baseline from the cruise operating point, 3 s (transient exp(-0.05*93*3) ~ 1e-6), compared
    over one period; tolerance 1e-4 of the amplitude (the response is linear while the clutch stays in K1).
    """
    d = model.driver
    T = default.period
    te = np.linspace(3.0, 3.0 + T, 601)
    sol = simulate_baseline(model.baseline, (0.0, te[-1]), t_eval=np.concatenate([[0.0], te]))
    drive = default.response.acceleration_drive(d.dof)
    assert drive.frequencies[0] == pytest.approx(38.8)
    a_sim = sol.extras["alpha"][1:, d.dof]
    assert np.max(np.abs(a_sim - drive(te))) < 1e-4 * drive.amplitudes[0]
    a_f = sol.extras["alpha"][1:, model.baseline.engine_dof]
    a_fh = default.response.acceleration(model.baseline.engine_dof, te)
    assert np.max(np.abs(a_f - a_fh)) < 1e-4 * np.max(np.abs(a_fh))
    # and the explorer's own samples of the driving acceleration are that drive
    np.testing.assert_allclose(default.alpha_driving, drive(default.t), rtol=1e-12, atol=1e-9)


def test_default_rattles_on_both_flanks(default):
    assert default.linear
    assert default.n_drive > 0 and default.n_coast > 0
    assert default.mode in (DOUBLE_SIDED, "irregular")
    assert default.e1 > 1.0  # impulsive gear acceleration against a smooth flywheel
    assert 1.0e-4 < np.max(np.abs(default.q)) < 2.0e-4  # bounded by the backlash plus a tooth deflection


def test_large_drag_stops_coast_impacts(model, default):
    """Drag holds the loose gear on its drive flank (Zhao 2002, §5.2): single-sided or no impacts, lower E1.

    In the thesis configuration 0.1 N·m still rattles on both flanks (as Fig 5.8 shows); 0.2 N·m does not.
    """
    heavy = explore(model, drag_torque=0.2)
    assert heavy.n_coast == 0
    assert heavy.mode in (SINGLE_SIDED, NO_IMPACT)
    assert heavy.e1 < default.e1
    assert np.all(heavy.q > 0.0)  # stays on the drive side of the gap


def test_no_excitation_no_rattle(model):
    res = explore(model, amplitude=0.0)
    assert res.impacts_per_period == 0 and res.e1 == 0.0 and res.mode == NO_IMPACT


def test_isolation_above_the_clutch_mode(model):
    """Above the clutch mode (498 rad/s without the vehicle) the driving-gear acceleration falls with frequency."""
    amps = [explore(model, frequency=w, n_periods=2, settle_periods=0, samples_per_period=256)
            .response.acceleration_drive(model.driver.dof).amplitudes[0] for w in (700.0, 1000.0, 1500.0)]
    assert amps[0] > amps[1] > amps[2]
    below = [explore(model, frequency=w, n_periods=2, settle_periods=0, samples_per_period=256)
             .response.acceleration_drive(model.driver.dof).amplitudes[0] for w in (38.8, 100.0, 200.0)]
    assert below[0] < below[1] < below[2]  # below it the chain follows the flywheel: a ~ τa/J, rising toward it


def test_backlash_and_damping_enter_the_pair(model):
    res = explore(model, backlash=50e-6, damping_ratio=0.2, n_periods=2)
    assert res.params["backlash"] == 50e-6 and res.params["damping_ratio"] == 0.2
    assert np.max(np.abs(res.q)) < 50e-6 + 2e-6  # the new gap bounds the motion


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"backlash": -1e-5}, "backlash"),
        ({"backlash": 0.0}, "backlash"),
        ({"damping_ratio": 1.2}, "damping_ratio"),
        ({"drag_torque": -0.1}, "drag_torque"),
        ({"frequency": 0.0}, "frequency"),
        ({"amplitude": float("nan")}, "amplitude"),
        ({"n_periods": 0}, "n_periods"),
    ],
)
def test_bad_explore_inputs(model, kwargs, name):
    with pytest.raises(ParameterError) as info:
        explore(model, **kwargs)
    assert info.value.name == name


def test_bad_model_choices():
    with pytest.raises(ParameterError) as info:
        build_explorer(speed=9)
    assert info.value.name == "speed"
    with pytest.raises(ParameterError) as info:
        build_explorer(speed=1, pair=1)
    assert info.value.name == "pair"
    with pytest.raises(ParameterError) as info:
        random_settings(0)
    assert info.value.name == "n"


def test_view_reuses_its_lines(default, model):
    view = ExplorerView()
    lines = (view.l_q, view.l_f, view.l_a)
    png = view.update(default)
    png2 = view.update(explore(model, drag_torque=0.1, n_periods=2))
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and png2[:8] == png[:8]
    assert (view.l_q, view.l_f, view.l_a) == lines
    assert view.axes[0].get_lines()[0] is view.l_q


def test_blitted_redraw_equals_a_full_draw(model):
    """The cached-band composition is pixel for pixel the figure drawn from scratch, and reuses its frames."""
    import io

    from PIL import Image

    view = ExplorerView()
    results = [explore(model, n_periods=2, samples_per_period=1024, **kw) for kw in random_settings(12, seed=5)]
    for res in results + results[:4]:  # the repeats must come from the cache
        composed = np.asarray(Image.open(io.BytesIO(view.update(res))))
        # a normal draw of the same state, nothing animated (curves under the legend, spines over the curves)
        reference = np.asarray(Image.open(io.BytesIO(view._render_png(full=True))))
        assert np.array_equal(composed, reference)
    assert view.frames_drawn < 3 * len(results)  # some bands were restored, not redrawn


def test_random_settings_in_range():
    for s in random_settings(20, seed=3):
        for name, (_label, lo, hi, _step, unit) in SLIDERS.items():
            assert lo * unit <= s[name] <= hi * unit + 1e-15


def test_widget_redraws_on_slider_change(model):
    box = explorer_widget(model, n_periods=2, samples_per_period=1024)
    assert set(box.sliders) == set(SLIDERS)
    first = box.last
    box.sliders["drag_torque"].value = 0.05
    assert box.last is not first and box.last.params["drag_torque"] == pytest.approx(0.05)
    assert box.children[1].value[:4] == b"\x89PNG"
    assert math.isfinite(box.last.e1)


def test_explore_is_the_pipelines_harmonic_route(model, default):
    """``explore`` is the decoupled pipeline's harmonic drive + exact SDOF, sample for sample.

    At the default setting it is :func:`solve_decoupled` with the harmonic drive and nothing changed; at
    any other it is stage 1 with that engine harmonic and stage 2 with that rattle pair.  The impact
    counts are :func:`impact_statistics` of the same events over the window.
    """
    p = model.pair
    r = solve_decoupled(model.baseline, (0.0, float(default.t[-1])), (p,), "harmonic", "exact",
                        t_eval=default.t)[p]
    np.testing.assert_array_equal(default.q, r.solution.y[:, 0])
    np.testing.assert_array_equal(default.dq, r.solution.y[:, 1])
    np.testing.assert_array_equal(default.force, r.force)
    np.testing.assert_array_equal(default.alpha_driving, r.solution.extras["driving_acceleration"])
    kw = {"drag_torque": 0.02, "backlash": 1.0e-4, "amplitude": 30.0, "frequency": 50.0, "damping_ratio": 0.1}
    res = explore(model, **kw, settle_periods=1, n_periods=2, samples_per_period=1024)
    stage = decoupled_baseline(model.baseline, (0.0, float(res.t[-1])), "harmonic", amplitudes=[30.0],
                               frequencies=[50.0], phases=[0.0])
    d = model.driver
    rp = RattlePair(d.driven_inertia, d.rb_driving, d.rb_driven, d.stiffness, 1.0e-4, damping_ratio=0.1,
                    drag_torque=0.02)
    r2 = stage.solve_pair(p, "exact", (0.0, 0.0), res.t, rattle_pair=rp)
    np.testing.assert_array_equal(res.q, r2.solution.y[:, 0])
    _, a_g = driven_gear_acceleration(r2.solution, r2.solution.extras["driving_acceleration"],
                                      r_driving=d.rb_driving, r_driven=d.rb_driven, q_ddot=r2.relative_acceleration)
    np.testing.assert_array_equal(res.alpha_driven, a_g)
    st = impact_statistics(r2.solution, t_span=(float(res.t[0]), float(res.t[-1])))
    assert (res.n_drive, res.n_coast, res.impacts_per_period) == (st.drive.n, st.coast.n, st.n_impacts / 2)
    assert res.pipeline.rattle_pair == rp and res.pipeline.solution.solver == "exact"


# ------------------------------------------------------------------ axis limits that do not jump or clip
def test_nice_ceil_is_the_smallest_round_number_above():
    from rattle.viz.explorer import nice_ceil

    for x in (1e-3, 0.7, 1.0, 3.1, 47.0, 430.0, 2600.0):
        c = nice_ceil(x)
        assert c >= x
        mantissa = c / 10.0 ** np.floor(np.log10(c))
        assert any(np.isclose(mantissa, m) for m in (1.0, 2.0, 2.5, 5.0))
        smaller = [m * 10.0 ** k for m in (1.0, 2.0, 2.5, 5.0) for k in range(-4, 5)]
        assert not any(x <= s < c * (1 - 1e-9) for s in smaller)


def test_sticky_limits_keep_fitting_data_and_grow_or_shrink_when_they_must():
    from rattle.viz.explorer import sticky_limits

    first = sticky_limits(None, -30.0, 410.0)
    assert first[0] <= -30.0 and first[1] >= 410.0
    assert sticky_limits(first, -20.0, 380.0) == first  # a small change keeps the scale
    grown = sticky_limits(first, -20.0, 900.0)
    assert grown[1] >= 900.0  # never clips
    shrunk = sticky_limits(grown, -2.0, 40.0)
    assert shrunk[1] < grown[1] / 3 and shrunk[1] >= 40.0  # a tiny curve is not lost in a huge axis
    sym = sticky_limits(None, -0.2, 0.5, symmetric=True, minimum=1.3)
    assert sym[0] == -sym[1] and sym[1] >= 1.3


def test_view_limits_are_stable_and_never_clip(model):
    view = ExplorerView()
    settings = [{"drag_torque": d} for d in (0.0, 0.002, 0.004, 0.006)] + random_settings(6, seed=5)
    q_limits = []
    for kw in settings:
        res = explore(model, **kw, n_periods=2, samples_per_period=1024)
        view.update(res)
        data = (res.q / res.params["backlash"], res.force, np.concatenate([res.alpha_driven, res.alpha_driving]))
        for ax, y in zip(view.axes, data, strict=True):
            lo, hi = ax.get_ylim()
            assert lo <= np.min(y) and np.max(y) <= hi  # never clips
        q_limits.append(view.axes[0].get_ylim())
    assert len(set(q_limits[:4])) == 1  # small drag changes do not rescale the displacement axis


def test_engine_torque_explorer_axis_is_fixed_and_gallery_fits_it():
    import matplotlib.pyplot as plt

    from rattle.viz.explorer import TORQUE_SLIDERS, engine_torque_explorer, engine_torque_gallery, torque_limits

    lo, hi = torque_limits()
    (_, m_lo, m_hi, _), (_, _, a_hi, _) = TORQUE_SLIDERS["mean"], TORQUE_SLIDERS["amplitude"]
    assert lo <= m_lo - a_hi and hi >= m_hi + a_hi  # every slider setting fits the fixed axis
    fig, axes = engine_torque_gallery()
    assert axes[0].get_ylim() == (lo, hi) and axes[1].get_ylim() == (lo, hi)
    for ax in axes:
        for line in ax.get_lines():
            y = line.get_ydata()
            assert lo <= y.min() and y.max() <= hi
    plt.close(fig)
    with pytest.raises(ParameterError) as info:
        engine_torque_gallery(means=(500.0,))
    assert info.value.name == "mean"
    w = engine_torque_explorer()
    assert {c.description for c in w.children[:2]} == {v[0] for v in TORQUE_SLIDERS.values()}
    plt.close("all")
