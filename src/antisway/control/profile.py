"""Rigid-body set-point profiles for the runtime controller, planned from any state.

A :class:`Profile` is the time-optimal move of a double integrator (speed ``u``, position
``s``) from its state now to rest at a target, within ``|u| <= v`` and ``|u'| <= a``: at
most three phases of constant acceleration (toward a peak speed, a cruise, a ramp to
rest). It starts from any speed, so a new target or new limits can be taken mid-move
without a jump in position or speed; from a speed above ``v`` (a lowered limit) it first
slows to ``v``.

The arithmetic is written once, as kernels in the subset of
:mod:`antisway.export.one_source` that the exported C and Structured Text print:
:func:`rigid_plan` writes a profile's 11 numbers (:data:`PROFILE_LAYOUT`),
:func:`rigid_at` reads its position or speed at a time, and :func:`ramp_position`
and :func:`ramp_speed` are one sample of the speed follower.
"""
from __future__ import annotations

from math import sqrt

__all__ = ["Profile", "follow_speed", "PROFILE_LAYOUT", "rigid_plan", "rigid_at",
           "ramp_position", "ramp_speed"]

#: A profile's numbers in order: start time s, start position m, start speed m/s, target
#: m, the three phases' accelerations m/s^2, their durations s, and the end time s.
PROFILE_LAYOUT = ("t0", "s0", "u0", "target", "acc0", "acc1", "acc2", "dur0", "dur1", "dur2",
                  "t_end")


def rigid_plan(prof: list[float], t0: float, s0: float, u0: float, target: float, v: float,
               a: float) -> None:
    """The time-optimal move from ``(s0, u0)`` at ``t0`` to rest at ``target``, into
    ``prof``.

    Parameters
    ----------
    prof : list of float, shape (11,)
        Set to the profile's numbers (:data:`PROFILE_LAYOUT`).
    t0 : float
        s.
    s0, u0 : float
        Position (m) and speed (m/s) at ``t0``.
    target : float
        m.
    v, a : float
        Speed and acceleration limits, m/s and m/s^2, > 0.
    """
    prof[0] = t0
    prof[1] = s0
    prof[2] = u0
    prof[3] = target
    d = target - s0
    stop = u0 * abs(u0) / (2.0 * a)
    e = d - stop
    if e == 0.0:
        # braking alone lands on the target
        sgn = -1.0
        if u0 > 0.0:
            sgn = 1.0
        prof[4] = -sgn * a
        prof[5] = 0.0
        prof[6] = 0.0
        prof[7] = abs(u0) / a
        prof[8] = 0.0
        prof[9] = 0.0
    else:
        sgn = -1.0
        if e > 0.0:
            sgn = 1.0
        peak2 = a * sgn * d + 0.5 * u0 * u0
        root = 0.0
        if peak2 > 0.0:
            root = peak2
        peak = sqrt(root)
        vp = v
        if peak < v:
            vp = peak
        vp = sgn * vp
        t1 = abs(vp - u0) / a
        d1 = 0.5 * (u0 + vp) * t1
        t3 = abs(vp) / a
        d3 = 0.5 * vp * t3
        d2 = d - d1 - d3
        t2 = 0.0
        if vp != 0.0:
            t2 = d2 / vp
        prof[4] = -a
        if vp > u0:
            prof[4] = a
        prof[5] = 0.0
        prof[6] = -sgn * a
        prof[7] = t1
        prof[8] = 0.0
        if t2 > 0.0:
            prof[8] = t2
        prof[9] = t3
    prof[10] = t0 + prof[7] + prof[8] + prof[9]


def rigid_at(prof: list[float], tq: float, speed: bool) -> float:
    """The profile's position at time ``tq`` (its target from its end on), or its speed
    (0 from its end on).

    Parameters
    ----------
    prof : list of float, shape (11,)
        As :func:`rigid_plan` wrote it.
    tq : float
        s.
    speed : bool
        The speed (m/s) rather than the position (m).

    Returns
    -------
    float
    """
    s = prof[3]
    u = 0.0
    if not tq >= prof[10]:
        s = prof[1]
        u = prof[2]
        rem = tq - prof[0]
        for i in range(3):
            if not rem <= 0.0:
                h = rem
                if rem > prof[7 + i]:
                    h = prof[7 + i]
                s += u * h + 0.5 * prof[4 + i] * h * h
                u += prof[4 + i] * h
                rem -= h
    out = s
    if speed:
        out = u
    return out


def ramp_speed(u: float, request: float, a: float, dt: float) -> float:
    """One sample of the speed follower: the speed moved toward ``request`` by at most
    ``a dt``.

    Parameters
    ----------
    u, request : float
        The speed and the speed asked for, m/s.
    a : float
        m/s^2.
    dt : float
        s.

    Returns
    -------
    float
        m/s.
    """
    most = a * dt
    du = request - u
    if du > most:
        du = most
    elif du < -most:
        du = -most
    return u + du


def ramp_position(s: float, u: float, request: float, a: float, dt: float) -> float:
    """The position at the end of the follower's sample: :func:`ramp_speed`'s ramp
    integrated exactly.

    Parameters
    ----------
    s, u, request : float
        The position (m), the speed and the speed asked for (m/s).
    a : float
        m/s^2.
    dt : float
        s.

    Returns
    -------
    float
        m.
    """
    u1 = ramp_speed(u, request, a, dt)
    return s + 0.5 * (u + u1) * dt


class Profile:
    """The time-optimal move from ``(s0, u0)`` at time ``t0`` to rest at ``target``
    (:func:`rigid_plan`).

    Parameters
    ----------
    t0 : float
        Start time, s.
    s0, u0 : float
        Position (m) and speed (m/s) at ``t0``.
    target : float
        m.
    v, a : float
        Speed and acceleration limits, m/s and m/s^2, > 0.
    """

    def __init__(self, t0: float, s0: float, u0: float, target: float, v: float, a: float):
        self.numbers = [0.0] * len(PROFILE_LAYOUT)
        rigid_plan(self.numbers, float(t0), float(s0), float(u0), float(target), float(v),
                   float(a))

    t0 = property(lambda self: self.numbers[0], doc="Start time, s.")
    target = property(lambda self: self.numbers[3], doc="Where it rests, m.")
    acc = property(lambda self: tuple(self.numbers[4:7]), doc="The phases' accelerations, m/s^2.")
    dur = property(lambda self: tuple(self.numbers[7:10]), doc="The phases' durations, s.")
    t_end = property(lambda self: self.numbers[10], doc="End time, s.")

    def at(self, t: float):
        """Position (m) and speed (m/s) at time ``t`` (s); the target at rest from the end."""
        t = float(t)
        return rigid_at(self.numbers, t, False), rigid_at(self.numbers, t, True)


def follow_speed(s: float, u: float, request: float, a: float, dt: float):
    """One sample of a speed follower: the speed moves toward ``request`` at no more than
    ``a`` (a linear ramp), the position integrates it exactly.

    Parameters
    ----------
    s, u : float
        Position (m) and speed (m/s) at the sample's start.
    request : float
        Speed asked for, m/s.
    a : float
        Acceleration limit, m/s^2.
    dt : float
        Sample time, s.

    Returns
    -------
    s, u : float
        Position (m) and speed (m/s) at the sample's end.
    """
    return ramp_position(s, u, request, a, dt), ramp_speed(u, request, a, dt)
