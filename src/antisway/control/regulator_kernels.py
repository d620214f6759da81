"""The drive's regulator written once: when it acts, what it regulates and the LQR's rate,
as kernels that :class:`~antisway.control.runtime.RuntimeController` and
:class:`~antisway.control.runtime_laws.LqrLaw` run and :mod:`antisway.export.one_source`
prints as C and as Structured Text.

* :func:`first_omega`: the first swing mode's frequency at a rope length;
* :func:`push_frame`: one sway frame kept in the ring the swing is judged on;
* :func:`frame_swing`: the swing's amplitude over the last period of sway frames;
* :func:`regulated_error`: the observer's estimate less the equilibrium under the
  estimated force, the trolley against where the feedforward rests;
* :func:`stand_off`: under a steady push (``regulate = "load"``), where the trolley stands
  so that the load is on target;
* :func:`swing_damper`: the saturated swing damper's rate;
* :func:`lqr_bounded`: the scheduled LQR's ramp rate, or its saturated swing damper's
  (:data:`~antisway.control.runtime_laws.DAMPER`).
"""
from math import sqrt

__all__ = ["first_omega", "push_frame", "frame_swing", "regulated_error", "stand_off", "swing_damper",
           "lqr_bounded"]


def first_omega(rope: float, ropes: list[float], points: int, omegas: list[float],
                modes: int) -> float:
    """The first mode's frequency at a rope length, linear between the shaper's table
    ropes and clamped to them, rad/s.

    Parameters
    ----------
    rope : float
        m.
    ropes : list of float, shape (points,)
        Ascending, m; ``points >= 2``.
    points : int
    omegas : list of float, shape (points * modes,)
        Each table rope's modes' frequencies, rad/s.
    modes : int

    Returns
    -------
    float
    """
    r = rope
    if r < ropes[0]:
        r = ropes[0]
    elif r > ropes[points - 1]:
        r = ropes[points - 1]
    k = 0
    for j in range(1, points - 1):
        if ropes[j] <= r:
            k = j
    w = (r - ropes[k]) / (ropes[k + 1] - ropes[k])
    return (1.0 - w) * omegas[k * modes] + w * omegas[(k + 1) * modes]


def push_frame(win: list[float], window: int, ring: list[int], value: float) -> None:
    """Keep one sway frame in the ring of the last ``window``.

    Before the first frame since the controller started (``ring[1] < 0``), the load is
    taken to have hung as this frame shows it: the whole ring is filled with it, so that
    a swing or a gust from the first frames on is judged at once, not a period later (the
    observer starts from rest too). After a move (``ring[1] = 0``) the ring fills anew.

    Parameters
    ----------
    win : list of float, shape (window,)
        The frames kept (the sensor's unit, less the nominal chain's reading).
    window : int
    ring : list of int, shape (2,)
        Where the next frame is written, and the frames counted since the last move
        ended (up to ``window``; -1 before the first frame).
    value : float
        This frame, less the nominal chain's reading.
    """
    if ring[1] < 0:
        for j in range(window):
            win[j] = value
        ring[1] = window - 1
    win[ring[0]] = value
    ring[0] = ring[0] + 1
    if ring[0] >= window:
        ring[0] = 0
    if ring[1] < window:
        ring[1] = ring[1] + 1


def frame_swing(omega: float, frame_time: float, win: list[float], window: int, win_i: int,
                win_n: int, noise: float, frames: list[float]) -> float:
    """The swing's amplitude over the last period of sway frames, the sensor's noise
    taken out: ``sqrt(2 var)``, or -1 until a period of frames has come in.

    Parameters
    ----------
    omega : float
        The first mode's frequency, rad/s (the period is ``2 pi / omega``).
    frame_time : float
        The frames' period, s.
    win : list of float, shape (window,)
        The frames kept (the sensor's unit, less the nominal chain's reading).
    window : int
    win_i : int
        Where the next frame is written.
    win_n : int
        Frames written since the last move ended.
    noise : float
        The sensor's noise variance.
    frames : list of float, shape (1,)
        Set to the period's mean (0 until there is a period).

    Returns
    -------
    float
        The sensor's unit.
    """
    periods = 2.0 * 3.141592653589793 / omega / frame_time
    need = 0
    for j in range(window):
        if float(j) < periods:
            need = j + 1
    frames[0] = 0.0
    amp = -1.0
    if win_n >= need:
        mean = 0.0
        for q in range(need):
            slot = win_i - 1 - q
            if slot < 0:
                slot += window
            mean += win[slot]
        mean = mean / float(need)
        frames[0] = mean
        spread = 0.0
        for q in range(need):
            slot = win_i - 1 - q
            if slot < 0:
                slot += window
            dev = win[slot] - mean
            spread += dev * dev
        spread = spread / float(need) - noise
        amp = 0.0
        if spread > 0.0:
            amp = sqrt(2.0 * spread)
    return amp


def regulated_error(m: int, xi: int, z: list[float], eq: list[float], lean: float, aim: float,
                    x_ref: float, regulate_load: bool, err: list[float]) -> None:
    """The regulated error: the observer's states less the chain's equilibrium under the
    estimated force, the trolley against where the feedforward rests.

    Parameters
    ----------
    m, xi : int
        The model's states, and the trolley's.
    z : list of float, shape (m + 1,)
        The observer's state, the force (N) last.
    eq : list of float, shape (m,)
        The states per newton at rest.
    lean : float
        The stand-off under a push, m (``regulate_load``).
    aim : float
        The travel the last stage cut, m.
    x_ref : float
        The feedforward's position, m.
    regulate_load : bool
        The load on target (else the trolley).
    err : list of float, shape (m,)
        Set to the error.
    """
    for a in range(m):
        err[a] = z[a] - eq[a] * z[m]
    if regulate_load:
        err[xi] += lean
    else:
        err[xi] = z[xi]
    err[xi] -= x_ref - aim


def stand_off(nl: int, xi: int, sway: list[float], eq: list[float], frames: float,
              swing: float, lean: float, acting: bool, was_acting: bool, act_below: float,
              lost: bool, taken: list[int]) -> float:
    """``regulate = "load"``: the stand-off under the push the frames show, taken when the
    regulator hands back, or at rest with the load calm when it has moved by more than
    ``act_below``; else ``lean``.

    The frames' mean is converted by the static deflection per newton: far less noisy than
    the observer's force.

    Parameters
    ----------
    nl, xi : int
        Links, and the trolley's state.
    sway, eq : list of float
        The sway sensor's arms (nl) and the states per newton at rest (at least nl and
        xi + 1).
    frames : float
        The frames' mean over the last period (the sensor's unit).
    swing : float
        The swing's amplitude (-1: no period yet), m.
    lean : float
        The stand-off in force, m.
    acting, was_acting : bool
        The regulator acts this sample, and did the last.
    act_below : float
        The deadband, m.
    lost : bool
        The sway sensor is lost.
    taken : list of int, shape (1,)
        Set to 1 when a new stand-off was taken, else 0.

    Returns
    -------
    float
        m.
    """
    taken[0] = 0
    per_newton = 0.0
    for a in range(nl):
        per_newton += sway[a] * eq[a]
    out = lean
    if swing >= 0.0 and per_newton != 0.0:
        fresh = eq[xi] * frames / per_newton
        handing_back = was_acting and not acting
        calm = not acting and swing < act_below and not lost and abs(fresh - lean) > act_below
        if handing_back or calm:
            out = fresh
            taken[0] = 1
    return out


def swing_damper(nl: int, xi: int, load: list[float], err: list[float], omega: float,
                 a_max: float, gain: float, slow: float, track: float, lead: float) -> float:
    """The saturated swing damper's ramp rate, clipped to ``a_max``: the trolley's speed
    made to follow the swing, so that the rate is near ``a_max sign(v_rel)`` (the most a
    swing can lose), with the trolley held about its target on average.

    With ``s``, ``v`` the load's offset and speed relative to the trolley taken a ``lead``
    ahead (their phasor turned by ``omega lead``, at most 1 rad: the drive's lag and the
    speed loop's),
    ``A`` the swing's amplitude and ``k = min(gain omega, pi a_max / (2 omega A))``, the
    trolley's speed follows ``k s``, the speed that takes ``k v`` as its rate, less a slow
    return ``slow omega`` of its mean position ``e_x + k v / omega^2`` (its own swing
    taken out, so that the return does not fight the damping)::

        rate = k v + track (k s - slow omega (e_x + k v / omega^2) - e_v)

    A swing that is not finite is taken as none (the return alone).

    Parameters
    ----------
    nl, xi : int
        The model's links and the trolley's state.
    load : list of float, shape (nl,)
        The load's arms on the link angles, m.
    err : list of float, shape (2 nl + 2,) or longer
        The regulated error.
    omega : float
        The first mode's frequency, rad/s.
    a_max : float
        m/s^2.
    gain, slow, track, lead : float
        The linear damping's gain (per rad/s), the return's bandwidth as a fraction of
        ``omega``, the speed loop's gain (1/s) and the lead (s).

    Returns
    -------
    float
        m/s^2.
    """
    s0 = 0.0
    v0 = 0.0
    for j in range(nl):
        s0 += load[j] * err[j]
        v0 += load[j] * err[nl + j]
    finite = abs(s0) < 1.0e300 and abs(v0) < 1.0e300
    if not finite:
        # a swing that is not a number: the trolley's return alone
        s0 = 0.0
        v0 = 0.0
    # the phasor turned by x = omega lead, at most 1 rad (a sixth of a period), its cosine
    # and sine by their series (within 3e-5)
    x = omega * lead
    if x > 1.0:
        x = 1.0
    x2 = x * x
    cs = 1.0 - x2 / 2.0 + x2 * x2 / 24.0 - x2 * x2 * x2 / 720.0
    sn = x * (1.0 - x2 / 6.0 + x2 * x2 / 120.0 - x2 * x2 * x2 / 5040.0)
    s = s0 * cs + v0 / omega * sn
    v = v0 * cs - omega * s0 * sn
    amp = sqrt(s * s + v * v / (omega * omega))
    k = gain * omega
    if k * omega * amp * 2.0 > 3.141592653589793 * a_max:
        k = 3.141592653589793 * a_max / (2.0 * omega * amp)
    rate = k * v + track * (k * s - slow * omega * (err[xi] + k * v / (omega * omega)) - err[xi + 1])
    if rate < -a_max:
        rate = -a_max
    elif rate > a_max:
        rate = a_max
    return rate


def lqr_bounded(m: int, nl: int, xi: int, gain_k: list[float], load: list[float],
                err: list[float], omega: float, a_max: float, gain: float, slow: float,
                track: float, lead: float, leave: float, starting: bool,
                damping: list[int]) -> float:
    """The LQR's ramp rate ``-K e``, or, from when it passes ``a_max`` until it is back
    within ``leave a_max``, the saturated swing damper's (:func:`swing_damper`).

    Parameters
    ----------
    m, nl, xi : int
        The model's states, links, and the trolley's state.
    gain_k : list of float, shape (m,)
        The LQR's gains.
    load : list of float, shape (nl,)
        The load's arms on the link angles, m.
    err : list of float, shape (m,)
        The regulated error.
    omega : float
        The first mode's frequency, rad/s.
    a_max : float
        m/s^2.
    gain, slow, track, lead : float
        The damper's (:func:`swing_damper`).
    leave : float
        The fraction of ``a_max`` the LQR's rate must fall within to take the rate back.
    starting : bool
        The regulator starts to act this sample (the damper's state reset).
    damping : list of int, shape (1,)
        The damper's state: 1 while it holds the rate.

    Returns
    -------
    float
        m/s^2.
    """
    fb = 0.0
    for a in range(m):
        fb += gain_k[a] * err[a]
    lqr = -fb
    if starting:
        damping[0] = 0
    if abs(lqr) > a_max:
        damping[0] = 1
    elif abs(lqr) <= leave * a_max:
        damping[0] = 0
    rate = lqr
    if damping[0] != 0:
        rate = swing_damper(nl, xi, load, err, omega, a_max, gain, slow, track, lead)
    return rate
