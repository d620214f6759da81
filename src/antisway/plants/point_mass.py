"""The ideal single pendulum: a point mass on a massless rigid rope."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validate import positive
from .base import STANDARD_GRAVITY, SwingAngles, as_time


@dataclass(frozen=True, eq=False)
class PointMassCrane:
    """Point-mass payload on a rope of length ``rope_length`` (m) under a trolley.

    State ``[theta, theta_dot]`` (rad, rad/s); input the trolley acceleration u (m/s^2).
    Nonlinear model: ``theta'' = -(g sin(theta) + u cos(theta)) / l``.
    ``rope_length`` may be an array (a batch of cranes).
    """

    rope_length: np.ndarray | float
    g: float = STANDARD_GRAVITY

    def __post_init__(self):
        object.__setattr__(self, "rope_length", positive("rope_length", self.rope_length))
        object.__setattr__(self, "g", positive("g", self.g, allow_array=False))

    @property
    def shape(self) -> tuple[int, ...]:
        return np.shape(self.rope_length)

    @property
    def n_states(self) -> int:
        return 2

    @property
    def n_modes(self) -> int:
        return 1

    def natural_frequencies(self) -> np.ndarray:
        """``sqrt(g/l)`` in rad/s, shape ``batch + (1,)``."""
        return np.sqrt(self.g / np.asarray(self.rope_length))[..., None]

    def mode_shapes(self) -> np.ndarray:
        """Shape ``batch + (1, 1)``: the single mode is the rope angle itself."""
        return np.ones(self.shape + (1, 1))

    def linear_system(self) -> tuple[np.ndarray, np.ndarray]:
        """(A, B) of ``x' = A x + B u``; A shape ``batch + (2, 2)``, B ``batch + (2,)``."""
        l = np.asarray(self.rope_length)
        A = np.zeros(self.shape + (2, 2))
        A[..., 0, 1] = 1.0
        A[..., 1, 0] = -self.g / l
        B = np.zeros(self.shape + (2,))
        B[..., 1] = -1.0 / l
        return A, B

    def rhs(self, state, accel) -> np.ndarray:
        """Nonlinear time derivative; ``state`` shape ``(..., 2)``, ``accel`` broadcastable."""
        state = np.asarray(state)
        th, om = state[..., 0], state[..., 1]
        l = np.asarray(self.rope_length)
        dom = -(self.g * np.sin(th) + np.asarray(accel) * np.cos(th)) / l
        return np.stack(np.broadcast_arrays(om, dom), axis=-1)

    def rhs_columns(self, y: np.ndarray, u) -> np.ndarray:
        """Nonlinear derivative in state-first layout: ``y`` shape ``(2, N)``."""
        out = np.empty_like(y)
        out[0] = y[1]
        out[1] = -(self.g * np.sin(y[0]) + u * np.cos(y[0])) / self.rope_length
        return out

    def column_rhs(self):
        """``f(y, u)`` for integrators (state-first layout), see :meth:`rhs_columns`."""
        return self.rhs_columns

    def take(self, indices) -> "PointMassCrane":
        """The cranes at ``indices`` of a flat (1-D) batch."""
        return PointMassCrane(np.broadcast_to(self.rope_length, self.shape)[indices], self.g)

    def flat(self, shape) -> "PointMassCrane":
        """The crane broadcast to batch ``shape`` and flattened to 1-D."""
        return PointMassCrane(np.broadcast_to(self.rope_length, shape).ravel(), self.g)

    def impulse_modal_coefficients(self) -> np.ndarray:
        """C with ``theta(t) = C[..., 0, 0] sin(omega t)`` for a unit impulse of u.

        Shape ``batch + (1, 1)`` (angles x modes), rad.
        """
        om = self.natural_frequencies()
        return (-1.0 / (np.asarray(self.rope_length)[..., None] * om))[..., None]

    def impulse_response(self, t) -> SwingAngles:
        """Linear response to a unit impulse of trolley acceleration (1 m/s velocity step).

        ``theta(t) = -sin(omega t) / (l omega)``; arrays of shape ``batch + (len(t),)``.
        """
        t = as_time(t)
        om = self.natural_frequencies()
        th = self.impulse_modal_coefficients()[..., 0, 0, None] * np.sin(om[..., 0, None] * t)
        return SwingAngles(th, th, th)

    def payload_angle(self, theta1, theta2=None) -> np.ndarray:
        """For a point mass the payload angle is the rope angle."""
        return np.asarray(theta1)

    def angles(self, state) -> SwingAngles:
        """Swing angles of states shaped ``(..., 2, n_time)`` (state axis second last)."""
        th = np.asarray(state)[..., 0, :]
        return SwingAngles(th, th, th)

    def energy(self, state) -> np.ndarray:
        """Energy per unit payload mass with the trolley at rest, J/kg."""
        state = np.asarray(state)
        l = np.asarray(self.rope_length)
        return 0.5 * (l * state[..., 1]) ** 2 - self.g * l * np.cos(state[..., 0])

    def scaled(self, rope_factor=1.0, payload_factor=1.0) -> "PointMassCrane":
        """A crane with the rope length multiplied by ``rope_factor`` (broadcast)."""
        return PointMassCrane(np.asarray(self.rope_length) * np.asarray(rope_factor), self.g)

    def describe(self) -> str:
        return f"point-mass crane: rope l = {np.asarray(self.rope_length)} m"
