"""A bounded periodogram for long, unevenly sampled logs: uniform resampling, anti-alias
decimation and a zero-padded FFT.

Memory is O(n) with a small constant and time O(n log n), whatever the log's length and
rate: a 10 kHz log of ten minutes (6 million samples) is

1. put on a uniform grid at its median sample spacing by linear interpolation (points in a
   gap longer than :data:`GAP_SAMPLES` spacings are marked, and set to the local mean so
   they add no power);
2. decimated to at least :data:`OVERSAMPLE` samples per period of the highest frequency
   searched, in stages of at most 10, each through scipy's zero-phase FIR anti-alias filter
   (``scipy.signal.decimate(..., ftype="fir")``: a Hamming-window low-pass of order 20 q
   with its cutoff at 0.8 of the new Nyquist frequency);
3. transformed with a Hann window and :data:`PAD` times zero padding.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["GAP_SAMPLES", "OVERSAMPLE", "PAD", "EDGE_SAMPLES", "Uniform", "hold_runs", "uniform",
           "decimate", "periodogram"]

#: A gap longer than this many median spacings is not interpolated across.
GAP_SAMPLES = 4.0
#: Samples per period of the highest frequency kept after decimation.
OVERSAMPLE = 8.0
#: Output samples at each end of a decimated series spoilt by the filter's start, per stage
#: (the FIR filter of order 20 q spans 10 output samples either side).
EDGE_SAMPLES = 12
#: Zero padding of the FFT (frequency grid PAD times finer than 1 / span).
PAD = 8


@dataclass(frozen=True, eq=False)
class Uniform:
    """A signal on a uniform time grid.

    Parameters
    ----------
    t0 : float
        Time of the first sample, s.
    dt : float
        Spacing, s.
    x : ndarray, shape (n,)
        Values (gaps hold the signal's mean).
    valid : ndarray of bool, shape (n,)
        False inside gaps of the original log.
    """

    t0: float
    dt: float
    x: np.ndarray
    valid: np.ndarray

    @property
    def t(self) -> np.ndarray:
        """Sample times, s."""
        return self.t0 + self.dt * np.arange(self.x.size)


def hold_runs(t, x) -> tuple[np.ndarray, np.ndarray, float]:
    """The first sample of every run of repeated values (a slow sensor logged fast).

    Parameters
    ----------
    t, x : ndarray, shape (n,)
        Times (s) and values of a log.

    Returns
    -------
    t, x : ndarray, shape (m,)
        Where the value changed (the first sample after each update), and the values.
    repeated : float
        Fraction of the samples that repeated the one before, in [0, 1).
    """
    t, x = np.asarray(t, float), np.asarray(x, float)
    if x.size < 2:
        return t, x, 0.0
    fresh = np.concatenate([[True], x[1:] != x[:-1]])
    return t[fresh], x[fresh], float(1.0 - fresh.mean())


def uniform(t, x, dt: float | None = None) -> Uniform:
    """``x(t)`` interpolated linearly onto a uniform grid (see the module docstring).

    Parameters
    ----------
    t, x : ndarray, shape (n,)
        Strictly increasing times (s) and values.
    dt : float, optional
        Grid spacing, s; default the median spacing of ``t``.

    Returns
    -------
    Uniform
    """
    t, x = np.asarray(t, float), np.asarray(x, float)
    step = np.diff(t)
    h = float(np.median(step)) if dt is None else float(dt)
    n = int(np.floor((t[-1] - t[0]) / h + 1e-9)) + 1
    grid = t[0] + h * np.arange(n)
    xu = np.interp(grid, t, x)
    k = np.clip(np.searchsorted(t, grid, side="right") - 1, 0, step.size - 1)
    on_sample = np.abs(grid - t[k]) <= 1e-9 * h
    valid = (step[k] <= GAP_SAMPLES * h) | on_sample
    if not valid.all():
        xu[~valid] = float(np.mean(xu[valid]))
    return Uniform(float(t[0]), h, xu, valid)


def decimate(u: Uniform, f_max: float) -> Uniform:
    """``u`` low-pass filtered and decimated to at least ``OVERSAMPLE`` samples per period
    of ``f_max`` (Hz), in stages of at most 10; unchanged when it is already that slow.

    Parameters
    ----------
    u : Uniform
    f_max : float
        Highest frequency to keep, Hz.

    Returns
    -------
    Uniform
    """
    from scipy.signal import decimate as fir_decimate  # scipy.signal: slow to import

    q = int(np.floor(1.0 / (u.dt * OVERSAMPLE * f_max)))
    x, valid, dt = u.x, u.valid, u.dt
    stages = 0
    while q >= 2 and x.size > 64:
        stage = min(q, 10)
        x = fir_decimate(x, stage, ftype="fir", zero_phase=True)
        valid = valid[::stage][: x.size].copy()
        dt *= stage
        q //= stage
        stages += 1
    if stages:  # the filter rings where the signal starts and ends: those samples are not data
        edge = EDGE_SAMPLES * stages
        valid[:edge] = False
        valid[-edge:] = False
    return Uniform(u.t0, dt, np.ascontiguousarray(x), valid)


def periodogram(u: Uniform, f_lo: float, f_hi: float) -> tuple[np.ndarray, np.ndarray]:
    """Power of ``u`` (mean removed, Hann window, ``PAD``-fold zero padding) over a band.

    Parameters
    ----------
    u : Uniform
    f_lo, f_hi : float
        Band, Hz.

    Returns
    -------
    freq : ndarray, shape (k,)
        Hz, ascending, within [f_lo, f_hi].
    power : ndarray, shape (k,)
        Relative power.
    """
    x = (u.x - u.x.mean()) * np.hanning(u.x.size)
    nfft = 1 << int(np.ceil(np.log2(max(PAD * x.size, 16))))
    spec = np.fft.rfft(x, nfft)
    freq = np.fft.rfftfreq(nfft, u.dt)
    band = (freq >= f_lo) & (freq <= f_hi)
    return freq[band], np.abs(spec[band]) ** 2
