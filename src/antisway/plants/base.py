"""The interface every crane model shares, and the swing-angle value type."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from ..constants import STANDARD_GRAVITY  # noqa: F401  (re-exported)

__all__ = ["SwingAngles", "Crane", "as_time"]


@dataclass(frozen=True, eq=False)
class SwingAngles:
    """Swing angles over time, rad; each array has shape ``batch + (n_time,)``.

    ``theta1`` is the rope angle, ``theta2`` the lowest link's own angle (equal to
    ``theta1`` for a point mass) and ``theta3`` the angle of the lowest body's centre of
    mass seen from the trolley, all from the downward vertical, positive in +x.
    """

    theta1: np.ndarray
    theta2: np.ndarray
    theta3: np.ndarray


@runtime_checkable
class Crane(Protocol):
    """What every plant offers; callers use only this (every plant is a pendulum chain).

    Batches: link parameters may be arrays; ``shape`` is the batch shape and every method
    works elementwise, batch dimensions first, time last.

    State layout (one for every plant): ``[th_0 .. th_{n-1}, th_0' .. th_{n-1}']``, the
    link angles from the downward vertical (rad, positive toward +x; link 0 the rope) and
    their rates (rad/s). Input: the trolley acceleration u (m/s^2); optionally the rope's
    length, speed and acceleration and a wind force on the lowest body.

    Attributes
    ----------
    g, shape, n_links, n_modes, n_states, links, rope_length, is_damped
        Gravity (m/s^2), batch shape, sizes, the links, rope length (m), any damping.
    natural_frequencies() -> batch + (n_modes,)
        Undamped, ascending, rad/s. ``mode_shapes()`` -> batch + (n_links, n_modes), rope
        component 1; ``damping_ratios()`` -> batch + (n_modes,).
    mass_matrix(), gravity_moments(), damping_matrix(), stiffness_matrix(), input_vector(),
    linear_system()
        The linear model ``M0 th'' + D th' + g diag(s) th = -s u``; (A, B) of the state form.
    impulse_modal_coefficients(), impulse_response(t)
        The linear response to a unit impulse of u (a 1 m/s velocity step), in closed form.
    rhs(state, accel, rope=None, wind=0.0)
        The nonlinear time derivative (the column right-hand side of the integrators is the
        compiled kernel fed by ``kernel_parameters()``).
    payload_angle(*link_angles, rope_length=None), angles_of(link_angles), angles(state)
        Output angles: theta3, the lowest body's centre of mass seen from the trolley, and
        the :class:`SwingAngles` of link angles or states.
    flat(shape), take(indices), scaled(rope_factor, payload_factor)
        The batch broadcast and flattened, a sub-batch, and lengths scaled (an uncertainty
        box).
    energy(state), describe()
    """

    g: float

    @property
    def shape(self) -> tuple[int, ...]: ...

    @property
    def n_links(self) -> int: ...

    @property
    def n_modes(self) -> int: ...

    @property
    def n_states(self) -> int: ...

    @property
    def is_damped(self) -> bool: ...

    def natural_frequencies(self) -> np.ndarray: ...

    def mode_shapes(self) -> np.ndarray: ...

    def damping_ratios(self) -> np.ndarray: ...

    def linear_system(self) -> tuple[np.ndarray, np.ndarray]: ...

    def impulse_modal_coefficients(self) -> np.ndarray: ...

    def impulse_response(self, t) -> SwingAngles: ...

    def rhs(self, state: np.ndarray, accel, rope=None, wind=0.0) -> np.ndarray: ...

    def kernel_parameters(self, wind_center=None) -> np.ndarray: ...

    def payload_angle(self, *link_angles, rope_length=None, gradient=False): ...
    def angles_of(self, link_angles, rope_length=None) -> SwingAngles: ...

    def angles(self, state: np.ndarray) -> SwingAngles: ...

    def flat(self, shape) -> "Crane": ...

    def take(self, indices) -> "Crane": ...

    def scaled(self, rope_factor=1.0, payload_factor=1.0) -> "Crane": ...

    def energy(self, state) -> np.ndarray: ...

    def describe(self) -> str: ...


def as_time(t) -> np.ndarray:
    """Validate a 1-D array of finite times in seconds."""
    arr = np.asarray(t, dtype=float)
    if arr.ndim != 1 or arr.size == 0:
        raise ValueError(f"t must be a non-empty 1-D array of times in s (got shape {arr.shape})")
    if not np.all(np.isfinite(arr)):
        raise ValueError("t must contain only finite times in s")
    return arr
