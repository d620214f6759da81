"""The drive controller's hoist written once: one sample of its set-point, as a kernel
that :class:`~antisway.control.runtime.RuntimeController` runs and
:mod:`antisway.export.one_source` prints as C and as Structured Text.

In mode 0 the hoist follows a rigid profile (:func:`~antisway.control.profile.rigid_plan`)
to its target, re-planned when the target changes; in mode 1 it ramps to the operator's
speed and brakes onto the end of the rope range in time; a stop brakes it at ``hoist_a``.
The set-point sent moves by at most ``hoist_a dt`` a sample and stays within
``hoist_v``. A crane whose hoist is not commanded (``hoist_v = 0``) sends 0 and refuses a
request to move it. An unknown mode code keeps the mode in force.
"""
from .profile import ramp_position, ramp_speed, rigid_at, rigid_plan

__all__ = ["HOIST_STATE", "hoist_step"]

#: The hoist's numbers in ``hz``: its reference m, the reference's speed m/s, its target m
#: and the set-point sent m/s; in ``hm``: the mode in force and whether a profile is planned.
HOIST_STATE = (("position", "speed", "target", "setpoint"), ("mode", "planned"))


def _plan_to_target(target_in: float, t_now: float, hoist_v: float, hoist_a: float,
                    rope_lo: float, rope_hi: float, hz: list[float], hm: list[int],
                    prof: list[float]) -> int:
    """Mode 0: the profile re-planned to a new target in the rope range, or kept (planned
    to the target in force if there is none); 1 when the target was refused."""
    refused = 0
    if target_in - target_in == 0.0 and rope_lo <= target_in and target_in <= rope_hi:
        if hm[1] == 0 or target_in != hz[2]:
            hz[2] = target_in
            rigid_plan(prof, t_now, hz[0], hz[1], target_in, hoist_v, hoist_a)
            hm[1] = 1
    else:
        if target_in == target_in:  # NaN: no target this sample
            refused = 1
        if hm[1] == 0:
            rigid_plan(prof, t_now, hz[0], hz[1], hz[2], hoist_v, hoist_a)
            hm[1] = 1
    return refused


def _speed_asked(speed_in: float, hoist_v: float) -> float:
    """The operator's speed ``speed_in`` (m/s) within ``hoist_v``; 0 if it is not finite."""
    req = 0.0
    if speed_in - speed_in == 0.0:
        req = speed_in
    if req > hoist_v:
        req = hoist_v
    elif req < -hoist_v:
        req = -hoist_v
    return req


def _sent(h1: float, h0: float, setpoint: float, dt: float, hoist_v: float,
          hoist_a: float) -> float:
    """The set-point sent for a reference from ``h0`` to ``h1`` m over the sample: moved
    from ``setpoint`` by at most ``hoist_a dt`` and within ``hoist_v``, m/s."""
    sp = (h1 - h0) / dt
    most = hoist_a * dt
    lo_s = setpoint - most
    hi_s = setpoint + most
    if sp < lo_s:
        sp = lo_s
    elif sp > hi_s:
        sp = hi_s
    if sp < -hoist_v:
        sp = -hoist_v
    elif sp > hoist_v:
        sp = hoist_v
    return sp


def hoist_step(mode_in: int, target_in: float, speed_in: float, stop: bool, t_now: float,
               dt: float, hoist_v: float, hoist_a: float, rope_lo: float, rope_hi: float,
               hz: list[float], hm: list[int], prof: list[float], brake: list[float]) -> int:
    """One sample of the hoist (see the module's docstring).

    Parameters
    ----------
    mode_in, target_in, speed_in : int, float, float
        The mode asked for (0 to ``target_in`` m, 1 at ``speed_in`` m/s; another code is
        refused and the mode in force kept); NaN: no request this sample.
    stop : bool
    t_now, dt, hoist_v, hoist_a, rope_lo, rope_hi : float
        The sample's time and length (s), the hoist's limits (m/s, m/s^2; ``hoist_v`` 0:
        not commanded) and the rope range (m).
    hz, hm, prof, brake : list
        The hoist's state (:data:`HOIST_STATE`: 4 floats, 2 ints) and its profile (11,
        :data:`~antisway.control.profile.PROFILE_LAYOUT`), one sample on; ``brake``: work
        space (11).

    Returns
    -------
    int
        1 when a command was refused, else 0.
    """
    rejected = 0
    if mode_in == 0 or mode_in == 1:
        hm[0] = mode_in
    else:
        rejected = 1
    mode = hm[0]
    if hoist_v <= 0.0:
        hz[3] = 0.0
        if mode == 0:
            if target_in != hz[0] and target_in == target_in:
                rejected = 1
        elif speed_in != 0.0 and speed_in == speed_in:
            rejected = 1
    else:
        t_next = t_now + dt
        h1 = 0.0
        v1 = 0.0
        if stop:
            hm[1] = 0
            h1 = ramp_position(hz[0], hz[1], 0.0, hoist_a, dt)
            v1 = ramp_speed(hz[1], 0.0, hoist_a, dt)
        elif mode == 0:
            refused = _plan_to_target(target_in, t_now, hoist_v, hoist_a, rope_lo, rope_hi, hz,
                                      hm, prof)
            if refused != 0:
                rejected = 1
            h1 = rigid_at(prof, t_next, False)
            v1 = rigid_at(prof, t_next, True)
        else:
            hm[1] = 0
            if speed_in - speed_in != 0.0:  # not finite: refused, and taken as 0
                rejected = 1
            req = _speed_asked(speed_in, hoist_v)
            # never past the rope range: brake to its end in time
            room = hz[0] - rope_lo
            end = rope_lo
            if hz[1] >= 0.0:
                room = rope_hi - hz[0]
                end = rope_hi
            if hz[1] * hz[1] / (2.0 * hoist_a) + abs(hz[1]) * dt >= room and req * hz[1] >= 0.0:
                rigid_plan(brake, t_now, hz[0], hz[1], end, hoist_v, hoist_a)
                h1 = rigid_at(brake, t_next, False)
                v1 = rigid_at(brake, t_next, True)
            else:
                h1 = ramp_position(hz[0], hz[1], req, hoist_a, dt)
                v1 = ramp_speed(hz[1], req, hoist_a, dt)
            hz[2] = h1
        sp = _sent(h1, hz[0], hz[3], dt, hoist_v, hoist_a)
        hz[0] = h1
        hz[1] = v1
        hz[3] = sp
    return rejected
