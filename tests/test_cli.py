"""The command line: output matches the library, bad input is one line and exit 2."""
import json

import numpy as np
import pytest

from antisway import PointMassCrane, SlenderPayloadCrane
from antisway.cli import main


def run(capsys, *argv):
    rc = main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


def test_modes_json_matches_library(capsys):
    rc, out, _ = run(capsys, "modes", "--rope", "3", "--payload", "3", "--json")
    assert rc == 0
    rep = json.loads(out)
    om = SlenderPayloadCrane(3, 3).natural_frequencies()
    assert [m["omega_rad_s"] for m in rep["modes"]] == pytest.approx(om, rel=1e-15)
    assert rep["modes"][0]["frequency_hz"] == pytest.approx(om[0] / (2 * np.pi))
    assert rep["modes"][1]["paper_name"] == "omega1"


def test_modes_table_for_point_mass(capsys):
    rc, out, _ = run(capsys, "modes", "--rope", "4")
    assert rc == 0
    om = PointMassCrane(4).natural_frequencies()[0]
    assert f"{om:.5f}" in out and "Point-mass" in out


@pytest.mark.parametrize("argv", [
    ["modes", "--rope", "-3", "--payload", "3"],
    ["modes", "--rope", "3", "--payload", "0"],
    ["modes", "--rope", "nan"],
    ["modes", "--rope", "abc"],
    ["modes"],
    ["nosuchcommand"],
])
def test_bad_input_is_one_line_and_exit_2(capsys, argv):
    rc, out, err = run(capsys, *argv)
    assert rc == 2
    assert out == ""
    assert len(err.strip().splitlines()) == 1
    assert "Traceback" not in err


def test_shaper_json_matches_library(capsys):
    from antisway.shapers import multimode

    rc, out, _ = run(capsys, "shaper", "zvd", "--omega", "1.5", "--omega", "5.5", "--zeta", "0.2",
                     "--json")
    assert rc == 0
    rep = json.loads(out)
    ref = multimode("zvd", [1.5, 5.5], 0.2)
    np.testing.assert_allclose(rep["times_s"], ref.times)
    np.testing.assert_allclose(rep["amplitudes"], ref.amplitudes)
    assert max(rep["residual_at_design"]) < 1e-12


def test_shaper_hz_option_converts(capsys):
    from antisway.shapers import zv

    rc, out, _ = run(capsys, "shaper", "zv", "--omega", "0.5", "--hz", "--json")
    assert json.loads(out)["duration_s"] == pytest.approx(zv(np.pi).duration)


def test_shaper_plot_is_written(tmp_path, capsys):
    target = tmp_path / "sens.png"
    rc, out, _ = run(capsys, "shaper", "ei", "--omega", "2", "--plot", str(target))
    assert rc == 0 and target.stat().st_size > 1000
    assert target.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert [p.name for p in tmp_path.iterdir()] == ["sens.png"]  # no temp file left


@pytest.mark.parametrize("argv", [
    ["shaper", "zvd", "--omega", "0"],
    ["shaper", "zvd", "--omega", "1", "--zeta", "1.2"],
    ["shaper", "ei", "--omega", "1", "--vtol", "2"],
    ["shaper", "si", "--omega", "1"],
    ["shaper", "si", "--omega", "1", "--omega", "1"],
    ["shaper", "bogus", "--omega", "1"],
    ["shaper", "zvd", "--omega", "1", "--plot", "/no/such/dir/x.png"],
])
def test_shaper_bad_input(capsys, argv):
    rc, out, err = run(capsys, *argv)
    assert rc == 2 and out == "" and len(err.strip().splitlines()) == 1


def test_simulate_json_matches_library(capsys):
    from antisway.simulation.metrics import peak_swing, residual_swing
    from antisway.motion import TrapezoidalMove, shape
    from antisway.shapers import multimode
    from antisway.simulation.simulate import simulate

    rc, out, _ = run(capsys, "simulate", "--rope", "10", "--payload", "3", "--distance", "9",
                     "--move-time", "6", "--shaper", "zvd", "--zeta", "0.2", "--json")
    assert rc == 0
    rep = json.loads(out)
    crane = SlenderPayloadCrane(10, 3)
    cmd = shape(TrapezoidalMove(9, 6, 1.2), multimode("zvd", crane.natural_frequencies(), 0.2))
    r = simulate(crane, cmd, cmd.end_time + 30)
    assert rep["residual_swing_deg"] == pytest.approx(np.degrees(residual_swing(r)), rel=1e-9)
    assert rep["peak_swing_deg"] == pytest.approx(np.degrees(peak_swing(r)), rel=1e-9)
    assert rep["move_time_s"] == pytest.approx(cmd.end_time)


def test_simulate_table_and_plot(tmp_path, capsys):
    rc, out, _ = run(capsys, "simulate", "--rope", "4", "--distance", "2", "--move-time", "3",
                     "--linear", "--plot", str(tmp_path / "s.png"))
    assert rc == 0 and "residual swing" in out and "linear model" in out
    assert (tmp_path / "s.png").exists()


@pytest.mark.parametrize("argv", [
    ["simulate", "--rope", "3", "--distance", "-2", "--move-time", "3"],
    ["simulate", "--rope", "3", "--distance", "2", "--move-time", "3", "--accel-time", "2"],
    ["simulate", "--rope", "3", "--distance", "2", "--move-time", "0"],
    ["simulate", "--rope", "3", "--distance", "2", "--move-time", "3", "--shaper", "zzz"],
    ["simulate", "--rope", "3", "--distance", "2"],
])
def test_simulate_bad_input(capsys, argv):
    rc, out, err = run(capsys, *argv)
    assert rc == 2 and out == "" and len(err.strip().splitlines()) == 1


def test_shaper_robust_compares_with_dual_designs(capsys):
    from antisway.shapers import worst_residual_over_box

    rc, out, _ = run(capsys, "shaper", "robust", "--rope", "3", "--payload", "3", "--json")
    assert rc == 0
    rep = json.loads(out)
    rows = {r["design"]: r for r in rep["comparison"]}
    assert rows["robust"]["duration_s"] < rows["multi-zvd"]["duration_s"]
    assert rows["robust"]["worst_residual_over_box"] <= 0.05
    from antisway.shapers import Shaper

    s = Shaper(np.array(rep["times_s"]), np.array(rep["amplitudes"]))
    assert worst_residual_over_box(s, SlenderPayloadCrane(3, 3), 0.1) <= 0.05


def test_modes_of_a_hook_and_load_rig(capsys):
    from antisway import PendulumChain

    rc, out, _ = run(capsys, "modes", "--rope", "9", "--rigging", "2", "--hook-mass", "0.5",
                     "--payload-mass", "3", "--json")
    assert rc == 0
    rep = json.loads(out)
    om = PendulumChain.hook_and_load(9.0, 0.5, 2.0, 3.0).natural_frequencies()
    assert [m["omega_rad_s"] for m in rep["modes"]] == pytest.approx(om, rel=1e-12)
    assert [k["mass_kg"] for k in rep["links"]] == [0.5, 3.0]


def test_simulate_with_hoist_and_wind_matches_the_library(capsys):
    from antisway import Wind
    from antisway.simulation import metrics
    from antisway.motion import HoistMove, TrapezoidalMove
    from antisway.simulation.simulate import simulate

    rc, out, _ = run(capsys, "simulate", "--rope", "12", "--payload", "3", "--distance", "6",
                     "--move-time", "8", "--hoist-to", "6", "--hoist-time", "10", "--wind", "0.5",
                     "--json")
    assert rc == 0
    rep = json.loads(out)
    assert rep["inputs"] == ["trolley", "hoist", "wind"]
    r = simulate(SlenderPayloadCrane(12.0, 3.0), TrapezoidalMove(6.0, 8.0, 1.6), 40.0,
                 hoist=HoistMove(12.0, 6.0, 10.0, 2.0), wind=Wind(0.5))
    assert rep["residual_swing_deg"] == pytest.approx(
        float(np.degrees(metrics.residual_swing(r, 30.0))), rel=1e-9)


@pytest.mark.parametrize("argv", [
    ["simulate", "--rope", "12", "--distance", "6", "--move-time", "8", "--hoist-to", "6"],
    ["simulate", "--rope", "3", "--distance", "6", "--move-time", "8", "--hoist-to", "0.2",
     "--hoist-time", "4"],
    ["modes", "--rope", "9", "--rigging", "2"],
    ["modes", "--rope", "9", "--taper", "3"],
    ["modes", "--rope", "9", "--hook-mass", "3"],
    ["modes", "--rope", "9", "--payload", "3", "--taper", "1,-2"],
])
def test_bad_rig_and_hoist_arguments_are_one_line(capsys, argv):
    rc, out, err = run(capsys, *argv)
    assert rc == 2 and out == "" and len(err.strip().splitlines()) == 1
