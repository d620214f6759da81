"""The drive controller's one-source kernels (observer, tables, regulator, profile) against
numpy's textbook forms of the same arithmetic, and their compiled path against the plain
one bit for bit. The C and the Structured Text print these kernels; the controller's
agreement tests (Python = C = ST, sample by sample) check them in place."""
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from antisway.control.compiled_kernels import compiled
from antisway.control.observer_kernels import (kf_predict, kf_trolley, kf_update, nominal_step,
                                               tables_at)
from antisway.control.profile import Profile, ramp_position, ramp_speed
from antisway.control.regulator_kernels import (first_omega, frame_swing, lqr_bounded,
                                                push_frame, regulated_error, stand_off,
                                                swing_damper)
from antisway.control.runtime_kernels import rope_rate_offset
from antisway.export.one_source import read

KERNELS = (kf_predict, kf_update, kf_trolley, tables_at, nominal_step, first_omega, push_frame,
           frame_swing, regulated_error, stand_off, swing_damper, lqr_bounded, rope_rate_offset)


@pytest.mark.parametrize("fn", KERNELS, ids=lambda f: f.__name__)
def test_every_kernel_keeps_to_the_one_source_subset(fn):
    assert read(fn).name == fn.__name__


def _spd(rng, n):
    a = rng.standard_normal((n, n))
    return a @ a.T + n * np.eye(n)


@settings(max_examples=25, deadline=None)
@given(st.integers(2, 9), st.integers(0, 2**32 - 1), st.floats(-3.0, 3.0))
def test_the_prediction_is_phi_p_phi_plus_qd_and_compiles_to_the_same_bits(ma, seed, alpha):
    rng = np.random.default_rng(seed)
    phi, P, qd = rng.standard_normal((ma, ma)), _spd(rng, ma), _spd(rng, ma)
    gam, z = rng.standard_normal(ma), rng.standard_normal(ma)
    work = [np.zeros(ma), np.zeros(ma * ma), np.zeros(ma * ma)]
    z1, p1 = z.copy(), P.reshape(-1).copy()
    kf_predict(ma, z1, p1, phi.reshape(-1), gam, qd.reshape(-1), alpha, *work)
    want = phi @ P @ phi.T + qd
    assert np.allclose(z1, phi @ z + gam * alpha, rtol=1e-12, atol=1e-12)
    assert np.allclose(p1.reshape(ma, ma), 0.5 * (want + want.T), rtol=1e-12, atol=1e-10)
    assert np.array_equal(p1.reshape(ma, ma), p1.reshape(ma, ma).T)  # symmetric, exactly
    z2, p2 = z.copy(), P.reshape(-1).copy()
    compiled(kf_predict)(ma, z2, p2, phi.reshape(-1), gam, qd.reshape(-1), alpha, *work)
    assert np.array_equal(z1, z2) and np.array_equal(p1, p2)


@settings(max_examples=25, deadline=None)
@given(st.integers(2, 9), st.integers(0, 2**32 - 1), st.floats(1e-6, 10.0))
def test_the_update_is_the_kalman_update(ma, seed, noise):
    rng = np.random.default_rng(seed)
    P, z, row = _spd(rng, ma), rng.standard_normal(ma), rng.standard_normal(ma)
    y = float(rng.standard_normal())
    z1, p1 = z.copy(), P.reshape(-1).copy()
    kf_update(ma, z1, p1, row, y, noise, np.zeros(ma))
    gain = P @ row / (row @ P @ row + noise)
    assert np.allclose(z1, z + gain * (y - row @ z), rtol=1e-12, atol=1e-12)
    assert np.allclose(p1.reshape(ma, ma), P - np.outer(gain, row @ P), rtol=1e-10, atol=1e-10)
    z2, p2 = z.copy(), P.reshape(-1).copy()
    compiled(kf_update)(ma, z2, p2, row, y, noise, np.zeros(ma))
    assert np.array_equal(z1, z2) and np.array_equal(p1, p2)


def test_a_trolley_reading_updates_its_state_only_when_valid():
    ma, xi = 5, 2
    rng = np.random.default_rng(1)
    P, z = _spd(rng, ma), rng.standard_normal(ma)
    z1, p1 = z.copy(), P.reshape(-1).copy()
    kf_trolley(ma, xi, z1, p1, math.nan, 1e-6, False, np.zeros(ma), np.zeros(ma))
    assert np.array_equal(z1, z) and np.array_equal(p1, P.reshape(-1))
    kf_trolley(ma, xi, z1, p1, 4.0, 1e-6, True, np.zeros(ma), np.zeros(ma))
    row = np.eye(ma)[xi]
    gain = P @ row / (P[xi, xi] + 1e-6)
    assert np.allclose(z1, z + gain * (4.0 - z[xi]), rtol=1e-12, atol=1e-12)


@settings(max_examples=30, deadline=None)
@given(st.integers(1, 6), st.floats(1.0, 30.0), st.integers(0, 2**32 - 1))
def test_the_tables_at_a_rope_are_each_entry_interpolated_and_held_at_the_ends(points, rope, seed):
    rng = np.random.default_rng(seed)
    ma, nl = 4, 2
    ropes = np.sort(rng.uniform(3.0, 25.0, points)) + np.arange(points) * 1e-3
    shapes = [(ma, ma), (ma,), (ma - 1,), (ma - 1,), (nl,), (nl,), (ma, ma)]
    tables = [rng.standard_normal((points,) + s) for s in shapes]
    outs = [np.zeros(int(np.prod(s))) for s in shapes]
    weight = np.zeros(1)
    i = tables_at(rope, ropes, points, ma, nl, *[t.reshape(-1) for t in tables], *outs, weight)
    for t, out in zip(tables, outs):
        flat = t.reshape(points, -1)
        want = [flat[0, j] if points == 1 else np.interp(rope, ropes, flat[:, j])
                for j in range(flat.shape[1])]
        assert np.allclose(out, want, rtol=1e-12, atol=1e-12)
    assert 0 <= i <= max(points - 2, 0) and 0.0 <= weight[0] <= 1.0
    again = [np.zeros_like(o) for o in outs]
    compiled(tables_at)(rope, ropes, points, ma, nl, *[t.reshape(-1) for t in tables], *again,
                        np.zeros(1))
    assert all(np.array_equal(a, b) for a, b in zip(outs, again))


@settings(max_examples=30, deadline=None)
@given(st.floats(0.5, 40.0))
def test_the_first_mode_is_interpolated_in_the_shaper_table_and_clamped(rope):
    ropes = np.array([2.0, 5.0, 9.0, 20.0])
    omegas = np.array([[2.2, 6.0], [1.4, 4.0], [1.04, 3.1], [0.7, 2.0]])
    got = first_omega(rope, ropes, 4, omegas.reshape(-1), 2)
    assert got == pytest.approx(np.interp(rope, ropes, omegas[:, 0]), rel=1e-12)


@settings(max_examples=40, deadline=None)
@given(st.integers(4, 60), st.integers(0, 200), st.floats(0.2, 3.0), st.integers(0, 2**32 - 1))
def test_the_frame_swing_is_the_last_period_s_spread_less_the_noise(window, win_n, omega, seed):
    rng = np.random.default_rng(seed)
    win, win_i, frame_time, noise = rng.normal(0.3, 0.2, window), int(rng.integers(window)), 0.1, 1e-4
    win_n = min(win_n, window)
    frames = np.zeros(1)
    amp = frame_swing(omega, frame_time, win, window, win_i, win_n, noise, frames)
    need = min(math.ceil(2 * math.pi / omega / frame_time), window)
    if win_n < need:
        assert amp == -1.0 and frames[0] == 0.0
        return
    last = win[(win_i - 1 - np.arange(need)) % window]
    spread = last.var() - noise
    assert frames[0] == pytest.approx(last.mean(), rel=1e-12, abs=1e-15)
    assert amp == pytest.approx(math.sqrt(2 * spread) if spread > 0 else 0.0, rel=1e-9, abs=1e-12)
    assert compiled(frame_swing)(omega, frame_time, win, window, win_i, win_n, noise, np.zeros(1)) == amp


def test_the_regulated_error_holds_the_trolley_or_the_load_against_the_reference():
    m, xi = 4, 2
    z, eq = np.array([0.1, -0.2, 3.0, 0.4, 500.0]), np.array([1e-4, 2e-4, 3e-3, 0.0])
    for load in (True, False):
        err = np.zeros(m)
        regulated_error(m, xi, z, eq, 0.25, 0.5, 2.0, load, err)
        want = z[:m] - eq * z[m]
        want[xi] = (want[xi] + 0.25 if load else z[xi]) - (2.0 - 0.5)
        assert np.allclose(err, want, rtol=0, atol=1e-15)


DAMPER_ARGS = (1.1, 1.0, 1.0, 0.3, 3.0, 0.4)  # omega, a_max, gain, slow, track, lead


def _damper_by_hand(load, err, omega, a_max, gain, slow, track, lead, xi=2):
    """The damper as its docstring says it, with the phasor turned by math's cos and sin."""
    nl = len(load)
    s0, v0 = float(np.dot(load, err[:nl])), float(np.dot(load, err[nl:2 * nl]))
    c, sn = math.cos(min(omega * lead, 1.0)), math.sin(min(omega * lead, 1.0))
    s, v = s0 * c + v0 / omega * sn, v0 * c - omega * s0 * sn
    amp = math.hypot(s, v / omega)
    k = gain * omega if amp == 0.0 else min(gain * omega, math.pi * a_max / (2.0 * omega * amp))
    mean_x = err[xi] + k * v / omega ** 2
    return float(np.clip(k * v + track * (k * s - slow * omega * mean_x - err[xi + 1]), -a_max, a_max))


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-3.0, 3.0), min_size=4, max_size=4), st.floats(0.3, 2.0),
       st.floats(0.0, 1.5))
def test_the_damper_is_its_formula_with_the_swing_taken_a_lead_ahead(err, omega, lead):
    load = np.array([1.5, 0.2])
    err = np.asarray(err, float)
    got = swing_damper(2, 2, load, err, omega, 1.0, 1.0, 0.3, 3.0, lead)
    want = _damper_by_hand(load, err, omega, 1.0, 1.0, 0.3, 3.0, lead)
    # the kernel's cosine and sine are series, within 3e-5 up to its 1 rad
    assert abs(got) <= 1.0 and got == pytest.approx(want, rel=1e-4, abs=1e-4)


def test_a_large_swing_gets_the_whole_rate_in_the_sign_of_its_speed_and_the_trolley_is_held():
    load = np.array([1.0, 0.0])  # two links: angles, rates, the trolley at 4 and its speed

    def damper(err, a_max=0.4, lead=0.0):
        return swing_damper(2, 4, load, np.asarray(err, float), 1.0, a_max, 1.0, 0.3, 3.0, lead)

    for v in (-2.0, 2.0):  # at the swing's centre, the load moving fast: the most it can lose
        assert damper([0.0, 0.0, v, 0.0, 0.0, 0.0], lead=0.4) == np.sign(v) * 0.4
    # no swing: the trolley's speed loop alone brings it back (a 1 m error, at rest)
    rate = damper([0.0, 0.0, 0.0, 0.0, 1.0, 0.0], a_max=10.0)
    assert rate == pytest.approx(-3.0 * 0.3 * 1.0)
    # a swing that is not finite is taken as none
    assert damper([np.inf, 0.0, np.nan, 0.0, 1.0, 0.0], a_max=10.0, lead=0.2) == rate


def test_the_lqr_hands_the_rate_to_the_damper_past_a_max_and_takes_it_back_within_the_exit():
    m, nl, xi = 4, 2, 2
    k, load = np.array([1.0, -2.0, 0.5, 0.3]), np.array([1.5, 0.2])
    damping = [0]

    def rate(err, starting=False):
        return lqr_bounded(m, nl, xi, k, load, np.asarray(err, float), *DAMPER_ARGS, 0.5, starting,
                           damping)

    assert rate([0.1, 0.0, 0.2, 0.0]) == pytest.approx(-(0.1 + 0.1)) and damping[0] == 0
    big = [2.0, 0.0, 0.0, 0.5]
    got = rate(big)  # -K e = -2.15: the damper takes it
    assert damping[0] == 1 and got == pytest.approx(_damper_by_hand(load, np.array(big), *DAMPER_ARGS))
    assert rate([0.6, 0.0, 0.0, 0.0]) != pytest.approx(-0.6) and damping[0] == 1  # 0.6 > exit 0.5
    assert rate([0.4, 0.0, 0.0, 0.0]) == pytest.approx(-0.4) and damping[0] == 0  # back within 0.5
    rate(big)
    assert rate([0.6, 0.0, 0.0, 0.0], starting=True) == pytest.approx(-0.6) and damping[0] == 0


def test_the_first_frame_fills_the_ring_and_a_move_s_end_starts_it_anew():
    win, ring = [9.0] * 4, [0, -1]
    push_frame(win, 4, ring, 0.5)  # the first since the start: the load hung so
    assert win == [0.5] * 4 and ring == [1, 4]
    push_frame(win, 4, ring, 0.7)
    assert win == [0.5, 0.7, 0.5, 0.5] and ring == [2, 4]
    ring[1] = 0  # a move ended
    for value in (1.0, 2.0, 3.0):
        push_frame(win, 4, ring, value)
    assert win == [3.0, 0.7, 1.0, 2.0] and ring == [1, 3]  # wrapped; three frames counted
    omega = 2.0 * math.pi / 4.0  # a period of four frames at 1 s
    frames = [0.0]
    assert frame_swing(omega, 1.0, win, 4, ring[0], ring[1], 0.0, frames) == -1.0
    push_frame(win, 4, ring, 4.0)
    assert frame_swing(omega, 1.0, win, 4, ring[0], ring[1], 0.0, frames) > 0.0 and ring[1] == 4


def test_the_stand_off_is_taken_at_a_hand_back_or_when_calm_and_moved():
    sway, eq, taken = np.array([1.0, 0.5]), np.array([2e-4, 1e-4, 3e-3]), [0]
    per_newton = 1.0 * 2e-4 + 0.5 * 1e-4
    fresh = 3e-3 * 0.02 / per_newton

    def lean(acting, was_acting, swing=0.01, lost=False, now=0.0):
        return stand_off(2, 2, sway, eq, 0.02, swing, now, acting, was_acting, 0.02, lost, taken)

    assert lean(False, True) == pytest.approx(fresh) and taken[0] == 1  # handing back
    assert lean(False, False) == pytest.approx(fresh) and taken[0] == 1  # calm, moved
    assert lean(False, False, now=fresh) == fresh and taken[0] == 0  # calm, not moved
    assert lean(False, False, lost=True) == 0.0 and taken[0] == 0  # the sensor lost
    assert lean(True, True) == 0.0 and taken[0] == 0  # acting
    assert lean(False, True, swing=-1.0) == 0.0 and taken[0] == 0  # no period of frames yet


@settings(max_examples=40, deadline=None)
@given(st.floats(-2.0, 2.0), st.floats(-3.0, 3.0), st.floats(0.05, 2.0))
def test_the_ramp_moves_the_speed_by_at_most_a_dt_and_integrates_it(u, request, a):
    dt = 0.01
    u1 = ramp_speed(u, request, a, dt)
    assert abs(u1 - u) <= a * dt * (1 + 1e-12)
    assert (u1 == request) or abs(u1 - u) == pytest.approx(a * dt)
    assert ramp_position(1.0, u, request, a, dt) == pytest.approx(1.0 + 0.5 * (u + u1) * dt)


def test_a_profile_s_numbers_are_its_phases():
    p = Profile(1.0, 0.0, 0.0, 4.0, 1.0, 0.5)  # accelerate 2 s, cruise 2 s, brake 2 s
    assert p.acc == (0.5, 0.0, -0.5) and p.dur == pytest.approx((2.0, 2.0, 2.0))
    assert p.t_end == pytest.approx(7.0) and p.target == 4.0 and p.t0 == 1.0
    assert p.at(4.0) == pytest.approx((2.0, 1.0)) and p.at(9.0) == (4.0, 0.0)


def _hoist(steps, mode=0, target=8.0, speed=0.0, hoist_v=0.5, hoist_a=0.4, start=12.0):
    from antisway.control.hoist_kernel import hoist_step
    hz, hm, prof, brake = [start, 0.0, start, 0.0], [0, 0], [0.0] * 11, [0.0] * 11
    sent, refused = [], []
    for k in range(steps):
        refused.append(hoist_step(mode, target, speed, False, k * 0.01, 0.01, hoist_v, hoist_a,
                                  4.0, 18.0, hz, hm, prof, brake))
        sent.append(hz[3])
    return np.array(sent), refused, hz, hm


def test_the_hoist_reaches_its_target_on_the_rigid_profile_within_its_limits():
    sent, refused, hz, hm = _hoist(1500)
    assert not any(refused) and hz[0] == pytest.approx(8.0, abs=1e-12) and hm == [0, 1]
    assert np.all(np.abs(sent) <= 0.5 + 1e-12)
    assert np.all(np.abs(np.diff(np.concatenate([[0.0], sent]))) <= 0.4 * 0.01 * (1 + 1e-9))
    moving = np.flatnonzero(np.abs(sent) > 0)
    # 4 m at 0.5 m/s and 0.4 m/s^2: 1.25 s up, 6.75 s cruise, 1.25 s down
    assert (moving[-1] + 1) * 0.01 == pytest.approx(Profile(0, 12, 0, 8, 0.5, 0.4).t_end, abs=0.02)


def test_the_hoist_refuses_an_unknown_mode_keeping_its_own_and_a_request_it_does_not_command():
    _, refused, _, hm = _hoist(3, mode=7)
    assert refused == [1, 1, 1] and hm[0] == 0
    _, refused, hz, _ = _hoist(3, hoist_v=0.0)
    assert refused == [1, 1, 1] and hz[0] == 12.0 and hz[3] == 0.0
    _, refused, _, _ = _hoist(3, hoist_v=0.0, target=math.nan)
    assert refused == [0, 0, 0]


def test_the_hoist_at_the_operator_s_speed_brakes_onto_the_rope_s_end():
    sent, refused, hz, _ = _hoist(4000, mode=1, speed=0.5, start=16.0)
    assert not any(refused) and hz[0] <= 18.0 + 1e-9 and hz[0] == pytest.approx(18.0, abs=2e-3)
    assert sent[-1] == 0.0


def test_the_rope_monitor_predicts_through_bad_readings_and_believes_a_jump_after_resync():
    from antisway.control.encoder_kernels import rope_reading
    rope = [10.0, 10.0, 0.0, 0.0]
    args = (0.01, 4.0, 18.0, 0.5, 0.05, 0.3, 0.5)  # dt, lo, hi, margin, frozen, jump, resync
    assert rope_reading(10.001, 0.0, *args, rope) == 0 and rope[0] == 10.001
    assert rope_reading(math.nan, 0.2, *args, rope) == 1 and rope[0] == pytest.approx(10.003)
    assert rope_reading(30.0, 0.2, *args, rope) == 1  # out of range
    codes = [rope_reading(11.0, 0.0, *args, rope) for _ in range(60)]
    first_believed = codes.index(0)  # the jump believed once it stayed off for 0.5 s
    assert set(codes[:first_believed]) == {2} and rope[0] == 11.0
    assert first_believed == pytest.approx(50, abs=1)
    # a reading that stands still while the hoist moves more than frozen_travel is stuck
    stuck = [rope_reading(11.0, -0.5, *args, rope) for _ in range(30)]
    assert stuck[-1] == 1 and stuck.index(1) == pytest.approx(0.05 / (0.5 * 0.01), abs=2)


def test_the_trolley_monitor_sets_the_fault_stop_after_the_timeout_and_clears_it_after_as_long():
    from antisway.control.encoder_kernels import trolley_reading
    x, fault, out = [0.0, 0.0, 0.0, 0.0], [0], [0, 0, 0, 0]
    args = (0.01, 0.0, 30.0, 0.5, 0.05, 0.2)  # dt, lo, hi, margin, frozen, timeout

    def step(reading, sent=0.0):
        trolley_reading(reading, sent, *args, x, fault, out)
        return list(out), fault[0]

    assert step(1.0) == ([1, 0, 0, 0], 0)
    bad = [step(math.nan) for _ in range(25)]
    assert bad[0] == ([0, 1, 0, 0], 0) and bad[-1][1] == 1
    assert [f for _, f in bad].index(1) in (19, 20)  # more than 0.2 s bad (20 sums of 0.01 round up)
    good = [step(1.0 + 0.001 * k, sent=0.1) for k in range(25)]
    cleared = [o[3] for o, _ in good]
    assert cleared.count(1) == 1 and good[-1][1] == 0 and cleared.index(1) in (19, 20, 21)
    frozen = [step(2.0, sent=1.0) for _ in range(10)]
    assert frozen[-1][0] == [0, 0, 1, 0]


@settings(max_examples=40, deadline=None)
@given(st.integers(1, 8), st.integers(0, 2**32 - 1), st.floats(-2.0, 2.0),
       st.lists(st.sampled_from(["acting", "calm", "free"]), min_size=1, max_size=8))
def test_the_nominal_chain_steps_on_the_model_s_own_block_or_rests(m, seed, u, phases):
    """Each sample, written out: rest while the regulator acts or the load is calm, and
    after the regulator acted until the load is calm again once it has not been (the
    make-up after a hand-back is the regulator's); every other sample steps on the model."""
    rng = np.random.default_rng(seed)
    ma = m + 1
    phi, gam, zn = rng.standard_normal((ma, ma)), rng.standard_normal(ma), rng.standard_normal(m)
    got, again, held, held_c = zn.copy(), zn.copy(), np.zeros(1, np.int64), np.zeros(1, np.int64)
    want, acted, left = zn.copy(), False, False
    for phase in phases:
        acting, calm = phase == "acting", phase == "calm"
        nominal_step(m, ma, phi.reshape(-1), gam, got, u, acting, calm, held, np.zeros(m))
        compiled(nominal_step)(m, ma, phi.reshape(-1), gam, again, u, acting, calm, held_c, np.zeros(m))
        if acting:
            acted, left = True, False
        elif calm and left:
            acted, left = False, False
        elif not calm and acted:
            left = True
        rests = acting or calm or acted
        want = np.zeros(m) if rests else phi[:m, :m] @ want + gam[:m] * u
        assert np.allclose(got, want, rtol=1e-12, atol=1e-12)
        assert np.array_equal(got, again) and held[0] == held_c[0]


def test_the_jerk_limit_sends_the_mean_of_the_last_set_points():
    from antisway.control.runtime_kernels import jerk_average
    buf, sent = [0.0] * 4, []
    for k, r in enumerate([1.0, 1.0, 1.0, 1.0, 0.0, 0.0]):
        sent.append(jerk_average(buf, 4, k % 4, r))
    assert sent == [0.25, 0.5, 0.75, 1.0, 0.75, 0.5]


def test_the_commands_refuse_bad_codes_and_a_target_off_the_runway_and_a_bad_stop_stops():
    from antisway.control.runtime_kernels import commands
    cmd, flags, said = [5.0, 0.0], [0, 0], [0, 0, 0, 0]

    def take(mode=0, target=math.nan, speed=0.0, stop=0, fault=False, r=0.5):
        request = commands(mode, target, speed, stop, fault, r, 0.0, 30.0, cmd, flags, said)
        return request, list(said), list(cmd), list(flags)

    assert take(target=8.0) == (0.0, [0, 1, 0, 0], [8.0, 0.0], [0, 0])
    assert take(target=40.0) == (0.0, [1, 0, 0, 0], [8.0, 0.0], [0, 0])  # off the runway
    assert take() == (0.0, [0, 0, 0, 0], [8.0, 0.0], [0, 0])  # NaN: no target, not refused
    assert take(mode=9)[1][0] == 1 and flags[0] == 0  # an unknown mode keeps the one in force
    assert take(mode=1, speed=math.inf)[:2] == (0.0, [1, 1, 0, 0])
    assert take(mode=1, speed=-0.3)[0] == -0.3
    assert take(mode=1, stop=7, r=-0.3)[1:] == ([0, 0, 1, 0], [8.0, -1.0], [1, 1])  # a bad code stops
    assert take(mode=1, stop=2)[1] == [0, 0, 0, 0] and flags[1] == 2
    assert take(mode=1)[1] == [0, 1, 0, 1] and flags[1] == 0  # a quick stop released
    assert take(mode=1, fault=True)[1][2] == 1 and flags[1] == 1  # the fault stop stops


def _reference(steps, stop=0, mode=0, target=6.0, request=0.0, start=(0.0, 0.0), x_ref=None,
               rest=None):
    from antisway.control.trolley_kernel import trolley_reference
    su, prof, flags, aim, brake = list(start), [0.0] * 11, [0, 0], [0.0], [0.0] * 11
    path, replans = [], []
    for k in range(steps):
        x = su[0] if x_ref is None else x_ref
        d = su[0] if rest is None else rest  # where the commands so far come to rest
        replans.append(trolley_reference(stop, k == 0, mode, k == 0, request, 1.0, 1.0,
                                         k * 0.01, 0.01, 1.0, 0.4, 0.0, 30.0, x, d, 0.0,
                                         False, target, 0.0, su, prof, flags, aim, brake))
        path.append(list(su))
    return np.array(path), replans, flags, aim


def test_the_trolley_reference_moves_to_its_target_on_the_rigid_profile():
    path, _, flags, _ = _reference(2000)
    assert path[-1, 0] == pytest.approx(6.0, abs=1e-12) and path[-1, 1] == 0.0 and flags[0] == 1
    assert np.all(np.abs(path[:, 1]) <= 1.0 + 1e-12)
    arrive = np.flatnonzero(path[:, 1] != 0.0)[-1] + 1
    assert arrive * 0.01 == pytest.approx(Profile(0, 0, 0, 6, 1.0, 0.4).t_end, abs=0.011)


def test_the_trolley_reference_brakes_at_the_limits_on_a_shaped_stop_and_onto_a_runway_end():
    path, _, _, _ = _reference(600, stop=1, start=(10.0, 1.0))
    assert path[-1, 0] == pytest.approx(10.0 + 1.0 / (2 * 0.4), abs=1e-9) and path[-1, 1] == 0.0
    path, _, flags, _ = _reference(3000, mode=1, request=1.0, start=(25.0, 0.0))
    assert path[:, 0].max() <= 30.0 + 1e-9 and path[-1, 0] == pytest.approx(30.0, abs=1e-6)
    assert flags[0] == 0


def test_the_trolley_reference_aims_again_for_travel_the_limiter_cut():
    _, replans, _, aim = _reference(5, x_ref=0.02, rest=0.0)  # shaped 2 cm past where it rests
    assert aim[0] == pytest.approx(0.02) and replans[0] and not any(replans[1:])


def _rate_run(shaped, rope, speed, omega, dt, smooth, compiled_path=False):
    """rope_rate_offset over a run of samples: its outputs and the ideal load's states."""
    fn = compiled(rope_rate_offset) if compiled_path else rope_rate_offset
    state = np.array([shaped[0], 0.0, 0.0, shaped[0]]) if compiled_path else [shaped[0], 0.0, 0.0, shaped[0]]
    out, load = [], []
    for k in range(len(shaped)):
        out.append(fn(shaped[k], rope[k], speed[k], omega[k], dt, smooth, False, 0.0, state))
        load.append((state[0], state[1]))
    return np.array(out), np.array(load)


def test_the_rope_rate_offset_s_ideal_load_is_the_phase_time_oscillator():
    """The ideal load against scipy's solution of ``z'' = w^2 (X - z) - (l' / 2 l) z'``
    while a smooth move runs and the rope shortens at 1 m/s, and at rest once the move
    ends; the offset is ``-(l' / 2 l) z' / w^2`` (no lag), 0 with the rope still."""
    from scipy.integrate import solve_ivp
    dt, n = 0.001, 8000
    t = np.arange(n) * dt
    X = 3.0 * (1 - np.cos(np.pi * np.clip(t / 6.0, 0, 1))) / 2  # 3 m in 6 s, smooth
    rope = 12.0 - 1.0 * t
    speed = -np.ones(n)
    omega = np.sqrt(9.81 / rope)
    out, load = _rate_run(X, rope, speed, omega, dt, 0.0)

    def f(tt, y):
        l, w2 = 12.0 - tt, 9.81 / (12.0 - tt)
        x = 3.0 * (1 - math.cos(math.pi * min(tt / 6.0, 1.0))) / 2
        return [y[1], w2 * (x - y[0]) + 0.5 * y[1] / l]
    ref = solve_ivp(f, (0.0, t[-1]), [0.0, 0.0], t_eval=t, rtol=1e-10, atol=1e-12)
    moving = t < 6.0  # after it the shaped position rests, and the ideal load with it
    assert np.abs(load[moving, 0] - ref.y[0][moving]).max() < 2e-3 * np.abs(ref.y[0]).max()
    assert np.abs(load[moving, 1] - ref.y[1][moving]).max() < 2e-3 * np.abs(ref.y[1]).max()
    assert np.all(load[t > 6.0 + 1.5 * dt] == [X[-1], 0.0])
    before = np.concatenate([[0.0], load[:-1, 1]])  # the offset reads the load's speed before its step
    np.testing.assert_allclose((out - X)[moving], (0.5 / rope * before / omega ** 2)[moving],
                               rtol=1e-12, atol=1e-15)
    still, _ = _rate_run(X, rope, np.zeros(n), omega, dt, 0.05)
    assert np.array_equal(still, X)  # the rope still: the shaped position, to the bit


@settings(max_examples=30, deadline=None)
@given(st.floats(0.5, 20.0), st.floats(-1.5, 1.5), st.floats(0.0, 0.5), st.integers(0, 2 ** 31))
def test_the_rope_rate_offset_ends_on_the_shaped_position_and_compiles_to_the_same_bits(
        rope0, speed, smooth, seed):
    """Whatever the rope did during a move, once the rope stops the offset lags to zero and
    is exactly zero from within 1 um: the set-point ends on the shaped position."""
    rng = np.random.default_rng(seed)
    dt, n = 0.01, 3000
    X = np.cumsum(rng.uniform(0.0, 0.01, n))
    X[1500:] = X[1499]
    moving = np.arange(n) < 1000
    sp = np.where(moving, speed, 0.0)
    rope = np.maximum(rope0 + np.cumsum(sp) * dt, 0.5)
    omega = np.sqrt(9.81 / rope)
    out, _ = _rate_run(X, rope, sp, omega, dt, smooth)
    again, _ = _rate_run(X, rope, sp, omega, dt, smooth, compiled_path=True)
    assert np.array_equal(out, again)
    assert np.all(np.isfinite(out))
    assert out[-1] == X[-1]
    assert np.all(out[moving] == X[moving]) if speed == 0.0 else True
