"""Which part of a log is a free swing at one rope: where the trolley is at rest, where the
swing itself shows no forcing, and the stretches at one rope length.

* **A trolley at rest** is judged against the push of the swing. An unbraked trolley is
  moved back and forth by the swing, and creeps, by millimetres: it is at rest while its
  speed averaged over one swing period stays below :data:`REST_SHARE` of the load's swing
  speed ``g A / omega`` (or within its encoder's noise), or while it stays within the noise
  of where it ends.
* **Forcing from the swing.** Two periods at a time, back from the end, each stretch is
  compared with the free swing of the stretch after it run back: the modes found, each
  with the amplitude and phase fitted there and a first-order change of both (which absorbs
  a frequency that drifts with the amplitude). A stretch that misses by more than three
  times the sensor's noise and :data:`FORCED_SHARE` of its swing, and by more than
  :data:`TYPICAL_MISFITS` times the window's typical stretch, was driven; the free window
  starts after the last sample it misses.
* **One rope.** A logged rope length splits the log into stretches over which it stays
  within :data:`ROPE_SHARE` of its value (0.1 % of the pendulum's frequency), or five times
  its encoder's noise where that is more.
"""
from __future__ import annotations

import numpy as np

from ..constants import STANDARD_GRAVITY
from .fit import MAX_FIT_SAMPLES
from .frames import difference_noise
from .linear_fit import coefficients
from .logs import LogError
from .periodogram import Uniform, periodogram, uniform

__all__ = ["REST_SHARE", "JITTER_BAND", "FORCED_SHARE", "TYPICAL_MISFITS", "ROPE_SHARE", "encoder_jitter",
           "swing_scale", "trolley_stop", "forced_until", "rope_stretches"]

#: Speed, as a share of the load's swing speed, below which a trolley counts as at rest.
REST_SHARE = 0.05
#: How many noise deviations (:func:`encoder_jitter`) a trolley column must leave its
#: resting value by to count as moving.
JITTER_BAND = 5.0
#: Misfit, as a share of a stretch's swing, beyond which the stretch may be forced.
FORCED_SHARE = 0.01
#: A forced stretch misfits by more than this many times the window's median stretch.
TYPICAL_MISFITS = 3.0
#: Relative change of the rope within which a stretch counts as one rope.
ROPE_SHARE = 0.002


def encoder_jitter(x) -> float:
    """The standard deviation of a column's noise (encoder jitter and quantisation), in its
    own unit: :func:`antisway.identify.frames.difference_noise` of its second differences,
    which a move's smooth motion barely touches (weights 1, 2, 1: sqrt(6)); a column that
    mostly does not change reads no noise.

    Parameters
    ----------
    x : ndarray, shape (N,)

    Returns
    -------
    float
    """
    return difference_noise(x, 2, still_is_quiet=True)


def swing_scale(t, theta) -> tuple[float, float]:
    """The strongest swing in the last half of a log.

    Parameters
    ----------
    t, theta : ndarray, shape (n,)
        Times (s) and angles (rad).

    Returns
    -------
    omega : float
        Its frequency, rad/s (NaN where the half is too short to tell).
    amplitude : float
        sqrt(2) times the half's deviation about its drift line, rad.
    """
    t, theta = np.asarray(t, float), np.asarray(theta, float)
    late = t >= t[0] + 0.5 * (t[-1] - t[0])
    tl, xl = t[late], theta[late]
    if tl.size < 16:
        return float("nan"), 0.0
    x = xl - np.polyval(np.polyfit(tl - tl[0], xl, 1), tl - tl[0])
    u = uniform(tl, x)
    k = int(u.x.size // MAX_FIT_SAMPLES)
    if k >= 2:  # a fast log, for a scale only: block means
        m = u.x.size // k
        u = Uniform(u.t0, u.dt * k, u.x[: m * k].reshape(m, k).mean(axis=1),
                    u.valid[: m * k].reshape(m, k).all(axis=1))
    freq, power = periodogram(u, 2.0 / max(tl[-1] - tl[0], 1e-9), 0.5 / u.dt)
    if freq.size == 0:
        return float("nan"), float(np.sqrt(2.0) * np.std(x))
    return 2 * np.pi * float(freq[np.argmax(power)]), float(np.sqrt(2.0) * np.std(x))


def _period_mean(t, y, period):
    """The mean of ``y`` over one ``period`` centred on each ``t`` (trapezoids)."""
    area = np.concatenate([[0.0], np.cumsum(0.5 * (y[1:] + y[:-1]) * np.diff(t))])
    lo = np.clip(t - 0.5 * period, t[0], t[-1])
    hi = np.clip(t + 0.5 * period, t[0], t[-1])
    span = np.maximum(hi - lo, 1e-12)
    return (np.interp(hi, t, area) - np.interp(lo, t, area)) / span


def trolley_stop(t, theta, trolley, kind, column="trolley"):
    """Where the free swing starts after the moves a trolley column shows.

    Parameters
    ----------
    t, theta : ndarray, shape (n,)
        The log's times (s) and angles (rad).
    trolley : ndarray, shape (n,)
        Trolley position (m) or speed (m/s).
    kind : {"position", "speed"}
    column : str
        The column's name, for the reasons.

    Returns
    -------
    start : float
        Where the free swing starts, s.
    reason : str
    forced_until : float or None
        Where the trolley stopped, s; None where it never moved.

    Raises
    ------
    antisway.identify.logs.LogError
        The trolley is still moving at the end of the log.
    """
    t, x = np.asarray(t, float), np.asarray(trolley, float)
    omega, amp = swing_scale(t, theta)
    period = 2 * np.pi / omega if np.isfinite(omega) and omega > 0 else 0.0
    push = STANDARD_GRAVITY * amp / omega if period else 0.0  # the load's swing speed, m/s
    noise = encoder_jitter(x)
    if kind == "speed":  # faster, now and over a swing period, than the swing pushes it
        limit = max(1e-3, 0.01 * float(np.max(np.abs(x))), JITTER_BAND * noise, REST_SHARE * push)
        moving = np.abs(x) > limit
        if period:
            moving &= np.abs(_period_mean(t, x, period)) > limit
    else:
        tail = x[-max(5, x.size // 20):]
        rest = float(np.median(tail))
        # away from where it ends by more than its noise (and 0.1 mm, a quantum's floor) ...
        moving = np.abs(x - rest) > max(JITTER_BAND * noise, 1e-4)
        if period:  # ... and faster, now and over a swing period, than the swing pushes it
            v = np.gradient(x, t)
            moving &= (np.abs(_period_mean(t, v, period)) > max(
                REST_SHARE * push, JITTER_BAND * noise / period)) & (np.abs(v) > REST_SHARE * push)
    if not moving.any():
        return float(t[0]), f"trolley column {column!r} shows no move", None
    stop = float(t[np.flatnonzero(moving)[-1]])
    if stop >= t[-1] - 1e-12:
        raise LogError(f"no free swing: trolley column {column!r} is still moving at the end of "
                       "the log (if the trolley is at rest, ignore the column with --trolley none)")
    return stop, f"trolley column {column!r} stopped there", stop


def _local_basis(tau, omegas, zetas):
    """Offset, drift, and each mode with a first-order change of its amplitude and phase."""
    wd = omegas * np.sqrt(1 - zetas ** 2)
    env = np.exp(-np.outer(tau, zetas * omegas))
    c, s = env * np.cos(np.outer(tau, wd)), env * np.sin(np.outer(tau, wd))
    return np.hstack([np.ones((tau.size, 1)), tau[:, None], c, s, c * tau[:, None],
                      s * tau[:, None]])


def _local_fit(tau, theta, omegas, zetas):
    """(coefficients, basis, RMS misfit) of a stretch by :func:`_local_basis`."""
    A = _local_basis(tau, omegas, zetas)
    coef = coefficients(A, theta)
    r = theta - A @ coef
    return coef, A, float(np.sqrt(np.mean(r * r)))


def forced_until(t, theta, omegas, zetas, noise: float) -> float | None:
    """The end of the last stretch of a window that its free modes do not explain, s, or
    None (module docstring).

    Back from the end, each stretch of two periods is compared with the free swing of the
    stretch after it, run back: the modes with the amplitudes, phases and first-order
    changes fitted there. It is forced where that misses by more than three times the
    sensor's noise and :data:`FORCED_SHARE` of its swing, and by more than
    :data:`TYPICAL_MISFITS` times the window's median stretch (what the modes leave
    everywhere, a sensor's nonlinearity, is not forcing).

    Parameters
    ----------
    t, theta : ndarray, shape (n,)
        The window's fresh samples: times (s) and angles (rad).
    omegas, zetas : ndarray, shape (modes,)
        The modes fitted to the window's free part, rad/s and -.
    noise : float
        The sensor's noise, rad (:func:`antisway.identify.frames.sensor_noise`).

    Returns
    -------
    float or None
        Where the free swing starts, s; None where no stretch was forced.
    """
    omegas, zetas = np.asarray(omegas, float), np.asarray(zetas, float)
    seg = 2 * 2 * np.pi / float(omegas.min())
    starts = list(np.arange(float(t[-1]) - 2 * seg, t[0], -seg)) + [float(t[0])]
    scores = [_run_back(t, theta, a, seg, omegas, zetas, noise) for a in starts]
    typical = float(np.median([m for m, _ in scores if np.isfinite(m)] or [0.0]))
    for a, (misfit, allowed) in zip(starts, scores):
        if misfit > allowed and misfit > TYPICAL_MISFITS * typical:
            b = min(a + seg, float(t[-1]))
            return _free_start(t, theta, b, b - a, omegas, zetas, noise)
    return None


def _run_back(t, theta, a, seg, omegas, zetas, noise):
    """(misfit, allowed) of the stretch [a, a + seg) by the free swing of the next stretch
    run back, rad; (nan, nan) where either is too short to tell."""
    b = min(a + seg, float(t[-1]))
    after = (t >= b) & (t < b + seg)
    here = (t >= a) & (t < b)
    n = int(here.sum())
    if after.sum() < 6 * omegas.size + 8 or n < 8:
        return float("nan"), float("nan")
    coef, _, _ = _local_fit(t[after] - b, theta[after], omegas, zetas)
    back = theta[here] - _local_basis(t[here] - b, omegas, zetas) @ coef
    return float(np.sqrt(np.mean(back * back))), 3.0 * noise + FORCED_SHARE * float(np.std(theta[here]))


def _free_start(t, theta, b, seg, omegas, zetas, noise) -> float:
    """Where the free swing starts within the forced stretch before ``b``: the free swing
    of the stretch after ``b`` run back, and the change point of what it misses (the start
    that keeps most samples whose miss is within twice the variance it leaves, or the
    sensor's noise)."""
    after = (t >= b) & (t < b + seg)
    before = (t >= b - seg) & (t < b)
    if after.sum() < 6 * omegas.size + 8 or not before.any():
        return float(b)
    coef, _, misfit = _local_fit(t[after] - b, theta[after], omegas, zetas)
    back = theta[before] - _local_basis(t[before] - b, omegas, zetas) @ coef
    excess = back * back - 2.0 * max(misfit, noise) ** 2
    cost = np.concatenate([np.cumsum(excess[::-1])[::-1], [0.0]])  # from each sample to b
    k = int(np.argmin(cost))
    return float(t[before][k]) if k < back.size else float(b)


def rope_stretches(t, rope) -> list[tuple[int, int, float]]:
    """Stretches of a log at one rope length (module docstring).

    Parameters
    ----------
    t : ndarray, shape (n,)
        Times, s.
    rope : ndarray, shape (n,)
        Logged rope length, m.

    Returns
    -------
    list of (int, int, float)
        ``(first, end, rope)``: sample indices ``first:end`` and the stretch's median rope,
        in time order; stretches of fewer than 20 samples are left out.
    """
    rope = np.asarray(rope, float)
    jitter = JITTER_BAND * encoder_jitter(rope)
    out = []
    i, n = 0, rope.size
    while i < n:
        ref = rope[i]
        off = np.flatnonzero(np.abs(rope[i:] - ref) > max(ROPE_SHARE * abs(ref), jitter))
        j = i + (int(off[0]) if off.size else n - i)
        if j - i >= 20:
            out.append((i, j, float(np.median(rope[i:j]))))
        i = j
    return out
