"""One table of every single-mode shaper family, looked up by name.

Each entry is ``family(omega, zeta=0.0, vtol=0.05) -> Shaper`` (omega in rad/s). A new
family is one function and one line here.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from .._validate import damping, fraction, in_range, positive
from . import families, hump, smoothers
from .optimal import box_frequency_bands, robust_box, si
from .shaper import Shaper

__all__ = ["Family", "FALLBACK_FAMILY", "FAMILIES", "get_family", "design", "multimode",
           "design_for_crane", "single_mode_family"]


@dataclass(frozen=True)
class Family:
    """A shaper family of the registry, with the traits callers ask instead of its name.

    Parameters
    ----------
    name : str
    design : callable or None
        ``design(omega, zeta, vtol) -> Shaper`` for one mode (rad/s); None for a family
        that is designed for a whole crane over its uncertainty box only.
    summary : str
        One line for help texts.
    uses_vtol : bool
        Whether ``vtol`` means something to it.
    modes : {"all", "lowest"}
        Which of a crane's modes it is designed on: every one (convolved), or the lowest
        only (a smoother suppresses every frequency above its design frequency).
    design_box : callable, optional
        ``design_box(crane, spread, vtol, zeta) -> Shaper``: the family designed for every
        mode of a crane over the box of relative length errors ``spread``.
    design_band : callable, optional
        ``design_band(omega_lo, omega_hi, vtol, zeta) -> Shaper``: one mode known only to
        lie in a band of frequencies (rad/s).
    in_comparison : bool
        Whether the planner's comparison of shaped moves includes it by default.
    """
    name: str
    design: Callable[..., Shaper] | None
    summary: str
    uses_vtol: bool = False
    modes: str = "all"
    design_box: Callable[..., Shaper] | None = None
    design_band: Callable[..., Shaper] | None = None
    in_comparison: bool = False

    def __post_init__(self):
        if self.modes not in ("all", "lowest"):
            raise ValueError(f"Family.modes must be 'all' or 'lowest' (got {self.modes!r})")
        if self.design is None and self.design_box is None:
            raise ValueError(f"family {self.name!r} needs design or design_box")

    def shaped_count(self, n_modes: int) -> int:
        """How many of a crane's modes, lowest first, the family is designed on.

        Parameters
        ----------
        n_modes : int

        Returns
        -------
        int
        """
        return 1 if self.modes == "lowest" else n_modes

    @property
    def needs_box(self) -> bool:
        """True when the family has no single-mode form: it is designed over a box."""
        return self.design is None


def _closed(f):
    return lambda omega, zeta=0.0, vtol=0.05: f(omega, zeta)


def _hump(name):
    return lambda omega, zeta=0.0, vtol=0.05: hump.design(name, omega, zeta, vtol)


def _si_box(crane, spread=0.1, vtol=0.05, zeta=0.0):
    """One SI shaper per mode, each on that mode's band over the box, convolved."""
    shaper = Shaper.unit()
    for lo, hi in box_frequency_bands(crane, spread):
        shaper = shaper * si(float(lo), float(hi), vtol, zeta)
    return Shaper(shaper.times, shaper.amplitudes, shaper.modes, "si", shaper.factors)


def _robust(crane, spread=0.1, vtol=0.05, zeta=0.0):
    return robust_box(crane, spread, vtol, zeta)


#: The family a caller falls back to where it needs a single-mode form (rope following,
#: tables over rope length) and the configured family has none.
FALLBACK_FAMILY = "zvd"

FAMILIES: dict[str, Family] = {f.name: f for f in [
    Family("zv", _closed(families.zv), "zero vibration, 2 impulses, 0.5 period",
           in_comparison=True),
    Family("zvd", _closed(families.zvd), "zero vibration and derivative, 3 impulses, 1 period",
           in_comparison=True),
    Family("zvdd", _closed(families.zvdd), "ZVDD, 4 impulses, 1.5 periods"),
    Family("zvddd", _closed(families.zvddd), "ZVDDD, 5 impulses, 2 periods"),
    Family("mzv", _closed(families.mzv), "modified ZV, 3 impulses, 0.75 period"),
    Family("ei", _hump("ei"), "extra-insensitive, 3 impulses, 1 period", True, in_comparison=True),
    Family("ei2", _hump("ei2"), "two-hump EI, 4 impulses, 1.5 periods", True),
    Family("ei3", _hump("ei3"), "three-hump EI, 5 impulses, 2 periods", True),
    Family("um-zv", _hump("um-zv"), "unity-magnitude ZV (negative impulse), 1/3 period"),
    Family("uniform-smoother", _closed(smoothers.uniform_smoother),
           "moving average over 1 period: zero at every multiple of omega, low-pass",
           modes="lowest"),
    Family("triangle-smoother", _closed(smoothers.triangle_smoother),
           "two moving averages in series, 2 periods: double zeros, steeper low-pass",
           modes="lowest", in_comparison=True),
    Family("si", None, "specified insensitivity: under vtol over each mode's band (linear "
           "programme)", True, design_box=_si_box, design_band=si),
    Family("robust", None, "shortest non-negative shaper under vtol over the whole box, every "
           "mode at once (linear programme)", True, design_box=_robust, in_comparison=True),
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
    if isinstance(name, Family):
        return name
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
    fam = get_family(name)
    if fam.needs_box:
        raise ValueError(f"shaper family {fam.name!r} is designed over an uncertainty box for a "
                         "whole crane (design_for_crane), not for one frequency")
    return fam.design(omega, zeta, vtol)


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
    if isinstance(family, (str, Family)):
        fam = get_family(family)
        if fam.needs_box:
            raise ValueError(f"shaper family {fam.name!r} has no single-mode form to convolve; "
                             "use design_for_crane")
        design_one, family = fam.design, fam.name
    else:
        design_one = family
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


def design_for_crane(family, crane, zeta: float = 0.0, vtol: float = 0.05, spread=0.1,
                     factors=None, prune_tol: float | None = 1e-3) -> Shaper:
    """A family designed for a crane, on the modes its traits say.

    Parameters
    ----------
    family : str or Family
        A registered family.
    crane : Crane
        One crane (its natural frequencies, and its box for a family that needs one).
    zeta : float
        Design damping ratio, in [0, 1).
    vtol : float
        Residual tolerance where the family uses one, a fraction.
    spread : float or (float, float)
        Relative half-widths of the rope and payload length box, for a family that needs a
        box.
    factors : array_like, shape (n_modes,), optional
        Measured over model frequency per mode (a crane file's ``[correction]``).
    prune_tol : float or None
        Multi-mode pruning threshold (see :func:`multimode`).

    Returns
    -------
    Shaper

    Raises
    ------
    ValueError
        An unknown family, a parameter out of range, or ``factors`` of the wrong length.
    """
    fam = get_family(family)
    zeta, vtol = damping("zeta", zeta), fraction("vtol", vtol)  # checked for every family
    if fam.needs_box:
        return fam.design_box(crane, spread, vtol, zeta)
    omegas = np.atleast_1d(np.asarray(crane.natural_frequencies(), float))
    if factors is not None:
        f = np.atleast_1d(positive("factors", factors))
        if f.shape != omegas.shape:
            raise ValueError(f"factors must hold one value per mode ({omegas.size}), got {f.size}")
        omegas = omegas * f
    return multimode(fam, omegas[:fam.shaped_count(omegas.size)], zeta, vtol, prune_tol=prune_tol)


def single_mode_family(family) -> Family:
    """The family itself where it has a single-mode form, else :data:`FALLBACK_FAMILY`.

    Parameters
    ----------
    family : str or Family

    Returns
    -------
    Family
    """
    fam = get_family(family)
    return get_family(FALLBACK_FAMILY) if fam.needs_box else fam
