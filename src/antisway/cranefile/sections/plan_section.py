"""``[plan]``: the planner's tolerance, blocks, jerk limit and box axes."""
from __future__ import annotations

from dataclasses import dataclass

from .checks import JERK_RANGE, MIN_TOLERANCE_DEG, number

__all__ = ["PlanSection", "PLAN_RANGES"]

#: The numbers of ``[plan]``: (low, high, low end open, high end open, unit).
PLAN_RANGES = {"tolerance_deg": (MIN_TOLERANCE_DEG, 10.0, False, True, "deg"),
               "block_time": (1e-4, 10.0, False, True, "s"),
               "jerk_max": (*JERK_RANGE, False, False, "m/s^3"),
               "max_duration": (0.0, 1e4, True, False, "s"),
               "mass_spread": (0.0, 0.5, False, True, ""), "zeta_max": (0.0, 0.3, False, False, ""),
               "max_swing_deg": (0.0, 45.0, True, True, "deg")}


@dataclass(frozen=True)
class PlanSection:
    """``[plan]``.

    Parameters
    ----------
    tolerance_deg : float
        Residual swing allowed after the move, deg.
    block_time : float
        Length of a block of constant acceleration (or jerk), s.
    jerk_max : float, optional
        Jerk limit, m/s^3 (None: none).
    max_duration : float, optional
        Longest move searched, s (None: the planner's own bound).
    mass_spread : float
        Relative half-width of the box's payload-mass axis.
    zeta_max : float
        Largest damping ratio of the box's damping axis.
    max_swing_deg : float, optional
        Largest payload angle during the move, deg (None: not bounded); on a fixed rope,
        without a jerk limit.
    """

    tolerance_deg: float = 0.1  # deg
    block_time: float = 0.1  # s
    jerk_max: float | None = None  # m/s^3, None: no limit
    max_duration: float | None = None  # s, None: the planner's own bound
    mass_spread: float = 0.0
    zeta_max: float = 0.0
    max_swing_deg: float | None = None  # deg, None: not bounded

    @classmethod
    def read(cls, table: dict) -> "PlanSection":
        """The section from its TOML table (its keys already checked).

        Raises
        ------
        ConfigError
            A number out of :data:`PLAN_RANGES`.
        """
        out = {}
        for key, value in table.items():
            lo, hi, lo_open, hi_open, unit = PLAN_RANGES[key]
            out[key] = number(f"plan.{key}", value, lo, hi, lo_open=lo_open, hi_open=hi_open,
                              unit=unit)
        return cls(**out)
