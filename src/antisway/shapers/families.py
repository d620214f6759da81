"""Closed-form shaper families: the ZV family, MZV, and the undamped EI family.

Each family is ``family(omega, zeta=0.0, ...) -> Shaper`` with omega in rad/s. Damped
EI, EI2, EI3 and UM-ZV have no exact closed form; they are solved numerically in
:mod:`antisway.shapers.hump` starting from the undamped forms here.
"""
from __future__ import annotations

import math

import numpy as np

from .._validate import damping, fraction, positive
from ..constants import OMEGA_RANGE
from .shaper import Shaper

__all__ = ["check_omega", "zv_family", "zv", "zvd", "zvdd", "zvddd", "mzv", "ei_undamped",
           "ei2_undamped", "ei3_undamped", "um_zv_undamped"]


def _check(omega, zeta):
    return check_omega("omega", omega), damping("zeta", zeta)


def check_omega(name, omega) -> float:
    """A design frequency within :data:`antisway.constants.OMEGA_RANGE`.

    Parameters
    ----------
    name : str
        The parameter's name, for the message.
    omega : float
        rad/s.

    Returns
    -------
    float

    Raises
    ------
    ValueError
        Not a finite number in the range.
    """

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
    """ZV with extra derivative constraints: ZV (0), ZVD (1), ZVDD (2), ...

    Amplitudes ``binom(n, i) K^i / (1+K)^n`` at ``i T_d / 2``, ``n = derivatives + 1``,
    ``K = exp(-zeta pi / sqrt(1 - zeta^2))``, ``T_d`` the damped period.

    Parameters
    ----------
    omega : float
        rad/s.
    zeta : float
        In [0, 1).
    derivatives : int
        Extra derivative constraints, >= 0.
    name : str

    Returns
    -------
    Shaper
    """
    omega, zeta = _check(omega, zeta)
    n = derivatives + 1
    K = _k(zeta)
    i = np.arange(n + 1)
    a = np.array([math.comb(n, k) for k in i], dtype=float) * K**i
    return Shaper(i * _damped_period(omega, zeta) / 2, a / a.sum(), ((omega, zeta),),
                  name or "zv" + "d" * derivatives)


def zv(omega, zeta: float = 0.0) -> Shaper:
    """Zero Vibration: two impulses half a damped period apart.

    Parameters
    ----------
    omega : float
        Mode frequency, rad/s.
    zeta : float
        Design damping ratio, in [0, 1).

    Returns
    -------
    Shaper
        Duration ``pi / omega_d`` s.

    Raises
    ------
    ValueError
        ``omega`` outside ``constants.OMEGA_RANGE`` or ``zeta`` outside [0, 1).
    """
    return zv_family(omega, zeta, 0, "zv")


def zvd(omega, zeta: float = 0.0) -> Shaper:
    """Zero Vibration and Derivative: three impulses over one damped period.

    Parameters
    ----------
    omega : float
        Mode frequency, rad/s.
    zeta : float
        Design damping ratio, in [0, 1).

    Returns
    -------
    Shaper
        Duration ``2 pi / omega_d`` s; zero residual and zero slope of the residual at omega.

    Raises
    ------
    ValueError
        ``omega`` outside ``constants.OMEGA_RANGE`` or ``zeta`` outside [0, 1).
    """
    return zv_family(omega, zeta, 1, "zvd")


def zvdd(omega, zeta: float = 0.0) -> Shaper:
    """ZVDD: four impulses over 1.5 damped periods (second derivative zero too).

    Parameters
    ----------
    omega : float
        Mode frequency, rad/s.
    zeta : float
        Design damping ratio, in [0, 1).

    Returns
    -------
    Shaper

    Raises
    ------
    ValueError
        ``omega`` outside ``constants.OMEGA_RANGE`` or ``zeta`` outside [0, 1).
    """
    return zv_family(omega, zeta, 2, "zvdd")


def zvddd(omega, zeta: float = 0.0) -> Shaper:
    """ZVDDD: five impulses over two damped periods (third derivative zero too).

    Parameters
    ----------
    omega : float
        Mode frequency, rad/s.
    zeta : float
        Design damping ratio, in [0, 1).

    Returns
    -------
    Shaper

    Raises
    ------
    ValueError
        ``omega`` outside ``constants.OMEGA_RANGE`` or ``zeta`` outside [0, 1).
    """
    return zv_family(omega, zeta, 3, "zvddd")


def mzv(omega, zeta: float = 0.0) -> Shaper:
    """Modified ZV: three impulses a sixth of a period apart, shorter than ZVD.

    Parameters
    ----------
    omega : float
        Mode frequency, rad/s.
    zeta : float
        Design damping ratio, in [0, 1).

    Returns
    -------
    Shaper
        Duration ``2 pi / (3 omega_d)`` s.

    Raises
    ------
    ValueError
        ``omega`` outside ``constants.OMEGA_RANGE`` or ``zeta`` outside [0, 1).
    """
    omega, zeta = _check(omega, zeta)
    K = _k(zeta, 0.75)
    a1 = 1 - 1 / np.sqrt(2)
    a = np.array([a1, (np.sqrt(2) - 1) * K, a1 * K * K])
    t = np.array([0.0, 0.375, 0.75]) * _damped_period(omega, zeta)
    return Shaper(t, a / a.sum(), ((omega, zeta),), "mzv")


def ei_undamped(omega, vtol: float = 0.05) -> Shaper:
    """Extra-Insensitive shaper, undamped closed form (Singhose et al. 1994).

    ``[(1+V)/4, (1-V)/2, (1+V)/4]`` at ``0, T/2, T``: residual V at the design frequency, zero
    at one frequency either side.

    Parameters
    ----------
    omega : float
        Mode frequency, rad/s.
    vtol : float
        Residual at the design frequency, a fraction.

    Returns
    -------
    Shaper
    """
    omega = check_omega("omega", omega)
    v = fraction("vtol", vtol)
    T = 2 * np.pi / omega
    return Shaper(np.array([0, T / 2, T]), np.array([(1 + v) / 4, (1 - v) / 2, (1 + v) / 4]),
                  ((omega, 0.0),), "ei")


def ei2_undamped(omega, vtol: float = 0.05) -> Shaper:
    """Two-hump EI shaper, undamped closed form (Singhose et al. 1994).

    Parameters
    ----------
    omega : float
        Mode frequency, rad/s.
    vtol : float
        Residual at the design frequency, a fraction.

    Returns
    -------
    Shaper
    """
    omega = check_omega("omega", omega)
    v = fraction("vtol", vtol)
    X = (v * v * (np.sqrt(1 - v * v) + 1)) ** (1 / 3)
    a1 = (3 * X * X + 2 * X + 3 * v * v) / (16 * X)
    T = 2 * np.pi / omega
    return Shaper(np.arange(4) * T / 2, np.array([a1, 0.5 - a1, 0.5 - a1, a1]),
                  ((omega, 0.0),), "ei2")


def ei3_undamped(omega, vtol: float = 0.05) -> Shaper:
    """Three-hump EI shaper, undamped closed form (Singhose et al. 1994).

    Parameters
    ----------
    omega : float
        Mode frequency, rad/s.
    vtol : float
        Residual at the design frequency, a fraction.

    Returns
    -------
    Shaper
    """
    omega = check_omega("omega", omega)
    v = fraction("vtol", vtol)
    a1 = (1 + 3 * v + 2 * np.sqrt(2 * v * (v + 1))) / 16
    a2 = (1 - v) / 4
    T = 2 * np.pi / omega
    return Shaper(np.arange(5) * T / 2, np.array([a1, a2, 1 - 2 * (a1 + a2), a2, a1]),
                  ((omega, 0.0),), "ei3")


def um_zv_undamped(omega) -> Shaper:
    """Unity-magnitude ZV (amplitudes 1, -1, 1 at 0, T/6, T/3), undamped.

    Parameters
    ----------
    omega : float
        rad/s.

    Returns
    -------
    Shaper
    """
    omega = check_omega("omega", omega)
    T = 2 * np.pi / omega
    return Shaper(np.array([0, T / 6, T / 3]), np.array([1.0, -1.0, 1.0]), ((omega, 0.0),),
                  "um-zv")
