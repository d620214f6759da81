"""The drive's controller built from a crane file: each choice honoured or refused, each
threshold settable, each unit what it says."""
import math
import subprocess
import sys

import numpy as np
import pytest

from antisway.cranefile.design import design_shaper
from antisway.cranefile.reader import ConfigError, load
from antisway.control.from_file import runtime_design_of
from antisway.control.runtime import Inputs, RuntimeController
from antisway.shapers.following import FollowingStream
from antisway.export.compiled import build_c_controller
from gantry import EXAMPLE, has, needs_cc

FIXED_ROPE = """
[crane]
rope_length = 10.0

[payload]
type = "point-mass"
{mass}

[drive]
v_max = 0.8
a_max = 0.4
travel = 10.0

[design]
shaper = "{shaper}"
uncertainty = {{ rope = 0.1, payload = 0.0 }}

[controller]
sample_time = 0.01

[sensor]
kind = "{kind}"
noise = 0.01
period = 0.1
latency = 0.05

[control]
feedforward = "shaper"
controller = "lqr"
{control}
"""


def fixed_rope(tmp_path, mass="mass = 1500.0", shaper="zvd", kind="offset", control=""):
    path = tmp_path / "crane.toml"
    path.write_text(FIXED_ROPE.format(mass=mass, shaper=shaper, kind=kind, control=control))
    return load(path)


def at_rest(rd, samples, rope=10.0, frames=None):
    """The controller at rest on 0 m for ``samples`` samples; ``frames(t)`` the sway frames
    (captured every period, arriving one latency later); returns the status words."""
    c = RuntimeController(rd, 0.0, rope)
    sway = rd.design.sensors.sway
    every, delay = sway.frame_samples(rd.dt), sway.delay_samples(rd.dt)
    out = []
    for k in range(samples):
        arriving = k >= delay and (k - delay) % every == 0
        value = frames((k - delay) * rd.dt) if (arriving and frames is not None) else math.nan
        out.append(c.step(Inputs(0.0, rope, value, delay if arriving else -1, target=0.0))[2])
    return np.array(out)


def test_an_angle_sensors_swing_is_judged_in_metres_at_the_hook(tmp_path):
    cf = fixed_rope(tmp_path, kind="angle")
    rd = runtime_design_of(cf)
    w = float(rd.modes.omega_at(10.0)[0])
    # 0.02 rad at a 10 m rope is 0.2 m at the hook: far above act_above = 0.05 m, though
    # the angle's number is under it
    status = at_rest(rd, 1500, frames=lambda t: 0.02 * math.sin(w * t))
    assert 0.02 < rd.act_above < 0.2
    assert has(status, "acting").any()
    # 2 mrad is 0.02 m: under act_above, so the regulator leaves it alone
    quiet = at_rest(rd, 1500, frames=lambda t: 0.002 * math.sin(w * t))
    assert not has(quiet, "acting").any()


def test_a_real_rope_off_a_fixed_rope_files_length_is_taken(tmp_path):
    rd = runtime_design_of(fixed_rope(tmp_path))
    assert rd.rope_margin == pytest.approx(1.0)  # 10 % of the 10 m rope
    status = at_rest(rd, 200, rope=9.0)
    assert not has(status, "rope_invalid").any()
    # a margin stated in the file is the one used
    tight = runtime_design_of(fixed_rope(tmp_path, control="rope_margin_m = 0.5"))
    assert tight.rope_margin == 0.5
    assert has(at_rest(tight, 200, rope=9.0), "rope_invalid").all()


def test_a_sample_without_a_target_keeps_the_last_one_without_a_fault(tmp_path):
    rd = runtime_design_of(fixed_rope(tmp_path, kind="none"))
    c = RuntimeController(rd, 0.0, 10.0)
    x, v = 0.0, 0.0
    words = []
    for k in range(3000):
        target = 6.0 if k == 0 else math.nan  # given once, then left out
        r, _, st = c.step(Inputs(x, 10.0, target=target))
        x += 0.5 * (v + r) * rd.dt
        v = r
        words.append(st)
    assert not has(words, "target_rejected").any()
    assert abs(x - 6.0) < 1e-6
    # a target that is there but bad is still a fault
    c = RuntimeController(rd, 0.0, 10.0)
    assert has(c.step(Inputs(0.0, 10.0, target=math.inf))[2], "target_rejected")


def test_the_thresholds_come_from_the_crane_file(tmp_path):
    cf = fixed_rope(tmp_path, control="act_above_m = 0.12\nact_below_m = 0.04\n"
                                      "arrive_tol_m = 0.002\nposition_timeout_s = 1.5\n"
                                      "frozen_frames = 0\nrunway_margin_m = 0.1")
    rd = runtime_design_of(cf)
    assert (rd.act_above, rd.act_below, rd.arrive_tol, rd.position_timeout, rd.frozen_frames,
            rd.runway_margin) == (0.12, 0.04, 0.002, 1.5, 0, 0.1)
    with pytest.raises(ConfigError, match=r"act_below_m must be <= control.act_above_m"):
        fixed_rope(tmp_path, control="act_below_m = 0.2")
    with pytest.raises(ConfigError, match=r"control.position_timeout_s must lie in \(0\.0, 60\.0\] s"):
        fixed_rope(tmp_path, control="position_timeout_s = -1")
    with pytest.raises(ConfigError, match=r"control.frozen_frames must be an integer"):
        fixed_rope(tmp_path, control="frozen_frames = 2.5")


def test_a_load_without_a_mass_is_refused_for_the_feedback(tmp_path):
    cf = fixed_rope(tmp_path, mass="")
    with pytest.raises(ValueError, match=r"payload.mass is needed for the feedback"):
        runtime_design_of(cf)
    out = subprocess.run([sys.executable, "-m", "antisway", "control", str(tmp_path / "crane.toml"),
                          "--quiet"], capture_output=True, text=True)
    assert out.returncode != 0 and "Traceback" not in out.stderr
    assert "payload.mass is needed" in out.stderr and len(out.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize("family", ["si", "robust"])
def test_a_box_designed_shaper_is_the_one_the_drive_runs(tmp_path, family):
    cf = fixed_rope(tmp_path, shaper=family)
    rd = runtime_design_of(cf)
    want = design_shaper(cf)  # the file's design, over its box
    stream = FollowingStream(rd.modes, rd.dt)
    n = int(round(float(np.max(want.times)) / rd.dt)) + 40
    got = np.array([stream.push(1.0, 10.0) for _ in range(n)])
    t = rd.dt * np.arange(n)
    # a unit step through the stream: each impulse's amplitude switched in at its time
    # (the stream reads between samples linearly, so within one sample of each time)
    hi = np.array([np.sum(want.amplitudes[want.times <= s + 1e-9]) for s in t])
    lo = np.array([np.sum(want.amplitudes[want.times <= s - rd.dt + 1e-9]) for s in t])
    assert np.all(got <= np.maximum(hi, lo) + 1e-9) and np.all(got >= np.minimum(hi, lo) - 1e-9)
    assert got[-1] == pytest.approx(1.0, abs=1e-12)


def test_the_example_files_thresholds_are_the_defaults():
    rd = runtime_design_of(load(EXAMPLE))
    assert rd.rope_margin == pytest.approx(1.8)  # 10 % of its 18 m
    assert (rd.act_above, rd.act_below) == (0.05, 0.02)


@needs_cc
def test_the_c_twin_judges_the_angle_and_takes_a_missing_target_the_same(tmp_path):
    cf = fixed_rope(tmp_path, kind="angle", control="rope_margin_m = 0.7")
    rd = runtime_design_of(cf)
    (tmp_path / "c").mkdir()
    make = build_c_controller(cf, rd, str(tmp_path / "c"))
    w = float(rd.modes.omega_at(10.0)[0])
    sway = rd.design.sensors.sway
    every, delay = sway.frame_samples(rd.dt), sway.delay_samples(rd.dt)
    inputs = []
    for k in range(2500):
        arriving = k >= delay and (k - delay) % every == 0
        frame = 0.02 * math.sin(w * (k - delay) * rd.dt) if arriving else math.nan
        rope = 9.4 if 300 <= k < 400 else (9.25 if 400 <= k < 500 else 10.0)
        inputs.append(Inputs(0.0, rope, frame, delay if arriving else -1,
                             target=3.0 if k == 1500 else math.nan))
    py, c = RuntimeController(rd, 0.0, 10.0), make(0.0, 10.0)
    a = np.array([py.step(i) for i in inputs])
    b = np.array([c.step(i) for i in inputs])
    assert np.array_equal(a[:, 2].astype(int), b[:, 2].astype(int))
    assert np.max(np.abs(a[:, 0] - b[:, 0])) <= 1e-9
    assert has(a[:, 2].astype(int), "acting").any()  # the angle's swing, in metres
    assert has(a[:, 2].astype(int), "rope_invalid")[400:500].all()  # 0.75 m off: past 0.7
    assert not has(a[:, 2].astype(int), "rope_invalid")[300:400].any()
    assert not has(a[:, 2].astype(int), "target_rejected").any()


def test_a_runtime_design_from_python_objects_is_the_files(tmp_path):
    from antisway.control.drive import Drive
    from antisway.control.runtime_build import runtime_design
    from antisway.control.sensors import Sensors, SwaySensor
    from antisway.plants import PendulumChain

    cf = fixed_rope(tmp_path)
    from_file = runtime_design_of(cf)
    crane = PendulumChain.point_mass(10.0, 1500.0)
    sensors = Sensors(SwaySensor("offset", noise=0.01, period=0.1, latency=0.05))
    mine = runtime_design(crane, (10.0, 10.0), Drive(0.8, 0.4, 0.0), sensors, 0.01, (0.0, 10.0),
                          rope_margin=1.0, sway_max=5.0)
    for name in ("Phi", "Gamma", "K", "Qd"):
        assert np.allclose(getattr(mine.design, name), getattr(from_file.design, name),
                           rtol=1e-12, atol=1e-15)
    assert np.allclose(mine.modes.phases, from_file.modes.phases)
    assert np.allclose(mine.modes.omegas, from_file.modes.omegas, rtol=1e-12)
    assert (mine.runway, mine.rope_range, mine.law) == ((0.0, 10.0), (10.0, 10.0), "lqr")
    # it drives a move to the target exactly
    c = RuntimeController(mine, 0.0, 10.0)
    x = v = 0.0
    for k in range(2500):
        r, _, _ = c.step(Inputs(x, 10.0, target=7.0))
        x += 0.5 * (v + r) * mine.dt
        v = r
    assert abs(x - 7.0) < 1e-9
    with pytest.raises(ValueError, match="designed over a box"):
        runtime_design(crane, (10.0, 10.0), Drive(0.8, 0.4, 0.0), sensors, 0.01, (0.0, 10.0),
                       shaper="si")


@pytest.mark.parametrize("kind, rope", [("offset", 10.0), ("angle", 10.0)])
def test_one_set_of_defaults_whichever_path_builds_the_controller(tmp_path, kind, rope):
    # an outside simulator builds the crane from Python objects; the same crane from its
    # file must get every threshold and margin the file leaves unstated the same
    import dataclasses

    from antisway.control.drive import Drive
    from antisway.control.runtime import RuntimeDesign
    from antisway.control.runtime_build import runtime_design
    from antisway.control.sensors import Sensors, SwaySensor
    from antisway.plants import PendulumChain

    from_file = runtime_design_of(fixed_rope(tmp_path, kind=kind))
    sensors = Sensors(SwaySensor(kind, noise=0.01, period=0.1, latency=0.05))
    mine = runtime_design(PendulumChain.point_mass(rope, 1500.0), (rope, rope),
                          Drive(0.8, 0.4, 0.0), sensors, 0.01, (0.0, 10.0))
    skip = {"design", "modes", "plan", "runway", "rope_range", "hoist_v", "hoist_a"}
    for f in dataclasses.fields(RuntimeDesign):
        if f.name not in skip:
            assert getattr(mine, f.name) == getattr(from_file, f.name), f.name
    # and the crane-dependent ones are the stated rule: 10 % of the longest rope but at
    # least 0.5 m; half the rope for an offset sensor, 0.6 rad for an angle
    assert mine.rope_margin == max(0.5, 0.1 * rope)
    assert mine.sway_max == (0.5 * rope if kind == "offset" else 0.6)
