"""Closed-form shaper families: the ZV family, MZV, and the undamped EI family.

Each family is ``family(omega, zeta=0.0, ...) -> Shaper`` with omega in rad/s. Damped
EI, EI2, EI3 and UM-ZV have no exact closed form; they are solved numerically in
:mod:`antisway.shapers.hump` starting from the undamped forms here.
"""
from __future__ import annotations

import math

import numpy as np

from .._validate import damping, fraction, positive
from .shaper import Shaper


def _check(omega, zeta):
    return check_omega("omega", omega), damping("zeta", zeta)


def check_omega(name, omega) -> float:
    """A design frequency in rad/s within :data:`antisway.constants.OMEGA_RANGE`."""
    from ..constants import OMEGA_RANGE

    w = positive(name, omega, allow_array=False)
    if not OMEGA_RANGE[0] <= w <= OMEGA_RANGE[1]:
        raise ValueError(f"{name} must lie in [{OMEGA_RANGE[0]:g}, {OMEGA_RANGE[1]:g}] rad/s "
                         f"(got {w!r})")
    return w


def _damped_period(omega, zeta):
    return 2 * np.pi / (omega * np.sqrt(1 - zeta * zeta))


def _k(zeta, fraction_of_half_period=1.0):
    return np.exp(-fraction_of_half_period * zeta * np.pi / np.sqrt(1 - zeta * zeta))


def zv_family(omega, zeta: float = 0.0, derivatives: int = 0, name: str = "") -> Shaper:
    """ZV with ``derivatives`` extra derivative constraints: ZV (0), ZVD (1), ZVDD (2)...

    Amplitudes ``binom(n, i) K^i / (1+K)^n`` at ``i T_d / 2``, ``n = derivatives + 1``,
    ``K = exp(-zeta pi / sqrt(1 - zeta^2))``, ``T_d`` the damped period.
    """
    omega, zeta = _check(omega, zeta)
    n = derivatives + 1
    K = _k(zeta)
    i = np.arange(n + 1)
    a = np.array([math.comb(n, k) for k in i], dtype=float) * K**i
    return Shaper(i * _damped_period(omega, zeta) / 2, a / a.sum(), ((omega, zeta),),
                  name or "zv" + "d" * derivatives)


def zv(omega, zeta: float = 0.0) -> Shaper:
    """Zero Vibration: two impulses half a damped period apart."""
    return zv_family(omega, zeta, 0, "zv")


def zvd(omega, zeta: float = 0.0) -> Shaper:
    """Zero Vibration and Derivative: three impulses over one damped period."""
    return zv_family(omega, zeta, 1, "zvd")


def zvdd(omega, zeta: float = 0.0) -> Shaper:
    """ZVDD: four impulses over 1.5 damped periods."""
    return zv_family(omega, zeta, 2, "zvdd")


def zvddd(omega, zeta: float = 0.0) -> Shaper:
    """ZVDDD: five impulses over two damped periods."""
    return zv_family(omega, zeta, 3, "zvddd")


def mzv(omega, zeta: float = 0.0) -> Shaper:
    """Modified ZV: three impulses at phases 0, 3pi/4, 3pi/2 of the damped period.

    Amplitudes ``[1 - 1/sqrt2, (sqrt2 - 1) K, (1 - 1/sqrt2) K^2]`` normalised, with
    ``K = exp(-0.75 zeta pi / sqrt(1 - zeta^2))``: zero residual at the design mode for
    any damping, shorter than ZVD (0.75 periods) and more robust than ZV.
    """
    omega, zeta = _check(omega, zeta)
    K = _k(zeta, 0.75)
    a1 = 1 - 1 / np.sqrt(2)
    a = np.array([a1, (np.sqrt(2) - 1) * K, a1 * K * K])
    t = np.array([0.0, 0.375, 0.75]) * _damped_period(omega, zeta)
    return Shaper(t, a / a.sum(), ((omega, zeta),), "mzv")


def ei_undamped(omega, vtol: float = 0.05) -> Shaper:
    """Extra-Insensitive shaper, undamped closed form (Singhose et al. 1994).

    ``[(1+V)/4, (1-V)/2, (1+V)/4]`` at ``0, T/2, T``: residual V at the design frequency,
    zero at one frequency either side.
    """
    omega = check_omega("omega", omega)
    v = fraction("vtol", vtol)
    T = 2 * np.pi / omega
    return Shaper(np.array([0, T / 2, T]), np.array([(1 + v) / 4, (1 - v) / 2, (1 + v) / 4]),
                  ((omega, 0.0),), "ei")


def ei2_undamped(omega, vtol: float = 0.05) -> Shaper:
    """Two-hump EI, undamped closed form: four impulses at multiples of T/2.

    ``X = (V^2 (sqrt(1 - V^2) + 1))^(1/3)``, ``A1 = A4 = (3X^2 + 2X + 3V^2) / (16 X)``,
    ``A2 = A3 = 1/2 - A1``. Both humps reach V; zero residual at the design frequency.
    """
    omega = check_omega("omega", omega)
    v = fraction("vtol", vtol)
    X = (v * v * (np.sqrt(1 - v * v) + 1)) ** (1 / 3)
    a1 = (3 * X * X + 2 * X + 3 * v * v) / (16 * X)
    T = 2 * np.pi / omega
    return Shaper(np.arange(4) * T / 2, np.array([a1, 0.5 - a1, 0.5 - a1, a1]),
                  ((omega, 0.0),), "ei2")


def ei3_undamped(omega, vtol: float = 0.05) -> Shaper:
    """Three-hump EI, undamped closed form: five impulses at multiples of T/2.

    ``A1 = A5 = (1 + 3V + 2 sqrt(2V(V+1))) / 16``, ``A2 = A4 = (1 - V)/4``,
    ``A3 = 1 - 2(A1 + A2)``. All three humps reach V, the middle one at the design frequency.
    """
    omega = check_omega("omega", omega)
    v = fraction("vtol", vtol)
    a1 = (1 + 3 * v + 2 * np.sqrt(2 * v * (v + 1))) / 16
    a2 = (1 - v) / 4
    T = 2 * np.pi / omega
    return Shaper(np.arange(5) * T / 2, np.array([a1, a2, 1 - 2 * (a1 + a2), a2, a1]),
                  ((omega, 0.0),), "ei3")


def um_zv_undamped(omega) -> Shaper:
    """Unity-magnitude ZV, undamped: ``[1, -1, 1]`` at ``0, T/6, T/3`` (a third of a period)."""
    omega = check_omega("omega", omega)
    T = 2 * np.pi / omega
    return Shaper(np.array([0, T / 6, T / 3]), np.array([1.0, -1.0, 1.0]), ((omega, 0.0),),
                  "um-zv")
