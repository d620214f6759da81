"""The simulator against solve_ivp, exact linear algebra and itself."""
import numpy as np
import pytest
import scipy.linalg
from hypothesis import given, settings
from hypothesis import strategies as st
from reference import reference_theta3

from antisway import PointMassCrane, SlenderPayloadCrane
from antisway.simulation import metrics
from antisway.motion import AccelCommand, TrapezoidalMove, shape
from antisway.shapers import multimode, zvd
from antisway.simulation.simulate import simulate

# the paper's Table 2: (l, lp, D, T); ramp time T/5 (the paper does not state it)
CONDITIONS = [(3, 3, 2, 3), (3, 3, 2, 6), (3, 3, 9, 3), (3, 3, 9, 6),
              (10, 3, 2, 3), (10, 3, 2, 6), (10, 3, 9, 3), (10, 3, 9, 6)]


def condition_move(D, T):
    return TrapezoidalMove(D, T, T / 5)


@pytest.mark.parametrize("l, lp, D, T", CONDITIONS)
def test_nonlinear_matches_tight_dop853_on_paper_conditions(l, lp, D, T):
    crane = SlenderPayloadCrane(l, lp)
    for cmd in (condition_move(D, T).command(),
                shape(condition_move(D, T), multimode("zvd", crane.natural_frequencies(), 0.2))):
        r = simulate(crane, cmd, 40.0)
        ref = reference_theta3(crane, cmd, r.time)
        assert np.max(np.abs(r.theta3 - ref)) < 1e-8


def test_nonlinear_matches_dop853_on_random_grid_configurations():
    rng = np.random.default_rng(11)
    l = rng.uniform(1, 35, 5)
    lp = rng.uniform(0.5, 20, 5)
    crane = SlenderPayloadCrane(l, lp)
    _, B = crane.linear_system()  # state just after a unit impulse of trolley acceleration
    move = condition_move(2.0, 3.0).command()
    r_imp = simulate(crane, AccelCommand.zero(), 40.0, initial_state=B)
    r_move = simulate(crane, move, 40.0)
    for i in range(l.size):
        one = SlenderPayloadCrane(l[i], lp[i])
        ref = reference_theta3(one, AccelCommand.zero(40.0), r_imp.time, y0=B[i])
        assert np.max(np.abs(r_imp.theta3[i] - ref)) < 1e-8
        ref = reference_theta3(one, move, r_move.time)
        assert np.max(np.abs(r_move.theta3[i] - ref)) < 1e-8


def test_linear_path_equals_matrix_exponential():
    crane = SlenderPayloadCrane(7.0, 2.5)
    A, B = crane.linear_system()
    cmd = shape(condition_move(3.0, 4.0), zvd(1.3, 0.1))
    r = simulate(crane, cmd, 15.0, dt=0.05, model="linear")
    # exact discretisation of the piecewise-constant input, stepped segment by segment
    M = np.zeros((5, 5))
    M[:4, :4], M[:4, 4] = A, B
    bp = list(cmd.breakpoints) + [15.0]
    for t_check in (2.0, 5.55, 9.0, 14.95):
        x = np.zeros(4)
        for a, b in zip(bp[:-1], bp[1:]):
            if a >= t_check:
                break
            b = min(b, t_check)
            u = cmd.segment_values(np.array([a]))[0][0] if a < cmd.end_time else 0.0
            x = (scipy.linalg.expm(M * (b - a)) @ np.append(x, u))[:4]
        k = int(round(t_check / 0.05))
        assert r.theta1[k] == pytest.approx(x[0], abs=1e-11)
        assert r.theta2[k] == pytest.approx(x[1], abs=1e-11)


@settings(max_examples=25, deadline=None)
@given(st.floats(1.0, 35.0), st.floats(0.5, 20.0), st.floats(0.5, 10.0), st.floats(2.0, 8.0),
       st.floats(0.0, 0.3))
def test_dual_zvd_cancels_the_linear_model_exactly(l, lp, D, T, zeta):
    crane = SlenderPayloadCrane(l, lp)
    s = multimode("zvd", crane.natural_frequencies(), 0.0, prune_tol=None)
    cmd = shape(condition_move(D, T), s)
    r = simulate(crane, cmd, cmd.end_time + 30.0, model="linear")
    after = r.time >= cmd.end_time
    assert np.max(np.abs(r.theta3[after])) < 1e-9


@pytest.mark.parametrize("l, lp, D, T", CONDITIONS)
def test_dual_zvd_on_the_nonlinear_model_is_small_but_not_zero(l, lp, D, T):
    crane = SlenderPayloadCrane(l, lp)
    s = multimode("zvd", crane.natural_frequencies(), 0.0, prune_tol=None)
    cmd = shape(condition_move(D, T), s)
    r = simulate(crane, cmd, cmd.end_time + 30.0)
    after = r.time >= cmd.end_time
    residual = np.max(np.abs(r.theta3[after]))
    peak = np.max(np.abs(r.theta3))
    # what is left is the nonlinearity, of order peak^3: on these conditions between
    # 0.09 and 0.31 peak^3 (largest 1.8e-4 rad, for 9 m in 3 s on the 3 m rope) ...
    assert residual <= 0.5 * peak**3
    # ... and it is really there: above both 0.02 peak^3 and the integrator's ~3e-9 rad
    assert residual > max(0.02 * peak**3, 1e-8)


def test_linear_and_nonlinear_agree_to_third_order_for_small_moves():
    crane = SlenderPayloadCrane(5.0, 2.0)
    diffs = []
    for eps in (0.02, 0.01):
        cmd = condition_move(eps, 3.0).command()
        nl = simulate(crane, cmd, 20.0)
        li = simulate(crane, cmd, 20.0, model="linear")
        diffs.append(np.max(np.abs(nl.theta3 - li.theta3)))
    assert 6.0 < diffs[0] / diffs[1] < 10.0  # halving the move divides the gap by ~8


def test_point_mass_paths_agree_for_small_swing():
    crane = PointMassCrane(np.array([2.0, 8.0]))
    cmd = condition_move(0.05, 3.0).command()
    nl = simulate(crane, cmd, 20.0)
    li = simulate(crane, cmd, 20.0, model="linear")
    np.testing.assert_allclose(nl.theta3, li.theta3, atol=1e-6)
    ref = reference_theta3(PointMassCrane(8.0), cmd, nl.time)
    assert np.max(np.abs(nl.theta3[1] - ref)) < 1e-10


def test_batch_equals_individual_runs():
    l = np.array([3.0, 10.0, 25.0])
    crane = SlenderPayloadCrane(l, 3.0)
    cmds = [condition_move(2.0, 3.0).command(), condition_move(9.0, 6.0).command(),
            shape(condition_move(9.0, 3.0), zvd(1.0))]
    batch = simulate(crane, cmds, 30.0)
    assert batch.theta3.shape == (3, 3001)
    for i in range(3):
        one = simulate(SlenderPayloadCrane(l[i], 3.0), cmds[i], 30.0)
        # each run may take a different step in the batch: compare at the accuracy bound
        np.testing.assert_allclose(batch.theta3[i], one.theta3, atol=2e-9)
        np.testing.assert_allclose(batch.position[i], one.position, atol=1e-12)


def test_trolley_signals_and_final_position():
    crane = SlenderPayloadCrane(3.0, 3.0)
    cmd = shape(condition_move(9.0, 3.0), multimode("zvd", crane.natural_frequencies(), 0.2))
    r = simulate(crane, cmd, 20.0)
    assert r.position[-1] == pytest.approx(9.0, abs=1e-12)
    assert abs(r.velocity[-1]) < 1e-12
    assert r.command_end == pytest.approx(cmd.end_time)


def test_plot_and_pandas(tmp_path):
    crane = SlenderPayloadCrane(3.0, 3.0)
    r = simulate(crane, condition_move(2.0, 3.0), 10.0)
    r.plot(tmp_path / "r.png")
    assert (tmp_path / "r.png").read_bytes()[:4] == b"\x89PNG"
    pd = pytest.importorskip("pandas")
    df = r.to_pandas()
    assert isinstance(df, pd.DataFrame) and len(df) == r.time.size
    np.testing.assert_array_equal(df.index, r.time)
    assert df.index.name == "time_s"
    np.testing.assert_allclose(df["theta3"], r.theta3)
    np.testing.assert_allclose(df["angle_1"], r.angles[1])
    np.testing.assert_allclose(df["position"], r.position)
    # a batch: one block of columns per run; one run picked out is that run's frame
    batch = simulate(crane.scaled(np.array([0.9, 1.1])), condition_move(2.0, 3.0), 10.0)
    wide = batch.to_pandas()
    assert wide.columns.names == ["run", "quantity"]
    np.testing.assert_allclose(wide[(1, "theta3")], batch.theta3[1])
    np.testing.assert_allclose(batch.to_pandas(run=1)["theta1"], batch.theta1[1])
    with pytest.raises(ValueError, match="run must index"):
        batch.to_pandas(run=(1, 0))


@pytest.mark.parametrize("kwargs, match", [
    (dict(t_end=2.0), "t_end"),
    (dict(t_end=10.0, dt=0.0), "dt"),
    (dict(t_end=10.0, dt=-0.01), "dt"),
    (dict(t_end=10.0, model="exact"), "model"),
])
def test_bad_simulation_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        simulate(SlenderPayloadCrane(3.0, 3.0), condition_move(2.0, 3.0), **kwargs)


def _lane_runs():
    from antisway.motion import TrapezoidalMove, shape
    from antisway.plants import build_plant
    from antisway.shapers import multimode

    runs = []
    for l, family in ((4.0, "zv"), (9.0, "zvd"), (17.0, "ei")):
        c = build_plant("slender", l, length=3.0, mass=2000.0, hook_mass=300.0)
        cmd = shape(TrapezoidalMove.from_limits(6.0, 1.0, 0.4),
                    multimode(family, c.natural_frequencies(), vtol=0.05))
        runs.append((c, cmd, cmd.end_time + 20.0))
        runs.append((c.scaled(np.array([0.9, 1.05, 1.1]), np.array([1.1, 0.9, 1.0])), cmd,
                     cmd.end_time + 20.0))
    return runs


def test_a_batched_lane_is_the_crane_simulated_alone_bit_for_bit():
    from antisway.simulation.simulate import simulate_lanes

    runs = _lane_runs()
    batched = simulate_lanes(runs)
    for k in (1, 4, 5):  # and in a batch of a different make-up
        again = simulate_lanes([runs[k], runs[0]])[0]
        assert np.array_equal(again.angles, batched[k].angles)
    for (crane, cmd, t_end), r in zip(runs, batched):
        alone = simulate(crane, cmd, t_end)
        assert np.array_equal(alone.angles, r.angles) and np.array_equal(alone.theta3, r.theta3)
    bad = simulate_lanes([(runs[0][0], runs[0][1], 1.0)])[0]
    assert isinstance(bad, ValueError) and "t_end" in str(bad)


def test_scores_in_the_kernel_are_the_metrics_of_the_simulation():
    from antisway.simulation.simulate import simulate_scores

    runs = _lane_runs()
    scored = simulate_scores(runs, 20.0)
    for (crane, cmd, t_end), (peak, residual) in zip(runs, scored):
        r = simulate(crane, cmd, t_end)
        np.testing.assert_allclose(peak, metrics.peak_swing(r), rtol=1e-13, atol=0)
        np.testing.assert_allclose(residual, metrics.residual_swing(r, 20.0), rtol=1e-13, atol=0)
    alone = simulate_scores([runs[3]], 20.0)[0]
    assert np.array_equal(alone[0], scored[3][0]) and np.array_equal(alone[1], scored[3][1])
    short = simulate_scores([runs[0]], 40.0)[0]
    assert isinstance(short, ValueError) and "window" in str(short)
