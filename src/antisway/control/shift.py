"""A shift: one target after another, with hoisting and gusts, in closed loop.

Each cycle a random trolley target in the runway and a random rope length are sent; the
next cycle starts when the controller reports ``arrived`` and the load has stayed
within ``load_tol`` of the trolley for ``dwell`` s (or after ``cycle_limit`` s).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..plants.wind import Wind
from .runtime import RUNTIME_STATUS
from .runtime_simulation import run_runtime

__all__ = ["ShiftResult", "run_shift", "rigid_move_time"]


@dataclass(frozen=True)
class ShiftResult:
    """Per cycle (C cycles): targets, rope lengths, and what happened.

    Parameters
    ----------
    targets, ropes : ndarray (C,)
        m.
    arrival_time : ndarray (C,)
        From the cycle's start to ``arrived``, s (NaN: never).
    settle_time : ndarray (C,)
        To the load within ``load_tol`` for good, s.
    arrival_error : ndarray (C,)
        True trolley position minus target at the cycle's end (before the next target), m.
    load_error : ndarray (C,)
        Largest absolute load offset from arrival to the cycle's end, m.
    rigid_time : ndarray (C,)
        The rigid-body move at the drive's limits, s.
    peak_speed, peak_step : float
        Largest absolute set-point (m/s) and set-point change per sample (m/s) over the
        shift.
    samples : int
    """

    targets: np.ndarray
    ropes: np.ndarray
    arrival_time: np.ndarray
    settle_time: np.ndarray
    arrival_error: np.ndarray
    load_error: np.ndarray
    rigid_time: np.ndarray
    peak_speed: float
    peak_step: float
    samples: int


def rigid_move_time(distance: float, v: float, a: float) -> float:
    """Rest-to-rest time of the trapezoid (or triangle) at the limits.

    Parameters
    ----------
    distance : float
        m (its sign is ignored).
    v, a : float
        Speed and acceleration limits, m/s and m/s^2.

    Returns
    -------
    float
        s.
    """
    d = abs(distance)
    return d / v + v / a if d >= v * v / a else 2.0 * math.sqrt(d / a)


def run_shift(cf_crane, make, rd, n_cycles: int, *, seed: int = 0, start=(0.0, 11.0),
              gust_n: float = 0.0, load_tol: float = 0.05, dwell: float = 1.0,
              cycle_limit: float = 90.0, hoist: bool = True, inputs=None) -> ShiftResult:
    """Run a shift of ``n_cycles`` random targets.

    Parameters
    ----------
    cf_crane : callable
        ``cf_crane(rope) -> Crane``: the true plant at a rope length.
    make : callable
        ``make(trolley, rope) -> controller`` (Python or C).
    rd : RuntimeDesign
    n_cycles : int
    seed : int
    start : (float, float)
        Trolley position and rope length at the start, m.
    gust_n : float
        Peak of random gusts (in 40 % of each 60 s of the shift, rising over 2 s and gone 3 s
        later), N; 0: still air.
    load_tol, dwell, cycle_limit : float
        m, s, s.
    hoist : bool
        Random rope lengths per cycle (else the start's).
    inputs : list, optional
        Filled with every sample's Inputs (for a replay).

    Returns
    -------
    ShiftResult
    """
    rng = np.random.default_rng(seed)
    lo, hi = rd.runway
    rlo, rhi = rd.rope_range
    targets = rng.uniform(lo, hi, n_cycles)
    ropes = rng.uniform(rlo, rhi, n_cycles) if hoist else np.full(n_cycles, start[1])
    dt = rd.dt
    drive = rd.design.drive
    wind = _shift_wind(rng, n_cycles, gust_n)
    ctl = make(start[0], start[1])
    cycles = _Cycles(targets, dt, load_tol, dwell, cycle_limit, float(start[0]))

    def commands(k, t, s):
        c = min(cycles.cycle, n_cycles - 1)
        return {"target": float(targets[c]), "hoist_target": float(ropes[c])}

    K = int(n_cycles * cycle_limit / dt) + 1
    run = run_runtime(cf_crane(start[1]), ctl, rd, K, commands, wind=wind, start=start[0],
                      seed=seed, on_sample=cycles)
    if inputs is not None:
        inputs.extend(run.inputs)
    rigid = np.array([rigid_move_time(targets[c] - cycles.prev[c], drive.v_max, drive.a_max)
                      for c in range(n_cycles)])
    steps = np.abs(np.diff(run.command))
    return ShiftResult(targets, ropes, cycles.arrival, cycles.settle, cycles.err,
                       cycles.load_err, rigid,
                       float(np.abs(run.command).max()), float(steps.max()) if steps.size else 0.0,
                       run.time.size)


def _shift_wind(rng, n_cycles, gust_n):
    """Random gusts of peak ``gust_n`` N in 40 % of each 60 s of the shift, rising over 2 s
    and gone 3 s later (None: still air)."""
    if not gust_n > 0:
        return None
    knots_t, knots_f = [0.0], [0.0]
    est_cycle = 60.0  # gusts spaced so that a cycle rarely meets two
    for c in range(n_cycles):
        if rng.random() < 0.4:
            t0 = c * est_cycle + rng.uniform(5.0, 30.0)
            f = gust_n * rng.uniform(-1.0, 1.0)
            knots_t += [t0, t0 + 2.0, t0 + 5.0]
            knots_f += [0.0, f, 0.0]
    return Wind(0.0, gust=(np.array(knots_t + [knots_t[-1] + 1.0]), np.array(knots_f + [0.0])))


class _Cycles:
    """The shift's clock, called after every sample: a cycle ends once the trolley has
    arrived and the load has stayed within ``load_tol`` m for ``dwell`` s (or after
    ``cycle_limit`` s), and its arrival, settling, trolley error and largest load offset
    after arrival are kept; True once the last cycle ends."""

    def __init__(self, targets, dt, load_tol, dwell, cycle_limit, start):
        n = len(targets)
        self.targets, self.dt = targets, dt
        self.load_tol, self.dwell, self.cycle_limit = load_tol, dwell, cycle_limit
        self.cycle, self.t0, self.arrived, self.inside_since = 0, 0.0, None, None
        self.arrival, self.settle, self.err = (np.full(n, np.nan) for _ in range(3))
        self.load_err = np.zeros(n)
        self.prev = [start]

    def __call__(self, k, s) -> bool:
        c = self.cycle
        t = k * self.dt
        el = t - self.t0
        arrived = (s["status"] & RUNTIME_STATUS["arrived"]) != 0
        if arrived and self.arrived is None:
            self.arrived = t
            self.arrival[c] = el
        off = abs(s["load"] - s["trolley"])
        if self.arrived is not None:
            self.load_err[c] = max(self.load_err[c], off)
        if off <= self.load_tol:
            if self.inside_since is None:
                self.inside_since = t
        else:
            self.inside_since = None
        done = (arrived and self.inside_since is not None
                and t - self.inside_since >= self.dwell and t - self.arrived >= self.dwell)
        if done or el >= self.cycle_limit:
            self.err[c] = s["trolley"] - self.targets[c]
            self.settle[c] = (max(self.inside_since, self.t0) - self.t0
                              if self.inside_since is not None else np.nan)
            self.prev.append(float(self.targets[c]))
            self.cycle, self.t0, self.arrived, self.inside_since = c + 1, t + self.dt, None, None
            return self.cycle >= len(self.targets)
        return False
