"""``[crane]``: the rope's range, gravity and the crane's name."""
from __future__ import annotations

from dataclasses import dataclass

from ...constants import LENGTH_RANGE, STANDARD_GRAVITY
from .checks import ConfigError, no_unknown, number

__all__ = ["CraneSection", "GRAVITY_RANGE"]

#: Gravity, m/s^2.
GRAVITY_RANGE = (0.1, 100.0)


@dataclass(frozen=True)
class CraneSection:
    """``[crane]``.

    Parameters
    ----------
    rope_min, rope_max : float
        The hoisting range, m (``rope_length = {min, max}``; equal for one ``rope_length``).
    g : float
        Gravity, m/s^2.
    name : str
    """

    rope_min: float  # m
    rope_max: float  # m
    g: float = STANDARD_GRAVITY  # m/s^2
    name: str = ""

    KEYS = ("rope_length", "g", "name")

    @classmethod
    def read(cls, table: dict) -> "CraneSection":
        """The section from its TOML table.

        Raises
        ------
        ConfigError
            ``rope_length`` missing, a number out of range, a name that is not a string.
        """
        if "rope_length" not in table:
            raise ConfigError("crane.rope_length is required (a number in m, or {min, max})")
        rope = table["rope_length"]
        if isinstance(rope, dict):
            no_unknown("crane.rope_length", rope, ("min", "max"))
            if "min" not in rope or "max" not in rope:
                raise ConfigError("crane.rope_length as a table needs both min and max (m)")
            lo = number("crane.rope_length.min", rope["min"], *LENGTH_RANGE, lo_open=False,
                        unit="m")
            hi = number("crane.rope_length.max", rope["max"], *LENGTH_RANGE, lo_open=False,
                        unit="m")
            if hi < lo:
                raise ConfigError(f"crane.rope_length.max must be >= min (got min {lo!r}, "
                                  f"max {hi!r})")
        else:
            lo = hi = number("crane.rope_length", rope, *LENGTH_RANGE, lo_open=False, unit="m")
        g = number("crane.g", table.get("g", cls.g), *GRAVITY_RANGE, lo_open=False,
                   unit="m/s^2")
        name = table.get("name", cls.name)
        if not isinstance(name, str):
            raise ConfigError(f"crane.name must be a string (got {name!r})")
        return cls(lo, hi, g, name)

    @property
    def hoisting(self) -> bool:
        """Whether the rope changes length (a range, not one length)."""
        return self.rope_max > self.rope_min

    @property
    def rope_nominal(self) -> float:
        """Mid hoisting range (or the single rope length), m."""
        return 0.5 * (self.rope_min + self.rope_max)
