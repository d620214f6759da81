"""The interface every crane model shares, and the swing-angle value type."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from ..constants import STANDARD_GRAVITY  # noqa: F401  (re-exported)


@dataclass(frozen=True, eq=False)
class SwingAngles:
    """Swing angles over time, rad; each array has shape ``batch + (n_time,)``.

    ``theta1`` is the rope angle, ``theta2`` the payload body's own angle (equal to
    ``theta1`` for a point mass) and ``theta3`` the angle of the payload's centre of
    mass seen from the trolley, all from the downward vertical, positive in +x.
    """

    theta1: np.ndarray
    theta2: np.ndarray
    theta3: np.ndarray


@runtime_checkable
class Crane(Protocol):
    """A trolley-driven pendulum whose input is the trolley acceleration (m/s^2).

    Lengths may be arrays: one crane per element, broadcast together; ``shape`` is
    that batch shape and every method works elementwise, batch dimensions first.
    """

    g: float

    @property
    def shape(self) -> tuple[int, ...]: ...

    @property
    def n_states(self) -> int: ...

    def natural_frequencies(self) -> np.ndarray: ...

    def mode_shapes(self) -> np.ndarray: ...

    def linear_system(self) -> tuple[np.ndarray, np.ndarray]: ...

    def rhs(self, state: np.ndarray, accel) -> np.ndarray: ...

    def impulse_response(self, t) -> SwingAngles: ...

    def payload_angle(self, theta1, theta2=None) -> np.ndarray: ...

    def angles(self, state: np.ndarray) -> SwingAngles: ...

    def scaled(self, rope_factor=1.0, payload_factor=1.0) -> "Crane": ...


def as_time(t) -> np.ndarray:
    """Validate a 1-D array of finite times in seconds."""
    arr = np.asarray(t, dtype=float)
    if arr.ndim != 1 or arr.size == 0:
        raise ValueError(f"t must be a non-empty 1-D array of times in s (got shape {arr.shape})")
    if not np.all(np.isfinite(arr)):
        raise ValueError("t must contain only finite times in s")
    return arr
