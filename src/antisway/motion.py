"""Trolley moves and shaped commands, kept exact as piecewise-linear accelerations.

A command is a sequence of segments ``[t_i, t_{i+1})`` on which the trolley acceleration
is ``a_i + j_i (t - t_i)`` (m/s^2; ``j_i`` the jerk, m/s^3); after the last breakpoint it is
zero. Trapezoidal moves have ``j = 0`` (piecewise constant); S-curves ramp linearly.
Convolving with a shaper keeps that form, so shaped commands stay exact: no sampling.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._validate import non_negative, positive
from .constants import TIME_MERGE as _MERGE
from .shapers import Shaper

__all__ = ["AccelCommand", "TrapezoidalMove", "SCurveMove", "as_command", "shape", "HoistMove"]


@dataclass(frozen=True, eq=False)
class AccelCommand:
    """Piecewise-linear trolley acceleration starting and ending at rest.

    Parameters
    ----------
    breakpoints : array_like, shape (m + 1,)
        Segment boundaries, s, ascending from 0.
    accel : array_like, shape (m,)
        Acceleration at each segment's start, m/s^2.
    jerk : array_like, shape (m,)
        Its slope over the segment, m/s^3.
    name : str
        For display.

    Raises
    ------
    ValueError
        Shapes that do not match, non-finite values or breakpoints not ascending from 0.
    """

    breakpoints: np.ndarray
    accel: np.ndarray
    jerk: np.ndarray
    name: str = ""

    def __post_init__(self):
        bp = np.asarray(self.breakpoints, float)
        a = np.asarray(self.accel, float)
        j = np.asarray(self.jerk, float)
        if bp.ndim != 1 or bp.size < 1 or a.shape != (bp.size - 1,) or j.shape != a.shape:
            raise ValueError("breakpoints must have one more entry than accel and jerk")
        if bp[0] != 0 or np.any(np.diff(bp) <= 0) or not np.all(np.isfinite(bp)):
            raise ValueError("breakpoints must start at 0 s and ascend strictly")
        for arr in (bp, a, j):
            arr.setflags(write=False)
        object.__setattr__(self, "breakpoints", bp)
        object.__setattr__(self, "accel", a)
        object.__setattr__(self, "jerk", j)

    @classmethod
    def zero(cls, duration: float = 0.0) -> "AccelCommand":
        """No motion (for free swing from an initial state)."""
        if duration <= 0:
            return cls(np.zeros(1), np.zeros(0), np.zeros(0), "rest")
        return cls(np.array([0.0, duration]), np.zeros(1), np.zeros(1), "rest")

    @property
    def end_time(self) -> float:
        """When the command is over (acceleration zero from then on), s."""
        return float(self.breakpoints[-1])

    def segment_values(self, starts) -> tuple[np.ndarray, np.ndarray]:
        """(acceleration, jerk) just after each time in ``starts`` (right limits)."""
        starts = np.asarray(starts, float)
        idx = np.searchsorted(self.breakpoints, starts + _MERGE, side="right") - 1
        inside = (idx >= 0) & (idx < self.accel.size)
        k = np.clip(idx, 0, max(self.accel.size - 1, 0))
        if self.accel.size == 0:
            return np.zeros_like(starts), np.zeros_like(starts)
        tau = starts - self.breakpoints[k]
        a = np.where(inside, self.accel[k] + self.jerk[k] * tau, 0.0)
        j = np.where(inside, self.jerk[k], 0.0)
        return a, j

    def _knots(self):
        """Velocity and position at every breakpoint (the move starts at rest at x = 0)."""
        h = np.diff(self.breakpoints)
        dv = self.accel * h + self.jerk * h * h / 2
        v = np.concatenate([[0.0], np.cumsum(dv)])
        dx = v[:-1] * h + self.accel * h * h / 2 + self.jerk * h**3 / 6
        x = np.concatenate([[0.0], np.cumsum(dx)])
        return v, x

    def evaluate(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Acceleration (m/s^2), velocity (m/s) and position (m) at times ``t`` (s)."""
        t = np.asarray(t, float)
        v_k, x_k = self._knots()
        if self.accel.size == 0:
            z = np.zeros_like(t)
            return z, z.copy(), z.copy()
        idx = np.clip(np.searchsorted(self.breakpoints, t, side="right") - 1, 0, self.accel.size)
        after = idx >= self.accel.size
        k = np.minimum(idx, self.accel.size - 1)
        tau = np.where(after, 0.0, t - self.breakpoints[k])
        a0, j0 = self.accel[k], self.jerk[k]
        acc = np.where(after | (t < 0), 0.0, a0 + j0 * tau)
        vel = np.where(after, v_k[-1], v_k[k] + a0 * tau + j0 * tau**2 / 2)
        pos = np.where(after, x_k[-1] + v_k[-1] * (t - self.end_time),
                       x_k[k] + v_k[k] * tau + a0 * tau**2 / 2 + j0 * tau**3 / 6)
        return acc, vel, pos

    @property
    def peak_accel(self) -> float:
        """The largest magnitude of the acceleration, m/s^2 (linear within each segment, so
        at a segment's start or end)."""
        if self.accel.size == 0:
            return 0.0
        ends = self.accel + self.jerk * np.diff(self.breakpoints)
        return float(np.max(np.abs(np.concatenate([self.accel, ends]))))

    @property
    def largest_step(self) -> float:
        """The largest jump of the acceleration at a breakpoint, from and to rest included,
        m/s^2 (0 for a jerk-limited command)."""
        if self.accel.size == 0:
            return 0.0
        ends = self.accel + self.jerk * np.diff(self.breakpoints)
        return float(np.max(np.abs(np.concatenate([self.accel, [0.0]])
                                   - np.concatenate([[0.0], ends]))))

    @property
    def final_velocity(self) -> float:
        return float(self._knots()[0][-1])

    @property
    def final_position(self) -> float:
        return float(self._knots()[1][-1])

    def sample(self, dt: float, t_end: float | None = None):
        """(t, acceleration, velocity, position) on the grid ``k dt`` up to ``t_end``."""
        dt = positive("dt", dt, allow_array=False)
        t_end = self.end_time if t_end is None else t_end
        t = dt * np.arange(int(np.floor(t_end / dt + 1e-9)) + 1)
        return (t, *self.evaluate(t))


@dataclass(frozen=True)
class TrapezoidalMove:
    """Trapezoidal velocity: ramp up for ``accel_time``, cruise, ramp down.

    Travels ``distance`` m in ``move_time`` s with cruise speed
    ``distance / (move_time - accel_time)`` (the ramps are inside the move).

    Parameters
    ----------
    distance : float
        m, > 0.
    move_time : float
        s, > 0.
    accel_time : float
        Ramp time, s, in (0, move_time / 2].

    Raises
    ------
    ValueError
        A value that is not finite and positive, or a ramp longer than half the move.
    """

    distance: float
    move_time: float
    accel_time: float

    def __post_init__(self):
        positive("distance", self.distance, allow_array=False)
        positive("move_time", self.move_time, allow_array=False)
        positive("accel_time", self.accel_time, allow_array=False)
        if self.accel_time > self.move_time / 2:
            raise ValueError(f"accel_time must lie in (0, move_time/2 = {self.move_time / 2:g}] s "
                             f"(got {self.accel_time!r})")

    @classmethod
    def from_limits(cls, distance: float, v_max: float, a_max: float) -> "TrapezoidalMove":
        """The fastest move within speed ``v_max`` (m/s) and acceleration ``a_max`` (m/s^2)."""
        d = positive("distance", distance, allow_array=False)
        v = positive("v_max", v_max, allow_array=False)
        a = positive("a_max", a_max, allow_array=False)
        if d >= v * v / a:
            return cls(d, d / v + v / a, v / a)
        ta = np.sqrt(d / a)  # triangular: never reaches v_max
        return cls(d, 2 * ta, ta)

    @property
    def cruise_speed(self) -> float:
        return self.distance / (self.move_time - self.accel_time)

    @property
    def peak_accel(self) -> float:
        return self.cruise_speed / self.accel_time

    def command(self) -> AccelCommand:
        T, ta, a = self.move_time, self.accel_time, self.peak_accel
        if np.isclose(2 * ta, T, rtol=0, atol=_MERGE):
            return AccelCommand(np.array([0, ta, T]), np.array([a, -a]), np.zeros(2), "trapezoid")
        return AccelCommand(np.array([0, ta, T - ta, T]), np.array([a, 0.0, -a]), np.zeros(3),
                            "trapezoid")


@dataclass(frozen=True)
class SCurveMove:
    """Jerk-limited move: a :class:`TrapezoidalMove` whose ramps rise and fall linearly.

    Parameters
    ----------
    distance : float
        m, > 0.
    move_time : float
        s, > 0.
    accel_time : float
        Ramp time, s, in (0, move_time / 2].
    jerk_time : float
        Time the acceleration takes to rise or fall within a ramp, s, in
        (0, accel_time / 2].

    Raises
    ------
    ValueError
        A value out of its range.
    """

    distance: float
    move_time: float
    accel_time: float
    jerk_time: float

    def __post_init__(self):
        TrapezoidalMove(self.distance, self.move_time, self.accel_time)
        positive("jerk_time", self.jerk_time, allow_array=False)
        if self.jerk_time > self.accel_time / 2:
            raise ValueError(f"jerk_time must lie in (0, accel_time/2 = {self.accel_time / 2:g}] s "
                             f"(got {self.jerk_time!r})")

    @classmethod
    def from_limits(cls, distance: float, v_max: float, a_max: float,
                    jerk_max: float) -> "SCurveMove":
        """The fastest rest-to-rest move within speed, acceleration and jerk limits.

        Parameters
        ----------
        distance : float
            m, > 0.
        v_max, a_max, jerk_max : float
            m/s, m/s^2 and m/s^3, > 0.

        Returns
        -------
        SCurveMove
            Cruising at ``v_max`` where the distance allows, else at the highest speed whose
            two ramps cover it; each ramp at ``a_max`` where the speed allows, else a
            triangle of acceleration at ``jerk_max``.
        """
        d = positive("distance", distance, allow_array=False)
        v = positive("v_max", v_max, allow_array=False)
        a = positive("a_max", a_max, allow_array=False)
        J = positive("jerk_max", jerk_max, allow_array=False)

        if v * cls.ramp(v, a, J)[0] > d:  # the two ramps alone are longer than the move
            v = 0.5 * (-a * a / J + np.sqrt(a ** 4 / J ** 2 + 4 * a * d))
            if v < a * a / J:  # nor is a_max reached
                v = (d * d * J / 4) ** (1 / 3)
        ta, peak = cls.ramp(v, a, J)
        return cls(d, 2 * ta + max(d / v - ta, 0.0), ta, min(peak / J, ta / 2))

    @staticmethod
    def ramp(speed: float, a_max: float, jerk_max: float) -> tuple[float, float]:
        """The fastest jerk-limited ramp from rest to ``speed``.

        Parameters
        ----------
        speed, a_max, jerk_max : float
            m/s, m/s^2 and m/s^3, > 0.

        Returns
        -------
        (float, float)
            Its time, s, and its peak acceleration, m/s^2 (``a_max``, or less where the
            speed is reached first).
        """
        peak = min(a_max, float(np.sqrt(speed * jerk_max)))
        return speed / peak + peak / jerk_max, peak

    @property
    def cruise_speed(self) -> float:
        return self.distance / (self.move_time - self.accel_time)

    @property
    def peak_accel(self) -> float:
        return self.cruise_speed / (self.accel_time - self.jerk_time)

    def command(self) -> AccelCommand:
        T, ta, tj, a = self.move_time, self.accel_time, self.jerk_time, self.peak_accel
        J = a / tj
        ramp_t = [0, tj, ta - tj]
        ramp_a = [0.0, a, a]
        ramp_j = [J, 0.0, -J]
        bp = ramp_t + [ta] + [T - ta, T - ta + tj, T - tj] + [T]
        acc = ramp_a + [0.0] + [0.0, -a, -a]
        jerk = ramp_j + [0.0] + [-J, 0.0, J]
        bp, acc, jerk = np.array(bp, float), np.array(acc), np.array(jerk)
        keep = np.diff(bp) > _MERGE  # drop empty hold / cruise phases
        return AccelCommand(np.concatenate([[0.0], bp[1:][keep]]), acc[keep], jerk[keep], "s-curve")


def as_command(move) -> AccelCommand:
    """The trolley command of a move.

    Parameters
    ----------
    move : AccelCommand or object with ``command()``
        A command, or a move (trapezoid, S-curve, planned move) that makes one.

    Returns
    -------
    AccelCommand

    Raises
    ------
    ValueError
        Neither a command nor a move.
    """
    if isinstance(move, AccelCommand):
        return move
    if hasattr(move, "command"):
        return move.command()
    raise ValueError(f"move must be an AccelCommand or a move with .command() (got {type(move)!r})")


def shape(move, shaper: Shaper) -> AccelCommand:
    """A move convolved with a shaper's impulses, exactly (the result is piecewise linear).

    Parameters
    ----------
    move : TrapezoidalMove, SCurveMove or AccelCommand
    shaper : Shaper

    Returns
    -------
    AccelCommand
        Ends at the move's end plus the shaper's duration; the trolley stops where the move
        does, since the amplitudes sum to 1.
    """
    ref = as_command(move)
    if not isinstance(shaper, Shaper):
        raise ValueError(f"shaper must be a Shaper (got {type(shaper)!r})")
    bp = np.unique((ref.breakpoints[:, None] + shaper.times[None, :]).ravel())
    bp = bp[np.concatenate([[True], np.diff(bp) > _MERGE])]
    starts = bp[:-1]
    acc = np.zeros(starts.size)
    jerk = np.zeros(starts.size)
    local = starts[None, :] - shaper.times[:, None]  # every impulse's delayed time, at once
    a_all, j_all = ref.segment_values(local)
    a_all = np.where(local >= -_MERGE, a_all, 0.0)
    j_all = np.where(local >= -_MERGE, j_all, 0.0)
    for i, amp in enumerate(shaper.amplitudes):  # summed in impulse order, as one by one
        acc += amp * a_all[i]
        jerk += amp * j_all[i]
    name = f"{ref.name}+{shaper.name}" if shaper.name else ref.name
    return AccelCommand(bp, acc, jerk, name)


@dataclass(frozen=True)
class HoistMove:
    """Rope paid out or hauled in with a trapezoidal rope speed.

    Any object with ``length(t)``, ``speed(t)`` and ``accel(t)`` (vectorised, SI units) can
    stand in for it in :func:`antisway.simulation.simulate.simulate`; an optional ``breakpoints``
    attribute lists the times where its acceleration jumps.

    Parameters
    ----------
    start_length, end_length : float
        Rope length before and after, m, > 0.
    move_time : float
        Duration of the rope's motion, s, > 0.
    accel_time : float
        Ramp time of the rope speed, s, in (0, move_time / 2].
    start : float
        When the rope starts moving, s, >= 0.

    Raises
    ------
    ValueError
        A value out of its range.
    """

    start_length: float
    end_length: float
    move_time: float
    accel_time: float
    start: float = 0.0

    def __post_init__(self):
        positive("start_length", self.start_length, allow_array=False)
        positive("end_length", self.end_length, allow_array=False)
        if self.start_length != self.end_length:
            TrapezoidalMove(abs(self.end_length - self.start_length), self.move_time,
                            self.accel_time)

        object.__setattr__(self, "start", non_negative("start", self.start))

    @classmethod
    def from_limits(cls, start_length: float, end_length: float, speed: float, accel: float,
                    start: float = 0.0) -> "HoistMove":
        """The fastest hoist within rope ``speed`` (m/s) and ``accel`` (m/s^2)."""
        d = abs(float(end_length) - float(start_length))
        if d == 0:
            return cls(start_length, end_length, 1.0, 0.5, start)
        m = TrapezoidalMove.from_limits(d, speed, accel)
        return cls(start_length, end_length, m.move_time, m.accel_time, start)

    @property
    def end_time(self) -> float:
        return float(self.start + self.move_time)

    def rope_command(self) -> AccelCommand:
        """The rope's acceleration (m/s^2) as a piecewise-linear command from t = 0."""
        delta = self.end_length - self.start_length
        if delta == 0:
            return AccelCommand.zero(self.end_time)
        base = TrapezoidalMove(abs(delta), self.move_time, self.accel_time).command()
        sign = np.sign(delta)
        if self.start > 0:
            return AccelCommand(np.concatenate([[0.0], self.start + base.breakpoints]),
                                np.concatenate([[0.0], sign * base.accel]),
                                np.concatenate([[0.0], sign * base.jerk]), "hoist")
        return AccelCommand(base.breakpoints, sign * base.accel, sign * base.jerk, "hoist")

    @property
    def breakpoints(self) -> np.ndarray:
        return self.rope_command().breakpoints

    def length(self, t) -> np.ndarray:
        """Rope length at times ``t`` (s), m."""
        return self.start_length + self.rope_command().evaluate(t)[2]

    def speed(self, t) -> np.ndarray:
        """Rope speed (m/s, positive paying out)."""
        return self.rope_command().evaluate(t)[1]

    def accel(self, t) -> np.ndarray:
        """Rope acceleration, m/s^2."""
        return self.rope_command().evaluate(t)[0]

    @property
    def min_length(self) -> float:
        return float(min(self.start_length, self.end_length))
