"""One table of every single-mode shaper family, looked up by name.

Each entry is ``family(omega, zeta=0.0, vtol=0.05) -> Shaper`` (omega in rad/s). A new
family is one function and one line here.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from .._validate import in_range, positive
from . import families, hump, smoothers
from .shaper import Shaper


@dataclass(frozen=True)
class Family:
    """A shaper family of the registry.

    Parameters
    ----------
    name : str
    design : callable
        ``design(omega, zeta, vtol) -> Shaper``.
    summary : str
        One line for help texts.
    uses_vtol : bool
        Whether ``vtol`` means something to it.
    """
    name: str
    design: Callable[..., Shaper]
    summary: str
    uses_vtol: bool = False


def _closed(f):
    return lambda omega, zeta=0.0, vtol=0.05: f(omega, zeta)


def _hump(name):
    return lambda omega, zeta=0.0, vtol=0.05: hump.design(name, omega, zeta, vtol)


FAMILIES: dict[str, Family] = {f.name: f for f in [
    Family("zv", _closed(families.zv), "zero vibration, 2 impulses, 0.5 period"),
    Family("zvd", _closed(families.zvd), "zero vibration and derivative, 3 impulses, 1 period"),
    Family("zvdd", _closed(families.zvdd), "ZVDD, 4 impulses, 1.5 periods"),
    Family("zvddd", _closed(families.zvddd), "ZVDDD, 5 impulses, 2 periods"),
    Family("mzv", _closed(families.mzv), "modified ZV, 3 impulses, 0.75 period"),
    Family("ei", _hump("ei"), "extra-insensitive, 3 impulses, 1 period", True),
    Family("ei2", _hump("ei2"), "two-hump EI, 4 impulses, 1.5 periods", True),
    Family("ei3", _hump("ei3"), "three-hump EI, 5 impulses, 2 periods", True),
    Family("um-zv", _hump("um-zv"), "unity-magnitude ZV (negative impulse), 1/3 period"),
    Family("uniform-smoother", _closed(smoothers.uniform_smoother),
           "moving average over 1 period: zero at every multiple of omega, low-pass"),
    Family("triangle-smoother", _closed(smoothers.triangle_smoother),
           "two moving averages in series, 2 periods: double zeros, steeper low-pass"),
]}


def get_family(name: str) -> Family:
    """The registry entry of a shaper family.

    Parameters
    ----------
    name : str
        Family name, case-insensitive, ``_`` or ``-``.

    Returns
    -------
    Family

    Raises
    ------
    ValueError
        Not a registered family (the message lists them).
    """
    key = str(name).lower().replace("_", "-")
    if key not in FAMILIES:
        raise ValueError(f"shaper family must be one of {', '.join(FAMILIES)} (got {name!r})")
    return FAMILIES[key]


def design(name: str, omega, zeta: float = 0.0, vtol: float = 0.05) -> Shaper:
    """Design one single-mode shaper of a registered family.

    Parameters
    ----------
    name : str
        Family name (``antisway.shapers.FAMILIES``: zv, zvd, zvdd, zvddd, mzv, ei, ei2, ei3,
        um-zv); case-insensitive, ``_`` or ``-``.
    omega : float
        Mode frequency, rad/s, within ``constants.OMEGA_RANGE``.
    zeta : float
        Design damping ratio, in [0, 1).
    vtol : float
        Residual tolerance of the insensitive families (ei, ei2, ei3), a fraction.

    Returns
    -------
    Shaper

    Raises
    ------
    ValueError
        Unknown family, or a parameter out of its range.
    """
    return get_family(name).design(omega, zeta, vtol)


def multimode(family, omegas, zeta: float = 0.0, vtol: float = 0.05,
              prune_tol: float | None = 1e-3) -> Shaper:
    """Convolution of one single-mode shaper per frequency, pruned and renormalised.

    The paper's Dual-ZVD is ``multimode("zvd", crane.natural_frequencies(), 0.2)``.

    Parameters
    ----------
    family : str or callable
        A registry name, or ``f(omega, zeta, vtol) -> Shaper``.
    omegas : float or array_like, shape (n_modes,)
        Mode frequencies, rad/s.
    zeta : float
        Design damping ratio of every mode, in [0, 1).
    vtol : float
        Residual tolerance of the insensitive families, a fraction.
    prune_tol : float or None
        Impulses with ``|amplitude|`` below this are dropped and the rest renormalised (the
        paper's Dual-ZVD rule), in (0, 1); ``None`` or 0 keeps them all (and keeps the
        exact product, see :func:`antisway.shapers.discretize`).

    Returns
    -------
    Shaper
        Impulses sorted in time; ``factors`` holds the single-mode shapers when unpruned.

    Raises
    ------
    ValueError
        A frequency, damping or tolerance out of range, or ``omegas`` not 1-D.
    """
    design_one = get_family(family).design if isinstance(family, str) else family
    w = np.atleast_1d(positive("omegas", omegas))
    if w.ndim != 1:
        raise ValueError(f"omegas must be a number or a 1-D array (got shape {w.shape})")
    shaper = Shaper.unit()
    for omega in w:
        shaper = shaper * design_one(float(omega), zeta, vtol)
    name = f"multi-{family}" if isinstance(family, str) else "multimode"
    shaper = Shaper(shaper.times, shaper.amplitudes, shaper.modes, name, shaper.factors)
    if prune_tol is None or (np.ndim(prune_tol) == 0 and prune_tol == 0):
        return shaper

    return shaper.prune(in_range("prune_tol", prune_tol, 0.0, 1.0, lo_open=True))
