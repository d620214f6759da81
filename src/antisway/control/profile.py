"""Rigid-body set-point profiles for the runtime controller, planned from any state.

A :class:`Profile` is the time-optimal move of a double integrator (speed ``u``, position
``s``) from its state now to rest at a target, within ``|u| <= v`` and ``|u'| <= a``: at
most three phases of constant acceleration (toward a peak speed, a cruise, a ramp to
rest). It starts from any speed, so a new target or new limits can be taken mid-move
without a jump in position or speed; from a speed above ``v`` (a lowered limit) it first
slows to ``v``. The arithmetic is plain floating point in a fixed order, written the same
way in the generated C (:mod:`antisway.export.c_runtime`), so the two agree to rounding.
"""
from __future__ import annotations

import math

__all__ = ["Profile", "follow_speed"]


class Profile:
    """The time-optimal move from ``(s0, u0)`` at time ``t0`` to rest at ``target``.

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
        self.t0, self.s0, self.u0, self.target = t0, s0, u0, target
        d = target - s0
        stop = u0 * abs(u0) / (2.0 * a)
        e = d - stop
        if e == 0.0:
            # braking alone lands on the target
            sgn = 1.0 if u0 > 0.0 else -1.0
            self.acc = (-sgn * a, 0.0, 0.0)
            self.dur = (abs(u0) / a, 0.0, 0.0)
        else:
            sgn = 1.0 if e > 0.0 else -1.0
            peak2 = a * sgn * d + 0.5 * u0 * u0
            peak = math.sqrt(peak2 if peak2 > 0.0 else 0.0)
            vp = sgn * (peak if peak < v else v)
            t1 = abs(vp - u0) / a
            d1 = 0.5 * (u0 + vp) * t1
            t3 = abs(vp) / a
            d3 = 0.5 * vp * t3
            d2 = d - d1 - d3
            t2 = d2 / vp if vp != 0.0 else 0.0
            self.acc = ((a if vp > u0 else -a), 0.0, -sgn * a)
            self.dur = (t1, t2 if t2 > 0.0 else 0.0, t3)
        self.t_end = t0 + self.dur[0] + self.dur[1] + self.dur[2]

    def at(self, t: float):
        """Position (m) and speed (m/s) at time ``t`` (s); the target at rest from the end."""
        if t >= self.t_end:
            return self.target, 0.0
        s, u, rem = self.s0, self.u0, t - self.t0
        for i in range(3):
            if rem <= 0.0:
                break
            h = self.dur[i] if rem > self.dur[i] else rem
            s += u * h + 0.5 * self.acc[i] * h * h
            u += self.acc[i] * h
            rem -= h
        return s, u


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
    step = a * dt
    du = request - u
    du = step if du > step else (-step if du < -step else du)
    u1 = u + du
    return s + 0.5 * (u + u1) * dt, u1
