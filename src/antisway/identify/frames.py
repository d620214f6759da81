"""A camera's frames in a faster log: the fresh samples, the times they were taken, and the
sensor's noise.

A 30 fps camera logged at 140 Hz repeats each frame four or five times, and the first row
that shows a frame comes up to one log period (7 ms) after the frame was taken. That lag
follows the beat of the two clocks; on a swing of 0.4 rad at 0.7 Hz it misplaces a sample
by up to 12 mrad, forty times a camera's noise, and puts a false mode near the beat
frequency. :func:`frame_times` puts the fresh samples back on the camera's own clock: a
frame period and start fitted to the fresh samples' times, frames counted through dropped
ones.
"""
from __future__ import annotations

from dataclasses import dataclass
from math import comb

import numpy as np

from .periodogram import hold_runs

__all__ = ["HELD_FRACTION", "LATE_ROWS", "Frames", "fresh_frames", "frame_times", "difference_noise",
           "sensor_noise"]

#: Log rows by which a frame may show late (a row or two lost) on a steady frame clock.
LATE_ROWS = 3.0
#: A fraction of repeated samples above which the log is taken as held updates.
HELD_FRACTION = 0.3


@dataclass(frozen=True, eq=False)
class Frames:
    """The fresh samples of a log.

    Parameters
    ----------
    t : ndarray, shape (m,)
        When each was taken, s (on the camera's clock where it was found).
    theta : ndarray, shape (m,)
        The values, rad.
    repeated : float
        Fraction of the log's samples that repeated the one before (0 when the log is not
        taken as held updates).
    frame_hz : float or None
        The camera's frame rate, where the fresh samples were put on its clock.
    """

    t: np.ndarray
    theta: np.ndarray
    repeated: float
    frame_hz: float | None


def fresh_frames(t, theta) -> Frames:
    """The log's fresh samples (:func:`hold_runs`) at the camera's frame times.

    Parameters
    ----------
    t, theta : ndarray, shape (n,)
        The log's times (s, increasing) and angles (rad).

    Returns
    -------
    Frames
        The first sample of every update after the first (the log's first row shows a
        frame taken at an unknown time before it); the log itself, with ``repeated`` 0,
        when fewer than :data:`HELD_FRACTION` of its samples repeat.
    """
    t_u, th_u, repeated = hold_runs(t, theta)
    if repeated < HELD_FRACTION:
        return Frames(np.asarray(t, float), np.asarray(theta, float), 0.0, None)
    # the log's first row shows a frame taken at an unknown time before it
    t_u, th_u = t_u[1:], th_u[1:]
    log_step = float(np.median(np.diff(t)))
    retimed, period = frame_times(t_u, log_step)
    return Frames(retimed, th_u, repeated, None if period is None else 1.0 / period)


def frame_times(t_fresh, log_step: float) -> tuple[np.ndarray, float | None]:
    """The times the fresh samples were taken, on a steady frame clock.

    Parameters
    ----------
    t_fresh : ndarray, shape (m,)
        When each fresh sample first appears in the log, s.
    log_step : float
        The log's row spacing, s.

    Returns
    -------
    t : ndarray, shape (m,)
        ``t0 + k P`` for the frame count ``k`` of each sample, shifted so that no sample
        appears before its frame; ``t_fresh`` unchanged where no steady clock explains the
        times to within :data:`LATE_ROWS` log rows (a camera without a steady rate).
    period : float or None
        The frame period ``P``, s, or None where ``t_fresh`` came back unchanged.
    """
    t = np.asarray(t_fresh, float)
    if t.size < 8:
        return t, None
    gaps = np.diff(t)
    common = float(np.median(gaps))  # a whole number of log rows, either side of the period
    if not common > 1.5 * log_step:
        return t, None
    guess = float(np.mean(gaps[gaps <= common + 1.5 * log_step]))  # lost frames left out
    period = _frame_period(t, guess, log_step)
    # frames counted on that clock: a sample shows at its frame or a few rows after it, so
    # its frame is the last one that starts before it (from a quarter row early, for jitter)
    phase = float(np.angle(np.mean(np.exp(2j * np.pi * t / period)))) * period / (2 * np.pi)
    for _ in range(3):
        late = t - phase - period * np.rint((t - phase) / period)
        first = phase + float(np.quantile(late, 0.01))  # a frame shows at the earliest here
        k = np.floor((t - first + 0.25 * log_step) / period)
        shown = t - (first + period * k)
        inlier = shown <= LATE_ROWS * log_step
        period, phase = np.polyfit(k[inlier], t[inlier], 1)
    late = t - (phase + period * k)
    if np.any(np.diff(k) < 1) or np.ptp(late) > LATE_ROWS * log_step:
        return t, None
    return phase + period * k + late.min(), float(period)


def _frame_period(t, guess, log_step) -> float:
    """The frame period at which the samples' times line up best, the largest
    ``|mean(exp(2 pi i t / P))|``: within half a log row of ``guess`` (the mean gap between
    frames, which rows that show a frame late do not move) on the first 64 samples,
    then around that peak on four times as many at each stage (the peak narrows as the span
    grows), so the cost stays small on a long log."""
    lo, hi = guess - 0.5 * log_step, guess + 0.5 * log_step
    m = 64
    while True:
        m = min(m, t.size)
        tt = t[:m] - t[0]
        width = guess * guess / max(float(tt[-1]), guess)  # of the peak, s
        grid = np.linspace(lo, hi, max(int(np.ceil((hi - lo) / (width / 8))), 3))
        r = np.abs(np.exp(2j * np.pi * np.outer(1.0 / grid, tt)).mean(axis=1))
        best = float(grid[int(np.argmax(r))])
        if m == t.size:
            return best
        lo, hi = best - width / 4, best + width / 4
        m *= 4


def difference_noise(x, order: int, still_is_quiet: bool = False) -> float:
    """The standard deviation of a column's white noise, in its own unit, from the median
    size of its ``order``-th differences: smooth motion sampled at several samples per
    period barely reaches them, and a sample's noise enters them with the binomial weights
    (``sqrt(C(2 order, order))`` times its own).

    Parameters
    ----------
    x : ndarray, shape (n,)
    order : int
        2 for a position that moves smoothly, 4 for a swing.
    still_is_quiet : bool
        Where most differences are zero (a quantised column at rest): True reads no noise,
        False the deviation of all of them (a quantised sensor often still).

    Returns
    -------
    float
    """
    d = np.diff(np.asarray(x, float), order)
    if d.size == 0:
        return 0.0
    gain = np.sqrt(float(comb(2 * order, order)))
    mad = float(np.median(np.abs(d - np.median(d))))
    if mad == 0.0:
        return 0.0 if still_is_quiet else float(np.std(d) / gain)
    return 1.4826 * mad / gain


def sensor_noise(theta) -> float:
    """The standard deviation of a sway sensor's white noise, rad: :func:`difference_noise`
    of the fresh samples' fourth differences (weights 1, 4, 6, 4, 1: sqrt(70)), which a
    swing sampled at 8 or more samples per period barely reaches.

    Parameters
    ----------
    theta : ndarray, shape (m,)

    Returns
    -------
    float
    """
    return difference_noise(theta, 4)
