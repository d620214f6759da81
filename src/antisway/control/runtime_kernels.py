"""Stages of the drive's controller written once: kernels that
:class:`~antisway.control.runtime.RuntimeController` runs and
:mod:`antisway.export.one_source` prints as C and as Structured Text.

Each keeps to that module's subset (plain arithmetic on scalars and flat arrays, one type
per variable). What is here is the controller's arithmetic in every target; the stages
not yet here are still written three times (Python, ``c_runtime.py``,
``st_controller_body.py``), kept equal by the agreement tests.
"""

from math import sqrt

__all__ = ["limit_setpoint", "accept_limits", "jerk_average", "commands", "stop_hold",
           "rope_rate_offset"]


def _held_stop(out: float, stop_dir: float, r: float) -> float:
    """``out`` while a stop is held: along the stop's direction ``stop_dir`` and no faster
    than the set-point now ``r``, m/s."""
    mag = out * stop_dir
    if mag < 0.0:
        mag = 0.0
    elif mag > abs(r):
        mag = abs(r)
    return stop_dir * mag


def _braking_speed(room: float, a_max: float, dt: float, sign: float) -> float:
    """The largest speed, m/s, from which a sample at it and braking at ``a_max`` come to
    rest within ``room`` m ahead (0 without room), times ``sign`` (the direction)."""
    top = 0.0
    if room > 0.0:
        top = sign * (a_max * (sqrt((dt * dt) + ((2.0 * room) / a_max)) - dt))
    return top


def limit_setpoint(r_req: float, stop: int, r: float, d: float, stop_dir: float,
                   v_max: float, a_max: float, dt: float, runway_lo: float,
                   runway_hi: float, slack: float, limited: list[int]) -> float:
    """The set-point sent this sample, m/s: ``r_req`` within the drive's ramp and speed
    limit, neither reversing nor speeding up while a stop is held, and low enough that
    braking at ``a_max`` from it comes to rest within ``slack`` of the runway.

    Parameters
    ----------
    r_req : float
        The requested set-point, m/s (not finite: 0).
    stop : int
        0 running, 1 a shaped stop, 2 a quick stop (the request taken as 0).
    r : float
        The set-point now, m/s.
    d : float
        The trolley's position the set-points have integrated to, m.
    stop_dir : float
        The direction a stop brakes in, +1 or -1.
    v_max, a_max : float
        The limits in force, m/s and m/s^2.
    dt : float
        The sample, s.
    runway_lo, runway_hi, slack : float
        The runway's ends and how far past one a braking trolley may rest, m.
    limited : list of int, shape (1,)
        Set to 1 when the request was cut by more than rounding, else 0.

    Returns
    -------
    float
    """
    ramp = a_max * dt
    req = 0.0
    if r_req >= -1.7976931348623157e308 and r_req <= 1.7976931348623157e308:
        req = r_req
    if stop == 2:
        req = 0.0
    lo = r - ramp
    hi = r + ramp
    out = req
    if out < lo:
        out = lo
    elif out > hi:
        out = hi
    v = v_max
    over = abs(r) - ramp
    if over > v:
        v = over  # a set-point above a lowered limit comes down at the ramp
    if out < -v:
        out = -v
    elif out > v:
        out = v
    if stop != 0:  # neither reversing nor speeding up while stopping
        out = _held_stop(out, stop_dir, r)
    # the runway, whatever asked for the speed (profile, joystick, regulator): over the
    # sample the drive travels (r + out) dt / 2, and braking at a_max from out then at most
    # out^2 / (2 a_max) + |out| dt / 2; the largest out whose rest lies short of the end
    here = d + ((0.5 * r) * dt)
    top = _braking_speed((runway_hi + slack) - here, a_max, dt, 1.0)
    bottom = _braking_speed(here - (runway_lo - slack), a_max, dt, -1.0)
    if out > top:
        out = top
    elif out < bottom:
        out = bottom
    if out < lo:  # never past the drive's ramp
        out = lo
    elif out > hi:
        out = hi
    limited[0] = 0
    if abs(out - req) > 1e-09:  # a cut of rounding size is no limit
        limited[0] = 1
    return out


def stop_hold(stop: int, fault: bool, r: float, d: float, band: float, runway_lo: float,
              runway_hi: float, hold: list[float]) -> bool:
    """The quick stop's hold: once a ``stop = 2`` has brought the set-point to rest (no
    fault stop in force), the regulator may damp the swing it left, within ``band`` of
    where the trolley came to rest and on the runway, for as long as the stop is held.

    Parameters
    ----------
    stop : int
        The stop in force, 0, 1 or 2.
    fault : bool
        A fault stop is in force (the trolley unmeasured): no hold.
    r : float
        The set-point now, m/s.
    d : float
        Where the set-points sent so far come to rest, m.
    band : float
        How far the hold lets the trolley go either way of where it stopped, m (0: no
        hold, the trolley stands still).
    runway_lo, runway_hi : float
        The runway's ends, m.
    hold : list of float, shape (5,) or longer
        The hold: held (1.0) or not (0.0), where the trolley stopped, and the ends the
        regulator keeps to while held, m; taken on the first sample at rest, when
        ``hold[4]``, the damping's phase
        (:func:`~antisway.control.hold_kernels.hold_rate`), is set to 0.0 (to plan).

    Returns
    -------
    bool
        The hold is in force.
    """
    if stop != 2 or fault:
        hold[0] = 0.0
    elif hold[0] == 0.0 and r == 0.0 and band > 0.0:
        hold[0] = 1.0
        hold[1] = d
        lo = d - band
        if lo < runway_lo:
            lo = runway_lo
        hi = d + band
        if hi > runway_hi:
            hi = runway_hi
        hold[2] = lo
        hold[3] = hi
        hold[4] = 0.0
    return hold[0] != 0.0


def accept_limits(v_req: float, a_req: float, v_now: float, a_now: float, v_floor: float,
                  v_top: float, a_floor: float, a_top: float, r: float, d: float, dt: float,
                  runway_lo: float, runway_hi: float, slack: float, limits: list[float]) -> int:
    """A change of the limits in force, taken or refused: 0 none asked (both NaN) or the
    same, 1 taken (into ``limits``), 2 refused (outside the floors and the design's limits,
    or a speed limit the drive could not stop within on the runway from the set-point now).

    Parameters
    ----------
    v_req, a_req : float
        The limits asked for, m/s and m/s^2 (NaN: the one in force kept).
    v_now, a_now : float
        The limits in force.
    v_floor, v_top, a_floor, a_top : float
        The lowest limits accepted and the design's.
    r, d : float
        The set-point now (m/s) and the position the set-points have integrated to (m).
    dt : float
        The sample, s.
    runway_lo, runway_hi, slack : float
        The runway's ends and how far past one a braking trolley may rest, m.
    limits : list of float, shape (2,)
        The limits taken (speed, acceleration), when the result is 1.

    Returns
    -------
    int
    """
    if not (v_req == v_req) and not (a_req == a_req):
        return 0
    v = v_req
    if not (v_req == v_req):
        v = v_now
    a = a_req
    if not (a_req == a_req):
        a = a_now
    ok = (v >= -1.7976931348623157e308 and v <= 1.7976931348623157e308
          and a >= -1.7976931348623157e308 and a <= 1.7976931348623157e308
          and v_floor <= v and v <= v_top and a_floor <= a and a <= a_top)
    if ok:  # braking at a from the set-point now still rests on the runway
        rest = (d + ((0.5 * r) * dt)) + (((r * abs(r)) / (2.0 * a)) + ((r * dt) * 0.5))
        ok = (runway_lo - slack) <= rest and rest <= (runway_hi + slack)
    if not ok:
        return 2
    if v != v_now or a != a_now:
        limits[0] = v
        limits[1] = a
        return 1
    return 0


def jerk_average(buf: list[float], n: int, slot: int, r_new: float) -> float:
    """The set-point sent under the jerk limit: the average of the last ``n`` set-points,
    ``r_new`` (m/s) written into ``buf`` at ``slot`` first.

    Parameters
    ----------
    buf : list of float, shape (n,)
        The last set-points, m/s.
    n, slot : int
        Their count, and where this sample's goes.
    r_new : float
        m/s.

    Returns
    -------
    float
        m/s.
    """
    buf[slot] = r_new
    total = 0.0
    for q in range(n):
        total += buf[q]
    return total / float(n)


def commands(mode_in: int, target_in: float, speed_in: float, stop_in: int, fault: bool,
             r: float, runway_lo: float, runway_hi: float, cmd: list[float], flags: list[int],
             said: list[int]) -> float:
    """The commands taken: the trolley's mode, its target or the operator's speed, and the
    stop (an unknown stop code, or the fault stop, is a shaped stop: the safe reading of a
    bad signal).

    Parameters
    ----------
    mode_in : int
        0 to the target, 1 at the operator's speed; another code is refused and the mode in
        force kept.
    target_in, speed_in : float
        m (within the runway, else refused; NaN: none this sample) and m/s (not finite:
        refused, and 0).
    stop_in : int
        0 run, 1 stop shaped, 2 stop now.
    fault : bool
        The fault stop is set.
    r : float
        The set-point now, m/s (a stop brakes against its direction).
    runway_lo, runway_hi : float
        m.
    cmd : list of float, shape (2,)
        The target in force (m) and the stop's direction (+1, -1 or 0), one sample on.
    flags : list of int, shape (2,)
        The mode in force and the stop in force (0, 1 or 2), one sample on.
    said : list of int, shape (4,)
        Set to: a command was refused; a command changed (the profile is planned again);
        a stop starts; a quick stop was released (the reference restarts where the
        trolley is). Each 1 or 0.

    Returns
    -------
    float
        The operator's speed asked for, m/s (0 in mode 0).
    """
    said[0] = 0
    said[1] = 0
    said[2] = 0
    said[3] = 0
    if mode_in != 0 and mode_in != 1:
        said[0] = 1
    elif mode_in != flags[0]:
        flags[0] = mode_in
        said[1] = 1
    request = 0.0
    if flags[0] == 0:
        if target_in - target_in == 0.0 and runway_lo <= target_in and target_in <= runway_hi:
            if target_in != cmd[0]:
                cmd[0] = target_in
                said[1] = 1
        elif target_in == target_in:
            said[0] = 1
    elif speed_in - speed_in == 0.0:
        request = speed_in
    else:
        said[0] = 1
    stop = 1
    if stop_in == 0 or stop_in == 1 or stop_in == 2:
        stop = stop_in
    if fault and stop == 0:
        stop = 1
    if stop != 0 and flags[1] == 0:
        said[2] = 1
        cmd[1] = 0.0
        if r > 0.0:
            cmd[1] = 1.0
        elif r < 0.0:
            cmd[1] = -1.0
    if flags[1] != 0 and stop == 0:
        said[1] = 1
        if flags[1] == 2:
            said[3] = 1
    flags[1] = stop
    return request


def rope_rate_offset(shaped: float, rope: float, rope_speed: float, omega: float, dt: float,
                     smooth: float, reset: bool, reset_speed: float, state: list[float]) -> float:
    """The shaped position with the rope's rate taken out of the swing, m.

    In the shaper's phase time, the load's position ``z`` under the trolley's ``X`` obeys
    ``z'' + omega^2 z = omega^2 X`` less a term in the rate of the frequency,
    ``omega' z' / omega``: the shaper cancels the swing of the first, and a rope that
    moves leaves the second's (a few per cent of the unshaped swing at 1.2 m/s).
    Adding ``omega' z_i' / omega^3`` to the trolley's position, with ``z_i`` the load that
    the shaped position alone would swing in phase time (an ideal model of the first mode,
    stepped here), takes it out. With ``omega ~ l^(-1/2)`` that offset is
    ``-(l' / 2 l) z_i' / omega^2``: zero when the rope is still or the load at rest, so
    the arrival stays exact. It reaches the set-point through a first-order lag of
    ``smooth`` s (the hoist's ramps step ``l''``), and is 0 from when it falls within 1 um
    with nothing to add, and while the shaped position rests (so the ideal load does too,
    and the set-point ends where the shaped position ends, on every axis in the same
    sample).

    Parameters
    ----------
    shaped : float
        The rope-following shaper's position, m.
    rope, rope_speed : float
        The rope the shaper follows (m, > 0) and its speed (the hoist's set-point), m/s.
    omega : float
        The first mode's frequency there, rad/s.
    dt, smooth : float
        The sample time and the offset's lag, s.
    reset : bool
        Start the ideal load afresh: at ``shaped``, moving at ``reset_speed`` m/s.
    reset_speed : float
    state : list of float, shape (4,)
        The ideal load's position (m) and speed (m/s), the offset (m) and the last shaped
        position (m); updated.

    Returns
    -------
    float
        m.
    """
    if reset:
        state[0] = shaped
        state[1] = reset_speed
    rest = shaped == state[3]
    if rest:
        # the shaped position at rest: the ideal load with it (a shaped move leaves it so,
        # to the rounding of its steps), and nothing to add
        state[0] = shaped
        state[1] = 0.0
    state[3] = shaped
    rate = 0.0
    if rope > 1.0e-6 and abs(rope_speed) < 1.0e300 and omega > 0.0:
        rate = rope_speed / rope
    w2 = omega * omega
    want = 0.0
    if rate != 0.0:
        want = -0.5 * rate * state[1] / w2
    off = state[2] + (want - state[2]) * (dt / (smooth + dt))
    if rest or (want == 0.0 and abs(off) <= 1.0e-6):
        off = 0.0
    state[2] = off
    # the ideal load, one sample on (semi-implicit Euler: omega dt is a few hundredths)
    acc = w2 * (shaped - state[0]) - 0.5 * rate * state[1]
    state[1] = state[1] + acc * dt
    state[0] = state[0] + state[1] * dt
    return shaped + off
