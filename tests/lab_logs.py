"""Logs of a small lab gantry made the way its rig makes them.

A 0.4-0.7 m pendulum on a trolley: the nonlinear pendulum with a moving suspension and a
rope that may be hoisted,

    L theta'' = -(g sin theta + a cos theta + 2 L' theta'),

driven by the trolley's acceleration ``a``. A 30 fps camera measures the angle (noise, an
optional nonlinearity that puts harmonics at 2x and 3x the swing, an optional offset such
as an encoder that reads pi hanging down) and a logger at 140 Hz repeats its last frame.
The trolley is unbraked: after a move it creeps, pushed by the swing.

The truth of a free swing at a fixed rope is the frequency of the fitted damped sine; the
small-angle frequency ``sqrt(g / L)`` shifted by the amplitude (``amplitude_hz``) is checked
against it in the tests.
"""
from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

G = 9.81


def amplitude_hz(rope: float, amplitude: float) -> float:
    """The frequency of a pendulum of ``rope`` m swinging at ``amplitude`` rad, Hz
    (the complete elliptic integral of its period)."""
    from scipy.special import ellipk

    return np.sqrt(G / rope) / (2 * np.pi) * np.pi / 2 / ellipk(np.sin(amplitude / 2) ** 2)


def simulate(accel, rope, rope_rate, span, theta0=0.0, zeta=0.002, dt=1e-3):
    """Angle, trolley position and rope on a 1 ms grid.

    Parameters
    ----------
    accel : callable(t, state) -> float
        The trolley's acceleration, m/s^2 (``state`` = x, v, theta, theta').
    rope, rope_rate : callable(t) -> float
        Rope length (m) and its rate (m/s).
    """
    def rhs(t, s):
        x, v, th, om = s
        a = accel(t, s)
        L = rope(t)
        damp = 2 * zeta * np.sqrt(G / L) * om
        return [v, a, om, -(G * np.sin(th) + a * np.cos(th) + 2 * rope_rate(t) * om) / L - damp]

    t = np.arange(0.0, span, dt)
    sol = solve_ivp(rhs, (0.0, t[-1]), [0.0, 0.0, theta0, 0.0], t_eval=t, rtol=1e-10,
                    atol=1e-12, max_step=0.01)
    return t, sol.y[0], sol.y[2], np.array([rope(v) for v in t])


def step_move(distance=0.3, accel=0.5, v_max=0.3, start=1.0):
    """A trapezoidal move of the trolley starting at ``start`` s; (accel(t, s), end s)."""
    ta = v_max / accel
    tc = max(distance / v_max - ta, 0.0)
    end = start + 2 * ta + tc

    def a(t, s):
        if t < start or t >= end:
            return 0.0
        if t < start + ta:
            return accel
        if t < start + ta + tc:
            return 0.0
        return -accel
    return a, end


def camera(t, theta, *, fps=30.0, log_hz=140.0, noise_deg=0.02, harmonic=0.0, offset=0.0,
           seed=0):
    """(log times, logged angle) of a camera at ``fps`` logged at ``log_hz``.

    ``harmonic`` bends the reading, theta + h theta^2 / 0.1 + h theta^3 / 0.01 (rad):
    components at 2x and 3x the swing; ``offset`` is added (pi: an encoder hanging down).
    """
    rng = np.random.default_rng(seed)
    frames = np.arange(rng.uniform(0, 1 / fps), t[-1], 1 / fps)
    th = np.interp(frames, t, theta)
    value = th + harmonic * (th ** 2 / 0.1 + th ** 3 / 0.01) \
        + rng.normal(0.0, np.radians(noise_deg), frames.size) + offset
    t_log = np.arange(0.0, t[-1], 1 / log_hz)
    k = np.searchsorted(frames, t_log, side="right") - 1
    return t_log, np.where(k >= 0, value[np.maximum(k, 0)], value[0])


def creep(t, x, theta, rope, stop, share=0.004, drift=1.5e-4):
    """The trolley after ``stop``: pushed back and forth by the swing (``share`` of the load's
    swing displacement) and drifting ``drift`` m/s for a few seconds: millimetres."""
    after = t >= stop
    push = share * rope * (theta - np.interp(stop, t, theta))
    slide = drift * np.minimum(t - stop, 8.0)
    return np.where(after, x + push + slide, x)


def reference_hz(t, theta, start, stop=None) -> float:
    """The frequency of a damped sine fitted to the pendulum's own angle over [start, stop]
    (scipy's curve_fit from a zero-crossing start): the independent truth, Hz."""
    from scipy.optimize import curve_fit

    sel = (t >= start) & (t <= (t[-1] if stop is None else stop))
    tt, y = t[sel] - start, theta[sel]
    y0 = y - y.mean()
    up = np.flatnonzero((y0[:-1] < 0) & (y0[1:] >= 0))
    f0 = (up.size - 1) / (tt[up[-1]] - tt[up[0]])

    def model(x, a, sigma, f, phi, c):
        return a * np.exp(-sigma * x) * np.cos(2 * np.pi * f * x + phi) + c

    w = 2 * np.pi * f0
    (ca, sa), *_ = np.linalg.lstsq(np.c_[np.cos(w * tt), np.sin(w * tt)], y0, rcond=None)
    p, _ = curve_fit(model, tt, y, p0=[np.hypot(ca, sa), 0.0, f0, np.arctan2(-sa, ca), y.mean()],
                     maxfev=20000)
    # the model's frequency is the damped one; identify reports the undamped
    return float(np.hypot(2 * np.pi * p[2], p[1]) / (2 * np.pi))


def to_csv(columns: dict) -> str:
    names = list(columns)
    data = [np.asarray(columns[n], float) for n in names]
    rows = [",".join(names)]
    rows += [",".join(repr(float(v)) for v in vals) for vals in zip(*data)]
    return "\n".join(rows) + "\n"
