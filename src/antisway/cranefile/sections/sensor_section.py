"""``[sensor]``: what the drive's controller measures."""
from __future__ import annotations

from dataclasses import dataclass

from ...constants import SENSOR_POINTS, SWAY_SENSOR_KINDS
from .checks import choices_and_numbers, given

__all__ = ["SensorSection", "SENSOR_RANGES"]

#: The numbers of ``[sensor]``: (low, high, low end open, unit).
SENSOR_RANGES = {"noise": (0.0, 1.0, False, "m or rad"), "quantum": (0.0, 0.1, False, "m or rad"),
                 "period": (0.0, 10.0, True, "s"), "latency": (0.0, 2.0, False, "s"),
                 "dropout": (0.0, 0.999, False, ""), "trolley_noise": (0.0, 0.1, False, "m"),
                 "trolley_quantum": (0.0, 0.1, False, "m"), "rope_quantum": (0.0, 0.1, False, "m")}
_CHOICES = {"kind": SWAY_SENSOR_KINDS + ("none",), "point": SENSOR_POINTS}


@dataclass(frozen=True)
class SensorSection:
    """``[sensor]``: what the controller measures (:class:`antisway.control.Sensors`).

    A field left None takes the sensor model's default.

    Parameters
    ----------
    kind : {"offset", "angle", "none"}
        The sway sensor ("none": encoders only).
    point : {"hook", "top", "centre"}, optional
        The point an offset sensor sees.
    noise, quantum : float, optional
        The sway reading's noise (standard deviation) and resolution, m or rad.
    period, latency : float, optional
        Time between frames and from capture to arrival, s.
    dropout : float, optional
        Fraction of frames lost.
    trolley_noise, trolley_quantum, rope_quantum : float, optional
        The encoders' noise and resolutions, m.
    """

    kind: str = "offset"
    point: str | None = None
    noise: float | None = None  # m or rad
    quantum: float | None = None  # m or rad
    period: float | None = None  # s
    latency: float | None = None  # s
    dropout: float | None = None
    trolley_noise: float | None = None  # m
    trolley_quantum: float | None = None  # m
    rope_quantum: float | None = None  # m

    @classmethod
    def read(cls, table: dict) -> "SensorSection":
        """The section from its TOML table (its keys already checked).

        Raises
        ------
        ConfigError
            A choice not allowed, or a number out of :data:`SENSOR_RANGES`.
        """
        return cls(**choices_and_numbers("sensor", table, SENSOR_RANGES, _CHOICES))

    def sway(self) -> dict:
        """The sway sensor's fields the file gives."""
        return {k: v for k, v in given(self).items()
                if k in ("point", "noise", "quantum", "period", "latency", "dropout")}

    def encoders(self) -> dict:
        """The encoders' fields the file gives."""
        return {k: v for k, v in given(self).items()
                if k in ("trolley_noise", "trolley_quantum", "rope_quantum")}
