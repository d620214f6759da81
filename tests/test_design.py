"""Designing from a crane file: the shaper, its report and its predictions."""
import json
from pathlib import Path

import numpy as np
import pytest

from antisway.cli import main
from antisway.config import load, parse
from antisway.design import design_shaper, design_summary, shaper_table
from antisway.shapers import multimode

EXAMPLES = Path(__file__).parent.parent / "examples"


def test_design_shaper_follows_the_file():
    cf = load(EXAMPLES / "gantry-hoisting.toml")
    s = design_shaper(cf)
    ref = multimode("zvd", cf.crane().natural_frequencies(), 0.0)
    np.testing.assert_allclose(s.times, ref.times)
    # the correction section scales the design frequencies
    text = (EXAMPLES / "gantry-hoisting.toml").read_text() + "\n[correction]\na1 = 1.02\na2 = 0.98\n"
    s2 = design_shaper(parse(text))
    ref2 = multimode("zvd", cf.crane().natural_frequencies() * np.array([0.98, 1.02]), 0.0)
    np.testing.assert_allclose(s2.times, ref2.times)


def test_table_at_its_points_equals_the_design():
    cf = load(EXAMPLES / "gantry-hoisting.toml")
    table = shaper_table(cf)
    for rope in (table.ropes[0], table.ropes[3]):
        t, a = table.impulses(rope)
        s = multimode("zvd", cf.crane(rope).natural_frequencies(), 0.0, prune_tol=None)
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
    from antisway.design import rope_filter

    cf = load(EXAMPLES / "gantry-hoisting.toml")
    table = shaper_table(cf)
    assert cf.rope_nominal in table.ropes
    for rope in table.ropes:
        a, b = table.filter(rope, cf.sample_time), rope_filter(cf, rope)
        np.testing.assert_array_equal(a.delays, b.delays)
        np.testing.assert_allclose(a.gains, b.gains, rtol=0, atol=1e-15)
    # and the digital filter still cancels both modes at the nominal length to a fraction
    # of a per cent (the linear split's error is O((omega dt)^2))
    f = rope_filter(cf)
    t = f.delays * f.dt
    om = cf.crane().natural_frequencies()
    residual = np.abs(np.sum(f.gains[:, None] * np.exp(1j * om[None, :] * t[:, None]), axis=0))
    assert np.all(residual < 0.005)
