"""``antisway export st``: the runtime controller as the function block
``FB_AntiswayController``. Run through the evaluator of ``st_eval.py``, it agrees with the
Python controller and the generated C sample by sample over a shift that passes through
every fault, and on random streams of bad signals; the laws it cannot emit are refused in
one line."""
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from antisway.cli import main
from antisway.control.from_file import gust_wind, runtime_design_of
from antisway.control.runtime import OPERATOR, RUNTIME_STATUS, Inputs, RuntimeController
from antisway.control.runtime_simulation import run_runtime
from antisway.export.compiled import build_c_controller
from antisway.export.st_controller import (CONTROLLER_BLOCK, CRANE_BLOCK, STATUS_CONSTANTS,
                                           controller_pous, crane_pous)
from antisway.export.st_model import st_text
from antisway.export.st_shaper import shaper_pous
from gantry import EXAMPLE, HAS_CC, cf, has, scratch  # noqa: F401 (fixtures)
from st_eval import Program

#: The tests share one parse of the generated text (blark takes about a minute for it).
pytestmark = pytest.mark.xdist_group("st_controller")

#: Inputs' fields -> the function block's inputs.
FIELDS = {"trolley": "Trolley", "rope": "Rope", "sway": "Sway", "sway_age": "SwayAge",
          "mode": "Mode", "target": "Target", "speed": "Speed", "hoist_mode": "HoistMode",
          "hoist_target": "HoistTarget", "hoist_speed": "HoistSpeed", "stop": "Stop",
          "v_max": "VMax", "a_max": "AMax"}


@pytest.fixture(scope="module")
def rd(cf):
    return runtime_design_of(cf, law="lqr")


@pytest.fixture(scope="module")
def program(cf, rd):
    return Program(*(st_text(p) for p in shaper_pous(cf) + controller_pous(rd, cf.crane.name)))


@pytest.fixture(scope="module")
def make_c(cf, rd):
    if not HAS_CC:
        return None
    return build_c_controller(cf, rd, scratch())


def _fb_step(fb, inp):
    args = {}
    for field, name in FIELDS.items():
        v = getattr(inp, field)
        args[name] = int(v) if name in ("SwayAge", "Mode", "HoistMode", "Stop") else float(v)
    fb(**args)
    return fb["TrolleySetpoint"], fb["HoistSetpoint"], fb["Status"]


def _replay(program, make_c, rd, inputs):
    """The function block, the Python controller and (with a compiler) the C on the same
    inputs, started from the first sample's readings (the block starts so on its first
    call): their outputs, (n, 3) each."""
    fb = program.instance(CONTROLLER_BLOCK)
    first = inputs[0]
    py = RuntimeController(rd, first.trolley, first.rope)
    c = make_c(first.trolley, first.rope) if make_c is not None else None
    got = np.array([_fb_step(fb, inp) for inp in inputs])
    want_py = np.array([py.step(inp) for inp in inputs])
    want_c = np.array([c.step(inp) for inp in inputs]) if c is not None else None
    return got, want_py, want_c


def _agree(got, want):
    assert np.max(np.abs(got[:, :2] - want[:, :2])) <= 1e-9
    assert np.array_equal(got[:, 2].astype(int), want[:, 2].astype(int))


def _shift_commands(k, t, s):
    """Two moves while hoisting, a target changed mid-move, rejected commands, limits
    lowered, restored and refused, the three stops and an unknown code, the joystick with
    the hoist at a speed, then the last arrival."""
    out = {"target": 12.0 if t < 2 else (8.0 if t < 14 else 6.0), "hoist_target": 6.0}
    if 5.0 <= t < 5.5:
        out["mode"] = 3
    if 5.5 <= t < 6.0:
        out["target"] = 45.0
    if 6.0 <= t < 6.5:
        out["hoist_target"] = 40.0
    if 6.5 <= t < 7.0:
        out["v_max"] = 2.0
    if t >= 7.0:
        out["v_max"] = 0.5 if t < 7.5 else 1.0
    out["stop"] = 1 if 10 <= t < 10.5 else (2 if 11 <= t < 11.5 else (7 if 12 <= t < 12.3 else 0))
    if 12.5 <= t < 14:
        out.update(mode=OPERATOR, speed=-0.6, hoist_mode=1, hoist_speed=0.3)
    return out


def _shift_faults(k, t, r):
    r = dict(r)
    if 3.0 <= t < 3.3:
        r["trolley"] = math.nan
    if 3.5 <= t < 3.6:
        r["trolley"] = 99.0
    if 4.0 <= t < 4.2:
        r["rope"] = r["rope"] + 0.4
    if 4.5 <= t < 5.0:
        r["rope"] = math.nan
    if 8.0 <= t < 8.5 and r["sway_age"] >= 0:
        r["sway"] = 50.0
    if 8.5 <= t < 10.0 and r["sway_age"] >= 0:
        r["sway"] = math.nan
    if 14.5 <= t < 16.0:
        r["trolley"] = 7.0  # frozen while the trolley moves: a fault stop
    return r


#: The shift's length, samples.
SHIFT_SAMPLES = 2600


@pytest.fixture(scope="module")
def shift(cf, rd):
    """The shift's inputs, recorded in closed loop with the Python controller."""
    return run_runtime(cf.plant(11.0), RuntimeController(rd, 0.0, 11.0), rd, SHIFT_SAMPLES,
                       _shift_commands, corrupt=_shift_faults, seed=4)


def test_the_shift_through_every_fault_agrees_with_python_and_c(program, make_c, rd, shift):
    got, want_py, want_c = _replay(program, make_c, rd, shift.inputs)
    _agree(got, want_py)
    if want_c is not None:
        _agree(got, want_c)
    # the stream went through every status but the regulator's (the next test's) and the MPC's
    seen = {n for n, v in RUNTIME_STATUS.items() if v and has(got[:, 2].astype(int), n).any()}
    assert seen == set(RUNTIME_STATUS) - {"ok", "acting", "mpc_fallback"}, sorted(
        set(RUNTIME_STATUS) - seen)
    assert np.abs(got[:, 0]).max() > 0.4  # it moved


def test_the_regulator_acting_on_a_gust_agrees_with_python_and_c(cf, program, make_c, rd):
    """At rest on a 6 m rope, a gust swings the load: after a period of frames the LQR acts
    (from about 5.5 s) and moves the trolley against the swing."""
    run = run_runtime(cf.plant(6.0), RuntimeController(rd, 3.0, 6.0), rd, 800,
                      lambda k, t, s: {"target": 3.0, "hoist_target": 6.0}, seed=2,
                      wind=gust_wind(2500.0, 0.3, 1.0, 1.5), start=3.0)
    got, want_py, want_c = _replay(program, make_c, rd, run.inputs)
    _agree(got, want_py)
    if want_c is not None:
        _agree(got, want_c)
    acting = has(got[:, 2].astype(int), "acting")
    assert acting[-100:].all() and np.abs(got[acting, 0]).max() > 1e-3  # it acts, and moves


def test_the_saturated_swing_damper_agrees_with_python_and_c(cf, program, make_c, rd):
    """A 6 kN gust on the 11 m rope drives the LQR's rate past a_max: the block hands over to
    the swing damper and back exactly where Python and C do."""
    run = run_runtime(cf.plant(11.0), RuntimeController(rd, 5.0, 11.0), rd, 1400,
                      lambda k, t, s: {"target": 5.0, "hoist_target": 11.0}, seed=2,
                      wind=gust_wind(6000.0, 2.0, 2.0, 3.0), start=5.0)
    got, want_py, want_c = _replay(program, make_c, rd, run.inputs)
    _agree(got, want_py)
    if want_c is not None:
        _agree(got, want_c)
    rate = np.diff(got[:, 0]) / rd.dt
    assert np.isclose(np.abs(rate), cf.drive.a_max, rtol=1e-9).sum() > 50  # it sat at the limit


def test_a_held_quick_stop_agrees_with_python_and_c(cf, program, make_c, rd):
    """``stop = 2`` as the trolley speeds up on an 8 m rope, held: at rest the block plays the
    quickest plan that takes out the swing the stop left, then damps, moving both ways within
    the hold, as Python and C do."""
    ctl = RuntimeController(rd, 0.0, 8.0)
    run = run_runtime(cf.plant(8.0), ctl, rd, 750,
                      lambda k, t, s: {"target": 20.0, "hoist_target": 8.0, "stop": 2 * int(t >= 3.2)},
                      seed=2)
    assert ctl._hold[4] == 2.0 and ctl._hold[6] > 1.0  # a plan played to its end, then the damper
    got, want_py, want_c = _replay(program, make_c, rd, run.inputs)
    _agree(got, want_py)
    if want_c is not None:
        _agree(got, want_c)
    status = got[:, 2].astype(int)
    assert has(status[320:], "stopping").all() and has(status[-100:], "acting").all()
    assert (got[-200:, 0] < 0.0).any() and (got[-200:, 0] > 0.0).any()  # both ways, held


_reading = st.one_of(st.floats(allow_nan=True, allow_infinity=True, width=64),
                     st.floats(-5.0, 40.0))


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2 ** 31), bad=st.lists(st.tuples(
    st.sampled_from(["trolley", "rope", "sway", "sway_age", "mode", "target", "speed",
                     "hoist_mode", "hoist_target", "hoist_speed", "stop", "v_max", "a_max"]),
    _reading), min_size=1, max_size=12))
def test_random_bad_signals_agree_with_python_and_c(program, make_c, rd, seed, bad):
    """A move while hoisting, each of its samples in a random window overwritten by bad
    values of random inputs (NaN, infinities, huge, off the ranges, unknown codes)."""
    rng = np.random.default_rng(seed)
    n = 160
    inputs = []
    for k in range(n):
        inp = dict(trolley=0.01 * k * 0.1, rope=11.0 - 0.005 * k, sway=math.nan, sway_age=-1,
                   mode=0, target=12.0, speed=0.0, hoist_mode=0, hoist_target=6.0,
                   hoist_speed=0.0, stop=0, v_max=math.nan, a_max=math.nan)
        if k % 10 == 5:
            inp.update(sway=0.02 * math.sin(0.3 * k), sway_age=5)
        inputs.append(inp)
    for field, value in bad:
        start = int(rng.integers(1, n))
        for k in range(start, min(n, start + int(rng.integers(1, 40)))):
            if field in ("sway_age", "mode", "hoist_mode", "stop"):
                v = int(value) if math.isfinite(value) and abs(value) < 1e6 else -7
                inputs[k][field] = v
            else:
                inputs[k][field] = value
    inputs = [Inputs(**inp) for inp in inputs]
    got, want_py, want_c = _replay(program, make_c, rd, inputs)
    assert np.all(np.isfinite(got[:, :2]))
    assert np.all(np.abs(got[:, 0]) <= rd.design.drive.v_max + 1e-12)
    _agree(got, want_py)
    if want_c is not None:
        _agree(got, want_c)


def test_the_block_waits_for_finite_first_readings(program, rd):
    fb = program.instance(CONTROLLER_BLOCK)
    bad = Inputs(trolley=math.nan, rope=-1.0, target=12.0, hoist_target=6.0)
    assert _fb_step(fb, bad) == (0.0, 0.0, RUNTIME_STATUS["fault_stop"]
                                 | RUNTIME_STATUS["trolley_invalid"] | RUNTIME_STATUS["rope_invalid"])
    good = [Inputs(trolley=1.0, rope=10.0, target=12.0, hoist_target=6.0)] * 50
    py = RuntimeController(rd, 1.0, 10.0)
    got = np.array([_fb_step(fb, inp) for inp in good])
    _agree(got, np.array([py.step(inp) for inp in good]))


def test_the_status_constants_are_the_c_headers_bits(tmp_path, cf, rd):
    """Each ST_ constant is the value the C header defines for it."""
    from antisway.export.c_runtime import export_control

    export_control(rd, tmp_path, "t")
    header = (tmp_path / "antisway_control.h").read_text()
    for name, bit in STATUS_CONSTANTS.items():
        assert f"#define ANTISWAY_{name} {bit}L" in header
    text = st_text(controller_pous(rd, "t")[-1])
    for name, bit in STATUS_CONSTANTS.items():
        assert f"{name} : DWORD := 16#{bit:08X};" in text


@pytest.mark.parametrize("changes, words", [
    ([('feedforward = "shaper"', 'feedforward = "plan"'), ("[drive]", "[drive]\ntravel_y = 8.0")],
     "feedforward = 'plan' on two axes"),
])
def test_a_choice_st_cannot_emit_is_refused_in_one_line(tmp_path, capsys, changes, words):
    text = EXAMPLE.read_text()
    for change in changes:
        text = text.replace(*change, 1)
    argv_extra = ["--controller", "lqr"]
    path = tmp_path / "crane.toml"
    path.write_text(text)
    out = tmp_path / "st"
    assert main(["export", "st", str(path), "--out", str(out), *argv_extra]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and words in err[0], err
    assert not out.exists()  # nothing written


# --- both travel axes: FB_AntiswayCrane ------------------------------------------------

@pytest.fixture(scope="module")
def two_axes():
    """The example gantry with a bridge of 8 m: its trolley's units are the one-axis
    block's, text for text (parsed once for both)."""
    from antisway.control.from_file import two_axis_design_of
    from antisway.cranefile.reader import parse

    xy = parse(EXAMPLE.read_text().replace("[drive]", "[drive]\ntravel_y = 8.0", 1))
    d = two_axis_design_of(xy, law="lqr")
    texts = {p.name: st_text(p) for p in shaper_pous(xy) + crane_pous(d, xy.crane.name)}
    program = Program(*texts.values())
    make = None
    if HAS_CC:
        from antisway.export.compiled_two_axes import build_c_two_axes

        make = build_c_two_axes(xy, d, scratch())
    return d, program, make, texts


#: The crane's segments: (samples, commands, encoder fault).
CRANE_SEGMENTS = [
    (150, dict(target_x=9.0, target_y=4.0, hoist_target=6.0), None),     # a diagonal, hoisting
    (80, dict(target_x=5.0, target_y=6.0, hoist_target=6.0), None),      # a new pair mid-move
    (30, dict(target_x=5.0, target_y=6.0, hoist_target=6.0, mode=4), "y_nan"),
    (150, dict(target_x=5.0, target_y=6.0, hoist_target=6.0), "y_frozen"),  # a fault stop
    (60, dict(target_x=7.0, target_y=60.0, hoist_target=8.0, stop=7), "rope_jump"),
    (60, dict(mode=OPERATOR, speed_x=0.5, speed_y=-0.3, hoist_target=8.0), "x_nan"),
    (60, dict(target_x=3.0, target_y=2.0, hoist_target=8.0, stop=2), "sway_huge"),
    (60, dict(target_x=3.0, target_y=2.0, hoist_target=8.0), None),
]


def test_both_axes_agree_with_python_and_c(two_axes):
    """A diagonal while hoisting, a new pair of targets mid-move, an unknown mode, a NaN
    bridge encoder then a frozen one (a fault stop of the bridge stopping the trolley),
    a target off the bridge's runway with an unknown stop code and a rope jump, the
    joystick on both axes with a NaN trolley encoder, a quick stop with huge sway frames."""
    from antisway.control.two_axes import TwoAxisController, TwoAxisInputs

    d, program, make, _ = two_axes
    fb = program.instance(CRANE_BLOCK)
    py = TwoAxisController(d, 2.0, 1.0, 11.0)
    c = make(2.0, 1.0, 11.0) if make is not None else None
    x, y, rope, k = 2.0, 1.0, 11.0, 0
    seen = set()
    for n, commands, fault in CRANE_SEGMENTS:
        for _ in range(n):
            enc = [x, y, rope]
            if fault == "x_nan":
                enc[0] = math.nan
            elif fault == "y_nan":
                enc[1] = math.nan
            elif fault == "y_frozen":
                enc[1] = 1.0
            elif fault == "rope_jump" and k % 40 < 10:
                enc[2] += 0.6
            frame = k % 5 == 0
            sway = (80.0 if fault == "sway_huge" else 0.02 * math.sin(0.9 * k * d.dt)) \
                if frame else math.nan
            inp = TwoAxisInputs(*enc, sway_x=sway, sway_y=-sway, sway_age=2 if frame else -1,
                                **commands)
            fb(Trolley=inp.trolley, Bridge=inp.bridge, Rope=inp.rope, SwayX=inp.sway_x,
               SwayY=inp.sway_y, SwayAge=inp.sway_age, Mode=inp.mode, TargetX=inp.target_x,
               TargetY=inp.target_y, SpeedX=inp.speed_x, SpeedY=inp.speed_y,
               HoistMode=inp.hoist_mode, HoistTarget=inp.hoist_target,
               HoistSpeed=inp.hoist_speed, Stop=inp.stop)
            got = (fb["TrolleySetpoint"], fb["BridgeSetpoint"], fb["HoistSetpoint"],
                   fb["StatusX"], fb["StatusY"])
            for want in [py.step(inp)] + ([c.step(inp)] if c is not None else []):
                assert max(abs(got[i] - want[i]) for i in range(3)) <= 1e-9, (k, got, want)
                assert got[3:] == tuple(want[3:]), (k, got, want)
            seen |= {name for name, v in RUNTIME_STATUS.items() if (got[3] | got[4]) & v}
            x, y = x + got[0] * d.dt, y + got[1] * d.dt
            rope = min(max(rope + got[2] * d.dt, 1.0), 25.0)
            k += 1
    assert {"fault_stop", "trolley_invalid", "target_rejected", "stopping", "rope_jump",
            "sway_invalid", "limited"} <= seen, seen


def test_export_st_writes_both_axes_for_a_file_with_a_bridge(tmp_path, capsys, two_axes):
    path = tmp_path / "crane.toml"
    path.write_text(EXAMPLE.read_text().replace("[drive]", "[drive]\ntravel_y = 8.0", 1))
    out = tmp_path / "st"
    assert main(["export", "st", str(path), "--out", str(out), "--controller", "lqr"]) == 0
    said = capsys.readouterr().out
    assert CRANE_BLOCK in said
    names = {p.stem for p in out.glob("*.st")}
    assert {CONTROLLER_BLOCK, "FB_AntiswayBridgeController", CRANE_BLOCK,
            "AntiswayBridgeTablesAt"} <= names
    texts = two_axes[3]
    assert names == set(texts)
    for name in names:  # the files are the units the agreement test ran, parsed by blark
        assert (out / f"{name}.st").read_text() == texts[name]
