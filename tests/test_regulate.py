"""``[control] regulate``: what the drive's controller holds on target under a steady push,
the trolley or the load, in Python, in C and in the batch closed loop; refused where the
load's stand-off cannot be observed."""
import dataclasses

import numpy as np
import pytest

from antisway.cli import main
from antisway.control.drive import Drive
from antisway.control.from_file import runtime_design_of
from antisway.control.runtime import RuntimeController
from antisway.control.runtime_simulation import run_runtime
from antisway.control.scenario import build_controller
from antisway.control.closed_loop import simulate_closed_loop
from antisway.control.sensors import Sensors, SwaySensor
from antisway.cranefile.reader import ConfigError, parse
from antisway.export.compiled import build_c_controller
from antisway.motion import AccelCommand
from antisway.plants.wind import Wind
from gantry import EXAMPLE, cf, has, needs_cc  # noqa: F401 (fixtures)

#: 1 kN from 2 s on, rising over 3 s, and held: a steady push on the example's 2.3 t load.
PUSH = Wind(0.0, gust=([2.0, 5.0, 1e4], [0.0, 1000.0, 1000.0]))
SAMPLES = 6000


def _at_rest_on_5(k, t, s):
    return {"target": 5.0, "hoist_target": 11.0}


def _with(cf, regulate):
    return dataclasses.replace(cf, control=dataclasses.replace(cf.control, regulate=regulate))


@pytest.fixture(scope="module")
def designs(cf):
    return {reg: runtime_design_of(_with(cf, reg), law="lqr") for reg in ("trolley", "load")}


@pytest.fixture(scope="module")
def pushed(cf, designs):
    return {reg: run_runtime(cf.plant(11.0), RuntimeController(rd, 5.0, 11.0), rd, SAMPLES,
                             _at_rest_on_5, wind=PUSH, start=5.0, seed=4)
            for reg, rd in designs.items()}


def test_the_trolley_objective_holds_the_trolley_and_the_load_hangs_off(pushed):
    run = pushed["trolley"]
    tail = slice(-1000, None)
    assert np.abs(run.trolley[tail] - 5.0).max() < 1e-3
    # the load hangs off downwind by the push's static deflection, here about half a metre
    assert np.abs(run.load_offset[tail]).min() > 0.3
    assert has(run.status[tail], "arrived").all()


def test_the_load_objective_puts_the_load_on_target_and_the_trolley_stands_off(pushed, designs):
    held, run = pushed["trolley"], pushed["load"]
    tail = slice(-1000, None)
    load = run.trolley[tail] + run.load_offset[tail]
    deadband = designs["load"].act_below
    # the load within the deadband of the target (the trolley does not chase the estimate)
    assert np.abs(load - 5.0).max() < deadband
    # the stand-off is the deflection the trolley objective leaves, measured on the chain
    deflection = float(np.mean(held.load_offset[tail]))
    assert abs(float(np.mean(run.trolley[tail])) - (5.0 - deflection)) < deadband
    # at rest on its stand-off: arrived, the set-point quiet
    assert has(run.status[tail], "arrived").all()
    assert np.sqrt(np.mean(run.command[tail] ** 2)) < 2e-3


def test_a_calm_push_that_grows_is_followed_past_the_deadband(cf, designs):
    # 300 N creeping in over 60 s: the swing never starts the regulator, but the load's
    # stand-off grows past the deadband and the trolley moves to it, shaped
    rd = designs["load"]
    creep = Wind(0.0, gust=([2.0, 62.0, 1e4], [0.0, 600.0, 600.0]))
    run = run_runtime(cf.plant(11.0), RuntimeController(rd, 5.0, 11.0), rd, 9000, _at_rest_on_5,
                      wind=creep, start=5.0, seed=5)
    load = run.trolley + run.load_offset
    assert np.abs(run.trolley[-1] - 5.0) > 0.1  # it stood off
    assert np.abs(load[-1000:] - 5.0).max() < rd.act_below + 0.01
    c = np.concatenate([[0.0], run.command])
    assert np.all(np.abs(c) <= cf.drive.v_max + 1e-12) and np.all(np.abs(np.diff(c)) <= cf.drive.a_max * 0.01 + 1e-12)


@needs_cc
def test_the_load_objective_in_c_agrees_with_python_sample_by_sample(cf, designs, tmp_path):
    rd = designs["load"]
    make = build_c_controller(cf, rd, tmp_path)
    commands = (lambda k, t, s: {"target": 5.0 if t < 40 else 14.0, "hoist_target": 11.0})
    run = run_runtime(cf.plant(11.0), make(5.0, 11.0), rd, 8000, commands, wind=PUSH, start=5.0,
                      seed=6)
    py = RuntimeController(rd, 5.0, 11.0)
    out = np.array([py.step(inp) for inp in run.inputs])
    assert has(run.status, "acting").any() and abs(run.trolley[-1] - 14.0) > 0.1  # stood off
    assert np.array_equal(out[:, 2].astype(int), run.status)
    assert np.max(np.abs(out[:, 0] - run.command)) <= 1e-9


def test_the_batch_closed_loop_honours_the_choice(cf):
    drive = Drive(cf.drive.v_max, cf.drive.a_max, 0.2)
    sensors = Sensors(SwaySensor("offset", "hook", 0.01, 0.0, 0.1, 0.05, 0.0))
    zero = AccelCommand([0.0, 1.0], [0.0], [0.0])
    nominal = cf.plant(11.0)
    out = {}
    for reg in ("trolley", "load"):
        c = build_controller(cf.plant, (11.0, 11.0), nominal, drive, sensors, 0.01, zero, 40.0,
                             mode="feedback", regulate=reg)
        out[reg] = simulate_closed_loop(nominal, c, 40.0, wind=PUSH)
    tail = out["trolley"].time > 30.0
    t_run, l_run = out["trolley"], out["load"]
    assert np.abs(t_run.trolley[0, tail]).max() < 0.02
    assert np.abs(t_run.load_position[0, tail]).min() > 0.3
    assert np.abs(l_run.load_position[0, tail]).max() < 0.05
    assert np.abs(l_run.trolley[0, tail]).min() > 0.3


def test_the_choice_is_refused_where_the_push_is_not_observed(cf, capsys, tmp_path):
    with pytest.raises(ValueError, match=r"\[control\] regulate = 'load' needs a sway sensor"):
        runtime_design_of(_with(cf, "load"), sensor="none")
    text = EXAMPLE.read_text().replace('rope_source = "planned"',
                                       'rope_source = "planned"\nregulate = "load"\nmode = "feedforward"', 1)
    text = text.replace('mode = "both"', "", 1)
    f = tmp_path / "c.toml"
    f.write_text(text)
    assert main(["export", "c", str(f), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "[control] regulate = 'load'" in err[0]
    assert not (tmp_path / "out").exists()
    with pytest.raises(ConfigError, match=r"control.regulate must be one of 'trolley', 'load'"):
        parse(EXAMPLE.read_text().replace('rope_source = "planned"',
                                          'rope_source = "planned"\nregulate = "hook"', 1))
