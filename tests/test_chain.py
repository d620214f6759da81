"""The pendulum chain checked against independent computations: a sympy Lagrangian, the
energy balance of the full inertial system, closed forms and hand integrals."""
import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp

from antisway import (
    Link,
    PendulumChain,
    PointMassCrane,
    SlenderPayloadCrane,
    Wind,
    build_plant,
)
from antisway.motion import AccelCommand, HoistMove, TrapezoidalMove
from antisway.simulation.simulate import simulate

G = 9.81


# --- sympy Lagrangian ---------------------------------------------------------------------

def _lagrangian_accelerations(n):
    """th'' of an n-link chain from its Lagrangian, with l(t), a Rayleigh function and the
    wind's generalised force; returns a numeric function of (state, inputs, parameters)."""
    t = sp.symbols("t")
    x = sp.Function("x")(t)
    l = sp.Function("l")(t)
    th = [sp.Function(f"th{j}")(t) for j in range(n)]
    L = sp.symbols(f"L0:{n}", positive=True)  # L[0] is the nominal rope (com fraction)
    m = sp.symbols(f"m0:{n}", nonnegative=True)
    c = sp.symbols(f"c0:{n}", nonnegative=True)
    J = sp.symbols(f"J0:{n}", nonnegative=True)
    d = sp.symbols(f"d0:{n}", nonnegative=True)
    g, F, w = sp.symbols("g F w")
    lengths = [l] + list(L[1:])
    centres = [c[0] / L[0] * l] + list(c[1:])
    T = 0
    V = 0
    joint_x, joint_y = x, sp.Integer(0)
    for i in range(n):
        px = joint_x + centres[i] * sp.sin(th[i])
        py = joint_y - centres[i] * sp.cos(th[i])
        T += m[i] / 2 * (sp.diff(px, t) ** 2 + sp.diff(py, t) ** 2) + J[i] / 2 * sp.diff(th[i], t) ** 2
        V += m[i] * g * py
        if i < n - 1:
            joint_x += lengths[i] * sp.sin(th[i])
            joint_y -= lengths[i] * sp.cos(th[i])
    arm = w / L[0] * l if n == 1 else w
    wind_x = joint_x + arm * sp.sin(th[-1])
    rates = [sp.diff(q, t) for q in th]
    R = sum(d[i] / 2 * (rates[i] - (rates[i - 1] if i else 0)) ** 2 for i in range(n))
    Lag = T - V
    eqs = [sp.diff(sp.diff(Lag, rates[j]), t) - sp.diff(Lag, th[j]) + sp.diff(R, rates[j])
           - F * sp.diff(wind_x, th[j]) for j in range(n)]
    q = sp.symbols(f"q0:{n}")
    qd = sp.symbols(f"qd0:{n}")
    qdd = sp.symbols(f"qdd0:{n}")
    u, lv, ld, ldd = sp.symbols("u lv ld ldd")
    subs = {sp.diff(x, t, 2): u, sp.diff(l, t, 2): ldd}
    subs.update({sp.diff(th[j], t, 2): qdd[j] for j in range(n)})
    eqs = [e.subs(subs) for e in eqs]
    subs = {sp.diff(l, t): ld, sp.diff(x, t): sp.Symbol("v")}
    subs.update({rates[j]: qd[j] for j in range(n)})
    eqs = [e.subs(subs) for e in eqs]
    eqs = [e.subs({th[j]: q[j] for j in range(n)}).subs(l, lv) for e in eqs]
    v_terms = [sp.simplify(e.diff(sp.Symbol("v"))) for e in eqs]
    eqs = [e.subs(sp.Symbol("v"), 0) for e in eqs]
    Mat = sp.Matrix([[sp.diff(e, a) for a in qdd] for e in eqs])
    rest = sp.Matrix([e.subs({a: 0 for a in qdd}) for e in eqs])
    args = (q, qd, u, lv, ld, ldd, F, L, m, c, J, d, g, w)
    fM = sp.lambdify(args, Mat, "numpy")
    fr = sp.lambdify(args, rest, "numpy")

    def acc(*a):
        return np.linalg.solve(np.array(fM(*a), float), -np.array(fr(*a), float).ravel())

    return acc, v_terms


def _random_chain(rng, n):
    L = rng.uniform(0.5, 12.0, n)
    m = rng.uniform(0.0, 5.0, n)
    m[-1] = rng.uniform(0.5, 5.0)
    c = rng.uniform(0.1, 1.0, n) * L
    J = rng.uniform(0.0, 2.0, n)
    d = rng.uniform(0.0, 3.0, n)
    w = rng.uniform(0.0, 1.0) * L[-1]
    return L, m, c, J, d, w


@pytest.mark.parametrize("n", [1, 2, 3])
def test_rhs_matches_sympy_lagrangian_with_hoist_damping_and_wind(n):
    acc, v_terms = _lagrangian_accelerations(n)
    assert v_terms == [0] * n  # the trolley's velocity drops out of every equation
    rng = np.random.default_rng(10 + n)
    for _ in range(25):
        L, m, c, J, d, w = _random_chain(rng, n)
        chain = PendulumChain([Link(L[j], m[j], c[j], J[j], d[j]) for j in range(n)], G)
        q = rng.uniform(-1.3, 1.3, n)
        qd = rng.uniform(-2.0, 2.0, n)
        u, F = rng.uniform(-3, 3), rng.uniform(-20, 20)
        lv, ld, ldd = L[0] * rng.uniform(0.3, 2.0), rng.uniform(-1, 1), rng.uniform(-0.5, 0.5)
        want = acc(q, qd, u, lv, ld, ldd, F, L, m, c, J, d, G, w)
        got = chain.rhs(np.concatenate([q, qd]), u, rope=(lv, ld, ldd), wind=F, wind_center=w)
        np.testing.assert_allclose(got[n:], want, rtol=1e-10, atol=1e-10 * np.abs(want).max())
        np.testing.assert_array_equal(got[:n], qd)


# --- energy balance ---------------------------------------------------------------------

def _kinematics(chain, th, om, alpha, l, ld, ldd, xd, u):
    """Velocities and accelerations of every centre of mass from the chain's geometry."""
    link = chain.links
    n = len(link)
    L = [l] + [float(k.length) for k in link[1:]]
    kappa = float(link[0].com) / float(link[0].length)
    e = np.array([[np.sin(a), -np.cos(a)] for a in th])
    nn = np.array([[np.cos(a), np.sin(a)] for a in th])
    v = np.zeros((n, 2))
    acc = np.zeros((n, 2))
    pos = np.zeros((n, 2))
    for i in range(n):
        v[i] = [xd, 0.0]
        acc[i] = [u, 0.0]
        for k in range(i + 1):
            a = (kappa * l if i == 0 else float(link[i].com)) if k == i else L[k]
            rate = ld / l if k == 0 else 0.0  # a_i0 is proportional to l
            pos[i] += a * e[k]
            v[i] += a * om[k] * nn[k] + a * rate * e[k]
            acc[i] += (a * alpha[k] * nn[k] - a * om[k] ** 2 * e[k]
                       + 2 * a * rate * om[k] * nn[k] + a * (ldd / l if k == 0 else 0.0) * e[k])
    return pos, v, acc


def _energy_balance(plant=None, rtol=1e-12):
    """(the energy's change less the inputs' work and the damping's dissipation, the
    largest of those terms) over a move, a hoist and a gust, on a two-link chain whose
    right-hand side ``plant(rhs)`` may replace, integrated to ``rtol``."""
    chain = PendulumChain([Link(10.0, 2.0, damping=0.4),
                           Link(3.0, 5.0, 1.2, 1.5, damping=0.8)], G)
    rhs = chain.rhs if plant is None else plant(chain.rhs)
    n = 2
    centre = 2.0
    # every input acts within 16 s (the hoist from 4 s to 14 s, the gust from 2 s to 14 s)
    hoist = HoistMove(10.0, 5.0, 10.0, 3.0, start=4.0)
    trolley = TrapezoidalMove(8.0, 12.0, 3.0).command()
    wind = Wind(4.0, center=centre, gust=([2.0, 8.0, 14.0], [0.0, 15.0, 0.0]))
    m = np.array([float(k.mass) for k in chain.links])
    J = np.array([float(k.inertia) for k in chain.links])
    dmp = np.array([float(k.damping) for k in chain.links])

    def inputs(t):
        a, v, _ = (float(s) for s in trolley.evaluate(t))
        return a, v, float(hoist.length(t)), float(hoist.speed(t)), float(hoist.accel(t)), \
            float(wind.at(t))

    def energy(y, t):
        u, xd, l, ld, ldd, F = inputs(t)
        alpha = rhs(y[:2 * n], u, rope=(l, ld, ldd), wind=F, wind_center=centre)[n:]
        pos, vel, _ = _kinematics(chain, y[:n], y[n:2 * n], alpha, l, ld, ldd, xd, u)
        return np.sum(0.5 * m * np.sum(vel ** 2, axis=1) + 0.5 * J * y[n:2 * n] ** 2
                      + m * G * pos[:, 1])

    def f(t, y):
        u, xd, l, ld, ldd, F = inputs(t)
        th, om = y[:n], y[n:2 * n]
        dy = rhs(y[:2 * n], u, rope=(l, ld, ldd), wind=F, wind_center=centre)
        alpha = dy[n:]
        pos, vel, acc = _kinematics(chain, th, om, alpha, l, ld, ldd, xd, u)
        # generalised forces that hold the trolley (x) and the rope (l) to their profiles
        force = m[:, None] * (acc + [0.0, G])
        d_l = np.array([[np.sin(th[0]), -np.cos(th[0])]] * n)
        d_l[0] *= float(chain.links[0].com) / float(chain.links[0].length)
        Q_x = force[:, 0].sum() - F
        Q_l = np.sum(force * d_l) - F * np.sin(th[0])
        wind_v = (vel[-1, 0] - (float(chain.links[-1].com) - centre) * om[-1] * np.cos(th[-1]))
        rel = om - np.concatenate([[0.0], om[:-1]])
        return np.concatenate([dy, [Q_x * xd, Q_l * ld, F * wind_v, np.sum(dmp * rel ** 2)]])

    y = np.array([0.6, -0.4, 0.0, 0.5, 0, 0, 0, 0])
    e0 = energy(y, 0.0)
    t_end = 16.0  # every input has ended, and the chain swings on
    bp = np.unique(np.concatenate([[0.0, t_end], trolley.breakpoints, hoist.breakpoints,
                                   wind.breakpoints]))
    for a, b in zip(bp[:-1], bp[1:]):
        y = solve_ivp(f, (a, b), y, method="DOP853", rtol=rtol, atol=rtol).y[:, -1]
    work_trolley, work_hoist, work_wind, dissipated = y[2 * n:]
    change = energy(y, t_end) - e0
    scale = max(abs(change), abs(work_trolley), abs(work_hoist), abs(work_wind), dissipated)
    assert min(abs(work_hoist), abs(work_wind), dissipated, abs(work_trolley)) > 1.0
    return abs(change - (work_trolley + work_hoist + work_wind - dissipated)), scale


#: The balance's tolerance, relative to its largest term (integrated to 1e-12, the clean
#: chain's gap is about 2e-12).
BALANCE = 1e-8


def test_energy_balance_with_hoisting_wind_and_damping():
    gap, scale = _energy_balance()
    assert gap < BALANCE * scale


@pytest.mark.parametrize("what, plant", [
    # the rope's speed term of the angular accelerations 1 % off: the chain gains or loses
    # energy the hoist did not give
    ("the hoist's Coriolis term", lambda rhs: lambda y, u, rope, **kw: rhs(y, u, rope=rope, **kw)
     + np.concatenate([[0.0, 0.0], -0.02 * rope[1] / rope[0] * y[2:4]])),
    # the gust's moment arm 1 % long
    ("the wind's arm", lambda rhs: lambda y, u, rope, wind, wind_center: rhs(
        y, u, rope=rope, wind=wind, wind_center=1.01 * wind_center)),
])
def test_the_energy_balance_catches_a_planted_model_error(what, plant):
    # integrated to 1e-9 (the clean chain's gap there is about 1.4e-9): the planted gaps,
    # 4e-3 and 9e-5, are far past the tolerance whatever the integration adds
    gap, scale = _energy_balance(plant, rtol=1e-9)
    assert gap > BALANCE * scale, what


# --- reductions ---------------------------------------------------------------------------

def test_chain_forms_equal_the_closed_form_cranes():
    l = np.array([2.0, 7.0, 25.0])
    lp = np.array([0.5, 3.0, 12.0])
    pairs = [(PendulumChain.point_mass(l), PointMassCrane(l)),
             (PendulumChain.slender(l, lp), SlenderPayloadCrane(l, lp))]
    for chain, crane in pairs:
        np.testing.assert_allclose(chain.natural_frequencies(), crane.natural_frequencies(),
                                   rtol=1e-10)
        np.testing.assert_allclose(chain.mode_shapes(), crane.mode_shapes(), rtol=1e-10, atol=1e-12)
        cmd = TrapezoidalMove(6.0, 5.0, 1.2).command()
        a = simulate(chain, cmd, 25.0)
        b = simulate(crane, cmd, 25.0)
        np.testing.assert_allclose(a.theta3, b.theta3, rtol=0, atol=1e-10)


def test_vanishing_hook_mass_gives_the_slender_model():
    ref = SlenderPayloadCrane(6.0, 2.5).natural_frequencies()
    om = PendulumChain.slender(6.0, 2.5, 1.0, hook_mass=1e-9).natural_frequencies()
    np.testing.assert_allclose(om, ref, rtol=1e-8)


def test_hook_and_load_equals_the_two_point_mass_closed_form():
    # the double pendulum of point masses m1 (at l1) and m2 (l2 further):
    # omega^2 = g (m1+m2)/(2 m1 l1 l2) [ (l1+l2) -+ sqrt((l1+l2)^2 - 4 m1 l1 l2/(m1+m2)) ]
    for l1, m1, l2, m2 in [(8.0, 2.0, 3.0, 10.0), (2.0, 40.0, 1.0, 1.0), (20.0, 1.0, 5.0, 1.0)]:
        M = m1 + m2
        root = np.sqrt((l1 + l2) ** 2 - 4 * m1 * l1 * l2 / M)
        want = np.sqrt(G * M / (2 * m1 * l1 * l2) * np.array([l1 + l2 - root, l1 + l2 + root]))
        got = PendulumChain.hook_and_load(l1, m1, l2, m2).natural_frequencies()
        np.testing.assert_allclose(got, want, rtol=1e-12)


def test_uniform_profile_is_the_uniform_rod():
    rod = PendulumChain.slender(9.0, 4.0, payload_mass=12.0, hook_mass=3.0)
    for density in (lambda s: np.full_like(s, 3.0), np.full(21, 3.0)):
        prof = PendulumChain.profile(9.0, 4.0, density, hook_mass=3.0)
        for a, b in zip(prof.links, rod.links):
            for f in ("length", "mass", "com", "inertia"):
                assert float(getattr(a, f)) == pytest.approx(float(getattr(b, f)), rel=1e-12)


def test_tapered_profile_mass_properties_by_hand():
    # a monopile whose density falls linearly from 900 kg/m at the top to 300 kg/m at 20 m:
    # rho(s) = 900 - 30 s; m = int rho = 12000 kg; int s rho = 900*200 - 10*8000 = 100000;
    # c = 25/3 m; int s^2 rho = 900*8000/3 - 7.5*160000 = 1200000; J = 1.2e6 - m c^2
    L = 20.0
    m, c = 12000.0, 100000.0 / 12000.0
    J = 1200000.0 - m * c * c
    for density in (lambda s: 900.0 - 30.0 * s, 900.0 - 30.0 * np.linspace(0, L, 11)):
        link = PendulumChain.profile(15.0, L, density, hook_mass=5000.0).links[1]
        assert float(link.mass) == pytest.approx(m, rel=1e-12)
        assert float(link.com) == pytest.approx(c, rel=1e-12)
        assert float(link.inertia) == pytest.approx(J, rel=1e-11)


def test_single_link_damping_ratio_closed_form():
    # m l^2 th'' + d th' + m g l th = 0: zeta = d / (2 m l^2 omega)
    l, m, d = 5.0, 3.0, 2.0
    chain = PendulumChain([Link(l, m, damping=d)])
    om = np.sqrt(G / l)
    assert chain.damping_ratios()[0] == pytest.approx(d / (2 * m * l * l * om), rel=1e-10)
    assert np.all(PendulumChain.slender(5.0, 2.0).damping_ratios() == 0)


def test_frequencies_equal_eigenvalues_of_the_state_matrix_for_three_links():
    chain = PendulumChain([Link(12.0, 4.0), Link(2.0, 0.5, 1.0, 0.1), Link(3.0, 8.0, 1.4, 6.0)])
    A, _ = chain.linear_system()
    eig = np.sort(np.abs(np.linalg.eigvals(A).imag))[::2]
    np.testing.assert_allclose(chain.natural_frequencies(), eig, rtol=1e-10)


# --- accuracy of the simulator with every input -----------------------------------------

def test_simulated_angles_match_adaptive_reference_with_hoist_wind_and_damping():
    chain = PendulumChain([Link(14.0, 3.0, damping=1.0), Link(2.5, 6.0, 1.0, 2.0, damping=0.5)])
    hoist = HoistMove(14.0, 6.0, 16.0, 4.0, start=2.0)
    cmd = TrapezoidalMove(10.0, 9.0, 2.0).command()
    wind = Wind(8.0, gust=([3.0, 8.0, 15.0], [0.0, 30.0, 0.0]))
    r = simulate(chain, cmd, 40.0, dt=0.05, hoist=hoist, wind=wind)
    assert r.inputs == ("trolley", "hoist", "wind", "damping")
    bp = np.unique(np.concatenate([[0.0, 40.0], cmd.breakpoints, hoist.breakpoints,
                                   wind.breakpoints]))
    y = np.zeros(4)
    for a, b in zip(bp[:-1], bp[1:]):
        mid = 0.5 * (a + b)
        acc, jerk = (float(v[0]) for v in cmd.segment_values(np.array([a])))

        def f(t, x, a=a, acc=acc, jerk=jerk):
            rope = (float(hoist.length(t)), float(hoist.speed(t)), float(hoist.accel(mid)))
            return chain.rhs(x, acc + jerk * (t - a), rope=rope, wind=float(wind.at(t)))

        sol = solve_ivp(f, (a, b), y, method="DOP853", rtol=1e-12, atol=1e-13, dense_output=True)
        y = sol.y[:, -1]
        m = (r.time >= a) & (r.time <= b)
        ref = sol.sol(r.time[m])
        np.testing.assert_allclose(r.theta1[m], ref[0], atol=1e-8)
        np.testing.assert_allclose(r.theta2[m], ref[1], atol=1e-8)
        th3 = chain.payload_angle(ref[0], ref[1], rope_length=hoist.length(r.time[m]))
        np.testing.assert_allclose(r.theta3[m], th3, atol=1e-8)
    assert np.max(np.abs(r.theta3)) > np.radians(3)  # a real swing, not a trivial one


def test_hoist_profile_below_minimum_rope_is_refused():
    with pytest.raises(ValueError, match="min_rope_length"):
        simulate(PointMassCrane(3.0), AccelCommand.zero(5.0), 10.0,
                 hoist=HoistMove(3.0, 0.3, 4.0, 1.0))


def test_linear_model_refuses_time_varying_inputs():
    with pytest.raises(ValueError, match="model='linear'"):
        simulate(PointMassCrane(3.0), AccelCommand.zero(5.0), 10.0, model="linear",
                 wind=Wind(1.0))


# --- bad parameters -----------------------------------------------------------------------

@pytest.mark.parametrize("kwargs, name", [
    (dict(length=-1.0), "length"), (dict(length=0.0), "length"),
    (dict(length=np.nan), "length"), (dict(length=2.0, mass=-1.0), "mass"),
    (dict(length=2.0, inertia=-0.1), "inertia"), (dict(length=2.0, com=2.5), "com"),
    (dict(length=2.0, com=-0.5), "com"), (dict(length=2.0, damping=-1.0), "damping"),
    (dict(length=2.0, mass=np.inf), "mass"),
])
def test_bad_link_parameters_name_the_parameter(kwargs, name):
    with pytest.raises(ValueError, match=name):
        Link(**kwargs)


def test_chain_without_a_load_is_refused():
    with pytest.raises(ValueError, match="mass of the lowest link"):
        PendulumChain([Link(5.0, 2.0), Link(2.0, 0.0)])
    with pytest.raises(ValueError, match="links"):
        PendulumChain([])
    with pytest.raises(ValueError, match="density"):
        PendulumChain.profile(5.0, 3.0, [1.0, -1.0, 1.0])


def test_a_joint_with_nothing_to_swing_is_refused_but_a_tiny_rod_is_not():
    # a point mass on two massless links: the middle joint's angle moves nothing (the mass
    # matrix m v v^T has rank one), so the chain has no defined second mode
    with pytest.raises(ValueError, match="nothing to swing"):
        PendulumChain([Link(1.0, 0.0), Link(1.0, 1.0)])
    with pytest.raises(ValueError, match="nothing to swing"):
        build_plant("rigged-rod", 8.0, hook_mass=0.0, rigging=2.0, length=6.0, mass=1e3)
    # a rod of 0.1 um and a rope of 0.1 um are extreme but well defined: both kept
    assert np.all(np.isfinite(SlenderPayloadCrane(3.0, 1e-7).natural_frequencies()))
    assert np.all(np.isfinite(SlenderPayloadCrane(1e-7, 40.0).natural_frequencies()))
    # and a hook block makes the point-mass pair a double pendulum again
    w = PendulumChain([Link(1.0, 1e-3), Link(1.0, 1.0)]).natural_frequencies()
    assert w.shape == (2,) and np.all(np.isfinite(w))
