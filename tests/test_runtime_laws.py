"""The runtime controller's feedback laws: the MPC in Python and in the generated C,
its fallback, and the crane file's choices the drive's controller honours or refuses."""
import dataclasses
import subprocess
import shutil
import tempfile
from pathlib import Path

import numpy as np
import pytest

from antisway.cli import main
from antisway.constants import FEEDBACK_LAWS
from antisway.control.from_file import gust_wind, runtime_design_of
from antisway.control.runtime import RuntimeController
from antisway.control.runtime_laws import RUNTIME_LAWS, MpcLaw
from antisway.control.runtime_simulation import run_runtime
from antisway.cranefile.reader import parse
from antisway.export.c_runtime import LAW_C
from antisway.export.compiled import build_c_controller
from gantry import EXAMPLE, HAS_CC, cf, has, needs_cc  # noqa: F401 (fixtures)

DT = 0.01


def _commands(k, t, s):
    """At rest on 5 m through a gust, then 12 m while hoisting 11 -> 6 m."""
    return {"target": 5.0 if t < 30 else 12.0, "hoist_target": 11.0 if t < 40 else 6.0}


@pytest.fixture(scope="module")
def mpc_design(cf):
    return runtime_design_of(cf, law="mpc")


@pytest.fixture(scope="module")
def mpc_c(cf, mpc_design):
    if not HAS_CC:
        pytest.skip("no C compiler")
    tmp = Path(tempfile.mkdtemp())
    return build_c_controller(cf, mpc_design, tmp), tmp


def test_every_law_of_the_file_has_python_and_c():
    assert set(RUNTIME_LAWS) == set(LAW_C) == set(FEEDBACK_LAWS)


@needs_cc
def test_the_mpc_in_c_agrees_with_python_while_it_acts(cf, mpc_design, mpc_c):
    make, _ = mpc_c
    run = run_runtime(cf.plant(11.0), make(5.0, 11.0), mpc_design, 9000, _commands,
                      wind=gust_wind(3000.0, 2.0, 2.0, 3.0), start=5.0, seed=2)
    py = RuntimeController(mpc_design, 5.0, 11.0)
    out = np.array([py.step(inp) for inp in run.inputs])
    acting = has(run.status, "acting")
    assert acting.sum() > 500  # the MPC ran: a programme every 5 samples of these
    assert not has(run.status, "mpc_fallback").any()
    assert np.array_equal(out[:, 2].astype(int), run.status)
    # one kernel, printed as C: the same iterations in the same order
    assert np.max(np.abs(out[:, 0] - run.command)) <= 1e-9
    c = np.concatenate([[0.0], run.command])
    assert np.all(np.abs(c) <= cf.drive.v_max + 1e-12) and np.all(np.abs(np.diff(c)) <= cf.drive.a_max * DT + 1e-12)
    # the gust damped and the move ended on target
    assert np.abs(run.load_offset[-500:]).max() < 0.05 and abs(run.trolley[-1] - 12.0) < 1e-3


def _allocators(objects) -> set:
    """The allocation functions compiled objects call (their undefined symbols)."""
    undefined = set()
    for o in objects:
        undefined |= set(subprocess.run([shutil.which("nm"), "-u", str(o)], capture_output=True,
                                        text=True, check=True).stdout.split())
    return undefined & {"malloc", "calloc", "realloc", "free"}


@needs_cc
@pytest.mark.skipif(shutil.which("nm") is None, reason="no nm")
def test_the_mpcs_solver_allocates_nothing(mpc_c, tmp_path):
    _, out = mpc_c
    obj = tmp_path / "mpc.o"
    subprocess.run([shutil.which("cc") or "gcc", "-std=c99", "-O2", "-c", str(out / "antisway_mpc.c"),
                    "-o", str(obj)], check=True)
    assert _allocators([obj]) == set()
    planted = tmp_path / "planted.c"  # the check sees an allocation when there is one
    planted.write_text("#include <stdlib.h>\nvoid *f(void) { return malloc(8); }\n")
    subprocess.run([shutil.which("cc") or "gcc", "-c", str(planted), "-o", str(tmp_path / "p.o")],
                   check=True)
    assert _allocators([tmp_path / "p.o"]) == {"malloc"}


def test_the_mpc_damps_a_gust_that_saturates_the_drive(cf, mpc_design):
    # 4 kN on the 2.3 t load for 3 s: the regulator's rate is held at a_max for seconds
    # (the LQR clipped alone swung up from 2.5 kN on this crane; its saturated swing damper
    # now brings it back: test_gust_rejection.py)
    run = run_runtime(cf.plant(11.0), RuntimeController(mpc_design, 5.0, 11.0), mpc_design, 6000,
                      lambda k, t, s: {"target": 5.0, "hoist_target": 11.0},
                      wind=gust_wind(4000.0, 2.0, 2.0, 3.0), start=5.0, seed=2)
    c = np.concatenate([[0.0], run.command])
    assert np.abs(np.diff(c)).max() >= 0.99 * 0.4 * DT  # the limit was reached
    assert np.abs(run.load_offset[-1000:]).max() < 0.05 and abs(run.trolley[-1] - 5.0) < 1e-3


@pytest.mark.parametrize("lag, rope, payload", [(0.0, 1.1, 1.1), (0.4, 1.1, 0.9),
                                                (0.4, 1.1, 1.1)])
def test_the_shipped_law_holds_on_a_drive_and_crane_it_does_not_know(cf, mpc_design, lag, rope,
                                                                     payload):
    # declared lag 0.2 s; the true one 0 or twice that, on the box's corners of rope and
    # payload: a 3 kN gust at rest, then a 12 m move, on the nonlinear chain
    from antisway.control.drive import Drive

    plant = cf.plant(11.0).scaled(rope, payload)
    run = run_runtime(plant, RuntimeController(mpc_design, 5.0, 11.0), mpc_design, 8000,
                      lambda k, t, s: {"target": 5.0 if t < 30 else 17.0, "hoist_target": 11.0},
                      wind=gust_wind(3000.0, 2.0, 2.0, 3.0), drive=Drive(cf.drive.v_max, cf.drive.a_max, lag),
                      start=5.0, seed=2)
    assert has(run.status, "acting").any()
    assert np.abs(run.load_offset[-1000:]).max() < 0.05
    assert abs(run.trolley[-1] - 17.0) < 1e-3
    c = np.concatenate([[0.0], run.command])
    assert np.all(np.abs(c) <= cf.drive.v_max + 1e-12) and np.all(np.abs(np.diff(c)) <= cf.drive.a_max * DT + 1e-12)


def test_a_solve_is_bounded_and_a_programme_without_an_answer_falls_back(mpc_design):
    d = mpc_design.design
    law = MpcLaw(d)
    p = 3
    rope = float(d.ropes[p])
    tab = {k: v[0] for k, v in d.at(np.array([rope])).items()}
    err = np.zeros(d.n_states)
    err[0] = 0.05
    # solved, within a lowered limit
    rate, fallback = law.rate(0, True, err, tab, rope, 1.0, 0.0, 1.0, 0.05)
    assert not fallback and 0 < abs(rate) <= 0.05
    # the set-point 1.05 m/s over a lowered v_max of 1: one block (0.2 s at 0.4 m/s^2) takes
    # 0.08 m/s back, so the programme holds, and its answer brakes
    rate, fallback = law.rate(5, False, err, tab, rope, 1.0, 1.05, 1.0, 0.4)
    assert not fallback and rate < -0.2
    # 1.2 m/s over it: no move within a_max meets the first block's bound (infeasible)
    rate, fallback = law.rate(10, False, err, tab, rope, 1.0, 1.2, 1.0, 0.4)
    assert fallback and abs(rate) <= 0.4
    # no answer (a non-finite programme): the flag, and the LQR's damper (its rate would
    # pass a_max), which takes a swing that is not finite as none: the trolley's speed
    # loop alone, written out here (track 3/s, return 0.3 at 1 rad/s)
    err[1] = np.inf
    err[d.n_links] = 0.3  # the upper link swinging
    xi = d.x_index
    err[xi], err[xi + 1] = 0.05, -0.02
    rate, fallback = law.rate(15, False, err, tab, rope, 1.0, 0.0, 1.0, 0.4)
    damper = 3.0 * (-0.3 * err[xi] - err[xi + 1])
    assert fallback and rate == pytest.approx(np.clip(damper, -0.4, 0.4), rel=1e-12)


def test_feedforward_alone_never_acts(cf):
    text = EXAMPLE.read_text().replace('mode = "both"', 'mode = "feedforward"')
    rd = runtime_design_of(parse(text))
    assert rd.feedback == "never"
    run = run_runtime(cf.plant(11.0), RuntimeController(rd, 5.0, 11.0), rd, 3000,
                      lambda k, t, s: {"target": 5.0, "hoist_target": 11.0},
                      wind=gust_wind(3000.0, 2.0, 2.0, 3.0), start=5.0)
    assert not has(run.status, "acting").any() and np.abs(run.load_offset[-300:]).max() > 0.1


@pytest.mark.parametrize("changes, key", [
    ([('feedforward = "shaper"', 'feedforward = "plan"'),
      ("block_time = 0.1", "block_time = 0.1\njerk_max = 2.0")], "[plan] jerk_max"),
    ([('mode = "both"', 'mode = "feedback"')], "[control] mode"),
])
def test_the_export_refuses_what_the_drive_cannot_run_in_one_line(tmp_path, capsys, changes, key):
    text = EXAMPLE.read_text()
    for old, new in changes:
        assert old in text
        text = text.replace(old, new)
    f = tmp_path / "c.toml"
    f.write_text(text)
    assert main(["export", "c", str(f), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert key in err and len(err.splitlines()) == 1
    assert not (tmp_path / "out").exists()  # nothing half-written


def test_a_default_feedforward_is_the_shaper_and_the_export_says_so(tmp_path, capsys):
    text = EXAMPLE.read_text().replace('feedforward = "shaper"', "")
    f = tmp_path / "c.toml"
    f.write_text(text)
    assert main(["export", "c", str(f), "--out", str(tmp_path / "out")]) == 0
    out = capsys.readouterr().out
    assert "feedforward rope-following ZVD shaper" in out and "MPC" in out


def test_the_law_is_the_files(cf):
    assert runtime_design_of(cf).law == "mpc"  # the example asks for the MPC
    lqr = parse(EXAMPLE.read_text().replace('controller = "mpc"', 'controller = "lqr"'))
    assert runtime_design_of(lqr).law == "lqr"
    with pytest.raises(ValueError, match="law must be one of"):
        dataclasses.replace(runtime_design_of(lqr), law="pid")
