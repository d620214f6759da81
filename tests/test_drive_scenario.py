"""``antisway control`` runs the drive's controller: the one ``export c`` generates, with
the file's law, and without hunting on the camera's noise at rest."""
import json
import math

import numpy as np
import pytest

from antisway.cli import main
from antisway.control.drive_scenario import drive_scenario, run_drive_scenario
from antisway.control.from_file import runtime_design_of
from antisway.export.compiled import build_c_controller
from gantry import cf, has, needs_cc  # noqa: F401 (fixtures)


@pytest.fixture(scope="module")
def gust_run(cf):
    """12 m, then a 3 kN gust on the load at rest (the file's MPC), 90 s."""
    sc = drive_scenario(cf, target=12.0, gust=(3000.0, 35.0, 2.0, 3.0), t_end=90.0)
    return sc, run_drive_scenario(sc, seed=3)


@needs_cc
def test_the_simulated_controller_is_the_exported_one_sample_by_sample(cf, gust_run, tmp_path):
    sc, (runs, _) = gust_run
    exported = runtime_design_of(cf)  # what `antisway export c` builds
    assert exported.law == sc.rd.law == "mpc"
    for name in ("Phi", "Gamma", "K", "Qd", "equilibrium"):
        assert np.array_equal(getattr(exported.design, name), getattr(sc.rd.design, name))
    assert np.array_equal(exported.modes.phases, sc.rd.modes.phases)
    make = build_c_controller(cf, exported, str(tmp_path))
    c = make(0.0, sc.start_rope)
    out = np.array([c.step(inp) for inp in runs.inputs[0]])
    assert has(runs.status[0], "acting").any() and has(runs.status[0], "engaged").any()
    # the MPC's solver stops at its tolerance (1e-7): the C and Python iterates agree to it
    assert np.max(np.abs(out[:, 0] - runs.commands[0])) <= 1e-7
    assert np.array_equal(out[:, 2].astype(int), runs.status[0])


def test_no_hunting_at_rest_and_a_gust_still_engages(cf, gust_run):
    # the camera of the example (1 cm, 10 Hz, 50 ms) with a seed of this test's own
    sc = drive_scenario(cf, target=12.0, t_end=120.0)
    runs, _ = run_drive_scenario(sc, seed=29)
    after = runs.time > runs.feedforward_end[0]
    assert after.sum() > 9000  # over 90 s at rest
    rms = math.sqrt(float(np.mean(runs.commands[0, after] ** 2)))
    assert rms < 2e-3  # m/s
    assert np.abs(runs.load_position[0, after] - 12.0).max() < 0.02
    # the gust: the law acts, and the load is back within +-50 mm
    _, (gusty, score) = gust_run
    assert has(gusty.status[0], "acting")[gusty.time > 35.0].any()
    assert np.isfinite(score["settling_time_s"][0])
    assert np.abs(gusty.load_position[0, -500:] - 12.0).max() < 0.05
    assert abs(gusty.trolley[0, -1] - 12.0) < 1e-3  # the make-up move returns it exactly


@pytest.mark.parametrize("args, law", [([], "mpc"), (["--controller", "lqr"], "lqr"),
                                        (["--mode", "feedforward"], "none")])
def test_control_json_names_what_ran(args, law, capsys):
    from gantry import EXAMPLE
    assert main(["control", str(EXAMPLE), "--target", "3", "--t-end", "25", "--json",
                 "--quiet"] + args) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["controller"] == law
    assert rep["feedforward"] == "rope-following ZVD shaper on a rigid-body profile"
    assert rep["engagement"].startswith("never" if law == "none" else "acting after the move")
    assert rep["limits_held"] and rep["trolley_error_m"] < 1e-3


def test_feedback_alone_is_refused_in_one_line(capsys):
    from gantry import EXAMPLE
    assert main(["control", str(EXAMPLE), "--mode", "feedback"]) == 2
    err = capsys.readouterr().err
    assert "--mode" in err and len(err.strip().splitlines()) == 1
