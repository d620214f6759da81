"""Sway feedback, each checked against an independent computation.

Drive: the speed loop's ODE by solve_ivp, and its limits over random set-points. Model:
the continuous linear system integrated by solve_ivp. Regulator: closed-loop eigenvalues
computed here. Observer: its covariance against scipy's discrete Riccati solution on long
noisy runs. Closed loop: a per-crane solve_ivp loop driving the same controller.
"""
import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp
from scipy.linalg import solve_discrete_are

from antisway.cli import main
from antisway.cranefile.reader import ConfigError, parse
from antisway.control import (
    STATUS,
    Drive,
    Reference,
    Sensors,
    SwayController,
    SwaySensor,
    Weights,
    design_feedback,
    sampled_model,
    simulate_closed_loop,
)
from antisway.control.scenario import build_controller, feedforward_setpoints
from antisway.control.scores import settle_time
from antisway.motion import AccelCommand, HoistMove, TrapezoidalMove, shape
from antisway.plants import build_plant
from antisway.shapers import multimode
from antisway.plants.wind import Wind

DT = 0.01


def rig(l):
    return build_plant("slender", l, length=3.0, mass=2000.0, hook_mass=300.0)


NOMINAL = rig(11.0)
SENSOR = SwaySensor("offset", "hook", 0.0, 0.0, 0.1, 0.05, 0.0)
PERFECT = Sensors(SENSOR, 0.0, 0.0, 0.0)


def _move():
    return shape(TrapezoidalMove.from_limits(6.0, 1.0, 0.4),
                 multimode("zvd", NOMINAL.natural_frequencies(), zeta=0.0))


# --- drive -------------------------------------------------------------------------

@pytest.mark.parametrize("lag", [0.0, 0.05, 0.2])
def test_drive_advance_matches_the_speed_loop_ode(lag):
    d = Drive(1.0, 0.4, lag)
    rng = np.random.default_rng(1)
    x = v = a = r = 0.0
    for _ in range(30):
        r1 = float(d.ramp(r, r + rng.normal(0, 0.01), DT))
        alpha = (r1 - r) / DT
        if lag == 0.0:
            f = lambda t, s: [s[1], alpha]
            y0 = [x, v]
        else:  # tau a' = r' - a
            f = lambda t, s: [s[1], s[2], (alpha - s[2]) / lag]
            y0 = [x, v, a]
        sol = solve_ivp(f, (0, DT), y0, rtol=1e-12, atol=1e-14, method="DOP853")
        x, v, a, _, _ = d.advance(x, v, a, r, r1, DT)
        assert x == pytest.approx(sol.y[0, -1], abs=1e-12)
        assert v == pytest.approx(sol.y[1, -1], abs=1e-12)
        if lag:
            assert a == pytest.approx(sol.y[2, -1], abs=1e-10)
        r = r1


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(-5, 5), min_size=5, max_size=60), st.sampled_from([0.0, 0.01, 0.2, 1.0]))
def test_drive_never_exceeds_its_limits(requests, lag):
    d = Drive(0.8, 0.3, lag)
    x = v = a = r = 0.0
    for q in requests + [float("nan")]:
        r1 = d.ramp(r, q, DT)
        for s in np.linspace(0, DT, 5):  # inside the sample too
            alpha = (r1 - r) / DT
            acc = alpha if lag == 0 else alpha + (a - alpha) * math.exp(-s / lag)
            assert abs(acc) <= 0.3 * (1 + 1e-12)
        x, v, a, _, _ = d.advance(x, v, a, r, r1, DT)
        assert abs(v) <= 0.8 * (1 + 1e-12) and abs(a) <= 0.3 * (1 + 1e-12)
        r = r1


@settings(max_examples=40, deadline=None)
@given(st.lists(st.one_of(st.floats(-5, 5), st.just(float("nan")), st.just(float("inf"))),
                min_size=1, max_size=80),
       st.sampled_from([0.0, 0.01, 0.2, 1.0]))
def test_a_lane_run_ahead_gives_the_bits_of_the_per_sample_drive(requests, lag):
    # ramp_sequence and run are the sample-by-sample ramp and advance, for one lane
    d = Drive(0.8, 0.3, lag)
    r = np.zeros(3)
    x = v = a = np.zeros(3)
    ramped, states, coeffs = [], [], []
    for q in requests:
        r1 = d.ramp(r, np.full(3, q), DT)
        ramped.append(r1[0])
        states.append((x[0], v[0], a[0]))
        x, v, a, alpha, beta = d.advance(x, v, a, r, r1, DT)
        coeffs.append((alpha[0], beta[0]))
        r = r1
    seq = d.ramp_sequence(0.0, requests, DT)
    np.testing.assert_array_equal(seq, ramped)
    xs, vs, as_, alphas, betas = d.run(seq, DT)
    np.testing.assert_array_equal(np.stack([xs, vs, as_], axis=1), np.array(states))
    np.testing.assert_array_equal(np.stack([alphas, betas], axis=1),
                                  np.array(coeffs)[:-1].reshape(-1, 2))


def test_drive_refuses_bad_limits():
    with pytest.raises(ValueError, match="lag must lie in"):
        Drive(1.0, 0.4, -0.1)
    with pytest.raises(ValueError, match="v_max"):
        Drive(float("nan"), 0.4)


# --- sampled model and regulator ------------------------------------------------------

@pytest.mark.parametrize("lag", [0.0, 0.2])
def test_sampled_model_matches_the_continuous_system(lag):
    model = sampled_model(NOMINAL, lag, DT)
    A, B, Bw = model.A, model.B, model.Bw
    rng = np.random.default_rng(2)
    z0 = rng.normal(0, 0.01, model.n_states)
    alpha, F = 0.3, 150.0
    sol = solve_ivp(lambda t, z: A @ z + B * alpha + Bw * F, (0, DT), z0, rtol=1e-12, atol=1e-15)
    assert np.allclose(model.Phi @ z0 + model.Gamma * alpha + model.Gw * F, sol.y[:, -1], atol=1e-12)
    # and the linear chain part is the plant's own linearisation (complex step of rhs)
    n = NOMINAL.n_links
    state = np.zeros(2 * n)  # about rest
    h = 1e-20
    J = np.array([NOMINAL.rhs(state + 1j * h * e, 0.0).imag / h for e in np.eye(2 * n)]).T
    assert np.allclose(A[:2 * n, :2 * n], J, atol=1e-9)


@pytest.mark.parametrize("lag", [0.0, 0.2, 0.5])
def test_loop_is_stable_at_every_tabulated_rope(lag):
    d = design_feedback(rig, (4.0, 18.0), Drive(1.0, 0.4, lag), Sensors(SwaySensor()), DT,
                        table_points=8)
    assert d.ropes.tolist() == pytest.approx(np.linspace(4, 18, 8).tolist())
    m = d.n_states
    for p, l in enumerate(d.ropes):
        model = sampled_model(rig(l), lag, DT)  # built again here, not taken from the design
        lam = np.linalg.eigvals(model.Phi - np.outer(model.Gamma, d.K[p]))
        assert np.max(np.abs(lam)) < 1.0
        # the observer's error dynamics (prediction form, trolley and sway rows) too
        H = np.zeros((2, m + 1))
        H[0, d.x_index] = 1.0
        H[1, :d.n_links] = d.sway_arms[p]
        R = np.diag([d.sensors.trolley_variance, d.sensors.sway.variance])
        Pp = solve_discrete_are(d.Phi[p].T, H.T, d.Qd[p] + 1e-15 * np.eye(m + 1), R)
        L = d.Phi[p] @ Pp @ H.T @ np.linalg.inv(H @ Pp @ H.T + R)
        assert np.max(np.abs(np.linalg.eigvals(d.Phi[p] - L @ H))) < 1.0


# --- observer --------------------------------------------------------------------------

def test_observer_covariance_matches_its_riccati_solution():
    """A long run of the linear model with the filter's own noise statistics: the
    empirical covariance of the prediction error equals the Riccati solution."""
    sway = SwaySensor("offset", "hook", 0.01, 0.0, DT, 0.0, 0.0)  # a frame every sample
    sensors = Sensors(sway, 0.003, 0.0, 0.0)
    d = design_feedback(rig, (11.0, 11.0), Drive(1.0, 0.4, 0.2), sensors, DT,
                        Weights(force_rate_n=100.0, model_accel=0.02))
    m = d.n_states
    K_samples = 30000
    lanes = 32
    c = SwayController(d, Reference.at_rest(0.0, K_samples), "feedback")
    c.start(lanes, np.full(lanes, 11.0))
    rng = np.random.default_rng(5)
    Phi, Gam, Qd = d.Phi[0], d.Gamma[0], d.Qd[0]
    chol = np.sqrt(np.diag(Qd))  # Qd is diagonal
    z = np.zeros((lanes, m + 1))
    errs = []
    for k in range(K_samples):
        if k > 2000:
            errs.append(z - c.z)  # c.z: the prediction for this sample
        y_x = z[:, d.x_index] + 0.003 * rng.standard_normal(lanes)
        y_s = z[:, :d.n_links] @ d.sway_arms[0] + 0.01 * rng.standard_normal(lanes)
        c.step(y_x, np.full(lanes, 11.0), (k, y_s))
        alpha = c._hist[k % len(c._hist)]["du"]  # the applied deviation input
        z = z @ Phi.T + np.outer(alpha, Gam) + rng.standard_normal((lanes, m + 1)) * chol
    E = np.array(errs)  # (samples, lanes, states)
    per_lane = np.mean(E ** 2, axis=0)  # each lane an independent run
    emp = per_lane.mean(axis=0)
    # sampling error from the spread between independent runs
    se = per_lane.std(axis=0, ddof=1) / np.sqrt(lanes)
    H = np.zeros((2, m + 1))
    H[0, d.x_index] = 1.0
    H[1, :d.n_links] = d.sway_arms[0]
    R = np.diag([sensors.trolley_variance, sway.variance])
    P = solve_discrete_are(Phi.T, H.T, Qd, R)
    idx = list(range(m + 1))  # angles, rates, x, v, a, F
    for i in idx:
        assert abs(emp[i] - P[i, i]) <= 4 * se[i] + 1e-18 * P[-1, -1], i  # (the acceleration: exact)
        assert se[i] <= 0.1 * P[i, i]  # and the run is long enough to tell
    # the filter's own covariance converged to it too
    assert np.allclose(c.P[0][idx, idx], np.diag(P)[idx], rtol=1e-3)


# --- closed loop -------------------------------------------------------------------------

def _ivp_loop(crane, controller, t_end, hoist, wind, drive):
    """The same controller on one crane, the chain and drive integrated by solve_ivp."""
    n = crane.n_links
    K = int(round(t_end / DT)) + 1
    s = np.zeros(2 * n + 3)  # angles, rates, x, v, a
    controller.start(1, [hoist.length(0.0)])
    out = np.empty((n, K))
    pending = {}
    r = 0.0
    every = controller.design.sensors.sway.frame_samples(DT)
    delay = controller.design.sensors.sway.delay_samples(DT)
    for k in range(K):
        t0 = k * DT
        out[:, k] = s[:n]
        if k % every == 0:
            l = float(hoist.length(t0))
            pending[k + delay] = (k, np.array([l * math.sin(s[0])]))
        sp, _ = controller.step(np.array([s[2 * n]]), np.array([float(hoist.length(t0))]),
                                pending.pop(k, None))
        r1 = float(drive.ramp(r, sp[0], DT))
        alpha = (r1 - r) / DT
        if k == K - 1:
            break

        def f(t, y):
            acc = alpha if drive.lag == 0 else y[-1]
            rope = (float(hoist.length(t)) * 1.0, float(hoist.speed(t)), float(hoist.accel(t)))
            d = crane.rhs(y[:2 * n], acc, rope=rope, wind=float(wind.at(t)))
            tail = [y[2 * n + 1], acc, (alpha - y[-1]) / drive.lag if drive.lag else 0.0]
            return np.concatenate([d, tail])
        sol = solve_ivp(f, (t0, t0 + DT), s, method="DOP853", rtol=1e-12, atol=1e-14)
        s = sol.y[:, -1]
        r = r1
    return out


@pytest.mark.parametrize("lag", [0.0, 0.2])
def test_closed_loop_agrees_with_a_solve_ivp_loop(lag):
    drive = Drive(1.0, 0.4, lag)
    hoist = HoistMove(11.0, 9.0, move_time=2.0, accel_time=0.5, start=0.5)
    wind = Wind(0.0, gust=([0.5, 1.0, 2.0], [0.0, 2000.0, 0.0]))
    t_end = 3.0
    cmd = TrapezoidalMove(1.0, 2.0, 0.5)
    make = lambda: build_controller(rig, (4.0, 18.0), NOMINAL, drive, PERFECT, DT, cmd, t_end,
                                    hoist=hoist, engage="always")
    ours = simulate_closed_loop(NOMINAL, make(), t_end, hoist=hoist, wind=wind)
    ref = _ivp_loop(NOMINAL, make(), t_end, hoist, wind, drive)
    assert np.max(np.abs(ours.angles[0] - ref)) < 1e-8
    assert np.max(np.abs(ours.angles[0])) > 1e-3  # a run that did swing


def test_feedback_adds_nothing_on_the_nominal_plant_in_still_air():
    drive = Drive(1.0, 0.4, 0.2)
    hoist = HoistMove(14.0, 8.0, move_time=12.0, accel_time=3.0, start=1.0)
    cmd = _move()
    t_end = cmd.end_time + 5
    ff = build_controller(rig, (4.0, 18.0), rig(14.0), drive, PERFECT, DT, cmd, t_end, mode="feedforward")
    both = build_controller(rig, (4.0, 18.0), rig(14.0), drive, PERFECT, DT, cmd, t_end,
                            hoist=hoist, engage="always")
    a = simulate_closed_loop(rig(14.0), ff, t_end, hoist=hoist)
    b = simulate_closed_loop(rig(14.0), both, t_end, hoist=hoist)
    assert np.max(np.abs(a.commands - b.commands)) < 1e-9
    assert np.max(np.abs(a.theta3 - b.theta3)) < 1e-9
    assert np.max(np.abs(a.theta3)) > 0.005  # the move swings on the way
    # on a plant off the nominal, the feedback does act
    c = simulate_closed_loop(rig(14.0).scaled(1.1, 1.0), both, t_end, hoist=hoist, rope_error=1.1)
    assert np.max(np.abs(c.commands - a.commands)) > 1e-4


def test_feedback_rejects_a_gust_that_feedforward_cannot():
    drive = Drive(1.0, 0.4, 0.2)
    sensors = Sensors(SwaySensor("offset", "hook", 0.01, 0.0, 0.1, 0.05, 0.0))
    zero = AccelCommand([0.0, 1.0], [0.0], [0.0])
    gust = Wind(0.0, gust=([2.0, 4.0, 7.0], [0.0, 2000.0, 0.0]))
    runs = {}
    for mode in ("feedforward", "feedback"):
        c = build_controller(rig, (11.0, 11.0), NOMINAL, drive, sensors, DT, zero, 40.0, mode=mode)
        runs[mode] = simulate_closed_loop(NOMINAL, c, 40.0, wind=gust)
    tail = runs["feedback"].time > 30.0
    ff_err = np.abs(runs["feedforward"].load_position[0, tail]).max()
    fb_err = np.abs(runs["feedback"].load_position[0, tail]).max()
    assert ff_err > 0.5  # swinging freely, about a metre
    assert fb_err < 0.05  # back within the tender's window


def test_limits_hold_with_noise_dropouts_outages_and_model_error():
    drive = Drive(1.0, 0.4, 0.2)
    sensors = Sensors(SwaySensor("offset", "centre", 0.03, 0.005, 0.1, 0.2, 0.3), 0.002, 0.001, 0.01)
    cmd = _move()
    c = build_controller(rig, (11.0, 11.0), NOMINAL, drive, sensors, DT, cmd, cmd.end_time + 15,
                         engage="always")
    box = NOMINAL.scaled(np.array([0.9, 1.1]), np.array([1.1, 0.9]))
    gust = Wind(300.0, gust=([3.0, 5.0, 8.0], [0.0, 2000.0, 0.0]))
    r = simulate_closed_loop(box, c, cmd.end_time + 15, wind=gust, rope_error=[0.9, 1.1],
                             outages=[(6.0, 9.0)], seed=3)
    assert np.all(np.abs(r.trolley_velocity) <= 1.0 * (1 + 1e-12))
    assert np.all(np.abs(r.trolley_accel) <= 0.4 * (1 + 1e-12))
    assert np.all(np.abs(r.commands) <= 1.0 * (1 + 1e-12))
    assert np.all(np.abs(np.diff(r.commands, axis=1)) <= 0.4 * DT * (1 + 1e-9))
    lost = (r.status & STATUS["sway_lost"]) > 0
    t = r.time
    # during the outage (once a period and the latency have passed) the loop says so ...
    assert lost[:, (t > 6.5) & (t < 9.0)].all()
    # ... and not long after frames come back (random dropouts aside)
    assert not lost[:, (t > 9.6) & (t < 9.8)].all()


def test_bad_measurements_give_a_status_and_a_bounded_command():
    d = design_feedback(rig, (4.0, 18.0), Drive(1.0, 0.4, 0.2), Sensors(SwaySensor()), DT)
    c = SwayController(d, Reference.at_rest(0.0, 100), "feedback")
    c.start(3, [11.0, 11.0, 11.0])
    for k in range(50):
        sp, status = c.step(np.array([np.nan, 0.0, 1e9]), np.array([11.0, np.nan, -1.0]),
                            (k - 5, np.array([0.0, np.inf, np.nan])) if k >= 5 else None)
        assert np.all(np.isfinite(sp)) and np.all(np.abs(sp) <= 1.0)
    assert status[0] & STATUS["trolley_invalid"]
    assert status[1] & STATUS["rope_invalid"] and status[2] & STATUS["rope_invalid"]
    assert status[1] & STATUS["sway_invalid"]


def test_settle_time_against_a_hand_count():
    t = np.arange(10.0)
    e = np.array([[1, 1, 0, 0, 1, 0, 0, 0, 0, 0], [0] * 10, [0] * 9 + [1]]) * 0.1
    got = settle_time(t, e, 0.05)
    assert got[0] == 5.0 and got[1] == 0.0 and np.isnan(got[2])


def test_feedforward_setpoints_are_the_command_speed_at_the_next_sample():
    cmd = TrapezoidalMove(2.0, 4.0, 1.0)
    sp = feedforward_setpoints(cmd, 0.5, 10)
    v = [min(0.5 * (k + 1), 1.0) * (2.0 / 3.0) for k in range(10)]  # 2 m in 4 s, ramps of 1 s
    assert sp[0] == pytest.approx(v[0]) and sp[1] == pytest.approx(2.0 / 3.0)
    assert sp[-1] == pytest.approx(0.0, abs=1e-12)


# --- files and the command line ----------------------------------------------------------

BASE = """[crane]\nrope_length = 11.0\n[payload]\ntype = "slender"\nlength = 3.0\nmass = 2000.0
[hook]\nmass = 300.0\n[drive]\nv_max = 1.0\na_max = 0.4\ntravel = 6.0\n[controller]
sample_time = 0.01\n"""


@pytest.mark.parametrize("extra, message", [
    ("[drive]\nlag = -1\n", "drive.lag must lie in"),
    ("[sensor]\nkind = 'laser'\n", "sensor.kind must be one of"),
    ("[sensor]\nperiod = 0.015\n", "sensor.period must be a whole number"),
    ("[sensor]\nnoise = 2.0\n", "sensor.noise must lie in"),
    ("[control]\nmode = 'fast'\n", "control.mode must be one of"),
    ("[control]\nload_m = 0\n", "control.load_m must lie in"),
    ("[sensor]\ncolour = 1\n", "unknown key sensor.colour"),
])
def test_bad_sections_name_the_key(extra, message):
    text = BASE.replace("[drive]\n", "[drive]\nlag = -1\n") if extra.startswith("[drive]") else BASE + extra
    with pytest.raises(ConfigError, match=message):
        parse(text)


def test_cli_control_json_and_trajectory(tmp_path, capsys):
    f = tmp_path / "c.toml"
    f.write_text(BASE.replace("v_max = 1.0", "v_max = 1.0\nlag = 0.2") + "[sensor]\nkind = 'offset'\n"
                 "[control]\nfeedforward = 'shaper'\n")
    out = tmp_path / "out"
    assert main(["control", str(f), "--target", "4", "--gust", "1000,12,1,1", "--out", str(out),
                 "--json", "--t-end", "30"]) == 0
    rep = json.loads(capsys.readouterr().out)
    for key in ("settling_time_s", "cycle_time_s", "load_error_m", "trolley_error_m",
                "peak_speed_m_s", "peak_accel_m_s2", "residual_deg"):
        assert key in rep
    assert rep["limits_held"] and rep["peak_accel_m_s2"] <= 0.4
    header = (out / "trajectory.csv").read_text().splitlines()[0].split(",")
    for col in ("time_s", "trolley_m", "trolley_accel_m_s2", "rope_m", "load_offset_m", "command_m_s"):
        assert col in header
    rows = (out / "trajectory.csv").read_text().splitlines()
    assert len(rows) == 3002  # header and 0..30 s every 10 ms


@pytest.mark.parametrize("args, message", [
    (["--gust", "1,2"], "--gust takes F,START,RISE,FALL"),
    (["--gust", "1000,5,0,1"], "gust rise must be > 0"),
    (["--target", "-3"], "target must lie in"),
    (["--rope", "50"], "rope must lie in"),
])
def test_cli_control_bad_input_is_one_line(tmp_path, capsys, args, message):
    f = tmp_path / "c.toml"
    f.write_text(BASE)
    assert main(["control", str(f)] + args) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1


# --- MPC ---------------------------------------------------------------------------------

def test_mpc_without_active_limits_is_the_lqr():
    """With one-sample blocks and the Riccati terminal cost, the unconstrained programme's
    first move is the LQR's, whatever the horizon (dynamic programming)."""
    from antisway.control.mpc import MpcController

    d = design_feedback(rig, (11.0, 11.0), Drive(1.0, 0.4, 0.2), PERFECT, DT)
    c = MpcController(d, Reference.at_rest(0.0, 100), "feedback", block=1, blocks=30, replan=1)
    c.start(3, np.full(3, 11.0))
    rng = np.random.default_rng(4)
    err = rng.normal(0, 1e-4, (3, d.n_states))  # small: no limit is active
    u = c._feedback(0, err, d.at(np.full(3, 11.0)))
    lqr = -err @ d.K[0]
    assert np.allclose(u, lqr, rtol=1e-4, atol=1e-6 * np.abs(lqr).max())
    assert not np.any(c.last_status)


def test_mpc_holds_the_limits_on_a_large_gust():
    d = design_feedback(rig, (11.0, 11.0), Drive(1.0, 0.4, 0.2), Sensors(SwaySensor()), DT,
                        Weights(load_m=0.02, load_speed_m_s=0.05))
    zero = AccelCommand([0.0, 1.0], [0.0], [0.0])
    c = build_controller(rig, (11.0, 11.0), NOMINAL, d.drive, d.sensors, DT, zero, 20.0,
                         mode="feedback", controller="mpc", design=d)
    gust = Wind(0.0, gust=([1.0, 3.0, 6.0], [0.0, 3000.0, 0.0]))
    r = simulate_closed_loop(NOMINAL, c, 20.0, wind=gust)
    assert np.abs(r.trolley_accel).max() <= 0.4 * (1 + 1e-12)
    assert np.abs(r.trolley_velocity).max() <= 1.0 * (1 + 1e-12)
    assert np.abs(r.trolley_accel).max() > 0.39  # the limit was reached
    assert not np.any(r.status & STATUS["mpc_fallback"])


def test_control_study_quick(tmp_path):
    from antisway.study.feedback import run_control_study

    h = run_control_study(tmp_path, quiet=True, quick=True)
    for name in ("index.html", "control.csv", "control.json", "settling_vs_latency.png",
                 "gust_response.png"):
        assert (tmp_path / name).stat().st_size > 0
    rows = json.loads((tmp_path / "control.json").read_text())["rows"]
    pick = {(r["part"], r["case"], r["method"]): r for r in rows}
    ff = pick[("gust", "2000 N after", "feedforward")]
    fb = pick[("gust", "2000 N after", "both")]
    assert ff["worst_settling_time_s"] is None  # feedforward cannot remove a gust's swing
    assert fb["residual_deg"] < 0.5 * ff["residual_deg"]
    # a longer drive lag costs the feedforward cycle time
    assert pick[("lag", "0.5 s", "feedforward")]["cycle_time_s"] > \
        pick[("move", "still air", "feedforward")]["cycle_time_s"]
    assert h["cycle_time_s"] == pick[("move", "still air", "both")]["cycle_time_s"]
    # the drive's controller (the exported one) damps the gust over the box where the
    # feedforward alone cannot
    drive = pick[("gust", "2000 N after", "drive (shaper + MPC)")]
    assert drive["worst_settling_time_s"] is not None
    assert drive["residual_deg"] < 0.5 * ff["residual_deg"]
    assert drive["peak_accel_m_s2"] <= 0.4 * (1 + 1e-12)
    # both axes: the diagonal ends on both targets, and on a straight line the load swings
    # in one plane, where the spherical chain is the planar one (no coupling to speak of)
    axes = json.loads((tmp_path / "control.json").read_text())["two_axes"]
    assert [r["axis"] for r in axes] == ["x (trolley)", "y (bridge)"]
    for r in axes:
        assert r["error_mm"] < 1.0 and r["swing_mm"] > 10.0 and r["coupling_mm"] < 0.1
    assert "Both travel axes on the spatial chain" in (tmp_path / "index.html").read_text()


def test_through_drive_without_lag_is_the_exact_simulation():
    from antisway.simulation import metrics
    from antisway.control.from_file import through_drive
    from antisway.simulation.simulate import simulate

    cf = parse(BASE.replace("v_max = 1.0", "v_max = 1.0\nlag = 0.3"))
    crane = cf.plant()
    cmd = _move()
    got = through_drive(cf, crane, cmd, (0.1, 0.1))
    corners = crane.scaled(np.array([1.0, 0.9, 0.9, 1.1, 1.1]), np.array([1.0, 0.9, 1.1, 0.9, 1.1]))
    r = simulate(corners, cmd, cmd.end_time + 30.0)
    exact = np.degrees(np.max(metrics.residual_swing(r, 30.0)))
    assert got["exact_residual_deg"] == pytest.approx(exact, rel=1e-3)
    assert got["lag_s"] == 0.3 and got["arrival_delay_s"] > 0.0  # the lag makes it late


@pytest.mark.parametrize("args, message", [
    (["--t-end", "nan"], "t_end must lie in"),
    (["--t-end", "1e308"], "t_end must lie in"),
    (["--t-end", "2"], "t_end must be >= the move's end"),
    (["--target", "nan"], "--target must lie in"),
    (["--target", "inf"], "--target must lie in"),
    (["--rope", "nan"], "--rope must lie in the crane's rope range"),
    (["--gust", "nan,1,1,1"], "gust force must lie in"),
    (["--gust", "1000,inf,1,1"], "gust start must be >= 0"),
    (["--hoist-to", "nan"], "--hoist-to must lie in"),
    (["--seed", "-1"], "seed"),
])
def test_cli_control_refuses_bad_numbers_in_one_line(tmp_path, capsys, args, message):
    f = tmp_path / "c.toml"
    f.write_text(BASE.replace("travel = 6.0", "travel = 6.0\nhoist_speed = 0.5\nhoist_accel = 0.25")
                 .replace("rope_length = 11.0", "rope_length = { min = 8.0, max = 14.0 }")
                 + "[control]\nfeedforward = 'shaper'\n")
    assert main(["control", str(f)] + args) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_a_drive_lag_never_adds_to_a_planned_moves_residual():
    # a first-order lag multiplies each mode's residual phasor by 1 / (1 + i omega tau),
    # of modulus <= 1, so the plan's box needs no lag axis: checked on the nonlinear chain
    from antisway.control.from_file import through_drive
    from antisway.planning.plan import plan_move

    text = (Path(__file__).parent.parent / "examples" / "gantry-hoisting.toml").read_text()
    cf = parse(text)
    crane = cf.plant()
    p = plan_move(crane, cf.drive.travel, cf.drive.v_max, cf.drive.a_max, sample_time=cf.controller.sample_time,
                  spread=(0.1, 0.1), tolerance=np.radians(0.1))
    for lag in (0.2, 1.0):
        got = through_drive(parse(text.replace("lag = 0.2 ", f"lag = {lag} ")), crane, p.command,
                            (0.1, 0.1))
        w = crane.scaled(np.array([0.9, 1.1]), 1.0).natural_frequencies()[:, 0]
        gain = np.max(1.0 / np.sqrt(1.0 + (w * lag) ** 2))
        assert got["residual_deg"] <= got["exact_residual_deg"] * min(1.0, gain * 1.1)


class _PerSample(SwayController):
    """The feedforward stepped the way a feedback controller is: one sample per kernel call
    (its mode is not "feedforward" between the steps, so the loop cannot run it ahead)."""

    estimate = None

    def step(self, trolley, rope, frame=None):
        self.mode = "feedforward"
        try:
            return super().step(trolley, rope, frame)
        finally:
            self.mode = "stepped"


def test_an_open_loop_feedforward_run_ahead_is_the_run_stepped_sample_by_sample():
    # the whole run in one compiled call gives the bits of the per-sample loop: swing,
    # trolley, sway frames (noise and dropouts), over a box, hoisting, in a gust, with lag
    cf = parse(Path("examples/gantry-hoisting.toml").read_text())
    from antisway.control.from_file import scenario

    sc = scenario(cf, target=10.0, mode="feedforward", box=True, hoist_to=7.0,
                  gust=(800.0, 5.0, 1.0, 2.0))
    ff = sc.controller
    stepped = _PerSample(ff.design, ff.reference, "feedforward")
    stepped.mode = "stepped"
    runs = [simulate_closed_loop(sc.plants, c, sc.t_end, hoist=sc.hoist, wind=sc.wind,
                                 rope_error=sc.rope_error, seed=5) for c in (ff, stepped)]
    a, b = runs
    for key in ("angles", "theta3", "trolley", "commands"):
        np.testing.assert_array_equal(getattr(a, key), getattr(b, key), err_msg=key)
    for key in ("sway", "sway_true", "trolley"):
        np.testing.assert_array_equal(a.measurements[key], b.measurements[key], err_msg=key)
    assert np.isfinite(a.measurements["sway"]).sum() > 100  # frames were seen


def test_weights_the_riccati_equation_cannot_take_are_one_line_naming_the_keys():
    # 1e-300 m of load error squares to an infinite weight: python-control's own message
    # ("Q must be a symmetric matrix") named no key of the crane file
    with pytest.raises(ValueError, match=r"no LQR gain at rope length 11 m.*\[control\] load_m"):
        design_feedback(rig, (11.0, 11.0), Drive(1.0, 0.4, 0.2), Sensors(SwaySensor()), DT,
                        Weights(load_m=1e-300))


def test_a_feedforward_alone_designs_no_regulator():
    # no gain is designed for a controller that never uses one, so python-control (1.5 s
    # to import) is not loaded on the way to the drive check of `antisway plan`
    import subprocess
    import sys

    code = ("import sys; from pathlib import Path; from antisway.cranefile.reader import parse;"
            "from antisway.control.from_file import through_drive;"
            "from antisway.motion import TrapezoidalMove;"
            "cf = parse(Path('examples/gantry-hoisting.toml').read_text());"
            "r = through_drive(cf, cf.plant(), TrapezoidalMove.from_limits(2.0, 1.0, 0.4).command());"
            "print(r['residual_deg'] >= 0, 'control' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["True", "False"]
    ff = build_controller(rig, (11.0, 11.0), NOMINAL, Drive(1.0, 0.4, 0.2), Sensors(), DT,
                          _move(), 20.0, mode="feedforward")
    assert np.all(np.isnan(ff.design.K)) and np.all(np.isnan(ff.design.closed_loop_radius))
    both = design_feedback(rig, (11.0, 11.0), Drive(1.0, 0.4, 0.2), Sensors(), DT)
    assert np.all(np.isfinite(both.K))
    with pytest.raises(ValueError, match="only a feedforward runs ahead"):
        SwayController(both, Reference.at_rest(1.0, 10), "feedback").feedforward_ahead(3)
