"""The sensors read sample by sample, for any simulator: what reaches the controller.

:class:`SensorSampler` takes the true trolley position, rope length and sway reading of
each sample and returns what the encoders and the sway sensor deliver: noise and
resolution on every reading, the sway sensor's frames on its own schedule, each arriving
one latency after its capture, and the frames lost to dropouts or scheduled outages. The
simulations of this package (:func:`~antisway.control.runtime_simulation.run_runtime`,
:func:`~antisway.control.closed_loop.simulate_closed_loop`) use it, and so can a plant of
someone else's.
"""
from __future__ import annotations

import math

import numpy as np

from .sensors import Sensors, quantise, quantise_one

__all__ = ["SensorSampler"]


class SensorSampler:
    """What the sensors deliver each sample, for ``lanes`` plants at once.

    Call :meth:`encoders`, then :meth:`frame` (the frame arriving now), once per sample in
    that order: the random numbers are drawn in it (trolley noise; then, at a capture, the
    frame's noise and its dropout draw).

    Parameters
    ----------
    sensors : Sensors
    dt : float
        Controller sample time, s (the frame period and the latency are whole samples of it).
    lanes : int
        Plants read together.
    rng : numpy.random.Generator, optional
        The draws' source (default one seeded with ``seed``).
    seed : int
    outages : sequence of (start, end)
        Times (s) when no frame gets through.
    one_frame : bool
        The lanes are the coordinates of one camera's frame (x and y of the same point): a
        frame is lost whole, with one dropout draw, instead of one per lane.

    Examples
    --------
    >>> from antisway.control.sensors import Sensors, SwaySensor
    >>> s = SensorSampler(Sensors(SwaySensor(noise=0.0, latency=0.05)), 0.01)
    >>> arrived = []
    >>> for k in range(12):
    ...     x, l = s.encoders(k, [0.0], [10.0])
    ...     got = s.frame(k, [0.001 * k])
    ...     if got is not None:
    ...         arrived.append((k, float(got[0][0]), got[1]))
    >>> arrived  # the frame captured at sample 0 reaches the controller 5 samples later
    [(5, 0.0, 5)]
    """

    def __init__(self, sensors: Sensors, dt: float, lanes: int = 1, rng=None, seed: int = 0,
                 outages=(), one_frame: bool = False):
        if not isinstance(sensors, Sensors):
            raise ValueError(f"sensors must be an antisway.control.Sensors (got {type(sensors).__name__})")
        self.sensors = sensors
        self.dt = float(dt)
        self.lanes = int(lanes)
        self.rng = np.random.default_rng(seed) if rng is None else rng
        self.outages = [(float(a), float(b)) for a, b in outages]
        self.one_frame = bool(one_frame)
        sway = sensors.sway
        self.every = sway.frame_samples(self.dt) if sway is not None else 0
        self.delay = sway.delay_samples(self.dt) if sway is not None else 0
        self._pending = {}

    def encoders(self, k: int, trolley, rope):
        """The trolley and rope encoders' readings of sample ``k``.

        Parameters
        ----------
        k : int
            Sample.
        trolley, rope : array_like, shape (lanes,)
            The true trolley position and the rope the hoist encoder sees, m.

        Returns
        -------
        trolley, rope : ndarray, shape (lanes,)
            The readings, m.
        """
        s = self.sensors
        x = np.asarray(trolley, float)
        m_x = quantise(x + s.trolley_noise * self.rng.standard_normal(self.lanes), s.trolley_quantum)
        m_l = quantise(np.asarray(rope, float), s.rope_quantum) * np.ones(self.lanes)
        return m_x, m_l

    def encoders_one(self, k: int, trolley: float, rope: float):
        """:meth:`encoders` of a one-lane sampler, as floats: the same draw and roundings.

        Parameters
        ----------
        k : int
            Sample.
        trolley, rope : float
            The true trolley position and the rope the hoist encoder sees, m.

        Returns
        -------
        trolley, rope : float
            The readings, m.
        """
        if self.lanes != 1:
            raise ValueError(f"encoders_one needs a one-lane sampler (this one has {self.lanes})")
        s = self.sensors
        m_x = quantise_one(float(trolley) + s.trolley_noise * self.rng.standard_normal(),
                           s.trolley_quantum)
        return m_x, quantise_one(float(rope), s.rope_quantum)

    def is_capture(self, k: int) -> bool:
        """Whether the sway sensor captures a frame at sample ``k`` (its reading is needed).

        Parameters
        ----------
        k : int
            Sample.

        Returns
        -------
        bool
        """
        return self.sensors.sway is not None and k % self.every == 0

    def frame(self, k: int, sway_true):
        """Capture a frame of ``sway_true`` when sample ``k`` is a capture, and return the
        frame arriving at sample ``k``.

        Parameters
        ----------
        k : int
            Sample.
        sway_true : array_like, shape (lanes,), or None
            What a perfect sway sensor reads now (m, or rad); read only at a capture.

        Returns
        -------
        (ndarray (lanes,), int) or None
            The frame's values (NaN where it was lost) and its age in samples, or None when
            no frame arrives at ``k``.
        """
        sway = self.sensors.sway
        if sway is None:
            return None
        if k % self.every == 0:
            draws = self.rng.standard_normal(self.lanes)
            lost = self.rng.random(1 if self.one_frame else self.lanes) < sway.dropout
            lost = np.broadcast_to(lost, (self.lanes,)).copy()
            t = k * self.dt
            if any(a <= t < b for a, b in self.outages):
                lost[:] = True
            val = quantise(np.asarray(sway_true, float) + sway.noise * draws, sway.quantum)
            self._pending[k + self.delay] = np.where(lost, math.nan, val)
        got = self._pending.pop(k, None)
        return None if got is None else (got, self.delay)
