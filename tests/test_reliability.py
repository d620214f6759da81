"""Inputs that leave the model or the machine's limits: one clear line, nothing half-done."""
import os

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from antisway import SlenderPayloadCrane
from antisway.cli import main
from antisway.cranefile.reader import ConfigError, load
from antisway.motion import TrapezoidalMove
from antisway.simulation.simulate import simulate


def run(capsys, *argv):
    rc = main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


def test_too_violent_move_is_refused_with_when():
    with pytest.raises(ValueError, match=r"past horizontal near t = |left the model near t = "):
        simulate(SlenderPayloadCrane(3.0, 3.0), TrapezoidalMove(200.0, 3.0, 0.6), 20.0)


@pytest.mark.parametrize("argv", [
    ["simulate", "--rope", "3", "--payload", "3", "--distance", "200", "--move-time", "3"],
    ["simulate", "--rope", "3", "--distance", "1e9", "--move-time", "1"],
])
def test_too_violent_move_on_the_command_line(capsys, argv):
    rc, out, err = run(capsys, *argv)
    assert rc == 2 and "nan" not in out.lower() and len(err.strip().splitlines()) == 1
    assert "too violent" in err


@pytest.mark.skipif(not os.path.exists("/dev/zero"), reason="no /dev/zero")
def test_endless_log_is_refused(capsys):
    rc, out, err = run(capsys, "identify", "/dev/zero")
    assert rc == 2 and out == "" and "is a device, not a file" in err
    assert len(err.strip().splitlines()) == 1


def test_huge_crane_file_is_refused(tmp_path):
    big = tmp_path / "big.toml"
    big.write_text("# " + "x" * (2 << 20) + "\n")
    with pytest.raises(ConfigError, match="larger than"):
        load(big)
    with pytest.raises(ConfigError, match="cannot read"):
        load(tmp_path)


def test_output_under_a_file_is_one_line_and_leaves_nothing(capsys, tmp_path):
    blocker = tmp_path / "file.txt"
    blocker.write_text("keep me")
    example = os.path.join(os.path.dirname(__file__), "..", "examples", "gantry-hoisting.toml")
    rc, out, err = run(capsys, "design", example, "--out", str(blocker / "report"))
    assert rc == 2 and len(err.strip().splitlines()) == 1
    assert blocker.read_text() == "keep me" and sorted(os.listdir(tmp_path)) == ["file.txt"]


def test_swing_just_below_horizontal_is_still_simulated():
    # 80 degrees of free swing is a large but hanging load: no refusal
    from antisway import PointMassCrane

    r = simulate(PointMassCrane(5.0), TrapezoidalMove(0.1, 2.0, 0.5), 10.0,
                 initial_state=[np.radians(80), 0.0])
    assert np.max(np.abs(r.theta1)) > np.radians(79)


@pytest.mark.parametrize("argv, word", [
    (["shaper", "si", "--omega", "1e-9", "--omega", "1e9"], "omega_lo"),
    (["shaper", "si", "--omega", "1", "--omega", "30"], "at most"),
    (["shaper", "zvd", "--omega", "1e-300"], "omega"),
    (["modes", "--rope", "1e308", "--payload", "1e308"], "--rope"),
    (["modes", "--rope", "3", "--payload", "1e-300"], "--payload"),
    (["modes", "--rope", "3", "--rigging", "2", "--hook-mass", "-1"], "--hook-mass"),
])
def test_out_of_range_numbers_are_refused_at_once(capsys, argv, word):
    rc, out, err = run(capsys, *argv)
    assert rc == 2 and out == "" and word in err and len(err.strip().splitlines()) == 1


def test_a_design_that_misses_its_band_is_refused_with_its_worst_residual():
    from antisway.shapers import zv
    from antisway.shapers.optimal import _meets_spec

    # ZV leaves |cos(pi/2 r)| at r times its frequency: 70.7 % at 1.5 (and at 0.5)
    s = zv(2.0)
    with pytest.raises(ValueError, match=r"70\.7 %"):
        _meets_spec(s, [(1.0, 3.0)], 0.05, 0.0)
    assert _meets_spec(s, [(1.99, 2.01)], 0.05, 0.0) is s


@settings(max_examples=40)
@given(bad=st.sampled_from([np.nan, np.inf, -np.inf, 0.5 * np.pi, -0.5 * np.pi, 2.0]),
       where=st.tuples(st.integers(0, 5), st.integers(0, 1), st.integers(0, 299)))
def test_a_run_that_left_the_model_is_refused_wherever_it_happens(bad, where):
    from antisway.simulation.simulate import _check_hanging

    angles = np.random.default_rng(1).uniform(-1.5, 1.5, (6, 2, 300))
    time = 0.01 * np.arange(300)
    _check_hanging(angles, time)  # every link short of horizontal: the run stands
    angles[where] = bad
    first = np.abs(angles) >= 0.5 * np.pi
    first |= ~np.isfinite(angles)
    with pytest.raises(ValueError, match=rf"near t = {time[where[2]]:.3g} s"):
        _check_hanging(angles, time)
    assert first.any(axis=(0, 1)).argmax() == where[2]
