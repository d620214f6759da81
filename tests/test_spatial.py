"""The spatial chain checked as the planar one: a sympy Lagrangian, the energy balance,
the planar chain it must reduce to, and the angular momentum it must conserve."""
import numpy as np
import pytest
import sympy as sp

from antisway import PendulumChain
from antisway.simulation import metrics
from antisway.motion import AccelCommand, HoistMove, TrapezoidalMove, shape
from antisway.plants.spatial import SpatialChain
from antisway.shapers import multimode
from antisway.simulation.simulate import simulate


def _lagrangian(n):
    """q'' of an n-link spatial chain from its Lagrangian (suspension s(t) in x and y, rope
    l(t), Rayleigh damping, wind along x at the lowest centre), as a numeric function."""
    t = sp.symbols("t")
    sx, sy, l = (sp.Function(k)(t) for k in ("sx", "sy", "l"))
    a = [sp.Function(f"a{j}")(t) for j in range(n)]
    b = [sp.Function(f"b{j}")(t) for j in range(n)]
    L = sp.symbols(f"L0:{n}", positive=True)
    m = sp.symbols(f"m0:{n}", positive=True)
    c = sp.symbols(f"c0:{n}", positive=True)
    J = sp.symbols(f"J0:{n}", nonnegative=True)
    d = sp.symbols(f"d0:{n}", nonnegative=True)
    g, F = sp.symbols("g F")
    lengths = [l] + list(L[1:])
    centres = [c[0] / L[0] * l] + list(c[1:])
    e = [sp.Matrix([sp.sin(a[j]) * sp.cos(b[j]), sp.sin(b[j]), -sp.cos(a[j]) * sp.cos(b[j])])
         for j in range(n)]
    joint = sp.Matrix([sx, sy, 0])
    T = V = 0
    for i in range(n):
        r = joint + centres[i] * e[i]
        rd = r.diff(t)
        T += m[i] / 2 * rd.dot(rd) + J[i] / 2 * e[i].diff(t).dot(e[i].diff(t))
        V += m[i] * g * r[2]
        wind_at = r
        joint = joint + lengths[i] * e[i]
    coords = [q for j in range(n) for q in (a[j], b[j])]
    rates = [q.diff(t) for q in coords]
    R = sum(d[j] / 2 * ((rates[2 * j] - (rates[2 * j - 2] if j else 0)) ** 2
                        + (rates[2 * j + 1] - (rates[2 * j - 1] if j else 0)) ** 2)
            for j in range(n))
    Lag = T - V
    eqs = [sp.diff(sp.diff(Lag, rates[k]), t) - sp.diff(Lag, coords[k]) + sp.diff(R, rates[k])
           - F * sp.diff(wind_at[0], coords[k]) for k in range(2 * n)]
    Q = sp.symbols(f"q0:{2 * n}")
    Qd = sp.symbols(f"qd0:{2 * n}")
    Qdd = sp.symbols(f"qdd0:{2 * n}")
    ux, uy, lv, ld, ldd = sp.symbols("ux uy lv ld ldd")
    subs2 = {sx.diff(t, 2): ux, sy.diff(t, 2): uy, l.diff(t, 2): ldd}
    subs2.update({coords[k].diff(t, 2): Qdd[k] for k in range(2 * n)})
    subs1 = {l.diff(t): ld, sx.diff(t): sp.Symbol("vx"), sy.diff(t): sp.Symbol("vy")}
    subs1.update({rates[k]: Qd[k] for k in range(2 * n)})
    eqs = [e_.subs(subs2).subs(subs1).subs({coords[k]: Q[k] for k in range(2 * n)}).subs(l, lv)
           for e_ in eqs]
    Mm = sp.Matrix([[sp.diff(e_, Qdd[k]) for k in range(2 * n)] for e_ in eqs])
    rest = sp.Matrix([e_.subs({q: 0 for q in Qdd}) for e_ in eqs])
    vx, vy = sp.symbols("vx vy")  # the trolley's velocity cancels; any value will do
    args = list(Q) + list(Qd) + [ux, uy, lv, ld, ldd, F, g, vx, vy] + list(L) + list(m) \
        + list(c) + list(J) + list(d)
    fM = sp.lambdify(args, Mm, "numpy")
    fr = sp.lambdify(args, rest, "numpy")

    def qdd(state, ux_, uy_, rope, F_, chain):
        p = chain.planar
        vals = list(state) + [ux_, uy_, *rope, F_, chain.g, 0.7, -0.4] + list(p._length) \
            + list(p._mass) + list(p._com) + list(p._inertia) + list(p._damping)
        return np.linalg.solve(np.array(fM(*vals), float), -np.array(fr(*vals), float).ravel())
    return qdd


@pytest.mark.parametrize("n", [1, 2])
def test_equations_are_the_lagrangian_ones(n):
    from antisway.plants.spatial_kernel import spatial_accel

    chain = (SpatialChain.point_mass(6.0, 2.0) if n == 1 else
             SpatialChain.from_planar(PendulumChain([
                 __import__("antisway").Link(7.0, 150.0, 6.0, 0.0, 20.0),
                 __import__("antisway").Link(3.0, 900.0, 1.4, 700.0, 35.0)])))
    ref = _lagrangian(n)
    rng = np.random.default_rng(n)
    L, m, c, J, d = chain.link_arrays()
    P = np.concatenate([L, m, c, J, d, [chain.g]])
    for _ in range(5):
        state = np.concatenate([rng.normal(0, 0.4, 2 * n), rng.normal(0, 0.6, 2 * n)])
        ux, uy, F = rng.normal(0, 0.5), rng.normal(0, 0.5), rng.normal(0, 300.0)
        rope = (float(L[0]) * rng.uniform(0.6, 1.4), rng.normal(0, 0.5), rng.normal(0, 0.3))
        expected = ref(state, ux, uy, rope, F, chain)
        got = chain.rhs(state, ux, uy, rope, F)[2 * n:]
        compiled = spatial_accel(P, n, state, ux, uy, *rope, F)[2 * n:]
        assert np.allclose(got, expected, rtol=1e-10, atol=1e-10)
        assert np.allclose(compiled, expected, rtol=1e-10, atol=1e-10)


def _rig():
    return PendulumChain.slender(8.0, 3.0, 1000.0, 200.0)


@pytest.mark.parametrize("hoisting", [False, True])
def test_in_the_plane_it_is_the_planar_chain(hoisting):
    hoist = HoistMove.from_limits(8.0, 4.0, 0.5, 0.25, start=1.0) if hoisting else None
    move = TrapezoidalMove.from_limits(6.0, 1.0, 0.4)
    planar = simulate(_rig(), move, 30.0, hoist=hoist)
    spatial = simulate(SpatialChain.from_planar(_rig()), move, 30.0, hoist=hoist)
    assert np.max(np.abs(spatial.theta3_x - planar.theta3)) < 1e-10
    assert np.max(np.abs(spatial.angles[:, 0] - planar.angles)) < 1e-10
    assert np.max(np.abs(spatial.theta3_y)) == 0.0


def _conical(chain):
    """A swing out of every plane: both angles and rates non-zero."""
    n = chain.n_links
    q = np.tile([0.15, -0.1], n)
    qd = np.tile([0.05, 0.2], n)
    return np.concatenate([q, qd])


@pytest.mark.parametrize("hoisting", [False, True])
def test_angular_momentum_about_the_vertical_is_conserved(hoisting):
    chain = SpatialChain.from_planar(_rig())
    hoist = HoistMove.from_limits(8.0, 4.0, 0.5, 0.25, start=1.0) if hoisting else None
    r = simulate(chain, AccelCommand.zero(), 25.0, initial_state=_conical(chain), hoist=hoist)
    states = r.state
    rope = None
    if hoisting:
        rope = (hoist.length(r.time), hoist.speed(r.time))
    Lz = chain.angular_momentum_z(states, None if rope is None else (rope[0], rope[1]))
    assert np.max(np.abs(Lz - Lz[0])) < 1e-9 * max(1.0, abs(Lz[0]))
    assert abs(Lz[0]) > 1.0  # the test swings out of the plane


def test_energy_balance_with_and_without_damping():
    from antisway import Link

    for damping in (0.0, 40.0):
        chain = SpatialChain.from_planar(PendulumChain([Link(6.0, 200.0, 6.0, 0.0, damping),
                                                        Link(2.0, 800.0, 1.0, 250.0, damping)]))
        r = simulate(chain, AccelCommand.zero(), 20.0, dt=0.005, initial_state=_conical(chain))
        states = r.state
        E = chain.energy(states)
        if damping == 0.0:
            assert np.max(np.abs(E - E[0])) < 1e-9 * abs(E[0])
        else:
            qd = states[:, 4:].reshape(-1, 2, 2)
            rel = qd - np.concatenate([np.zeros_like(qd[:, :1]), qd[:, :-1]], axis=1)
            power = np.sum(damping * np.sum(rel * rel, axis=-1), axis=-1)  # 2 R
            lost = np.concatenate([[0.0], np.cumsum(0.5 * (power[1:] + power[:-1]) * 0.005)])
            assert np.max(np.abs(E[0] - E - lost)) < 1e-4 * (E[0] - E[-1])


def test_a_diagonal_move_is_the_planar_move_along_the_diagonal():
    rig = _rig()
    d = 6.0
    diag = TrapezoidalMove.from_limits(d / np.sqrt(2), 1.0 / np.sqrt(2), 0.4 / np.sqrt(2))
    r = simulate(SpatialChain.from_planar(rig), diag, 30.0, command_y=diag)
    planar = simulate(rig, TrapezoidalMove.from_limits(d, 1.0, 0.4), 30.0)
    assert np.max(np.abs(r.theta3 - np.abs(planar.theta3))) < 1e-9
    assert np.max(np.abs(r.theta3_x - r.theta3_y)) < 1e-12
    # each axis shaped on its own from the same modes removes the swing in both
    s = multimode("zvd", rig.natural_frequencies(), 0.0)
    shaped = simulate(SpatialChain.from_planar(rig), shape(diag, s), 40.0,
                      command_y=shape(TrapezoidalMove.from_limits(2.0, 0.6, 0.3), s))
    base = simulate(SpatialChain.from_planar(rig), diag, 40.0,
                    command_y=TrapezoidalMove.from_limits(2.0, 0.6, 0.3))
    assert metrics.residual_swing(shaped, 10.0) < 0.02 * metrics.residual_swing(base, 10.0)
