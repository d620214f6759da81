"""Every number the paper publishes that the study uses or compares against, typed once.

Chen et al., "Model-Correction-Based Feedforward Anti-Sway Control for Bridge Cranes with
Rigid Vertical Slender Payloads", Appl. Sci. 2026, 16(8), 3888. The paper's mode names
are kept: its omega1 (and a1, phi1) belong to the *higher* mode. Nothing here is used as a
target; the report prints these beside the study's own results.
"""
from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Condition", "CONDITIONS", "EXCLUDED_CONDITIONS", "KEPT_CONDITIONS",
           "BOUNDARY_THRESHOLD_DEG", "VALID_COUNT", "BOUNDARY_CONSTANTS", "CALIBRATION_MEANS",
           "TABLE3", "MEAN_SUPPRESSION", "DESIGN_ZETA", "frequency_factors", "FIG7_CONFIGURATION"]


@dataclass(frozen=True)
class Condition:
    """One operating condition of the paper's Table 2.

    Attributes
    ----------
    number : int
        The paper's condition number, 1-8.
    rope, payload : float
        Rope length and rod length, m.
    distance : float
        Travel, m.
    move_time : float
        Unshaped move time, s.
    """

    number: int
    rope: float
    payload: float
    distance: float
    move_time: float

    @property
    def speed(self) -> float:
        """Mean travel speed, m/s."""
        return self.distance / self.move_time


#: Table 2: the eight operating conditions.
CONDITIONS = (
    Condition(1, 3.0, 3.0, 2.0, 3.0), Condition(2, 3.0, 3.0, 2.0, 6.0),
    Condition(3, 3.0, 3.0, 9.0, 3.0), Condition(4, 3.0, 3.0, 9.0, 6.0),
    Condition(5, 10.0, 3.0, 2.0, 3.0), Condition(6, 10.0, 3.0, 2.0, 6.0),
    Condition(7, 10.0, 3.0, 9.0, 3.0), Condition(8, 10.0, 3.0, 9.0, 6.0),
)
#: The condition the paper leaves out of its averages (negligible swing).
EXCLUDED_CONDITIONS = (6,)
#: Number of kept conditions in the paper's averages.
KEPT_CONDITIONS = len(CONDITIONS) - len(EXCLUDED_CONDITIONS)

#: Sec. 2.3: a configuration is valid while its peak swing angle stays within this, deg.
BOUNDARY_THRESHOLD_DEG = 10.0
#: Sec. 2.3: valid configurations on the 0.5 m grid, and the fitted boundary constants.
VALID_COUNT = 2657
BOUNDARY_CONSTANTS = {"c0": 6620.9, "c1": 6598.1, "tau1": 0.25223, "c2": 33.5, "tau2": 2.8609}

#: Sec. 3: mean correction parameters (its names) and the mean RMSE improvement, %.
CALIBRATION_MEANS = {"a1": 1.1309, "a2": 0.9581, "phi1": 2.0036, "phi2": 1.2691, "b0": 0.0,
                     "b1": 0.5081, "b2": 0.0, "rmse_improvement_pct": 51.6}

#: Table 3: maximum residual theta3 (deg) per condition and method (None: not published).
TABLE3 = {
    1: {"original": 14.5438, "zvd": 4.0899, "dual-zvd": 3.0360, "corrected-dual-zvd": 3.0627},
    2: {"original": 4.2097, "zvd": 4.1074, "dual-zvd": 3.8964, "corrected-dual-zvd": 3.8999},
    3: {"original": 62.1822, "zvd": 8.3396, "dual-zvd": 0.7546, "corrected-dual-zvd": 0.6995},
    4: {"original": 15.6962, "zvd": 5.3220, "dual-zvd": 4.1658, "corrected-dual-zvd": 4.1783},
    5: {"original": 10.5644, "zvd": 4.9112, "dual-zvd": 4.7702, "corrected-dual-zvd": 4.7529},
    6: {"original": 1.8775, "zvd": 4.9865, "dual-zvd": 4.6744, "corrected-dual-zvd": 4.6951},
    7: {"original": 37.8749, "zvd": 4.8079, "dual-zvd": 4.5444, "corrected-dual-zvd": 4.4145},
    8: {"original": 18.0424, "zvd": 5.1832, "dual-zvd": 3.7827, "corrected-dual-zvd": None},
}
#: Average suppression over the kept conditions, %.
MEAN_SUPPRESSION = {"zvd": 62.7, "dual-zvd": 68.6, "corrected-dual-zvd": 68.9}
#: The design damping the paper's shapers use.
DESIGN_ZETA = 0.2


def frequency_factors() -> tuple[float, float]:
    """The published mean frequency factors as (low mode, high mode) = (a2, a1)."""
    return CALIBRATION_MEANS["a2"], CALIBRATION_MEANS["a1"]

#: Fig. 7: the (rope, payload) configuration, m, whose correction the paper plots.
FIG7_CONFIGURATION = (31.5, 19.0)
