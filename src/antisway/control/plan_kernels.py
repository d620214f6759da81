"""The planned moves' tables read at run time, written once: kernels that
:class:`~antisway.control.plan_tables.PlanTables` runs for the drive's controller and
:mod:`antisway.export.one_source` prints as C (and as Structured Text).

The tables are flat (:attr:`~antisway.control.plan_tables.PlanTables.flat`): per table rope
its cell's lower edge and where its short moves and its ramps start among the moves; per
move its block edges and its reach; and its velocities as runs (a run of ``-count`` is one
velocity repeated, else ``count`` velocities), in units of ``unit`` (16-bit integers: the C
keeps them as ``short``, the Structured Text as ``INT``).

A move is chosen as ``pick = [point, entry, cruise, samples]`` and a signed ``scale``:
``entry`` is the short move's index at its point, or ``-1 - k`` for ramp ``k``, a cruise of
``cruise`` samples and the ramp mirrored in time.
"""
from __future__ import annotations

from math import sqrt

__all__ = ["plan_value", "edge_speed", "move_speed", "cruise_samples", "plan_choose",
           "sampled_travel", "part_travel", "edge_value", "whole_below", "plan_speed",
           "table_point", "plan_lookup", "int16"]

#: The element of a 16-bit table (``list[int16]``), as the one source reads it.
int16 = int


def plan_value(q: int, j: int, run0: list[int], runs: list[int16], run_count: list[int16],
               run_at: list[int], values: list[int16], unit: float) -> float:
    """The velocity at block edge ``j + 1`` of move ``q``, m/s (0 past its last edge).

    Parameters
    ----------
    q, j : int
        The move, and its edge less one (``j >= 0``).
    run0, runs : list of int
        Per move its first run and its number of runs.
    run_count, run_at : list of int
        Per run its count (negative: one velocity repeated) and where its velocities start
        in ``values``.
    values : list of int
        The velocities, in units.
    unit : float
        m/s per unit.

    Returns
    -------
    float
        m/s.
    """
    out = 0.0
    left = j
    found = False
    for r in range(run0[q], run0[q] + runs[q]):
        count = run_count[r]
        repeated = count < 0
        if repeated:
            count = -count
        if not found and left < count:
            slot = run_at[r]
            if not repeated:
                slot += left
            out = float(values[slot]) * unit
            found = True
        elif not found:
            left -= count
    return out


def edge_value(q: int, e: int, ramp: bool, plan_len: list[int16], run0: list[int],
               runs: list[int16], run_count: list[int16], run_at: list[int], values: list[int16],
               unit: float) -> float:
    """The velocity of move ``q`` at block edge ``e >= 0``: 0 at edge 0 and past a short
    move's last, a ramp's last past its own, m/s.

    Parameters
    ----------
    q, e : int
    ramp : bool
    plan_len, run0, runs, run_count, run_at, values, unit
        The tables (:func:`edge_speed`).

    Returns
    -------
    float
    """
    n = plan_len[q]
    edge = -1
    if e > 0 and e <= n:
        edge = e - 1
    elif e > n and ramp:
        edge = n - 1
    v = 0.0
    if edge >= 0:
        v = plan_value(q, edge, run0, runs, run_count, run_at, values, unit)
    return v


def edge_speed(q: int, u: float, ramp: bool, block: int, plan_len: list[int16],
               run0: list[int], runs: list[int16], run_count: list[int16], run_at: list[int],
               values: list[int16], unit: float) -> float:
    """The speed of move ``q`` at ``u >= 0`` samples of its own time, whose velocities are
    at block edges 1 .. n (0 at edge 0; past the last, 0 for a short move and the last for
    a ramp), linear between edges, m/s.

    Parameters
    ----------
    q : int
    u : float
        The move's own samples (the drive's, over the stretch).
    ramp : bool
        The move is a ramp (it ends at its cruise speed).
    block : int
        Samples per block.
    plan_len : list of int
        Per move its edges n.
    run0, runs, run_count, run_at, values, unit
        The velocities (:func:`plan_value`).

    Returns
    -------
    float
        m/s.
    """
    j = int(u / float(block))  # u is below 2^31 samples
    f = (u - float(j * block)) / float(block)
    lo = edge_value(q, j, ramp, plan_len, run0, runs, run_count, run_at, values, unit)
    hi = edge_value(q, j + 1, ramp, plan_len, run0, runs, run_count, run_at, values, unit)
    return lo * (1.0 - f) + hi * f


def move_speed(m: int, point: int, entry: int, cruise: int, stretch: float,
               short_first: list[int], ramp_first: list[int], plan_len: list[int16],
               run0: list[int], runs: list[int16], run_count: list[int16], run_at: list[int],
               values: list[int16], unit: float, block: int) -> float:
    """The unscaled speed ``m > 0`` samples into a move (``entry``, ``cruise`` as
    :func:`plan_choose` gives them) stretched in time by ``stretch >= 1``, m/s.

    Parameters
    ----------
    m, point, entry, cruise : int
    stretch : float
    short_first, ramp_first, plan_len, run0, runs, run_count, run_at, values, unit, block
        The tables (:func:`plan_choose`).

    Returns
    -------
    float
        m/s.
    """
    q = short_first[point] + entry
    at_u = float(m) / stretch
    if entry < 0:
        q = ramp_first[point] - 1 - entry
        ramp = float(plan_len[q] * block) * stretch
        if float(m) > ramp + float(cruise):
            at_u = (2.0 * ramp + float(cruise) - float(m)) / stretch  # the ramp mirrored
        elif float(m) > ramp:
            at_u = float(plan_len[q] * block)  # the cruise: the ramp's last speed
    v = edge_speed(q, at_u, entry < 0, block, plan_len, run0, runs, run_count, run_at, values,
                   unit)
    return v


def cruise_samples(d: float, reach: float, v_c: float, dt: float) -> int:
    """The whole samples of cruise at ``v_c`` m/s that two ramps of ``reach`` m each need
    to cover ``d`` m between them (rounded up, 1e-9 of a sample spared), or -1 where the
    two ramps alone pass ``d`` (or the cruise would last over 1e9 samples).

    Parameters
    ----------
    d, reach, v_c, dt : float
        m, m, m/s (> 0), s.

    Returns
    -------
    int
    """
    x = (d - 2.0 * reach) / (v_c * dt) - 1.0e-9
    cr = -1
    if d >= 2.0 * reach and x < 1.0e9:
        cr = 0
        if x > 0.0:
            cr = int(x)
            if float(cr) < x:
                cr += 1
    return cr


def table_point(rope: float, points: int, edges: list[float]) -> int:
    """The cell holding ``rope`` m: the last ``i < points`` with ``rope >= edges[i]``, 0
    below them all.

    Parameters
    ----------
    rope : float
    points : int
    edges : list of float, shape (points + 1,)

    Returns
    -------
    int
    """
    i = 0
    for p in range(points - 1):
        if i == p and rope >= edges[p + 1]:
            i = p + 1
    return i


def plan_choose(rope: float, distance: float, dt: float, points: int, edges: list[float],
                short_first: list[int], short_count: list[int], ramp_first: list[int],
                ramp_count: list[int], plan_len: list[int16], reach: list[float],
                run0: list[int], runs: list[int16], run_count: list[int16], run_at: list[int],
                values: list[int16], unit: float, block: int, pick: list[int],
                scale: list[float]) -> bool:
    """The fastest tabulated move of ``distance`` m (signed) at ``rope`` m: its cell's
    moves stretched in time by ``c = sqrt(rope / edges[i])``; the short move of fewest
    blocks that reaches it, or the ramp, a cruise of whole samples and the ramp mirrored,
    whichever ends sooner; scaled so that the drive's samples travel exactly ``distance``.

    Parameters
    ----------
    rope, distance, dt : float
        m, m, s.
    points : int
        Table ropes (at least 1).
    edges : list of float, shape (points + 1,)
        The cells, m: a rope in ``[edges[i], edges[i + 1])`` reads point ``i``.
    short_first, short_count, ramp_first, ramp_count : list of int, shape (points + 1,)
        Per point where its short moves and its ramps start among the moves, and how many.
    plan_len, reach, run0, runs, run_count, run_at, values, unit
        Per move its block edges and its distance (m); its velocities (:func:`plan_value`).
    block : int
        Samples per block.
    pick, scale : list of int, shape (4,), and list of float, shape (2,)
        Set to ``[point, entry, cruise, samples]``, and the signed scale and the stretch.

    Returns
    -------
    bool
        Whether a move was chosen (none for no travel, a distance not finite or over 1e9 m,
        a rope off the cells, or one farther than a short move and nearer than two ramps).
    """
    d = abs(distance)
    chosen = False
    if d > 0.0 and d < 1.0e9 and rope >= edges[0] and rope <= edges[points]:
        i = table_point(rope, points, edges)
        c = 1.0
        if rope > edges[i]:
            c = sqrt(rope / edges[i])
        best_e = -1
        best_t = -1.0
        for e in range(short_count[i]):
            q = short_first[i] + e
            if best_t < 0.0 and c * reach[q] >= d:
                best_e = e
                best_t = c * float((plan_len[q] + 1) * block)
        cruise = 0
        for k in range(ramp_count[i]):
            q = ramp_first[i] + k
            v_c = plan_value(q, plan_len[q] - 1, run0, runs, run_count, run_at, values, unit)
            cr = cruise_samples(d, c * reach[q], v_c, dt)
            if cr >= 0:
                t_long = 2.0 * c * float(plan_len[q] * block) + float(cr)
                if best_t < 0.0 or t_long < best_t:
                    best_e = -1 - k
                    best_t = t_long
                    cruise = cr
        if best_t >= 0.0:
            samples = int(best_t)
            if float(samples) < best_t:
                samples += 1
            if best_e >= 0:
                cruise = 0
            travel = sampled_travel(i, best_e, cruise, c, samples, dt, short_first, ramp_first,
                                    plan_len, run0, runs, run_count, run_at, values, unit, block)
            s = d / travel
            if distance < 0.0:
                s = -s
            pick[0] = i
            pick[1] = best_e
            pick[2] = cruise
            pick[3] = samples
            scale[0] = s
            scale[1] = c
            chosen = True
    return chosen


def whole_below(x: float) -> int:
    """The largest int at or below ``x`` (``|x|`` under 2^31).

    Parameters
    ----------
    x : float

    Returns
    -------
    int
    """
    t = int(x)
    if float(t) > x:
        t -= 1
    return t


def part_travel(q: int, ramp: bool, origin: float, sign: float, stretch: float, m_first: int,
                m_last: int, block: int, plan_len: list[int16], run0: list[int],
                runs: list[int16], run_count: list[int16], run_at: list[int],
                values: list[int16], unit: float) -> float:
    """The speeds of move ``q`` at the samples ``m_first .. m_last`` summed, where sample
    ``m`` reads the move at ``(origin + sign m) / stretch`` of its own samples (``sign``
    +1 or -1), block by block: a block's samples are an arithmetic run, and the speed is
    linear over it (:func:`edge_speed`'s, to rounding), m/s.

    Parameters
    ----------
    q : int
    ramp : bool
    origin, sign, stretch : float
    m_first, m_last : int
    block : int
    plan_len, run0, runs, run_count, run_at, values, unit
        The tables (:func:`edge_speed`).

    Returns
    -------
    float
    """
    total = 0.0
    b = float(block)
    for j in range(plan_len[q] + 1):
        # the samples whose position falls in [j b, (j + 1) b)
        lo_at = stretch * float(j) * b
        hi_at = stretch * float(j + 1) * b
        below_lo = whole_below(origin - lo_at)
        below_hi = whole_below(origin - hi_at)
        m_lo = -below_lo  # sign +1: ceil(lo_at - origin) .. ceil(hi_at - origin) - 1
        m_hi = -below_hi - 1
        if sign < 0.0:
            m_lo = below_hi + 1
            m_hi = below_lo
        if m_lo < m_first:
            m_lo = m_first
        if m_hi > m_last:
            m_hi = m_last
        if m_hi >= m_lo:
            k = float(m_hi - m_lo + 1)
            lo = edge_value(q, j, ramp, plan_len, run0, runs, run_count, run_at, values, unit)
            hi = edge_value(q, j + 1, ramp, plan_len, run0, runs, run_count, run_at, values, unit)
            at_sum = (k * origin + sign * float(m_lo + m_hi) * k / 2.0) / stretch
            total += k * lo + (hi - lo) * (at_sum - k * float(j) * b) / b
    return total


def sampled_travel(point: int, entry: int, cruise: int, stretch: float, samples: int, dt: float,
                   short_first: list[int], ramp_first: list[int], plan_len: list[int16],
                   run0: list[int], runs: list[int16], run_count: list[int16], run_at: list[int],
                   values: list[int16], unit: float, block: int) -> float:
    """How far the drive's samples of an unscaled move take it, m: the speeds of samples
    1 .. ``samples - 1`` summed (:func:`part_travel`: the ramp, or the short move, and
    the ramp mirrored; a cruise's samples are each the ramp's last speed), times ``dt``.

    Parameters
    ----------
    point, entry, cruise : int
    stretch : float
    samples : int
        Samples until the move is at rest.
    dt : float
        s.
    short_first, ramp_first, plan_len, run0, runs, run_count, run_at, values, unit, block
        The tables (:func:`plan_choose`).

    Returns
    -------
    float
        m.
    """
    q = short_first[point] + entry
    last = samples - 1
    total = 0.0
    if entry < 0:
        q = ramp_first[point] - 1 - entry
        ramp = float(plan_len[q] * block) * stretch
        v_c = plan_value(q, plan_len[q] - 1, run0, runs, run_count, run_at, values, unit)
        last = int(ramp)
        ends = int(ramp + float(cruise))  # the cruise's last sample
        total += float(ends - last) * v_c
        mirror = part_travel(q, True, 2.0 * ramp + float(cruise), -1.0, stretch, ends + 1,
                             samples - 1, block, plan_len, run0, runs, run_count, run_at,
                             values, unit)
        total += mirror
    own = part_travel(q, entry < 0, 0.0, 1.0, stretch, 1, last, block, plan_len, run0, runs,
                      run_count, run_at, values, unit)
    return (total + own) * dt


def plan_speed(m: int, pick: list[int], scale: list[float], short_first: list[int],
               ramp_first: list[int], plan_len: list[int16], run0: list[int],
               runs: list[int16], run_count: list[int16], run_at: list[int],
               values: list[int16], unit: float, block: int) -> float:
    """The set-point ``m`` samples into the chosen move, m/s; 0 from its end on.

    Parameters
    ----------
    m : int
    pick, scale : list
        The move (:func:`plan_choose`).
    short_first, ramp_first, plan_len, run0, runs, run_count, run_at, values, unit, block
        The tables (:func:`plan_choose`).

    Returns
    -------
    float
        m/s.
    """
    out = 0.0
    if m > 0 and m < pick[3]:
        v = move_speed(m, pick[0], pick[1], pick[2], scale[1], short_first, ramp_first,
                       plan_len, run0, runs, run_count, run_at, values, unit, block)
        out = scale[0] * v
    return out


def plan_lookup(choose: bool, m: int, rope: float, distance: float, dt: float, points: int,
                edges: list[float], short_first: list[int], short_count: list[int],
                ramp_first: list[int], ramp_count: list[int], plan_len: list[int16],
                reach: list[float], run0: list[int], runs: list[int16],
                run_count: list[int16], run_at: list[int], values: list[int16], unit: float,
                block: int, pick: list[int], scale: list[float]) -> float:
    """Both lookups of a planned move behind one door, so that a target which keeps the
    tables as one function's constants (the Structured Text) holds them once: with
    ``choose``, :func:`plan_choose` (1.0 if a move was chosen, else 0.0); without, the
    set-point ``m`` samples into the chosen move (:func:`plan_speed`), m/s.

    Parameters
    ----------
    choose : bool
    m : int
        Samples into the move (``choose`` false).
    rope, distance, dt : float
        :func:`plan_choose`'s (``choose`` true), m, m, s.
    points, edges, short_first, short_count, ramp_first, ramp_count, plan_len, reach, run0, runs, run_count, run_at, values, unit, block
        The tables (:func:`plan_choose`).
    pick, scale : list of int, shape (4,), and list of float, shape (2,)
        The move: set by a choice, read by a set-point.

    Returns
    -------
    float
    """
    out = 0.0
    if choose:
        ok = plan_choose(rope, distance, dt, points, edges, short_first, short_count,
                         ramp_first, ramp_count, plan_len, reach, run0, runs, run_count, run_at,
                         values, unit, block, pick, scale)
        if ok:
            out = 1.0
    else:
        out = plan_speed(m, pick, scale, short_first, ramp_first, plan_len, run0, runs,
                         run_count, run_at, values, unit, block)
    return out
