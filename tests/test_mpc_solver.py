"""The MPC's fixed-iteration solver against OSQP at tight settings, on the programmes of a
shift and on random states over the box; its plain and compiled paths; its operation count."""
import ast
import inspect
import textwrap

import numpy as np
import pytest

from antisway.export.one_source import read
from antisway.control.drive import Drive
from antisway.control.from_file import gust_wind, runtime_design_of
from antisway.control.mpc import HORIZON, bounds, condensed, constraint_matrix
from antisway.control.mpc_kernels import mpc_rate
from antisway.control.mpc_solver import ADMM, admm_tables, flops_per_solve, rate_of
from antisway.control.runtime import RuntimeController
from antisway.control.runtime_laws import MpcLaw
from antisway.control.runtime_simulation import run_runtime
from gantry import cf  # noqa: F401 (fixture)

#: How near OSQP's tight solution the first move must be, m/s^2 (0.05 % of the example's
#: a_max; bench_mpc_solver.py measured 1.3e-4 worst over 1 267 such programmes).
FIRST_MOVE_TOL = 2e-4


@pytest.fixture(scope="module")
def design(cf):
    return runtime_design_of(cf, law="mpc")


def _osqp_first_move(d, p, err, r, v_max, a_max):
    """OSQP's answer to the programme at tight settings, its first move clipped to a_max, or
    None where OSQP finds none."""
    import osqp
    import scipy.sparse as sparse

    b, N = HORIZON["block"], HORIZON["blocks"]
    H, G = condensed(d, p, b, N)
    A = constraint_matrix(N, b, d.dt)
    lo, hi = bounds(r, v_max, a_max, np.zeros(N), np.zeros(N))
    s = osqp.OSQP()
    s.setup(P=sparse.triu(sparse.csc_matrix(H), format="csc"), q=G @ err, A=sparse.csc_matrix(A),
            l=lo, u=hi, verbose=False, eps_abs=1e-10, eps_rel=1e-10, max_iter=200_000,
            polishing=True)
    res = s.solve(raise_error=False)
    if res.info.status not in ("solved", "solved inaccurate"):
        return None
    return float(np.clip(res.x[0], -a_max, a_max))


@pytest.fixture(scope="module")
def shift_programmes(cf, design):
    """Every programme the MPC solved over gusts of 1-6 kN at rest and a 12 m move while
    hoisting, at the box's corners and with the drive lag off the declared one."""
    seen = []

    class Recording(MpcLaw):
        def rate(self, k, starting, err, tab, rope, omega, r, v_max, a_max):
            out = super().rate(k, starting, err, tab, rope, omega, r, v_max, a_max)
            if not (k - self.k0) % self.replan:
                seen.append((rope, np.array(err), r, v_max, a_max, out))
            return out

    cases = [(1000.0, 1.0, 1.0, 0.2), (3000.0, 0.9, 1.1, 0.0), (6000.0, 1.1, 0.9, 0.4),
             (6000.0, 1.0, 1.0, 0.2)]
    for force, rope, payload, lag in cases:
        ctl = RuntimeController(design, 5.0, 11.0)
        ctl.law = Recording(design.design)
        run_runtime(cf.plant(11.0).scaled(rope, payload), ctl, design, 5000,
                    lambda k, t, s: {"target": 5.0 if t < 30 else 17.0,
                                     "hoist_target": 11.0 if t < 30 else 6.0},
                    wind=gust_wind(force, 2.0, 2.0, 3.0), drive=Drive(cf.drive.v_max, cf.drive.a_max, lag),
                    start=5.0, seed=2)
    assert len(seen) > 400
    return seen


def test_the_law_runs_this_solver(design):
    ctl = RuntimeController(design, 5.0, 11.0)
    assert isinstance(ctl.law, MpcLaw)


def test_the_first_move_is_osqps_on_the_shifts_programmes(design, shift_programmes):
    from antisway.control.mpc import table_point

    d = design.design
    tables = admm_tables(d)
    worst, checked = 0.0, 0
    for rope, err, r, v_max, a_max, (rate, fallback) in shift_programmes[::4]:
        p = int(table_point(d.ropes, rope)[0])
        ref = _osqp_first_move(d, p, err, r, v_max, a_max)
        assert ref is not None and not fallback
        # the law's answer is the kernel's, and the kernel's is OSQP's
        again, _ = rate_of(tables, p, err, r, v_max, a_max, 0.0, tables.scratch())
        assert again == rate
        worst = max(worst, abs(rate - ref))
        checked += 1
    assert checked > 100 and worst <= FIRST_MOVE_TOL


def test_random_states_get_osqps_first_move_or_the_flag(design):
    # states far harsher than a crane reaches (link angles to 0.6 rad, the trolley 4 m off,
    # a_max lowered to a quarter): 150 iterations do not always converge, and then the
    # answer is flagged (the LQR's damper takes over); an unflagged answer is OSQP's to 2 %
    # of a_max, and most are far nearer
    d = design.design
    tables = admm_tables(d)
    rng = np.random.default_rng(7)
    n = d.n_links
    scale = np.concatenate([np.full(n, 0.3), np.full(n, 0.3), [2.0, 1.0], np.ones(d.n_states - 2 * n - 2)])
    errors, fallbacks = [], 0
    for _ in range(60):
        p = int(rng.integers(d.ropes.size))
        err = scale * rng.normal(size=d.n_states) * rng.uniform(0.01, 1.0)
        v_max, a_max = rng.uniform(0.3, 1.0), rng.uniform(0.1, 0.4)
        r = rng.uniform(-v_max, v_max)
        rate, fallback = rate_of(tables, p, err, r, v_max, a_max, 0.0, tables.scratch())
        ref = _osqp_first_move(d, p, err, r, v_max, a_max)
        assert ref is not None
        if fallback:
            fallbacks += 1
        else:
            errors.append(abs(rate - ref) / a_max)
    errors = np.array(errors)
    assert fallbacks <= 9 and errors.max() <= 0.02 and np.median(errors) <= 1e-6


def test_an_infeasible_programme_is_flagged_where_osqp_finds_no_answer(design):
    d = design.design
    tables = admm_tables(d)
    err = np.zeros(d.n_states)
    for r, infeasible in ((1.05, False), (1.2, True), (3.0, True)):
        _, fallback = rate_of(tables, 3, err, r, 1.0, 0.4, 0.1, tables.scratch())
        assert fallback == infeasible
        assert (_osqp_first_move(d, 3, err, r, 1.0, 0.4) is None) == infeasible


def test_the_plain_and_compiled_paths_are_one_arithmetic(design, shift_programmes):
    from antisway.control.mpc import table_point

    d = design.design
    tables = admm_tables(d)
    for rope, err, r, v_max, a_max, _ in shift_programmes[:: max(1, len(shift_programmes) // 6)]:
        p = int(table_point(d.ropes, rope)[0])
        plain = rate_of(tables, p, err, r, v_max, a_max, 0.1, tables.scratch(), fast=False)
        fast = rate_of(tables, p, err, r, v_max, a_max, 0.1, tables.scratch(), fast=True)
        assert plain == fast


def _count(node, trips) -> int:
    """Floating-point operations of a kernel's statements, by walking its syntax: every
    branch taken, a loop's body times its trip count (``trips``: the loop bound's name ->
    count)."""
    float_names = {a.arg for a in node.args.args
                   if ast.unparse(a.annotation) in ("float", "list[float]")}

    def is_float(e):
        if isinstance(e, ast.Constant):
            return isinstance(e.value, float)
        if isinstance(e, ast.Name):
            return e.id in float_names
        if isinstance(e, ast.Subscript):
            return e.value.id in float_names
        if isinstance(e, ast.BinOp):
            return is_float(e.left)
        if isinstance(e, ast.UnaryOp):
            return is_float(e.operand)
        if isinstance(e, ast.Call):
            return e.func.id == "abs" and is_float(e.args[0])
        return False

    def ops(e):
        if isinstance(e, ast.BinOp):
            return ops(e.left) + ops(e.right) + is_float(e.left)
        if isinstance(e, ast.UnaryOp):
            own = isinstance(e.op, ast.USub) and is_float(e.operand) and not isinstance(e.operand, ast.Constant)
            return ops(e.operand) + own
        if isinstance(e, ast.Compare):
            return ops(e.left) + ops(e.comparators[0]) + is_float(e.left)
        if isinstance(e, ast.BoolOp):
            return sum(ops(v) for v in e.values)
        if isinstance(e, ast.Call):
            return sum(ops(a) for a in e.args) + is_float(e)
        return 0

    def stmts(body):
        total = 0
        for s in body:
            if isinstance(s, ast.Assign):
                if isinstance(s.targets[0], ast.Name) and is_float(s.value):
                    float_names.add(s.targets[0].id)
                total += ops(s.value)
            elif isinstance(s, ast.AugAssign):
                total += ops(s.value) + is_float(s.target)
            elif isinstance(s, ast.If):
                total += ops(s.test) + stmts(s.body) + stmts(s.orelse)
            elif isinstance(s, ast.For):
                bound = s.iter.args[-1]
                total += trips[bound.id] * stmts(s.body)
            elif isinstance(s, ast.Return) and s.value is not None:
                total += ops(s.value)
        return total

    return stmts(node.body)


def test_the_stated_operation_count_is_the_kernels():
    tree = ast.parse(textwrap.dedent(inspect.getsource(mpc_rate))).body[0]
    tree.body = list(read(mpc_rate).body)  # its callees written out, as the C and ST have them
    for m, n, it in ((7, 40, 150), (5, 12, 30)):
        assert _count(tree, {"n": n, "m": m, "iterations": it}) == flops_per_solve(m, n, it)
    # the example's solve: about 0.7 Mflop
    assert 6e5 < flops_per_solve(7, HORIZON["blocks"], ADMM["iterations"]) < 8e5


def test_the_kernels_build_the_condensed_programme(design):
    # the kernels' Hessian and linear map against numpy's (matrix powers and einsum), and
    # their inverse against numpy's, at every table point
    from antisway.control.mpc_kernels import mpc_hessian

    d = design.design
    t = admm_tables(d)
    b, N = HORIZON["block"], HORIZON["blocks"]
    A = constraint_matrix(N, b, d.dt)
    work = t.setup_scratch()
    G = np.zeros_like(t.G)
    for p in range(d.ropes.size):
        H_ref, G_ref = condensed(d, p, b, N)
        mpc_hessian(p, t.m, t.n, b, t.phi, t.gam, t.qw, t.pn, t.rw, *work[:8], work[8], G)
        H = work[8].reshape(N, N)
        assert np.abs(H - H_ref).max() <= 1e-9 * np.abs(H_ref).max()
        Gp = G.reshape(-1, N, t.m)[p]
        assert np.abs(Gp - G_ref).max() <= 1e-9 * np.abs(G_ref).max()
        K = H_ref + ADMM["sigma"] * np.eye(N) + t.rho[p] * A.T @ A
        M = t.M.reshape(-1, N, N)[p]
        assert np.abs(M @ K - np.eye(N)).max() <= 1e-9


def test_the_table_point_is_the_batch_stacks(design):
    from antisway.control.mpc import table_point
    from antisway.control.mpc_solver import point_of

    d = design.design
    for rope in np.concatenate([d.ropes, np.linspace(d.ropes[0] - 1, d.ropes[-1] + 1, 97),
                                (d.ropes[:-1] + d.ropes[1:]) / 2]):
        assert point_of(d, rope) == int(table_point(d.ropes, rope)[0])
