"""The sampled linear model the controller is designed on: chain, trolley and drive.

State of one axis, ``z = [th_0 .. th_{n-1}, th_0' .. th_{n-1}', x, v]`` plus the trolley
acceleration ``a`` when the drive lags (:class:`~antisway.control.drive.Drive`): link
angles (rad) and rates (rad/s), trolley position (m) and speed (m/s). Input: the rate
``alpha`` (m/s^2) at which the drive's set-point ramps over the sample, held for the
sample. Disturbance: a horizontal force F (N) on the lowest body at its centre of mass.
Continuous time::

    M0 th'' + D th' + K th = -s a + w F,    x' = v,   v' = a,
    a = alpha (no lag),   or   tau a' = alpha - a

(``w`` the wind's generalised force arms, :func:`point_arms` of the centre), sampled
exactly by the matrix exponential of the augmented system over one sample (a zero-order
hold on ``alpha`` and on F).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

__all__ = ["POINTS", "point_arms", "SampledModel", "sampled_model"]

#: Points of the rig a sway sensor can see, and what their offset is.
POINTS = {"hook": "the hook block (the rope's lower end)",
          "top": "the top of the lowest link (the payload's lifting point)",
          "centre": "the lowest body's centre of mass (the load)"}


def point_arms(crane, point: str) -> np.ndarray:
    """Arms of each link angle in the horizontal offset of a point from the trolley.

    The offset is ``sum_j arm_j sin(th_j)`` (exactly, on the nonlinear chain).

    Parameters
    ----------
    crane : Crane
        Any plant; batch shape ``batch``.
    point : {"hook", "top", "centre"}

    Returns
    -------
    ndarray, shape batch + (n_links,)
        m.
    """
    if point not in POINTS:
        raise ValueError(f"point must be one of {', '.join(POINTS)} (got {point!r})")
    links = crane.links
    n = len(links)
    shape = crane.shape
    arms = np.zeros(shape + (n,))
    lengths = [np.broadcast_to(k.length, shape) for k in links]
    if point == "hook":
        arms[..., 0] = lengths[0]
        return arms
    for j in range(n - 1):
        arms[..., j] = lengths[j]
    if point == "centre":
        arms[..., n - 1] = np.broadcast_to(links[-1].com, shape)
    elif n == 1:  # a point mass: its top is the hook
        arms[..., 0] = lengths[0]
    return arms


@dataclass(frozen=True, eq=False)
class SampledModel:
    """``z+ = Phi z + Gamma alpha + Gw F`` of a batch of cranes at one sample time.

    Parameters
    ----------
    Phi : ndarray, shape batch + (m, m)
    Gamma, Gw : ndarray, shape batch + (m,)
        Per m/s^2 of ramp rate, per N of force.
    n_links : int
    lagged : bool
        Whether the state ends with the trolley acceleration.
    dt : float
        s.
    A, B, Bw : ndarray
        The continuous-time model.
    """

    Phi: np.ndarray
    Gamma: np.ndarray
    Gw: np.ndarray
    n_links: int
    lagged: bool
    dt: float
    A: np.ndarray
    B: np.ndarray
    Bw: np.ndarray

    @property
    def n_states(self) -> int:
        return self.Phi.shape[-1]

    @property
    def x_index(self) -> int:
        """Index of the trolley position in the state."""
        return 2 * self.n_links

    def row(self, arms) -> np.ndarray:
        """The state row of ``sum_j arms_j th_j`` (a sensor's offset): batch + (m,)."""
        arms = np.asarray(arms, float)
        out = np.zeros(arms.shape[:-1] + (self.n_states,))
        out[..., :self.n_links] = arms
        return out


def sampled_model(crane, lag: float, dt: float) -> SampledModel:
    """The sampled linear model of ``crane`` (any batch) with a drive of lag ``lag`` s.

    Parameters
    ----------
    crane : Crane
    lag : float
        Speed-loop lag, s (0: none).
    dt : float
        Sample time, s.

    Returns
    -------
    SampledModel
    """
    n = crane.n_links
    A_ch, b_ch = crane.linear_system()  # th'' = ... + b a
    M = crane.mass_matrix()
    wind = np.linalg.solve(M, point_arms(crane, "centre")[..., None])[..., 0]
    lagged = lag > 0
    m = 2 * n + 2 + int(lagged)
    shape = crane.shape
    A = np.zeros(shape + (m, m))
    B = np.zeros(shape + (m,))
    Bw = np.zeros(shape + (m,))
    A[..., :2 * n, :2 * n] = A_ch
    A[..., 2 * n, 2 * n + 1] = 1.0
    Bw[..., n:2 * n] = wind
    if lagged:
        A[..., :2 * n, 2 * n + 2] = b_ch  # the chain feels the trolley's acceleration
        A[..., 2 * n + 1, 2 * n + 2] = 1.0
        A[..., 2 * n + 2, 2 * n + 2] = -1.0 / lag
        B[..., 2 * n + 2] = 1.0 / lag
    else:
        B[..., :2 * n] = b_ch
        B[..., 2 * n + 1] = 1.0
    big = np.zeros(shape + (m + 2, m + 2))
    big[..., :m, :m] = A
    big[..., :m, m] = B
    big[..., :m, m + 1] = Bw
    E = expm(big * dt)
    return SampledModel(np.ascontiguousarray(E[..., :m, :m]), np.ascontiguousarray(E[..., :m, m]),
                        np.ascontiguousarray(E[..., :m, m + 1]), n, lagged, float(dt), A, B, Bw)
