"""Moves and shaped commands checked against direct integration and sampling."""
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.integrate import cumulative_trapezoid

from antisway.motion import AccelCommand, SCurveMove, TrapezoidalMove, shape
from antisway.shapers import FAMILIES, design, multimode

SINGLE_MODE = [name for name, f in FAMILIES.items() if not f.needs_box]


def test_trapezoid_profile_values():
    m = TrapezoidalMove(9.0, 3.0, 0.6)
    t, a, v, x = m.command().sample(1e-4)
    assert v.max() == pytest.approx(9.0 / 2.4, rel=1e-12)
    assert x[-1] == pytest.approx(9.0, abs=1e-12)
    # velocity and position equal the numerical integrals of the acceleration
    np.testing.assert_allclose(v, cumulative_trapezoid(a, t, initial=0), atol=2e-3)
    np.testing.assert_allclose(x, cumulative_trapezoid(v, t, initial=0), atol=1e-6)


def test_from_limits_respects_limits():
    m = TrapezoidalMove.from_limits(10.0, 1.0, 0.5)
    assert m.cruise_speed == pytest.approx(1.0) and m.peak_accel == pytest.approx(0.5)
    tri = TrapezoidalMove.from_limits(0.5, 1.0, 0.5)  # too short to reach v_max
    assert tri.accel_time == pytest.approx(tri.move_time / 2)
    assert tri.peak_accel == pytest.approx(0.5) and tri.cruise_speed < 1.0
    assert tri.command().final_position == pytest.approx(0.5)


def test_s_curve_is_jerk_limited_and_arrives():
    m = SCurveMove(9.0, 4.0, 1.0, 0.3)
    c = m.command()
    t, a, v, x = c.sample(1e-4)
    assert np.max(np.abs(np.diff(a))) / 1e-4 <= m.peak_accel / 0.3 * (1 + 1e-9)
    assert c.final_position == pytest.approx(9.0, abs=1e-12)
    assert abs(c.final_velocity) < 1e-12
    np.testing.assert_allclose(v, cumulative_trapezoid(a, t, initial=0), atol=1e-7)


@given(st.floats(0.01, 0.99), st.integers(0, 7))
def test_shaped_command_is_the_convolution(frac, fam):
    move = TrapezoidalMove(4.0, 5.0, 1.2)
    s = design(SINGLE_MODE[fam], 1.7, 0.1)
    shaped = shape(move, s)
    ref = move.command()
    t = frac * shaped.end_time + np.linspace(0, 0.01, 5)
    direct = sum(A * ref.evaluate(t - tau)[0] * (t - tau >= 0) for tau, A in zip(s.times, s.amplitudes))
    np.testing.assert_allclose(shaped.evaluate(t)[0], direct, atol=1e-12)


@pytest.mark.parametrize("name", SINGLE_MODE)
def test_shaping_never_changes_where_the_trolley_stops(name):
    for move in (TrapezoidalMove(9.0, 3.0, 0.6), SCurveMove(2.0, 6.0, 1.5, 0.5)):
        shaped = shape(move, design(name, 2.2, 0.05))
        assert shaped.final_position == pytest.approx(move.distance, abs=1e-12)
        assert abs(shaped.final_velocity) < 1e-12
        assert shaped.end_time == pytest.approx(move.move_time + design(name, 2.2, 0.05).duration)


def test_multimode_shaping_arrives_too():
    s = multimode("zvd", [1.4, 5.5], 0.2)
    c = shape(TrapezoidalMove(2.0, 3.0, 0.6), s)
    assert c.final_position == pytest.approx(2.0, abs=1e-12)


@pytest.mark.parametrize("call, match", [
    (lambda: TrapezoidalMove(-1.0, 3.0, 0.6), "distance"),
    (lambda: TrapezoidalMove(2.0, 0.0, 0.6), "move_time"),
    (lambda: TrapezoidalMove(2.0, 3.0, 1.6), "accel_time"),
    (lambda: TrapezoidalMove(2.0, 3.0, 0.0), "accel_time"),
    (lambda: SCurveMove(2.0, 3.0, 1.0, 0.6), "jerk_time"),
    (lambda: TrapezoidalMove.from_limits(2.0, -1.0, 1.0), "v_max"),
    (lambda: AccelCommand(np.array([0.0, 1.0]), np.array([1.0, 2.0]), np.zeros(2)), "breakpoints"),
])
def test_bad_moves_raise(call, match):
    with pytest.raises(ValueError, match=match):
        call()
