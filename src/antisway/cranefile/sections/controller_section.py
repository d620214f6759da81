"""``[controller]``: the controller's cycle and the shaper tables it holds."""
from __future__ import annotations

from dataclasses import dataclass

from ...constants import TABLE_POINTS
from .checks import ConfigError, number, whole

__all__ = ["ControllerSection", "SAMPLE_TIME_RANGE"]

#: Controller cycles, s.
SAMPLE_TIME_RANGE = (1e-4, 1.0)


@dataclass(frozen=True)
class ControllerSection:
    """``[controller]``.

    Parameters
    ----------
    sample_time : float or None
        The controller's cycle, s (None only in a file read without a controller).
    table_points : int
        Rope lengths the shapers are tabulated at over the hoisting range.
    """

    sample_time: float | None = None  # s
    table_points: int = TABLE_POINTS

    KEYS = ("sample_time", "table_points")

    @classmethod
    def read(cls, table: dict, required: bool = True) -> "ControllerSection":
        """The section from its TOML table.

        Parameters
        ----------
        table : dict
        required : bool
            False accepts a file without the section (its ``sample_time`` None).

        Raises
        ------
        ConfigError
            ``sample_time`` missing where required, or a value out of its range.
        """
        if "sample_time" not in table and (required or table):
            raise ConfigError("controller.sample_time is required (s)")
        dt = None if "sample_time" not in table else number(
            "controller.sample_time", table["sample_time"], *SAMPLE_TIME_RANGE, lo_open=False,
            unit="s")
        return cls(dt, whole("controller.table_points", table.get("table_points", TABLE_POINTS),
                             2, 64))
