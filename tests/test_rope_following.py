"""The rope-following shaper against fixed shapers, the simulator and its own guarantees."""
import numpy as np
import pytest

from antisway import PendulumChain
from antisway.simulation import metrics
from antisway.motion import HoistMove, TrapezoidalMove, shape
from antisway.rope_following import follow_rope
from antisway.shapers import design
from antisway.simulation.simulate import simulate

V, A = 1.0, 0.4


def test_at_a_constant_rope_it_is_the_fixed_shaper():
    crane = PendulumChain.slender(10.0, 3.0, 1000.0, 200.0)
    c = follow_rope(crane, 12.0, V, A, HoistMove(10.0, 10.0, 1.0, 0.2))
    w = crane.natural_frequencies()
    fixed = shape(TrapezoidalMove.from_limits(12.0, V, A), design("zvd", w[0]) * design("zvd", w[1]))
    _, v, _ = fixed.evaluate(c.time)
    assert np.max(np.abs(c.velocity - v)) < 1e-12
    assert c.input_distance == 12.0


@pytest.mark.parametrize("l0, l1", [(18.0, 4.0), (4.0, 18.0)])
def test_planned_exact_bounded_one_way_and_smooth(l0, l1):
    crane = PendulumChain.slender(l0, 3.0)
    hoist = HoistMove.from_limits(l0, l1, 0.5, 0.25, start=3.0)
    c = follow_rope(crane, 12.0, V, A, hoist)
    assert abs(c.position[-1] - 12.0) < 1e-3
    assert c.velocity.max() <= V * (1 + 1e-12) and c.velocity.min() >= 0.0
    # no jump anywhere, the rope starting and stopping included: never a larger step than
    # the input's own acceleration limit allows, with a margin for the changing delays
    assert np.max(np.abs(np.diff(c.velocity))) <= 2 * A * (c.time[1] - c.time[0])


def _residual(crane, hoist, cmd, end):
    r = simulate(crane, cmd, max(end, hoist.end_time) + 30.0, hoist=hoist)
    return float(metrics.residual_swing(r, 30.0))


def test_it_removes_the_swing_fixed_shapers_leave_while_hoisting():
    crane = PendulumChain.point_mass(18.0)
    hoist = HoistMove.from_limits(18.0, 4.0, 0.5, 0.25)
    move = TrapezoidalMove.from_limits(12.0, V, A)
    unshaped = _residual(crane, hoist, move, move.move_time)
    fixed = [shape(move, design("zvd", np.sqrt(9.81 / l))) for l in (18.0, 4.0)]
    fixed_res = [_residual(crane, hoist, f, f.end_time) for f in fixed]
    for mode in ("planned", "measured"):
        c = follow_rope(crane, 12.0, V, A, hoist, mode=mode)
        res = _residual(crane, hoist, c.command(), c.end_time)
        assert res < 0.05 * unshaped and res < 0.2 * min(fixed_res), (mode, res, fixed_res)
        assert abs(c.position[-1] - 12.0) < 1e-3


def test_amplitude_weighting_helps():
    crane = PendulumChain.point_mass(18.0)
    hoist = HoistMove.from_limits(18.0, 4.0, 0.5, 0.25)
    res = {}
    for weighting in (False, True):
        c = follow_rope(crane, 12.0, V, A, hoist, amplitude_weighting=weighting)
        res[weighting] = _residual(crane, hoist, c.command(), c.end_time)
    assert res[True] < res[False]


def test_the_measured_shaper_is_causal():
    crane = PendulumChain.point_mass(12.0)
    early = HoistMove.from_limits(12.0, 4.0, 0.5, 0.25, start=2.0)
    late = HoistMove.from_limits(12.0, 6.0, 0.5, 0.25, start=2.0)  # same until it brakes
    split = 2.0 + (12.0 - 6.0) / 0.5 - 1.0  # well before the second hoist starts braking
    a = follow_rope(crane, 12.0, V, A, early, mode="measured")
    b = follow_rope(crane, 12.0, V, A, late, mode="measured")
    n = int(np.searchsorted(a.time, split))
    assert np.array_equal(a.time[:n], b.time[:n])
    assert np.array_equal(a.velocity[:n], b.velocity[:n])  # the output so far knows no future
    p = follow_rope(crane, 12.0, V, A, early, mode="planned")
    q = follow_rope(crane, 12.0, V, A, late, mode="planned")
    assert not np.array_equal(p.velocity[:n], q.velocity[:n])  # the planned one looks ahead


def test_bad_arguments_are_refused():
    crane = PendulumChain.point_mass(10.0)
    hoist = HoistMove.from_limits(10.0, 5.0, 0.5, 0.25)
    with pytest.raises(ValueError, match="mode"):
        follow_rope(crane, 5.0, V, A, hoist, mode="guess")
    with pytest.raises(ValueError, match="distance"):
        follow_rope(crane, float("nan"), V, A, hoist)
    with pytest.raises(ValueError, match="start"):
        follow_rope(crane, 5.0, V, A, hoist, start=-1.0)


def test_the_streaming_shaper_is_the_causal_filter_sample_by_sample():
    import antisway.rope_following as rf
    from antisway.rope_following import FollowingModes
    from antisway.shapers import StreamingShaper

    crane = PendulumChain.slender(18.0, 3.0)
    hoist = HoistMove.from_limits(18.0, 4.0, 0.5, 0.25, start=3.0)
    dt = 0.005
    factors = [design("zvd", float(w)) for w in crane.natural_frequencies()]
    t, v_batch, _ = rf._run(12.0, V, A, crane, hoist, factors, True, dt, causal=True)
    move = TrapezoidalMove.from_limits(12.0, V, A).command()
    _, v_in, _ = move.evaluate(np.minimum(t, move.end_time))
    v_in[t > move.end_time] = 0.0
    stream = StreamingShaper(design("zvd", 1.0), dt,
                             follow=FollowingModes.from_crane(crane, 4.0, 18.0, points=200))
    y = np.array([stream.push(float(a), float(b)) for a, b in zip(v_in, hoist.length(t))])
    # the same filter; the stream reads its input and frequencies from tables
    assert np.max(np.abs(y - v_batch)) < 1e-5
    assert stream.travel_deficit == pytest.approx((v_in.sum() - y.sum()) * dt, rel=1e-9)
    with pytest.raises(ValueError, match="follow"):
        StreamingShaper(design("zvd", 1.0), dt).push(1.0, 5.0)


def test_the_compiled_stream_is_the_kernel_as_it_reads_bit_for_bit():
    # numba's compilation of the push changes no bit, whatever the rope does (bad
    # readings, outside the table, weighted or not); the batch filter above is the
    # independent reference of both
    from antisway.rope_following import FollowingModes, FollowingStream

    crane = PendulumChain.slender(12.0, 2.0)
    rng = np.random.default_rng(7)
    for weighting in (False, True):
        modes = FollowingModes.from_crane(crane, 4.0, 18.0, points=17, weighting=weighting)
        plain, fast = FollowingStream(modes, 0.01, compiled=False), FollowingStream(modes, 0.01)
        rope = 11.0
        for k in range(1500):
            rope += float(rng.normal(0.0, 0.2))
            read = [rope, float("nan"), 40.0, -1.0][k % 4] if k % 97 < 4 else rope
            x = float(rng.normal())
            assert plain.push(x, read) == fast.push(x, read), (weighting, k)


def test_the_hoisting_comparison_meets_the_targets_where_the_table_hand_over_does_not():
    from antisway.study.hoisting import hoisting_comparison

    rows = hoisting_comparison(PendulumChain.point_mass(10.0), 4.0, 18.0, 12.0, V, A, 0.5, 0.25,
                               timings=(("during", 5.0),))
    by = {(r.case, r.method): r for r in rows}
    for case in ("haul in, hoist during", "pay out, hoist during"):
        follow = by[(case, "following, planned")]
        longest = by[(case, "fixed at start" if case.startswith("haul") else "fixed at end")]
        assert follow.residual_pct < 5.0
        assert follow.peak_command_m_s <= V * (1 + 1e-12)
        assert follow.position_error_m < 1e-3
        assert follow.move_time_s <= longest.move_time_s
    assert by[("haul in, hoist during", "table hand-over")].peak_command_m_s > 1.1 * V
