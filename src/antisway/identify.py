"""Natural frequencies and damping of the swing, identified from a measured angle log.

The log is a free swing (or the swing after a move ends): samples ``(t_i, theta_i)``,
possibly unevenly spaced, with NaN gaps (dropped). It is fitted by a sum of damped
sinusoids plus an offset,

    theta(t) = c + sum_k exp(-zeta_k w_k t) (a_k cos(w_dk t) + b_k sin(w_dk t)),
    w_dk = w_k sqrt(1 - zeta_k^2)

by variable projection: for given (w_k, zeta_k) the amplitudes are a linear least-squares
solve, and scipy's ``least_squares`` adjusts the frequencies and dampings. The start comes
from the peaks of a Lomb-Scargle periodogram, which needs no even sampling.
"""
from __future__ import annotations

import csv
import io
import itertools
from dataclasses import dataclass

import numpy as np

__all__ = ["LogError", "read_log", "Identified", "identify", "correction_factors"]


class LogError(ValueError):
    """A log that cannot be used; the message says which row or column and why."""


def read_log(text: str, columns: tuple[str, str] | None = None) -> tuple[np.ndarray, np.ndarray, int]:
    """Time and angle samples from CSV text with a header row.

    Parameters
    ----------
    text : str
    columns : (str, str), optional
        Names of the time and angle columns (default the first two). Angles are radians
        unless the angle column's name ends in ``_deg``.

    Returns
    -------
    t : ndarray
        s, NaN rows dropped.
    theta : ndarray
        rad.
    dropped : int
        Number of NaN samples dropped.

    Raises
    ------
    LogError
        A ``ValueError``: not CSV, no header or data row, fewer than two columns, or an
        unknown column.
    """
    try:
        rows = list(csv.reader(io.StringIO(text)))
    except csv.Error as err:
        raise LogError(f"not readable as CSV: {err}") from None
    rows = [r for r in rows if r and any(c.strip() for c in r)]
    if len(rows) < 2:
        raise LogError("the log needs a header row and at least one data row")
    header = [h.strip() for h in rows[0]]
    if columns is None:
        if len(header) < 2:
            raise LogError("the log needs two columns: time and angle")
        ti, ai = 0, 1
    else:
        missing = [c for c in columns if c not in header]
        if missing:
            raise LogError(f"column {missing[0]!r} not in the header (columns: {', '.join(header)})")
        ti, ai = header.index(columns[0]), header.index(columns[1])
    t, th = [], []
    for n, r in enumerate(rows[1:], start=2):
        if len(r) <= max(ti, ai):
            raise LogError(f"row {n} has {len(r)} fields; expected at least {max(ti, ai) + 1}")
        try:
            tv = float(r[ti])
        except ValueError:
            raise LogError(f"row {n}: time {r[ti]!r} is not a number") from None
        if not np.isfinite(tv):
            raise LogError(f"row {n}: time must be finite (got {r[ti]!r})")
        s = r[ai].strip()
        try:
            av = float(s) if s else float("nan")
        except ValueError:
            raise LogError(f"row {n}: angle {r[ai]!r} is not a number (leave it empty or NaN "
                           "for a gap)") from None
        if np.isinf(av):
            raise LogError(f"row {n}: angle must be finite or NaN (got {r[ai]!r})")
        t.append(tv)
        th.append(av)
    t, th = np.array(t), np.array(th)
    if np.any(np.diff(t) <= 0):
        n = int(np.argmax(np.diff(t) <= 0)) + 3
        raise LogError(f"time must increase strictly (row {n} does not)")
    gaps = int(np.isnan(th).sum())
    keep = ~np.isnan(th)
    if header[ai].lower().endswith("_deg"):
        th = np.radians(th)
    return t[keep], th[keep], gaps


@dataclass(frozen=True)
class Identified:
    """Modes identified from a log.

    Parameters
    ----------
    omegas : ndarray, shape (modes,)
        Undamped natural frequencies, rad/s, ascending.
    zetas : ndarray, shape (modes,)
        Damping ratios.
    amplitudes : ndarray, shape (modes,)
        Initial envelope of each mode, rad.
    offset : float
        rad.
    rmse : float
        Of the fit, rad.
    samples : int
        Samples fitted.
    """
    omegas: np.ndarray  # rad/s, ascending (undamped natural frequencies)
    zetas: np.ndarray
    amplitudes: np.ndarray  # rad, initial envelope of each mode
    offset: float  # rad
    rmse: float  # rad, of the fit
    samples: int


def _basis(t, w, z):
    wd = w * np.sqrt(1 - z * z)
    env = np.exp(-np.outer(t, z * w))
    return np.hstack([np.ones((t.size, 1)), env * np.cos(np.outer(t, wd)),
                      env * np.sin(np.outer(t, wd))])


def identify(t, theta, modes: int = 2, omega_range: tuple[float, float] | None = None) -> Identified:
    """Fit damped modes to a free-swing log (see the module docstring).

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times, s (need not be evenly spaced).
    theta : array_like, shape (n,)
        Angles, rad.
    modes : int
        Modes to fit, in [1, 4].
    omega_range : (float, float), optional
        Search band, rad/s (default from the log's span and sampling).

    Returns
    -------
    Identified

    Raises
    ------
    LogError
        A ``ValueError``: shapes that differ, too few samples, or no fit.
    """
    t = np.asarray(t, float)
    theta = np.asarray(theta, float)
    if t.shape != theta.shape or t.ndim != 1:
        raise LogError("t and theta must be 1-D arrays of equal length")
    if not (isinstance(modes, (int, np.integer)) and 1 <= modes <= 4):
        raise LogError(f"modes must be an integer in [1, 4] (got {modes!r})")
    if t.size < 10 * modes + 10:
        raise LogError(f"the log has {t.size} usable samples; at least {10 * modes + 10} are needed")
    from scipy.optimize import least_squares  # scipy.optimize: slow to import
    from scipy.signal import find_peaks, lombscargle  # scipy.signal: slow to import (0.4 s)

    t0 = t[0]
    tt = t - t0
    span = tt[-1]
    dt_med = float(np.median(np.diff(tt)))
    lo, hi = omega_range or (2 * np.pi / span, np.pi / dt_med)
    grid = np.geomspace(lo, hi, 4000)  # 0.2 % relative spacing over four decades

    def fit(start):
        m = start.size // 2

        def resid(p):
            A = _basis(tt, np.exp(p[:m]), np.exp(p[m:]))
            coef, *_ = np.linalg.lstsq(A, theta, rcond=None)
            return A @ coef - theta

        w0 = np.exp(start[:m])
        lower = np.concatenate([np.log(w0 * 0.8), np.full(m, np.log(1e-5))])
        upper = np.concatenate([np.log(w0 * 1.2), np.full(m, np.log(0.9))])
        return least_squares(resid, np.clip(start, lower + 1e-9, upper - 1e-9),
                             bounds=(lower, upper), x_scale="jac", xtol=1e-12, ftol=1e-12)

    # prewhitening: take the strongest peak of what the modes found so far leave unexplained
    p = np.zeros(0)
    residual = theta - theta.mean()
    for k in range(modes):
        power = lombscargle(tt, residual, grid)
        peaks, _ = find_peaks(power)
        if p.size:  # not a peak already taken
            taken = np.exp(p[:k])
            peaks = peaks[np.all(np.abs(grid[peaks, None] / taken - 1) > 0.05, axis=1)]
        if peaks.size == 0:
            raise LogError(f"the log shows only {k} distinct modes; {modes} were asked for")
        w_new = grid[peaks[np.argmax(power[peaks])]]
        start = np.concatenate([p[:k], [np.log(w_new)], p[k:], [np.log(0.01)]])
        sol = fit(start)
        p = sol.x
        A = _basis(tt, np.exp(p[:k + 1]), np.exp(p[k + 1:]))
        coef, *_ = np.linalg.lstsq(A, theta, rcond=None)
        residual = theta - A @ coef
    w, z = np.exp(p[:modes]), np.exp(p[modes:])
    A = _basis(tt, w, z)
    coef, *_ = np.linalg.lstsq(A, theta, rcond=None)
    amp = np.hypot(coef[1:1 + modes], coef[1 + modes:])
    order = np.argsort(w)
    return Identified(w[order], z[order], amp[order], float(coef[0]),
                      float(np.sqrt(np.mean(sol.fun ** 2))), int(t.size))


def correction_factors(identified: Identified, crane) -> dict:
    """Identified over model frequency per mode, for a crane file's ``[correction]``.

    Each identified frequency is matched to one model mode, in order, so that the sum of
    ``|log(identified / model)|`` is least (a log rarely shows the high modes of a long
    chain). Modes the log does not show keep the factor 1.

    Parameters
    ----------
    identified : Identified
    crane : Crane
        The model of the crane the log came from.

    Returns
    -------
    dict
        ``factors`` (one per model mode, lowest first), ``matched_modes`` (the model mode,
        from 0, of each identified frequency), and for a rig of one or two modes with every
        mode identified also the paper's ``a1`` (higher mode) and ``a2`` (lowest mode).

    Raises
    ------
    LogError
        More frequencies identified than the model has modes.
    """
    model = np.atleast_1d(crane.natural_frequencies())
    seen = identified.omegas
    if seen.size > model.size:
        raise LogError(f"the crane model has {model.size} modes but {seen.size} were identified "
                       "(use --modes to match)")
    best = min(itertools.combinations(range(model.size), seen.size),
               key=lambda idx: float(np.sum(np.abs(np.log(seen / model[list(idx)])))))
    factors = np.ones(model.size)
    factors[list(best)] = seen / model[list(best)]
    out = {"factors": factors.tolist(), "matched_modes": list(best)}
    if model.size == seen.size == 1:
        out["a2"] = float(factors[0])
    elif model.size == seen.size == 2:
        out.update(a1=float(factors[1]), a2=float(factors[0]))
    return out
