"""Command smoothers: distributed, low-pass shapers (moving averages of the command).

A smoother spreads each command sample uniformly over its duration instead of onto a few
impulses (the command smoothing of Xie, Huang and Liang, "Vibration reduction for flexible
systems by command smoothing", Mech. Syst. Signal Process. 39, 2013, and the two-piece
smoother of Huang, Xie and Liang, IEEE/ASME Trans. Mechatronics 19, 2014). Its residual
vanishes at the design frequency *and at every multiple of it*, and stays small between,
so one smoother covers a whole band of higher frequencies: the other known answer to a
frequency that changes (a rope paid out, a second mode that moves).

Here a smoother is the exact ``N``-tap moving average on a uniform grid:

* ``uniform``: ``N`` impulses at ``k T_d / N`` (k = 0..N-1), ``T_d`` the damped period,
  amplitudes proportional to ``exp(-zeta omega t_k)``. Then
  ``sum_k A_k exp((zeta omega + i omega_d) t_k)`` is proportional to
  ``sum_k exp(2 pi i k / N) = 0``: zero residual at the design mode for any damping. For
  zeta = 0, ``V(w) = |sin(pi w / w0) / (N sin(pi w / (N w0)))|``, zero at ``w = m w0`` for
  m = 1..N-1 and below ``1 / (N sin(pi w / (N w0)))`` between them.
* ``triangle``: two uniform smoothers in series (a triangular weighting over two periods),
  ``V = V_uniform^2``: zero with zero slope at every multiple, and twice the attenuation in
  dB above the design frequency.

``N = TAPS`` (12 per period, 30 deg of phase per tap) keeps the discrete average within a
fraction of a percent of the continuous one below ``N / 2`` times the design frequency.
"""
from __future__ import annotations

import numpy as np

from .._validate import count, damping
from .families import check_omega
from .shaper import Shaper

__all__ = ["TAPS", "uniform_smoother", "triangle_smoother"]

#: Taps per damped period.
TAPS = 12


def uniform_smoother(omega, zeta: float = 0.0, taps: int = TAPS) -> Shaper:
    """A moving average over one damped period of the design mode.

    Parameters
    ----------
    omega : float
        Design frequency, rad/s: the lowest frequency to suppress.
    zeta : float
        Design damping ratio, in [0, 1).
    taps : int
        Impulses per period, in [2, 1000].

    Returns
    -------
    Shaper
        Duration ``(taps - 1) / taps`` of a damped period.

    Raises
    ------
    ValueError
        ``omega``, ``zeta`` or ``taps`` out of range.
    """

    omega = check_omega("omega", omega)
    zeta = damping("zeta", zeta)
    taps = count("taps", taps, 2, 1000)
    wd = omega * np.sqrt(1.0 - zeta * zeta)
    t = (2.0 * np.pi / wd) * np.arange(taps) / taps
    a = np.exp(-zeta * omega * t)
    return Shaper(t, a / a.sum(), ((omega, zeta),), "uniform-smoother")


def triangle_smoother(omega, zeta: float = 0.0, taps: int = TAPS) -> Shaper:
    """Two uniform smoothers in series: a triangular weighting over two damped periods.

    Parameters
    ----------
    omega : float
        Design frequency, rad/s.
    zeta : float
        Design damping ratio, in [0, 1).
    taps : int
        Impulses per period of each stage.

    Returns
    -------
    Shaper
        ``2 taps - 1`` impulses.

    Raises
    ------
    ValueError
        ``omega``, ``zeta`` or ``taps`` out of range.
    """
    one = uniform_smoother(omega, zeta, taps)
    both = one * one
    return Shaper(both.times, both.amplitudes, ((omega, zeta),), "triangle-smoother")
