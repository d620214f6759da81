"""Both travel axes in C: the generated ``antisway_crane`` step agrees with the Python
:class:`~antisway.control.two_axes.TwoAxisController` sample by sample, on the spatial chain
and on random streams of bad signals, and ``antisway export c`` writes it for a file with
a bridge."""
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from antisway.cli import main
from antisway.control.from_file import gust_wind, two_axis_design_of
from antisway.control.runtime import RUNTIME_STATUS
from antisway.control.two_axes import TwoAxisController, TwoAxisInputs
from antisway.control.two_axes_simulation import run_two_axes
from antisway.cranefile.reader import parse
from antisway.export.c_names import for_axis
from antisway.export.compiled_two_axes import build_c_two_axes
from gantry import EXAMPLE, needs_cc, scratch
from test_runtime import c_violations
from test_two_axes import XY

pytestmark = needs_cc


@pytest.fixture(scope="module")
def xy():
    return parse(XY)


def _built(cf, law):
    d = two_axis_design_of(cf, law=law)
    tmp = scratch(f"antisway_two_axes_{law}_")
    return d, build_c_two_axes(cf, d, tmp), Path(tmp)


@pytest.fixture(scope="module")
def lqr(xy):
    return _built(xy, "lqr")


@pytest.fixture(scope="module")
def mpc(xy):
    return _built(xy, "mpc")


def _agree(a, b):
    assert np.max(np.abs(a.command - b.command)) <= 1e-9
    assert np.max(np.abs(a.hoist_command - b.hoist_command)) <= 1e-9
    assert np.array_equal(a.status, b.status)


def test_the_renaming_leaves_the_shared_names_alone():
    text = ('#include "antisway_control.h"\nantisway_ctl_step(antisway_shaper *s); '
            "ANTISWAY_CTL_DT ANTISWAY_ST_OK antisway_push_rope(s) antisway_mpc_rate(p) "
            "antisway_profile ANTISWAY_CONTROL_H")
    assert for_axis(text, "bridge") == (
        '#include "antisway_bridge_control.h"\nantisway_bridge_ctl_step(antisway_shaper *s); '
        "ANTISWAY_BRIDGE_CTL_DT ANTISWAY_ST_OK antisway_push_rope(s) antisway_bridge_mpc_rate(p) "
        "antisway_bridge_profile ANTISWAY_BRIDGE_CONTROL_H")
    assert for_axis(text, None) == text


def test_a_diagonal_while_hoisting_and_a_gust_across_agree_in_c(xy, lqr):
    d, make, out = lqr
    cmd = lambda k, t: {"target_x": 22.0, "target_y": 7.0, "hoist_target": 4.0}  # noqa: E731
    wind = gust_wind(1500.0, 6.0, 1.0, 3.0)
    py = run_two_axes(xy.plant(18.0), TwoAxisController(d, 1.0, 0.5, 18.0), d, 6000, cmd,
                      wind=wind, start=(1.0, 0.5), seed=4)
    c = run_two_axes(xy.plant(18.0), make(1.0, 0.5, 18.0), d, 6000, cmd, wind=wind,
                     start=(1.0, 0.5), seed=4)
    _agree(py, c)
    assert abs(c.position[0, -1] - 22.0) < 1e-3 and abs(c.position[1, -1] - 7.0) < 1e-3
    for f in ("antisway_crane.c", "antisway_bridge_control.c"):
        assert c_violations((out / f).read_text()) == []


def test_the_mpc_of_both_axes_agrees_in_c_while_it_acts(xy, mpc):
    d, make, _ = mpc
    cmd = lambda k, t: {"target_x": 3.0, "target_y": 2.0, "hoist_target": 9.0}  # noqa: E731
    wind = gust_wind(2000.0, 1.0, 1.0, 2.0)  # at rest on target: the regulators act
    py = run_two_axes(xy.plant(9.0), TwoAxisController(d, 3.0, 2.0, 9.0), d, 1500, cmd,
                      wind=wind, start=(3.0, 2.0), seed=6)
    c = run_two_axes(xy.plant(9.0), make(3.0, 2.0, 9.0), d, 1500, cmd, wind=wind,
                     start=(3.0, 2.0), seed=6)
    _agree(py, c)
    assert (py.status[0] & RUNTIME_STATUS["acting"]).any()


def test_a_held_quick_stop_on_a_diagonal_damps_both_axes_in_python_and_c(xy, lqr):
    """``stop = 2`` at speed on a diagonal, held: each axis comes to rest and damps the
    swing the stop left along it, within its own band, the C as Python."""
    d, make, _ = lqr
    cmd = lambda k, t: {"target_x": 20.0, "target_y": 7.5, "hoist_target": 10.0,  # noqa: E731
                        "stop": 2 if t >= 9.0 else 0}
    py = run_two_axes(xy.plant(10.0), TwoAxisController(d, 1.0, 0.5, 10.0), d, 3000, cmd,
                      start=(1.0, 0.5), seed=4)
    c = run_two_axes(xy.plant(10.0), make(1.0, 0.5, 10.0), d, 3000, cmd, start=(1.0, 0.5), seed=4)
    _agree(py, c)
    k0 = int(9.0 / d.trolley.dt)
    for axis, rd in enumerate((d.trolley, d.bridge)):
        assert abs(py.command[axis, k0 - 1]) > 0.3  # it was moving
        assert (py.status[axis, k0 + 1:] & RUNTIME_STATUS["acting"]).any()
        moved = np.abs(py.position[axis, k0:] - py.position[axis, k0]).max()
        assert moved <= rd.stop_distances()["hold"]
    assert np.abs(py.load_offset[:, k0:]).max() > 0.2  # the stop left a swing
    assert np.abs(py.load_offset[:, -300:]).max() < 0.05  # damped while held


_num = st.one_of(st.floats(-5.0, 40.0), st.just(math.nan), st.just(math.inf))
_segment = st.fixed_dictionaries({
    "n": st.integers(20, 500),
    "mode": st.sampled_from([0, 0, 0, 1, 4]),
    "target_x": _num, "target_y": _num,
    "speed_x": st.one_of(st.floats(-1.5, 1.5), st.just(math.nan)),
    "speed_y": st.one_of(st.floats(-1.0, 1.0), st.just(math.inf)),
    "stop": st.sampled_from([0, 0, 0, 1, 2, 7, -1]),
    "hoist_target": st.one_of(st.floats(2.0, 20.0), st.just(math.nan)),
    "fault": st.sampled_from(["none", "none", "x_nan", "y_nan", "y_frozen", "rope_nan",
                              "rope_jump", "sway_huge"]),
})


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(segments=st.lists(_segment, min_size=1, max_size=6))
def test_every_bad_signal_gives_the_same_answers_in_c(lqr, segments):
    d, make, _ = lqr
    py, c = TwoAxisController(d, 2.0, 1.0, 11.0), make(2.0, 1.0, 11.0)
    x, y, rope, k = 2.0, 1.0, 11.0, 0
    for seg in segments:
        for _ in range(seg["n"]):
            enc = [x, y, rope]
            fault = seg["fault"]
            if fault == "x_nan":
                enc[0] = math.nan
            elif fault == "y_nan":
                enc[1] = math.nan
            elif fault == "y_frozen":
                enc[1] = 1.0
            elif fault == "rope_nan":
                enc[2] = math.nan
            elif fault == "rope_jump":
                enc[2] += 0.6
            frame = k % 5 == 0
            sway = 0.02 * math.sin(0.9 * k * d.dt) if frame else math.nan
            if fault == "sway_huge" and frame:
                sway = 80.0
            inp = TwoAxisInputs(*enc, sway_x=sway, sway_y=-sway, sway_age=2 if frame else -1,
                                mode=seg["mode"], target_x=seg["target_x"],
                                target_y=seg["target_y"], speed_x=seg["speed_x"],
                                speed_y=seg["speed_y"], hoist_target=seg["hoist_target"],
                                stop=seg["stop"])
            a, b = py.step(inp), c.step(inp)
            assert max(abs(a[i] - b[i]) for i in range(3)) <= 1e-9, (k, a, b)
            assert a[3:] == b[3:], (k, a, b)
            for v, rd in zip(a[:2], (d.trolley, d.bridge)):
                assert abs(v) <= rd.design.drive.v_max * (1 + 1e-12)
            x, y = x + a[0] * d.dt, y + a[1] * d.dt
            rope = min(max(rope + a[2] * d.dt, 1.0), 25.0)
            k += 1


def test_export_c_writes_both_axes_for_a_file_with_a_bridge(tmp_path, capsys):
    f = tmp_path / "xy.toml"
    f.write_text(XY)
    assert main(["export", "c", str(f), "--out", str(tmp_path / "xy")]) == 0
    said = capsys.readouterr().out
    assert "antisway_crane.[ch]" in said and "the bridge too" in said
    for name in ("antisway_crane.h", "antisway_crane.c", "antisway_bridge_control.h",
                 "antisway_bridge_control.c", "antisway_control.c"):
        assert (tmp_path / "xy" / name).is_file()
    assert main(["export", "c", str(EXAMPLE), "--out", str(tmp_path / "x")]) == 0
    assert not (tmp_path / "x" / "antisway_crane.c").exists()  # one axis: the trolley's alone
