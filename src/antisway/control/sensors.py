"""What the controller measures, as models: encoders and a sway sensor.

* The trolley's encoder reads its position every sample (noise, quantisation).
* The hoist's encoder reads the rope length every sample (quantisation).
* A sway sensor, when fitted, sees the swing: a camera or beacon on the trolley reading
  the horizontal offset of a point of the rig from the trolley (``kind = "offset"``, m),
  or a rope-angle encoder (``kind = "angle"``, rad). It takes a frame every ``period`` s
  (a whole number of controller samples), which reaches the controller ``latency`` s
  later; a frame may drop out (probability per frame, and scheduled outages).
"""
from __future__ import annotations

import math

from dataclasses import dataclass

import numpy as np

from .linear_model import POINTS

__all__ = ["SWAY_KINDS", "SwaySensor", "Sensors", "quantise", "quantise_one", "IDEAL"]

#: Kinds of sway sensor.
SWAY_KINDS = {"offset": "m", "angle": "rad"}


def _number(name, value, lo, hi, unit, lo_open=False):
    v = float(value) if np.ndim(value) == 0 and not isinstance(value, bool) else np.nan
    ok = np.isfinite(v) and (v > lo if lo_open else v >= lo) and v <= hi
    if not ok:
        left = "(" if lo_open else "["
        raise ValueError(f"{name} must lie in {left}{lo:g}, {hi:g}] {unit} (got {value!r})")
    return v


def quantise(value, quantum: float):
    """``value`` rounded to the sensor's resolution ``quantum`` (0: none)."""
    if quantum == 0.0:
        return value
    return np.round(np.asarray(value) / quantum) * quantum


def quantise_one(value: float, quantum: float) -> float:
    """:func:`quantise` of one float, on floats: the same rounding (half to even) and
    product, without numpy's per-call cost."""
    if quantum == 0.0:
        return value
    q = value / quantum
    if not math.isfinite(q) or abs(q) >= 2.0 ** 52:  # already whole (or not a number)
        return q * quantum
    r = float(round(q))
    return (r if r != 0.0 else math.copysign(0.0, q)) * quantum  # rint keeps a zero's sign


@dataclass(frozen=True)
class SwaySensor:
    """A sway sensor (see the module docstring).

    Parameters
    ----------
    kind : {"offset", "angle"}
    point : {"hook", "top", "centre"}
        What an offset sensor sees (an angle sensor reads the rope).
    noise : float
        Standard deviation of a frame's error, m (offset) or rad (angle), in [0, 1].
    quantum : float
        Resolution, same unit, in [0, 0.1] (0: none).
    period : float
        Time between frames, s, in (0, 10].
    latency : float
        From capture to the controller, s, in [0, 2].
    dropout : float
        Probability that a frame is lost, in [0, 1).
    """

    kind: str = "offset"
    point: str = "hook"
    noise: float = 0.01
    quantum: float = 0.0
    period: float = 0.1
    latency: float = 0.05
    dropout: float = 0.0

    def __post_init__(self):
        if self.kind not in SWAY_KINDS:
            raise ValueError(f"kind must be one of {', '.join(SWAY_KINDS)} (got {self.kind!r})")
        if self.point not in POINTS:
            raise ValueError(f"point must be one of {', '.join(POINTS)} (got {self.point!r})")
        unit = SWAY_KINDS[self.kind]
        for name, lo, hi, u, lo_open in (("noise", 0, 1, unit, False), ("quantum", 0, 0.1, unit, False),
                                         ("period", 0, 10, "s", True), ("latency", 0, 2, "s", False),
                                         ("dropout", 0, 0.999, "", False)):
            object.__setattr__(self, name, _number(name, getattr(self, name), lo, hi, u, lo_open))

    @property
    def point_seen(self) -> str:
        """The point whose offset is read: the hook for a rope-angle sensor."""
        return self.point if self.kind == "offset" else "hook"

    @property
    def variance(self) -> float:
        """Of a frame's error: noise plus quantisation (uniform), unit^2."""
        return self.noise ** 2 + self.quantum ** 2 / 12.0

    def frame_samples(self, dt: float) -> int:
        """Controller samples per frame (``period / dt``, which must be whole)."""
        k = self.period / dt
        if abs(k - round(k)) > 1e-6 * max(1.0, k) or round(k) < 1:
            raise ValueError(f"sensor period must be a whole number of controller samples of "
                             f"{dt:g} s (got {self.period:g} s)")
        return int(round(k))

    def delay_samples(self, dt: float) -> int:
        """Samples from a frame's capture to the first controller sample that has it."""
        return int(np.ceil(self.latency / dt - 1e-9))


@dataclass(frozen=True)
class Sensors:
    """Every sensor of one axis.

    Parameters
    ----------
    sway : SwaySensor or None
        None: encoders only (the controller runs on its model for the swing).
    trolley_noise, trolley_quantum : float
        Trolley encoder: standard deviation and resolution, m, in [0, 0.1].
    rope_quantum : float
        Hoist encoder resolution, m, in [0, 0.1].
    """

    sway: SwaySensor | None = None
    trolley_noise: float = 0.0
    trolley_quantum: float = 0.001
    rope_quantum: float = 0.001

    def __post_init__(self):
        if self.sway is not None and not isinstance(self.sway, SwaySensor):
            raise ValueError(f"sway must be a SwaySensor or None (got {type(self.sway).__name__})")
        for name in ("trolley_noise", "trolley_quantum", "rope_quantum"):
            object.__setattr__(self, name, _number(name, getattr(self, name), 0, 0.1, "m"))

    @property
    def trolley_variance(self) -> float:
        """Of the trolley encoder's error, m^2 (never below a micrometre's)."""
        return max(self.trolley_noise ** 2 + self.trolley_quantum ** 2 / 12.0, 1e-12)

    def noiseless(self) -> "Sensors":
        """The same sensors without noise, quantisation or dropouts (a reference run)."""
        sway = None if self.sway is None else SwaySensor(
            self.sway.kind, self.sway.point, 0.0, 0.0, self.sway.period, self.sway.latency, 0.0)
        return Sensors(sway, 0.0, 0.0, 0.0)


#: Perfect encoders and no sway sensor.
IDEAL = Sensors(None, 0.0, 0.0, 0.0)
