"""The MPC in Structured Text: the example's MPC exported for a PLC, its tables built by the
block at start-up, and the block agreeing with Python and C while the MPC acts."""

import numpy as np
import pytest

from antisway.control.from_file import gust_wind, runtime_design_of
from antisway.control.runtime import RUNTIME_STATUS, RuntimeController
from antisway.control.mpc_solver import admm_tables
from antisway.control.runtime_simulation import run_runtime
from antisway.export.compiled import build_c_controller
from antisway.export.st_controller import CONTROLLER_BLOCK, controller_pous
from antisway.export.st_model import st_text
from antisway.export.st_shaper import shaper_pous
from gantry import HAS_CC, cf, scratch  # noqa: F401 (fixture)
from st_eval import Program
from test_export_st_controller import _fb_step

pytestmark = pytest.mark.xdist_group("st_mpc")

#: Samples replayed: the regulator starts at 7.05 s (a period of frames first), then 12
#: programmes.
SAMPLES = 765


@pytest.fixture(scope="module")
def rd(cf):
    return runtime_design_of(cf, law="mpc")


@pytest.fixture(scope="module")
def program(cf, rd):
    return Program(*(st_text(p) for p in shaper_pous(cf) + controller_pous(rd, cf.crane.name)))


@pytest.fixture(scope="module")
def gust_inputs(cf, rd):
    run = run_runtime(cf.plant(11.0), RuntimeController(rd, 5.0, 11.0), rd, SAMPLES,
                      lambda k, t, s: {"target": 5.0, "hoist_target": 11.0},
                      wind=gust_wind(4000.0, 2.0, 2.0, 3.0), start=5.0, seed=2)
    return run.inputs


def test_the_block_builds_pythons_tables_at_start_up(program, rd):
    fb = program.instance(CONTROLLER_BLOCK)
    t = admm_tables(rd.design)
    for _ in range(t.points):
        fb(Trolley=5.0, Rope=11.0, Sway=0.0, SwayAge=-1, Mode=0, Target=5.0, Speed=0.0,
           HoistMode=0, HoistTarget=11.0, HoistSpeed=0.0, Stop=0, VMax=1.0, AMax=0.4)
    assert fb["MpcInit"] == t.points
    # the same kernels in the same order: the same numbers to the last bit
    assert fb["MpcM"].data == list(t.M) and fb["MpcG"].data == list(t.G)


@pytest.mark.skipif(not HAS_CC, reason="no C compiler")
def test_python_c_and_st_agree_while_the_mpc_acts(program, cf, rd, gust_inputs):
    fb = program.instance(CONTROLLER_BLOCK)
    first = gust_inputs[0]
    py = RuntimeController(rd, first.trolley, first.rope)
    c = build_c_controller(cf, rd, scratch())(first.trolley, first.rope)
    got = np.array([_fb_step(fb, inp) for inp in gust_inputs])
    want_py = np.array([py.step(inp) for inp in gust_inputs])
    want_c = np.array([c.step(inp) for inp in gust_inputs])
    status = want_py[:, 2].astype(int)
    acting = (status & RUNTIME_STATUS["acting"]) != 0
    assert acting.sum() >= 50 and not (status & RUNTIME_STATUS["mpc_fallback"]).any()
    for want in (want_py, want_c):
        assert np.max(np.abs(got[:, :2] - want[:, :2])) <= 1e-9
        assert np.array_equal(got[:, 2].astype(int), want[:, 2].astype(int))
    # the MPC's rate reached the drive's limit: the gust held it there
    assert np.abs(np.diff(want_py[acting, 0])).max() >= 0.99 * rd.design.drive.a_max * rd.dt


def test_calls_without_readings_build_the_tables_and_start_nothing(program, rd):
    # what the guide tells a PLC whose watchdog cannot allow the long first cycles: call
    # the block in the start-up task with Rope := 0.0
    fb = program.instance(CONTROLLER_BLOCK)
    n = admm_tables(rd.design).points
    for _ in range(n):
        fb(Trolley=5.0, Rope=0.0, Sway=0.0, SwayAge=-1, Mode=0, Target=5.0, Speed=0.0,
           HoistMode=0, HoistTarget=11.0, HoistSpeed=0.0, Stop=0, VMax=1.0, AMax=0.4)
        assert fb["TrolleySetpoint"] == 0.0 and fb["Status"] & RUNTIME_STATUS["fault_stop"]
    assert fb["MpcInit"] == n and not fb["Started"]
