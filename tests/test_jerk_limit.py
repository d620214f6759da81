"""``[drive] jerk_max``: the drive's controller keeps a jerk-limited drive's limits whatever
asks for the speed, arrives exactly, stops within its stated bound, agrees with its C twin,
and refuses a limit its regulator cannot hold."""
import dataclasses
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from antisway.control.drive import Drive
from antisway.control.from_file import gust_wind, runtime_design_of, scenario
from antisway.control.runtime import OPERATOR, TARGET, Inputs, RuntimeController
from antisway.control.runtime_simulation import run_runtime
from antisway.cranefile.reader import ConfigError, parse
from antisway.export.compiled import build_c_controller
from gantry import EXAMPLE, cf, has, needs_cc  # noqa: F401 (fixtures)
from test_stops import travel_after_stop

JERK = 2.0  # m/s^3
DT = 0.01


@pytest.fixture(scope="module")
def jerky(cf):
    return dataclasses.replace(cf, drive=dataclasses.replace(cf.drive, jerk_max=JERK))


@pytest.fixture(scope="module")
def rd_blind(jerky):
    return runtime_design_of(jerky, sensor="none", law="lqr")


def _second_difference_bound(c, jerk):
    """The largest jerk of the set-points ``c`` (from rest), m/s^3."""
    c = np.concatenate([[0.0, 0.0], np.asarray(c, float)])
    return float(np.abs(np.diff(c, 2)).max() / DT ** 2)


def test_the_set_points_are_the_average_of_the_unlimited_ones(cf, rd_blind):
    # without a sway sensor nothing reads a measurement: the jerk-limited controller sends
    # exactly the moving average, over n samples, of what the unlimited one sends
    plain = runtime_design_of(cf, sensor="none", law="lqr")
    n = rd_blind.jerk_samples
    assert n == math.ceil(2 * cf.drive.a_max / (JERK * DT))
    commands = (lambda k, t, s: {"target": 17.0 if t < 12 else 9.0, "hoist_target": 11.0 if t < 5 else 6.0})
    runs = {}
    for name, rd in (("plain", plain), ("jerky", rd_blind)):
        c = RuntimeController(rd, 5.0, 11.0)
        x, L, r, out = 5.0, 11.0, 0.0, []
        for k in range(4000):  # ideal encoders: the travel of the set-points sent
            r_new, h, _ = c.step(Inputs(x, L, **commands(k, k * DT, None)))
            x += 0.5 * (r + r_new) * DT
            L += h * DT
            r = r_new
            out.append(r_new)
        runs[name] = np.array(out)
    averaged = np.convolve(runs["plain"], np.ones(n) / n)[:4000]
    assert np.max(np.abs(runs["jerky"] - averaged)) < 1e-12
    assert _second_difference_bound(runs["jerky"], JERK) <= JERK * (1 + 1e-9)
    assert _second_difference_bound(runs["plain"], JERK) > 2 * JERK  # the plain one steps past it


def test_a_move_arrives_exactly_and_the_load_comes_to_rest(jerky, cf):
    rd = runtime_design_of(jerky)
    run = run_runtime(cf.plant(11.0), RuntimeController(rd, 5.0, 11.0), rd, 4000,
                      lambda k, t, s: {"target": 17.0, "hoist_target": 11.0 if t < 2 else 6.0},
                      start=5.0, seed=3)
    assert abs(run.trolley[-1] - 17.0) < 1e-3
    assert np.abs(run.load_offset[-500:]).max() < 0.05
    assert _second_difference_bound(run.command, JERK) <= JERK * (1 + 1e-9)


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(seed=st.integers(0, 2 ** 31 - 1))
def test_every_limit_holds_whatever_the_commands(cf, rd_blind, seed):
    # random targets, joystick speeds, stops of every kind, limit changes and hoisting
    rng = np.random.default_rng(seed)
    c = RuntimeController(rd_blind, 5.0, 11.0)
    drive = rd_blind.design.drive
    lo, hi = rd_blind.runway
    x = vel = acc = r = 0.0
    x = 5.0
    L = 11.0
    inp = {}
    sent = []
    for k in range(3000):
        if k % 150 == 0:
            inp = dict(mode=int(rng.integers(0, 2)), target=float(rng.uniform(lo - 1, hi + 1)),
                       speed=float(rng.uniform(-1.5, 1.5)) * cf.drive.v_max,
                       stop=int(rng.choice([0, 0, 0, 1, 2])),
                       hoist_target=float(rng.uniform(4.0, 18.0)),
                       v_max=float(rng.uniform(0.0, 1.2)) * cf.drive.v_max,
                       a_max=float(rng.uniform(0.1, 1.2)) * cf.drive.a_max)
        r_new, h, status = c.step(Inputs(x, L, **inp))
        x, vel, acc = (float(q) for q in drive.advance(x, vel, acc, r, r_new, DT)[:3])
        r = r_new
        L += h * DT
        sent.append(r_new)
        assert lo - 1e-3 <= x <= hi + 1e-3
    s = np.concatenate([[0.0], sent])
    assert np.abs(s).max() <= cf.drive.v_max * (1 + 1e-12)
    assert np.abs(np.diff(s)).max() <= cf.drive.a_max * DT * (1 + 1e-9)
    assert _second_difference_bound(sent, JERK) <= JERK * (1 + 1e-9)


@pytest.mark.parametrize("kind, mode", [(1, TARGET), (2, OPERATOR), ("fault", TARGET)])
def test_every_stop_is_within_its_stated_bound(cf, rd_blind, kind, mode):
    # from full speed: a long move's cruise, or the joystick at v_max while hoisting
    name = {1: "shaped", 2: "quick", "fault": "fault"}[kind]
    bound = rd_blind.stop_distances(cf.drive.a_max)[name]
    travel = (travel_after_stop(rd_blind, kind, 30.0, TARGET, 0.0, cf.drive.v_max, cf.drive.a_max, 11.0, 11.0, 14.0)
              if mode == TARGET else
              travel_after_stop(rd_blind, kind, 0.0, OPERATOR, cf.drive.v_max, cf.drive.v_max, cf.drive.a_max, 11.0, 6.0, 10.0))
    assert 0.5 * bound < travel <= bound + 1e-9
    # the average trails by up to v (n - 1) dt / 2, which the bound adds to the unlimited one's
    plain = runtime_design_of(cf, sensor="none", law="lqr")
    extra = cf.drive.v_max * (rd_blind.jerk_samples - 1) * DT / 2
    assert bound == pytest.approx(plain.stop_distances(cf.drive.a_max)[name] + extra, rel=1e-12)


@needs_cc
def test_the_c_twin_averages_the_same(jerky, cf, tmp_path):
    rd = runtime_design_of(jerky, law="lqr")
    make = build_c_controller(jerky, rd, tmp_path)
    run = run_runtime(cf.plant(11.0), make(5.0, 11.0), rd, 6000,
                      lambda k, t, s: {"target": 5.0 if t < 25 else 14.0, "hoist_target": 11.0},
                      wind=gust_wind(1500.0, 2.0, 2.0, 3.0), start=5.0, seed=2)
    py = RuntimeController(rd, 5.0, 11.0)
    out = np.array([py.step(inp) for inp in run.inputs])
    assert has(run.status, "acting").any()
    assert np.array_equal(out[:, 2].astype(int), run.status)
    assert np.max(np.abs(out[:, 0] - run.command)) <= 1e-9
    assert abs(run.trolley[-1] - 14.0) < 1e-3 and np.abs(run.load_offset[-500:]).max() < 0.05
    assert _second_difference_bound(run.command, JERK) <= JERK * (1 + 1e-9)


def test_a_limit_the_regulator_cannot_hold_is_refused(cf):
    # averaged over 1.6 s the example's LQR is unstable at every table rope
    with pytest.raises(ValueError, match=r"\[drive\] jerk_max\) averages the set-points over 160 "
                                         r"samples .* unstable at rope 4 m"):
        runtime_design_of(dataclasses.replace(cf, drive=dataclasses.replace(cf.drive, jerk_max=0.5)), law="lqr")
    # the feedforward alone holds any limit in range
    alone = runtime_design_of(dataclasses.replace(cf, drive=dataclasses.replace(cf.drive, jerk_max=0.5)), sensor="none")
    assert alone.jerk_samples == 160
    with pytest.raises(ValueError, match=r"jerk_max must be >= 0.08 m/s\^3"):
        runtime_design_of(dataclasses.replace(cf, drive=dataclasses.replace(cf.drive, jerk_max=0.05)), sensor="none")
    with pytest.raises(ValueError, match="jerk_max must be a finite number > 0"):
        Drive(1.0, 0.4, 0.0, -1.0)


def test_the_crane_file_key_and_where_it_is_refused(cf):
    text = EXAMPLE.read_text()
    assert "jerk_max" not in text.split("[drive]")[1].split("[")[0]
    parsed = parse(text.replace("[drive]", "[drive]\njerk_max = 2.0", 1))
    assert parsed.drive.jerk_max == 2.0
    assert parsed.plan_options()["jerk_max"] == 2.0  # the planner keeps to the drive's
    with pytest.raises(ConfigError, match=r"drive.jerk_max must lie in \[0.001, 10000.0\] m/s\^3 \(got 0.0\)"):
        parse(text.replace("[drive]", "[drive]\njerk_max = 0.0", 1))
    with pytest.raises(ValueError, match=r"\[drive\] jerk_max is kept by the drive's controller"):
        scenario(parsed)
