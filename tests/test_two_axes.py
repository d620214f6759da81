"""Both travel axes on the drive: a straight-line diagonal that ends on both axes in the same
sample, each axis within its own limits, one stop for the crane, and the spatial chain's
closed loop against the planar one where they must agree."""
import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from antisway.cli import main
from antisway.control.from_file import two_axis_design_of
from antisway.control.profile import Profile
from antisway.control.runtime import RUNTIME_STATUS, RuntimeController
from antisway.control.runtime_simulation import run_runtime
from antisway.control.two_axes import TwoAxisController, TwoAxisInputs, line_limits
from antisway.control.two_axes_simulation import run_two_axes
from antisway.cranefile.reader import parse
from gantry import EXAMPLE

#: The example gantry with a bridge: 8 m of runway at 0.6 m/s and 0.2 m/s^2.
XY = EXAMPLE.read_text().replace("travel = ", "travel_y = 8.0\nv_max_y = 0.6\na_max_y = 0.2\ntravel = ", 1)


@pytest.fixture(scope="module")
def xy():
    return parse(XY)


@pytest.fixture(scope="module")
def blind(xy):
    return two_axis_design_of(xy, sensor="none", law="lqr")


@settings(max_examples=200, deadline=None)
@given(dx=st.floats(-30, 30), dy=st.floats(-8, 8), vx=st.floats(0.2, 2.0), ax=st.floats(0.05, 1.0),
       vy=st.floats(0.2, 2.0), ay=st.floats(0.05, 1.0))
def test_the_line_limits_end_both_profiles_together_within_each_axis_limits(dx, dy, vx, ax, vy, ay):
    floors = ((0.01 * vx, 0.25 * ax), (0.01 * vy, 0.25 * ay))
    (v1, a1), (v2, a2) = line_limits(dx, dy, (vx, ax), (vy, ay), *floors)
    assert floors[0][0] <= v1 <= vx and floors[0][1] <= a1 <= ax
    assert floors[1][0] <= v2 <= vy and floors[1][1] <= a2 <= ay
    if abs(dx) < 1e-3 or abs(dy) < 1e-3:
        return
    # the line's own limits, worked out here: the most speed and acceleration along it
    D = math.hypot(dx, dy)
    ux, uy = abs(dx) / D, abs(dy) / D
    v_line, a_line = min(vx / ux, vy / uy), min(ax / ux, ay / uy)
    if min(v_line * ux - floors[0][0], a_line * ux - floors[0][1], v_line * uy - floors[1][0],
           a_line * uy - floors[1][1]) < 0:
        return  # an axis kept to its floor: it ends early
    px_of = Profile(0.0, 0.0, 0.0, dx, v1, a1)
    py_of = Profile(0.0, 0.0, 0.0, dy, v2, a2)
    assert px_of.t_end == pytest.approx(py_of.t_end, rel=1e-9, abs=1e-9)
    for f in (0.2, 0.5, 0.9):  # on the line all the way
        px, _ = px_of.at(f * px_of.t_end)
        py, _ = py_of.at(f * px_of.t_end)
        assert px * dy == pytest.approx(py * dx, rel=1e-7, abs=1e-9)


def _last_motion(command):
    moving = np.flatnonzero(np.abs(command) > 1e-12)
    return int(moving[-1]) if moving.size else -1


def test_a_diagonal_ends_on_both_axes_in_the_same_sample(xy, blind):
    c = TwoAxisController(blind, 2.0, 1.0, 18.0)
    run = run_two_axes(xy.plant(18.0), c, blind, 4000,
                       lambda k, t: {"target_x": 20.0, "target_y": 6.0, "hoist_target": 4.0},
                       start=(2.0, 1.0))
    assert _last_motion(run.command[0]) == _last_motion(run.command[1]) > 0
    assert abs(run.position[0, -1] - 20.0) < 1e-3 and abs(run.position[1, -1] - 6.0) < 1e-3
    for i, rd in enumerate((blind.trolley, blind.bridge)):
        c = np.concatenate([[0.0], run.command[i]])
        assert np.abs(c).max() <= rd.design.drive.v_max * (1 + 1e-12)
        assert np.abs(np.diff(c)).max() <= rd.design.drive.a_max * rd.dt * (1 + 1e-9)
        assert ((run.status[i, -100:] & RUNTIME_STATUS["arrived"]) != 0).all()
    # the shaped moves stay on the line: the axes' travel in the line's ratio all the way
    travel = run.position - np.array([[2.0], [1.0]])
    assert np.abs(travel[0] * 5.0 - travel[1] * 18.0).max() < 0.02 * 18.0
    # while hoisting 18 -> 4 m the load comes to rest on both axes
    assert np.abs(run.load_offset[:, -300:]).max() < 0.05


def test_one_axis_on_the_spatial_chain_is_the_planar_run(xy, blind):
    # moving the trolley alone, the spherical chain swings in the x-z plane: the planar
    # chain's own compiled kernel and controller give the same run
    cmd = {"target_x": 14.0, "target_y": 0.0, "hoist_target": 8.0}
    run = run_two_axes(xy.plant(11.0), TwoAxisController(blind, 0.0, 0.0, 11.0), blind, 3000,
                       lambda k, t: cmd)
    flat = run_runtime(xy.plant(11.0), RuntimeController(blind.trolley, 0.0, 11.0), blind.trolley,
                       3000, lambda k, t, s: {"target": 14.0, "hoist_target": 8.0})
    assert np.max(np.abs(run.command[0] - flat.command)) < 1e-12
    assert np.max(np.abs(run.position[0] - flat.trolley)) < 1e-9
    assert np.max(np.abs(run.load_offset[0] - flat.load_offset)) < 1e-6
    assert np.abs(run.load_offset[1]).max() == 0.0 and np.abs(run.command[1]).max() == 0.0


def test_a_fault_on_one_axis_stops_both(xy, blind):
    faults = []

    def commands(k, t):
        return {"target_x": 15.0, "target_y": 5.0, "hoist_target": 11.0}
    # a diagonal (as the test above arrives), the bridge's encoder lost from 8 s
    c2 = TwoAxisController(blind, 0.0, 0.0, 11.0)
    x = y = 0.0
    for k in range(3000):
        bridge = math.nan if k * blind.dt >= 8.0 else y
        rx, ry, h, sx, sy = c2.step(TwoAxisInputs(x, bridge, 11.0, **commands(k, k * blind.dt)))
        x, y = x + rx * blind.dt, y + ry * blind.dt
        faults.append((sx, sy, rx, ry))
    sx, sy, rx, ry = (np.array(v) for v in zip(*faults))
    assert (sy & RUNTIME_STATUS["fault_stop"]).any()
    stopped = np.flatnonzero(sx & RUNTIME_STATUS["stopping"])
    assert stopped.size and stopped[0] * blind.dt < 8.0 + blind.trolley.position_timeout + 0.05
    assert abs(rx[-1]) < 1e-12 and abs(x - 15.0) > 1.0  # the trolley stopped short of its target


def test_the_command_line_runs_both_axes_or_says_why_not(tmp_path, capsys):
    f = tmp_path / "xy.toml"
    f.write_text(XY)
    assert main(["control", str(f), "--target", "12,5", "--sensor", "none", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert [a["axis"] for a in report["axes"]] == ["trolley", "bridge"]
    for a, target in zip(report["axes"], (12.0, 5.0)):
        assert abs(a["error_m"]) < 1e-3 and a["limits_held"] and a["target_m"] == target
    for argv, words in ((["--target", "12,9"], "bridge's runway [0, 8] m"),
                        (["--target", "12,5", "--box"], "--box is for one axis"),
                        (["--target", "1,2,3"], "--target takes X or X,Y")):
        assert main(["control", str(f), *argv]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and words in err[0]
    assert main(["control", str(EXAMPLE), "--target", "12,5"]) == 2
    assert "two axes need [drive] travel_y" in capsys.readouterr().err


def test_a_move_along_one_axis_costs_nothing_in_coupling(xy, blind):
    # in one vertical plane the spherical chain is the planar one: the replayed set-points
    # swing the load the same; the still axis's figures are all zero
    from antisway.control.two_axes_coupling import coupling_run
    got = coupling_run(blind, xy.plant(11.0), (0.0, 3.0), (14.0, 3.0),
                       lambda k, t: {"target_x": 14.0, "target_y": 3.0, "hoist_target": 11.0},
                       4500)
    x, y = got.axes
    assert x.swing > 0.05 and x.coupling < 1e-6 and x.error < 1e-3
    assert abs(x.residual - x.planar_residual) < 1e-6
    assert y.swing == y.coupling == y.residual == 0.0 and y.error < 1e-12
