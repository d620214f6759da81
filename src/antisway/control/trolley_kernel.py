"""The drive controller's trolley reference written once: one sample of its rigid profile,
as a kernel that :class:`~antisway.control.runtime.RuntimeController` runs and
:mod:`antisway.export.one_source` prints as C and as Structured Text.

A shaped stop brakes the reference at the limits (planned once, at its onset); a quick
stop leaves it (the limiter stops the drive); in mode 0 the reference follows a rigid
profile to the target, re-planned when a command, the limits or the stand-off change, or
when the travel the limiter cut has to be aimed again; in mode 1 it ramps to the operator's
speed and brakes onto a runway end in time.
"""
from .profile import ramp_position, ramp_speed, rigid_at, rigid_plan

__all__ = ["REFERENCE_STATE", "trolley_reference"]

#: The reference's numbers: in ``su`` its position m and speed m/s; in ``flags`` whether
#: its profile is planned and whether a new stand-off asks for a new plan; in ``aim`` the
#: travel the last stage cut, m (the profile aims past the goal by it).
REFERENCE_STATE = (("position", "speed"), ("planned", "releaned"), ("aim",))


def _goal(target: float, lean: float, runway_lo: float, runway_hi: float) -> float:
    """Where the trolley is to arrive, m: the target plus the stand-off, kept to the
    runway."""
    goal = target + lean
    if goal < runway_lo:
        goal = runway_lo
    elif goal > runway_hi:
        goal = runway_hi
    return goal


def _follow(prof: list[float], tq: float, su: list[float]) -> None:
    """``su`` set to the profile's position and speed at time ``tq`` (s)."""
    s1 = rigid_at(prof, tq, False)
    u1 = rigid_at(prof, tq, True)
    su[0] = s1
    su[1] = u1


def _at_speed(request: float, v_lim: float, a_r: float, t_now: float, dt: float,
              runway_lo: float, runway_hi: float, su: list[float], brake: list[float]) -> None:
    """Mode 1: ``su`` ramped toward the operator's speed ``request`` within ``v_lim`` and
    ``a_r``; the next state must still brake before a runway end, else it brakes onto it."""
    req = request
    if req < -v_lim:
        req = -v_lim
    elif req > v_lim:
        req = v_lim
    s1 = ramp_position(su[0], su[1], req, a_r, dt)
    u1 = ramp_speed(su[1], req, a_r, dt)
    rest = s1 + u1 * abs(u1) / (2.0 * a_r)
    if rest > runway_hi or rest < runway_lo:
        end = runway_lo
        if rest > runway_hi:
            end = runway_hi
        rigid_plan(brake, t_now, su[0], su[1], end, v_lim, a_r)
        _follow(brake, t_now + dt, su)
    else:
        su[0] = s1
        su[1] = u1


def trolley_reference(stop: int, onset: bool, mode: int, replan: bool, request: float,
                      fv: float, fa: float, t_now: float, dt: float, v_max: float,
                      a_max: float, runway_lo: float, runway_hi: float, x_ref: float,
                      d: float, r: float, was_acting: bool, target: float, lean: float,
                      su: list[float], prof: list[float], flags: list[int], aim: list[float],
                      brake: list[float]) -> bool:
    """One sample of the trolley's reference (see the module's docstring).

    Parameters
    ----------
    stop, onset, mode, replan : int, bool, int, bool
        The stop in force (0, 1, 2), its first sample, the mode (0 target, 1 operator) and
        whether a command or the limits changed.
    request : float
        The operator's speed, m/s.
    fv, fa : float
        The divisors of the limits while the rope shortens.
    t_now, dt, v_max, a_max, runway_lo, runway_hi : float
        The sample's time and length (s), the limits in force (m/s, m/s^2) and the runway
        (m).
    x_ref, d, r : float
        The shaped reference (m), where the commands so far come to rest (m) and the
        set-point (m/s): the travel the limiter cut is ``x_ref - (d + r dt / 2)``.
    was_acting : bool
        The regulator acted the last sample (the cut travel is not aimed again then).
    target, lean : float
        The target in force and the stand-off under a push, m.
    su, prof, flags, aim : list
        The reference's state (:data:`REFERENCE_STATE`) and its profile (11,
        :data:`~antisway.control.profile.PROFILE_LAYOUT`), one sample on.
    brake : list of float, shape (11,)
        Work space.

    Returns
    -------
    bool
        ``replan`` as this stage leaves it.
    """
    again = replan
    if stop == 1:
        if onset or flags[0] == 0:
            aa = a_max / fa
            rigid_plan(prof, t_now, su[0], su[1], su[0] + su[1] * abs(su[1]) / (2.0 * aa),
                       v_max, a_max / fa)
            flags[0] = 1
        _follow(prof, t_now + dt, su)
    elif stop == 2:
        flags[0] = 0
    elif mode == 0:
        fresh = x_ref - (d + 0.5 * r * dt)
        if not was_acting and abs(fresh - aim[0]) > 1e-9:
            aim[0] = fresh
            again = True
        if flags[1] != 0:
            flags[1] = 0
            again = True
        if again or flags[0] == 0:
            goal = _goal(target, lean, runway_lo, runway_hi)
            rigid_plan(prof, t_now, su[0], su[1], goal + aim[0], v_max / fv, a_max / fa)
            flags[0] = 1
        _follow(prof, t_now + dt, su)
    else:
        flags[0] = 0
        _at_speed(request, v_max / fv, a_max / fa, t_now, dt, runway_lo, runway_hi, su, brake)
    return again
