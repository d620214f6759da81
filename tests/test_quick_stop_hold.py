"""A quick stop held: the trolley brakes at ``a_max`` to rest within its stated distance,
then the quickest bang-bang plan and the swing damper take out the swing the stop left,
within the hold's band of where the trolley came to rest and on the runway, until the stop
is released. Judged on the nonlinear chain (the load's offset from the trolley), in Python
and in the generated C; the plan itself against an integration of the pendulum and the
drive's lag, and against a linear programme's quickest time."""
import re
import tempfile

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from antisway.control.from_file import runtime_design_of
from antisway.control.runtime import RUNWAY_SLACK, RuntimeController
from antisway.control.runtime_kernels import stop_hold
from antisway.control.runtime_simulation import run_runtime
from antisway.cranefile import parse
from antisway.export.compiled import build_c_controller
from antisway.export.st_controller import controller_pous
from antisway.export.st_model import st_text
from gantry import EXAMPLE, HAS_CC, cf, has, needs_cc  # noqa: F401 (fixtures)

ONSET = 16.0  # s: full speed by then, on the way to the far end


def _held_stop(cf, rd, rope, make=None, samples=4200, release=None, onset=ONSET, target=29.0):
    """Full speed towards ``target``, ``stop = 2`` from ``onset`` (until ``release``)."""
    def commands(k, t, s):
        out = {"target": target, "hoist_target": rope}
        if t >= onset and (release is None or t < release):
            out["stop"] = 2
        return out

    make = make or (lambda x, l: RuntimeController(rd, x, l))
    return run_runtime(cf.plant(rope), make(0.0, rope), rd, samples, commands, seed=2)


def _after_the_stop(run, rd, onset=ONSET):
    """(sample of the onset, first sample the set-point is at rest, the time after that
    until the load stays within 50 mm of the trolley, s)."""
    k0 = int(round(onset / rd.dt))
    rest = k0 + int(np.flatnonzero(run.command[k0:] == 0.0)[0])
    off = np.flatnonzero(np.abs(run.load_offset[rest:]) > 0.05)
    settle = (off[-1] + 1) * rd.dt if off.size else 0.0
    return k0, rest, settle


@pytest.mark.parametrize("law", ["lqr", "mpc"])
@pytest.mark.parametrize("rope, within", [(4.0, 5.0), (10.0, 5.0), (18.0, 6.0)])
def test_the_swing_a_quick_stop_leaves_is_damped_while_it_is_held(cf, law, rope, within):
    """From full speed: at rest within the quick stop's bound, the load then within 50 mm
    within ``within`` s (the tender's 5 s; on 18 m the quickest any motion of the trolley
    can is 5.3 s, ``benchmarks/bench_quick_stop.py``'s oracle), and the trolley at rest
    again within the hold's bound. Before the plan the regulator's damping took 7.2 s on
    10 m and 11.5 s on 18 m; before the hold the load still swung 0.85 m 20 s later."""
    rd = runtime_design_of(cf, law=law)
    run = _held_stop(cf, rd, rope)
    k0, rest, settle = _after_the_stop(run, rd)
    bounds = rd.stop_distances(cf.drive.a_max)
    assert abs(run.command[k0 - 1]) == pytest.approx(cf.drive.v_max)  # from full speed
    assert run.trolley[rest] - run.trolley[k0] <= bounds["quick"]
    assert np.abs(run.load_offset[rest:]).max() > 0.2  # the stop left a swing to damp
    assert settle <= within
    assert has(run.status[rest + 1:], "acting").any() and has(run.status[k0:], "stopping").all()
    # held: within the hold's bound of the onset, and nearly still again where the plan
    # left it (the damper's small corrections)
    assert np.abs(run.trolley[k0:] - run.trolley[k0]).max() <= bounds["hold"]
    assert np.ptp(run.trolley[-200:]) <= 0.05


@pytest.mark.parametrize("scale", [(0.9, 0.9), (1.1, 1.1), (0.9, 1.1), (1.1, 0.9)])
def test_the_tenders_quick_stop_at_the_boxs_corners(cf, scale):
    """The tender's stop from full speed on a 10 m rope with the rated load, on a crane
    the design does not know (rope and payload scaled by 0.9 to 1.1): the load within
    50 mm within 5 s of the trolley's rest."""
    rd = runtime_design_of(cf, law="lqr")
    run = run_runtime(cf.plant(10.0).scaled(*scale), RuntimeController(rd, 0.0, 10.0), rd, 3600,
                      lambda k, t, s: {"target": 29.0, "hoist_target": 10.0,
                                       "stop": 2 if t >= ONSET else 0}, seed=2)
    k0, rest, settle = _after_the_stop(run, rd)
    assert np.abs(run.load_offset[rest:]).max() > 0.5 and settle <= 5.0


def test_the_hold_keeps_to_the_runway_near_its_end(cf):
    """A stop that comes to rest about a metre short of the end, less than the hold's band:
    the damping goes no farther than the runway lets a braking trolley rest."""
    rd = runtime_design_of(cf, law="lqr")
    lo, hi = rd.runway
    seen = {}

    def commands(k, t, s):
        if s["trolley"] >= hi - 2.0 and "onset" not in seen:
            seen["onset"] = t
        return {"target": hi, "hoist_target": 10.0, "stop": 2 if "onset" in seen else 0}

    ctl = RuntimeController(rd, 0.0, 10.0)
    run = run_runtime(cf.plant(10.0), ctl, rd, 5000, commands, seed=2)
    k0, rest, _ = _after_the_stop(run, rd, seen["onset"])
    assert abs(run.command[k0 - 1]) > 0.5  # still fast
    assert hi - run.trolley[rest] < rd.hold_band  # the band reaches past the end: cut to it
    # the ends, taken where the trolley stopped (the set-point's rest, the drive's lag short
    # of it), kept while the plan moved the reference
    assert ctl._hold[3] == hi and ctl._hold[2] == pytest.approx(run.trolley[rest] - rd.hold_band, abs=0.05)
    assert has(run.status[rest + 1:], "acting").any()
    assert run.trolley.max() <= hi + RUNWAY_SLACK + 1e-3


def test_released_the_trolley_goes_on_to_its_target(cf):
    rd = runtime_design_of(cf, law="mpc")
    run = _held_stop(cf, rd, 10.0, release=26.0, samples=6000)
    assert abs(run.trolley[-1] - 29.0) <= 1e-3
    assert not has(run.status[int(27.0 / rd.dt):], "stopping").any()


@needs_cc
def test_the_c_holds_as_python_does(cf):
    """The hold's plan, its play and the damper after it, in the C as in Python (the file's
    law, the MPC, acts before the stop and after its release only)."""
    rd = runtime_design_of(cf, law="mpc")
    c = build_c_controller(cf, rd, tempfile.mkdtemp())
    runs = [_held_stop(cf, rd, 10.0, make=make, samples=2600)
            for make in (lambda x, l: RuntimeController(rd, x, l), c)]
    k0, rest, _ = _after_the_stop(runs[0], rd)
    assert has(runs[0].status[rest + 1:], "acting").any()
    np.testing.assert_allclose(runs[1].command, runs[0].command, rtol=0, atol=1e-9)
    assert np.array_equal(runs[1].status, runs[0].status)


def test_new_limits_while_the_plan_plays_make_a_new_plan_within_them(cf):
    """``a_max`` lowered to 0.2 m/s^2 while the hold's plan plays: a new plan from the motion
    then, made for the new limit and kept to it; the load within 50 mm 7.3 s after the
    trolley rests (the first plan played on at the new limit: 13.5 s), within the held bound
    at the lowered limit; the C does the same to 1e-9."""
    rd = runtime_design_of(cf, law="lqr")

    def commands(k, t, s):
        out = {"target": 29.0, "hoist_target": 10.0, "stop": 2 if t >= ONSET else 0}
        if t >= ONSET + 4.0:
            out["a_max"] = 0.2
        return out

    makers = [lambda x, l: RuntimeController(rd, x, l)]
    if HAS_CC:
        makers.append(build_c_controller(cf, rd, tempfile.mkdtemp()))
    runs = []
    for make in makers:
        ctl = make(0.0, 10.0)
        runs.append(run_runtime(cf.plant(10.0), ctl, rd, 4000, commands, seed=2))
        if isinstance(ctl, RuntimeController):
            assert ctl._hold[4] == 2.0 and ctl._hold[10] == 0.2  # the last plan, for 0.2
    run = runs[0]
    k0, rest, settle = _after_the_stop(run, rd)
    k_new = int(round((ONSET + 4.0) / rd.dt))
    assert rest < k_new < rest + 400  # the limit came while the first plan played
    rate = np.abs(np.diff(run.command[k_new + 1:])) / rd.dt
    assert rate.max() <= 0.2 + 1e-9
    assert settle <= 10.0 and np.abs(run.load_offset[-500:]).max() <= 0.05  # 13.5 s played on
    assert np.abs(run.trolley[k0:] - run.trolley[k0]).max() <= rd.stop_distances(0.2)["hold"]
    if len(runs) > 1:
        np.testing.assert_allclose(runs[1].command, run.command, rtol=0, atol=1e-9)


def test_quick_stop_still_in_the_file_stands_still_in_python_c_and_st(cf):
    """``[control] quick_stop = "still"``: no band, no hold; the trolley stays where it
    stopped and the load swings on, in Python and C, and the ST's band is 0."""
    text = EXAMPLE.read_text()
    assert 'quick_stop = "damp"' in text
    still = parse(text.replace('quick_stop = "damp"', 'quick_stop = "still"', 1))
    rd = runtime_design_of(still, law="lqr")
    assert rd.hold_band == 0.0 and rd.stop_distances()["hold"] == rd.stop_distances()["quick"]
    makers = [lambda x, l: RuntimeController(rd, x, l)]
    if HAS_CC:
        makers.append(build_c_controller(still, rd, tempfile.mkdtemp()))
    for make in makers:
        run = _held_stop(still, rd, 10.0, make=make, samples=3000)
        k0, rest, settle = _after_the_stop(run, rd)
        assert np.all(run.command[rest:] == 0.0) and not has(run.status, "acting").any()
        assert np.abs(run.load_offset[-200:]).max() > 0.5  # the swing left, as asked
    block = st_text(controller_pous(rd)[-1])  # what antisway export st writes
    assert re.search(r"HOLD_BAND : LREAL := 0\.0;", block), "the ST's band"
    assert re.search(r"HOLD_BAND : LREAL := 0\.0;", st_text(controller_pous(
        runtime_design_of(cf, law="lqr"))[-1])) is None  # and the example's is not 0


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(target=st.floats(0.5, 30.0), onset=st.floats(1.0, 14.0), rope=st.floats(4.0, 18.0),
       a=st.floats(0.1, 0.4), law=st.sampled_from(["lqr", "mpc"]))
def test_a_held_quick_stop_from_any_state_keeps_its_bound_and_the_runway(cf, target, onset,
                                                                         rope, a, law):
    """From a random point of a move, at a random ``a_max`` in force: while held, the
    trolley stays within ``stop_distances(a)["hold"]`` of where the stop began, and on the
    runway."""
    rd = runtime_design_of(cf, law=law)

    def commands(k, t, s):
        return {"target": target, "hoist_target": rope, "a_max": a, "stop": 2 if t >= onset else 0}

    run = run_runtime(cf.plant(rope), RuntimeController(rd, 0.0, rope), rd,
                      int((onset + 14.0) / rd.dt), commands, seed=3)
    k0 = int(np.ceil(onset / rd.dt - 1e-9))
    lo, hi = rd.runway
    assert np.abs(run.trolley[k0:] - run.trolley[k0]).max() <= rd.stop_distances(a)["hold"]
    assert run.trolley.min() >= lo - 1e-3 and run.trolley.max() <= hi + 1e-3


@settings(max_examples=200, deadline=None)
@given(stop=st.sampled_from([0, 1, 2, 7]), fault=st.booleans(),
       r=st.sampled_from([0.0, 0.0, 1e-9, -0.3]), d=st.floats(-5.0, 35.0),
       band=st.sampled_from([0.0, 0.5, 3.0]) | st.floats(0.0, 3.0), held=st.booleans())
def test_the_hold_kernel(stop, fault, r, d, band, held):
    """Taken on the first sample at rest of a quick stop with no fault, its ends the band
    either way cut to the runway [0, 30]; kept while the stop is; dropped with it."""
    hold = [1.0 if held else 0.0, 7.0, 6.0, 8.0, 2.0]
    got = stop_hold(stop, fault, r, d, band, 0.0, 30.0, hold)
    if stop != 2 or fault:
        assert not got and hold[0] == 0.0
    elif held:
        assert got and hold == [1.0, 7.0, 6.0, 8.0, 2.0]  # kept as taken, the damping's phase too
    elif r != 0.0 or band == 0.0:
        assert not got and hold[0] == 0.0  # still braking, or no band to hold in
    else:  # taken, and the damping is to plan
        assert got and hold == [1.0, d, max(0.0, d - band), min(30.0, d + band), 0.0]
