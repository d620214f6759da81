"""Every stop of the drive's controller within its stated bound, from random states."""
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from antisway.control.from_file import runtime_design_of
from antisway.control.runtime import OPERATOR, TARGET, Inputs, RuntimeController
from gantry import cf, has  # noqa: F401 (fixtures)


@pytest.fixture(scope="module")
def rd(cf):
    return runtime_design_of(cf, sensor="none", law="lqr")


def travel_after_stop(rd, kind, target, mode, speed, v, a, rope, hoist_to, onset):
    """Drive the controller, through the design's drive (its ramp and lag), to the state at
    ``onset`` s, stop by ``kind``, and return how far the trolley travels from there, m."""
    c = RuntimeController(rd, 0.0, rope)
    dt = rd.dt
    drive = rd.design.drive
    x = r = vel = acc = 0.0
    L = rope
    k0 = int(onset / dt)
    at_onset = None
    for k in range(k0 + int(90.0 / dt)):
        stopping = k >= k0
        fault = kind == "fault" and stopping
        inp = Inputs(math.nan if fault else x, L, mode=mode, target=target, speed=speed,
                     hoist_target=hoist_to, v_max=v, a_max=a,
                     stop={1: 1, 2: 2, "fault": 0}[kind] if stopping else 0)
        r_new, h, st = c.step(inp)
        if k == k0:
            at_onset = x
        x, vel, acc = (float(q) for q in drive.advance(x, vel, acc, r, r_new, dt)[:3])
        r = r_new
        L += h * dt
    assert abs(r) < 1e-12 and abs(vel) < 1e-9  # at rest at the end
    if kind == "fault":
        assert has(st, "fault_stop")
    return abs(x - at_onset)


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(kind=st.sampled_from([1, 2, "fault"]), target=st.floats(0.5, 30.0),
       operator=st.booleans(), speed=st.floats(-1.0, 1.0), v=st.floats(0.2, 1.0),
       a=st.floats(0.1, 0.4), rope=st.floats(4.0, 18.0), hoist=st.floats(4.0, 18.0),
       onset=st.floats(0.5, 25.0))
def test_every_stop_is_within_its_stated_bound(cf, rd, kind, target, operator, speed, v, a,
                                                rope, hoist, onset):
    name = {1: "shaped", 2: "quick", "fault": "fault"}[kind]
    bound = rd.stop_distances(a)[name]
    travel = travel_after_stop(rd, kind, target, OPERATOR if operator else TARGET, speed, v, a,
                               rope, hoist, onset)
    assert travel <= bound + 1e-9
    assert bound <= rd.stop_distances()[name] + 1e-12  # the floor's bound covers every state


def test_the_bounds_are_reached_from_full_speed(cf, rd):
    """At full speed, in cruise, at the design's limits, each stop comes close to its bound
    (the bound is not loose by more than the shaper's rounding and a sample)."""
    got = {kind: travel_after_stop(rd, kind, 30.0, TARGET, 0.0, cf.drive.v_max, cf.drive.a_max, 11.0, 11.0,
                                   14.0) for kind in (1, 2)}
    bounds = rd.stop_distances(cf.drive.a_max)
    # a quick stop from v_max at a_max: v^2 / (2 a), and the lag's trail, to a sample's travel
    trail = cf.drive.v_max * cf.drive.lag
    assert got[2] == pytest.approx(cf.drive.v_max ** 2 / (2 * cf.drive.a_max) + trail, abs=cf.drive.v_max * rd.dt)
    # a shaped stop at 11 m: the mean delay there, less than the longest rope's
    w = rd.modes.omega_at(11.0)
    lag = sum(float(np.sum(rd.modes.amplitudes[m] * rd.modes.phases[m])) / w[m]
              for m in range(rd.modes.n_modes))
    assert got[1] == pytest.approx(cf.drive.v_max * lag + cf.drive.v_max ** 2 / (2 * cf.drive.a_max) + trail,
                                   abs=0.02)
    assert got[1] <= bounds["shaped"] and got[2] <= bounds["quick"]
