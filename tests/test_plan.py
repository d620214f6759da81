"""The planner: planned moves checked on the nonlinear chain, the limits, the target and
minimality; shaped moves at the drive limits; bad input; the C table of set-points."""
import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

from antisway import PointMassCrane, SlenderPayloadCrane
from antisway.simulation import metrics
from antisway.cli import main
from antisway.cranefile.reader import load, parse
from antisway.motion import AccelCommand, HoistMove, TrapezoidalMove, shape
from antisway.planning.plan import plan_move, rigid_body_time, shaped_at_limits
from antisway.shapers import zvd
from antisway.simulation.simulate import simulate

TOL = np.radians(0.1)


@pytest.fixture(scope="module")
def gantry_plan():
    crane = SlenderPayloadCrane(11.0, 3.0)
    return crane, plan_move(crane, 12.0, 1.0, 0.4, tolerance=TOL, sample_time=0.01,
                            spread=(0.1, 0.1))


def _from_samples(p):
    """The move rebuilt from the sampled accelerations alone (held over each sample)."""
    return AccelCommand(p.time, p.accel[:-1], np.zeros(p.accel.size - 1))


def test_planned_move_is_sway_free_on_the_nonlinear_chain_over_the_box(gantry_plan):
    crane, p = gantry_plan
    cmd = _from_samples(p)
    factors = [(1 + a * 0.1, 1 + b * 0.1) for a in (-1, 0, 1) for b in (-1, 0, 1)]
    f = np.array(factors)
    r = simulate(crane.scaled(f[:, 0], f[:, 1]), cmd, cmd.end_time + 30.0)
    res = metrics.residual_swing(r, 30.0)
    assert np.all(res < TOL)
    # and the unplanned fastest move is far from it
    fast = simulate(crane, TrapezoidalMove.from_limits(12.0, 1.0, 0.4), 45.0)
    assert metrics.residual_swing(fast, 30.0) > 10 * TOL


def test_planned_move_keeps_the_limits_and_ends_at_the_target(gantry_plan):
    _, p = gantry_plan
    cmd = _from_samples(p)
    t = np.linspace(0, cmd.end_time, 20001)
    a, v, x = cmd.evaluate(t)
    assert np.max(np.abs(a)) <= 0.4 + 1e-9
    assert np.max(np.abs(v)) <= 1.0 + 1e-9
    assert abs(cmd.final_position - 12.0) < 1e-9 and abs(cmd.final_velocity) < 1e-9
    assert np.all(v >= -1e-9)  # a one-way move never reverses


def test_planned_move_is_near_the_rigid_body_limit_and_minimal(gantry_plan):
    _, p = gantry_plan
    assert rigid_body_time(12.0, 1.0, 0.4) == pytest.approx(14.5)
    assert p.rigid_body_time < p.duration <= 1.25 * p.rigid_body_time
    assert p.shorter_infeasible


def test_shaped_at_limits_uses_the_full_acceleration_and_saves_time():
    s = zvd(0.9)
    plain = shape(TrapezoidalMove.from_limits(12.0, 1.0, 0.4), s)
    fast = shaped_at_limits(12.0, s, 1.0, 0.4)
    assert np.max(np.abs(plain.accel)) < 0.4 - 1e-3
    assert np.max(np.abs(fast.accel)) == pytest.approx(0.4, rel=1e-9)
    _, v, _ = fast.evaluate(np.linspace(0, fast.end_time, 5001))
    assert np.max(v) <= 1.0 + 1e-9 and fast.final_position == pytest.approx(12.0, abs=1e-9)
    assert fast.end_time < plain.end_time


@pytest.mark.parametrize("kwargs, word", [
    (dict(max_duration=16.0, tolerance=np.radians(1e-5)), "max_duration"),
    (dict(max_duration=10.0), "max_duration"),
    (dict(spread=(-0.1, 0.1)), "spread"),
    (dict(spread=(0.7, 0.1)), "spread"),
    (dict(tolerance=0.0), "tolerance"),
    (dict(tolerance=np.radians(20)), "tolerance"),
])
def test_bad_plans_are_clear_errors(kwargs, word):
    args = dict(tolerance=TOL, sample_time=0.01, spread=(0.1, 0.1))
    args.update(kwargs)
    with pytest.raises(ValueError, match=word):
        plan_move(SlenderPayloadCrane(11.0, 3.0), 12.0, 1.0, 0.4, **args)


EXAMPLE = Path(__file__).parent.parent / "examples" / "gantry-hoisting.toml"


def test_plan_cli_json_arrays_match_the_library(capsys):
    cf = load(EXAMPLE)  # the example's rig: a 2 t rod under a 300 kg hook
    p = plan_move(cf.plant(11.0), cf.drive.travel, cf.drive.v_max, cf.drive.a_max, sample_time=cf.controller.sample_time,
                  spread=(cf.design.rope_uncertainty, cf.design.payload_uncertainty), **cf.plan_options())
    rc = main(["plan", str(EXAMPLE), "--rope", "11", "--json", "--no-compare"])
    out, _ = capsys.readouterr()
    assert rc == 0
    rep = json.loads(out)
    for key in ("time_s", "accel", "velocity", "position"):
        assert len(rep[key]) == p.time.size
    np.testing.assert_allclose(rep["velocity"], p.velocity, atol=1e-12)
    assert rep["duration_s"] == pytest.approx(p.duration)


def test_plan_cli_shows_its_steps_unless_quiet(capsys):
    # off a terminal the bar is a line at the start and one at the end
    assert main(["plan", str(EXAMPLE), "--no-compare"]) == 0
    out, err = capsys.readouterr()
    lines = err.strip().splitlines()
    assert len(lines) == 2 and "drive check" in lines[0] and "shaped moves" not in lines[0]
    assert "0/2" in lines[0] and "2/2" in lines[1] and "planned move" in out
    assert main(["plan", str(EXAMPLE), "--no-compare", "--quiet"]) == 0
    assert capsys.readouterr().err == ""


@pytest.mark.parametrize("argv", [
    ["plan", str(EXAMPLE), "--rope", "-3"],
    ["plan", str(EXAMPLE), "--distance", "0"],
    ["plan", "/nonexistent.toml"],
])
def test_plan_cli_bad_input_is_one_line(capsys, argv):
    rc = main(argv)
    out, err = capsys.readouterr()
    assert rc == 2 and len(err.strip().splitlines()) == 1


def test_plan_section_errors_name_the_key():
    base = EXAMPLE.read_text().split("[plan]")[0]
    with pytest.raises(ValueError, match=r"plan\.tolerance_deg"):
        parse(base + "\n[plan]\ntolerance_deg = -1\n")
    with pytest.raises(ValueError, match=r"plan\.block_time"):
        parse(base + "\n[plan]\nblock_time = 0.001\n")
    with pytest.raises(ValueError, match=r"plan\.speed"):
        parse(base + "\n[plan]\nspeed = 1\n")


def test_exported_c_plan_table_is_the_planned_velocity(tmp_path):
    import shutil

    from antisway.cranefile.reader import load
    from antisway.export.c_shaper import export_c

    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        pytest.skip("no C compiler")
    text = EXAMPLE.read_text().replace("rope_length = { min = 4.0, max = 18.0 }", "rope_length = 11.0")
    cfg = tmp_path / "c.toml"
    cfg.write_text(text)
    cf = load(cfg)
    facts = export_c(cf, tmp_path)
    (tmp_path / "dump.c").write_text(
        '#include <stdio.h>\n#include "antisway_plan.h"\nint main(void) { int k;\n'
        'for (k = 0; k < ANTISWAY_PLAN_SAMPLES; k++) printf("%.17g\\n", antisway_plan_velocity[k]);\n'
        "return 0; }\n")
    subprocess.run([cc, "-std=c99", "-Wall", "-Wextra", "-pedantic", "-Werror", "-o",
                    str(tmp_path / "dump"), str(tmp_path / "dump.c"), str(tmp_path / "antisway_plan.c")],
                   check=True, cwd=tmp_path)
    out = subprocess.run([str(tmp_path / "dump")], capture_output=True, text=True, check=True).stdout
    got = np.array([float(v) for v in out.split()])
    np.testing.assert_array_equal(got, facts["plan"].velocity)


def test_plan_while_hoisting_is_sway_free_and_a_fixed_rope_plan_is_not():
    from antisway.motion import HoistMove
    from antisway.planning.plan import box_residuals

    crane = SlenderPayloadCrane(18.0, 3.0)
    hoist = HoistMove.from_limits(18.0, 4.0, 1.0, 0.5)
    p = plan_move(crane, 12.0, 1.0, 0.4, tolerance=TOL, sample_time=0.01, spread=(0.0, 0.1),
                  hoist=hoist)
    cmd = _from_samples(p)
    f = np.array([[1.0, 0.9], [1.0, 1.0], [1.0, 1.1]])
    r = simulate(crane.scaled(f[:, 0], f[:, 1]), cmd, max(cmd.end_time, hoist.end_time) + 30.0,
                 hoist=hoist)
    assert np.all(metrics.residual_swing(r, 30.0) < TOL)
    assert p.shorter_infeasible and p.duration <= 1.25 * p.rigid_body_time
    fixed = plan_move(crane, 12.0, 1.0, 0.4, tolerance=TOL, sample_time=0.01, spread=(0.0, 0.1))
    _, res = box_residuals(crane, fixed.command, (0.0, 0.1), hoist=hoist)
    assert np.max(res) > 10 * TOL
    with pytest.raises(ValueError, match="rope spread"):
        plan_move(crane, 12.0, 1.0, 0.4, tolerance=TOL, sample_time=0.01, spread=(0.1, 0.1),
                  hoist=hoist)


def test_a_move_too_long_to_plan_in_blocks_is_refused_with_the_block_time_that_would_do():
    from antisway.planning.plan import MAX_PLAN_BLOCKS

    crane = SlenderPayloadCrane(11.0, 3.0)
    hoist = HoistMove(11.0, 10.0, move_time=5.0, accel_time=1.0)  # no cruise while hoisting
    with pytest.raises(ValueError, match=rf"limited to {MAX_PLAN_BLOCKS} blocks.*block_time >="):
        plan_move(crane, 1000.0, 1.0, 0.4, tolerance=np.radians(0.1), sample_time=0.01,
                  hoist=hoist)


@pytest.mark.parametrize("distance", [200.0, 1000.0])
def test_a_long_move_ramps_cruises_and_ends_sway_free(distance):
    """Ramp, cruise, mirrored ramp: the residual checked here on the nonlinear chain at
    every box corner; the overhead over the rigid-body time is the same at any distance."""
    cf = load(EXAMPLE)
    crane = cf.plant(11.0)
    p = plan_move(crane, distance, cf.drive.v_max, cf.drive.a_max, tolerance=TOL, sample_time=0.01,
                  spread=(0.1, 0.1))
    assert p.command.name == "planned, cruising"
    corners = crane.scaled(np.array([0.9, 0.9, 1.1, 1.1, 1.0]), np.array([0.9, 1.1, 0.9, 1.1, 1.0]))
    r = simulate(corners, p.command, p.duration + 30.0)
    assert np.max(metrics.residual_swing(r, 30.0)) <= TOL
    assert p.position[-1] == pytest.approx(distance, rel=1e-12)
    assert abs(p.velocity[-1]) < 1e-9
    assert np.max(np.abs(p.velocity)) <= cf.drive.v_max * (1 + 1e-12)
    assert np.max(np.abs(p.accel)) <= cf.drive.a_max * (1 + 1e-12)
    overhead = p.duration - p.rigid_body_time
    assert 0 < overhead < 4.0  # a few seconds of ramps whatever the distance
    if distance == 1000.0:
        short = plan_move(crane, 200.0, cf.drive.v_max, cf.drive.a_max, tolerance=TOL, sample_time=0.01,
                          spread=(0.1, 0.1))
        assert overhead == pytest.approx(short.duration - short.rigid_body_time, abs=0.011)


def test_a_move_with_more_samples_than_memory_allows_is_refused():
    with pytest.raises(ValueError, match=r"more than 5000000 samples"):
        plan_move(SlenderPayloadCrane(11.0, 3.0), 1e6, 1.0, 0.4, tolerance=np.radians(0.1),
                  sample_time=0.01)


def test_a_tiny_move_is_two_blocks_that_end_at_the_target():
    p = plan_move(SlenderPayloadCrane(11.0, 3.0), 1e-9, 1.0, 0.4, tolerance=np.radians(0.1),
                  sample_time=0.01)
    assert p.duration == pytest.approx(0.2) and p.position[-1] == pytest.approx(1e-9, rel=1e-9)
    assert abs(p.velocity[-1]) < 1e-15


# --- planning on the nonlinear chain ------------------------------------------------

FAST = dict(distance=20.0, v_max=2.94, a_max=2.45)  # a point mass on 12 m, a fast gantry


def test_the_chain_sensitivity_matches_simulation_and_finite_differences():
    from antisway.planning.sensitivity import nonlinear_residual_map

    box = PointMassCrane(12.0).scaled(np.array([0.8, 1.2]), np.array([1.0, 1.0]))
    rng = np.random.default_rng(4)
    h = 0.1
    a = rng.uniform(-0.6, 0.6, 60)
    F, J, kappa = nonlinear_residual_map(box, a, h)
    # the end state by the library's own integrator (RK8, another step grid), and the swing
    # it leaves once the trolley stops
    bp = h * np.arange(a.size + 1)
    r = simulate(box, AccelCommand(bp, a, np.zeros(a.size)), a.size * h + 30.0, dt=h)
    Vi = np.linalg.inv(box.mode_shapes())
    end = r.angles[..., a.size]  # (P, n) at the move's end
    assert np.allclose(F.real, np.einsum("pmi,pi->pm", Vi, end).reshape(-1), atol=1e-7)
    assert np.allclose(kappa * np.abs(F), metrics.residual_swing(r, 30.0), rtol=2e-3)
    for j in (0, 25, 59):
        e = np.zeros(a.size)
        e[j] = 1e-5
        fd = (nonlinear_residual_map(box, a + e, h)[0] - nonlinear_residual_map(box, a - e, h)[0]) / 2e-5
        assert np.allclose(J[:, j], fd, rtol=1e-3, atol=1e-8)


@pytest.mark.parametrize("spread,tol_deg", [(0.25, 0.02), (0.1, 0.05), (0.0, 0.05)])
def test_a_fast_crane_is_planned_on_the_chain(spread, tol_deg):
    crane = PointMassCrane(12.0)
    tol = np.radians(tol_deg)
    p = plan_move(crane, FAST["distance"], FAST["v_max"], FAST["a_max"], tolerance=tol,
                  sample_time=0.01, spread=(spread, 0.0))
    assert p.chain_iterations  # the linear model's plan failed on the chain
    last = p.chain_iterations[-1]
    assert last[-1] <= tol < last[0] and all(b < a for a, b in zip(last, last[1:]))
    # checked apart from the planner: the nonlinear chain at cranes it did not check
    factors = np.array([1.0 - 0.83 * spread, 1.0 + 0.37 * spread, 1.0 + 0.91 * spread])
    r = simulate(crane.scaled(factors, np.ones(3)), p.command, p.duration + 30.0)
    assert np.all(metrics.residual_swing(r, 30.0) <= tol * 1.05)
    v = np.cumsum(p.accel[:-1]) * 0.01
    assert np.all(np.abs(p.accel) <= FAST["a_max"] + 1e-9) and np.all(np.abs(v) <= FAST["v_max"] + 1e-6)
    assert p.position[-1] == pytest.approx(FAST["distance"], abs=1e-9)


def test_interior_points_are_a_latin_hypercube():
    from antisway.planning.plan import interior_points

    pts = interior_points(8, 2)
    assert pts.shape == (8, 2) and np.all(np.abs(pts) < 1)
    for axis in range(2):  # one point in each of 8 equal strata
        assert sorted(np.floor((pts[:, axis] + 1) / 2 * 8).astype(int)) == list(range(8))


def test_varied_damping_gives_the_decay_of_its_ratio():
    crane = PointMassCrane(12.0).varied(1.0, 0.05)
    w = float(PointMassCrane(12.0).natural_frequencies()[0])
    period = 2 * np.pi / (w * np.sqrt(1 - 0.05 ** 2))
    r = simulate(crane, AccelCommand(np.array([0.0, 0.01]), np.array([0.0]), np.zeros(1)),
                 2 * period, dt=period / 200, initial_state=[0.01, 0.0])
    ratio = abs(r.theta1[200]) / 0.01  # one damped period later, at the same phase
    assert ratio == pytest.approx(np.exp(-2 * np.pi * 0.05 / np.sqrt(1 - 0.05 ** 2)), rel=2e-3)


def test_a_plan_over_the_payload_mass_holds_at_masses_it_did_not_check():
    from antisway.planning.plan import cranes_at

    cf = load(Path(__file__).parent.parent / "examples" / "gantry-hoisting.toml")
    crane = cf.plant()
    p = plan_move(crane, 12.0, 1.0, 0.4, tolerance=TOL, sample_time=0.01, spread=(0.1, 0.1),
                  mass_spread=0.2)
    assert p.check_factors.shape[1] == 4 and set(p.check_factors[:, 2]) >= {0.8, 1.0, 1.2}
    f = np.array([[0.93, 1.06, 0.86, 0.0], [1.08, 0.91, 1.17, 0.0]])
    r = simulate(cranes_at(crane, f), p.command, p.duration + 30.0)
    assert np.all(metrics.residual_swing(r, 30.0) <= TOL * 1.05)
    with pytest.raises(ValueError, match="mass_spread must lie in"):
        plan_move(crane, 12.0, 1.0, 0.4, tolerance=TOL, sample_time=0.01, mass_spread=0.7)


def test_a_stalled_simplex_hands_the_programme_to_the_interior_point_method(monkeypatch):
    # the same programme, solved by the simplex and (the simplex given no time) by the
    # interior-point method: the same optimum; with no time for either, one clear line
    import antisway.planning.programme as pp
    from scipy.optimize import linprog

    rng = np.random.default_rng(0)
    A = rng.normal(size=(30, 12))
    lp = {"A_ub": A, "b_ub": A @ rng.uniform(0.1, 0.9, 12) + 0.1, "A_eq": np.ones((1, 12)),
          "b_eq": [6.0], "bounds": [(0.0, 1.0)] * 12}
    c = rng.normal(size=12)
    want = linprog(c, A_ub=lp["A_ub"], b_ub=lp["b_ub"], A_eq=lp["A_eq"], b_eq=lp["b_eq"],
                   bounds=lp["bounds"], method="highs-ds")
    assert want.status == 0
    monkeypatch.setattr(pp, "SIMPLEX_TIME_LIMIT", 0.0)
    got = pp.solve_lp(c, lp)
    assert got.status == 0 and got.fun == pytest.approx(want.fun, rel=1e-7, abs=1e-9)
    import scipy.optimize
    from scipy.optimize import OptimizeResult

    calls = []
    monkeypatch.setattr(scipy.optimize, "linprog",  # a solver that always runs out of time
                        lambda *a, **k: calls.append(k["method"]) or OptimizeResult(status=1))
    with pytest.raises(ValueError, match="plan.block_time"):
        pp.solve_lp(c, lp)
    assert calls == ["highs", "highs-ipm"]


def test_a_cruising_moves_ramp_is_the_shortest_over_every_block_count(monkeypatch):
    """The search for the ramp's block count takes a few programmes, because one more block
    at full speed never makes the move longer; checked against every block count of the
    range, each programme solved here, and the move's time worked out from its ramp."""
    from antisway.planning import programme

    seen = []
    solve = programme.solve_ramp

    def recording(N, *args):
        seen.append((N, args))
        return solve(N, *args)

    monkeypatch.setattr(programme, "solve_ramp", recording)
    crane, distance, v, a, dt = PointMassCrane(10.0), 100.0, 1.0, 0.4, 0.01
    p = plan_move(crane, distance, v, a, tolerance=TOL, sample_time=dt, spread=(0.1, 0.1))
    assert p.command.name == "planned, cruising"
    args = seen[0][1]
    h = args[0]
    feasible = [N for N, _ in seen if solve(N, *args) is not None]
    first = min(feasible)
    times = {}
    for N in range(first, first + max(8, first) + 1):
        got = solve(N, *args)
        if got is not None:
            cruise = np.ceil(((distance - 2 * got[1]) / v) / dt - 1e-9) * dt
            times[N] = 2 * N * h + cruise
    assert len(seen) < len(times) / 2  # far fewer programmes than the full scan
    assert p.duration <= min(times.values()) + 1e-9
    ordered = [times[N] for N in sorted(times)]
    assert all(b <= a + 1e-6 for a, b in zip(ordered, ordered[1:]))  # never longer with N
