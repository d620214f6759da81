"""The trolley drive as a model: a set-point ramp at the acceleration limit, then a lag.

Each controller sample the drive takes a velocity set-point. Its ramp generator moves the
set-point there over the sample at a constant rate, held to ``|rate| <= a_max`` and the
set-point to ``|r| <= v_max`` (a request beyond either is cut to it); its speed loop then
follows the ramped set-point ``r(t)`` with a first-order lag ``tau``::

    tau v'' + v' = r'          (v the trolley speed, a = v' its acceleration)

With ``tau = 0`` the trolley follows the ramp exactly (a = r', piecewise constant per
sample: the exact-acceleration model of the open-loop simulations). With ``tau > 0`` the
acceleration relaxes toward the ramp rate, ``a(s) = alpha + (a_0 - alpha) exp(-s/tau)``
over a sample, a convex combination of two values within ``[-a_max, a_max]``; so both
limits hold exactly for any set-point sequence, without a clip inside the speed loop.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._validate import positive
from ..constants import MAX_JERK_SAMPLES, MAX_LAG

__all__ = ["MAX_LAG", "Drive"]



@dataclass(frozen=True)
class Drive:
    """A trolley drive: limits and the lag of its speed loop.

    Parameters
    ----------
    v_max : float
        Speed limit, m/s, > 0.
    a_max : float
        Acceleration limit (the set-point ramp), m/s^2, > 0.
    lag : float
        First-order lag of the speed loop, s, in [0, MAX_LAG].
    jerk_max : float, optional
        The ramp generator's jerk limit, m/s^3: the set-point's ramp rate may change by at
        most ``jerk_max dt`` from one sample to the next (None: no limit). The runtime
        controller keeps to it by averaging its set-points over :meth:`jerk_samples`.
    """

    v_max: float
    a_max: float
    lag: float = 0.0
    jerk_max: float | None = None

    def __post_init__(self):
        object.__setattr__(self, "v_max", positive("v_max", self.v_max, allow_array=False))
        object.__setattr__(self, "a_max", positive("a_max", self.a_max, allow_array=False))
        lag = float(self.lag) if np.ndim(self.lag) == 0 else np.nan
        if not (np.isfinite(lag) and 0.0 <= lag <= MAX_LAG):
            raise ValueError(f"lag must lie in [0, {MAX_LAG:g}] s (got {self.lag!r})")
        object.__setattr__(self, "lag", lag)
        if self.jerk_max is not None:
            object.__setattr__(self, "jerk_max", positive("jerk_max", self.jerk_max,
                                                          allow_array=False))

    def jerk_samples(self, dt: float) -> int:
        """Samples a moving average of set-points must span to hold ``jerk_max``: the least
        ``n`` with ``2 a_max / (n dt) <= jerk_max`` (1 without a jerk limit).

        A moving average of set-points within ``v_max``, whose steps are within ``a_max
        dt``, is within both, and its ramp rate changes by at most ``2 a_max / n`` a sample.

        Parameters
        ----------
        dt : float
            Sample time, s.

        Returns
        -------
        int
        """
        if self.jerk_max is None:
            return 1
        return max(1, int(math.ceil(2.0 * self.a_max / (self.jerk_max * dt) - 1e-9)))

    def check_jerk_window(self, dt: float) -> None:
        """Refuse a jerk limit whose set-point average spans more than
        :data:`~antisway.constants.MAX_JERK_SAMPLES` samples, before any work sized by it.

        Parameters
        ----------
        dt : float
            Sample time, s.

        Raises
        ------
        ValueError
            Naming ``jerk_max`` and the least value this ``a_max`` and ``dt`` allow.
        """
        if self.jerk_max is None or self.jerk_samples(dt) <= MAX_JERK_SAMPLES:
            return
        least = 2.0 * self.a_max / (MAX_JERK_SAMPLES * dt)
        raise ValueError(f"[drive] jerk_max must be >= {least:.4g} m/s^3 for a_max {self.a_max:g} m/s^2 "
                         f"at a {dt:g} s sample (got {self.jerk_max!r}): the set-points are "
                         f"averaged over 2 a_max / (jerk_max dt) samples, at most {MAX_JERK_SAMPLES}")

    def model_lag(self, dt: float) -> float:
        """The lag the controller's model gives this drive, s: the speed loop's, and for a
        jerk limit the moving average's mean delay ``(n - 1) dt / 2`` (a first-order lag
        of the same mean delay stands in for it, so that the regulator is designed with
        the delay in its loop).

        Parameters
        ----------
        dt : float
            Sample time, s.

        Returns
        -------
        float
        """
        return self.lag + (self.jerk_samples(dt) - 1) * dt / 2.0

    def ramp(self, previous, requested, dt: float):
        """The set-point the ramp generator reaches at the end of a sample.

        Parameters
        ----------
        previous : array_like
            Set-point at the sample's start, m/s (within ``v_max``).
        requested : array_like
            Requested set-point, m/s; NaN is taken as a request to hold ``previous``.
        dt : float
            Sample time, s.

        Returns
        -------
        ndarray
            ``previous`` moved toward ``requested`` by at most ``a_max dt``, within
            ``[-v_max, v_max]``, m/s.
        """
        prev = np.asarray(previous, float)
        req = np.where(np.isfinite(requested), requested, prev)
        step = self.a_max * dt
        return np.clip(np.clip(req, prev - step, prev + step), -self.v_max, self.v_max)

    def advance(self, x, v, a, r0, r1, dt: float):
        """The trolley's state at the end of a sample, exactly.

        Parameters
        ----------
        x, v, a : array_like
            Position (m), speed (m/s) and acceleration (m/s^2) at the sample's start.
        r0, r1 : array_like
            Set-point at its start and end (after :meth:`ramp`), m/s.
        dt : float
            Sample time, s.

        Returns
        -------
        x, v, a : ndarray
            At the sample's end.
        alpha, beta : ndarray
            The acceleration over the sample is ``alpha + beta exp(-s / lag)`` (``beta =
            0`` without lag), s from the sample's start.
        """
        alpha = (np.asarray(r1, float) - r0) / dt
        x = np.asarray(x, float)
        if self.lag == 0.0:
            beta = np.zeros_like(alpha)
            return (x + _position_step(v, alpha, beta, dt, 0.0, 1.0),
                    v + _speed_step(alpha, beta, dt, 0.0, 1.0), alpha, alpha, beta)
        beta = np.asarray(a, float) - alpha
        decay, one_minus = self._decay(dt)
        return (x + _position_step(v, alpha, beta, dt, self.lag, one_minus),
                v + _speed_step(alpha, beta, dt, self.lag, one_minus),
                alpha + beta * decay, alpha, beta)

    def _decay(self, dt: float):
        """exp(-dt/lag) and 1 - exp(-dt/lag), the same for every sample."""
        return np.exp(-dt / self.lag), -np.expm1(-dt / self.lag)

    def ramp_sequence(self, previous: float, requested, dt: float) -> np.ndarray:
        """:meth:`ramp` over a sequence of samples, for one lane: the same numbers.

        Parameters
        ----------
        previous : float
            Set-point before the first sample, m/s.
        requested : array_like, shape (K,)
            Requested set-point of each sample, m/s (NaN: hold).
        dt : float
            Sample time, s.

        Returns
        -------
        ndarray, shape (K,)
            The set-point at the end of each sample, m/s.
        """
        step = self.a_max * dt
        v_max = self.v_max
        req = np.asarray(requested, float).ravel()
        prev_of = np.concatenate([[float(previous)], req[:-1]])
        # a sequence the ramp passes unchanged (each request within reach of the one before
        # and within the speed limit, none NaN) is its own answer: the loop below gives it
        # back number for number
        if np.all((req >= prev_of - step) & (req <= prev_of + step) & (np.abs(req) <= v_max)):
            return req.copy()
        prev = float(previous)
        out = np.empty(req.size)
        for i, r in enumerate(req.tolist()):
            if not math.isfinite(r):
                r = prev
            lo, hi = prev - step, prev + step
            r = lo if r < lo else (hi if r > hi else r)  # np.clip, for one number
            prev = out[i] = -v_max if r < -v_max else (v_max if r > v_max else r)
        return out

    def run(self, setpoints, dt: float):
        """:meth:`advance` over a run from rest, for one lane: the same numbers.

        Parameters
        ----------
        setpoints : array_like, shape (K,)
            The ramped set-point at the end of each sample (:meth:`ramp_sequence`), m/s; the
            set-point before the first is 0.
        dt : float
            Sample time, s.

        Returns
        -------
        x, v, a : ndarray, shape (K,)
            Position (m), speed (m/s) and acceleration (m/s^2) at the start of each sample.
        alpha, beta : ndarray, shape (K - 1,)
            As :meth:`advance`, for every sample but the last.
        """
        r = np.asarray(setpoints, float).ravel()
        K = r.size
        x, v, a = np.zeros(K), np.zeros(K), np.zeros(K)
        alpha = np.diff(r, prepend=0.0)[:-1] / dt
        beta = np.zeros(alpha.size)
        tau, one_minus = self.lag, 1.0
        if tau == 0.0:
            a[1:] = alpha
        else:
            decay, one_minus = (float(c) for c in self._decay(dt))
            ak = 0.0
            for k, al in enumerate(alpha.tolist()):  # the one recurrence that is not a sum
                be = beta[k] = ak - al
                a[k + 1] = ak = al + be * decay
        # speed and position are running sums of their steps, and np.cumsum adds in order,
        # as the sample-by-sample advance does
        np.cumsum(_speed_step(alpha, beta, dt, tau, one_minus), out=v[1:])
        np.cumsum(_position_step(v[:-1], alpha, beta, dt, tau, one_minus), out=x[1:])
        return x, v, a, alpha, beta


# One expression for arrays and for floats, so that a lane stepped alone, a batch and a run
# ahead agree bit for bit. Over a sample the acceleration is alpha + beta exp(-s / tau)
# (beta = 0 without lag; one_minus = 1 - exp(-dt / tau)).
def _speed_step(alpha, beta, dt, tau, one_minus):
    return alpha * dt + beta * tau * one_minus


def _position_step(v, alpha, beta, dt, tau, one_minus):
    return v * dt + 0.5 * alpha * dt * dt + beta * tau * (dt - tau * one_minus)
