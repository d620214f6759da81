"""The result of a simulated run: angles, trolley motion and what drove it."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..plotting import response_figure, save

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

    def to_pandas(self, run=None):
        """The run as a DataFrame: time (s) as the index, one column per quantity.

        Columns: ``theta1``, ``theta2``, ``theta3`` and every link's angle ``angle_k``
        (rad); the inputs ``accel`` (m/s^2), ``velocity`` (m/s), ``position`` (m), and where
        the run has them ``rope_length`` (m), ``theta3_x``, ``theta3_y`` (rad),
        ``velocity_y`` (m/s), ``position_y`` (m), ``payload_x``, ``payload_y`` (m).

        Parameters
        ----------
        run : int or tuple of int, optional
            One run of a batched response (its batch index). Default: the only run, or for
            a batch every run, the columns a MultiIndex (run, quantity).

        Returns
        -------
        pandas.DataFrame
            ``(n_time, n_columns)``; needs pandas installed.
        """
        try:
            import pandas as pd  # pandas: optional, only for to_pandas
        except ImportError as err:  # pragma: no cover - depends on the environment
            raise ImportError("Response.to_pandas needs pandas: pip install pandas") from err
        index = pd.Index(self.time, name="time_s")
        if run is not None or not self.shape:
            key = () if run is None else (run if isinstance(run, tuple) else (run,))
            if len(key) != len(self.shape) or not all(
                    isinstance(k, (int, np.integer)) and 0 <= k < n for k, n in zip(key, self.shape)):
                raise ValueError(f"run must index the batch of shape {self.shape} (got {run!r})")
            return pd.DataFrame(self._columns(key), index=index)
        runs = [tuple(i) for i in np.ndindex(*self.shape)]
        frames = {(r if len(r) > 1 else r[0]): pd.DataFrame(self._columns(r), index=index)
                  for r in runs}
        return pd.concat(frames, axis=1, names=["run", "quantity"])

    def _columns(self, i) -> dict:
        """Every per-time quantity of run ``i`` (a batch index), as plain arrays."""
        cmd = i[-1] if self.accel.ndim > 1 and i else None
        pick = (lambda a: a[cmd]) if cmd is not None else (lambda a: a)
        cols = {"theta1": self.theta1[i], "theta2": self.theta2[i], "theta3": self.theta3[i]}
        if self.angles is not None and self.angles.ndim == len(self.shape) + 2:
            for k in range(self.angles.shape[-2]):
                cols[f"angle_{k}"] = self.angles[i][k]
        cols.update(accel=pick(self.accel), velocity=pick(self.velocity),
                    position=pick(self.position))
        if self.rope_length is not None:
            cols["rope_length"] = self.rope_length
        for name in ("theta3_x", "theta3_y"):
            value = getattr(self, name)
            if value is not None:
                cols[name] = value[i]
        for name in ("velocity_y", "position_y"):
            value = getattr(self, name)
            if value is not None:
                cols[name] = value
        if self.payload_xy is not None:
            cols["payload_x"], cols["payload_y"] = self.payload_xy[i][..., 0], self.payload_xy[i][..., 1]
        return cols

    def plot(self, path=None, title: str = ""):
        """theta3 (deg) and the trolley velocity against time; saved to ``path`` if given."""
        fig = response_figure(self, title)
        if path is not None:
            save(fig, path)
        return fig
