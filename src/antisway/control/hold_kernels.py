"""The held quick stop's damping: the quickest bang-bang plan of the set-point's rate that
brings the swing the stop left, and the trolley, to rest; then the saturated swing damper.

Kernels of the one source (:mod:`antisway.export.one_source`): the Python controller runs
them as they read, and the C and the Structured Text print them.

The plan is worked out once, when the stop's set-point comes to rest, on the first mode
as a simple pendulum of frequency ``omega`` with the drive's declared first-order lag
``tau``. In units of ``1/omega`` for time, ``L = a_max / omega^2`` for length and
``a_max / omega`` for speed, the load's offset from the trolley ``e`` obeys
``e'' = -e - a`` with ``a`` the trolley's acceleration, and ``tau a' = alpha - a`` with
``alpha`` the set-point's rate, ``|alpha| <= 1``. With ``z = e' + i e``, the swing and the
trolley come to rest (``a`` decaying after the plan ends) exactly when::

    int_0^T exp(-i s) alpha(s) ds = (1 + i tau) z0 - a0 tau,
    int_0^T alpha(s) ds = -(v0 + a0 tau),

``a0`` and ``v0`` the trolley's acceleration and speed now. The quickest ``alpha`` within
one period or so is bang-bang in three arcs, ``sigma``, ``-sigma``, ``sigma``, switching at
``s1`` and ``s2 = s1 + p``, ``T = 2 p - sigma (v0 + a0 tau)``. The first condition then
reads ``2 w (1 - exp(-i p)) = R(p)`` with ``|w| = 1`` (``w = exp(-i s1)``): one equation
``|R(p)|^2 = 16 sin^2(p / 2)`` in ``p``, found on a grid and refined by bisection; ``w``
gives ``s1``. The first root that keeps the arcs in order and the set-point within
``v_max`` is the quickest plan for its ``sigma``; the quicker of the two is played.
"""
from __future__ import annotations

from math import atan, cos, sin, sqrt

from .regulator_kernels import swing_damper

__all__ = ["plan_gap", "turn", "quickest_plan", "start_plan", "hold_rate"]


def plan_gap(p: float, sg: float, zr: float, zi: float, v0: float) -> float:
    """``|R(p)|^2 - 16 sin^2(p / 2)``: zero where the three-arc plan of middle arc ``p``
    meets the swing (see the module's docstring; all in its units).

    Parameters
    ----------
    p : float
        The middle arc's length.
    sg : float
        The first arc's sign, 1.0 or -1.0.
    zr, zi : float
        The swing to take out: ``(1 + i tau) z0 - a0 tau``, its real and imaginary parts.
    v0 : float
        The speed to take out, ``v0 + a0 tau``.

    Returns
    -------
    float
    """
    t = 2.0 * p - sg * v0
    rr = 1.0 - cos(t) + sg * zi
    ri = sin(t) - sg * zr
    h = sin(0.5 * p)
    return rr * rr + ri * ri - 16.0 * h * h


def turn(c: float, s: float) -> float:
    """The angle in ``[0, 2 pi)`` whose cosine and sine are ``c``, ``s`` up to one positive
    factor (the half-angle tangent, so that only ``atan`` is needed).

    Parameters
    ----------
    c, s : float
        Not both zero.

    Returns
    -------
    float
        rad.
    """
    r = sqrt(c * c + s * s)
    cn = c / r
    sn = s / r
    if cn >= 0.0:
        a = 2.0 * atan(sn / (1.0 + cn))
    elif sn != 0.0:
        a = 2.0 * atan((1.0 - cn) / sn)
    else:
        a = 3.141592653589793
    if a < 0.0:
        a += 6.283185307179586
    if a >= 6.283185307179586:  # a tiny negative angle, rounded up to a whole turn
        a = 0.0
    return a


def quickest_plan(zr: float, zi: float, v0: float, vmax: float, plan: list[float],
                  first: int) -> bool:
    """The quickest three-arc plan that takes out the swing ``zr + i zi`` and the speed
    ``v0`` (see the module's docstring; all in its units), with the set-point's speed
    within ``vmax``: middle arcs ``p`` up to ``2 pi`` on a grid of 160, each sign change
    refined by 60 bisections.

    Parameters
    ----------
    zr, zi, v0 : float
        As :func:`plan_gap`.
    vmax : float
        The set-point's speed limit.
    plan : list of float
        ``plan[first:first + 4]`` is set to the plan found: ``T``, ``sigma``, ``s1``, ``s2``.
    first : int
        Where in ``plan`` it starts.

    Returns
    -------
    bool
        A plan was found.
    """
    found = False
    h = 6.283185307179586 / 160.0
    for j in range(2):
        sg = 1.0 - 2.0 * float(j)
        done = False
        g_lo = plan_gap(1.0e-9, sg, zr, zi, v0)
        for k in range(1, 161):
            p_hi = h * float(k)
            g_hi = plan_gap(p_hi, sg, zr, zi, v0)
            if not done and ((g_lo <= 0.0 and g_hi > 0.0) or (g_lo > 0.0 and g_hi <= 0.0)):
                a = p_hi - h
                b = p_hi
                ga = g_lo
                for m in range(60):
                    c = 0.5 * (a + b)
                    gc = plan_gap(c, sg, zr, zi, v0)
                    if (gc <= 0.0 and ga <= 0.0) or (gc > 0.0 and ga > 0.0):
                        a = c
                        ga = gc
                    else:
                        b = c
                p = 0.5 * (a + b)
                t = 2.0 * p - sg * v0
                # w = R / (2 (1 - exp(-i p))), and w = exp(-i s1)
                rr = 1.0 - cos(t) + sg * zi
                ri = sin(t) - sg * zr
                dr = 1.0 - cos(p)
                di = sin(p)
                s1 = turn(rr * dr + ri * di, rr * di - ri * dr)
                ordered = t > 0.0 and s1 <= p - sg * v0 + 1.0e-9
                within = (abs(v0 + sg * s1) <= vmax + 1.0e-9
                          and abs(v0 + sg * (s1 - p)) <= vmax + 1.0e-9)
                if ordered and within:
                    done = True
                    if not found or t < plan[first]:
                        found = True
                        plan[first] = t
                        plan[first + 1] = sg
                        plan[first + 2] = s1
                        plan[first + 3] = s1 + p
            g_lo = g_hi
    return found


def start_plan(m: int, nl: int, xi: int, load: list[float], err: list[float], omega: float,
               a_max: float, v_max: float, lag: float, hold: list[float]) -> None:
    """The held stop's plan (:func:`quickest_plan`) from the swing and the trolley's motion
    in ``err``, into ``hold[4:12]``: phase 1 (to play), its times in s and the limits it
    was made for, or phase 2 (the damper) without one (a swing already at rest, or not a
    number).

    Parameters
    ----------
    m, nl, xi : int
    load : list of float, shape (nl,)
    err : list of float, shape (m,)
    omega, a_max, v_max, lag : float
    hold : list of float, shape (12,)
        As :func:`hold_rate`'s.
    """
    s = 0.0
    vs = 0.0
    for j in range(nl):
        s += load[j] * err[j]
        vs += load[j] * err[nl + j]
    acc = 0.0
    if m > 2 * nl + 2:
        acc = err[xi + 2]
    ell = a_max / (omega * omega)
    tl = omega * lag
    er = vs / (omega * ell)
    ei = s / ell
    a0 = acc / a_max
    zr = er - tl * ei - a0 * tl
    zi = ei + tl * er
    v0 = (err[xi + 1] + acc * lag) * omega / a_max
    found = False
    if abs(zr) < 1.0e6 and abs(zi) < 1.0e6 and abs(v0) < 1.0e6:
        found = quickest_plan(zr, zi, v0, v_max * omega / a_max, hold, 6)
    hold[4] = 2.0
    hold[5] = 0.0
    hold[10] = a_max
    hold[11] = v_max
    if found:
        hold[4] = 1.0
        hold[6] = hold[6] / omega
        hold[8] = hold[8] / omega
        hold[9] = hold[9] / omega


def hold_rate(m: int, nl: int, xi: int, load: list[float], err: list[float], omega: float,
              a_max: float, v_max: float, lag: float, d: float, dt: float, lost: bool,
              gain: float, slow: float, track: float, lead: float, hold: list[float]) -> float:
    """The set-point's rate while a quick stop is held
    (:func:`~antisway.control.runtime_kernels.stop_hold`): on its first sample the
    quickest plan (:func:`quickest_plan`) from the swing and the trolley's motion now; that
    plan played; after it (or without one), the saturated swing damper
    (:func:`~antisway.control.regulator_kernels.swing_damper`) about where the plan left
    the trolley. The sway signal lost: no rate, and a new plan once it is back; new limits
    while a plan plays: a new plan from the motion then, within them.

    Parameters
    ----------
    m, nl, xi : int
        The model's states, links, and the trolley's state (its acceleration follows when
        ``m > 2 nl + 2``: the drive lags).
    load : list of float, shape (nl,)
        The load's arms on the link angles, m.
    err : list of float, shape (m,)
        The hold's regulated error (the trolley against ``hold[1]``); its trolley entry is
        moved with the reference when the plan ends.
    omega : float
        The first mode's frequency, rad/s.
    a_max, v_max : float
        The limits in force, m/s^2 and m/s.
    lag : float
        The drive's declared lag, s.
    d : float
        Where the set-points sent so far come to rest, m.
    dt : float
        Sample time, s.
    lost : bool
        The sway signal is lost.
    gain, slow, track, lead : float
        The damper's (:func:`~antisway.control.regulator_kernels.swing_damper`).
    hold : list of float, shape (12,)
        The hold (:func:`~antisway.control.runtime_kernels.stop_hold`'s first four), then
        the plan's phase (0 to plan, 1 played, 2 the damper), its time so far (s), the
        plan: ``T`` (s), ``sigma``, ``s1`` and ``s2`` (s), and the limits it was made for
        (m/s^2, m/s).

    Returns
    -------
    float
        m/s^2.
    """
    rate = 0.0
    if lost:
        hold[4] = 0.0
    else:
        if hold[4] == 1.0 and (a_max != hold[10] or v_max != hold[11]):
            hold[4] = 0.0
        if hold[4] == 0.0:
            start_plan(m, nl, xi, load, err, omega, a_max, v_max, lag, hold)
        if hold[4] == 1.0:
            t = hold[5]
            if t < hold[6]:
                u = hold[7]
                if t >= hold[8]:
                    u = -u
                if t >= hold[9]:
                    u = -u
                rate = u * a_max
                hold[5] = t + dt
            else:
                hold[4] = 2.0
                err[xi] += hold[1] - d
                hold[1] = d
        if hold[4] == 2.0:
            rate = swing_damper(nl, xi, load, err, omega, a_max, gain, slow, track, lead)
    return rate
