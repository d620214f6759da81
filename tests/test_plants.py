"""The crane models checked against independent computations."""
import numpy as np
import pytest
import scipy.linalg
import sympy as sp
from hypothesis import given
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from antisway import PointMassCrane, SlenderPayloadCrane

G = 9.81
lengths_l = st.floats(0.1, 100.0)
lengths_lp = st.floats(0.05, 50.0)


# --- frequencies -------------------------------------------------------------------

@given(lengths_l, lengths_lp)
def test_closed_form_frequencies_equal_eigenvalues_of_A(l, lp):
    crane = SlenderPayloadCrane(l, lp)
    A, _ = crane.linear_system()
    eig = np.sort(np.abs(np.linalg.eigvals(A).imag))[::2]
    np.testing.assert_allclose(crane.natural_frequencies(), eig, rtol=1e-12)


def test_frequencies_are_batched_and_ascending():
    l = np.array([[1.0], [10.0], [30.0]])
    lp = np.array([0.5, 3.0, 19.0])
    crane = SlenderPayloadCrane(l, lp)
    om = crane.natural_frequencies()
    assert om.shape == (3, 3, 2)
    assert np.all(om[..., 0] < om[..., 1])
    for i in range(3):
        for j in range(3):
            np.testing.assert_allclose(
                om[i, j], SlenderPayloadCrane(l[i, 0], lp[j]).natural_frequencies(), rtol=1e-14)


def test_limit_short_payload_gives_simple_pendulum():
    for l in (0.5, 3.0, 40.0):
        low = SlenderPayloadCrane(l, 1e-7).natural_frequencies()[0]
        assert low == pytest.approx(np.sqrt(G / l), rel=1e-6)


def test_limit_short_rope_gives_rod_pendulum():
    for lp in (0.5, 3.0, 40.0):
        low = SlenderPayloadCrane(1e-7, lp).natural_frequencies()[0]
        assert low == pytest.approx(np.sqrt(1.5 * G / lp), rel=1e-6)


def test_point_mass_frequency_and_eigenvalues():
    crane = PointMassCrane(np.array([1.0, 4.0, 25.0]))
    A, _ = crane.linear_system()
    eig = np.sort(np.abs(np.linalg.eigvals(A).imag), axis=-1)[..., 1:]
    np.testing.assert_allclose(crane.natural_frequencies(), eig, rtol=1e-12)
    np.testing.assert_allclose(crane.natural_frequencies()[:, 0], np.sqrt(G / crane.rope_length))


@given(lengths_l, lengths_lp)
def test_mode_shapes_are_eigenvectors_of_A(l, lp):
    crane = SlenderPayloadCrane(l, lp)
    A, _ = crane.linear_system()
    V = crane.mode_shapes()
    om = crane.natural_frequencies()
    for k in range(2):
        # a real mode shape v gives the state eigenvector (v, i omega v)
        x = np.concatenate([V[:, k], 1j * om[k] * V[:, k]])
        np.testing.assert_allclose(A @ x, 1j * om[k] * x, rtol=1e-9, atol=1e-9 * np.abs(A).max())
    assert V[1, 0] > 0 > V[1, 1]


# --- nonlinear equations -------------------------------------------------------------

def _sympy_accelerations():
    """Derive the equations of motion from the Lagrangian, independently of the code."""
    t = sp.symbols("t")
    l, lp, g = sp.symbols("l l_p g", positive=True)
    x = sp.Function("x")(t)
    th1 = sp.Function("theta1")(t)
    th2 = sp.Function("theta2")(t)
    ax = x + l * sp.sin(th1)
    ay = -l * sp.cos(th1)
    bx = ax + lp / 2 * sp.sin(th2)
    by = ay - lp / 2 * sp.cos(th2)
    T = sp.Rational(1, 2) * (sp.diff(bx, t) ** 2 + sp.diff(by, t) ** 2) \
        + sp.Rational(1, 2) * lp**2 / 12 * sp.diff(th2, t) ** 2
    V = g * by
    L = T - V
    eqs = [sp.diff(sp.diff(L, sp.diff(q, t)), t) - sp.diff(L, q) for q in (th1, th2)]
    q1, q2, w1, w2, a1, a2, u = sp.symbols("q1 q2 w1 w2 a1 a2 u")
    subs = {sp.diff(x, t, 2): u, sp.diff(th1, t, 2): a1, sp.diff(th2, t, 2): a2}
    eqs = [e.subs(subs) for e in eqs]
    subs = {sp.diff(th1, t): w1, sp.diff(th2, t): w2, sp.diff(x, t): sp.Symbol("v")}
    eqs = [e.subs(subs).subs({th1: q1, th2: q2}) for e in eqs]
    sol = sp.solve(eqs, [a1, a2], dict=True)[0]
    args = (q1, q2, w1, w2, u, l, lp, g)
    energy = (T + V).subs({sp.diff(x, t): 0}).subs(subs).subs({th1: q1, th2: q2})
    return (sp.lambdify(args, [sol[a1], sol[a2]], "numpy"),
            sp.lambdify((q1, q2, w1, w2, l, lp, g), energy, "numpy"),
            [sp.simplify(e.diff(sp.Symbol("v"))) for e in eqs])


@pytest.fixture(scope="module")
def sympy_model():
    return _sympy_accelerations()


def test_trolley_velocity_does_not_enter_the_equations(sympy_model):
    # the paper's Eq. 5 has x' theta' terms; a correct derivation cancels them
    assert sympy_model[2] == [0, 0]


def test_rhs_matches_sympy_lagrangian(sympy_model):
    acc, _, _ = sympy_model
    rng = np.random.default_rng(1)
    n = 200
    l = rng.uniform(0.2, 40, n)
    lp = rng.uniform(0.1, 25, n)
    state = rng.uniform(-1.2, 1.2, (n, 4)) * np.array([1, 1, 3, 3])
    u = rng.uniform(-5, 5, n)
    crane = SlenderPayloadCrane(l, lp)
    got = crane.rhs(state, u)
    a1, a2 = acc(*state.T, u, l, lp, G)
    np.testing.assert_allclose(got[:, 2], a1, rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(got[:, 3], a2, rtol=1e-10, atol=1e-10)
    np.testing.assert_array_equal(got[:, :2], state[:, 2:])


def test_energy_is_conserved_in_free_swing(sympy_model):
    _, energy, _ = sympy_model
    for l, lp in [(3.0, 3.0), (10.0, 1.0), (1.0, 8.0)]:
        crane = SlenderPayloadCrane(l, lp)
        x0 = np.array([np.radians(30), np.radians(-30), 0.0, 0.0])
        # 40 s: from 6 periods of the slowest crane's low mode to 20 of the shortest's
        sol = solve_ivp(lambda t, x: crane.rhs(x, 0.0), (0, 40), x0, method="DOP853",
                        rtol=1e-13, atol=1e-13, dense_output=False, t_eval=np.linspace(0, 40, 801))
        e = energy(*sol.y, l, lp, G)
        scale = abs(energy(0, 0, 0, 0, l, lp, G))
        assert np.max(np.abs(e - e[0])) / scale < 1e-9
        # the model's own energy function is the same quantity
        np.testing.assert_allclose(crane.energy(sol.y.T), e, rtol=1e-12, atol=1e-12 * scale)


@given(lengths_l, lengths_lp)
def test_jacobian_of_rhs_at_rest_equals_linear_model(l, lp):
    crane = SlenderPayloadCrane(l, lp)
    A, B = crane.linear_system()
    h = 1e-7
    J = np.empty((4, 4))
    for j in range(4):
        e = np.zeros(4)
        e[j] = h
        # complex step: exact derivative to rounding
        J[:, j] = crane.rhs(1j * e, 0.0).imag / h
    Bn = crane.rhs(np.zeros(4, dtype=complex), 1j * h).imag / h
    np.testing.assert_allclose(J, A, rtol=1e-10, atol=1e-12 * np.abs(A).max())
    # M0 is ill-conditioned (~(l/lp)^2) for long ropes and short rods: zeros come out as rounding
    np.testing.assert_allclose(Bn, B, rtol=1e-10, atol=1e-10 * np.abs(B).max())


def test_point_mass_rhs_and_jacobian():
    crane = PointMassCrane(2.0)
    st_ = np.array([0.4, -0.7])
    np.testing.assert_allclose(crane.rhs(st_, 1.5),
                               [-0.7, -(G * np.sin(0.4) + 1.5 * np.cos(0.4)) / 2.0])
    A, B = crane.linear_system()
    h = 1e-20
    J = np.stack([crane.rhs(1j * h * np.eye(2)[j], 0.0).imag / h for j in range(2)], axis=1)
    np.testing.assert_allclose(J, A)
    np.testing.assert_allclose(crane.rhs(np.zeros(2, complex), 1j * h).imag / h, B)


def test_rhs_is_vectorised_over_batch():
    crane = SlenderPayloadCrane(np.array([2.0, 5.0, 9.0]), 3.0)
    state = np.random.default_rng(0).normal(size=(3, 4)) * 0.3
    u = np.array([0.1, -2.0, 0.7])
    got = crane.rhs(state, u)
    for i in range(3):
        one = SlenderPayloadCrane(crane.rope_length[i], 3.0).rhs(state[i], u[i])
        np.testing.assert_allclose(got[i], one, rtol=1e-15)


# --- impulse response ------------------------------------------------------------------

@given(st.floats(0.3, 60.0), st.floats(0.1, 30.0))
def test_impulse_response_equals_matrix_exponential(l, lp):
    crane = SlenderPayloadCrane(l, lp)
    A, B = crane.linear_system()
    t = np.linspace(0.0, 30.0, 31)
    r = crane.impulse_response(t)
    ref = np.array([scipy.linalg.expm(A * ti) @ B for ti in t])
    np.testing.assert_allclose(r.theta1, ref[:, 0], atol=1e-10)
    np.testing.assert_allclose(r.theta2, ref[:, 1], atol=1e-10)


def test_point_mass_impulse_response_equals_matrix_exponential():
    crane = PointMassCrane(5.0)
    A, B = crane.linear_system()
    t = np.linspace(0, 20, 21)
    ref = np.array([scipy.linalg.expm(A * ti) @ B for ti in t])
    np.testing.assert_allclose(crane.impulse_response(t).theta3, ref[:, 0], atol=1e-12)


def test_payload_angle_geometry():
    crane = SlenderPayloadCrane(4.0, 2.0)
    th1, th2 = 0.3, -0.2
    # centre of mass position relative to the trolley, computed directly
    cx = 4.0 * np.sin(th1) + 1.0 * np.sin(th2)
    cy = -4.0 * np.cos(th1) - 1.0 * np.cos(th2)
    assert crane.payload_angle(th1, th2) == pytest.approx(np.arctan2(cx, -cy), abs=1e-15)
    assert PointMassCrane(3.0).payload_angle(0.25) == 0.25


def test_batched_impulse_response_shape():
    crane = SlenderPayloadCrane(np.array([3.0, 10.0]), np.array([3.0, 1.0]))
    r = crane.impulse_response(np.linspace(0, 1, 11))
    assert r.theta3.shape == (2, 11)
    one = SlenderPayloadCrane(10.0, 1.0).impulse_response(np.linspace(0, 1, 11))
    np.testing.assert_allclose(r.theta3[1], one.theta3, rtol=1e-14)


# --- invalid input ----------------------------------------------------------------------

@pytest.mark.parametrize("bad", [0.0, -1.0, np.nan, np.inf, -np.inf])
@pytest.mark.parametrize("param", ["rope_length", "payload_length"])
def test_invalid_lengths_raise_naming_the_parameter(param, bad):
    kwargs = {"rope_length": 3.0, "payload_length": 3.0, param: bad}
    with pytest.raises(ValueError, match=param) as err:
        SlenderPayloadCrane(**kwargs)
    assert "> 0" in str(err.value) and repr(float(bad)) in str(err.value)


@pytest.mark.parametrize("g", [0.0, -9.81, np.nan])
def test_invalid_gravity_raises(g):
    with pytest.raises(ValueError, match="g must"):
        SlenderPayloadCrane(3.0, 3.0, g=g)
    with pytest.raises(ValueError, match="g must"):
        PointMassCrane(3.0, g=g)


def test_invalid_array_element_is_reported():
    with pytest.raises(ValueError, match=r"rope_length .*-2\.0"):
        PointMassCrane(np.array([1.0, -2.0]))


def test_non_broadcastable_lengths_raise():
    with pytest.raises(ValueError, match="broadcast"):
        SlenderPayloadCrane(np.ones(3), np.ones(4))
