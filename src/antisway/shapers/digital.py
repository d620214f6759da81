"""Shapers for a sampled controller: every impulse moved onto the sample grid.

Rounding an impulse time to the nearest sample leaves residual vibration at the design
frequency. Instead (after Murphy and Watanabe 1992) each impulse ``A`` at time ``t`` is
split over the ``2M`` samples around it, ``M`` the number of design modes, with
amplitudes chosen so every design mode ``s_m = zeta_m omega_m + i omega_dm`` sees the same
phasor: ``sum_j a_j exp(s_m t_j) = A exp(s_m t)``. For one mode that is the two
neighbouring samples with ``a = A sin(w(dt - tau)) / sin(w dt)``-like weights (exact with
damping). The phasor sum at every design mode, hence its residual, is unchanged; the
amplitudes are then renormalised to sum 1 (the split changes the sum by O((omega dt)^2)).
"""
from __future__ import annotations

import numpy as np

from .._validate import positive
from .shaper import Shaper

__all__ = ["discretize", "discretization_report", "shape_sampled"]


def _split(t, A, dt, modes):
    k = int(np.floor(t / dt + 1e-9))
    frac = t / dt - k
    if abs(frac) < 1e-9 or abs(frac - 1) < 1e-9:
        return np.array([int(round(t / dt))]), np.array([A])
    if not modes:  # no design mode known: linear split keeps the impulse's centroid
        return np.array([k, k + 1]), np.array([A * (1 - frac), A * frac])
    M = len(modes)
    start = max(0, k - M + 1)
    idx = np.arange(start, start + 2 * M)
    tj = idx * dt
    rows, rhs = [], []
    for omega, zeta in modes:
        s = omega * (zeta + 1j * np.sqrt(1 - zeta * zeta))
        # reference to the impulse time keeps the exponentials near 1
        e = np.exp(s * (tj - t))
        rows += [e.real, e.imag]
        rhs += [A, 0.0]
    return idx, np.linalg.solve(np.array(rows), np.array(rhs))


def discretize(shaper: Shaper, dt: float, modes=None) -> Shaper:
    """The shaper with every impulse on the sample grid ``k dt`` (see the module docstring).

    Several modes: no split of an impulse onto nearby samples with non-negative weights can
    match two phasors exactly, so a general multi-mode shaper gets some small negative
    gains. A shaper that is exactly a product of single-mode shapers
    (``multimode(..., prune_tol=None)``) is discretised factor by factor and convolved on
    the grid instead: non-negative and still exact at every mode.

    Parameters
    ----------
    shaper : Shaper
    dt : float
        Sample time, s, > 0.
    modes : sequence of (float, float), optional
        ``(omega rad/s, zeta)`` pairs to keep exact; default the shaper's own design modes.
        With none, impulses are split linearly between their two neighbouring samples.

    Returns
    -------
    Shaper
        Times are multiples of ``dt``; amplitudes sum to 1.

    Raises
    ------
    ValueError
        ``dt`` not a finite number > 0.
    """
    dt = positive("dt", dt, allow_array=False)
    if modes is None and len(shaper.factors) > 1:
        product = Shaper.unit()
        for f in shaper.factors:
            product = product * discretize(f, dt)
        return Shaper(product.times, product.amplitudes, shaper.modes,
                      f"{shaper.name}@{dt:g}s" if shaper.name else "")
    modes = tuple(shaper.modes if modes is None else modes)
    idx_all, amp_all = [], []
    for t, A in zip(shaper.times, shaper.amplitudes):
        idx, a = _split(float(t), float(A), dt, modes)
        idx_all.append(idx)
        amp_all.append(a)
    idx = np.concatenate(idx_all)
    amp = np.concatenate(amp_all)
    taps = np.unique(idx)
    summed = np.zeros(taps.size)
    np.add.at(summed, np.searchsorted(taps, idx), amp)
    nz = summed != 0.0
    taps, summed = taps[nz], summed[nz]
    return Shaper.from_impulses(taps * dt - taps[0] * dt, summed / summed.sum(), shaper.modes,
                                f"{shaper.name}@{dt:g}s" if shaper.name else "")


def discretization_report(shaper: Shaper, dt: float, omegas, zeta: float = 0.0) -> dict:
    """Residuals of the continuous and the discretised shaper at the given frequencies.

    Parameters
    ----------
    shaper : Shaper
    dt : float
        Sample time, s.
    omegas : array_like
        Frequencies, rad/s.
    zeta : float
        Damping ratio, in [0, 1).

    Returns
    -------
    dict
        ``digital`` (the discretised Shaper), ``omegas``, the ``continuous`` and
        ``discrete`` residuals (fractions, per frequency) and ``max_difference``.
    """
    digital = discretize(shaper, dt)
    cont = shaper.residual_vibration(omegas, zeta)
    disc = digital.residual_vibration(omegas, zeta)
    return {"digital": digital, "omegas": np.asarray(omegas), "continuous": cont,
            "discrete": disc, "max_difference": float(np.max(np.abs(disc - cont)))}


def shape_sampled(shaper: Shaper, signal, dt: float) -> np.ndarray:
    """Shape a command sampled every ``dt`` s (last axis).

    Impulses between samples are split over neighbouring samples by :func:`discretize`,
    so the design modes see the same impulse; the result is ``y[n] = sum_k h[k] x[n - k]``.

    Parameters
    ----------
    shaper : Shaper
    signal : array_like, shape batch + (n,)
        The command, one sample every ``dt``.
    dt : float
        Sample time, s.

    Returns
    -------
    ndarray, shape batch + (n + n_taps - 1,)
        The longer shaped signal.
    """
    x = np.asarray(signal, dtype=float)
    if x.ndim == 0 or x.shape[-1] == 0:
        raise ValueError("signal must have at least one sample on its last axis")
    digital = discretize(shaper, dt)
    taps = np.rint(digital.times / dt).astype(int)
    y = np.zeros(x.shape[:-1] + (x.shape[-1] + taps[-1],))
    n = x.shape[-1]
    for k, a in zip(taps, digital.amplitudes):
        y[..., k:k + n] += a * x
    return y
