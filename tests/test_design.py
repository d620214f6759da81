"""Designing from a crane file: the shaper, its report and its predictions."""
import json
from pathlib import Path

import numpy as np
import pytest

from antisway.cli import main
from antisway.cranefile.reader import load, parse
from antisway.cranefile.design import design_shaper, design_summary, shaper_table
from antisway.shapers import multimode

EXAMPLES = Path(__file__).parent.parent / "examples"


def test_design_shaper_follows_the_file():
    cf = load(EXAMPLES / "gantry-hoisting.toml")
    s = design_shaper(cf)
    ref = multimode("zvd", cf.plant().natural_frequencies(), 0.0)
    np.testing.assert_allclose(s.times, ref.times)
    # the correction section scales the design frequencies
    text = (EXAMPLES / "gantry-hoisting.toml").read_text() + "\n[correction]\na1 = 1.02\na2 = 0.98\n"
    s2 = design_shaper(parse(text))
    ref2 = multimode("zvd", cf.plant().natural_frequencies() * np.array([0.98, 1.02]), 0.0)
    np.testing.assert_allclose(s2.times, ref2.times)


def test_table_at_its_points_equals_the_design():
    cf = load(EXAMPLES / "gantry-hoisting.toml")
    table = shaper_table(cf)
    for rope in (table.ropes[0], table.ropes[3]):
        t, a = table.impulses(rope)
        s = multimode("zvd", cf.plant(rope).natural_frequencies(), 0.0, prune_tol=None)
        order = np.argsort(t, kind="stable")
        np.testing.assert_allclose(t[order], s.times, atol=1e-12)
        np.testing.assert_allclose(a[order], s.amplitudes, atol=1e-12)


def test_design_summary_predictions():
    cf = load(EXAMPLES / "overhead-point-mass.toml")
    summary = design_summary(cf)
    assert summary["worst_residual_deg"] >= summary["nominal_residual_deg"]
    corners = [p for p in summary["predictions"] if p["case"] == "box corner"]
    assert len(corners) == 2
    assert all(p["shaped_residual_deg"] < 0.1 * p["unshaped_residual_deg"] for p in summary["predictions"])
    assert sum(summary["digital"]["gains"]) == pytest.approx(1.0, abs=1e-12)


def test_cli_design_writes_the_report(tmp_path, capsys):
    out = tmp_path / "d"
    assert main(["design", str(EXAMPLES / "gantry-hoisting.toml"), "--out", str(out), "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["added_delay_s"] == pytest.approx(rep["shaper"]["duration_s"])
    for name in ("design.md", "design.json", "impulses.csv", "predictions.csv", "sensitivity.png"):
        assert (out / name).stat().st_size > 0
    assert main(["design", str(EXAMPLES / "gantry-hoisting.toml"), "--out", str(out)]) == 2
    assert "not empty" in capsys.readouterr().err


def test_one_rule_puts_impulses_onto_samples():
    # the rope table at any of its points is the filter designed directly at that length
    from antisway.cranefile.design import rope_filter

    cf = load(EXAMPLES / "gantry-hoisting.toml")
    table = shaper_table(cf)
    assert cf.crane.rope_nominal in table.ropes
    for rope in table.ropes:
        a, b = table.filter(rope, cf.controller.sample_time), rope_filter(cf, rope)
        np.testing.assert_array_equal(a.delays, b.delays)
        np.testing.assert_allclose(a.gains, b.gains, rtol=0, atol=1e-15)
    # and the digital filter still cancels both modes at the nominal length to a fraction
    # of a per cent (the linear split's error is O((omega dt)^2))
    f = rope_filter(cf)
    t = f.delays * f.dt
    om = cf.plant().natural_frequencies()
    residual = np.abs(np.sum(f.gains[:, None] * np.exp(1j * om[None, :] * t[:, None]), axis=0))
    assert np.all(residual < 0.005)


def test_two_axes_and_hoisting_during_the_move_are_reported(tmp_path):
    from antisway.cranefile.reader import load
    from antisway.cranefile.design import design_summary

    cf = load(Path(__file__).parent.parent / "examples" / "gantry-two-axes.toml")
    assert (cf.drive.travel, cf.drive.travel_y, cf.drive.v_max_y, cf.drive.a_max_y) == (12.0, 8.0, 0.6, 0.2)
    assert cf.drive.hoist_lengths == (18.0, 6.0)
    s = design_summary(cf)
    dg = s["diagonal"]
    assert dg["shaped_residual_deg"] < 0.05 * dg["unshaped_residual_deg"]
    # each axis at its own limits: the slower bridge sets the move time
    assert dg["unshaped_move_time_s"] == pytest.approx(8.0 / 0.6 + 0.6 / 0.2)
    rows = {r["method"]: r for r in s["hoisting"]}
    follow = rows["following the rope"]
    assert follow["residual_deg"] < 0.05 * rows["unshaped"]["residual_deg"]
    assert follow["residual_deg"] < min(rows["fixed at 18 m"]["residual_deg"],
                                        rows["fixed at 6 m"]["residual_deg"])
    assert follow["peak_command_m_s"] <= cf.drive.v_max * (1 + 1e-12)
    assert follow["position_error_m"] < 1e-3


@pytest.mark.parametrize("extra, message", [
    ("travel_x = 5.0\n", "drive.travel and drive.travel_x"),
    ("v_max_y = 0.5\n", "drive.v_max_y needs drive.travel_y"),
    ("hoist_during_move = true\n", "needs drive.hoist_speed"),
    ("hoist_speed = 0.5\nhoist_accel = 0.2\nhoist_during_move = true\nhoist_start_length = 30.0\n",
     "hoist_start_length must lie in the rope range"),
    ("hoist_start_length = 5.0\n", "needs drive.hoist_during_move = true"),
    ("hoist_during_move = 1\n", "true or false"),
])
def test_drive_keys_for_two_axes_and_hoisting_are_checked(extra, message):
    from antisway.cranefile.reader import ConfigError, parse

    text = """[crane]
rope_length = {min = 4.0, max = 18.0}
[payload]
type = "slender"
length = 3.0
[drive]
v_max = 1.0
a_max = 0.4
travel = 12.0
""" + extra + """[controller]
sample_time = 0.01
"""
    with pytest.raises(ConfigError, match=message):
        parse(text)
