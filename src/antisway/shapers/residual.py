"""Residual vibration of a damped second-order mode after an impulse sequence.

For impulses ``A_i`` at ``t_i`` (last ``t_n``) and a mode of natural frequency ``omega``
(rad/s) and damping ratio ``zeta``, the residual vibration relative to a single unit
impulse is::

    V = exp(-zeta omega t_n) |sum_i A_i exp((zeta omega + i omega_d) t_i)|,
    omega_d = omega sqrt(1 - zeta^2)

(Singer and Seering 1990; Singhose 2009). V is a fraction: 1.0 means no reduction,
0.05 is the usual 5 % tolerance.
"""
from __future__ import annotations

import numpy as np

from .._validate import damping, finite_vector, positive

__all__ = ["phasor", "residual_vibration"]


def phasor(times: np.ndarray, amplitudes: np.ndarray, omega, zeta: float = 0.0) -> np.ndarray:
    """``sum_i A_i exp((zeta omega + i omega_d)(t_i - t_n))``.

    Parameters
    ----------
    times, amplitudes : ndarray, shape (n,)
        s, and amplitudes.
    omega : float or array_like
        rad/s.
    zeta : float

    Returns
    -------
    ndarray, complex
        Shape of ``omega``; its modulus is the residual vibration.
    """
    om = np.asarray(omega, dtype=float)[..., None]
    s = om * (zeta + 1j * np.sqrt(1.0 - zeta * zeta))
    # referencing times to the last impulse keeps the exponentials bounded
    return np.sum(amplitudes * np.exp(s * (times - times[-1])), axis=-1)


def residual_vibration(times, amplitudes, omega, zeta: float = 0.0) -> np.ndarray:
    """Residual vibration fraction V after an impulse sequence (see the module docstring).

    Parameters
    ----------
    times, amplitudes : array_like, shape (n,)
        Impulse times (s, ascending) and amplitudes.
    omega : float or array_like
        Mode frequencies, rad/s, > 0.
    zeta : float
        Damping ratio, in [0, 1).

    Returns
    -------
    ndarray
        V, the shape of ``omega``: 1 means no reduction.

    Raises
    ------
    ValueError
        A non-finite or empty input, lengths that differ, ``omega`` not > 0 or ``zeta``
        outside [0, 1).
    """

    times = finite_vector("times", times)
    amplitudes = finite_vector("amplitudes", amplitudes)
    if times.shape != amplitudes.shape:
        raise ValueError(f"times and amplitudes must have the same length "
                         f"(got {times.size} and {amplitudes.size})")
    omega = positive("omega", omega)
    zeta = damping("zeta", zeta)
    return np.abs(phasor(times, amplitudes, omega, zeta))
