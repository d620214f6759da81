"""Every choice the study makes, in one place, and the paper's published numbers."""
from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np


@dataclass(frozen=True)
class Condition:
    """One operating condition of the paper's Table 2 (lengths m, distance m, time s)."""

    number: int
    rope: float
    payload: float
    distance: float
    move_time: float

    @property
    def speed(self) -> float:
        return self.distance / self.move_time


#: The paper's Table 2.
CONDITIONS = (
    Condition(1, 3.0, 3.0, 2.0, 3.0), Condition(2, 3.0, 3.0, 2.0, 6.0),
    Condition(3, 3.0, 3.0, 9.0, 3.0), Condition(4, 3.0, 3.0, 9.0, 6.0),
    Condition(5, 10.0, 3.0, 2.0, 3.0), Condition(6, 10.0, 3.0, 2.0, 6.0),
    Condition(7, 10.0, 3.0, 9.0, 3.0), Condition(8, 10.0, 3.0, 9.0, 6.0),
)
#: Condition the paper leaves out of its averages (negligible swing).
PAPER_EXCLUDED = (6,)

#: The paper's Table 3: maximum residual theta3 (deg) per condition and method.
PAPER_TABLE3 = {
    1: {"original": 14.5438, "zvd": 4.0899, "dual-zvd": 3.0360, "corrected-dual-zvd": 3.0627},
    2: {"original": 4.2097, "zvd": 4.1074, "dual-zvd": 3.8964, "corrected-dual-zvd": 3.8999},
    3: {"original": 62.1822, "zvd": 8.3396, "dual-zvd": 0.7546, "corrected-dual-zvd": 0.6995},
    4: {"original": 15.6962, "zvd": 5.3220, "dual-zvd": 4.1658, "corrected-dual-zvd": 4.1783},
    5: {"original": 10.5644, "zvd": 4.9112, "dual-zvd": 4.7702, "corrected-dual-zvd": 4.7529},
    6: {"original": 1.8775, "zvd": 4.9865, "dual-zvd": 4.6744, "corrected-dual-zvd": 4.6951},
    7: {"original": 37.8749, "zvd": 4.8079, "dual-zvd": 4.5444, "corrected-dual-zvd": 4.4145},
    8: {"original": 18.0424, "zvd": 5.1832, "dual-zvd": 3.7827, "corrected-dual-zvd": None},
}
#: The paper's average suppression over its seven kept conditions, %.
PAPER_MEAN_SUPPRESSION = {"zvd": 62.7, "dual-zvd": 68.6, "corrected-dual-zvd": 68.9}


@dataclass(frozen=True)
class StudyConfig:
    """The study's settings. Every field is printed in the report."""

    rope_min: float = 1.0
    rope_max: float = 35.0
    payload_min: float = 0.5
    payload_max: float = 20.0
    grid_step: float = 0.5
    threshold_deg: float = 10.0
    accel_fraction: float = 0.2  # trapezoid ramp time / move time (the paper does not say)
    design_zetas: tuple = (0.2, 0.0)  # the paper's setting, and a realistic one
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
        from .methods import METHODS

        names = list(METHODS) if self.methods is None else list(self.methods)
        for n in names:
            if n not in METHODS:
                raise ValueError(f"method must be one of {', '.join(METHODS)} (got {n!r})")
        if "original" not in names:
            names.insert(0, "original")  # the baseline every suppression rate needs
        return names

    def __post_init__(self):
        from .._validate import fraction, positive

        positive("grid step", self.grid_step, allow_array=False)
        positive("threshold_deg", self.threshold_deg, allow_array=False)
        a = fraction("accel_fraction", self.accel_fraction)
        if a > 0.5:
            raise ValueError(f"accel_fraction must lie in (0, 0.5] (got {a!r})")
        if not (isinstance(self.runs, (int, np.integer)) and self.runs >= 1):
            raise ValueError(f"runs must be an integer >= 1 (got {self.runs!r})")
        fraction("spread", self.spread)
        if self.plant not in ("linear", "nonlinear"):
            raise ValueError(f"plant must be 'linear' or 'nonlinear' (got {self.plant!r})")

    def describe(self) -> dict:
        d = asdict(self)
        d["conditions"] = [asdict(c) for c in self.conditions]
        return d
