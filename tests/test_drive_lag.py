"""The drive's lag from a log of set-points and measured speed (tests/drive_logs.py): the
truth is the lag, dead time or PI loop the log was made with."""
import contextlib
import json

import numpy as np
import pytest
from drive_logs import PI, lag_log, pi_log, pi_response
from hypothesis import given, settings
from hypothesis import strategies as st

from antisway.cli import main
from antisway.cranefile.reader import parse
from antisway.identify.drive_lag import identify_lag, second_order_zoh
from antisway.identify.logs import DriveLog, LogError, read_drive_log


def test_the_lag_and_its_interval_hold_the_truth():
    inside = 0
    for seed in range(20):
        tau = 0.1 + 0.05 * seed
        r = identify_lag(lag_log(seed, tau=tau))
        assert r.first_order and not r.notes
        assert r.lag_value == pytest.approx(tau, rel=0.02)
        inside += r.lag_ci[0] <= tau <= r.lag_ci[1]
        assert r.lag.params["gain"] == pytest.approx(1.0, abs=0.005)
    assert inside >= 16  # about 95 % of 20


def test_a_dead_time_is_found_and_taken_into_the_lag():
    r = identify_lag(lag_log(3, tau=0.2, delay=0.1))
    assert r.lag.params["tau"] == pytest.approx(0.2, rel=0.03)
    assert r.lag.params["delay"] == pytest.approx(0.1, abs=0.005)
    assert r.lag_value == pytest.approx(0.3, rel=0.03)
    assert any("dead time" in n for n in r.notes)


def test_a_ringing_pi_loop_is_not_called_a_first_order_lag():
    r = identify_lag(pi_log(1))
    assert not r.first_order and any("not a first-order lag" in n for n in r.notes)
    w_true = np.sqrt(PI["ki"] / PI["m"])
    z_true = (PI["kp"] + PI["c"]) / (2 * PI["m"] * w_true)
    assert r.second.params["omega"] == pytest.approx(w_true, rel=0.02)
    assert r.second.params["zeta"] == pytest.approx(z_true, rel=0.05)
    # the response the log shows is the loop's own, to what seven averaged segments of a
    # minute's log determine (about 15 % in gain near the resonance)
    assert len(r.response) >= 4
    for f, gain, phase in r.response:
        h = pi_response([f])[0]
        assert gain == pytest.approx(abs(h), rel=0.2)
        assert phase == pytest.approx(np.degrees(np.angle(h)), abs=8.0)
    # the second-order model's response is the loop's too, where the log is not coherent
    f = np.array([0.3, 0.7, 1.5])
    np.testing.assert_allclose(np.abs(r.second.response(f)), np.abs(pi_response(f)), rtol=0.05)


def test_logs_that_cannot_tell_a_lag_are_refused():
    t = np.arange(0, 30, 0.01)
    with pytest.raises(LogError, match="set-point never changes"):
        identify_lag(DriveLog(t, np.full(t.size, 0.3), 0.3 + 0.001 * np.sin(t), {}))
    with pytest.raises(LogError, match="too short"):
        identify_lag(DriveLog(t[:20], t[:20], t[:20], {}))
    with pytest.raises(LogError, match="cannot resolve it"):
        identify_lag(lag_log(2, tau=0.001, noise=1e-4))


def test_the_cli_prints_a_lag_the_crane_file_takes(tmp_path, capsys):
    log = lag_log(4, tau=0.42)
    p = tmp_path / "drive.csv"
    p.write_text("time_ms;v_ref;v_meas\n" + "".join(
        f"{1000 * a:.1f};{float(b)!r};{float(c)!r}\n" for a, b, c in zip(log.t, log.setpoint, log.speed)))
    assert main(["drive-lag", str(p)]) == 0
    out = capsys.readouterr().out
    line = next(x for x in out.splitlines() if x.startswith("lag = "))
    crane = ("[crane]\nrope_length = 8.0\n[drive]\nv_max = 1.0\na_max = 0.4\n" + line +
             "\n[controller]\nsample_time = 0.01\n")
    assert parse(crane).drive.lag == pytest.approx(0.42, rel=0.02)
    assert main(["drive-lag", str(p), "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["columns"]["time_unit"] == "ms" and rep["lag_ci_s"][0] < 0.42 < rep["lag_ci_s"][1]
    assert main(["drive-lag", str(p), "--columns", "a,b"]) == 2
    err = capsys.readouterr().err
    assert "three names" in err and len(err.strip().splitlines()) == 1


_CELL = st.one_of(st.floats(-1e3, 1e3), st.floats(allow_nan=True, allow_infinity=True),
                  st.sampled_from(["", "x", "1e308", "-0", "nan"]))


@settings(max_examples=150, deadline=None)
@given(st.text(alphabet="0123456789.,;-+eEnaN\n tvrefspdcm_", max_size=300),
       st.lists(st.tuples(_CELL, _CELL, _CELL), max_size=120), st.booleans())
def test_fuzzed_drive_logs_raise_only_log_errors(text, rows, ordered):
    # free text, and logs with the right header whose cells are anything, on a clock that
    # runs forward or not
    body = [(k * 0.01 if ordered else a, b, c) for k, (a, b, c) in enumerate(rows)]
    table = "t,v_ref,v_meas\n" + "".join(f"{a},{b},{c}\n" for a, b, c in body)
    for log_text in (text, table):
        with contextlib.suppress(LogError):
            identify_lag(read_drive_log(log_text))


def test_the_fuzz_reaches_the_fit():
    # the structured half of the fuzz builds logs the fit runs on, so a fault there is seen
    rows = [(k * 0.01, 0.3 * (k > 40), 0.3 * (k > 40) * (1 - np.exp(-(k - 40) / 20)))
            for k in range(200)]
    table = "t,v_ref,v_meas\n" + "".join(f"{a},{b},{c}\n" for a, b, c in rows)
    assert identify_lag(read_drive_log(table)).lag_value == pytest.approx(0.2, rel=0.05)


@settings(max_examples=200)
@given(dt=st.floats(1e-3, 0.1), wdt=st.floats(1e-3, 3.0),
       zeta=st.one_of(st.just(1.0), st.floats(0.02, 2.0)))
def test_the_closed_form_hold_is_scipys(dt, wdt, zeta):
    from scipy.signal import cont2discrete

    omega = wdt / dt
    den = [1.0, 2 * zeta * omega, omega * omega]
    got = second_order_zoh(dt, omega, zeta)
    for num, b in (([omega * omega], got[0]), ([omega, 0.0], got[1])):
        want_b, want_a, _ = cont2discrete((num, den), dt, method="zoh")
        scale = np.abs(want_b).max()
        np.testing.assert_allclose(got[2], np.ravel(want_a), rtol=0, atol=1e-12)
        np.testing.assert_allclose(b, np.ravel(want_b), rtol=0, atol=1e-6 * scale)


@given(dt=st.floats(1e-3, 0.1), wdt=st.floats(0.01, 1.0), zeta=st.floats(0.02, 0.95))
def test_the_held_step_is_the_textbook_step_response_at_the_samples(dt, wdt, zeta):
    from scipy.signal import lfilter

    omega = wdt / dt
    t = dt * np.arange(1, 400)
    wd = omega * np.sqrt(1 - zeta * zeta)
    env = np.exp(-zeta * omega * t)
    low = 1 - env * (np.cos(wd * t) + zeta * omega / wd * np.sin(wd * t))
    zero = omega * env * np.sin(wd * t) / wd  # w s / (...): w times the impulse response
    b_low, b_zero, a = second_order_zoh(dt, omega, zeta)
    u = np.ones(t.size + 1)
    np.testing.assert_allclose(lfilter(b_low, a, u)[1:], low, atol=1e-9)
    np.testing.assert_allclose(lfilter(b_zero, a, u)[1:], zero, atol=1e-9)
