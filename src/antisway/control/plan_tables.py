"""The planner's fixed-rope moves as tables the drive's controller reads at run time.

:func:`antisway.planning.plan.plan_move` finds the fewest blocks of constant acceleration
whose rest-to-rest move stays within the residual tolerance over the uncertainty box. A
drive cannot solve linear programmes between two samples, so the moves are solved ahead,
at a few rope lengths, in two forms:

* **short moves**: for every ``stride``-th block count N (and, for long moves, one count
  in every :data:`STRIDE_FRACTION` of N), the farthest one-way rest-to-rest move of N
  blocks within the tolerance (a linear programme; the planner's own may reverse for a
  moment on a short move, which costs these a stride or so below 2 m). Scaling a move by
  ``s <= 1`` keeps it within every constraint (the limits are symmetric, the residual is
  linear), so the distances a count of N blocks can cover are exactly ``[0, D_max(N)]``:
  a move of ``d`` is the entry with the fewest blocks that reaches ``d``, scaled by ``d /
  D_max``, which is the planner's own block count up to the stride less one. The entries end
  where a long move (below) takes at most :data:`CRUISE_SLACK` longer.
* **long moves**: a ramp from rest to ``v_max`` (:func:`~antisway.planning.programme.
  solve_ramp`, each ramp within half the tolerance), a cruise of whole samples, and the
  ramp mirrored in time; scaled, as above, to end exactly at ``d``. A longer ramp loses
  less time against a rigid move at ``v_max`` (its deficit falls in steps of tenths of a
  second as the blocks grow by about a period), so each step of that staircase is kept:
  a move takes the best ramp whose two copies fit its distance.

The faster of the two is taken. The range is split geometrically into cells, and each
cell's moves are designed at its lower edge, the table rope ``L_i``; at a rope ``L`` of the
cell a move is **stretched in time** by ``c = sqrt(L / L_i)``: the set-point at sample
``m`` is the stored one at ``m / c`` samples. A chain whose every length is ``c^2`` times
another's swings like it in a time ``c`` times as long, so the stretched move leaves the
chain at ``L`` the residual the stored move leaves at ``L_i`` with the links below the rope
``L_i / L`` as long, over ``c`` (in angle; a swing's angle goes as the acceleration's ``1 /
c``), and the box's rope spread maps onto itself. So the moves are designed over the
file's rope spread, with the payload spread widened down by the cell's ratio; the stretch
keeps the velocities, divides the acceleration by ``c`` and the jerk by ``c^2``. What the
tables cost in time against :func:`~antisway.planning.plan.plan_move` at the exact rope is
that stretch (the planner's own move at ``L`` is shorter than ``c`` times its move at
``L_i`` where the limits bind), the widened payload spread, and the stride.

A move is stored as the velocity at its block edges in whole units of ``v_max / 32000``
(16-bit integers; both sides read the same numbers), after a shrink of ``1e-3`` so the
rounding never passes a limit (a step of the rounded velocities is at most one unit more
than the shrunk one's, and a unit is well under a thousandth of ``a_max h``). The C tables
keep each run of at least :data:`MIN_RUN` equal velocities (a cruise) as one value and
its length. The velocity is linear within each block and the blocks are
whole samples, so the set-point the drive receives at sample ``m`` of the move is the
velocity at ``m dt``: the drive's ramp between samples reproduces the plan exactly, and the
travel ``sum (r_{m-1} + r_m) dt / 2`` is the move's integral, the target to rounding.
Stretched, the samples fall between the block edges, so the velocities are scaled by the
distance over the travel of the samples themselves
(:func:`~antisway.control.plan_kernels.sampled_travel`), which is again the target to
rounding.

A swing bound (``max_swing``, as ``[plan] max_swing_deg`` is for the planner) is held in
the linear model on the table rope and its cell box's corners
(:class:`~antisway.planning.programme.SwingBound`): by every short move over its blocks,
and by every ramp less the tolerance, since the mirrored ramp swings as the ramp does,
reversed, plus the two ramps' residuals (each within half the tolerance).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields
from functools import cached_property

import numpy as np

from ..constants import PLAN_POINTS
from ..executors import Executor, LocalExecutor, ProcessExecutor
from ..planning.programme import SwingBound, fixed_rope_map, programme, solve_lp, solve_ramp
from . import plan_cache
from .plan_kernels import plan_choose, plan_speed, table_point

__all__ = ["PlanTables", "PlannedDriveMove", "plan_tables", "runs", "PLAN_STRIDE", "STRIDE_FRACTION",
           "UNITS", "MIN_RUN"]

#: Block counts between two short-move entries (a move takes at most ``stride - 1``
#: blocks more than the planner's).
PLAN_STRIDE = 2
#: Past ``stride / STRIDE_FRACTION`` blocks the entries are this fraction of their block
#: count apart (a long move then takes at most 1.5 % more than the planner's).
STRIDE_FRACTION = 0.015
#: Block counts between two ramps tried, and the time a longer ramp must gain to be kept, s.
RAMP_STEP, RAMP_GAIN = 5, 0.05
#: The short moves end where a ramp, a cruise and the ramp mirrored take at most this much
#: longer, s.
CRUISE_SLACK = 0.1
_SHRINK = 1.0 - 1e-3
#: Velocity units per ``v_max``.
UNITS = 32000
#: The shortest run of equal velocities the C tables keep as one value.
MIN_RUN = 8


@dataclass(frozen=True)
class PlannedDriveMove:
    """One move chosen from the tables.

    Parameters
    ----------
    point : int
        The table rope it was designed at.
    entry : int
        The short move's entry, or ``-1 - k``: ramp k, a cruise and the ramp mirrored.
    scale : float
        The stored move's velocities times this (signed: the direction), in (0, 1].
    cruise : int
        Samples at the cruise speed (long moves).
    samples : int
        Samples from the start until the move is at rest.
    stretch : float
        The stored move's time stretched by this, >= 1 (``sqrt`` of the rope over the table
        rope).
    """

    point: int
    entry: int
    scale: float
    cruise: int
    samples: int
    stretch: float = 1.0


@dataclass(frozen=True, eq=False)
class PlanTables:
    """The planned moves of one crane and drive, over rope length.

    Parameters
    ----------
    ropes : ndarray, shape (R,)
        The table ropes, m, increasing.
    edges : ndarray, shape (R + 1,)
        The rope cells: a rope in ``[edges[i], edges[i + 1])`` reads point ``i``, whose rope
        is ``edges[i]``, m.
    block : int
        Samples per block.
    dt : float
        Sample time, s.
    ramps : tuple of tuple of ndarray
        Per rope, per ramp (block counts increasing), the velocity at its block edges 1 ..
        N (the last is the cruise speed), in units of ``unit`` (int16).
    shorts : tuple of tuple of ndarray
        Per rope, per entry (block counts increasing), the velocity at the inner block
        edges 1 .. N - 1, in units of ``unit`` (int16).
    v_max, a_max : float
        The drive limits the moves are planned at (used only while those are in force).
    tolerance : float
        Residual swing held over the box, rad.
    spread : (float, float)
        The box's relative rope and payload half-widths (before the cells widen the payload's).
    unit : float
        The velocity of one table unit, m/s (``v_max / UNITS``).
    max_swing : float or None
        The payload angle every move keeps to over the box while it moves, rad (None: no
        bound).
    """

    ropes: np.ndarray
    edges: np.ndarray
    block: int
    dt: float
    ramps: tuple
    shorts: tuple
    v_max: float
    a_max: float
    tolerance: float
    spread: tuple
    unit: float
    max_swing: float | None = None

    @property
    def block_time(self) -> float:
        return self.block * self.dt

    @cached_property
    def speeds(self) -> tuple:
        """``(ramps, shorts)`` as velocities, m/s (each unit count times ``unit``)."""
        return (tuple(tuple(q.astype(float) * self.unit for q in R) for R in self.ramps),
                tuple(tuple(q.astype(float) * self.unit for q in S) for S in self.shorts))

    @cached_property
    def reaches(self) -> tuple:
        """``(ramps, shorts)``: per rope, each ramp's and each short move's distance, m (a
        move's integral: the block edges' velocities summed in order, times the block
        time; a ramp's last edge counts half)."""
        h = self.block_time

        def summed(V):
            total = 0.0
            for v in V:
                total += float(v)
            return total

        ramps, shorts = self.speeds
        return (tuple(tuple(h * (summed(V[:-1]) + 0.5 * float(V[-1])) for V in R) for R in ramps),
                tuple(tuple(h * summed(V) for V in S) for S in shorts))

    @cached_property
    def room(self) -> float:
        """How far short of a runway end a planned move must end, m: the farthest any move
        comes to passing its goal when braking at ``a_max`` from its speed (a sample's
        travel at most; the moves are one way and end at rest), so the runway guard never
        acts on a planned move. Behind its start a move needs no room."""
        dt, b, a = self.dt, self.block, self.a_max
        worst = 0.0
        ramps, shorts = self.speeds
        moves = [np.concatenate([V, V[-2::-1]]) for R in ramps for V in R]  # no cruise
        for V in moves + [V for S in shorts for V in S]:
            edges = np.concatenate([[0.0], V, [0.0]])
            v = np.interp(np.arange(edges.size * b - b + 1) / b, np.arange(edges.size), edges)
            x = np.cumsum(v) * dt
            worst = max(worst, float(np.max(x - x[-1] + v * v / (2 * a) + v * dt)))
        return worst

    def ramp_reach(self, i: int, k: int) -> float:
        """The distance ramp ``k`` at point ``i`` covers, m."""
        return self.reaches[0][i][k]

    def short_reach(self, i: int, e: int) -> float:
        """The distance short entry ``e`` at point ``i`` covers, m."""
        return self.reaches[1][i][e]

    @property
    def n_values(self) -> int:
        """The velocities the tables hold."""
        return int(sum(v.size for s in self.ramps + self.shorts for v in s))

    def moves(self) -> list:
        """Every move in the C tables' order (per rope: its short moves, then its ramps)."""
        out = []
        for i in range(self.ropes.size):
            out += list(self.shorts[i]) + list(self.ramps[i])
        return out

    @property
    def nbytes(self) -> int:
        """The tables' size in the C code, bytes: the 16-bit velocities as runs
        (:func:`runs`; a 16-bit count and a 32-bit start a run), per move a 32-bit first
        run, 16-bit run and edge counts and a double reach, and per rope its cell (a
        double) and four 32-bit indices."""
        values, n_runs = 0, 0
        moves = self.moves()
        for q in moves:
            for count, vals in runs(q):
                values += len(vals)
                n_runs += 1
        return (2 * values + 6 * n_runs + 16 * len(moves) + 8 * (self.ropes.size + 1)
                + 16 * (self.ropes.size + 1))

    @cached_property
    def flat(self) -> dict:
        """The tables as :mod:`~antisway.control.plan_kernels` reads them, and the C prints
        them: lists of Python ints and floats (the 16-bit ones' values fit ``short``).

        Returns
        -------
        dict
            ``edges`` (R + 1,), ``short_first``, ``short_count``, ``ramp_first``,
            ``ramp_count`` (R + 1, the last 0), ``plan_len``, ``reach``, ``run0``, ``runs``
            (per move), ``run_count``, ``run_at`` (per run) and ``values``.
        """
        sf, sc, rf, rc, reach = [], [], [], [], []
        n = 0
        for i in range(self.ropes.size):
            sf.append(n); sc.append(len(self.shorts[i])); n += len(self.shorts[i])
            rf.append(n); rc.append(len(self.ramps[i])); n += len(self.ramps[i])
            reach += [float(r) for r in self.reaches[1][i]] + [float(r) for r in self.reaches[0][i]]
        moves = self.moves()
        run0, n_runs, count, at, values = [], [], [], [], []
        for q in moves:
            got = runs(q)
            run0.append(len(count)); n_runs.append(len(got))
            for c, vals in got:
                count.append(-c if len(vals) == 1 and c > 1 else c); at.append(len(values))
                values += [int(v) for v in vals]
        return dict(edges=[float(e) for e in self.edges], short_first=sf + [0], short_count=sc + [0],
                    ramp_first=rf + [0], ramp_count=rc + [0], plan_len=[int(V.size) for V in moves],
                    reach=reach, run0=run0, runs=n_runs, run_count=count, run_at=at, values=values)

    def _velocities(self) -> tuple:
        f = self.flat
        return (f["run0"], f["runs"], f["run_count"], f["run_at"], f["values"], float(self.unit))

    def point_of(self, rope: float) -> int:
        """The table rope whose cell holds ``rope`` (clamped to the ends)."""
        return table_point(float(rope), int(self.ropes.size), self.flat["edges"])

    def choose(self, rope: float, distance: float) -> PlannedDriveMove | None:
        """The fastest tabulated move of ``distance`` m (signed) at ``rope`` m
        (:func:`~antisway.control.plan_kernels.plan_choose`); None for no travel."""
        f = self.flat
        pick, scale = [0, 0, 0, 0], [0.0, 1.0]
        if not plan_choose(float(rope), float(distance), self.dt, int(self.ropes.size), f["edges"],
                           f["short_first"], f["short_count"], f["ramp_first"], f["ramp_count"],
                           f["plan_len"], f["reach"], *self._velocities(), self.block, pick, scale):
            return None
        return PlannedDriveMove(pick[0], pick[1], scale[0], pick[2], pick[3], scale[1])

    def speed(self, move: PlannedDriveMove, m: int) -> float:
        """The set-point ``m`` samples into ``move`` (the velocity at ``m dt``), m/s; 0 from
        ``move.samples`` on (:func:`~antisway.control.plan_kernels.plan_speed`)."""
        f = self.flat
        pick = [move.point, move.entry, move.cruise, move.samples]
        return plan_speed(int(m), pick, [move.scale, move.stretch], f["short_first"], f["ramp_first"],
                          f["plan_len"], *self._velocities(), self.block)


def runs(q, min_run: int = MIN_RUN) -> list:
    """A move's unit counts as runs: how the C tables hold them.

    Parameters
    ----------
    q : sequence of int
        The move's velocities, in table units.
    min_run : int
        The shortest run of equal counts kept as one value.

    Returns
    -------
    list of (int, tuple of int)
        ``(count, (value,))`` for a run of at least ``min_run`` equal counts, ``(count,
        counts)`` for the counts between such runs; in order, the counts summing to
        ``len(q)``.
    """
    q = [int(v) for v in q]
    out, i, lit = [], 0, []
    while i < len(q):
        j = i
        while j < len(q) and q[j] == q[i]:
            j += 1
        if j - i >= min_run:
            if lit:
                out.append((len(lit), tuple(lit)))
                lit = []
            out.append((j - i, (q[i],)))
        else:
            lit += q[i:j]
        i = j
    if lit:
        out.append((len(lit), tuple(lit)))
    return out


def _units(V, v_max, a_max, h, unit):
    """Velocities (m/s) as whole units of ``unit``, shrunk first so no step passes a limit."""
    q = np.rint(np.asarray(V, float) * _SHRINK / unit).astype(np.int16)
    edges = np.concatenate([[0.0], q.astype(float) * unit])
    if np.any(np.abs(edges) > v_max) or np.any(np.abs(np.diff(edges)) > a_max * h):
        raise ValueError("a tabulated move passes the drive's limits after rounding")
    return q


def _cell_box(crane_at, rope, lo_edge, hi_edge, spread, box_points):
    """The cranes a table rope's moves hold over: the rope spread, and the payload spread
    widened down by the cell (the cell's cranes, stretched in time to the table rope)."""
    crane = crane_at(rope)
    f = np.linspace(1 - spread[0], 1 + spread[0], box_points)
    p = (np.linspace((1 - spread[1]) * lo_edge / hi_edge, 1 + spread[1], box_points)
         if crane.n_links > 1 else [1.0])
    pairs = np.array([(a, c) for a in f for c in p])
    return crane.scaled(pairs[:, 0], pairs[:, 1])


def _farthest(N, h, v_max, a_max, rmap, pm, tol, n_dirs):
    """The farthest one-way rest-to-rest move of N blocks (the planner's may reverse for a
    moment on a short move; a trolley on the drive does not, so it can start at a runway
    end): (inner edge velocities, reach m), or None."""
    lp = programme(N, h, None, rmap, pm, tol, n_dirs, a_bounds=[(-a_max, a_max)] * N,
                   v_range=(0.0, v_max), end_speed=0.0)
    c = np.concatenate([-lp["reach"] / (v_max * N * h), np.zeros(lp["n_r"] + lp["nv"])])
    res = solve_lp(c, lp)
    if res.status != 0:
        return None
    a = res.x[:N]
    return np.cumsum(a * h)[:-1], float(lp["reach"] @ a)


def _ramps(h, v_max, a_max, rmap, pm, tol, n_dirs, n_max, longest):
    """The table's ramps to ``v_max``: from the first block count that holds the tolerance
    on (every :data:`RAMP_STEP` counts) while two of them fit the longest move, each ramp
    that loses :data:`RAMP_GAIN` s less than the ramps before it. Returns each ramp's
    velocity at edges 1 .. N, block counts increasing."""
    N = max(2, int(math.ceil(v_max / a_max / h - 1e-9)))
    got = solve_ramp(N, h, v_max, a_max, None, rmap, pm, tol / 2, n_dirs)
    while got is None:
        N += max(1, N // 8)
        if N > n_max:
            held = "tolerance and the swing bound" if hasattr(rmap, "swing") else "tolerance"
            raise ValueError(f"no ramp to v_max = {v_max:g} m/s within {n_max} blocks holds the "
                             f"{held} over the box: widen the {held} or narrow the box")
        got = solve_ramp(N, h, v_max, a_max, None, rmap, pm, tol / 2, n_dirs)
    kept = [(got[0], N * h - got[1] / v_max)]
    M = N + RAMP_STEP
    while M <= n_max:
        more = solve_ramp(M, h, v_max, a_max, None, rmap, pm, tol / 2, n_dirs)
        if more is not None:
            if 2 * more[1] > longest:
                break
            if M * h - more[1] / v_max < kept[-1][1] - RAMP_GAIN:
                kept.append((more[0], M * h - more[1] / v_max))
        M += RAMP_STEP
    return [np.cumsum(a * h) for a, _ in kept]


def _swing_cranes(crane_at, rope, lo_edge, hi_edge, spread):
    """The cranes a table rope's swing bound is held on, as the planner holds its own: the
    table rope's crane and its cell box's corners."""
    crane = crane_at(rope)
    f = (1 - spread[0], 1.0, 1 + spread[0])
    p = ((1 - spread[1]) * lo_edge / hi_edge, 1.0, 1 + spread[1]) if crane.n_links > 1 else (1.0,)
    pairs = np.array(sorted({(1.0, 1.0)} | {(a, c) for a in f[::2] for c in p[::2]}))
    return crane.scaled(pairs[:, 0], pairs[:, 1])


def _swing_maps(rmap, h, swing):
    """The residual maps of the ramps and of the short moves, with ``swing = (cranes, ramp
    bound, short bound)`` (rad) held on those cranes (None: no bound)."""
    if swing is None:
        return rmap, rmap
    cranes, ramp, short = swing
    return SwingBound(rmap, cranes, h, ramp), SwingBound(rmap, cranes, h, short)


def _rope_moves(task):
    """One table rope's ramps and short moves (a worker's task): ``task`` is ``(box, h,
    v_max, a_max, tol, n_dirs, n_max, stride, unit, longest, swing)``."""
    box, h, v_max, a_max, tol, n_dirs, n_max, stride, unit, longest, swing = task
    rmap, pm = fixed_rope_map(box, h)
    ramp_map, short_map = _swing_maps(rmap, h, swing)
    ramp_set = tuple(_units(V, v_max, a_max, h, unit)
                     for V in _ramps(h, v_max, a_max, ramp_map, pm, tol, n_dirs, n_max, longest))
    reaches = [h * unit * (float(np.sum(V[:-1].astype(float))) + 0.5 * float(V[-1]))
               for V in ramp_set]

    def cruising(D):  # the best ramp-cruise-ramp time over D m, s (inf: none fits)
        return min((2 * V.size * h + (D - 2 * R) / (float(V[-1]) * unit)
                    for V, R in zip(ramp_set, reaches) if D >= 2 * R), default=math.inf)

    entries, N = [], 2
    while N <= n_max:  # short moves up to the longest, while a cruise is slower
        got = _farthest(N, h, v_max, a_max, short_map, pm, tol, n_dirs)
        if got is not None:
            entries.append(_units(np.clip(got[0], -v_max, v_max), v_max, a_max, h, unit))
            if got[1] >= longest or N * h >= cruising(got[1]) - CRUISE_SLACK:
                break
        N += max(stride, int(STRIDE_FRACTION * N))
    return ramp_set, tuple(entries)


def plan_tables(crane_at, rope_range, v_max: float, a_max: float, dt: float, *,
                tolerance: float, longest: float, spread=(0.0, 0.0), block_time: float = 0.1,
                points: int = PLAN_POINTS, stride: int = PLAN_STRIDE, n_dirs: int = 12,
                box_points: int = 4, max_swing: float | None = None, progress=None,
                workers: int | None = None, executor: Executor | None = None,
                cache=None) -> PlanTables:
    """Tabulate the planned moves of a crane over its rope range.

    Parameters
    ----------
    crane_at : callable
        ``crane_at(rope) -> PendulumChain``, one crane at that rope length (m).
    rope_range : (float, float)
        Shortest and longest rope, m.
    v_max, a_max : float
        Drive limits, m/s and m/s^2.
    dt : float
        Sample time, s.
    tolerance : float
        Residual swing allowed after a move over the box, rad (the programmes hold 0.9 of
        it, as the planner does).
    longest : float
        The longest move, m (the runway's length): the short moves end there.
    spread : (float, float)
        Relative half-widths of the rope and payload lengths.
    block_time : float
        Block length, s (rounded to whole samples).
    points : int
        Table ropes, spaced geometrically over the range (1 for a fixed rope).
    stride : int
        Block counts between two short-move entries (more apart for long moves:
        :data:`STRIDE_FRACTION`).
    n_dirs, box_points : int
        The programmes' polygon directions and grid points per box axis.
    max_swing : float, optional
        The largest payload angle while moving, rad, above twice the tolerance and below
        45 deg (the module's docstring says how it is held).
    progress : callable, optional
        ``progress(done, total)``, called as the table ropes are done.
    workers : int, optional
        Processes the ropes are tabulated in (default: this process; no more than one a
        rope). Not with ``executor``.
    executor : Executor, optional
        Where the ropes are tabulated (:mod:`antisway.executors`: in this process, a pool,
        Dask), as the sweeps take it; the caller's, left open.
    cache : str or Path, optional
        A folder the tables are kept in between runs, by what they are made from
        (:mod:`~antisway.control.plan_cache`): found there, they are read, not made.

    Returns
    -------
    PlanTables
    """
    _check(points, stride, longest, workers, executor)
    swing = _swing_bounds(max_swing, tolerance)
    max_swing = None if swing is None else swing[1]
    ropes, edges = _rope_cells(rope_range, points)
    b = max(1, int(round(block_time / dt)))
    h, unit = b * dt, v_max / UNITS
    tasks = [(_cell_box(crane_at, float(rope), float(edges[i]), float(edges[i + 1]), spread, box_points),
              h, float(v_max), float(a_max), 0.9 * tolerance, n_dirs, 1500, stride, unit, float(longest),
              None if swing is None else
              (_swing_cranes(crane_at, float(rope), float(edges[i]), float(edges[i + 1]), spread),) + swing)
             for i, rope in enumerate(ropes)]
    key = None
    if cache is not None:
        key = plan_cache.tables_key((tasks, ropes, edges, b, float(dt), float(v_max), float(a_max),
                                     float(tolerance), tuple(float(s) for s in spread), max_swing))
        kept = plan_cache.load(cache, key)
        if kept is not None:
            if progress is not None:
                progress(len(tasks), len(tasks))
            return PlanTables(**kept)
    got = _tabulate(tasks, progress, workers, executor)
    tables = PlanTables(np.asarray(ropes, float), edges, b, float(dt), tuple(g[0] for g in got),
                        tuple(g[1] for g in got), float(v_max), float(a_max), float(tolerance),
                        tuple(float(s) for s in spread), float(unit), max_swing)
    if cache is not None:
        plan_cache.save(cache, key, {f.name: getattr(tables, f.name) for f in fields(tables)})
    return tables


def _rope_cells(rope_range, points):
    """The table ropes and the edges of their cells, m: the cells split the range
    geometrically, and each table rope is its cell's lower edge (a fixed rope: one point,
    its cell that rope alone)."""
    lo, hi = (float(v) for v in rope_range)
    points = 1 if hi <= lo else points
    edges = lo * (hi / lo) ** (np.arange(points + 1) / points) if hi > lo else np.array([lo, lo])
    edges[-1] = hi
    return edges[:-1].copy(), edges


def _check(points, stride, longest, workers, executor) -> None:
    """:func:`plan_tables`' counts, longest move and where it runs, or ValueError."""
    if not (isinstance(points, int) and 1 <= points <= 64):
        raise ValueError(f"plan points must be an integer in [1, 64] (got {points!r})")
    if not (isinstance(stride, int) and 1 <= stride <= 10):
        raise ValueError(f"plan stride must be an integer in [1, 10] (got {stride!r})")
    if not (math.isfinite(longest) and longest > 0):
        raise ValueError(f"longest must be a distance > 0 m (got {longest!r})")
    if executor is not None and workers is not None:
        raise ValueError("give workers or an executor, not both")
    if workers is not None and not (isinstance(workers, int) and workers >= 1):
        raise ValueError(f"workers must be a whole number >= 1 (got {workers!r})")


def _swing_bounds(max_swing, tolerance):
    """``(ramp bound, short bound)`` rad for ``max_swing`` (None: None), or ValueError."""
    if max_swing is None:
        return None
    if not (isinstance(max_swing, (int, float)) and 2 * tolerance < max_swing < math.pi / 4):
        raise ValueError(f"max_swing must lie in ({math.degrees(2 * tolerance):.3g}, 45) deg, "
                         f"above twice the tolerance (got {max_swing!r} rad)")
    return float(max_swing) - float(tolerance), float(max_swing)


def _tabulate(tasks, progress, workers, executor) -> list:
    """Each table rope's moves, on ``executor`` (the caller's), or in ``workers`` processes
    (None or 1: this process)."""
    if executor is not None:
        return executor.map(_rope_moves, tasks, progress)
    own = LocalExecutor() if workers in (None, 1) or len(tasks) == 1 else \
        ProcessExecutor(min(workers, len(tasks)))
    with own:
        return own.map(_rope_moves, tasks, progress)
