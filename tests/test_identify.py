"""Identification from synthetic logs with 20 dB noise, uneven sampling and gaps."""
import contextlib
import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from antisway import PointMassCrane, SlenderPayloadCrane
from antisway.cli import main
from antisway.identify.fit import LogError, correction_factors, identify
from antisway.identify.logs import read_log


def synthetic_log(seed, omegas, zetas, amps=(0.05, 0.01), span=60.0, n=3000, snr_db=20.0):
    rng = np.random.default_rng(seed)
    t = np.sort(rng.uniform(0, span, n))  # uneven sampling
    sig = sum(a * np.exp(-z * w * t) * np.cos(w * np.sqrt(1 - z * z) * t + ph)
              for a, w, z, ph in zip(amps, omegas, zetas, rng.uniform(0, 2 * np.pi, 2)))
    noise = rng.normal(size=n) * np.sqrt(np.mean(sig**2) / 10 ** (snr_db / 10))
    th = sig + noise
    th[rng.choice(n, 60, replace=False)] = np.nan  # dropouts
    th[1000:1040] = np.nan  # and a gap
    return t, th


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_recovers_two_modes_within_tolerance(seed):
    rng = np.random.default_rng(100 + seed)
    crane = SlenderPayloadCrane(rng.uniform(4, 20), rng.uniform(1, 6))
    omegas = crane.natural_frequencies() * rng.uniform(0.95, 1.05, 2)
    zetas = rng.uniform(0.0, 0.03, 2)  # crane sway: lightly damped
    t, th = synthetic_log(seed, omegas, zetas)
    keep = ~np.isnan(th)
    r = identify(t[keep], th[keep], 2)
    np.testing.assert_allclose(r.omegas, omegas, rtol=0.005)
    np.testing.assert_allclose(r.zetas, zetas, atol=0.005)
    f = correction_factors(r, crane)
    assert f["a1"] == pytest.approx(omegas[1] / crane.natural_frequencies()[1], rel=0.005)
    assert f["a2"] == pytest.approx(omegas[0] / crane.natural_frequencies()[0], rel=0.005)


def test_single_mode_point_mass():
    crane = PointMassCrane(7.0)
    w = crane.natural_frequencies()[0] * 1.02
    t, th = synthetic_log(9, [w, w], [0.02, 0.02], amps=(0.04, 0.0))
    keep = ~np.isnan(th)
    r = identify(t[keep], th[keep], 1)
    assert r.omegas[0] == pytest.approx(w, rel=0.005) and r.zetas[0] == pytest.approx(0.02, abs=0.005)
    f = correction_factors(r, crane)
    assert f["a2"] == pytest.approx(1.02, rel=0.005) and f["factors"] == [f["a2"]]


def _csv(t, th, header="t,theta"):
    return header + "\n" + "\n".join(f"{float(a)!r},{'' if np.isnan(b) else repr(float(b))}"
                                          for a, b in zip(t, th))


def test_reader_drops_gaps_and_converts_degrees():
    t, th = synthetic_log(4, [1.0, 4.0], [0.01, 0.02])
    log = read_log(_csv(t, np.degrees(th), "time,angle_deg"), ("time", "angle_deg"))
    gaps = log.dropped
    assert gaps == int(np.isnan(th).sum()) and log.t.size == t.size - gaps
    np.testing.assert_allclose(log.theta, th[~np.isnan(th)], rtol=1e-12)


@pytest.mark.parametrize("text, match", [
    ("t,theta\n0,0.1\n0,0.2\n", "increase strictly"),
    ("t,theta\n0,0.1\nx,0.2\n", "row 3: time"),
    ("t,theta\n0,0.1\n1,abc\n", "row 3: angle"),
    ("t,theta\n0,0.1\n1,inf\n", "finite or NaN"),
    ("t,theta\n", "header row and at least one"),
    ("t\n0\n", "two columns"),
])
def test_reader_rejects_bad_logs(text, match):
    with pytest.raises(LogError, match=match):
        read_log(text)


def test_reader_rejects_unknown_columns():
    with pytest.raises(LogError, match="column 'angle' not in the header"):
        read_log("t,theta\n0,1\n", ("t", "angle"))


def test_too_short_a_log_is_rejected():
    with pytest.raises(LogError, match="usable samples"):
        identify(np.arange(10.0), np.zeros(10), 2)


@settings(max_examples=300, deadline=None)
@given(st.text(alphabet="0123456789.,-+eEnaNi\n tx_", max_size=200))
def test_fuzzed_csv_raises_only_log_errors(text):
    with contextlib.suppress(LogError):  # anything else fails the test
        read_log(text)


def test_cli_identify(tmp_path, capsys):
    crane = SlenderPayloadCrane(10.0, 3.0)
    omegas = crane.natural_frequencies() * np.array([1.01, 0.99])
    t, th = synthetic_log(5, omegas, [0.01, 0.02])
    p = tmp_path / "log.csv"
    p.write_text(_csv(t, th))
    assert main(["identify", str(p), "--rope", "10", "--payload", "3", "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["correction"]["a2"] == pytest.approx(1.01, rel=0.005)
    assert rep["correction"]["a1"] == pytest.approx(0.99, rel=0.005)
    bad = tmp_path / "bad.csv"
    bad.write_text("t,theta\n0,1\n0,2\n")
    assert main(["identify", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "increase strictly" in err and len(err.strip().splitlines()) == 1


@given(seed=st.integers(0, 10**6), n=st.integers(20, 3000), skew=st.sampled_from([0.0, 1e-9, 1.0]))
@settings(max_examples=40, deadline=None)
def test_the_fits_inner_solve_is_the_least_squares_one(seed, n, skew):
    """linear_fit.coefficients against numpy's SVD least squares, on the fits' bases and on
    columns nearly parallel (skew 1e-9), which the SVD then solves."""
    from antisway.identify.fit import _basis
    from antisway.identify.linear_fit import coefficients

    rng = np.random.default_rng(seed)
    t = np.sort(rng.uniform(0.0, rng.uniform(5.0, 300.0), n))
    w, z = rng.uniform(0.3, 8.0, 2), rng.uniform(1e-5, 0.3, 2)
    A = _basis(t, w, z)
    if skew:
        A = np.hstack([A, A[:, 2:3] + skew * rng.normal(size=(n, 1))])
    y = A @ rng.normal(size=A.shape[1]) + rng.normal(scale=0.1, size=n)
    got, ref = coefficients(A, y), np.linalg.lstsq(A, y, rcond=None)[0]
    r_got, r_ref = A @ got - y, A @ ref - y
    assert r_got @ r_got <= (r_ref @ r_ref) * (1 + 1e-10) + 1e-300
    if skew != 1e-9:
        assert np.allclose(got, ref, rtol=1e-8, atol=1e-10 * np.abs(ref).max())
