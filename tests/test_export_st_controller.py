"""``antisway export st``: the runtime controller as the function block
``FB_AntiswayController``. Run through the evaluator of ``st_eval.py``, it agrees with the
Python controller and the generated C sample by sample over a shift that passes through
every fault, and on random streams of bad signals; the laws it cannot emit are refused in
one line."""
import math
import tempfile

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from antisway.cli import main
from antisway.control.from_file import gust_wind, runtime_design_of
from antisway.control.runtime import OPERATOR, RUNTIME_STATUS, Inputs, RuntimeController
from antisway.control.runtime_simulation import run_runtime
from antisway.export.compiled import build_c_controller
from antisway.export.st_controller import CONTROLLER_BLOCK, STATUS_CONSTANTS, controller_pous
from antisway.export.st_model import st_text
from antisway.export.st_shaper import shaper_pous
from gantry import EXAMPLE, HAS_CC, cf, has  # noqa: F401 (fixtures)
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
    return Program(*(st_text(p) for p in shaper_pous(cf) + controller_pous(rd, cf.name)))


@pytest.fixture(scope="module")
def make_c(cf, rd):
    if not HAS_CC:
        return None
    return build_c_controller(cf, rd, tempfile.mkdtemp())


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
    return run_runtime(cf.crane(11.0), RuntimeController(rd, 0.0, 11.0), rd, SHIFT_SAMPLES,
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
    run = run_runtime(cf.crane(6.0), RuntimeController(rd, 3.0, 6.0), rd, 800,
                      lambda k, t, s: {"target": 3.0, "hoist_target": 6.0}, seed=2,
                      wind=gust_wind(2500.0, 0.3, 1.0, 1.5), start=3.0)
    got, want_py, want_c = _replay(program, make_c, rd, run.inputs)
    _agree(got, want_py)
    if want_c is not None:
        _agree(got, want_c)
    acting = has(got[:, 2].astype(int), "acting")
    assert acting[-100:].all() and np.abs(got[acting, 0]).max() > 1e-3  # it acts, and moves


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


@pytest.mark.parametrize("change, words", [
    (None, "controller = 'mpc'"),
    (('feedforward = "shaper"', 'feedforward = "plan"'), "feedforward = 'plan'"),
    (("[drive]", "[drive]\ntravel_y = 8.0"), "travel_y"),
])
def test_a_choice_st_cannot_emit_is_refused_in_one_line(tmp_path, capsys, change, words):
    text = EXAMPLE.read_text()
    argv_extra = []
    if change is not None:
        text = text.replace(*change)
        argv_extra = ["--controller", "lqr"]
    path = tmp_path / "crane.toml"
    path.write_text(text)
    out = tmp_path / "st"
    assert main(["export", "st", str(path), "--out", str(out), *argv_extra]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and words in err[0], err
    assert not out.exists()  # nothing written
