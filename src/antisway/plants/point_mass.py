"""The ideal single pendulum: a point mass on a massless rigid rope."""
from __future__ import annotations

import numpy as np

from .._validate import positive
from .base import STANDARD_GRAVITY
from .chain import Link, PendulumChain

__all__ = ["PointMassCrane"]


class PointMassCrane(PendulumChain):
    """A point-mass payload on a rope under a trolley.

    The one-link :class:`PendulumChain` (``PendulumChain.point_mass(rope_length)``) with its
    closed forms: ``omega = sqrt(g/l)`` and the nonlinear model
    ``theta'' = -(g sin(theta) + u cos(theta)) / l``. State ``[theta, theta_dot]`` (rad,
    rad/s).

    Parameters
    ----------
    rope_length : float or array_like
        m, > 0; an array is a batch of cranes.
    g : float
        Gravity, m/s^2.
    mass : float or array_like
        Payload mass, kg (it cancels from the swing; it matters for wind).

    Raises
    ------
    ValueError
        A length, mass or gravity that is not finite and positive.
    """

    def __init__(self, rope_length, g: float = STANDARD_GRAVITY, mass=1.0):
        l = positive("rope_length", rope_length)
        super().__init__([Link(l, positive("mass", mass))], g)

    def natural_frequencies(self) -> np.ndarray:
        """``sqrt(g/l)`` in rad/s, shape ``batch + (1,)``."""
        return np.sqrt(self.g / self._length[..., :1])

    def mode_shapes(self) -> np.ndarray:
        """Shape ``batch + (1, 1)``: the single mode is the rope angle itself."""
        return np.ones(self.shape + (1, 1))

    def describe(self) -> str:
        return f"point-mass crane: rope l = {np.asarray(self.rope_length)} m"
