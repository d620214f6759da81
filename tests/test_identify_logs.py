"""Identification on logs as a rig writes them: held updates, a move before the free swing,
drift, dropouts, many columns, ms time, semicolons; refusals with reasons; bounded memory.

The logs come from the nonlinear chain (tests/swing_logs.py); the truth is the chain's
linear natural frequencies.
"""
import contextlib
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from swing_logs import make_log, to_csv

from antisway.cli import main
from antisway.cranefile.reader import ConfigError, parse
from antisway.identify.fit import SWING_HZ_MAX, LogError
from antisway.identify.from_log import identify_log
from antisway.identify.windows import encoder_jitter
from antisway.identify.logs import Log, read_log


def _log(t, theta, trolley=None, kind=None):
    return Log(np.asarray(t, float), np.asarray(theta, float), trolley, kind, 0, {})


def test_confidence_intervals_hold_the_truth_about_95_percent_of_the_time():
    inside = total = 0
    for seed in range(40):
        kind = "one" if seed % 2 == 0 else "two"
        c = make_log(seed, kind)
        fit = identify_log(read_log(to_csv(c, trolley=seed % 4 < 2)))
        m = fit.modes
        if kind == "one":
            assert m.omegas.size == 1, (seed, m.omegas)  # no invented second mode
        if m.omegas.size != c["omegas"].size:
            continue  # a second mode too weak to be supported is left out, not guessed
        for w, (lo, hi) in zip(c["omegas"], m.omega_ci):
            total += 1
            inside += lo <= w <= hi
    assert total >= 40
    assert 0.88 <= inside / total <= 1.0, (inside, total)


@pytest.mark.parametrize("sensor_hz", [29.0, 12.0])
def test_held_updates_are_found_and_the_band_ends_at_their_nyquist_frequency(sensor_hz):
    c = make_log(3, "two", sensor_hz=sensor_hz)
    fit = identify_log(read_log(to_csv(c)))
    assert fit.update_rate_hz == pytest.approx(sensor_hz, rel=0.03)
    assert fit.repeated == pytest.approx(1 - sensor_hz / 140, abs=0.03)
    assert fit.band_hz[1] == pytest.approx(min(sensor_hz / 2, SWING_HZ_MAX), rel=0.03)


def test_the_fit_starts_where_the_trolley_stopped_or_where_forcing_ends():
    c = make_log(6, "one")
    with_trolley = identify_log(read_log(to_csv(c, trolley=True)))
    assert with_trolley.window[0] == pytest.approx(c["move_end"], abs=0.05)
    assert "trolley" in with_trolley.window_reason
    without = identify_log(read_log(to_csv(c, trolley=False)))
    assert without.forced_until is not None and without.window[0] >= c["move_end"] - 0.05
    assert "forced" in without.window_reason
    for fit in (with_trolley, without):
        np.testing.assert_allclose(fit.modes.omegas, c["omegas"], rtol=1e-3)


def _jittered(c, sd, quantum, seed=1):
    """The log's trolley column with encoder noise of ``sd`` m, read to ``quantum`` m."""
    rng = np.random.default_rng(seed)
    return np.round((c["trolley"] + rng.normal(0.0, sd, c["trolley"].size)) / quantum) * quantum


@pytest.mark.parametrize("seed", [3, 6])
def test_encoder_jitter_does_not_move_the_free_swing_window(seed):
    # sub-millimetre jitter on a 0.1 mm encoder: the window still starts where the move
    # ended, and a log sliced after the move has a trolley at rest from its first row
    c = make_log(seed, "one")
    x = _jittered(c, 3e-4, 1e-4)
    fit = identify_log(read_log(to_csv(dict(c, trolley=x))))
    # the band of 5 noise deviations (1.5 mm) is entered up to 0.2 s before a slow stop
    assert fit.window[0] == pytest.approx(c["move_end"], abs=0.25)
    np.testing.assert_allclose(fit.modes.omegas, c["omegas"], rtol=1e-3)
    late = c["t_log"] >= c["move_end"] + 0.5
    sliced = dict(c, t_log=c["t_log"][late], angle=c["angle"][late], trolley=x[late])
    fit = identify_log(read_log(to_csv(sliced)))
    assert fit.window[0] == pytest.approx(sliced["t_log"][0], abs=0.05)
    assert fit.window_reason == "trolley column 'trolley_x_m' shows no move"
    np.testing.assert_allclose(fit.modes.omegas, c["omegas"], rtol=1e-3)


def test_the_jitter_estimate_reads_the_noise_not_the_move():
    t = np.arange(0, 30, 0.01)
    smooth = np.where(t < 10, 0.2 * t ** 2, 20 + 4 * (t - 10))  # a move's smooth motion
    noise = np.random.default_rng(2).normal(0, 5e-4, t.size)
    assert encoder_jitter(smooth) < 1e-6
    assert encoder_jitter(smooth + noise) == pytest.approx(5e-4, rel=0.1)


def test_a_log_driven_to_its_end_has_no_free_swing():
    t = np.arange(0, 30, 0.01)
    x = 0.5 * t  # still moving at the end
    with pytest.raises(LogError, match="no free swing"):
        identify_log(_log(t, 0.01 * np.sin(t), x, "position"))


def test_a_short_slice_of_a_slow_swing_is_refused_not_answered():
    t = np.arange(0, 0.5, 0.001)
    with pytest.raises(LogError, match="too few cycles"):
        identify_log(_log(t, 0.05 * np.cos(2 * np.pi * 0.85 * t)))


def test_one_mode_in_single_mode_data_and_two_when_there_are_two():
    rng = np.random.default_rng(4)
    t = np.sort(rng.uniform(0, 60, 4000))
    one = 0.05 * np.exp(-0.003 * t) * np.cos(2 * np.pi * 0.85 * t) + rng.normal(0, 1e-3, t.size)
    fit = identify_log(_log(t, one))
    assert fit.modes.omegas.size == 1 and set(fit.bic) >= {1, 2}
    assert fit.modes.omegas[0] / (2 * np.pi) == pytest.approx(0.85, rel=1e-4)
    two = one + 0.01 * np.cos(2 * np.pi * 0.31 * t + 1.0)
    fit = identify_log(_log(t, two))
    np.testing.assert_allclose(fit.modes.omegas / (2 * np.pi), [0.31, 0.85], rtol=1e-3)


def test_a_constant_angle_is_no_motion_and_a_spike_is_named():
    t = np.arange(0, 60, 0.01)
    with pytest.raises(LogError, match="no motion"):
        identify_log(_log(t, np.full(t.size, 0.002)))
    rows = "\n".join(f"{v:.2f},{0.01 * np.sin(v):.6f}" for v in t[:500])
    with pytest.raises(LogError, match=r"angle sample 3 \(column 'theta'\) is a spike: 1e\+308"):
        read_log("time,theta\n" + rows.replace("\n0.02,", "\n0.02,1e308,", 1).replace(
            "1e308,0.000200", "1e308"))


def test_a_byte_order_mark_is_not_part_of_the_first_column():
    c = make_log(8, "one")
    text = to_csv(c)
    for raw in ("\ufeff" + text, ("\ufeff" + text).encode("utf-8")):
        log = read_log(raw, columns=("time", "sway_angle_rad"))
        assert log.columns["time"] == "time"
        np.testing.assert_allclose(log.t, c["t_log"][~np.isnan(c["angle"])], rtol=1e-12)


def test_a_huge_header_is_refused_without_reading_it_all():
    import time
    wide = "a," * 2_000_000 + "b\n0,1\n"  # 4 MB of header
    t0 = time.process_time()
    with pytest.raises(LogError, match="header row is longer than 64 KiB"):
        read_log(wide.encode())
    with pytest.raises(LogError, match="more than 4096 columns"):
        read_log(("a," * 5000 + "b\n0,1\n").encode())
    assert time.process_time() - t0 < 5.0  # bounded: the 60 MB header case took 30 s a million cells


def test_saturated_and_aliased_logs_are_refused():
    t = np.arange(0, 60, 0.01)
    with pytest.raises(LogError, match="saturated"):
        identify_log(_log(t, np.clip(0.05 * np.cos(2 * np.pi * 0.5 * t), -0.03, 0.03)))
    t = np.arange(0, 60, 1 / 10)  # a 10 Hz sensor: a swing at 4.6 Hz may be a faster one folded
    noise = np.random.default_rng(1).normal(0, 1e-4, t.size)
    with pytest.raises(LogError, match="aliased"):
        identify_log(_log(t, 0.05 * np.cos(2 * np.pi * 4.6 * t) + noise))


@pytest.mark.parametrize("time_ms, sep", [(False, ","), (True, ","), (True, ";"), (False, "\t")])
def test_columns_by_name_time_unit_and_separator_are_found(time_ms, sep):
    c = make_log(8, "one")
    log = read_log(to_csv(c, time_ms=time_ms, sep=sep))
    assert log.columns["angle"] == "sway_angle_rad" and log.columns["trolley"] == "trolley_x_m"
    assert log.columns["time_unit"] == ("ms" if time_ms else "s") and log.columns["separator"] == sep
    keep = ~np.isnan(c["angle"])
    np.testing.assert_allclose(log.t, c["t_log"][keep], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(log.theta, c["angle"][keep], rtol=1e-12)


def test_a_log_without_a_named_angle_asks_for_columns():
    with pytest.raises(LogError, match="--columns"):
        read_log("time,brake,signal\n0,1,2\n1,1,3\n")


def test_the_cli_reports_the_window_intervals_and_takes_the_file_log_section(tmp_path, capsys):
    c = make_log(10, "one")
    p = tmp_path / "log.csv"
    p.write_text(to_csv(c, time_ms=True, sep=";").replace("sway_angle_rad", "rope_deg_probe")
                 .replace("trolley_x_m", "carriage"))
    crane = tmp_path / "crane.toml"
    crane.write_text(textwrap.dedent("""
        [crane]
        rope_length = 8.0
        [drive]
        v_max = 1.0
        a_max = 0.4
        [controller]
        sample_time = 0.01
        [log]
        time = "time_ms"
        angle = "rope_deg_probe"
        trolley = "carriage"
        """))
    assert main(["identify", str(p), "--config", str(crane), "--json"]) == 0
    rep = __import__("json").loads(capsys.readouterr().out)
    assert rep["columns"]["trolley"] == "carriage" and rep["columns"]["time_unit"] == "ms"
    assert rep["window_s"][0] == pytest.approx(c["move_end"], abs=0.05)
    (lo, hi), = rep["omega_ci_rad_s"]
    assert lo < rep["omegas_rad_s"][0] < hi and len(rep["zeta_ci"]) == 1
    assert len(rep["correction"]["factors"]) == 1
    p.write_text("t,theta\n" + "".join(f"{k * 0.001},{0.05 * np.cos(5.3 * k * 0.001)}\n"
                                       for k in range(500)))
    assert main(["identify", str(p)]) == 2
    err = capsys.readouterr().err
    assert "too few cycles" in err and len(err.strip().splitlines()) == 1


def test_the_log_section_is_checked():
    base = "[crane]\nrope_length = 8.0\n[drive]\nv_max = 1.0\na_max = 0.4\n[controller]\nsample_time = 0.01\n"
    with pytest.raises(ConfigError, match="log.time_unit"):
        parse(base + "[log]\ntime_unit = 'min'\n")
    with pytest.raises(ConfigError, match="log.time and log.angle"):
        parse(base + "[log]\ntime = 't'\n")
    with pytest.raises(ConfigError, match=r"log\.band_hz"):
        parse(base + "[log]\nband_hz = [2.0, 1.0]\n")


def test_a_long_fast_log_is_identified_in_bounded_memory():
    """Ten minutes at 10 kHz (6 million samples) under a 4 GiB address-space limit."""
    script = textwrap.dedent("""
        import resource, sys
        resource.setrlimit(resource.RLIMIT_AS, (4 << 30, 4 << 30))
        import numpy as np
        from antisway.identify.from_log import identify_log
        from antisway.identify.logs import Log
        t = np.arange(6_000_000) * 1e-4
        rng = np.random.default_rng(0)
        th = 0.02 * np.exp(-0.001 * t) * np.cos(2 * np.pi * 0.2 * t) + rng.normal(0, 1e-3, t.size)
        th[rng.random(t.size) < 0.01] = np.nan
        keep = ~np.isnan(th)
        fit = identify_log(Log(t[keep], th[keep], None, None, 0, {}))
        lo, hi = fit.modes.omega_ci[0] / (2 * np.pi)
        print(fit.modes.omegas.size, fit.modes.omegas[0] / (2 * np.pi), lo, hi, fit.decimated_to_hz)
        """)
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    n, f, lo, hi, dec = (float(v) for v in out.stdout.split())
    # the model's frequency is the undamped one: sqrt(omega_d^2 + sigma^2)
    f_true = np.hypot(2 * np.pi * 0.2, 0.001) / (2 * np.pi)
    assert n == 1 and f == pytest.approx(f_true, rel=1e-6) and lo < f_true < hi and dec < 1000


@settings(max_examples=200, deadline=None)
@given(st.text(alphabet="0123456789.,;|\t-+eEnaNi\n tx_msdeg", max_size=300))
def test_fuzzed_logs_raise_only_log_errors(text):
    with contextlib.suppress(LogError):  # anything else fails the test
        read_log(text)
    with contextlib.suppress(LogError):
        read_log(text.encode() + b"\xff\xfe")  # not UTF-8: a LogError too, never a crash
