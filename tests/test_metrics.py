"""Metrics on synthetic responses whose answers are known in closed form."""
import numpy as np
import pytest

from antisway import SlenderPayloadCrane
from antisway.simulation.metrics import (
    peak_swing,
    residual_swing,
    settling_time,
    shaping_time_cost,
    suppression_rate,
)
from antisway.motion import TrapezoidalMove, shape
from antisway.shapers import zvd
from antisway.simulation.simulate import Response, simulate


def synthetic(theta, time, end):
    z = np.zeros_like(time)
    return Response(time, theta, theta, theta, z, z, z, np.asarray(end, float), "synthetic")


def test_residual_and_peak_of_a_decaying_sine():
    t = np.linspace(0, 50, 50001)
    end = 5.0
    theta = np.where(t < end, 0.3 * np.sin(3 * t), 0.1 * np.exp(-(t - end) / 10) * np.sin(2 * (t - end) + 1))
    r = synthetic(theta, t, end)
    # the largest value of 0.1 exp(-s/10) sin(2s + 1) is where tan(2s + 1) = 20
    s = (np.arctan(20.0) - 1) / 2
    assert residual_swing(r, 30.0) == pytest.approx(0.1 * np.exp(-s / 10) * np.sin(2 * s + 1),
                                                    rel=1e-6)
    assert peak_swing(r) == pytest.approx(0.3, rel=1e-6)


def test_settling_time_of_a_known_envelope():
    t = np.linspace(0, 60, 600001)
    theta = np.where(t < 2.0, 0.0, 0.2 * np.exp(-(t - 2.0) / 5.0))  # monotone decay from the end
    r = synthetic(theta, t, 2.0)
    # |theta| < 0.01 once exp(-s/5) < 0.05: s = 5 ln 20
    assert settling_time(r, 0.01) == pytest.approx(5 * np.log(20), abs=1e-3)
    assert settling_time(r, 0.5) == 0.0
    short = synthetic(theta[:100001], t[:100001], 2.0)
    assert settling_time(short, 0.01) == np.inf


def test_suppression_rate_and_time_cost():
    assert suppression_rate(1.0, 4.0) == pytest.approx(75.0)
    assert suppression_rate(5.0, 2.0) == pytest.approx(-150.0)
    move = TrapezoidalMove(2.0, 3.0, 0.6)
    s = zvd(1.5)
    assert shaping_time_cost(shape(move, s), move.command()) == pytest.approx(s.duration)
    with pytest.raises(ValueError, match="baseline"):
        suppression_rate(1.0, 0.0)


def test_metrics_on_a_batch_use_each_runs_end():
    crane = SlenderPayloadCrane(np.array([3.0, 10.0]), 3.0)
    cmds = [TrapezoidalMove(2.0, 3.0, 0.6).command(), TrapezoidalMove(2.0, 6.0, 1.2).command()]
    r = simulate(crane, cmds, 40.0)
    res = residual_swing(r, 30.0)
    for i, c in enumerate(cmds):
        after = (r.time >= c.end_time) & (r.time <= c.end_time + 30.0)
        assert res[i] == pytest.approx(np.max(np.abs(r.theta3[i][after])))


def test_window_must_fit():
    r = simulate(SlenderPayloadCrane(3.0, 3.0), TrapezoidalMove(2.0, 3.0, 0.6), 10.0)
    with pytest.raises(ValueError, match="window"):
        residual_swing(r, 30.0)
