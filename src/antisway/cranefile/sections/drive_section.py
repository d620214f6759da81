"""``[drive]``: the trolley's (and bridge's, and hoist's) limits, the reference move, the
speed loop's lag and the jerk limit."""
from __future__ import annotations

from dataclasses import dataclass

from ...constants import MAX_LAG
from .checks import (JERK_RANGE, MAX_LENGTH, MAX_TRAVEL, ConfigError, accel, number, speed)
from .crane_section import CraneSection

__all__ = ["DriveSection"]


@dataclass(frozen=True)
class DriveSection:
    """``[drive]``.

    Parameters
    ----------
    v_max, a_max : float
        The trolley's speed and acceleration limits, m/s, m/s^2.
    travel : float
        The reference move, m (``travel``, or ``travel_x`` in a two-axis file; by default
        ``2 v_max^2 / a_max``).
    travel_y : float, optional
        The reference move's second axis, m (None: one axis).
    v_max_y, a_max_y : float, optional
        The bridge's limits, m/s, m/s^2 (with ``travel_y``; by default those of x).
    hoist_speed, hoist_accel : float, optional
        The hoist's limits, m/s, m/s^2.
    hoist_during_move : bool
        Whether the rope changes length while the reference move travels.
    hoist_start_length, hoist_end_length : float, optional
        The rope's lengths at the move's start and end, m (with ``hoist_during_move``; by
        default from the longest rope to the shortest).
    lag : float
        The speed loop's first-order lag, s.
    jerk_max : float, optional
        The drive's jerk limit, m/s^3: held by the drive's controller, and the planner's
        where ``[plan]`` gives none.
    """

    v_max: float  # m/s
    a_max: float  # m/s^2
    travel: float  # m
    travel_y: float | None = None  # m
    v_max_y: float | None = None  # m/s
    a_max_y: float | None = None  # m/s^2
    hoist_speed: float | None = None  # m/s
    hoist_accel: float | None = None  # m/s^2
    hoist_during_move: bool = False
    hoist_start_length: float | None = None  # m
    hoist_end_length: float | None = None  # m
    lag: float = 0.0  # s
    jerk_max: float | None = None  # m/s^3

    KEYS = ("v_max", "a_max", "travel", "hoist_speed", "hoist_accel", "travel_x", "travel_y",
            "v_max_y", "a_max_y", "hoist_during_move", "hoist_start_length", "hoist_end_length",
            "lag", "jerk_max")

    @classmethod
    def read(cls, table: dict, crane: CraneSection) -> "DriveSection":
        """The section from its TOML table; the hoisted lengths within ``crane``'s range.

        Raises
        ------
        ConfigError
            A limit missing or out of range, both ``travel`` and ``travel_x``, a bridge
            limit without ``travel_y``, or a hoist during the move without the hoist's limits.
        """
        for key in ("v_max", "a_max"):
            if key not in table:
                raise ConfigError(f"drive.{key} is required "
                                  f"({'m/s' if key == 'v_max' else 'm/s^2'})")
        v_max = speed("drive.v_max", table["v_max"])
        a_max = accel("drive.a_max", table["a_max"])
        if "travel" in table and "travel_x" in table:
            raise ConfigError("drive.travel and drive.travel_x are the same move: give one of them")
        key = cls.travel_key(table)
        travel = number(f"drive.{key}", table.get(key, 2 * v_max * v_max / a_max), 0,
                        MAX_TRAVEL, unit="m")
        travel_y = number("drive.travel_y", table["travel_y"], 0, MAX_TRAVEL, unit="m") \
            if "travel_y" in table else None
        for key in ("v_max_y", "a_max_y"):
            if key in table and travel_y is None:
                raise ConfigError(f"drive.{key} needs drive.travel_y (the move's second axis)")
        hoist_speed = speed("drive.hoist_speed", table["hoist_speed"]) \
            if "hoist_speed" in table else None
        hoist_accel = accel("drive.hoist_accel", table["hoist_accel"]) \
            if "hoist_accel" in table else None
        jerk = table.get("jerk_max")
        return cls(
            v_max, a_max, travel, travel_y,
            speed("drive.v_max_y", table.get("v_max_y", v_max)) if travel_y else None,
            accel("drive.a_max_y", table.get("a_max_y", a_max)) if travel_y else None,
            hoist_speed, hoist_accel,
            *_hoisted(table, crane, hoist_speed is not None and hoist_accel is not None),
            number("drive.lag", table.get("lag", cls.lag), 0, MAX_LAG, lo_open=False, unit="s"),
            None if jerk is None else number("drive.jerk_max", jerk, *JERK_RANGE, lo_open=False,
                                             unit="m/s^3"))

    @staticmethod
    def travel_key(table: dict) -> str:
        """The key a file gives the reference move under: ``travel_x`` or ``travel``."""
        return "travel_x" if "travel_x" in table else "travel"

    @property
    def hoist_lengths(self) -> tuple[float, float] | None:
        """The rope's (start, end) lengths while the reference move travels, m; None
        without ``hoist_during_move``."""
        if not self.hoist_during_move:
            return None
        return self.hoist_start_length, self.hoist_end_length


def _hoisted(table, crane, hoist_limits) -> tuple:
    """(hoist_during_move, hoist_start_length, hoist_end_length), checked."""
    during = table.get("hoist_during_move", False)
    if not isinstance(during, bool):
        raise ConfigError(f"drive.hoist_during_move must be true or false (got {during!r})")
    if not during:
        for k in ("hoist_start_length", "hoist_end_length"):
            if k in table:
                raise ConfigError(f"drive.{k} needs drive.hoist_during_move = true")
        return False, None, None
    if not hoist_limits:
        raise ConfigError("drive.hoist_during_move needs drive.hoist_speed and drive.hoist_accel")
    lo, hi = crane.rope_min, crane.rope_max
    ends = tuple(number(f"drive.{k}", table.get(k, default), 0, MAX_LENGTH, unit="m")
                 for k, default in (("hoist_start_length", hi), ("hoist_end_length", lo)))
    for k, v in zip(("hoist_start_length", "hoist_end_length"), ends):
        if not lo - 1e-12 <= v <= hi + 1e-12:
            raise ConfigError(f"drive.{k} must lie in the rope range [{lo:g}, {hi:g}] m "
                              f"(got {v!r})")
    if ends[0] == ends[1]:
        raise ConfigError("drive.hoist_start_length and hoist_end_length must differ")
    return (True,) + ends
