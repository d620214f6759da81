"""The jerk limit: the fastest S-curve, the planner's piecewise-linear acceleration (jerk
bounded at every instant, speed within its limit between the block edges), its hat-function
phasors and chain gradient, S-curves shaped at the limits beside trapezoids; and the
correction factors as an axis of the box."""
import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from reference import reference_theta3

from antisway import PointMassCrane, SlenderPayloadCrane
from antisway.motion import AccelCommand, SCurveMove
from antisway.planning.plan import plan_move, shaped_at_limits, shaped_moves
from antisway.planning.sensitivity import input_columns, nonlinear_residual_map
from antisway.shapers import zvd
from antisway.simulation.simulate import simulate


def _dense(cmd, n=200_001):
    t = np.linspace(0.0, cmd.end_time, n)
    a, v, x = cmd.evaluate(t)
    return t, a, v, x


def _textbook_time(d, v, a, J):
    """Minimum time of a rest-to-rest move under speed, acceleration and jerk limits, by
    regime: cruising at v with ramps at a; no cruise but a reached; neither."""
    if v >= a * a / J and d >= v * (v / a + a / J):
        return d / v + v / a + a / J
    w = (-a * a / J + np.sqrt(a ** 4 / J ** 2 + 4 * a * d)) / 2  # top speed, a reached
    if w >= a * a / J and w <= v:
        return 2 * (w / a + a / J)
    if v < a * a / J and d >= 2 * v * np.sqrt(v / J):  # cruising, a never reached
        return d / v + 2 * np.sqrt(v / J)
    return 4 * (d / (2 * J)) ** (1 / 3)


@settings(max_examples=60, deadline=None)
@given(d=st.floats(0.01, 500.0), v=st.floats(0.1, 4.0), a=st.floats(0.1, 3.0), J=st.floats(0.1, 20.0))
def test_the_fastest_s_curve_keeps_every_limit_and_takes_the_textbook_time(d, v, a, J):
    m = SCurveMove.from_limits(d, v, a, J)
    cmd = m.command()
    _, acc, vel, _ = _dense(cmd, 20_001)
    assert np.max(np.abs(acc)) <= a * (1 + 1e-9) and np.max(np.abs(vel)) <= v * (1 + 1e-9)
    assert np.max(np.abs(cmd.jerk)) <= J * (1 + 1e-9)
    assert cmd.final_position == pytest.approx(d, rel=1e-9)
    assert abs(cmd.final_velocity) <= 1e-9 * v
    assert m.move_time == pytest.approx(_textbook_time(d, v, a, J), rel=1e-9)


def test_hat_columns_are_the_exact_integral_of_a_linear_interpolation():
    h, sub, w = 0.25, 8, 1.7
    N = 12
    step = h / sub
    t = step * np.arange(2 * N * sub + 1) / 2
    g = np.exp(-1j * w * t)
    hats = input_columns(g, step, sub, ramps=True)
    k = np.arange(1, N)  # inner edges: the hat's integral in closed form
    exact = h * (np.sin(w * h / 2) / (w * h / 2)) ** 2 * np.exp(-1j * w * k * h)
    assert np.allclose(hats[1:N], exact, rtol=1e-6)
    blocks = input_columns(g, step, sub)
    exact_b = (np.exp(-1j * w * h * np.arange(N)) - np.exp(-1j * w * h * np.arange(1, N + 1))) / (1j * w)
    assert np.allclose(blocks, exact_b, rtol=1e-7)
    # the hats' columns sum to the blocks' (the hats sum to one over the move)
    assert np.allclose(hats.sum(axis=0), blocks.sum(axis=0), rtol=1e-12)


def test_the_chain_gradient_in_the_block_edges_matches_finite_differences():
    box = SlenderPayloadCrane(11.0, 3.0).scaled(np.array([1.0, 1.1]), np.array([1.0, 0.9]))
    rng = np.random.default_rng(1)
    a = np.concatenate([[0.0], rng.normal(0, 1.5, 29), [0.0]])
    F, J, _ = nonlinear_residual_map(box, a, 0.2, ramps=True)
    assert J.shape == (F.size, a.size)
    for j in (1, 5, 17):
        e = np.zeros(a.size)
        e[j] = 1e-5
        fd = (nonlinear_residual_map(box, a + e, 0.2, ramps=True)[0]
              - nonlinear_residual_map(box, a - e, 0.2, ramps=True)[0]) / 2e-5
        assert np.allclose(J[:, j], fd, rtol=0, atol=1e-5 * np.max(np.abs(fd)))
    # the end state by the library's own integrator (RK8, another grid) on the same
    # piecewise-linear acceleration
    cmd = AccelCommand(0.2 * np.arange(a.size), a[:-1], np.diff(a) / 0.2)
    r = simulate(box, cmd, cmd.end_time + 1.0, dt=0.2)
    Vi = np.linalg.inv(box.mode_shapes())
    end = r.angles[..., a.size - 1]
    assert np.allclose(F.real, np.einsum("pmi,pi->pm", Vi, end).reshape(-1), atol=1e-7)


def _check_jerk_limited(p, v_max, a_max, jerk_max, distance):
    cmd = p.command
    t, a, v, x = _dense(cmd)
    assert np.max(np.abs(np.diff(a)) / np.diff(t)) <= jerk_max * (1 + 1e-6)  # no step anywhere
    assert abs(a[0]) < 1e-12 and abs(a[-1]) < 1e-12
    assert np.max(np.abs(a)) <= a_max * (1 + 1e-9) and np.max(np.abs(v)) <= v_max * (1 + 1e-12)
    assert x[-1] == pytest.approx(distance, abs=1e-9) and abs(v[-1]) < 1e-9
    # the sampled trajectory a drive gets is the same move, and never past a limit
    assert np.allclose(p.velocity, cmd.evaluate(p.time)[1], atol=1e-12)
    assert np.max(np.abs(p.velocity)) <= v_max and np.max(np.abs(p.accel)) <= a_max


@pytest.fixture(scope="module")
def gantry_jerk_plan():
    crane = SlenderPayloadCrane(11.0, 3.0)
    return crane, plan_move(crane, 12.0, 1.0, 0.4, tolerance=np.radians(0.1), sample_time=0.01,
                            spread=(0.1, 0.1), jerk_max=0.5)


def test_a_jerk_limited_plan_keeps_the_jerk_at_every_instant_and_ends_sway_free(gantry_jerk_plan):
    crane, p = gantry_jerk_plan
    _check_jerk_limited(p, 1.0, 0.4, 0.5, 12.0)
    assert p.jerk_max == 0.5 and p.worst_residual <= np.radians(0.1)
    s_curve = SCurveMove.from_limits(12.0, 1.0, 0.4, 0.5).move_time
    assert p.rigid_body_time == pytest.approx(s_curve) and p.duration > s_curve
    # the residual at a corner of the box, by the adaptive reference integrator
    corner = SlenderPayloadCrane(11.0 * 1.1, 3.0 * 0.9)
    t = np.arange(0.0, p.duration + 30.0, 0.01)
    theta = reference_theta3(corner, p.command, t)[t > p.duration]
    assert np.max(np.abs(theta)) <= np.radians(0.1) * 1.02


def test_the_jerk_limited_plan_beats_every_shaped_s_curve_that_meets_the_tolerance(gantry_jerk_plan):
    crane, p = gantry_jerk_plan
    rows = shaped_moves(crane, 12.0, 1.0, 0.4, (0.1, 0.1), vtol=0.0133, jerk_max=0.5,
                        families=["zv", "zvd", "ei"])
    s_rows = [r for r in rows if r["profile"] == "s-curve"]
    assert {r["shaper"] for r in s_rows} == {"zv", "zvd", "ei"} and len(s_rows) == 6
    assert all(r["peak_jerk_m_s3"] <= 0.5 * (1 + 1e-9) for r in s_rows)
    assert all(r["peak_jerk_m_s3"] is None for r in rows if r["profile"] == "trapezoid")
    ok = [r["move_time_s"] for r in s_rows if r["worst_residual_deg"] <= 0.1]
    assert ok and p.duration <= min(ok)


def test_an_s_curve_shaped_at_the_limits_reaches_one_limit_and_keeps_both():
    s = zvd(0.9)
    for J in (0.2, 5.0):  # the jerk binds, then the acceleration
        cmd = shaped_at_limits(12.0, s, 1.0, 0.4, jerk_max=J)
        _, a, v, _ = _dense(cmd)
        peak_a, peak_j = np.max(np.abs(a)), np.max(np.abs(cmd.jerk))
        assert peak_a <= 0.4 * (1 + 1e-9) and peak_j <= J * (1 + 1e-9)
        assert max(peak_a / 0.4, peak_j / J) == pytest.approx(1.0, rel=1e-6)
        assert np.max(v) <= 1.0 + 1e-9 and cmd.final_position == pytest.approx(12.0, abs=1e-9)


def test_a_long_jerk_limited_move_cruises_with_the_jerk_bounded():
    crane = SlenderPayloadCrane(11.0, 3.0)
    p = plan_move(crane, 200.0, 1.0, 0.4, tolerance=np.radians(0.1), sample_time=0.01,
                  spread=(0.1, 0.1), jerk_max=0.5)
    assert "cruising" in p.command.name
    _check_jerk_limited(p, 1.0, 0.4, 0.5, 200.0)
    assert p.worst_residual <= np.radians(0.1)


def test_a_fast_crane_plans_on_the_chain_under_a_jerk_limit():
    crane = PointMassCrane(12.0)
    p = plan_move(crane, 20.0, 2.94, 2.45, tolerance=np.radians(0.05), sample_time=0.01,
                  spread=(0.1, 0.0), jerk_max=10.0)
    assert p.chain_iterations and p.worst_residual <= np.radians(0.05)
    _check_jerk_limited(p, 2.94, 2.45, 10.0, 20.0)


def test_a_jerk_limited_plan_while_hoisting_ends_sway_free():
    from antisway.simulation import metrics
    from antisway.motion import HoistMove

    crane = SlenderPayloadCrane(18.0, 3.0)
    hoist = HoistMove.from_limits(18.0, 4.0, 1.0, 0.5)
    p = plan_move(crane, 12.0, 1.0, 0.4, tolerance=np.radians(0.1), sample_time=0.01,
                  spread=(0.0, 0.1), hoist=hoist, jerk_max=0.5)
    _check_jerk_limited(p, 1.0, 0.4, 0.5, 12.0)
    # payload lengths the planner did not check, on the chain while the rope moves
    r = simulate(crane.scaled(np.ones(2), np.array([0.93, 1.06])), p.command,
                 max(p.duration, hoist.end_time) + 30.0, hoist=hoist)
    assert np.all(metrics.residual_swing(r, 30.0) <= np.radians(0.1) * 1.05)


# --- the correction factors as an axis of the box ------------------------------------

def test_corrected_lengths_give_the_corrected_frequencies():
    from antisway.planning.plan import corrected_lengths

    # a point mass: omega = sqrt(g / L), so a factor c on the frequency is 1 / c^2 on L
    r, p = corrected_lengths(PointMassCrane(12.0), [0.9])
    assert r == pytest.approx(1 / 0.81, rel=1e-12)
    g = 9.81
    assert np.sqrt(g / (12.0 * r)) == pytest.approx(0.9 * np.sqrt(g / 12.0), rel=1e-3)
    crane = SlenderPayloadCrane(11.0, 3.0)
    for c in ([0.97, 1.04], [1.0, 1.1], [0.93, 0.93]):
        r, p = corrected_lengths(crane, c)
        # the corrected crane built from its lengths directly, not through scaled()
        got = SlenderPayloadCrane(11.0 * r, 3.0 * p).natural_frequencies()
        assert np.allclose(got / crane.natural_frequencies(), c, rtol=1e-6)


@pytest.mark.parametrize("factors,word", [([0.9], "2 factors"), ([0.4, 1.0], "[0.5, 2]"),
                                          ([1.5, 0.6], "no rope and payload lengths"),
                                          ([float("nan"), 1.0], "[0.5, 2]")])
def test_a_correction_no_crane_has_is_a_clear_error(factors, word):
    with pytest.raises(ValueError, match=word.replace("[", r"\[").replace("]", r"\]")):
        plan_move(SlenderPayloadCrane(11.0, 3.0), 12.0, 1.0, 0.4, tolerance=np.radians(0.1),
                  sample_time=0.01, spread=0.1, correction=factors)


def test_a_plan_over_a_correction_holds_from_the_model_to_the_corrected_crane():
    crane = SlenderPayloadCrane(11.0, 3.0)
    tol = np.radians(0.1)
    kw = dict(tolerance=tol, sample_time=0.01, spread=(0.1, 0.1))
    model = plan_move(crane, 12.0, 1.0, 0.4, **kw)
    p = plan_move(crane, 12.0, 1.0, 0.4, correction=[0.93, 0.93], **kw)
    assert p.duration >= model.duration and p.worst_residual <= tol
    # cranes the planner did not check: between the model and the correction (frequencies
    # x 0.93 is lengths x 1 / 0.93^2), inside the box
    lengths = [(11.0 * 1.04, 3.0 * 0.97), (11.0 / 0.95 ** 2, 3.0 / 0.95 ** 2),
               (11.0 / 0.93 ** 2 * 1.08, 3.0 / 0.93 ** 2 * 0.92)]
    t = np.arange(0.0, p.duration + 30.0, 0.01)
    for rope, pay in lengths:
        theta = reference_theta3(SlenderPayloadCrane(rope, pay), p.command, t, rtol=1e-10,
                                 atol=1e-12)[t > p.duration]
        assert np.max(np.abs(theta)) <= tol * 1.05
    # the model's plan does not hold on the corrected crane
    theta = reference_theta3(SlenderPayloadCrane(11.0 / 0.93 ** 2, 3.0 / 0.93 ** 2), model.command,
                             np.arange(0.0, model.duration + 30.0, 0.01), rtol=1e-10, atol=1e-12)
    assert np.max(np.abs(theta[-3000:])) > 2 * tol


def test_the_plan_command_spans_the_files_correction_and_says_so(tmp_path, capsys):
    from antisway.cli import main

    text = (Path(__file__).parent.parent / "examples" / "gantry-hoisting.toml").read_text()
    path = tmp_path / "corrected.toml"
    path.write_text(text + "\n[correction]\nfactors = [0.95, 0.95]\n")
    assert main(["plan", str(path), "--no-compare"]) == 0
    out = capsys.readouterr().out
    assert "box from the model to the corrected crane" in out and "rope x 1.1080" in out
    corrected = float(out.split("planned move: ")[1].split(" s")[0])
    worst = float(out.split("interior points): ")[1].split(" deg")[0])
    assert main(["plan", str(Path(__file__).parent.parent / "examples" / "gantry-hoisting.toml"),
                 "--no-compare", "--json"]) == 0
    model = json.loads(capsys.readouterr().out)
    assert corrected > model["duration_s"] and worst <= 0.1


def test_the_tradeoff_compares_the_planner_with_shaped_s_curves_under_a_jerk_limit():
    from antisway.simulation import metrics
    from antisway.planning.plan import tradeoff

    crane = SlenderPayloadCrane(11.0, 3.0)
    tol = np.radians(0.1)
    rows = tradeoff(crane, 12.0, 1.0, 0.4, tolerance=tol, sample_time=0.01, widths=(0.0, 0.1),
                    families=["zvd"], jerk_max=0.5)
    planner = [r for r in rows if r["method"] == "planner"]
    shaped = [r for r in rows if r["method"] == "zvd"]
    assert [r["profile"] for r in planner] == ["planned"] * 2 and all(r["within"] for r in planner)
    assert [r["profile"] for r in shaped] == ["s-curve"] * 2
    # the shaped row rebuilt here: ZVD on both modes, an S-curve at the limits, simulated over
    # the box's 3 x 3 grid
    from antisway.shapers import design_for_crane

    cmd = shaped_at_limits(12.0, design_for_crane("zvd", crane, 0.0, 0.05, (0.1, 0.1)), 1.0, 0.4,
                           jerk_max=0.5)
    f = np.array([0.9, 1.0, 1.1])
    box = crane.scaled(np.repeat(f, 3), np.tile(f, 3))
    r = simulate(box, cmd, cmd.end_time + 30.0)
    assert shaped[1]["move_time_s"] == pytest.approx(cmd.end_time, rel=1e-12)
    assert shaped[1]["worst_residual_deg"] == pytest.approx(
        float(np.degrees(np.max(metrics.residual_swing(r, 30.0)))), rel=1e-9)
    assert shaped[0]["move_time_s"] == shaped[1]["move_time_s"] > planner[1]["move_time_s"]
    plan = plan_move(crane, 12.0, 1.0, 0.4, tolerance=tol, sample_time=0.01, spread=(0.1, 0.1),
                     jerk_max=0.5)
    r = simulate(box, plan.command, plan.duration + 30.0)
    assert np.degrees(np.max(metrics.residual_swing(r, 30.0))) <= planner[1]["worst_residual_deg"] + 1e-9
    assert planner[1]["move_time_s"] == plan.duration
