"""The control methods compared in the study: one registry, looked up by name.

Each method designs a shaper from the *nominal* crane (the Monte Carlo perturbs only
the plant). ``factors`` are the calibrated (low, high) frequency factors.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..shapers import Shaper, design, multimode, robust_box
from . import paper

__all__ = ["Method", "METHODS", "PAPER_METHODS", "design_all"]


@dataclass(frozen=True)
class Method:
    name: str
    label: str
    in_paper: bool
    design: Callable  # (crane, zeta, vtol, factors, settings) -> Shaper
    summary: str


def _pendulum(crane):
    return float(np.sqrt(crane.g / crane.rope_length))


def _com_pendulum(crane):
    return float(np.sqrt(crane.g / (crane.rope_length + 0.5 * crane.payload_length)))


def _corrected(crane, factors):
    return np.asarray(crane.natural_frequencies()) * np.asarray(factors)


METHODS: dict[str, Method] = {m.name: m for m in [
    Method("original", "Original", True, lambda c, z, v, f, s: Shaper.unit(),
           "unshaped trapezoidal velocity"),
    Method("zvd", "ZVD", True, lambda c, z, v, f, s: design("zvd", _pendulum(c), z),
           "ZVD on the single pendulum, omega = sqrt(g/l)"),
    Method("dual-zvd", "Dual-ZVD", True,
           lambda c, z, v, f, s: multimode("zvd", c.natural_frequencies(), z, prune_tol=s.prune_tol),
           "ZVD on both double-pendulum modes, convolved and pruned"),
    Method("corrected-dual-zvd", "Corrected-Dual-ZVD", True,
           lambda c, z, v, f, s: multimode("zvd", _corrected(c, f), z, prune_tol=s.prune_tol),
           "Dual-ZVD on the frequencies scaled by our calibrated mean factors"),
    Method("corrected-dual-zvd-paper", "Corrected-Dual-ZVD (paper's factors)", False,
           lambda c, z, v, f, s: multimode("zvd", _corrected(c, paper.frequency_factors()), z,
                                           prune_tol=s.prune_tol),
           "Dual-ZVD on the frequencies scaled by the paper's published a1 = "
           f"{paper.CALIBRATION_MEANS['a1']:g}, a2 = {paper.CALIBRATION_MEANS['a2']:g}"),
    Method("zvd-com", "ZVD (centre of mass)", False,
           lambda c, z, v, f, s: design("zvd", _com_pendulum(c), z),
           "ZVD on a point mass at the payload's centre, length l + lp/2"),
    Method("zvdd", "ZVDD", False, lambda c, z, v, f, s: design("zvdd", _pendulum(c), z),
           "ZVDD on the single pendulum (more robust, longer)"),
    Method("ei", "EI", False, lambda c, z, v, f, s: design("ei", _pendulum(c), z, v),
           "EI (vtol 5 %) on the single pendulum"),
    Method("dual-ei", "Dual-EI", False,
           lambda c, z, v, f, s: multimode("ei", c.natural_frequencies(), z, v, prune_tol=s.prune_tol),
           "EI (vtol 5 %) on both modes"),
    Method("robust", "Robust box", False,
           lambda c, z, v, f, s: robust_box(c, s.box_spread, v, z),
           "shortest non-negative shaper keeping both modes <= 5 % over +-10 % in l and lp"),
]}

PAPER_METHODS = tuple(n for n, m in METHODS.items() if m.in_paper)


def design_all(crane, zetas, vtol, factors, settings, names=None) -> dict:
    """Shapers for every (method, zeta): ``{(name, zeta): Shaper}``."""
    names = list(METHODS) if names is None else names
    return {(n, z): METHODS[n].design(crane, z, vtol, factors, settings) for n in names
            for z in zetas}
