"""The paper's study on reduced settings: properties, determinism, output safety."""
import json
import math

import numpy as np
import pytest

from antisway.cli import main
from antisway.files import OUTPUT_MARK, transactional_dir
from antisway.study.conditions import run_conditions
from antisway.study.settings import CONDITIONS, StudyConfig
from antisway.study.pipeline import reproduce, stage_robustness

PAPER_METHODS = ("original", "zvd", "dual-zvd", "corrected-dual-zvd")


def test_dual_zvd_at_zero_damping_beats_zvd_on_every_condition():
    cfg = StudyConfig(design_zetas=(0.0,), methods=("zvd", "dual-zvd"))
    res = run_conditions(cfg, (1.0, 1.0))
    for cond in CONDITIONS:
        r = {row.method: row for row in res.rows if row.condition == cond.number}
        assert r["dual-zvd"].residual_deg < r["zvd"].residual_deg
        assert r["original"].suppression_pct == 0.0


def test_same_seed_gives_byte_identical_robustness_csvs(tmp_path):
    cfg = StudyConfig(runs=4, conditions=CONDITIONS[:2], design_zetas=(0.0,),
                      methods=("zvd", "dual-zvd"))
    for name in ("a", "b"):
        (tmp_path / name).mkdir()
        stage_robustness(cfg, tmp_path / name, (1.0, 1.0), quiet=True)
    assert (tmp_path / "a" / "robustness.csv").read_bytes() == \
        (tmp_path / "b" / "robustness.csv").read_bytes()
    other = StudyConfig(runs=4, conditions=CONDITIONS[:2], design_zetas=(0.0,),
                        methods=("zvd", "dual-zvd"), seed=7)
    (tmp_path / "c").mkdir()
    stage_robustness(other, tmp_path / "c", (1.0, 1.0), quiet=True)
    assert (tmp_path / "c" / "robustness.csv").read_bytes() != \
        (tmp_path / "a" / "robustness.csv").read_bytes()


def test_robustness_perturbations_are_within_the_spread(tmp_path):
    cfg = StudyConfig(runs=20, conditions=CONDITIONS[:1], design_zetas=(0.0,), methods=("zvd",),
                      spread=0.1)
    rob = stage_robustness(cfg, tmp_path, (1.0, 1.0), quiet=True)
    assert np.all(np.abs(rob.factors - 1) <= 0.1)
    assert rob.residual_deg.shape == (1, 20, 2)


SMALL = dict(rope_min=1.0, rope_max=6.0, payload_min=0.5, payload_max=10.0, grid_step=0.5,
             runs=3, conditions=CONDITIONS[:2] + CONDITIONS[4:6], design_zetas=(0.2, 0.0),
             methods=PAPER_METHODS + ("zvd-com",))


def test_reproduce_end_to_end_on_a_small_study(tmp_path):
    out = tmp_path / "report"
    with transactional_dir(out) as d:
        headline = reproduce(StudyConfig(**SMALL), d, quiet=True)
    for name in ("index.html", "boundary.json", "calibration.json", "conditions.csv",
                 "robustness.csv", "boundary_grid.csv", "calibration.csv"):
        assert (out / name).stat().st_size > 0, name
    b = json.loads((out / "boundary.json").read_text())
    assert b["valid_count"] == headline["valid_count"] and set(b["curve"]) == \
        {"l_ref", "level", "amp1", "tau1", "amp2", "tau2"}
    # the threshold written is the curve written, evaluated independently here
    k = b["curve"]
    for l, lp in zip(b["threshold_rope_m"], b["threshold_payload_m"]):
        e1 = min(-(l - k["l_ref"]) / k["tau1"], 700.0)
        e2 = min(-(l - k["l_ref"]) / k["tau2"], 700.0)
        assert lp == pytest.approx(k["level"] + k["amp1"] * math.exp(e1) + k["amp2"] * math.exp(e2),
                                   rel=1e-12, abs=1e-9)
    c = json.loads((out / "calibration.json").read_text())
    assert {"a1", "a2", "phi1", "phi2", "b0", "b1", "b2", "rmse_improvement_pct"} <= set(c)
    header = (out / "conditions.csv").read_text().splitlines()[0].split(",")
    assert header[:7] == ["condition", "method", "design_zeta", "residual_deg", "peak_deg",
                          "suppression_pct", "move_time_s"]
    rows = (out / "conditions.csv").read_text().splitlines()[1:]
    assert len(rows) == 4 * 5 * 2  # conditions x methods x design dampings
    assert len((out / "robustness.csv").read_text().splitlines()) == 1 + 4 * 3
    page = (out / "index.html").read_text()
    assert "Choices" in page and "data:image/png;base64" in page and "paper" in page
    assert not list(tmp_path.glob(".report*"))  # no temporary directories left


def test_output_is_refused_when_not_empty_and_kept_when_interrupted(tmp_path):
    out = tmp_path / "r"
    out.mkdir()
    (out / "keep.txt").write_text("precious")
    with pytest.raises(ValueError, match="not empty"):
        with transactional_dir(out):
            raise AssertionError("a non-empty target must be refused before the block runs")
    with pytest.raises(ValueError, match="did not write"):
        with transactional_dir(out, force=True):
            raise AssertionError("--force must not replace what antisway did not write")
    assert [p.name for p in out.iterdir()] == ["keep.txt"]
    assert (out / "keep.txt").read_text() == "precious"
    own = tmp_path / "own"
    with transactional_dir(own) as d:
        (d / "old.csv").write_text("first run")
    with pytest.raises(KeyboardInterrupt):
        with transactional_dir(own, force=True) as d:
            (d / "half.csv").write_text("partial")
            raise KeyboardInterrupt
    assert sorted(p.name for p in own.iterdir()) == [OUTPUT_MARK, "old.csv"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["own", "r"]
    with transactional_dir(own, force=True) as d:
        (d / "new.csv").write_text("done")
    assert sorted(p.name for p in own.iterdir()) == [OUTPUT_MARK, "new.csv"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["own", "r"]


def test_cli_study_commands_refuse_bad_input(tmp_path, capsys):
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "x").write_text("x")
    for argv in (["reproduce", "--out", str(tmp_path / "full")],
                 ["robustness", "--runs", "0", "--out", str(tmp_path / "a")],
                 ["robustness", "--spread", "2", "--out", str(tmp_path / "b")],
                 ["boundary", "--step", "-1", "--out", str(tmp_path / "c")],
                 ["reproduce", "--accel-fraction", "0.7", "--out", str(tmp_path / "d")],
                 ["robustness", "--calibration", str(tmp_path / "missing.json"),
                  "--out", str(tmp_path / "e")]):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["full"]


def test_cli_boundary_writes_its_files(tmp_path, capsys):
    out = tmp_path / "b"
    rc = main(["boundary", "--quiet", "--out", str(out), "--rope-min", "1", "--rope-max", "6",
               "--payload-max", "12"])
    assert rc == 0
    assert json.loads((out / "boundary.json").read_text())["valid_count"] > 0
    assert (out / "figures" / "boundary_map.png").exists()


def test_the_extended_study_end_to_end(tmp_path):
    out = tmp_path / "ext"
    assert main(["study", "extended", "--quiet", "--out", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == [
        OUTPUT_MARK, "diagonal.csv", "extended.json", "hoisting.csv", "index.html", "model_error.csv",
        "wind.csv"]
    data = json.loads((out / "extended.json").read_text())
    models = {r["model"]: r for r in data["model_error"]}
    true = models["hook block + tapered pile (true)"]
    assert true["error_omega1_pct"] == 0.0 and true["residual_pct_of_unshaped"] < 1e-3
    # the rod is closer to the tapered pile than a point mass at the rope's end
    assert models["uniform rod (the paper's model)"]["residual_on_true_rig_deg"] < \
        models["point mass at the rope's end"]["residual_on_true_rig_deg"]
    follow = [r for r in data["hoisting"] if r["method"] == "following, planned"]
    assert len(follow) == 6 and max(r["residual_pct"] for r in follow) < 5.0
    for r in data["wind"]:
        assert r["residual_deg"] > 100 * r["residual_still_air_deg"]  # feedforward can't see it
    shaped = [r for r in data["diagonal"] if r["case"].endswith("shaped per axis")]
    assert len(shaped) == 2
    assert all(max(r["residual_x_deg"], r["residual_y_deg"]) < 0.01 for r in shaped)
    assert main(["study", "extended", "--quiet", "--out", str(out)]) == 2  # not empty
