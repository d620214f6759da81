"""The result of a simulated run: angles, trolley motion and what drove it."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .plotting import response_figure, save

__all__ = ["Response"]


@dataclass(frozen=True, eq=False)
class Response:
    """A simulated run.

    Parameters
    ----------
    time : ndarray, shape (n_time,)
        s.
    theta1, theta2, theta3 : ndarray, shape batch + (n_time,)
        Rope angle, the lowest link's angle, and the angle of the lowest body's centre of
        mass seen from the trolley, rad.
    accel, velocity, position : ndarray
        The trolley's, m/s^2, m/s, m: shape (n_commands, n_time) for a list of commands,
        (n_time,) for one.
    command_end : ndarray, shape batch
        When each run's motion ends (its trolley command and, when hoisting, the hoist), s.
    model : str
        ``"nonlinear"`` or ``"linear"``.
    crane : Crane
        The simulated plant.
    angles : ndarray, shape batch + (n_links, n_time)
        Every link angle, rad.
    rope_length : ndarray, shape (n_time,), or None
        The rope length over time, m, when the run hoists.
    inputs : tuple of str
        What drove the run: ``"trolley"``, and ``"hoist"``, ``"wind"``, ``"damping"``.
    theta3_x, theta3_y : ndarray, shape batch + (n_time,), or None
        Travel in two axes: the payload's centre-of-mass angle projected on the x-z and
        y-z planes, rad (``theta1`` ... ``theta3`` are then the total angles from vertical).
    velocity_y, position_y : ndarray, shape (n_time,), or None
        The trolley's motion along y, m/s and m.
    payload_xy : ndarray, shape batch + (n_time, 2), or None
        The payload's centre of mass seen from above (trolley position included), m.
    state : ndarray, shape (n_time, n_states), or None
        Travel in two axes: the whole state (angles and rates) at every sample.
    """

    time: np.ndarray
    theta1: np.ndarray
    theta2: np.ndarray
    theta3: np.ndarray
    accel: np.ndarray
    velocity: np.ndarray
    position: np.ndarray
    command_end: np.ndarray
    model: str
    crane: object = field(repr=False, default=None)
    angles: np.ndarray | None = field(repr=False, default=None)
    rope_length: np.ndarray | None = field(repr=False, default=None)
    inputs: tuple = ("trolley",)
    theta3_x: np.ndarray | None = field(repr=False, default=None)
    theta3_y: np.ndarray | None = field(repr=False, default=None)
    velocity_y: np.ndarray | None = field(repr=False, default=None)
    position_y: np.ndarray | None = field(repr=False, default=None)
    payload_xy: np.ndarray | None = field(repr=False, default=None)
    state: np.ndarray | None = field(repr=False, default=None)

    @property
    def shape(self) -> tuple[int, ...]:
        return self.theta3.shape[:-1]

    def to_pandas(self):
        """A long-format DataFrame: one row per run and time (needs pandas installed)."""
        try:
            import pandas as pd  # pandas: optional, only for to_pandas
        except ImportError as err:  # pragma: no cover - depends on the environment
            raise ImportError("Response.to_pandas needs pandas: pip install pandas") from err
        idx = np.indices(self.shape).reshape(len(self.shape), -1).T if self.shape else [()]
        frames = []
        for run, i in enumerate(idx):
            i = tuple(i)
            cmd = i[-1] if self.accel.ndim > 1 and i else None
            pick = (lambda a: a[cmd]) if cmd is not None else (lambda a: a)
            frames.append(pd.DataFrame({
                "run": run, "time": self.time, "theta1": self.theta1[i], "theta2": self.theta2[i],
                "theta3": self.theta3[i], "accel": pick(self.accel),
                "velocity": pick(self.velocity), "position": pick(self.position)}))
        return pd.concat(frames, ignore_index=True)

    def plot(self, path=None, title: str = ""):
        """theta3 (deg) and the trolley velocity against time; saved to ``path`` if given."""
        fig = response_figure(self, title)
        if path is not None:
            save(fig, path)
        return fig
