"""``[log]``: how ``antisway identify`` reads this crane's logs."""
from __future__ import annotations

from dataclasses import dataclass

from ...identify.logs import TIME_UNITS
from .checks import ConfigError, number

__all__ = ["LogSection"]


@dataclass(frozen=True)
class LogSection:
    """``[log]``.

    Parameters
    ----------
    time, angle : str, optional
        The time and angle columns' names (both or neither; None: found by name).
    trolley : str, optional
        The trolley position or speed column (None: found by name).
    time_unit : {"s", "ms", "us"}, optional
        None: from the column's name, else the sample spacing.
    band_hz : (float, float), optional
        Frequencies searched, Hz.
    max_modes : int
        Most modes tried when their number is chosen by evidence.
    """

    time: str | None = None
    angle: str | None = None
    trolley: str | None = None
    time_unit: str | None = None
    band_hz: tuple | None = None  # (low, high) Hz
    max_modes: int = 3

    @classmethod
    def read(cls, table: dict) -> "LogSection":
        """The section from its TOML table (its keys already checked).

        Raises
        ------
        ConfigError
            A column name that is not a non-empty string, one of time and angle alone, an
            unknown time unit, a band that is not ``[LO, HI]`` Hz, or ``max_modes`` outside
            [1, 4].
        """
        out = {}
        for key in ("time", "angle", "trolley"):
            if key in table:
                if not isinstance(table[key], str) or not table[key]:
                    raise ConfigError(f"log.{key} must be a column name (got {table[key]!r})")
                out[key] = table[key]
        if ("time" in table) != ("angle" in table):
            raise ConfigError("log.time and log.angle name the columns together: give both")
        if "time_unit" in table:
            if table["time_unit"] not in TIME_UNITS:
                raise ConfigError(f"log.time_unit must be 's', 'ms' or 'us' "
                                  f"(got {table['time_unit']!r})")
            out["time_unit"] = table["time_unit"]
        if "band_hz" in table:
            b = table["band_hz"]
            if not (isinstance(b, list) and len(b) == 2):
                raise ConfigError(f"log.band_hz must be [LO, HI] in Hz (got {b!r})")
            lo = number("log.band_hz[0]", b[0], 0, 1e3, lo_open=False)
            hi = number("log.band_hz[1]", b[1], 0, 1e3)
            if hi <= lo:
                raise ConfigError(f"log.band_hz must have LO < HI (got {b!r})")
            out["band_hz"] = (lo, hi)
        if "max_modes" in table:
            m = table["max_modes"]
            if isinstance(m, bool) or not isinstance(m, int) or not 1 <= m <= 4:
                raise ConfigError(f"log.max_modes must be an integer in [1, 4] (got {m!r})")
            out["max_modes"] = m
        return cls(**out)
