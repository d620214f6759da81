"""The fastest trolley move that ends sway-free over an uncertainty box, within drive limits.

Method. The trolley acceleration is held constant over blocks of ``b`` controller samples
(``h = b dt`` s), ``a_k`` on block k, so what the drive receives at its sample time is
exactly the plan. For a fixed number of blocks N (duration ``T = N h``) every requirement
is linear in ``a``:

* rest to rest at the target: ``sum_k a_k h = 0`` and ``sum_k a_k h (T - t_k - h/2) = D``;
* ``|a_k| <= a_max``; the velocity is piecewise linear, so ``|v| <= v_max`` everywhere
  is ``|h sum_{k<j} a_k| <= v_max`` at the block edges;
* residual swing: after the move, mode m of a crane of the box is a free oscillation of
  complex amplitude ``F_m = sum_k a_k h sinc(w_m h / 2) exp(-i w_m (t_k + h/2))`` times
  ``|c_m beta_m| / w_m`` rad in theta3 (``beta`` the modal input gain, ``c`` theta3's
  modal weight). ``|F_m| <= r_m`` is kept by projections on ``n_dirs`` directions (an
  inscribed polygon, conservative by ``cos(pi / n_dirs)``) and ``sum_m r_m <= tol`` at
  every box point: the linear residual bound of that crane.

Under a jerk limit the variables are the accelerations at the inner block edges instead,
linear between them and 0 at the move's ends, so the jerk is ``(a_{k+1} - a_k) / h``
everywhere and ``|a_{k+1} - a_k| <= j_max h`` bounds it; each edge's hat function has the
phasor ``h sinc^2(w_m h / 2) exp(-i w_m t_k)``, and the speed, now quadratic within a
block, is held to ``v_max - j_max h^2 / 32`` at the edges and the midpoints, which keeps
it within ``v_max`` at every instant.

scipy's HiGHS decides each linear programme; a bisection on N finds the shortest, and
the plan is then simulated on the nonlinear chain at the nominal lengths and every
corner and edge midpoint of the box. Should the nonlinear residual exceed the tolerance
there, the linear design tolerance is tightened and the plan made again.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..simulation import metrics
from .._validate import positive
from ..motion import AccelCommand, SCurveMove, TrapezoidalMove, shape
from .plan_request import (
    CRUISE_BLOCKS,
    MAX_PLAN_BLOCKS,
    MAX_PLAN_SAMPLES,
    PlanRequest,
    corrected_lengths,
    plan_request,
    rigid_body_time,
)
from .programme import (
    SwingBound,
    cruise_move,
    fixed_rope_map,
    hoisting_map,
    refine_on_chain,
    solve_move,
)
from ..shapers import FAMILIES, design_for_crane, get_family
from ..simulation.simulate import simulate

__all__ = ["MAX_PLAN_BLOCKS", "CRUISE_BLOCKS", "MAX_PLAN_SAMPLES", "CHECK_POINTS", "INTERIOR_POINTS",
           "interior_points", "cranes_at", "corrected_lengths", "PlannedMove", "rigid_body_time",
           "box_residuals", "plan_move", "shaped_at_limits", "matched_vtol", "shaped_moves", "tradeoff"]

#: The box is checked on the nonlinear chain at these (rope, payload) factors x spread.
CHECK_POINTS = tuple((a, b) for a in (-1.0, 0.0, 1.0) for b in (-1.0, 0.0, 1.0))


@dataclass(frozen=True, eq=False)
class PlannedMove:
    """A planned rest-to-rest trolley move.

    Parameters
    ----------
    time, accel, velocity, position : ndarray, shape (n_samples,)
        The trajectory at the controller's sample time from 0 to ``duration``: s, m/s^2,
        m/s, m.
    duration : float
        Move time, s.
    block_time : float
        Length of the blocks of constant acceleration, s.
    command : AccelCommand
        The same move, exact.
    rigid_body_time : float
        The minimum without sway constraints, s: bang-coast-bang, or the fastest S-curve
        under a jerk limit.
    residuals : ndarray, shape (n_checks,)
        Nonlinear residual swing at each of ``check_factors``, rad.
    check_factors : ndarray, shape (n_checks, 2)
        (rope, payload) length factors of the checked plants.
    tolerance, design_tolerance : float
        The residual allowed, and the one the linear programme was held to, rad.
    shorter_infeasible : bool
        The programme one block shorter was infeasible (the duration is minimal to one
        block).
    chain_iterations : tuple of tuple of float
        Where the linear model's plan failed on the chain: the worst residual (rad) of each
        successive linear programme on the chain, one tuple per block count tried (empty
        when the linear plan held).
    jerk_max : float or None
        The jerk limit the move keeps at every instant, m/s^3 (None: piecewise-constant
        acceleration).
    max_swing : float or None
        The bound on the payload angle during the move the programme held, rad (None:
        none).
    peak_swing : float
        The largest payload angle during the move on the nominal crane, rad (its linear
        model; with a hoist, the chain).
    """

    time: np.ndarray
    accel: np.ndarray
    velocity: np.ndarray
    position: np.ndarray
    duration: float
    block_time: float
    command: AccelCommand
    rigid_body_time: float
    residuals: np.ndarray
    check_factors: np.ndarray
    tolerance: float
    design_tolerance: float
    shorter_infeasible: bool
    chain_iterations: tuple = ()
    jerk_max: float | None = None
    max_swing: float | None = None
    peak_swing: float = float("nan")

    @property
    def worst_residual(self) -> float:
        return float(np.max(self.residuals))

    def to_dict(self) -> dict:
        return {"duration_s": self.duration, "rigid_body_time_s": self.rigid_body_time,
                "over_rigid_body_pct": 100 * (self.duration / self.rigid_body_time - 1),
                "block_time_s": self.block_time, "jerk_max_m_s3": self.jerk_max,
                "max_swing_deg": None if self.max_swing is None else float(np.degrees(self.max_swing)),
                "peak_swing_deg": float(np.degrees(self.peak_swing)),
                "tolerance_deg": float(np.degrees(self.tolerance)),
                "worst_residual_deg": float(np.degrees(self.worst_residual)),
                "design_tolerance_deg": float(np.degrees(self.design_tolerance)),
                "shorter_by_one_block_infeasible": self.shorter_infeasible,
                "chain_iterations_deg": [[float(np.degrees(r)) for r in it]
                                         for it in self.chain_iterations],
                "time_s": self.time.tolist(), "accel": self.accel.tolist(),
                "velocity": self.velocity.tolist(), "position": self.position.tolist()}


def _box(crane, spread, points):
    """The cranes of the box (flat) as ``(rope, payload)`` factor pairs and the chain batch."""
    s_rope, s_pay = spread
    f = np.linspace(-1.0, 1.0, points)
    pairs = [(1 + a * s_rope, 1 + b * s_pay) for a in f for b in (f if crane.n_links > 1 else [0.0])]
    pairs = np.array(sorted(set(pairs)))
    return pairs, crane.scaled(pairs[:, 0], pairs[:, 1])


#: Block counts tried on the nonlinear chain (each 5 % longer) before the planner gives up.
SLP_LENGTHENINGS = 6


def _infeasible_cause(message, box, hoist, h, n_max, distance, v_max, a_max, jerk_max,
                      max_swing, tol, n_dirs) -> str:
    """Why no move was found: the jerk limit or the swing bound where the move is found
    without it, else ``message`` (the residual tolerance and the box)."""
    if jerk_max is None and max_swing is None:
        return message
    if hoist is None:
        rmap, pm = fixed_rope_map(box, h, False)
    else:
        rmap, pm = hoisting_map(box, hoist, h, n_max, ramps=False)
    try:
        _shortest(distance, v_max, a_max, None, rmap, pm, tol, h, n_max, n_dirs)
    except ValueError:
        return message
    if max_swing is not None:
        return (f"no move keeps the swing within max_swing = {np.degrees(max_swing):.3g} deg "
                f"([plan] max_swing_deg) within max_duration = {n_max * h:g} s, though moves "
                "reach the residual tolerance without that bound: raise max_swing_deg")
    steep = 2.0 * a_max / h  # a jerk at least this steep cannot bind between blocks
    advice = (f"a limit above 2 a_max / block_time = {steep:g} m/s^3 does not bind at this "
              "block_time: leave it out" if jerk_max >= steep else "raise jerk_max")
    return (f"no move holds jerk_max = {jerk_max:g} m/s^3 ([plan] or [drive] jerk_max) within "
            f"max_duration = {n_max * h:g} s, though moves reach the residual tolerance without "
            f"a jerk limit: {advice}")


def _shortest(distance, v_max, a_max, jerk_max, rmap, pm, tol, h, n_max, n_dirs):
    """(N, variables, shorter_infeasible) of the fewest blocks that are feasible."""
    def solve(N):
        return solve_move(N, h, distance, v_max, a_max, jerk_max, rmap, pm, tol, n_dirs)

    n_lo = max(2, int(np.floor(rigid_body_time(distance, v_max, a_max, jerk_max) / h)) - 1)
    lo_tested = False  # n_lo starts as a bound, not as a solved programme
    n_hi = min(n_lo + 1, n_max)
    best = solve(n_hi)
    while best is None:
        n_lo, n_hi, lo_tested = n_hi, min(n_max, int(np.ceil(n_hi * 1.25)) + 1), True
        best = solve(n_hi)
        if best is None and n_hi >= n_max:
            raise ValueError(f"no move reaches the residual tolerance within max_duration = "
                             f"{n_max * h:g} s: widen the tolerance, narrow the box or allow "
                             "a longer move")
    while n_hi - n_lo > 1:
        mid = (n_lo + n_hi) // 2
        trial = solve(mid)
        if trial is None:
            n_lo, lo_tested = mid, True
        else:
            n_hi, best = mid, trial
    # one block shorter is infeasible: already solved, or solved now
    shorter_infeasible = (lo_tested and n_lo == n_hi - 1) or solve(n_hi - 1) is None
    return n_hi, best, shorter_infeasible


def interior_points(n: int, dims: int, seed: int = 0) -> np.ndarray:
    """A Latin-hypercube sample of the box's interior: ``n`` points in ``(-1, 1)^dims``.

    Parameters
    ----------
    n : int
        Points (0: none).
    dims : int
        Axes (1 for a single link's rope, 2 for rope and payload).
    seed : int
        Of the sample (fixed, so that a plan is reproducible).

    Returns
    -------
    ndarray, shape (n, dims)
        Each axis cut into ``n`` equal strata, one point in each, strata paired at random.
    """
    rng = np.random.default_rng(seed)
    u = (np.stack([rng.permutation(n) for _ in range(dims)], axis=1) + rng.random((n, dims))) / max(n, 1)
    return 2.0 * u - 1.0


#: Latin-hypercube points of the box's interior that a plan is checked at, beside the
#: corners, edge midpoints and the nominal crane.
INTERIOR_POINTS = 6


def cranes_at(crane, factors):
    """The cranes of the box at ``factors``.

    Parameters
    ----------
    crane : PendulumChain
        The nominal crane.
    factors : ndarray, shape (n, 2) or (n, 4)
        Rope and payload length factors, and optionally the payload's mass factor and the
        slowest mode's damping ratio (:meth:`~antisway.plants.chain.PendulumChain.varied`).

    Returns
    -------
    PendulumChain
        Batch ``(n,)``.
    """
    f = np.asarray(factors, float)
    box = crane.scaled(f[:, 0], f[:, 1])
    return box.varied(f[:, 2], f[:, 3]) if f.shape[1] > 2 else box


def box_residuals(crane, command, spread, window: float = 30.0,
                  hoist=None, interior: int = 0, mass_spread: float = 0.0,
                  zeta_max: float = 0.0, corrected=None) -> tuple[np.ndarray, np.ndarray]:
    """Nonlinear residual swing of a command at the nominal lengths and around the box.

    Parameters
    ----------
    crane : PendulumChain
        The nominal crane.
    command : AccelCommand
    spread : float or (float, float)
        Relative half-widths of the rope and payload lengths.
    window : float
        Residual window after all motion stops, s.
    hoist : HoistMove, optional
        A hoist during the move.
    interior : int
        Latin-hypercube points of the interior checked too (:func:`interior_points`).
    mass_spread : float
        Relative half-width of the payload's mass against the hook's (a chain only).
    zeta_max : float
        Largest damping ratio of the slowest mode (the box runs from 0).
    corrected : (float, float), optional
        Rope and payload length factors of a corrected crane (:func:`corrected_lengths`):
        the box is then swept from the model (0) to the corrected crane (1), at 0, 1/2 and
        1 and along the interior points' extra axis.

    Returns
    -------
    factors : ndarray, shape (n, 2), or (n, 4) with a mass spread or damping
        (rope, payload[, mass, zeta]) factors: every point of the box's 3 x 3 (x 3 x 3)
        grid (its centre, corners, edge and face midpoints; fewer for one link or a fixed
        rope), three times along a correction, then the interior points.
    residuals : ndarray, shape (n,)
        rad.
    """
    spread = np.broadcast_to(np.asarray(spread, float), (2,))
    two = crane.n_links > 1
    mass = mass_spread if two else 0.0
    extra = mass > 0 or zeta_max > 0
    pts = sorted({(1 + a * spread[0], 1 + b * spread[1]) for a, b in CHECK_POINTS
                  if two or b == 0.0})
    if extra:
        pts = sorted({p + (1 + c * mass, (0.5 + 0.5 * e) * zeta_max) for p in pts
                      for c in (-1.0, 0.0, 1.0) for e in (-1.0, 0.0, 1.0)})
    corr = np.log(np.asarray((1.0, 1.0) if corrected is None else corrected, float))

    def along(p, e):  # a point of the box moved a fraction e of the way to the correction
        return (p[0] * float(np.exp(e * corr[0])), p[1] * float(np.exp(e * corr[1]))) + tuple(p[2:])

    corrected = bool(np.any(corr != 0))
    if corrected:
        pts = sorted({along(p, e) for p in pts for e in (0.0, 0.5, 1.0)})
    axes = [spread[0] > 0, two and spread[1] > 0, mass > 0, zeta_max > 0, corrected]
    if interior and any(axes):
        lhs = interior_points(interior, int(sum(axes)))
        for q in lhs:
            u = iter(q)
            x = [next(u) if on else 0.0 for on in axes]
            p = (1 + x[0] * spread[0], 1 + x[1] * spread[1])
            p = p + ((1 + x[2] * mass, (0.5 + 0.5 * x[3]) * zeta_max) if extra else ())
            pts.append(along(p, 0.5 + 0.5 * x[4]) if corrected else p)
    f = np.array(pts)
    end = max(command.end_time, hoist.end_time if hoist is not None else 0.0)
    r = simulate(cranes_at(crane, f), command, end + window, hoist=hoist)
    return f, metrics.residual_swing(r, window)


def plan_move(crane, distance: float, v_max: float, a_max: float, *, tolerance: float,
              sample_time: float, spread=(0.0, 0.0), jerk_max: float | None = None,
              block_time: float = 0.1, max_duration: float | None = None, box_points: int = 4,
              n_dirs: int = 12, window: float = 30.0, hoist=None, mass_spread: float = 0.0,
              zeta_max: float = 0.0, correction=None, max_swing: float | None = None) -> PlannedMove:
    """The shortest rest-to-rest move whose residual swing stays under a tolerance over the box.

    Piecewise-constant acceleration over blocks (piecewise linear under a jerk limit); one
    linear programme (HiGHS) per block count on the linear model's residual map, bisected
    to the fewest blocks, then checked on the nonlinear chain.

    Parameters
    ----------
    crane : PendulumChain
        One crane (batch shape ``()``), nominal lengths.
    distance : float
        Travel, m.
    v_max, a_max : float
        Speed (m/s) and acceleration (m/s^2) limits.
    tolerance : float
        Residual swing allowed after the move, rad.
    sample_time : float
        Controller sample time, s; blocks are whole numbers of samples.
    spread : float or (float, float)
        Relative half-widths of the rope and payload lengths, in [0, 0.5).
    jerk_max : float, optional
        Jerk limit, m/s^3: the acceleration is then linear between the block edges and 0 at
        both ends, ``|jerk| <= jerk_max`` at every instant, and ``|v| <= v_max`` holds
        between the edges too.
    block_time : float
        Length of the blocks (rounded to samples), s.
    max_duration : float, optional
        Longest move considered, s (default 5 times the rigid-body minimum).
    box_points : int
        Grid points per box axis in the linear programme.
    n_dirs : int
        Directions of the polygon that bounds each residual phasor.
    window : float
        Residual window of the nonlinear check, s.
    hoist : HoistMove, optional
        A hoist during the move (the rope follows it, so only the payload spread applies; a
        rope spread must be 0). The residual map then comes from the linear time-varying
        model; the residual is measured once the trolley and the hoist have both stopped.
    mass_spread : float
        Relative half-width of the payload's mass against the hook's, in [0, 0.5) (a chain
        only: a point mass's swing does not depend on it).
    zeta_max : float
        Largest damping ratio of the slowest mode, in [0, 0.3]: the box runs from an
        undamped crane to this one (damping at the rope's joint).
    correction : sequence of float, optional
        Measured over model frequency per mode, lowest first (``[correction]``): the box
        then runs from the model to the crane with these frequencies
        (:func:`corrected_lengths`), so the plan holds on both and between.
    max_swing : float, optional
        Largest payload angle allowed during the move, rad, held inside every programme at
        the nominal crane and the box's corners (:class:`~antisway.planning.programme.
        SwingBound`); not with a jerk limit or a hoist.

    Returns
    -------
    PlannedMove

    Raises
    ------
    ValueError
        Bad limits, an empty or too wide box, a correction no lengths give (or one with a
        hoist), a tolerance the block grid cannot meet, or no feasible move within
        ``max_duration``.
    """
    req = plan_request(crane, distance, v_max, a_max, tolerance, sample_time, spread, jerk_max,
                       block_time, max_duration, box_points, hoist, mass_spread, zeta_max,
                       correction, max_swing)
    box = _programme_box(crane, req, box_points)
    programme = _Programme(req.distance, req.v_max, req.a_max, req.jerk_max, req.h, req.n_max,
                           n_dirs, *_residual_map(crane, req, box))
    checked = _BoxCheck(crane, req.spread, window, hoist, req.mass_spread, req.zeta_max,
                        req.lengths)
    return _planned_move(crane, req, _solved(req, programme, checked, box))


def _programme_box(crane, req: PlanRequest, box_points: int):
    """The cranes the linear programmes hold the residual at: the rope and payload grid of
    the box, at the model and the corrected crane, and the corners of the mass and damping
    axes."""
    pairs, box = _box(crane, req.spread, box_points)
    if req.lengths is not None:  # the box at the model and at the corrected crane
        pairs = np.vstack([pairs, pairs * np.array(req.lengths)])
        box = crane.scaled(pairs[:, 0], pairs[:, 1])
    masses = [1 - req.mass_spread, 1 + req.mass_spread] if req.mass_spread and crane.n_links > 1 \
        else [1.0]
    zetas = [0.0, req.zeta_max] if req.zeta_max else [0.0]
    if len(masses) * len(zetas) > 1:
        var = np.array([(m, z) for m in masses for z in zetas])
        box = box.varied(var[:, :1], var[:, 1:]).flat((var.shape[0], box.shape[0]))
    return box


def _residual_map(crane, req: PlanRequest, box):
    """(residual map, its programme matrices) over ``box``, with the swing bound held at
    the nominal crane and the box's corners."""
    if req.hoist is None:
        rmap, pm = fixed_rope_map(box, req.h, req.jerk_max is not None)
    else:
        rmap, pm = hoisting_map(box, req.hoist, req.h, req.n_max, ramps=req.jerk_max is not None)
    if req.max_swing is not None:
        pays = (-1, 1) if crane.n_links > 1 else (0,)
        s_rope, s_pay = req.spread
        corners = np.array(sorted({(1.0, 1.0)} | {(1 + a * s_rope, 1 + b * s_pay)
                                                  for a in (-1, 1) for b in pays}))
        rmap = SwingBound(rmap, crane.scaled(corners[:, 0], corners[:, 1]), req.h, req.max_swing)
    return rmap, pm


@dataclass(frozen=True, eq=False)
class _Solved:
    """A move that holds the tolerance over the box: its command, the checked cranes'
    factors and residuals (rad), the linear design tolerance (rad), whether one block fewer
    is infeasible, and each refinement on the chain's history of residuals."""

    command: AccelCommand
    factors: np.ndarray
    residuals: np.ndarray
    design_tol: float
    shorter: bool
    iterations: list


def _solved(req: PlanRequest, programme: _Programme, checked: _BoxCheck, box) -> _Solved:
    """The linear plan at a design tolerance tightened until the nonlinear check holds,
    refined on the chain where the linear model does not."""
    design_tol = 0.9 * req.tolerance
    iterations = []
    for _ in range(4):
        cmd, shorter, blocks = _linear_plan(req, programme, box, design_tol)
        factors, res = checked.residuals(cmd)
        if np.max(res) <= req.tolerance:
            return _Solved(cmd, factors, res, design_tol, shorter, iterations)
        if blocks is not None and req.hoist is None:
            # the linear model does not hold: iterate programmes on the chain itself
            got, histories = _plan_on_chain(programme, checked, factors, *blocks, design_tol,
                                            req.tolerance)
            iterations += histories
            if got is not None:
                return _Solved(got.command, got.factors, got.residuals, design_tol, False,
                               iterations)
        design_tol *= 0.9 * req.tolerance / float(np.max(res))
    raise ValueError(f"the plan's nonlinear residual {np.degrees(np.max(res)):.3g} deg stays "
                     f"above the tolerance {np.degrees(req.tolerance):.3g} deg over the box, also "
                     f"after {sum(len(i) for i in iterations)} linear programmes on the "
                     "nonlinear chain: allow a longer move (max_duration), narrow the box or "
                     "widen the tolerance")


def _linear_plan(req: PlanRequest, programme: _Programme, box, design_tol):
    """(command, one block fewer infeasible, (block variables, count) or None for a cruise)
    of the linear programmes at ``design_tol``."""
    if req.cruising:
        planned = cruise_move(req.distance, req.v_max, req.a_max, req.jerk_max, programme.rmap,
                              programme.pm, design_tol, req.h, req.dt, programme.n_dirs,
                              min(req.n_max, MAX_PLAN_BLOCKS))
        if planned is not None:
            return planned[0], planned[1], None
    try:
        N, accel, shorter = _shortest(req.distance, req.v_max, req.a_max, req.jerk_max,
                                      programme.rmap, programme.pm, design_tol, req.h, req.n_max,
                                      programme.n_dirs)
    except ValueError as err:
        raise ValueError(_infeasible_cause(str(err), box, req.hoist, req.h, req.n_max,
                                           req.distance, req.v_max, req.a_max, req.jerk_max,
                                           req.max_swing, design_tol, programme.n_dirs)) from None
    accel = np.clip(accel, -req.a_max, req.a_max)
    return _command(accel, req.h, req.distance, req.jerk_max), shorter, (accel, N)


def _planned_move(crane, req: PlanRequest, solved: _Solved) -> PlannedMove:
    """The solved move sampled at the controller's cycle, within the drive's limits, with
    its peak swing on the nominal crane."""
    cmd = solved.command
    duration = float(cmd.end_time)
    time = req.dt * np.arange(int(round(duration / req.dt)) + 1)
    a_s, v_s, x_s = cmd.evaluate(time)
    a_s = np.append(cmd.segment_values(time[:-1])[0], 0.0)  # sample k holds its block's value
    # the set-points a drive receives never pass its limits, not even by a rounding
    a_s, v_s = np.clip(a_s, -req.a_max, req.a_max), np.clip(v_s, -req.v_max, req.v_max)
    during = simulate(crane, cmd, duration, model="linear" if req.hoist is None else "nonlinear",
                      hoist=req.hoist)
    return PlannedMove(time, a_s, v_s, x_s, duration, float(req.h), cmd, req.t_rigid,
                       solved.residuals, solved.factors, req.tolerance, solved.design_tol,
                       solved.shorter, tuple(tuple(float(r) for r in it)
                                             for it in solved.iterations),
                       req.jerk_max, req.max_swing, float(np.max(metrics.peak_swing(during))))


@dataclass(frozen=True, eq=False)
class _Programme:
    """What the linear programmes of one plan share: the move (m, m/s, m/s^2, m/s^3), the
    block length h (s), the most blocks, the directions of the residual's linearisation,
    and the residual map and its programme matrices."""

    distance: float
    v_max: float
    a_max: float
    jerk_max: float | None
    h: float
    n_max: int
    n_dirs: int
    rmap: object
    pm: object

    def solve(self, N: int, design_tol: float):
        """The block accelerations of the programme of ``N`` blocks (None: infeasible)."""
        return solve_move(N, self.h, self.distance, self.v_max, self.a_max, self.jerk_max,
                          self.rmap, self.pm, design_tol, self.n_dirs)


@dataclass(frozen=True, eq=False)
class _BoxCheck:
    """The nonlinear check of a move over the box: the nominal crane, the rope and payload
    half-widths, the residual window (s), the hoist, the mass and damping axes and the
    corrected lengths."""

    crane: object
    spread: tuple
    window: float
    hoist: object
    mass_spread: float
    zeta_max: float
    corrected: object

    def residuals(self, cmd):
        """(factors, residuals rad) of ``cmd`` at the checked cranes (:func:`box_residuals`)."""
        return box_residuals(self.crane, cmd, self.spread, self.window, self.hoist,
                             INTERIOR_POINTS, self.mass_spread, self.zeta_max, self.corrected)


@dataclass(frozen=True, eq=False)
class _ChainPlan:
    """A move planned on the nonlinear chain, with its checked cranes' factors and
    residuals (rad)."""

    command: AccelCommand
    factors: np.ndarray
    residuals: np.ndarray


def _plan_on_chain(prog: _Programme, checked: _BoxCheck, factors, accel, N, design_tol,
                   tolerance):
    """The linear plan refined on the nonlinear chain
    (:func:`~antisway.planning.programme.refine_on_chain`) at its block count, then at counts
    5 % longer each (started from the linear plan there), until
    the chain's residual is within ``tolerance`` at every checked crane. (Bisecting back
    between the last count that failed and the one that held, from the move that held
    squeezed in time, saved 0.3 s of the fast gantry's 15.9 s and tripled the planning
    time, so it is not done.)

    Returns
    -------
    _ChainPlan or None
        The move (None: none found).
    list
        Each refinement's history of residuals.
    """
    check = cranes_at(checked.crane, factors)
    histories = []
    for _ in range(SLP_LENGTHENINGS):
        refined, history = refine_on_chain(accel, prog.h, prog.distance, prog.v_max, prog.a_max,
                                           prog.jerk_max, check, design_tol, prog.n_dirs,
                                           prog.rmap if isinstance(prog.rmap, SwingBound) else None)
        histories.append(history)
        if refined is not None:
            cmd = _command(np.clip(refined, -prog.a_max, prog.a_max), prog.h, prog.distance,
                           prog.jerk_max)
            f, res = checked.residuals(cmd)
            if np.max(res) <= tolerance:
                return _ChainPlan(cmd, f, res), histories
        N = min(prog.n_max, int(np.ceil(N * 1.05)))
        accel = prog.solve(N, design_tol)
        if accel is None:
            return None, histories
    return None, histories


def _command(x, h, distance, jerk_max=None):
    """The plan's variables as an exact command, with the last rounding of the position
    taken up by scaling (the programme's equalities hold to its tolerance, ~1e-9): block
    accelerations, or with a jerk limit the inner edges' (linear between, 0 at both ends)."""
    N = x.size + (jerk_max is not None)
    bp = h * np.arange(N + 1)
    if jerk_max is None:
        cmd = AccelCommand(bp, x, np.zeros(N), "planned")
        v_end = cmd.final_velocity
        if abs(v_end) > 0:  # remove the programme's rounding of the final velocity
            x = x - v_end / (N * h)
            cmd = AccelCommand(bp, x, np.zeros(N), "planned")
        return AccelCommand(bp, x * distance / cmd.final_position, np.zeros(N), "planned")
    x = x - np.sum(x) / x.size  # the final speed, h sum(x), to 0
    edges = np.concatenate([[0.0], x, [0.0]])
    cmd = AccelCommand(bp, edges[:-1], np.diff(edges) / h, "planned, jerk-limited")
    edges = edges * distance / cmd.final_position
    return AccelCommand(bp, edges[:-1], np.diff(edges) / h, "planned, jerk-limited")


def shaped_at_limits(move_distance: float, shaper, v_max: float, a_max: float,
                     jerk_max: float | None = None) -> AccelCommand:
    """A shaped trapezoid (or S-curve) whose *shaped* command uses the full limits.

    A shaper with positive impulses spreads the acceleration, so the unshaped move can
    accelerate harder: its acceleration is raised (bisection) until the shaped command's
    peak equals ``a_max``; the cruise speed stays ``v_max`` (impulses sum to 1). Under a
    jerk limit the unshaped move is the fastest S-curve (:meth:`~antisway.motion.
    SCurveMove.from_limits`), its jerk raised in proportion to its acceleration, until the
    shaped command's peak acceleration reaches ``a_max`` or its peak jerk ``jerk_max``.

    Parameters
    ----------
    move_distance : float
        m.
    shaper : Shaper
    v_max, a_max : float
        m/s, m/s^2.
    jerk_max : float, optional
        m/s^3.

    Returns
    -------
    AccelCommand
    """

    def peak(a):
        if jerk_max is None:
            cmd = shape(TrapezoidalMove.from_limits(move_distance, v_max, a), shaper)
            return float(np.max(np.abs(cmd.accel))), cmd
        cmd = shape(SCurveMove.from_limits(move_distance, v_max, a, jerk_max * a / a_max), shaper)
        return max(cmd.peak_accel, float(np.max(np.abs(cmd.jerk))) * a_max / jerk_max), cmd

    lo, hi = a_max, a_max
    p, best = peak(a_max)
    while True:
        p_hi, c_hi = peak(hi * 2)
        if p_hi > a_max * (1 + 1e-12) or hi > 1e3 * a_max:
            break
        hi *= 2
        best = c_hi
    hi *= 2
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        p, c = peak(mid)
        if p <= a_max * (1 + 1e-12):
            lo, best = mid, c
        else:
            hi = mid
    return best


def matched_vtol(crane, distance: float, v_max: float, a_max: float, tolerance: float,
                 window: float = 30.0) -> float:
    """The relative residual (vtol) that matches an absolute tolerance.

    Parameters
    ----------
    crane : PendulumChain
    distance, v_max, a_max : float
        The fastest unshaped move: m, m/s, m/s^2.
    tolerance : float
        Residual swing allowed, rad.
    window : float
        Residual window, s.

    Returns
    -------
    float
        ``tolerance`` over the unshaped fastest move's residual, with a 10 % margin, clipped
        to [1e-3, 0.5]: so EI and robust shapers are designed for the planner's tolerance.
    """

    move = TrapezoidalMove.from_limits(distance, v_max, a_max).command()
    base = float(metrics.residual_swing(simulate(crane, move, move.end_time + window), window))
    return float(np.clip(0.9 * tolerance / max(base, 1e-300), 1e-3, 0.5))


def _comparison(families):
    """The families compared with the planner: those named, or the registry's default."""
    if families is None:
        return [f for f in FAMILIES.values() if f.in_comparison]
    return [get_family(f) for f in families]


def shaped_moves(crane, distance: float, v_max: float, a_max: float, spread, vtol: float = 0.05,
                 families=None, window: float = 30.0, jerk_max: float | None = None,
                 correction=None) -> list[dict]:
    """Move time and worst nonlinear residual over the box of shaped trapezoids and S-curves.

    Each family designed for the nominal crane as its traits say (on every mode, the lowest
    only, or over the box): plain (the shaper's length added to the fastest trapezoid) and
    at the drive limits (:func:`shaped_at_limits`); under a jerk limit, the fastest S-curve
    shaped the same two ways beside them.

    Parameters
    ----------
    crane : PendulumChain
    distance, v_max, a_max : float
        m, m/s, m/s^2.
    spread : float or (float, float)
        Box half-widths.
    vtol : float
        Relative residual of the EI and robust designs (see :func:`matched_vtol`).
    families : sequence of str, optional
        Shaper families; default those of the registry marked ``in_comparison``.
    window : float
        Residual window, s.
    jerk_max : float, optional
        Jerk limit, m/s^3: S-curves join the table.
    correction : sequence of float, optional
        Frequency factors per mode (as :func:`plan_move`): the shapers are designed for the
        corrected crane, and checked over the box from the model to it.

    Returns
    -------
    list of dict
        Per shaper, ``profile`` ("trapezoid" or "s-curve") and ``how`` ("plain" or "at
        limits"): ``move_time_s``, ``worst_residual_deg``, ``peak_accel_m_s2``,
        ``peak_speed_m_s`` and ``peak_jerk_m_s3`` (None where the acceleration steps).
    """

    lengths = None if correction is None else corrected_lengths(crane, correction)
    target = crane if lengths is None else crane.scaled(*lengths)
    designs = [(f.name, design_for_crane(f, target, 0.0, vtol, spread))
               for f in _comparison(families)]
    profiles = [("trapezoid", TrapezoidalMove.from_limits(distance, v_max, a_max), None)]
    if jerk_max is not None:
        jerk_max = positive("jerk_max", jerk_max, allow_array=False)
        profiles.append(("s-curve", SCurveMove.from_limits(distance, v_max, a_max, jerk_max),
                         jerk_max))
    rows = []
    for name, s in designs:
        for profile, plain, jerk in profiles:
            for how, cmd in (("plain", shape(plain, s)),
                             ("at limits", shaped_at_limits(distance, s, v_max, a_max, jerk))):
                _, res = box_residuals(crane, cmd, spread, window, corrected=lengths)
                _, v, _ = cmd.evaluate(np.linspace(0, cmd.end_time, 2001))
                rows.append({"shaper": name, "profile": profile, "how": how,
                             "move_time_s": cmd.end_time,
                             "worst_residual_deg": float(np.degrees(np.max(res))),
                             "peak_accel_m_s2": cmd.peak_accel,
                             "peak_speed_m_s": float(np.max(np.abs(v))),
                             "peak_jerk_m_s3": None if cmd.largest_step > 1e-9 * a_max else
                             float(np.max(np.abs(cmd.jerk)))})
    return rows


def tradeoff(crane, distance: float, v_max: float, a_max: float, *, tolerance: float,
             sample_time: float, widths=(0.0, 0.05, 0.1, 0.15, 0.2, 0.25), vtol: float = 0.05,
             families=None, design_spread: float = 0.1,
             **plan_kwargs) -> list[dict]:
    """Move time against the width of the box over which the residual stays under tolerance.

    Parameters
    ----------
    crane : PendulumChain
    distance, v_max, a_max : float
        m, m/s, m/s^2.
    tolerance : float
        rad.
    sample_time : float
        s.
    widths : sequence of float
        Half-widths of the box (rope and payload alike).
    vtol : float
        Relative residual of the EI and robust designs.
    families : sequence of str, optional
        Shaper families; default those of the registry marked ``in_comparison``.
    design_spread : float
        The box the box families (robust, si) are designed for.
    **plan_kwargs
        Passed to :func:`plan_move`; a ``jerk_max`` among them makes the shaped moves
        S-curves (:func:`shaped_at_limits`), and a ``correction`` designs them for the
        corrected crane and checks them over the box from the model to it.

    Returns
    -------
    list of dict
        Per width and method: move time, worst residual, ``within`` where it meets the
        tolerance, and the ``profile`` ("planned", or the shaped "trapezoid" or "s-curve").
    """

    rows = []
    for w in widths:
        p = plan_move(crane, distance, v_max, a_max, tolerance=tolerance, sample_time=sample_time,
                      spread=(w, w), **plan_kwargs)
        rows.append({"method": "planner", "width": w, "move_time_s": p.duration,
                     "worst_residual_deg": float(np.degrees(p.worst_residual)), "within": True,
                     "profile": "planned"})
    box = (design_spread, design_spread)
    correction = plan_kwargs.get("correction")
    lengths = None if correction is None else corrected_lengths(crane, correction)
    target = crane if lengths is None else crane.scaled(*lengths)
    designs = [(f"{f.name} +-{100 * design_spread:g} %" if f.needs_box else f.name,
                design_for_crane(f, target, 0.0, vtol, box)) for f in _comparison(families)]
    for name, s in designs:  # S-curves under the plan's jerk limit, trapezoids without
        cmd = shaped_at_limits(distance, s, v_max, a_max, plan_kwargs.get("jerk_max"))
        for w in widths:
            _, res = box_residuals(crane, cmd, (w, w), corrected=lengths)
            worst = float(np.max(res))
            rows.append({"method": name, "width": w, "move_time_s": cmd.end_time,
                         "worst_residual_deg": float(np.degrees(worst)), "within": worst <= tolerance,
                         "profile": "trapezoid" if plan_kwargs.get("jerk_max") is None else "s-curve"})
    return rows
