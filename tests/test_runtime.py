"""The runtime controller: profiles, exact arrival while hoisting, faults, and its C twin."""
import dataclasses
import math
import re
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from antisway.export.compiled import build_c_controller
from antisway.control.from_file import runtime_design_of
from antisway.control.profile import Profile, follow_speed
from antisway.control.runtime import OPERATOR, RUNTIME_STATUS, RuntimeController
from antisway.control.runtime_simulation import run_runtime
from antisway.control.shift import run_shift
from antisway.motion import HoistMove, TrapezoidalMove, as_command
from gantry import EXAMPLE, HAS_CC, cf, has, needs_cc, rd, scratch  # noqa: F401 (fixtures)

DT = 0.01


@pytest.fixture(scope="module")
def rd_blind(cf):
    return runtime_design_of(cf, sensor="none")


@pytest.fixture(scope="module")
def make_c(cf, rd):
    if not HAS_CC:
        pytest.skip("no C compiler")
    tmp = scratch()
    return build_c_controller(cf, rd, tmp), Path(tmp)


def assert_within_limits(run, v_max, a_max, tol=1e-12):
    c = np.concatenate([[0.0], run.command])
    assert np.all(np.abs(c) <= v_max + tol)
    assert np.all(np.abs(np.diff(c)) <= a_max * DT + tol)


# --- the rigid profile --------------------------------------------------------------

@settings(max_examples=60, deadline=None)
@given(d=st.floats(0.01, 500.0), v=st.floats(0.1, 5.0), a=st.floats(0.05, 3.0))
def test_profile_rest_to_rest_is_the_textbook_trapezoid(d, v, a):
    p = Profile(0.0, 0.0, 0.0, d, v, a)
    expected = d / v + v / a if d >= v * v / a else 2.0 * math.sqrt(d / a)
    assert p.t_end == pytest.approx(expected, rel=1e-12)
    s, u = p.at(p.t_end)
    assert (s, u) == (d, 0.0)
    s_half, _ = p.at(0.5 * p.t_end)
    assert s_half == pytest.approx(0.5 * d, rel=1e-9, abs=1e-12)  # symmetric


@settings(max_examples=80, deadline=None)
@given(s0=st.floats(-50, 50), u0=st.floats(-3.0, 3.0), target=st.floats(-50, 50),
       v=st.floats(0.2, 2.0), a=st.floats(0.1, 2.0))
def test_profile_from_any_state_is_continuous_within_limits_and_lands(s0, u0, target, v, a):
    p = Profile(0.0, s0, u0, target, v, a)
    if p.t_end == 0.0:  # nothing to do
        assert (target, u0) == (s0, 0.0) and p.at(0.0) == (target, 0.0)
        return
    t = np.linspace(0.0, p.t_end, 2001)
    su = np.array([p.at(float(x)) for x in t])
    assert su[0, 0] == pytest.approx(s0, abs=1e-12) and su[0, 1] == pytest.approx(u0, abs=1e-12)
    assert su[-1, 0] == target and su[-1, 1] == 0.0
    du = np.diff(su[:, 1]) / np.diff(t)
    assert np.all(np.abs(du) <= a * (1 + 1e-9) + 1e-9)
    # speed within v, or falling toward it from a start above it
    above = np.abs(su[:, 1]) > v * (1 + 1e-9)
    if above.any():
        assert abs(u0) > v and np.all(np.diff(np.abs(su[above, 1])) <= 1e-12)
    # position is the integral of speed (trapezoid rule on a fine grid: a h^2 / 4 at each of
    # the three kinks)
    h = t[1] - t[0]
    integ = s0 + np.concatenate([[0.0], np.cumsum(0.5 * (su[1:, 1] + su[:-1, 1]) * np.diff(t))])
    assert np.max(np.abs(integ - su[:, 0])) <= 0.75 * a * h * h + 1e-9 * max(1.0, abs(target - s0))


def test_follow_speed_ramps_and_integrates_exactly():
    s, u = 0.0, 0.0
    for _ in range(100):
        s, u = follow_speed(s, u, 1.0, 0.5, DT)
    assert u == pytest.approx(0.5) and s == pytest.approx(0.25)  # 1 s at 0.5 m/s^2


# --- exact arrival -------------------------------------------------------------------

class _Unshaped:
    """The unshaped trapezoid and the hoist at its limits, as set-points (the reference)."""

    def __init__(self, move, hoist):
        self.move, self.hoist, self.k = as_command(move), hoist, 0

    def step(self, inp):
        t = (self.k + 1) * DT
        self.k += 1
        return float(self.move.evaluate(np.array([t]))[1][0]), float(self.hoist.speed(t)), 0


@pytest.mark.parametrize("l0,l1", [(18.0, 4.0), (4.0, 18.0), (11.0, 11.0)])
def test_exact_arrival_while_hoisting_without_a_sway_sensor(cf, rd_blind, l0, l1):
    rd = rd_blind
    K = 4500
    ctl = RuntimeController(rd, 0.0, l0)
    run = run_runtime(cf.plant(l0), ctl, rd, K, lambda k, t, s: {"target": 12.0, "hoist_target": l1})
    assert abs(run.trolley[-1] - 12.0) < 1e-9  # the plant's own position, integrated apart
    assert_within_limits(run, cf.drive.v_max, cf.drive.a_max)
    assert not has(run.status, "limited").any()
    off = np.flatnonzero(np.abs(run.trolley - 12.0) > 1e-3)
    t_stop = run.time[off[-1] + 1]  # within 1 mm from here on
    # no longer than a planned move (17.5 s at 0.1 deg over the box) plus a period at 18 m
    period = 2 * math.pi / float(cf.plant(18.0).natural_frequencies()[0])
    assert t_stop <= 17.5 + period
    ref = _Unshaped(TrapezoidalMove.from_limits(12.0, cf.drive.v_max, cf.drive.a_max),
                    HoistMove.from_limits(l0, l1, cf.drive.hoist_speed, cf.drive.hoist_accel))
    raw = run_runtime(cf.plant(l0), ref, rd, K, lambda k, t, s: {})
    quiet = run.time >= 34.0  # trolley and hoist both at rest
    shaped = np.abs(run.load_offset[quiet]).max()
    unshaped = np.abs(raw.load_offset[quiet]).max()
    assert shaped < 0.05 * unshaped


def test_exact_arrival_with_the_sway_sensor_and_the_load_settles(cf, rd):
    ctl = RuntimeController(rd, 0.0, 18.0)
    run = run_runtime(cf.plant(18.0), ctl, rd, 4500, lambda k, t, s: {"target": 12.0, "hoist_target": 4.0})
    assert abs(run.trolley[-1] - 12.0) < 1e-3
    arrived = np.flatnonzero(has(run.status, "arrived"))
    assert arrived.size and np.abs(run.load_offset[arrived[0]:]).max() <= 0.05


def test_a_new_target_mid_move_is_reached_exactly(cf, rd_blind):
    ctl = RuntimeController(rd_blind, 0.0, 11.0)
    run = run_runtime(cf.plant(11.0), ctl, rd_blind, 5000,
                      lambda k, t, s: {"target": 12.0 if t < 6.0 else 3.0, "hoist_target": 6.0})
    assert abs(run.trolley[-1] - 3.0) < 1e-9
    assert_within_limits(run, cf.drive.v_max, cf.drive.a_max)


def test_a_gust_at_rest_is_damped_and_the_trolley_returns_exactly(cf, rd):
    from antisway.control.from_file import gust_wind

    ctl = RuntimeController(rd, 5.0, 11.0)
    run = run_runtime(cf.plant(11.0), ctl, rd, 6000, lambda k, t, s: {"target": 5.0, "hoist_target": 11.0},
                      wind=gust_wind(2000.0, 2.0, 2.0, 3.0), start=5.0)
    assert has(run.status, "acting").any()
    assert np.abs(run.load_offset[-500:]).max() < 0.05
    assert abs(run.trolley[-1] - 5.0) < 1e-3
    # feedforward alone (never acting) leaves the swing
    blind = dataclasses.replace(rd, feedback="never")
    run2 = run_runtime(cf.plant(11.0), RuntimeController(blind, 5.0, 11.0), blind, 6000,
                       lambda k, t, s: {"target": 5.0, "hoist_target": 11.0},
                       wind=gust_wind(2000.0, 2.0, 2.0, 3.0), start=5.0)
    assert np.abs(run2.load_offset[-500:]).max() > 0.5


# --- faults --------------------------------------------------------------------------

def _fault_run(cf, rd, corrupt=None, commands=None, K=6000, make=None):
    make = make or (lambda x, l: RuntimeController(rd, x, l))
    commands = commands or (lambda k, t, s: {"target": 12.0, "hoist_target": 6.0})
    return run_runtime(cf.plant(11.0), make(0.0, 11.0), rd, K, commands, corrupt=corrupt)


FAULTS = {
    "trolley_nan": (lambda k, t, r: {**r, "trolley": math.nan} if 5.0 <= t < 5.3 else r,
                    None, "trolley_invalid"),
    "trolley_off_runway": (lambda k, t, r: {**r, "trolley": 99.0} if 5.0 <= t < 5.3 else r,
                           None, "trolley_invalid"),
    "trolley_frozen": (lambda k, t, r: {**r, "trolley": 2.0} if 6.0 <= t < 9.0 else r,
                       None, "fault_stop"),
    "rope_nan": (lambda k, t, r: {**r, "rope": math.nan} if 4.0 <= t < 6.0 else r, None, "rope_invalid"),
    "rope_jump": (lambda k, t, r: {**r, "rope": r["rope"] + 0.4} if 4.0 <= t < 4.2 else r,
                  None, "rope_jump"),
    "sway_outage": (lambda k, t, r: {**r, "sway": math.nan} if 3.0 <= t < 7.0 and r["sway_age"] >= 0 else r,
                    None, "sway_lost"),
    "sway_out_of_range": (lambda k, t, r: {**r, "sway": 50.0} if 3.0 <= t < 4.0 and r["sway_age"] >= 0 else r,
                          None, "sway_invalid"),
    "target_off_runway": (None, lambda k, t, s: {"target": 12.0 if t < 3 else 45.0, "hoist_target": 6.0},
                          "target_rejected"),
    "hoist_off_range": (None, lambda k, t, s: {"target": 12.0, "hoist_target": 6.0 if t < 3 else 40.0},
                        "hoist_rejected"),
    "stop_shaped": (None, lambda k, t, s: {"target": 12.0, "hoist_target": 6.0, "stop": int(6 <= t < 30)},
                    "stopping"),
    "stop_now": (None, lambda k, t, s: {"target": 12.0, "hoist_target": 6.0, "stop": 2 * int(6 <= t < 30)},
                 "stopping"),
    "limits_lowered": (None, lambda k, t, s: {"target": 12.0, "hoist_target": 6.0,
                                              "v_max": 0.5 if t >= 6 else math.nan}, "limits_changed"),
    "limits_too_high": (None, lambda k, t, s: {"target": 12.0, "hoist_target": 6.0,
                                               "v_max": 2.0 if t >= 6 else math.nan}, "limits_rejected"),
    "stop_code_unknown": (None, lambda k, t, s: {"target": 12.0, "hoist_target": 6.0,
                                                 "stop": 7 * int(6 <= t < 30)}, "stopping"),
    "mode_unknown": (None, lambda k, t, s: {"target": 12.0, "hoist_target": 6.0,
                                            "mode": 3 if 4 <= t < 5 else 0}, "target_rejected"),
}


@pytest.mark.parametrize("name", sorted(FAULTS))
def test_every_fault_sets_its_status_and_keeps_the_command_bounded(cf, rd, name):
    corrupt, commands, bit = FAULTS[name]
    run = _fault_run(cf, rd, corrupt, commands)
    assert has(run.status, bit).any()
    v_max = 0.5 if name == "limits_lowered" else cf.drive.v_max
    c = np.concatenate([[0.0], run.command])
    assert np.all(np.abs(np.diff(c)) <= cf.drive.a_max * DT + 1e-12)
    assert np.all(np.abs(run.command) <= cf.drive.v_max + 1e-12)
    if name == "limits_lowered":
        # above the new limit only while ramping down to it at a_max
        after = run.command[run.time >= 6.0]
        over = np.abs(after) > v_max + 1e-12
        assert over[0] and not over[np.argmin(over):].any()  # one ramp down, then within
        ramp = np.diff(np.abs(after[:np.argmin(over) + 1]))
        assert np.allclose(ramp[:-1], -cf.drive.a_max * DT) and -cf.drive.a_max * DT - 1e-12 <= ramp[-1] < 0
    if name in ("stop_shaped", "stop_now", "stop_code_unknown"):
        stopping = has(run.status, "stopping")
        if name == "stop_now":  # braking until at rest; held, the regulator damps the swing
            first = np.flatnonzero(stopping)[0]
            rest = first + np.flatnonzero(run.command[first:] == 0.0)[0]
            assert has(run.status[rest + 1:], "acting").any()
            bound = rd.stop_distances(cf.drive.a_max)
            moved = np.abs(run.trolley[stopping] - run.trolley[first])
            assert moved[:rest - first + 1].max() <= bound["quick"]
            assert moved.max() <= bound["hold"]
            stopping[rest:] = False
        assert np.all(run.command[stopping] >= 0.0)  # the move was forward: no reversal
        assert np.all(np.diff(run.command[stopping]) <= 1e-12)  # only slowing down
        if name == "stop_now":  # at a_max to zero
            first = np.flatnonzero(stopping)[0]
            ramp = run.command[first - 1:first + 30]
            steps = -np.diff(ramp[ramp > 0])
            assert np.allclose(steps[:-1], cf.drive.a_max * DT)
    if name in ("target_off_runway", "trolley_nan", "rope_nan", "rope_jump", "sway_outage",
                "hoist_off_range", "trolley_off_runway", "mode_unknown", "stop_code_unknown"):
        assert abs(run.trolley[-1] - 12.0) < 2e-3  # the previous target kept, reached
    if name == "trolley_frozen":
        # stopped while the encoder was frozen, then went on to the target
        assert has(run.status, "trolley_frozen").any()
        assert abs(run.trolley[-1] - 12.0) < 2e-3
    if name == "sway_outage":
        lost = has(run.status, "sway_lost")
        assert not lost[run.time >= 9.0].any()  # recovered with the next frames


def test_operator_mode_is_bumpless_and_stays_on_the_runway(cf, rd_blind):
    rd = rd_blind

    def commands(k, t, s):
        if t < 5.0:
            return {"target": 20.0, "hoist_target": 11.0}
        if t < 40.0:
            return {"mode": OPERATOR, "speed": 1.0, "hoist_target": 11.0}
        return {"target": 10.0, "hoist_target": 11.0}

    ctl = RuntimeController(rd, 0.0, 11.0)
    run = run_runtime(cf.plant(11.0), ctl, rd, 9000, commands)
    assert not has(run.status, "limited").any()  # the shaped command needed no cut at the switches
    assert run.trolley.max() <= rd.runway[1] + 1e-9  # the joystick ran it to the runway's end, no further
    assert abs(run.trolley[-1] - 10.0) < 1e-9


# --- the C twin ----------------------------------------------------------------------

def _stream(k, t, s):
    """Target changes mid-move, hoisting both ways, operator mode, a stop, new limits."""
    out = {"target": 12.0 if t < 9 else (25.0 if t < 40 else 4.0),
           "hoist_target": 5.0 if t < 30 else 16.0}
    if 70 <= t < 80:
        out.update(mode=OPERATOR, speed=-0.6)
    if 84 <= t < 86:
        out["stop"] = 1
    if t >= 88:
        out["v_max"] = 0.7
    return out


def _noisy(k, t, r):
    rng = np.random.default_rng(k)
    r = dict(r)
    r["rope"] = r["rope"] + 0.003 * rng.standard_normal()
    if 20 <= t < 23:
        r["trolley"] = math.nan
    if 50 <= t < 50.2:
        r["rope"] += 0.5
    return r


@needs_cc
def test_the_c_controller_agrees_with_python(cf, rd, make_c):
    make, _ = make_c
    sensors = dataclasses.replace(rd.design.sensors,
                                  sway=dataclasses.replace(rd.design.sensors.sway, dropout=0.3))
    run = run_runtime(cf.plant(11.0), make(0.0, 11.0), rd, 11000, _stream, corrupt=_noisy,
                      sensors=sensors, seed=5)
    py = RuntimeController(rd, 0.0, 11.0)
    out = np.array([py.step(inp) for inp in run.inputs])
    assert np.max(np.abs(out[:, 0] - run.command)) <= 1e-9
    assert np.max(np.abs(out[:, 1] - run.hoist_command)) <= 1e-9
    assert np.array_equal(out[:, 2].astype(int), run.status)
    seen = {n for n, v in RUNTIME_STATUS.items() if v and has(run.status, n).any()}
    assert {"trolley_invalid", "rope_jump", "stopping", "limits_changed", "arrived"} <= seen


@needs_cc
@pytest.mark.parametrize("name", sorted(FAULTS))
def test_faults_give_the_same_status_in_c(cf, rd, make_c, name):
    make, _ = make_c
    corrupt, commands, bit = FAULTS[name]
    run = _fault_run(cf, rd, corrupt, commands, make=make)
    py = RuntimeController(rd, 0.0, 11.0)
    out = np.array([py.step(inp) for inp in run.inputs])
    assert np.array_equal(out[:, 2].astype(int), run.status) and has(run.status, bit).any()
    assert np.max(np.abs(out[:, 0] - run.command)) <= 1e-9


@needs_cc
def test_a_short_shift_through_c_arrives_within_a_millimetre(cf, rd, make_c):
    make, _ = make_c
    res = run_shift(cf.plant, make, rd, 4, seed=3)
    assert np.all(np.abs(res.arrival_error) <= 1e-3)
    assert np.all(np.isfinite(res.settle_time))
    assert res.peak_speed <= cf.drive.v_max + 1e-12 and res.peak_step <= cf.drive.a_max * DT + 1e-12


# --- the generated C: fixed memory, no recursion -------------------------------------

ALLOC = re.compile(r"\b(malloc|calloc|realloc|free|alloca)\s*\(")


def c_violations(source: str) -> list:
    """Allocation calls and functions that call themselves, in C source text."""
    found = [f"allocation: {m.group(1)}" for m in ALLOC.finditer(source)]
    for m in re.finditer(r"^\w[\w \*]*?\b(\w+)\s*\(([^;{]*)\)\s*\{", source, re.M):
        name, start = m.group(1), m.end()
        depth, i = 1, start
        while depth and i < len(source):
            depth += {"{": 1, "}": -1}.get(source[i], 0)
            i += 1
        if re.search(rf"\b{name}\s*\(", source[start:i]):
            found.append(f"recursion: {name}")
    return found


@needs_cc
def test_the_generated_c_allocates_nothing_and_never_recurses(make_c):
    _, out = make_c
    for f in ("antisway_control.c", "antisway_shaper.c"):
        assert c_violations((out / f).read_text()) == []


def test_the_c_guard_catches_planted_violations():
    clean = "static int f(int a)\n{\n    return a + 1;\n}\n"
    assert c_violations(clean) == []
    assert c_violations(clean.replace("a + 1", "f(a - 1)")) == ["recursion: f"]
    assert c_violations(clean.replace("return a + 1;", "double *p = malloc(8); return a;")) \
        == ["allocation: malloc"]


def test_a_runtime_design_names_a_bad_setting(rd):
    for field, value, match in (("rope_source", "guessed", "rope_source must be one of"),
                                ("runway", (5.0, 1.0), "runway must be"),
                                ("speed_factor", 0.5, "speed_factor must be >= 1"),
                                ("act_below", 0.5, "act_below must be <= act_above"),
                                ("rope_jump", math.nan, "rope_jump must be > 0")):
        with pytest.raises(ValueError, match=match):
            dataclasses.replace(rd, **{field: value})


def test_a_crane_whose_hoist_is_not_commanded_refuses_hoist_requests(cf):
    from antisway.cranefile.reader import parse

    text = EXAMPLE.read_text()
    text = "\n".join(line for line in text.splitlines() if not line.startswith("hoist_"))
    plain = parse(text)
    rd = runtime_design_of(plain, sensor="none")
    assert rd.hoist_v == 0.0
    ctl = RuntimeController(rd, 0.0, 11.0)
    run = run_runtime(plain.plant(11.0), ctl, rd, 2500,
                      lambda k, t, s: {"target": 6.0, "hoist_target": 11.0 if t < 10 else 5.0})
    refused = has(run.status, "hoist_rejected")
    assert not refused[run.time < 10].any() and refused[run.time >= 10.01].all()
    assert np.all(run.hoist_command == 0.0) and abs(run.trolley[-1] - 6.0) < 1e-9


@pytest.mark.parametrize("lang", ["python", pytest.param("c", marks=needs_cc)])
@pytest.mark.parametrize("l0,l1", [(18.0, 4.0), (4.0, 18.0)])
def test_fast_hoisting_leaves_no_more_than_a_percent_of_the_unshaped_swing(lang, l0, l1):
    """At 1.2 m/s and 0.4 m/s^2 on the hoist, a 12 m move through the whole rope range
    leaves at most 1 % of the unshaped move's swing, as slow hoisting does, and arrives
    exactly (the rope's rate taken out of the shaped position,
    :func:`~antisway.control.runtime_kernels.rope_rate_offset`; without it, 3.5 %)."""
    from antisway.cranefile.reader import parse
    text = Path(EXAMPLE).read_text().replace("hoist_speed = 0.5", "hoist_speed = 1.2").replace(
        "hoist_accel = 0.25", "hoist_accel = 0.4")
    fast = parse(text)
    rd = runtime_design_of(fast, sensor="none")
    assert (rd.hoist_v, rd.hoist_a) == (1.2, 0.4)
    ctl = (RuntimeController(rd, 0.0, l0) if lang == "python"
           else build_c_controller(fast, rd, scratch())(0.0, l0))
    K = 5000
    run = run_runtime(fast.plant(l0), ctl, rd, K, lambda k, t, s: {"target": 12.0, "hoist_target": l1})
    assert abs(run.trolley[-1] - 12.0) < 1e-9
    assert_within_limits(run, fast.drive.v_max, fast.drive.a_max)
    assert not has(run.status, "limited").any()
    ref = _Unshaped(TrapezoidalMove.from_limits(12.0, fast.drive.v_max, fast.drive.a_max),
                    HoistMove.from_limits(l0, l1, 1.2, 0.4))
    raw = run_runtime(fast.plant(l0), ref, rd, K, lambda k, t, s: {})
    quiet = run.time >= 40.0  # trolley and hoist both at rest
    assert np.abs(run.load_offset[quiet]).max() <= 0.01 * np.abs(raw.load_offset[quiet]).max()
