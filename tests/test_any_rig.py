"""Any rig and any shaper family through every workflow, with nothing but the registries.

The three-link rig (hook block, slings, slender pile) lives in ``plants/rigged.py``, one
registry line and ``examples/rigged-pile.toml``; each workflow is checked against a
computation made another way. A shaper family and a plant registered at run time are found
by the CLI, crane files, sweeps and the planner.
"""
import json
import warnings
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg
from hypothesis import given, settings
from hypothesis import strategies as st

from antisway.simulation import metrics
from antisway.cli import main
from antisway.cranefile.reader import ConfigError, load, parse
from antisway.motion import AccelCommand, TrapezoidalMove, shape
from antisway.planning.plan import shaped_moves
from antisway.plants import PLANTS, Field, PlantType, build_plant
from antisway.plants.chain import Link, PendulumChain
from antisway.shapers import FAMILIES, Family, design_for_crane, zv
from antisway.simulation.simulate import simulate
from antisway.cranefile.sweep import evaluate_point, parse_spec

PILE = Path(__file__).parent.parent / "examples" / "rigged-pile.toml"


def _hand_frequencies(rope, hook, rigging, length, mass, g=9.81):
    """The three-link rig's linear modes from its Lagrangian, written out by hand.

    Hook x = l0 th0, pile centre x = l0 th0 + l1 th1 + (L/2) th2:
    T = m_h (l0 th0')^2 / 2 + m (v . th')^2 / 2 + J th2'^2 / 2 with v = (l0, l1, L/2),
    V = g (m_h l0 th0^2 + m (l0 th0^2 + l1 th1^2 + L/2 th2^2)) / 2.
    """
    v = np.array([rope, rigging, length / 2])
    M = mass * np.outer(v, v)
    M[0, 0] += hook * rope ** 2
    M[2, 2] += mass * length ** 2 / 12
    K = g * np.diag([(hook + mass) * rope, mass * rigging, mass * length / 2])
    return np.sqrt(scipy.linalg.eigh(K, M, eigvals_only=True))


def run(capsys, *argv):
    rc = main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


def test_the_rig_is_one_module_and_one_registry_line():
    spec = PLANTS["rigged-rod"]
    assert spec.build.__module__ == "antisway.plants.rigged"
    assert spec.sweep_length == "length" and spec.selected_by == {"--rigging", "--payload"}


def test_modes_from_the_file_and_the_flags_are_the_hand_derived_ones(capsys):
    want = _hand_frequencies(12.0, 500.0, 2.0, 6.0, 3000.0)
    rc, out, _ = run(capsys, "modes", "--config", str(PILE), "--json")
    assert rc == 0
    got = [m["omega_rad_s"] for m in json.loads(out)["modes"]]
    np.testing.assert_allclose(got, want, rtol=1e-10)
    rc, out, _ = run(capsys, "modes", "--rope", "12", "--rigging", "2", "--payload", "6",
                     "--hook-mass", "500", "--payload-mass", "3000", "--json")
    assert rc == 0
    np.testing.assert_allclose([m["omega_rad_s"] for m in json.loads(out)["modes"]], want, rtol=1e-10)


def test_a_chain_listed_link_by_link_is_the_same_rig():
    links = """[crane]
rope_length = 12.0
[payload]
type = "chain"
[[payload.link]]
length = 2.0
[[payload.link]]
length = 6.0
mass = 3000.0
centre = 3.0
inertia = 9000.0
[hook]
mass = 500.0
[drive]
v_max = 1.0
a_max = 0.4
[controller]
sample_time = 0.01
"""
    cf = parse(links)
    np.testing.assert_allclose(cf.plant().natural_frequencies(),
                               _hand_frequencies(12.0, 500.0, 2.0, 6.0, 3000.0), rtol=1e-10)
    with pytest.raises(ConfigError, match=r"payload\.link\[1\]\.centre"):
        parse(links.replace("centre = 3.0", "centre = -1.0"))
    with pytest.raises(ConfigError, match=r"payload\.link\[0\]\.colour"):
        parse(links.replace("length = 2.0", "length = 2.0\ncolour = 1"))
    with pytest.raises(ConfigError, match=r"correction\.factors must be a list of 3"):
        parse(links + "[correction]\nfactors = [1.0, 1.0]\n")
    with pytest.raises(ConfigError, match=r"correction\.a1 and a2 name the two modes"):
        parse(links + "[correction]\na1 = 1.01\n")


def test_design_shapes_all_three_modes_and_its_prediction_holds(capsys):
    cf = load(PILE)
    rc, out, _ = run(capsys, "design", str(PILE), "--json")
    assert rc == 0
    rep = json.loads(out)
    designed = sorted(m["omega_rad_s"] for m in rep["shaper"]["modes"])
    np.testing.assert_allclose(designed, _hand_frequencies(cf.crane.rope_nominal, 500.0, 2.0, 6.0, 3000.0),
                               rtol=1e-10)
    # the nominal prediction, checked on the linear model in closed form: the shaped full-speed
    # move leaves (almost) nothing, the unshaped one several degrees
    move = TrapezoidalMove.from_limits(12.0, 1.0, 0.4)
    crane = cf.plant()
    lin = simulate(crane, [move.command(), shape(move, design_for_crane("zvd", crane, prune_tol=None))],
                   60.0, model="linear")
    res = np.degrees(metrics.residual_swing(lin, 30.0))
    assert res[0] > 1.0 and res[1] < 1e-6
    assert rep["nominal_residual_deg"] < 1e-3 and rep["worst_residual_deg"] < 0.1


def test_plan_json_is_sway_free_when_simulated_again(capsys):
    cf = load(PILE)
    rc, out, _ = run(capsys, "plan", str(PILE), "--json", "--no-compare")
    assert rc == 0
    rep = json.loads(out)
    t, a = np.array(rep["time_s"]), np.array(rep["accel"])
    assert np.all(np.abs(a) <= cf.drive.a_max * (1 + 1e-12))
    assert np.all(np.abs(rep["velocity"]) <= cf.drive.v_max * (1 + 1e-9))
    assert rep["position"][-1] == pytest.approx(cf.drive.travel, abs=1e-9)
    # the sampled accelerations held over each sample, on the nonlinear chain at the corners
    cmd = AccelCommand(np.append(t, t[-1] + cf.controller.sample_time)[: a.size + 1], a[: t.size],
                       np.zeros(min(a.size, t.size)))
    corners = cf.plant().scaled(np.array([0.9, 1.0, 1.1, 0.9, 1.1]),
                                np.array([0.9, 1.0, 1.1, 1.1, 0.9]))
    r = simulate(corners, cmd, cmd.end_time + 30.0)
    assert np.degrees(np.max(metrics.residual_swing(r, 30.0))) <= 0.1 * 1.02


def test_simulate_while_hoisting_reports_what_the_library_computes(capsys):
    from antisway.motion import HoistMove

    rc, out, _ = run(capsys, "simulate", "--config", str(PILE), "--rope", "18", "--distance", "12",
                     "--move-time", "15", "--shaper", "zvd", "--hoist-to", "4", "--hoist-time",
                     "14", "--json")
    assert rc == 0
    rep = json.loads(out)
    crane = build_plant("rigged-rod", 18.0, hook_mass=500.0, rigging=2.0, length=6.0, mass=3000.0)
    cmd = shape(TrapezoidalMove(12.0, 15.0, 3.0),
                design_for_crane("zvd", crane, 0.0, 0.05))
    hoist = HoistMove(18.0, 4.0, 14.0, 2.8)
    r = simulate(crane, cmd, max(cmd.end_time, hoist.end_time) + 30.0, hoist=hoist)
    assert rep["inputs"] == ["trolley", "hoist"]
    assert rep["residual_swing_deg"] == pytest.approx(
        float(np.degrees(metrics.residual_swing(r, 30.0))), rel=1e-9)


def test_a_sweep_point_is_the_simulation_by_hand():
    spec = parse_spec(PILE.read_text())
    assert spec.n_points == 36
    i = next(i for i in range(spec.n_points) if spec.point(i) == {
        "rope": 20.0, "payload": 4.0, "hook_mass": 500.0, "travel": 12.0, "speed": 1.0,
        "shaper": "zvd", "spread": 0.0})
    row = evaluate_point(spec, i)
    crane = PendulumChain([Link(20.0, 500.0), Link(2.0, 0.0), Link(4.0, 3000.0, 2.0, 3000.0 * 16 / 12)])
    cmd = shape(TrapezoidalMove.from_limits(12.0, 1.0, 0.4),
                design_for_crane("zvd", crane, 0.0, 0.05, prune_tol=1e-3))
    r = simulate(crane, cmd, cmd.end_time + 30.0)
    assert row["error"] is None
    assert row["residual_max_deg"] == pytest.approx(float(np.degrees(metrics.residual_swing(r, 30.0))),
                                                    rel=1e-9)


def test_identify_with_the_file_gives_a_factor_per_mode(tmp_path, capsys):
    true = build_plant("rigged-rod", 12.0, hook_mass=500.0, rigging=2.0, length=6.3, mass=3000.0)
    r = simulate(true, TrapezoidalMove(2.0, 3.0, 0.6), 63.0, dt=0.05)
    keep = r.time >= 3.0
    log = tmp_path / "log.csv"
    log.write_text("t,theta\n" + "".join(f"{a:.4f},{b:.10e}\n" for a, b in zip(r.time[keep],
                                                                             r.theta3[keep])))
    rc, out, _ = run(capsys, "identify", str(log), "--config", str(PILE), "--rope", "12",
                     "--modes", "2", "--json")
    assert rc == 0
    rep = json.loads(out)
    model = _hand_frequencies(12.0, 500.0, 2.0, 6.0, 3000.0)
    want = _hand_frequencies(12.0, 500.0, 2.0, 6.3, 3000.0) / model
    c = rep["correction"]
    assert c["matched_modes"] == [0, 1] and c["factors"][2] == 1.0
    np.testing.assert_allclose(c["factors"][:2], want[:2], rtol=3e-3)


# --- registered at run time --------------------------------------------------------------

def _zv_twice(omega, zeta=0.0, vtol=0.05):
    s = zv(omega, zeta)
    return s * s


@pytest.fixture
def new_family(monkeypatch):
    fam = Family("zv-twice", _zv_twice, "ZV convolved with itself", in_comparison=True)
    monkeypatch.setitem(FAMILIES, "zv-twice", fam)
    return fam


def test_a_family_added_at_run_time_is_in_the_cli_files_sweep_and_planner(new_family, capsys):
    # ZV twice is ZVD for an undamped mode: amplitudes 1/4, 1/2, 1/4 at 0, T/2, T
    rc, out, _ = run(capsys, "shaper", "zv-twice", "--omega", "2.0", "--json")
    assert rc == 0
    rep = json.loads(out)
    np.testing.assert_allclose(rep["amplitudes"], [0.25, 0.5, 0.25], atol=1e-12)
    np.testing.assert_allclose(rep["times_s"], [0.0, np.pi / 2, np.pi], atol=1e-12)
    text = PILE.read_text().replace('shaper = "zvd"      # on all three modes', 'shaper = "zv-twice"')
    text = text.replace('shaper = ["none", "zvd", "triangle-smoother"]', 'shaper = ["zv-twice"]')
    cf = parse(text)
    assert cf.design.shaper == "zv-twice"
    spec = parse_spec(text)
    row = evaluate_point(spec, 0)
    assert row["shaper"] == "zv-twice" and row["error"] is None
    twin = spec.point(0) | {"shaper": "zvd"}
    assert row["residual_max_deg"] == pytest.approx(evaluate_point(
        spec.__class__(spec.crane, tuple((k, (twin[k],)) for k, _ in spec.axes)), 0)["residual_max_deg"],
        rel=1e-6)
    rows = shaped_moves(build_plant("point-mass", 6.0), 4.0, 1.0, 0.5, 0.05, 0.05)
    assert {"zv-twice", "zvd", "robust"} <= {r["shaper"] for r in rows}


def test_a_plant_added_at_run_time_is_in_files_flags_and_sweeps(monkeypatch, capsys):
    def twin(rope, span, mass=1.0, hook_mass=0.0, g=9.81):
        return PendulumChain([Link(rope, hook_mass), Link(span, mass), Link(span, mass)], g)

    spec = PlantType("twin-load", twin, {"span": Field("m", flag="--span"),
                                         "mass": Field("kg", 1.0, "mass", "--payload-mass"),
                                         "hook_mass": Field("kg", 0.0, "hook", "--hook-mass")},
                     {"span": 1.0}, "two equal loads in series", frozenset({"--span"}), "span")
    monkeypatch.setitem(PLANTS, "twin-load", spec)
    want = twin(8.0, 1.5, 200.0, 50.0).natural_frequencies()
    rc, out, _ = run(capsys, "modes", "--rope", "8", "--span", "1.5", "--payload-mass", "200",
                     "--hook-mass", "50", "--json")
    assert rc == 0
    np.testing.assert_allclose([m["omega_rad_s"] for m in json.loads(out)["modes"]], want, rtol=1e-12)
    text = PILE.read_text().replace('type = "rigged-rod"', 'type = "twin-load"')
    text = text.replace("rigging = 2.0", "span = 1.5").replace("length = 6.0       # m, the pile\n", "")
    text = text.replace("mass = 3000.0", "mass = 200.0").replace("mass = 500.0", "mass = 50.0")
    cf = parse(text)
    np.testing.assert_allclose(cf.plant(8.0).natural_frequencies(), want, rtol=1e-12)
    sweep = parse_spec(text)
    assert dict(sweep.axes)["payload"] == (4.0, 6.0)  # the payload axis varies the span
    i = next(i for i in range(sweep.n_points) if sweep.point(i)["payload"] == 6.0)
    assert evaluate_point(sweep, i)["error"] is None
    with pytest.raises(ConfigError, match=r"payload\.length does not apply"):
        parse(text.replace("span = 1.5", "span = 1.5\nlength = 2.0"))


_LINK = st.fixed_dictionaries({"length": st.floats(-1.0, 30.0)}, optional={
    "mass": st.floats(-10.0, 5e3), "centre": st.floats(-1.0, 30.0),
    "inertia": st.floats(-1.0, 1e4), "damping": st.floats(-1.0, 100.0)})


@settings(max_examples=60, deadline=None)
@given(st.lists(_LINK, min_size=1, max_size=4), st.floats(0.0, 2000.0))
def test_fuzzed_link_tables_give_a_valid_chain_or_a_clear_error(links, hook):
    body = "".join("[[payload.link]]\n" + "".join(f"{k} = {v!r}\n" for k, v in link.items())
                   for link in links)
    text = (f"[crane]\nrope_length = 10.0\n[payload]\ntype = \"chain\"\n{body}[hook]\n"
            f"mass = {hook!r}\n[drive]\nv_max = 1.0\na_max = 0.4\n[controller]\nsample_time = 0.01\n")
    try:
        cf = parse(text)
    except ConfigError as err:
        # a key named with its range, or (a link too short for its inertia) the rig's
        # frequencies outside what a shaper is designed for, with what to change
        assert str(err).startswith(("payload", "hook", "the rig's swing frequencies")), str(err)
        return
    w = cf.plant().natural_frequencies()
    assert w.shape == (len(links) + 1,) and np.all(np.isfinite(w)) and np.all(w > 0)


def test_a_link_too_light_to_move_the_top_has_finite_modes_without_a_warning():
    # a mode the top link takes no part in had a shape scaled by its zero top angle
    text = ("[crane]\nrope_length = 10.0\n[payload]\ntype = \"chain\"\n[[payload.link]]\n"
            "length = 1.0\nmass = 1.0\ninertia = 2.0\n[[payload.link]]\nlength = 1.0\n"
            "mass = 1.2916839098539174e-95\n[hook]\nmass = 0.0\n[drive]\nv_max = 1.0\n"
            "a_max = 0.4\n[controller]\nsample_time = 0.01\n")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        chain = parse(text).plant()
        w = chain.natural_frequencies()
        shapes = chain._eig()[1]
    M, K = chain.mass_matrix(), chain.g * np.diag(chain.gravity_moments())
    assert np.allclose(w, np.sqrt(scipy.linalg.eigh(K, M, eigvals_only=True)), rtol=1e-9)
    assert np.all(np.isfinite(shapes))
