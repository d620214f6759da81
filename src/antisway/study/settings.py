"""Every choice the study makes, in one place (the paper's own numbers are in :mod:`.paper`)."""
from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np

from .._validate import fraction, positive
from ..simulation.simulate import MODELS
from .methods import METHODS
from .paper import BOUNDARY_THRESHOLD_DEG, CONDITIONS, DESIGN_ZETA, Condition  # noqa: F401

__all__ = ["StudyConfig"]


@dataclass(frozen=True)
class StudyConfig:
    """The study's settings. Every field is printed in the report."""

    rope_min: float = 1.0
    rope_max: float = 35.0
    payload_min: float = 0.5
    payload_max: float = 20.0
    grid_step: float = 0.5
    threshold_deg: float = BOUNDARY_THRESHOLD_DEG
    accel_fraction: float = 0.2  # trapezoid ramp time / move time (the paper does not say)
    design_zetas: tuple = (DESIGN_ZETA, 0.0)  # the paper's setting, and a realistic one
    vtol: float = 0.05
    prune_tol: float = 1e-3
    box_spread: float = 0.1  # for the robust design
    residual_window: float = 30.0  # s after the shaped command ends
    settle_deg: float = 0.5
    dt: float = 0.01
    runs: int = 50
    spread: float = 0.1  # Monte Carlo: uniform +- spread on l and lp
    seed: int = 2026
    plant: str = "nonlinear"
    conditions: tuple = field(default=CONDITIONS)
    methods: tuple | None = None  # None: every method of the registry

    def method_names(self) -> list:
        names = list(METHODS) if self.methods is None else list(self.methods)
        for n in names:
            if n not in METHODS:
                raise ValueError(f"method must be one of {', '.join(METHODS)} (got {n!r})")
        if "original" not in names:
            names.insert(0, "original")  # the baseline every suppression rate needs
        return names

    def __post_init__(self):
        positive("grid step", self.grid_step, allow_array=False)
        positive("threshold_deg", self.threshold_deg, allow_array=False)
        a = fraction("accel_fraction", self.accel_fraction)
        if a > 0.5:
            raise ValueError(f"accel_fraction must lie in (0, 0.5] (got {a!r})")
        if not (isinstance(self.runs, (int, np.integer)) and self.runs >= 1):
            raise ValueError(f"runs must be an integer >= 1 (got {self.runs!r})")
        fraction("spread", self.spread)
        if self.plant not in MODELS:
            raise ValueError(f"plant must be 'linear' or 'nonlinear' (got {self.plant!r})")

    def describe(self) -> dict:
        d = asdict(self)
        d["conditions"] = [asdict(c) for c in self.conditions]
        return d
