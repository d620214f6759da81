"""The planner's moves on the drive: tables, the controller's moves from them, the C twin."""
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from antisway.cranefile.reader import load
from antisway.control.from_file import plan_tables_of, runtime_design_of
from antisway.control.plan_tables import UNITS, runs
from antisway.control.runtime import Inputs, RuntimeController
from antisway.control.runtime_simulation import run_runtime
from antisway.export.compiled import build_c_controller
from antisway.planning.plan import plan_move
from gantry import has, needs_cc
from test_runtime_settings import FIXED_ROPE

PLANNED = FIXED_ROPE.replace('feedforward = "shaper"', 'feedforward = "plan"').replace(
    "[design]", "[plan]\ntolerance_deg = 0.1\n\n[design]")


def planned_file(tmp_path, control="", plan=""):
    path = tmp_path / "crane.toml"
    path.write_text(PLANNED.format(mass="mass = 1500.0", shaper="zvd", kind="offset",
                                   control=control).replace("[plan]\n", "[plan]\n" + plan))
    return load(path)


@pytest.fixture(scope="module")
def planned(tmp_path_factory):
    cf = planned_file(tmp_path_factory.mktemp("plan"))
    return cf, runtime_design_of(cf)


def ideal_move(rd, distance, rope=10.0, samples=3000, start=1.0):
    """The set-points of a move of ``distance`` from ``start`` m on a drive that follows them exactly (the
    trolley's reading is the travel of the set-points sent)."""
    c = RuntimeController(rd, start, rope)
    r, x, out = 0.0, start, []
    for k in range(samples):
        r_new, _, status = c.step(Inputs(x, rope, target=start + distance if k == 0 else math.nan))
        x += 0.5 * (r + r_new) * rd.dt
        r = r_new
        out.append((r_new, status))
    return np.array(out)


@pytest.mark.parametrize("distance", [0.3, 2.0, 5.0, 8.5])
def test_a_fixed_rope_move_takes_the_planners_time_and_ends_on_target(planned, distance):
    cf, rd = planned
    out = ideal_move(rd, distance)
    r = out[:, 0]
    end = (np.nonzero(r)[0][-1] + 1) * rd.dt  # the last set-point that moved
    p = plan_move(cf.plant(), distance, cf.drive.v_max, cf.drive.a_max, sample_time=rd.dt,
                  spread=(cf.design.rope_uncertainty, cf.design.payload_uncertainty), **cf.plan_options())
    # the planner's own block count, up to the table's stride (one block) and the one-way
    # moves' cost on a short move (one stride more)
    assert end <= p.duration + 0.2 + 1e-9
    travel = np.sum(r) * rd.dt  # the drive's ramps: sum (r[k-1] + r[k]) dt / 2
    assert abs(travel - distance) <= 1e-9
    assert np.all(np.abs(r) <= cf.drive.v_max) and np.all(np.abs(np.diff(r)) <= cf.drive.a_max * rd.dt + 1e-12)
    assert np.all(r >= 0.0)  # one way: never behind the start nor past the target
    assert not has(out[:, 1].astype(int), "limited").any()


def test_the_planned_move_leaves_the_box_within_the_tolerance_on_the_chain(planned):
    cf, rd = planned
    tol = cf.plan_options()["tolerance"]
    rd = runtime_design_of(cf, plan=rd.plan, sensor="none")
    for factor in (0.9, 1.0, 1.1):  # the box's rope corners (the encoder reads the design's)
        run = run_runtime(cf.plant(10.0 * factor), RuntimeController(rd, 1.0, 10.0), rd, 2400,
                          lambda k, t, s: {"target": 7.0}, rope_error=factor, start=1.0)
        moving = np.nonzero(run.command)[0]
        after = run.theta3[moving[-1] + 1:]
        assert after.size > 400
        assert np.max(np.abs(after)) <= 1.05 * tol, factor  # the chain, not the linear model
        assert abs(run.trolley[-1] - 7.0) <= 1e-3


def test_a_move_interrupted_by_a_new_target_is_handed_to_the_shaper_and_arrives(planned):
    cf, rd = planned
    rd = runtime_design_of(cf, plan=rd.plan, sensor="none")  # arrived needs no frames then
    c = RuntimeController(rd, 1.0, 10.0)
    r, x, out = 0.0, 1.0, []
    for k in range(4000):
        target = 8.0 if k < 500 else 3.0  # mid-move, back short of where it is headed
        if k == 499:
            assert c.planned is not None  # the first move was the planned one
        r_new, _, status = c.step(Inputs(x, 10.0, target=target))
        x += 0.5 * (r + r_new) * rd.dt
        out.append((r_new, status))
        r = r_new
    out = np.array(out)
    assert np.all(np.abs(np.diff(out[:, 0])) <= cf.drive.a_max * rd.dt + 1e-12)  # no step at the hand-over
    assert abs(x - 3.0) <= 1e-3
    assert has(out[:, 1].astype(int), "arrived")[-1]


@given(distance=st.floats(-9.5, 9.5).filter(lambda d: abs(d) > 1e-4))
@settings(max_examples=40, deadline=None)
def test_every_tabulated_move_is_exact_and_within_the_limits(planned, distance):
    _, rd = planned
    pt = rd.plan
    move = pt.choose(10.0, distance)
    v = np.array([pt.speed(move, m) for m in range(move.samples + 2)])
    assert v[-1] == 0.0 and v[0] == 0.0
    assert abs(np.sum(v) * rd.dt - distance) <= 1e-9 * max(1.0, abs(distance))
    assert np.all(np.abs(v) <= pt.v_max) and np.all(np.abs(np.diff(v)) <= pt.a_max * rd.dt + 1e-12)
    assert np.all(v * np.sign(distance) >= 0.0)  # one way


HOISTING = PLANNED.replace("rope_length = 10.0", "rope_length = {{ min = 8.0, max = 12.0 }}").replace(
    'type = "point-mass"\n{mass}', 'type = "slender"\nlength = 2.0\n{mass}\n\n[hook]\nmass = 200.0').replace(
    "payload = 0.0", "payload = 0.1").replace("[control]\n", "[control]\nplan_points = 3\n")


@pytest.fixture(scope="module")
def hoisting(tmp_path_factory):
    """A slender payload under a hook on 8-12 m of rope, its moves tabulated at 3 ropes: a
    rope of a cell is up to 1.145 times its table rope (a stretch of up to 1.07)."""
    path = tmp_path_factory.mktemp("hoisting") / "crane.toml"
    path.write_text(HOISTING.format(mass="mass = 1500.0", shaper="zvd", kind="offset", control=""))
    cf = load(path)
    return cf, runtime_design_of(cf)


def _reference_choice(pt, rope, distance):
    """The table lookup written out on the tables' velocities (not their runs), vectorised:
    the cell's moves stretched by ``sqrt(rope / its rope)``, the short move of fewest blocks
    that reaches the distance or the best ramp, cruise and mirror, and the scale that makes
    the samples travel the distance."""
    d = abs(distance)
    if not (0.0 < d < 1e9 and pt.edges[0] <= rope <= pt.edges[-1]):
        return None
    i = int(np.searchsorted(pt.edges[1:-1], rope, side="right"))
    c = math.sqrt(rope / pt.edges[i])
    ramps, shorts = pt.speeds
    b = pt.block
    best = None
    for e, V in enumerate(shorts[i]):
        if c * pt.short_reach(i, e) >= d:
            best = (c * (V.size + 1) * b, e, 0)
            break
    for k, V in enumerate(ramps[i]):
        reach = c * pt.ramp_reach(i, k)
        if d >= 2.0 * reach:
            cr = max(0, math.ceil((d - 2.0 * reach) / (float(V[-1]) * pt.dt) - 1e-9))
            if best is None or 2 * c * V.size * b + cr < best[0]:
                best = (2 * c * V.size * b + cr, -1 - k, cr)
    if best is None:
        return None
    t, e, cr = best
    n = math.ceil(t)
    V = shorts[i][e] if e >= 0 else ramps[i][-1 - e]
    edges = np.concatenate([[0.0], V, [V[-1] if e < 0 else 0.0] * 2])
    m = np.arange(1, n, dtype=float)
    u = m / c
    if e < 0:
        R = V.size * b * c
        u = np.where(m > R + cr, (2 * R + cr - m) / c, np.where(m > R, V.size * b, m / c))
    j = np.floor(u / b).astype(int)
    f = (u - j * b) / b
    v = edges[j] * (1.0 - f) + edges[j + 1] * f
    speeds = np.concatenate([[0.0], math.copysign(d / (v.sum() * pt.dt), distance) * v, [0.0, 0.0]])
    return (i, e, cr, n), speeds


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(rope=st.floats(7.5, 12.5), distance=st.floats(-40.0, 40.0), fixed=st.booleans())
def test_the_one_source_table_lookup_is_the_lookup_written_out(planned, hoisting, rope, distance,
                                                               fixed):
    """The kernels the C prints (:mod:`antisway.control.plan_kernels`, on the runs) against
    the lookup on the velocities, to rounding; off the cells, no move."""
    pt = (planned if fixed else hoisting)[1].plan
    move, want = pt.choose(rope, distance), _reference_choice(pt, rope, distance)
    assert (move is None) == (want is None)
    if move is not None:
        assert (move.point, move.entry, move.cruise, move.samples) == want[0]
        got = np.array([pt.speed(move, m) for m in range(move.samples + 2)])
        assert np.allclose(got, want[1], rtol=1e-11, atol=1e-15)


@pytest.mark.parametrize("rope", [8.0, 8.5, 9.15, 10.45, 11.99])
@pytest.mark.parametrize("distance", [0.4, 3.0, 8.0])
def test_a_move_at_any_rope_of_a_cell_keeps_the_box_limits_and_target_on_the_chain(hoisting, rope,
                                                                                  distance):
    """Stretched from its table rope, a move arrives on target, keeps the drive's limits and
    leaves the nonlinear chain within the tolerance at the box's rope and payload corners."""
    cf, rd = hoisting
    pt = rd.plan
    move = pt.choose(rope, distance)
    v = np.array([pt.speed(move, m) for m in range(move.samples + 1)])
    assert abs(v.sum() * rd.dt - distance) < 1e-12
    assert np.abs(v).max() <= cf.drive.v_max and np.abs(np.diff(v)).max() <= cf.drive.a_max * rd.dt
    tol = math.radians(0.1)
    for f_r in (0.9, 1.1):
        for f_p in (0.9, 1.1):
            run = run_runtime(cf.plant(rope).scaled(f_r, f_p), RuntimeController(rd, 0.0, rope), rd,
                              move.samples + 1200, lambda k, t, s: {"target": distance, "hoist_target": rope},
                              seed=3, start=0.0)
            late = run.time > (move.samples + 200) * rd.dt
            assert np.abs(run.theta3[late]).max() <= tol
            assert abs(run.trolley[-1] - distance) < 1e-3


def test_the_tables_runs_give_back_every_velocity():
    q = np.array([1, 2, 3] + [7] * 9 + [5, 4] + [7] * 3 + [0] * 8, np.int16)
    got = runs(q)
    back = [v for count, vals in got for v in (vals * count if len(vals) == 1 else vals)]
    assert back == q.tolist()
    assert [c for c, _ in got] == [3, 9, 5, 8]  # runs of 8 or more are one value
    assert UNITS < 2**15  # the velocities fit a C short


@needs_cc
def test_python_and_c_run_the_same_planned_moves_and_their_faults(planned, tmp_path):
    cf, rd = planned
    make = build_c_controller(cf, rd, str(tmp_path))

    def commands(k, t, s):
        out = {"target": 5.0 if k < 1200 else (9.0 if k < 1500 else 2.0)}
        if 2600 < k < 2700:
            out["stop"] = 1
        if 3900 < k < 3950:
            out["stop"] = 2
        if k == 4800:
            out["target"] = 7.0
        if k == 5000:
            out["a_max"] = 0.3  # new limits mid-move: the shaper takes over
        return out

    def corrupt(k, t, readings):
        if 6000 <= k < 6080:
            readings["trolley"] = math.nan
        return readings

    py = RuntimeController(rd, 1.0, 10.0)
    planned_at = []
    a = run_runtime(cf.plant(), py, rd, 8000, commands, seed=3, corrupt=corrupt, start=1.0,
                    on_sample=lambda k, s: planned_at.append(py.planned is not None))
    b = run_runtime(cf.plant(), make(1.0, 10.0), rd, 8000, commands, seed=3, corrupt=corrupt,
                    start=1.0)
    assert sum(planned_at) > 1000  # most of the moving is planned
    assert np.array_equal(a.status, b.status)
    assert np.max(np.abs(a.command - b.command)) <= 1e-9
    status = a.status.astype(int)
    for bit in ("stopping", "limits_changed", "trolley_invalid", "arrived"):
        assert has(status, bit).any(), bit


@needs_cc
def test_python_and_c_run_the_same_stretched_moves_while_the_rope_changes_between_them(hoisting,
                                                                                        tmp_path):
    """Moves at ropes inside the cells (stretched), with the hoist between them: C = Python
    sample by sample."""
    cf, rd = hoisting
    make = build_c_controller(cf, rd, str(tmp_path))

    def commands(k, t, s):
        rope = 8.7 if k < 1500 else (11.3 if k < 4000 else 9.9)
        return {"target": 6.0 if k < 1500 else (1.0 if k < 4000 else 8.5), "hoist_target": rope}

    py = RuntimeController(rd, 0.0, 8.7)
    planned_at = []
    a = run_runtime(cf.plant(8.7), py, rd, 6500, commands, seed=3, start=0.0,
                    on_sample=lambda k, s: planned_at.append(py.planned is not None and py.planned.stretch > 1.0))
    b = run_runtime(cf.plant(8.7), make(0.0, 8.7), rd, 6500, commands, seed=3, start=0.0)
    assert sum(planned_at) > 1500  # the moves are stretched ones
    assert np.array_equal(a.status, b.status)
    assert np.max(np.abs(a.command - b.command)) <= 1e-9
    assert abs(a.trolley[-1] - 8.5) < 1e-3


def test_plan_choices_the_tables_do_not_hold_are_refused_in_one_line(tmp_path):
    cf = planned_file(tmp_path, plan="jerk_max = 1.0\n")
    with pytest.raises(ValueError, match=r"\[plan\] jerk_max .* feedforward = 'shaper'"):
        plan_tables_of(cf)


def test_what_the_tables_do_not_cover_moves_by_the_shaper(planned):
    cf, rd = planned
    room = rd.plan.room
    assert 0.0 < room < 0.1
    c = RuntimeController(rd, 1.0, 10.0)
    c.step(Inputs(1.0, 10.0, target=10.0))  # onto the runway's end (0 - 10 m)
    assert c.planned is None
    c = RuntimeController(rd, 0.0, 10.0)
    c.step(Inputs(0.0, 10.0, target=5.0))  # from it: a one-way move needs no room behind
    assert c.planned is not None
    c = RuntimeController(rd, 1.0, 10.0)
    c.step(Inputs(1.0, 10.0, target=5.0, v_max=0.6))  # other limits in force
    assert c.planned is None
    c = RuntimeController(rd, 1.0, 10.0)
    c.step(Inputs(1.0, 10.0, target=5.0))
    assert c.planned is not None


def test_a_robust_move_at_the_box_corners_leaves_the_feedback_idle(planned):
    """The swing is judged on the frames after the move: during it, a plant off the model
    swings unlike the model by more than the move leaves."""
    cf, rd = planned
    tol = cf.plan_options()["tolerance"]
    for factor in (0.9, 1.1):
        run = run_runtime(cf.plant(10.0 * factor), RuntimeController(rd, 1.0, 10.0), rd, 3000,
                          lambda k, t, s: {"target": 6.0}, rope_error=factor, start=1.0, seed=4)
        end = np.flatnonzero(run.command)[-1] + 1
        assert np.max(np.abs(run.theta3[end:])) <= 1.05 * tol  # the move left no more than that
        assert not has(run.status, "acting").any(), factor
        assert has(run.status, "arrived")[end + 1:].all()


@needs_cc
def test_the_stated_table_size_is_what_the_compiler_lays_out(planned, tmp_path):
    import shutil
    import subprocess
    if shutil.which("nm") is None:
        pytest.skip("no nm on PATH")
    cf, rd = planned
    build_c_controller(cf, rd, str(tmp_path))
    out = subprocess.run(["nm", "-S", "--defined-only", str(tmp_path / "libantisway_control.so")],
                         capture_output=True, text=True, check=True).stdout
    laid_out = sum(int(p[1], 16) for p in (line.split() for line in out.splitlines())
                   if len(p) == 4 and p[3].startswith(("PLAN_", "RUN_")))
    # a compiler may fold the few one-rope index arrays into the code
    assert rd.plan.nbytes - 64 <= laid_out <= rd.plan.nbytes


def linear_swing(v, dt, rope):
    """The payload angle of a point mass on ``rope`` m under the trolley speeds ``v`` (m/s at
    each sample; the drive ramps between them, so the acceleration is constant within a
    sample), from rest, in exact steps of the undamped linear pendulum: rad at each sample."""
    w = math.sqrt(9.81 / rope)
    c, s = math.cos(w * dt), math.sin(w * dt)
    theta, rate, out = 0.0, 0.0, []
    for a in np.diff(np.concatenate([[0.0], v])) / dt:
        rest = -a / 9.81  # theta'' = -(g theta + a) / l rests at -a / g
        d = theta - rest
        theta, rate = rest + d * c + rate / w * s, -d * w * s + rate * c
        out.append(theta)
    return np.array(out)


@pytest.fixture(scope="module")
def swing_bounded(tmp_path_factory):
    cf = planned_file(tmp_path_factory.mktemp("swing"), plan="max_swing_deg = 1.5\n")
    return cf, runtime_design_of(cf, sensor="none")


@given(distance=st.floats(0.05, 9.5), factor=st.sampled_from([0.9, 1.0, 1.1]))
@settings(max_examples=30, deadline=None)
def test_planned_moves_keep_the_files_swing_bound_over_the_box(planned, swing_bounded, distance, factor):
    """[plan] max_swing_deg on the drive's tables, as antisway plan keeps it: every
    tabulated move within the bound on the box's ropes while it moves (an exact pendulum,
    not the programmes' rows), at no more than the plain tables' cost beyond the bound."""
    cf, rd = swing_bounded
    bound = math.radians(1.5)
    pt = rd.plan
    move = pt.choose(10.0, distance)
    v = np.array([pt.speed(move, m) for m in range(move.samples + 2)])
    assert abs(np.sum(v) * rd.dt - distance) <= 1e-9 * max(1.0, distance)
    assert np.max(np.abs(linear_swing(v, rd.dt, 10.0 * factor))) <= bound
    plain = planned[1].plan
    free = plain.choose(10.0, distance)
    w = np.array([plain.speed(free, m) for m in range(free.samples + 2)])
    if np.max(np.abs(linear_swing(w, rd.dt, 10.0 * factor))) <= 0.9 * bound:
        assert move.samples <= free.samples + 2 * pt.block  # the bound costs nothing here


def test_the_swing_bound_is_what_the_plain_tables_break_and_the_chain_keeps(planned, swing_bounded):
    cf, rd = swing_bounded
    bound, tol = math.radians(1.5), cf.plan_options()["tolerance"]
    plain = runtime_design_of(cf, plan=planned[1].plan, sensor="none")
    for distance, factor in ((6.0, 0.9), (9.0, 1.1)):
        free = run_runtime(cf.plant(10.0 * factor), RuntimeController(plain, 0.0, 10.0), plain, 2400,
                           lambda k, t, s: {"target": distance}, rope_error=factor, start=0.0)
        assert np.max(np.abs(free.theta3)) > 1.2 * bound  # the plain tables swing past it
        run = run_runtime(cf.plant(10.0 * factor), RuntimeController(rd, 0.0, 10.0), rd, 2400,
                          lambda k, t, s: {"target": distance}, rope_error=factor, start=0.0)
        end = np.flatnonzero(run.command)[-1] + 1
        assert np.max(np.abs(run.theta3)) <= bound  # the nonlinear chain, off the model's rope
        assert np.max(np.abs(run.theta3[end:])) <= 1.05 * tol
        assert abs(run.trolley[-1] - distance) <= 1e-3
        assert end * rd.dt <= np.flatnonzero(free.command)[-1] * rd.dt + 1.0


def test_a_swing_bound_the_tables_cannot_hold_is_refused_naming_the_key(tmp_path):
    cf = planned_file(tmp_path, plan="max_swing_deg = 0.15\n")
    with pytest.raises(ValueError, match=r"\[plan\] max_swing_deg must be above twice .* 0\.2 deg"):
        plan_tables_of(cf)


@pytest.mark.parametrize("distance", [0.3, 6.0])
def test_the_drives_jerk_limit_holds_on_planned_moves_for_their_stated_cost(planned, tmp_path, distance):
    """The drive's controller averages the planned set-points over n samples: the jerk
    within the limit, the move (n - 1) samples longer, as export c says, the target and the
    residual kept (an average passes no more of the swing's mode than the move)."""
    cf, rd = planned
    tol = cf.plan_options()["tolerance"]
    path = tmp_path / "jerk.toml"
    path.write_text(PLANNED.format(mass="mass = 1500.0", shaper="zvd", kind="offset", control="")
                    .replace("travel = 10.0\n", "travel = 10.0\njerk_max = 1.0\n"))
    jf = load(path)
    jd = runtime_design_of(jf, plan=rd.plan, sensor="none")
    n = jd.jerk_samples
    assert n == math.ceil(2 * 0.4 / (1.0 * 0.01))
    base = runtime_design_of(cf, plan=rd.plan, sensor="none")
    for factor in (0.9, 1.1):
        runs_ = [run_runtime(cf.plant(10.0 * factor), RuntimeController(d, 1.0, 10.0), d, 2400,
                             lambda k, t, s: {"target": 1.0 + distance}, rope_error=factor, start=1.0)
                 for d in (base, jd)]
        ends = [np.flatnonzero(r.command)[-1] + 1 for r in runs_]
        assert ends[1] - ends[0] == n - 1
        r = runs_[1].command
        assert np.max(np.abs(np.diff(r, 2))) <= 1.0 * rd.dt ** 2 * (1 + 1e-9)
        assert abs(runs_[1].trolley[-1] - 1.0 - distance) <= 1e-3
        assert np.max(np.abs(runs_[1].theta3[ends[1]:])) <= 1.05 * tol
