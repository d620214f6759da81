"""What an independent attack on the command line and the runtime controller found: each
case refused in one line naming its cause, or given a defined, reported behaviour."""
import math
import os
from pathlib import Path

import numpy as np
import pytest

from antisway.cli import main
from antisway.constants import MAX_JERK_SAMPLES
from antisway.control import runtime_build
from antisway.control.from_file import runtime_design_of
from antisway.control.runtime import RuntimeController
from antisway.control.runtime_simulation import run_runtime
from antisway.cranefile.reader import ConfigError, parse
from antisway.identify.logs import LogError, read_log
from gantry import EXAMPLE, HAS_CC, cf, has, needs_cc  # noqa: F401 (fixtures)
from swing_logs import make_log, to_csv

TEXT = EXAMPLE.read_text()


def _file(tmp_path, text, name="crane.toml"):
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def _one_line_error(capsys):
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("antisway: ") and "Traceback" not in err[0]
    return err[0]


# --- a jerk limit at the low end of its range -------------------------------------------

@pytest.mark.parametrize("jerk", ["1e-3", "0.01"])
@pytest.mark.parametrize("command", [["control", "{f}", "--target", "12"],
                                     ["export", "c", "{f}", "--out", "{o}"],
                                     ["export", "st", "{f}", "--controller", "lqr", "--out", "{o}"]])
def test_a_jerk_limit_too_low_is_refused_before_the_work_it_sizes(
        jerk, command, tmp_path, capsys, monkeypatch):
    def sized(crane, lag, n, dt, K):  # the loop check is O(n^3): 47.7 GiB at 1e-3
        raise AssertionError(f"the loop check ran with {n} averaged samples")

    monkeypatch.setattr(runtime_build, "averaged_loop_radius", sized)
    f = _file(tmp_path, TEXT.replace("lag = 0.2", f"lag = 0.2\njerk_max = {jerk}", 1))
    argv = [a.format(f=f, o=tmp_path / "out") for a in command]
    assert main(argv) == 2
    err = _one_line_error(capsys)
    assert "[drive] jerk_max must be >= 0.08 m/s^3" in err and f"at most {MAX_JERK_SAMPLES}" in err
    assert not (tmp_path / "out").exists()


# --- tracebacks and silent answers from identify ----------------------------------------

@pytest.fixture(scope="module")
def log_text():
    return to_csv(make_log(1), extra=False)


def test_a_wild_last_time_in_a_log_is_named(log_text, tmp_path, capsys):
    lines = log_text.splitlines()
    lines[-1] = "1e308," + lines[-1].split(",", 1)[1]
    with pytest.raises(LogError, match=rf"time jumps from .* to 1e\+308 at row {len(lines)}"):
        read_log("\n".join(lines) + "\n")
    f = _file(tmp_path, "\n".join(lines) + "\n", "log.csv")
    for extra in ([], ["--time-unit", "us"], ["--trolley", "none"]):
        assert main(["identify", f, *extra]) == 2
        assert "time jumps" in _one_line_error(capsys)


def test_identify_refuses_a_rope_outside_the_crane_before_reading_the_log(tmp_path, capsys):
    huge = tmp_path / "never-read.csv"
    huge.write_text("time,angle\n")
    assert main(["identify", str(huge), "--config", str(EXAMPLE), "--rope", "1e9"]) == 2
    err = _one_line_error(capsys)
    assert "--rope must lie in the crane's rope range [4, 18] m" in err


def test_identify_refuses_a_device_and_a_binary_file_unread(tmp_path, capsys):
    assert main(["identify", "/dev/zero"]) == 2
    assert "is a device, not a file" in _one_line_error(capsys)
    binary = tmp_path / "dump.csv"
    binary.write_bytes(b"time,angle\n0,0\n" + b"\0" * 100)
    assert main(["identify", str(binary)]) == 2
    assert "NUL bytes" in _one_line_error(capsys)


# --- the bridge's runway ----------------------------------------------------------------

def test_a_bridge_runway_is_checked_with_or_without_a_second_axis(tmp_path, capsys):
    inverted = TEXT.replace("runway_max = 30.0",
                            "runway_max = 30.0\nbridge_runway_min = 10.0\nbridge_runway_max = 2.0", 1)
    with pytest.raises(ConfigError, match="need drive.travel_y"):
        parse(inverted)
    two = inverted.replace("travel = ", "travel_y = 8.0\ntravel = ", 1)
    with pytest.raises(ConfigError, match=r"bridge_runway_min must be < .*\[10, 2\] m"):
        parse(two)
    f = _file(tmp_path, inverted)
    for argv in (["control", f], ["export", "c", f, "--out", str(tmp_path / "c")],
                 ["export", "st", f, "--controller", "lqr", "--out", str(tmp_path / "s")]):
        assert main(argv) == 2
        assert "bridge_runway_min/max" in _one_line_error(capsys)


# --- an unknown hoist mode --------------------------------------------------------------

def _hoisting(make, cf, rd, bad_mode):
    def commands(k, t, s):
        mode = bad_mode if 300 <= k < 500 else 0
        return {"target": 6.0, "hoist_mode": mode, "hoist_target": 6.0, "hoist_speed": 0.5}
    return run_runtime(cf.plant(11.0), make(0.0, 11.0), rd, 2500, commands)


@pytest.mark.parametrize("bad_mode", [2, -1, 99])
def test_an_unknown_hoist_mode_keeps_the_mode_in_force_and_says_so(cf, bad_mode):
    rd = runtime_design_of(cf, sensor="none")
    make = (lambda x, l: RuntimeController(rd, x, l))
    good = _hoisting(make, cf, rd, 0)
    bad = _hoisting(make, cf, rd, bad_mode)
    assert np.array_equal(bad.hoist_command, good.hoist_command)  # mode 0 held, not speed
    assert np.abs(good.hoist_command).max() > 0.1  # it was hoisting through the bad codes
    rejected = has(bad.status, "hoist_rejected")
    k = np.arange(rejected.size)
    assert rejected[(k >= 300) & (k < 500)].all() and not rejected[(k < 300) | (k >= 500)].any()
    assert not has(good.status, "hoist_rejected").any()


@needs_cc
def test_the_c_controller_keeps_the_hoist_mode_in_force_too(cf, tmp_path):
    from antisway.export.compiled import build_c_controller

    rd = runtime_design_of(cf, sensor="none")
    make_c = build_c_controller(cf, rd, tmp_path)
    py = _hoisting(lambda x, l: RuntimeController(rd, x, l), cf, rd, 7)
    c = _hoisting(make_c, cf, rd, 7)
    assert np.abs(c.hoist_command - py.hoist_command).max() < 1e-12
    assert np.array_equal(c.status, py.status)


# --- messages that pointed the wrong way ------------------------------------------------

def test_plan_names_the_jerk_limit_not_the_tolerance(tmp_path, capsys):
    f = _file(tmp_path, TEXT.replace("lag = 0.2", "lag = 0.2\njerk_max = 1e4", 1))
    assert main(["plan", f, "--quiet", "--no-compare", "--distance", "5"]) == 2
    err = _one_line_error(capsys)
    assert "no move holds jerk_max = 10000 m/s^3" in err and "leave it out" in err


def test_plan_names_the_swing_bound_not_the_tolerance(tmp_path, capsys):
    f = _file(tmp_path, TEXT.replace("block_time = 0.1", "block_time = 0.1\nmax_swing_deg = 1e-9",
                                     1).replace("tolerance_deg = 0.1", "tolerance_deg = 0.1\n"
                                                "max_duration = 20.0", 1))
    assert main(["plan", f, "--quiet", "--no-compare", "--distance", "5"]) == 2
    err = _one_line_error(capsys)
    assert "no move keeps the swing within max_swing = 1e-09 deg" in err


def test_a_slow_bridge_is_named_not_an_absent_t_end(tmp_path, capsys):
    f = _file(tmp_path, TEXT.replace("travel = ", "travel_y = 8.0\nv_max_y = 1e-3\ntravel = ", 1))
    assert main(["control", f, "--target", "12,5", "--sensor", "none"]) == 2
    err = _one_line_error(capsys)
    assert "v_max_y" in err and "--t-end" not in err
    assert "past the longest run of 3600 s" in err
