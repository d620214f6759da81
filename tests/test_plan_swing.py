"""The swing during a planned move, bounded inside the planner's programme."""
import math

import numpy as np
import pytest

from antisway.cranefile.reader import ConfigError, parse
from antisway.motion import AccelCommand
from antisway.planning.plan import plan_move
from antisway.planning.programme import SwingBound, fixed_rope_map
from antisway.plants import PendulumChain, PointMassCrane
from antisway.simulation.simulate import simulate

FAST = dict(distance=20.0, v_max=2.94, a_max=2.45)  # a point mass on 12 m, a fast gantry


@pytest.mark.parametrize("crane", [PointMassCrane(9.0),
                                   PendulumChain.hook_and_load(8.0, 300.0, 2.0, 2000.0)])
def test_the_swing_rows_are_the_linear_models_swing(crane):
    h, N = 0.1, 80
    a = np.random.default_rng(3).uniform(-0.05, 0.05, N)  # small: the linear model holds
    bound = SwingBound(fixed_rope_map(crane.scaled(np.ones(1), np.ones(1)), h)[0],
                       crane.scaled(np.ones(1), np.ones(1)), h, 1.0)
    S, _ = bound.swing(N)
    cmd = AccelCommand(h * np.arange(N + 1), a, np.zeros(N))
    r = simulate(crane, cmd, N * h, dt=h / 2, model="linear")
    # the rows sample at the midpoints and edges, h / 2 apart, from h / 2 on
    assert np.allclose(S @ a, r.theta3[1:], rtol=1e-6, atol=1e-9 * np.abs(r.theta3).max())


def test_a_bounded_plan_holds_the_swing_on_the_chain_and_says_what_it_costs():
    crane = PointMassCrane(12.0)
    tol = math.radians(0.1)
    free = plan_move(crane, FAST["distance"], FAST["v_max"], FAST["a_max"], tolerance=tol,
                     sample_time=0.01, spread=(0.1, 0.0))
    bound = math.radians(4.0)
    p = plan_move(crane, FAST["distance"], FAST["v_max"], FAST["a_max"], tolerance=tol,
                  sample_time=0.01, spread=(0.1, 0.0), max_swing=bound)
    assert free.peak_swing > 1.5 * bound  # the bound binds
    assert p.duration >= free.duration and p.max_swing == bound
    # checked apart from the planner: the nonlinear chain at the box's corners and between
    factors = np.array([0.9, 0.95, 1.0, 1.05, 1.1])
    r = simulate(crane.scaled(factors, np.ones(5)), p.command, p.duration + 30.0)
    during = r.time <= p.duration
    assert np.all(np.abs(r.theta3[:, during]).max(axis=-1) <= bound * 1.01)
    assert np.all(np.abs(r.theta3[:, ~during]).max(axis=-1) <= tol * 1.05)
    assert abs(p.peak_swing - np.abs(r.theta3[2, during]).max()) < 0.01 * bound
    assert p.position[-1] == pytest.approx(FAST["distance"], abs=1e-9)


def test_a_swing_bound_is_refused_where_it_is_not_planned():
    crane = PointMassCrane(12.0)
    with pytest.raises(ValueError, match="not with a jerk limit or a hoist"):
        plan_move(crane, 5.0, 1.0, 0.5, tolerance=0.002, sample_time=0.01, jerk_max=1.0,
                  max_swing=0.05)
    with pytest.raises(ValueError, match=r"max_swing must lie in \(0, 45 deg\)"):
        plan_move(crane, 5.0, 1.0, 0.5, tolerance=0.002, sample_time=0.01, max_swing=1.0)
    base = ("[crane]\nrope_length = 12.0\n[payload]\ntype = 'point-mass'\n[drive]\nv_max = 1.0\n"
            "a_max = 0.5\ntravel = 5.0\n[controller]\nsample_time = 0.01\n[plan]\n")
    with pytest.raises(ConfigError, match="plan.max_swing_deg is planned for blocks"):
        parse(base + "max_swing_deg = 3.0\njerk_max = 1.0\n")
    with pytest.raises(ConfigError, match=r"plan.max_swing_deg must lie in"):
        parse(base + "max_swing_deg = 50.0\n")
    assert parse(base + "max_swing_deg = 3.0\n").plan_options()["max_swing"] == pytest.approx(
        math.radians(3.0))


@pytest.mark.parametrize("N", [90, 130])
def test_the_swing_rows_added_as_they_bind_give_the_optimum_of_all_of_them(N):
    """solve_lp adds a SwingBound's rows only as a solution breaks them: its optimum is that
    of HiGHS given every row at once, and it keeps every row."""
    from scipy.optimize import linprog
    from scipy.sparse import csr_matrix, vstack

    from antisway.planning.programme import programme, solve_lp

    crane = PointMassCrane(12.0)
    box = crane.scaled(np.array([0.9, 1.0, 1.1]), np.ones(3))
    h, a_max, v_max = 0.1, 2.45, 2.94
    rmap, pm = fixed_rope_map(box, h)
    bounded = SwingBound(rmap, box, h, math.radians(1.5))
    lp = programme(N, h, None, bounded, pm, math.radians(0.05), 12, a_bounds=[(-a_max, a_max)] * N,
                   v_range=(0.0, v_max), end_speed=0.0)
    c = np.concatenate([-lp["reach"] / (v_max * N * h), np.zeros(lp["n_r"] + lp["nv"])])
    rows, bound = lp["swing"]
    every = linprog(c, A_ub=vstack([lp["A_ub"], csr_matrix(rows), csr_matrix(-rows)]),
                    b_ub=np.concatenate([lp["b_ub"], np.full(2 * rows.shape[0], bound)]),
                    A_eq=lp["A_eq"], b_eq=lp["b_eq"], bounds=lp["bounds"], method="highs")
    free = linprog(c, A_ub=lp["A_ub"], b_ub=lp["b_ub"], A_eq=lp["A_eq"], b_eq=lp["b_eq"],
                   bounds=lp["bounds"], method="highs")
    assert np.max(np.abs(rows @ free.x)) > 1.2 * bound  # the bound binds here
    lazy = solve_lp(c, lp)
    assert lazy.status == 0 and every.status == 0
    assert lazy.fun == pytest.approx(every.fun, rel=1e-9, abs=1e-12)
    assert np.max(np.abs(rows @ lazy.x)) <= bound + 1e-7
