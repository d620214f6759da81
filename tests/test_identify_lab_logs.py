"""Identification on logs of a small lab gantry (tests/lab_logs.py): a 30 fps camera logged at
140 Hz, an unbraked trolley that creeps, a rope hoisted during the swing, a sensor whose
nonlinearity puts harmonics at 2x and 3x, an encoder that reads pi hanging down, and a
closed-loop run. The truth is a damped sine fitted to the pendulum's own angle (not the
logged one) over the free part; a free swing must be answered within 0.5 % of it, a driven
log refused or answered within 1 % of what the swing does.
"""
import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from lab_logs import G, camera, creep, reference_hz, simulate, step_move, to_csv

from antisway.cli import main
from antisway.identify.from_log import identify_log
from antisway.identify.logs import LogError, read_log

ROPE = 0.5


def _fixed(span=40.0, **move):
    a, end = step_move(**move)
    t, x, th, _ = simulate(a, lambda s: ROPE, lambda s: 0.0, span)
    return t, x, th, end


@pytest.fixture(scope="module")
def free():
    return _fixed()


def _hz(fit):
    return fit.modes.omegas / (2 * np.pi)


def test_held_frames_are_put_back_on_the_camera_clock(free):
    # the first row showing a frame lags it by up to 7 ms, in the beat of the two clocks:
    # at the swing's speed that is many times the camera's noise, and a false mode near
    # 10 Hz - f; on the camera's clock the fit leaves the camera's noise alone
    t, x, th, end = free
    tl, ang = camera(t, th, noise_deg=0.02)
    fit = identify_log(read_log(to_csv({"time": tl, "theta": ang, "trolley": np.interp(tl, t, x)})))
    assert fit.modes.omegas.size == 1 and not fit.harmonics
    assert fit.modes.rmse < 2.0 * np.radians(0.02)
    assert _hz(fit)[0] == pytest.approx(reference_hz(t, th, end + 0.5), rel=5e-3)


@pytest.mark.parametrize("column", ["trolley", "trolley_speed"])
def test_a_trolley_pushed_by_the_swing_is_at_rest(free, column):
    t, x, th, end = free
    tl, ang = camera(t, th)
    pushed = creep(t, x, th, ROPE, end)
    moved = np.ptp(pushed[t >= end])
    assert 0.5e-3 < moved < 3e-3  # millimetres, as an unbraked lab trolley creeps
    logged = pushed if column == "trolley" else np.gradient(pushed, t)
    fit = identify_log(read_log(to_csv({"time": tl, "theta": ang,
                                        column: np.interp(tl, t, logged)})))
    assert fit.window[0] == pytest.approx(end, abs=0.1)
    assert _hz(fit)[0] == pytest.approx(reference_hz(t, th, end + 0.5), rel=5e-3)


def test_a_move_is_found_from_the_swing_itself_without_a_trolley_column():
    t, x, th, end = _fixed(start=12.0, distance=0.6)
    tl, ang = camera(t, th)
    fit = identify_log(read_log(to_csv({"time": tl, "theta": ang})))
    assert end - 0.5 <= fit.window[0] <= end + 0.5  # no free swing lost to a drifting model
    assert _hz(fit)[0] == pytest.approx(reference_hz(t, th, end + 0.5), rel=5e-3)


def test_too_few_cycles_after_a_creeping_trolley_names_the_column(free):
    t, x, th, end = free
    keep = t < end + 2.0
    tl, ang = camera(t[keep], th[keep])
    # a trolley column that creeps by centimetres a second: judged moving to the end but two
    # seconds, and the refusal says how to ignore it
    drift = np.where(t[keep] > end, 0.02 * (t[keep] - end), 0.0)
    log = to_csv({"time": tl, "theta": ang,
                  "trolley": np.interp(tl, t[keep], x[keep] + drift)})
    with pytest.raises(LogError, match=r"trolley column 'trolley'.*--trolley none"):
        identify_log(read_log(log))


def test_harmonics_of_a_nonlinear_sensor_are_not_modes(free, tmp_path, capsys):
    t, x, th, end = free
    tl, ang = camera(t, th, harmonic=0.01)
    fit = identify_log(read_log(to_csv({"time": tl, "theta": ang})))
    assert fit.modes.omegas.size == 1
    assert sorted(h.order for h in fit.harmonics) == [2, 3]
    for h in fit.harmonics:
        assert h.omega == pytest.approx(h.order * fit.modes.omegas[0], rel=1e-3)
    assert _hz(fit)[0] == pytest.approx(reference_hz(t, th, end + 0.5), rel=5e-3)
    p = tmp_path / "log.csv"
    p.write_text(to_csv({"time": tl, "theta": ang}))
    assert main(["identify", str(p), "--rope", str(ROPE), "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert len(rep["correction"]["factors"]) == 1 and len(rep["harmonics"]) == 2


def test_an_angle_about_pi_is_taken_about_its_equilibrium(free):
    t, x, th, end = free
    tl, ang = camera(t, th, offset=np.pi)
    assert np.any(ang > np.pi)  # beyond +-pi: refused before
    log = read_log(to_csv({"time": tl, "theta": ang, "trolley": np.interp(tl, t, x)}))
    assert abs(log.columns["equilibrium_rad"]) == pytest.approx(np.pi, abs=0.01)  # -pi is pi
    fit = identify_log(log)
    assert _hz(fit)[0] == pytest.approx(reference_hz(t, th, end + 0.5), rel=5e-3)


def test_a_start_up_burst_of_stale_samples_does_not_change_the_answer(free):
    t, x, th, end = free
    tl, ang = camera(t, th)
    clean = identify_log(read_log(to_csv({"time": tl, "theta": ang})))
    burst = ang.copy()
    burst[:10] = 0.02  # the camera's last frame of the run before
    fit = identify_log(read_log(to_csv({"time": tl, "theta": burst})))
    assert fit.modes.omegas.size == clean.modes.omegas.size == 1
    assert _hz(fit)[0] == pytest.approx(_hz(clean)[0], rel=1e-4)


def _hoisted(rope, rate, span=40.0):
    a, end = step_move(start=0.2)
    return simulate(a, rope, rate, span), end


def test_a_rope_hoisted_at_the_start_is_read_and_the_window_waits_for_it():
    lo, hi = 0.385, 0.668
    (t, x, th, rope), _ = _hoisted(lambda s: lo + (hi - lo) * min(s / 5, 1.0),
                                   lambda s: (hi - lo) / 5 if s < 5 else 0.0)
    tl, ang = camera(t, th)
    fit = identify_log(read_log(to_csv({"time": tl, "theta": ang,
                                        "cable_length": np.interp(tl, t, rope)})))
    assert fit.rope == pytest.approx(hi, rel=1e-3) and fit.window[0] >= 5.0 - 0.05
    assert _hz(fit)[0] == pytest.approx(reference_hz(t, th, 5.5), rel=5e-3)


def test_a_rope_step_during_the_swing_gives_each_rope_its_frequency(tmp_path, capsys):
    (t, x, th, rope), _ = _hoisted(lambda s: 0.38 if s < 15 else 0.61 if s > 16 else 0.38 + 0.23 * (s - 15),
                                   lambda s: 0.23 if 15 <= s <= 16 else 0.0)
    tl, ang = camera(t, th)
    text = to_csv({"time": tl, "theta": ang, "cable_length": np.interp(tl, t, rope)})
    fit = identify_log(read_log(text))
    got = {round(r.rope, 2): r for r in fit.ropes if r.fit is not None}
    assert set(got) == {0.38, 0.61}
    assert _hz(got[0.38].fit)[0] == pytest.approx(reference_hz(t, th, 2.0, 14.9), rel=5e-3)
    assert _hz(got[0.61].fit)[0] == pytest.approx(reference_hz(t, th, 16.5), rel=5e-3)
    for r in got.values():  # a point-mass pendulum: g / omega^2 is the rope itself
        assert r.effective_length == pytest.approx(r.rope, rel=0.01)
    p = tmp_path / "log.csv"
    p.write_text(text)
    assert main(["identify", str(p)]) == 0
    out = capsys.readouterr().out
    assert "rope 0.38 m" in out and "rope 0.61 m" in out and "effective length" in out


def test_a_closed_loop_run_is_refused_not_answered():
    rng = np.random.default_rng(1)
    targets = np.cumsum(rng.uniform(-0.3, 0.3, 12))

    def law(s, state):
        x, v, th, om = state
        ref = targets[min(int(s // 9), 11)]
        return float(np.clip(4.0 * (ref - x) - 3.0 * v + 2.0 * G * th + ROPE * om, -2, 2))
    t, x, th, _ = simulate(law, lambda s: ROPE, lambda s: 0.0, 110.0)
    tl, ang = camera(t, th)
    truth = np.sqrt(G / ROPE) / (2 * np.pi)
    try:
        fit = identify_log(read_log(to_csv({"time": tl, "theta": ang})))
    except LogError as err:
        assert "free swing" in str(err)
        return
    np.testing.assert_allclose(_hz(fit), truth, rtol=0.01)  # pragma: no cover - the refusal


def test_degrees_by_flag_and_a_workbook_refused(free, tmp_path, capsys):
    t, x, th, end = free
    tl, ang = camera(t, th)
    p = tmp_path / "log.csv"
    p.write_text(to_csv({"time": tl, "camera": np.degrees(ang)}))
    assert main(["identify", str(p), "--angle-unit", "deg", "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["frequencies_hz"][0] == pytest.approx(reference_hz(t, th, end + 0.5), rel=5e-3)
    assert rep["columns"]["angle_unit"] == "deg"
    assert rep["samples"] <= rep["rows"]
    xlsx = tmp_path / "log.xlsx"
    xlsx.write_bytes(b"PK\x03\x04" + bytes(200))
    assert main(["identify", str(xlsx)]) == 2
    err = capsys.readouterr().err
    assert "export the sheet as CSV" in err and len(err.strip().splitlines()) == 1


def test_a_crane_file_without_a_controller_section_is_enough(free, tmp_path, capsys):
    t, x, th, end = free
    tl, ang = camera(t, th)
    p = tmp_path / "log.csv"
    p.write_text(to_csv({"time": tl, "theta": ang}))
    crane = tmp_path / "crane.toml"
    crane.write_text(f"[crane]\nrope_length = {ROPE}\n[drive]\nv_max = 0.5\na_max = 1.0\n")
    assert main(["identify", str(p), "--config", str(crane), "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["correction"]["factors"][0] == pytest.approx(
        reference_hz(t, th, end + 0.5) / (np.sqrt(G / ROPE) / (2 * np.pi)), rel=5e-3)
    # the commands that run the crane still need it
    assert main(["design", str(crane)]) == 2
    assert "controller.sample_time" in capsys.readouterr().err


def _options(command):
    from antisway.cli import build_parser

    sub = next(a for a in build_parser()._actions if a.dest == "command")
    return {s for a in sub.choices[command]._actions for s in a.option_strings}


def test_the_readme_flags_of_identify_are_the_commands():
    import re
    from pathlib import Path

    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    usage = re.search(r"    antisway identify LOG\.csv(.*?)\n(?!                      )", readme, re.S)
    listed = set(re.findall(r"--[a-z][a-z-]*", usage.group(1)))
    rig = re.search(r"\* Rig flags.*?\n(?=\* `)", readme, re.S).group(0)  # "[rig flags]"
    listed |= set(re.findall(r"--[a-z][a-z-]*", rig)) - {"--config"}
    assert {"--rope-column", "--angle-unit", "--taper", "--rigging"} <= listed
    assert listed <= _options("identify")


def test_a_large_swing_whose_frequency_drifts_is_not_called_forced():
    # a 23 deg swing: its frequency rises 1 % as it decays, which a model fitted on the
    # log's last half and run back misses by far more than the noise
    t, x, th, end = _fixed(accel=1.5, v_max=0.5)
    assert np.abs(th[t > end]).max() > 0.35
    tl, ang = camera(t, th)
    fit = identify_log(read_log(to_csv({"time": tl, "theta": ang})))
    period = 1 / reference_hz(t, th, end + 0.5)
    assert end - 0.5 <= fit.window[0] <= end + period  # not 11 s late, as a drifting model was
    assert _hz(fit)[0] == pytest.approx(reference_hz(t, th, end + 0.5), rel=5e-3)


def test_a_refused_log_is_still_drawn_and_the_report_says_what_it_counts(free, tmp_path, capsys):
    t, x, th, end = free
    tl, ang = camera(t, th)
    p = tmp_path / "log.csv"
    keep = tl < 1.5  # before the move ends: no swing to speak of
    p.write_text(to_csv({"time": tl[keep], "theta": ang[keep] + 1e-3 * np.sin(40 * tl[keep])}))
    png = tmp_path / "refused.png"
    assert main(["identify", str(p), "--plot", str(png)]) == 2
    assert png.stat().st_size > 5000 and len(capsys.readouterr().err.strip().splitlines()) == 1
    p.write_text(to_csv({"time": tl + 1.7e9, "theta": ang}))  # an epoch clock
    assert main(["identify", str(p), "--json", "--plot", str(png)]) == 0
    rep = json.loads(capsys.readouterr().out)
    fresh = np.sum(np.diff(ang) != 0)  # each frame once
    assert rep["rows"] == tl.size and rep["samples"] <= fresh
    assert rep["frame_hz"] == pytest.approx(30.0, rel=1e-4)
    assert rep["misfit_over_noise"] < 2.0


@settings(max_examples=60, deadline=None)
@given(st.floats(12.0, 60.0), st.floats(90.0, 250.0), st.floats(0.0, 0.05), st.integers(0, 99))
def test_the_frame_clock_is_found_through_lost_rows(fps, log_hz, lost, seed):
    from antisway.identify.frames import frame_times
    from antisway.identify.periodogram import hold_runs

    if log_hz < 2.5 * fps:
        return
    rng = np.random.default_rng(seed)
    frames = np.arange(rng.uniform(0, 1 / fps), 20.0, 1 / fps)
    t_log = np.arange(0.0, 20.0, 1 / log_hz)
    k = np.searchsorted(frames, t_log, side="right") - 1
    values = rng.normal(size=frames.size)  # every frame differs from the last
    keep = (k >= 0) & (rng.random(t_log.size) >= lost)
    t_u, v_u, _ = hold_runs(t_log[keep], values[k[keep]])
    t_u, v_u = t_u[1:], v_u[1:]
    got, period = frame_times(t_u, 1 / log_hz)
    assert period == pytest.approx(1 / fps, rel=1e-4)
    first = {v: f for v, f in zip(values, frames)}
    truth = np.array([first[v] for v in v_u])
    # on the camera's clock to within a log row, with one offset for all (the latency)
    err = got - truth
    assert np.ptp(err) < 1.0 / log_hz


@settings(max_examples=8, deadline=None)
@given(st.floats(0.37, 0.68), st.floats(0.2, 1.2), st.sampled_from([25.0, 30.0, 60.0]),
       st.sampled_from([100.0, 140.0, 200.0]), st.floats(0.005, 0.05),
       st.sampled_from(["none", "position", "creeping"]), st.sampled_from([0.0, 0.005]),
       st.integers(0, 99))
def test_a_free_swing_is_answered_within_half_a_percent_or_refused(rope, accel, fps, log_hz,
                                                                    noise, trolley, bend, seed):
    a, end = step_move(accel=accel)
    t, x, th, _ = simulate(a, lambda s: rope, lambda s: 0.0, 30.0)
    tl, ang = camera(t, th, fps=fps, log_hz=log_hz, noise_deg=noise, harmonic=bend, seed=seed)
    cols = {"time": tl, "theta": ang}
    if trolley != "none":
        pushed = creep(t, x, th, rope, end) if trolley == "creeping" else x
        cols["trolley"] = np.interp(tl, t, pushed)
    try:
        fit = identify_log(read_log(to_csv(cols)))
    except LogError:
        return  # a refusal, with its reason, is allowed; a wrong answer is not
    assert _hz(fit)[0] == pytest.approx(reference_hz(t, th, end + 0.5), rel=5e-3)
