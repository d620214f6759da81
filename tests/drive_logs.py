"""Drive logs made the way a PLC writes them: speed set-points held each 10 ms cycle (steps
through a 0.5 m/s^2 ramp), and the trolley's measured speed with noise, from a first-order
lag with a dead time, or from a force-driven trolley under a PI speed controller (which
rings)."""
from __future__ import annotations

import numpy as np
from scipy.signal import lfilter

from antisway.identify.logs import DriveLog

FINE = 1e-3  # s, the plant's own step


def setpoints(t, seed):
    """Random speed steps, each reached through a 0.5 m/s^2 ramp."""
    rng = np.random.default_rng(seed)
    target = np.zeros_like(t)
    for a in np.sort(rng.uniform(0, t[-1], 14)):
        target[t >= a] = rng.choice([-0.6, -0.3, 0.0, 0.3, 0.6])
    out = np.zeros_like(target)
    for i in range(1, t.size):
        step = 0.5 * (t[i] - t[i - 1])
        out[i] = out[i - 1] + np.clip(target[i] - out[i - 1], -step, step)
    return out


def _held(t, u, fine, delay=0.0):
    """The set-point as the drive sees it: each cycle's value held, ``delay`` s late."""
    dt = t[1] - t[0]
    k = np.floor((fine - delay) / dt + 1e-9).astype(int)
    return np.where(k >= 0, u[np.clip(k, 0, u.size - 1)], 0.0)


def lag_log(seed, tau=0.35, delay=0.0, dt=0.01, span=60.0, noise=0.003):
    t = np.arange(0, span, dt)
    u = setpoints(t, seed)
    fine = np.arange(0, span, FINE)
    a = np.exp(-FINE / tau)
    v = lfilter([0.0, 1.0 - a], [1.0, -a], _held(t, u, fine, delay))
    measured = np.interp(t, fine, v) + np.random.default_rng(seed + 100).normal(0, noise, t.size)
    return DriveLog(t, u, measured, {})


#: The PI-driven trolley: mass kg, viscous drag N s/m, PI gains N s/m and N/m.
PI = {"m": 2000.0, "c": 200.0, "kp": 4000.0, "ki": 40000.0}


def pi_response(f_hz):
    """Set-point to speed of the PI loop, (kp s + ki) / (m s^2 + (c + kp) s + ki)."""
    s = 2j * np.pi * np.asarray(f_hz, float)
    return (PI["kp"] * s + PI["ki"]) / (PI["m"] * s * s + (PI["c"] + PI["kp"]) * s + PI["ki"])


def pi_log(seed, dt=0.01, span=60.0, noise=0.003):
    t = np.arange(0, span, dt)
    u = setpoints(t, seed)
    fine = np.arange(0, span, FINE)
    uf = _held(t, u, fine)
    v, integral, out = 0.0, 0.0, np.empty(fine.size)
    for i, ui in enumerate(uf):  # explicit Euler at 1 ms: the loop is at 0.7 Hz
        e = ui - v
        integral += e * FINE
        v += FINE * (PI["kp"] * e + PI["ki"] * integral - PI["c"] * v) / PI["m"]
        out[i] = v
    measured = np.interp(t, fine, out) + np.random.default_rng(seed + 100).normal(0, noise, t.size)
    return DriveLog(t, u, measured, {})
