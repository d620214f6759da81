"""Gusts the drive cannot cancel at once: every exportable law stays bounded and brings the
load back to rest, in Python and in the generated C, on the nonlinear chain.

A clipped LQR used to swing up from 2.5 kN on the example's 11 m rope (7.2 m of swing left
after 80 s); the bound checked here is the one a swing-up cannot meet: the load back within
+-50 mm of the target, and the trolley within 1 mm, at the end of the run.
"""
import json
import tempfile

import numpy as np
import pytest

from antisway.control.drive import Drive
from antisway.control.from_file import gust_wind, runtime_design_of
from antisway.control.runtime import RuntimeController
from antisway.control.runtime_laws import LqrLaw
from antisway.control.runtime_simulation import run_runtime
from antisway.export.compiled import build_c_controller
from antisway.cli import main
from gantry import EXAMPLE, HAS_CC, cf, needs_cc  # noqa: F401 (fixtures)

GUST_END = 7.0  # s: rising from 2 s over 2 s, gone 3 s later
STEPS = 8000    # 80 s at 10 ms


@pytest.fixture(scope="module")
def designs(cf):
    return {law: runtime_design_of(cf, law=law) for law in ("lqr", "mpc")}


def _gust_run(cf, rd, force, lag, make=None, corner=(1.0, 1.0), move=False, steps=STEPS):
    make = make or (lambda x, l: RuntimeController(rd, x, l))
    end = 17.0 if move else 5.0
    commands = (lambda k, t, s: {"target": end if t >= 1.0 else 5.0, "hoist_target": 11.0})
    run = run_runtime(cf.plant(11.0).scaled(*corner), make(5.0, 11.0), rd, steps, commands,
                      wind=gust_wind(force, 2.0, 2.0, 3.0), drive=Drive(cf.drive.v_max, cf.drive.a_max, lag),
                      start=5.0, seed=2)
    return run, end


def _assert_back_at_rest(run, end, cf):
    last = run.time >= run.time[-1] - 5.0
    assert np.abs(run.load_position[last] - end).max() < 0.05
    assert abs(run.trolley[-1] - end) < 1e-3
    c = np.concatenate([[0.0], run.command])
    assert np.abs(c).max() <= cf.drive.v_max + 1e-12
    assert np.abs(np.diff(c)).max() <= cf.drive.a_max * 0.01 + 1e-12


@pytest.mark.parametrize("law", ["lqr", "mpc"])
@pytest.mark.parametrize("force, lag", [(1000.0, 0.2), (2500.0, 0.2), (3000.0, 0.0), (4000.0, 0.4),
                                        (6000.0, 0.2), (6000.0, 0.4)])
def test_a_gust_at_rest_is_brought_back_to_rest(cf, designs, law, force, lag):
    run, end = _gust_run(cf, designs[law], force, lag)
    _assert_back_at_rest(run, end, cf)


def _back_within_the_band_after(run, end, t_from):
    """How long after ``t_from`` (s) the load is within 50 mm of ``end`` for good, s."""
    out = np.flatnonzero((np.abs(run.load_position - end) > 0.05) & (run.time >= t_from))
    return 0.0 if out.size == 0 else float(run.time[out[-1]] + 0.01 - t_from)


@pytest.mark.parametrize("law", ["lqr", "mpc"])
@pytest.mark.parametrize("force", [1000.0, 2000.0, 3000.0, 4000.0, 5000.0, 6000.0])
def test_a_gust_at_rest_is_back_within_50_mm_20_s_after_it_ends(cf, designs, law, force):
    """The nominal crane at the declared lag: the ring of frames starts from the first one,
    so the regulator meets the gust as it builds, and the damper wears it down at the limit
    with the trolley kept near its target."""
    run, end = _gust_run(cf, designs[law], force, cf.drive.lag, steps=4000)
    assert _back_within_the_band_after(run, end, GUST_END) <= 20.0


@pytest.mark.parametrize("law", ["lqr", "mpc"])
@pytest.mark.parametrize("corner", [(0.9, 1.1), (1.1, 0.9)])
def test_a_large_gust_during_a_move_at_the_box_corners(cf, designs, law, corner):
    run, end = _gust_run(cf, designs[law], 5000.0, 0.4, corner=corner, move=True)
    _assert_back_at_rest(run, end, cf)


@pytest.mark.parametrize("law", ["lqr", "mpc"])
@pytest.mark.parametrize("lag", [0.0, 0.4])
def test_a_move_after_a_large_gust_at_the_short_rope_heavy_payload_corner(cf, designs, law, lag):
    """Where a damper of twice the gain let the swing grow after the move (0.95 m at 130 s)."""
    rd = designs[law]
    run = run_runtime(cf.plant(11.0).scaled(0.9, 1.1), RuntimeController(rd, 5.0, 11.0), rd, 9000,
                      lambda k, t, s: {"target": 5.0 if t < 30.0 else 17.0, "hoist_target": 11.0},
                      wind=gust_wind(6000.0, 2.0, 2.0, 3.0), drive=Drive(cf.drive.v_max, cf.drive.a_max, lag),
                      start=5.0, seed=2)
    _assert_back_at_rest(run, 17.0, cf)


def test_the_damper_is_what_holds_the_saturated_lqr(cf, designs, monkeypatch):
    """Without the damper (the LQR clipped at a_max, as before) the 4 kN gust swings up."""
    rd = designs["lqr"]
    engaged = []
    real = LqrLaw.bounded

    def watched(self, starting, err, tab, omega, a_max):
        rate = real(self, starting, err, tab, omega, a_max)
        engaged.append(self.damping)
        return rate

    monkeypatch.setattr(LqrLaw, "bounded", watched)
    run, end = _gust_run(cf, rd, 4000.0, 0.2)
    _assert_back_at_rest(run, end, cf)
    assert any(engaged) and not engaged[-1]  # it damped, then handed back to the LQR

    def clipped(self, starting, err, tab, omega, a_max):
        return -float(tab["K"] @ err)  # the rate stage clips it at a_max

    monkeypatch.setattr(LqrLaw, "bounded", clipped)
    run, end = _gust_run(cf, rd, 4000.0, 0.2)
    assert np.abs(run.load_position[-500:] - end).max() > 1.0  # the old law's swing-up


def _regulator_starts(run) -> list:
    """When the regulator starts acting, s."""
    return list(run.time[1:][np.diff(run.has("acting").astype(int)) == 1])


def _calm_after_hand_back(cf, rd, make=None):
    """A 6 kN gust at rest at the long rope, heavy payload corner with no drive lag: the
    regulator hands back at about 38 s with the trolley still moving, and the brake after it
    used to be judged against a chain at rest; the nominal chain's phantom swing then started
    the regulator again every 20 to 100 s while the load stayed within 9 mm."""
    return _gust_run(cf, rd, 6000.0, 0.0, make=make, corner=(1.1, 1.1), steps=10000)


@pytest.mark.parametrize("law", ["lqr", "mpc"])
def test_the_regulator_does_not_start_again_on_a_calm_load_after_handing_back(cf, designs, law):
    run, end = _calm_after_hand_back(cf, designs[law])
    starts = _regulator_starts(run)
    assert len(starts) == 1 and 2.0 < starts[0] < GUST_END, starts
    after = run.time >= GUST_END + 40.0
    assert np.abs(run.load_position[after] - end).max() < 0.05
    assert np.abs(run.trolley[after] - end).max() < 1e-3


@pytest.fixture(scope="module")
def c_controllers(cf, designs):
    if not HAS_CC:
        pytest.skip("no C compiler")
    return {law: build_c_controller(cf, rd, tempfile.mkdtemp()) for law, rd in designs.items()}


@needs_cc
@pytest.mark.parametrize("law", ["lqr", "mpc"])
@pytest.mark.parametrize("force, lag", [(3000.0, 0.0), (6000.0, 0.2), (6000.0, 0.4)])
def test_the_c_controller_brings_a_gust_back_to_rest(cf, designs, c_controllers, law, force, lag):
    rd = designs[law]
    run, end = _gust_run(cf, rd, force, lag, make=c_controllers[law])
    _assert_back_at_rest(run, end, cf)
    py, _ = _gust_run(cf, rd, force, lag, steps=1500)  # the same law while it damps
    assert np.abs(run.command[:1500] - py.command).max() < 1e-8
    if lag == cf.drive.lag:
        assert _back_within_the_band_after(run, end, GUST_END) <= 20.0


# --- what the design prints: the limits each law was shown to hold ------------------------

def _holds_in_c(cf, rd, make_c, force, lag):
    """The law's C twin at rest mid-runway through the gust, judged here: the load within
    50 mm of the target from 20 s after the gust ends to 5 s later."""
    x0 = 0.5 * (rd.runway[0] + rd.runway[1])
    rope = cf.crane.rope_nominal
    run = run_runtime(cf.plant(rope), make_c(x0, rope), rd, 3201,
                      lambda k, t, s: {"target": x0, "hoist_target": rope},
                      wind=gust_wind(force, 2.0, 2.0, 3.0), drive=Drive(cf.drive.v_max, cf.drive.a_max, lag),
                      start=x0, seed=2)
    late = run.time >= GUST_END + 20.0
    return bool(np.all(np.abs(run.load_position[late] - x0) <= 0.05))


@needs_cc
@pytest.mark.parametrize("law", ["lqr", "mpc"])
def test_the_c_controller_does_not_start_again_on_a_calm_load_after_handing_back(
        cf, designs, c_controllers, law):
    run, _ = _calm_after_hand_back(cf, designs[law], make=c_controllers[law])
    assert len(_regulator_starts(run)) == 1


@needs_cc
def test_the_limits_the_design_prints_hold_in_c_and_the_next_gust_does_not(
        cf, designs, c_controllers, capsys):
    assert main(["design", str(EXAMPLE), "--json"]) == 0
    stated = {lim["law"]: lim for lim in json.loads(capsys.readouterr().out)["law_limits"]}
    assert sorted(stated) == ["lqr", "mpc"]
    weight = sum(float(np.sum(link.mass)) for link in cf.plant(11.0).links) * cf.crane.g
    for law, rd in designs.items():
        lim = stated[law]
        assert lim["weight_n"] == pytest.approx(weight) and lim["gust_n"] > 0.0
        make = c_controllers[law]
        assert _holds_in_c(cf, rd, make, lim["gust_n"], cf.drive.lag)
        for lag in (0.0, 2.0 * cf.drive.lag):
            assert _holds_in_c(cf, rd, make, lim["lag_gust_n"], lag)
        if lim["failed_n"] is not None:
            assert not _holds_in_c(cf, rd, make, lim["failed_n"], cf.drive.lag)


def test_a_crane_without_a_sway_sensor_claims_no_gust(cf):
    from antisway.control.law_limits import law_limits

    blind = runtime_design_of(cf, sensor="none")
    assert law_limits(cf, blind) is None
