"""The runway and braking invariants of the runtime controller, in Python and in C.

Each scenario of the hostile-input attack is replayed on the simulated crane: a limit
change to an absurd ``a_max`` mid-move, a plausible one near an end, the joystick held
(and reversed) at the low end, adversarial sway frames within the plausibility band. The
invariants are checked on the simulated trolley, not on the controller's own reference:
it never passes a runway end by more than 1 mm, every set-point stays within the drive's
limits, ``stop = 2`` brings it to rest within the design's stated stopping distance, and
C agrees with Python. The guard is the controller's last stage, whatever the feedback law;
these runs use the LQR, whose Python and C are the same arithmetic to the last bit, so
that their status words can be compared sample by sample (the MPC's solver agrees to its
tolerance, and a status decided on a knife's edge may then differ).
"""
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from antisway.export.compiled import build_c_controller
from antisway.control.runtime import OPERATOR, RuntimeController
from antisway.control.runtime_simulation import run_runtime
from antisway.control.from_file import runtime_design_of
from gantry import HAS_CC, cf, has, scratch  # noqa: F401 (fixtures)

DT = 0.01
PAST_END = 1e-3  # m: the most the trolley may pass a runway end


@pytest.fixture(scope="module")
def rd(cf):
    return runtime_design_of(cf, law="lqr")


@pytest.fixture(scope="module")
def makers(cf, rd):
    out = {"python": lambda x, l: RuntimeController(rd, x, l)}
    if HAS_CC:
        out["c"] = build_c_controller(cf, rd, scratch())
    return out


def _run(cf, rd, make, commands, K, x0=0.0, corrupt=None):
    return run_runtime(cf.plant(11.0), make(x0, 11.0), rd, K, commands, corrupt=corrupt, start=x0)


def _assert_safe(run, rd, cf):
    lo, hi = rd.runway
    assert run.trolley.min() >= lo - PAST_END and run.trolley.max() <= hi + PAST_END
    c = np.concatenate([[0.0], run.command])
    assert np.all(np.isfinite(c))
    assert np.all(np.abs(c) <= cf.drive.v_max + 1e-12)
    assert np.all(np.abs(np.diff(c)) <= cf.drive.a_max * DT + 1e-12)


def _both(makers, run_one):
    runs = {lang: run_one(make) for lang, make in makers.items()}
    if "c" in runs:
        np.testing.assert_allclose(runs["c"].command, runs["python"].command, atol=1e-9)
        assert np.array_equal(runs["c"].status, runs["python"].status)
    return runs["python"]


def test_the_stated_stop_bound_is_full_speed_at_the_floor(cf, rd):
    assert rd.a_floor == pytest.approx(0.25 * cf.drive.a_max)
    v = cf.drive.v_max
    assert rd.worst_stop_distance == pytest.approx(v * v / (2 * 0.25 * cf.drive.a_max) + v * DT
                                                   + v * cf.drive.lag)


@pytest.mark.parametrize("a_new", [1e-300, 5e-324, 0.00995])
def test_an_absurd_acceleration_limit_is_refused_and_stop_now_brakes(cf, rd, makers, a_new):
    """The attack: a limit change to a tiny a_max mid-move, then stop = 2. It took the
    trolley to 38 m on a 30 m runway; now the change is refused and the stop holds."""
    def commands(k, t, s):
        out = {"target": 29.0, "hoist_target": 11.0}
        if t >= 20.0:
            out["a_max"] = a_new
        if t >= 25.0:
            out["stop"] = 2
        return out

    run = _both(makers, lambda make: _run(cf, rd, make, commands, 5000))
    _assert_safe(run, rd, cf)
    assert has(run.status[run.time >= 20.0], "limits_rejected").all()
    assert not has(run.status, "limits_changed").any()
    moving = np.abs(run.command) > 0
    first_stop = np.searchsorted(run.time, 25.0)
    at_stop = run.trolley[first_stop]
    rest = np.flatnonzero(~moving[first_stop:])[0] + first_stop
    assert abs(run.trolley[rest] - at_stop) <= rd.worst_stop_distance
    # held, the regulator damps the swing it left within the hold's bound
    assert np.abs(run.trolley[first_stop:] - at_stop).max() <= rd.stop_distances()["hold"]


def test_a_lowered_acceleration_that_cannot_stop_before_the_end_is_refused(cf, rd, makers):
    """Above the floor, but near the end at speed: braking at it would pass the end."""
    a_new = 1.01 * rd.a_floor

    def commands(k, t, s):
        out = {"target": 30.0, "hoist_target": 11.0}
        if s["trolley"] > 27.5:
            out["a_max"] = a_new
        return out

    # 90 s: the lowered limit slows the arrival, and the regulator then damps what it left
    run = _both(makers, lambda make: _run(cf, rd, make, commands, 9000))
    _assert_safe(run, rd, cf)
    rejected = np.flatnonzero(has(run.status, "limits_rejected"))
    changed = np.flatnonzero(has(run.status, "limits_changed"))
    # refused while it could not stop in time; once slow enough near the end, taken
    assert rejected.size and changed.size and rejected[0] < changed[0]
    assert abs(run.command[rejected[0]]) > 0.5
    assert abs(run.trolley[-1] - 30.0) < 1e-3


@pytest.mark.parametrize("reversed_share", [0.0, 0.1])
def test_the_joystick_held_at_the_low_end_does_not_creep(cf, rd, makers, reversed_share):
    """The attack: -1 m/s held for minutes at runway_min (and 10 % reversed requests)
    crept 0.18-0.37 m past the end. 60 s at the end and 10 % random reversals."""
    rng_bits = np.random.default_rng(5).random(6000) < reversed_share

    def commands(k, t, s):
        return {"mode": OPERATOR, "speed": 1.0 if rng_bits[k] else -1.0, "hoist_target": 11.0}

    run = _both(makers, lambda make: _run(cf, rd, make, commands, 6000, x0=2.0))
    _assert_safe(run, rd, cf)
    assert run.trolley.min() >= rd.runway[0] - 1e-6


def test_adversarial_sway_frames_do_not_push_the_trolley_off_the_runway(cf, rd, makers):
    """Frames within the plausibility band that look like a large swing keep the
    regulator acting at the end of the runway; it pushed 0.4 m past an end before."""
    sway_max = rd.sway_max

    def corrupt(k, t, r):
        if t > 25.0 and r["sway_age"] >= 0:
            return {**r, "sway": 0.9 * sway_max * (1 if (k // 150) % 2 else -1)}
        return r

    def commands(k, t, s):
        return {"target": 30.0, "hoist_target": 11.0}

    run = _both(makers, lambda make: _run(cf, rd, make, commands, 7000, corrupt=corrupt))
    assert has(run.status, "acting").any()
    _assert_safe(run, rd, cf)


def test_adversarial_sway_frames_under_the_mpc_keep_the_trolley_on_the_runway(cf):
    """The same frames with the example's MPC acting, and the limits lowered to the floor on
    the way: the last stage holds the runway whatever the law asks."""
    rd = runtime_design_of(cf, law="mpc")

    def corrupt(k, t, r):
        if t > 25.0 and r["sway_age"] >= 0:
            return {**r, "sway": 0.9 * rd.sway_max * (1 if (k // 150) % 2 else -1)}
        return r

    def commands(k, t, s):
        out = {"target": 30.0, "hoist_target": 11.0}
        if t > 40.0:
            out["a_max"] = rd.a_floor
        return out

    run = _run(cf, rd, lambda x, l: RuntimeController(rd, x, l), commands, 7000, corrupt=corrupt)
    assert has(run.status, "acting").any()
    _assert_safe(run, rd, cf)


_segment = st.tuples(
    st.sampled_from(["target", "joystick", "stop1", "stop2", "limits", "frames"]),
    st.floats(-5.0, 35.0), st.floats(-2.0, 2.0),
    st.sampled_from([1e-300, 1e-3, 0.05, 0.1, 0.2, 0.4, 1.0, math.nan, math.inf]),
    st.sampled_from([1e-300, 0.01, 0.5, 1.0, 2.0, math.nan]))


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(segments=st.lists(_segment, min_size=3, max_size=6), x0=st.floats(0.0, 30.0))
def test_random_command_streams_keep_the_trolley_on_the_runway(cf, rd, makers, segments, x0):
    """Random streams of targets (off the runway too), joystick requests, both stops,
    limit changes (tiny, huge, NaN, inf) and adversarial frames, 4 s a segment."""
    seg_samples = 400

    def commands(k, t, s):
        kind, target, speed, a, v = segments[min(k // seg_samples, len(segments) - 1)]
        out = {"hoist_target": 11.0}
        if kind == "joystick":
            out.update(mode=OPERATOR, speed=speed)
        else:
            out["target"] = target
        if kind in ("stop1", "stop2"):
            out["stop"] = 1 if kind == "stop1" else 2
        if kind == "limits":
            out.update(a_max=a, v_max=v)
        return out

    def corrupt(k, t, r):
        kind = segments[min(k // seg_samples, len(segments) - 1)][0]
        if kind == "frames" and r["sway_age"] >= 0:
            return {**r, "sway": 0.9 * rd.sway_max * (1 if (k // 120) % 2 else -1)}
        return r

    K = seg_samples * len(segments) + 1500  # and 15 s for whatever was under way to end
    run = _both(makers, lambda make: _run(cf, rd, make, commands, K, x0=x0, corrupt=corrupt))
    _assert_safe(run, rd, cf)


def test_the_safety_tests_catch_a_controller_without_the_guard(cf, rd, monkeypatch):
    """The guard proves it can fail: with the runway guard and the limit floors taken out,
    the joystick and absurd-limit attacks do leave the runway again."""
    import antisway.control.runtime as runtime

    ctl = RuntimeController(rd, 2.0, 11.0)
    real = runtime.limit_setpoint  # the limiter with a runway no trolley reaches
    monkeypatch.setattr(runtime, "limit_setpoint",
                        lambda *a: real(*a[:8], -1e12, 1e12, *a[10:]))
    real_limits = runtime.accept_limits  # and limits taken whatever the runway
    monkeypatch.setattr(runtime, "accept_limits",
                        lambda *a: real_limits(*a[:11], -1e308, 1e308, *a[13:]))
    monkeypatch.setattr(type(rd), "a_floor", property(lambda self: 1e-300))

    def commands(k, t, s):
        out = {"target": 29.0, "hoist_target": 11.0}
        if t >= 20.0:
            out["a_max"] = 1e-300
        if t >= 25.0:
            out["stop"] = 2
        return out

    run = _run(cf, rd, lambda x, l: RuntimeController(rd, x, l), commands, 4000)
    with pytest.raises(AssertionError):
        _assert_safe(run, rd, cf)


def test_any_rope_reading_into_the_following_shaper_is_defined(rd):
    from antisway.shapers.following import FollowingStream

    s = FollowingStream(rd.modes, DT)
    outs = [s.push(float(x), r) for x, r in zip(np.linspace(0, 5, 400),
                                                [11.0] * 100 + [math.inf, math.nan, 1e308, -1e308] * 75)]
    assert np.all(np.isfinite(outs))
    assert min(outs) >= 0.0 and max(outs) <= 5.0
