"""The regulator's margins, each checked on the closed loop it predicts."""
import math

import numpy as np
import pytest

from antisway.control.linear_model import sampled_model
from antisway.control.margins import regulator_margins
from gantry import cf, rd  # noqa: F401 (fixtures)


def closed_loop_radius(Phi, Gamma, K, delay=0):
    """Spectral radius of the loop with ``delay`` samples between the state and the input."""
    n = Phi.shape[0]
    if delay == 0:
        return float(np.max(np.abs(np.linalg.eigvals(Phi - np.outer(Gamma, K)))))
    A = np.zeros((n + delay, n + delay))
    A[:n, :n] = Phi
    A[:n, n + delay - 1] = -Gamma  # the oldest stored K x acts now
    A[n, :n] = K
    for j in range(1, delay):
        A[n + j, n + j - 1] = 1.0
    return float(np.max(np.abs(np.linalg.eigvals(A))))


@pytest.fixture(scope="module")
def rows(cf, rd):
    return regulator_margins(rd.design, cf.plant, (cf.design.rope_uncertainty, cf.design.payload_uncertainty))


def _plant(cf, row, lag):
    crane = cf.plant(np.array([row.rope])).scaled(np.array([row.rope_factor]),
                                                   np.array([row.payload_factor]))
    model = sampled_model(crane, lag, 0.01)
    return model.Phi[0], model.Gamma[0]


def test_every_rope_and_corner_is_reported(rows, rd):
    assert len(rows) == rd.design.ropes.size * 5
    assert all(r.phase_margin_deg > 0 and r.delay_margin_s > 0 for r in rows)


@pytest.mark.parametrize("pick", [0, 7, 22, 39])
def test_the_delay_margin_is_where_a_delayed_loop_goes_unstable(cf, rd, rows, pick):
    row = rows[pick]
    Phi, Gamma = _plant(cf, row, rd.design.drive.lag)
    K = rd.design.K[list(rd.design.ropes).index(row.rope)]
    d = row.delay_margin_s / rd.dt  # samples
    assert closed_loop_radius(Phi, Gamma, K, int(math.floor(0.85 * d))) < 1.0
    assert closed_loop_radius(Phi, Gamma, K, int(math.ceil(1.15 * d))) > 1.0


def test_the_gain_margin_is_where_a_scaled_gain_goes_unstable(cf, rd, rows):
    finite = [r for r in rows if math.isfinite(r.gain_margin_db)]
    assert finite
    row = min(finite, key=lambda r: abs(r.gain_margin_db))
    Phi, Gamma = _plant(cf, row, rd.design.drive.lag)
    K = rd.design.K[list(rd.design.ropes).index(row.rope)]
    g = 10.0 ** (row.gain_margin_db / 20.0)
    inside, outside = (0.95, 1.05) if g > 1 else (1.05, 0.95)
    assert closed_loop_radius(Phi, Gamma, g * inside * K) < 1.0
    assert closed_loop_radius(Phi, Gamma, g * outside * K) > 1.0


def test_the_lag_limit_is_where_a_slower_drive_makes_the_state_grow(cf, rd, rows):
    row = min(rows, key=lambda r: r.lag_limit_s)
    K = rd.design.K[list(rd.design.ropes).index(row.rope)]
    rng = np.random.default_rng(2)

    def growth(lag):  # the state's norm over 300 s of the linear closed loop, simulated
        Phi, Gamma = _plant(cf, row, lag)
        gain = np.zeros(Phi.shape[0])
        gain[:K.size] = K
        A = Phi - np.outer(Gamma, gain)
        x = rng.standard_normal(Phi.shape[0])
        x0 = np.linalg.norm(x)
        for _ in range(30000):
            x = A @ x
        return np.linalg.norm(x) / x0

    assert growth(0.8 * row.lag_limit_s) < 1.0
    assert growth(1.2 * row.lag_limit_s) > 1.0
