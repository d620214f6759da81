"""The eight operating conditions (the paper's Tables 1-3, Figs. 8-9).

For every condition, every method of :mod:`.methods` and every design damping, the
shaped trapezoidal move is simulated on the (nonlinear by default) plant and measured:
maximum residual theta3 over the window after the shaped command ends, peak theta3,
settling time, shaped move time and suppression relative to the unshaped move.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..simulation import metrics
from ..executors import run_all
from ..motion import TrapezoidalMove, shape
from ..plants import build_plant
from ..simulation.simulate import simulate
from .settings import StudyConfig
from .methods import design_all
from .paper import EXCLUDED_CONDITIONS

__all__ = ["ConditionRow", "condition_move", "design_conditions", "simulate_condition",
           "ConditionsResult", "run_conditions"]


@dataclass(frozen=True)
class ConditionRow:
    """One (condition, method, design damping) result; lengths m, times s, angles deg."""

    condition: int
    method: str
    design_zeta: float
    residual_deg: float
    peak_deg: float
    suppression_pct: float
    move_time_s: float
    settling_time_s: float
    impulses: int
    rope_m: float
    payload_m: float
    distance_m: float
    unshaped_move_time_s: float


def condition_move(cond, cfg: StudyConfig) -> TrapezoidalMove:
    """The condition's unshaped trapezoidal move (ramp = ``accel_fraction`` x move time)."""
    return TrapezoidalMove(cond.distance, cond.move_time, cfg.accel_fraction * cond.move_time)


def _design_task(task) -> dict:
    cfg, rope, payload, factors = task
    return design_all(build_plant("slender", rope, length=payload), cfg.design_zetas, cfg.vtol, factors,
                      cfg, cfg.method_names())


def design_conditions(cfg: StudyConfig, factors, cache: dict, executor=None) -> dict:
    """Design every method for each distinct nominal crane of ``cfg.conditions``.

    Parameters
    ----------
    cfg : StudyConfig
    factors : tuple of float
        Calibrated (low, high) frequency factors.
    cache : dict
        ``(rope, payload) -> {(method, zeta): Shaper}``, filled in place where missing.
    executor : Executor, optional
        One task per crane (a robust design is a linear programme per bisection step).

    Returns
    -------
    dict
        ``cache``.
    """

    keys = list(dict.fromkeys((c.rope, c.payload) for c in cfg.conditions))
    missing = [k for k in keys if k not in cache]
    designs = run_all(_design_task, [(cfg, r, p, tuple(factors)) for r, p in missing], executor)
    cache.update(zip(missing, designs))
    return cache


def simulate_condition(cfg: StudyConfig, cond, factors, cache: dict, plants=None):
    """Every method's shaped move for one condition, simulated on ``plants``.

    Parameters
    ----------
    cfg : StudyConfig
    cond : Condition
    factors : tuple of float
        Calibrated (low, high) frequency factors for the corrected methods.
    cache : dict
        ``(rope, payload) -> {(method, zeta): Shaper}``; filled on first use, so the
        conditions and the Monte Carlo design each nominal crane once.
    plants : Crane, optional
        The plants to simulate (a batch); by default the nominal crane.

    Returns
    -------
    runs : list of (str, float)
        (method, design zeta) per command, the last axis of the response.
    commands : list of ShapedMove
    response : Response
        Shape ``plants.batch_shape + (len(runs),)``.
    """
    key = (cond.rope, cond.payload)
    if key not in cache:
        cache[key] = _design_task((cfg, cond.rope, cond.payload, factors))
    runs = [(n, z) for z in cfg.design_zetas for n in cfg.method_names()]
    move = condition_move(cond, cfg)
    commands = [shape(move, cache[key][run]) for run in runs]
    t_end = max(c.end_time for c in commands) + cfg.residual_window
    plants = build_plant("slender", cond.rope, length=cond.payload) if plants is None else plants
    return runs, commands, simulate(plants, commands, t_end, dt=cfg.dt, model=cfg.plant)


@dataclass(frozen=True, eq=False)
class ConditionsResult:
    """Rows, responses (for the figures) and the shapers designed per nominal crane."""

    rows: list  # ConditionRow
    responses: dict  # condition number -> (time s, theta3 rad (runs, n_time), [(method, zeta)])
    shapers: dict  # (rope, payload) -> {(method, zeta): Shaper}

    def row(self, condition: int, method: str, zeta: float) -> ConditionRow:
        """The row of one condition, method and design damping."""
        return next(r for r in self.rows if r.condition == condition and r.method == method
                    and r.design_zeta == zeta)

    def table(self, zeta) -> list:
        return [r for r in self.rows if r.design_zeta == zeta]

    def averages(self, zeta, exclude=EXCLUDED_CONDITIONS) -> dict:
        """Mean suppression (%) per method over the kept conditions and over all."""
        out = {}
        for name in dict.fromkeys(r.method for r in self.rows):
            rows = [r for r in self.table(zeta) if r.method == name]
            kept = [r.suppression_pct for r in rows if r.condition not in exclude]
            out[name] = {"kept": float(np.mean(kept)),
                         "all": float(np.mean([r.suppression_pct for r in rows])),
                         "mean_move_time_s": float(np.mean([r.move_time_s for r in rows]))}
        return out


def _condition_task(task):
    cfg, cond, factors, shapers = task
    runs, cmds, r = simulate_condition(cfg, cond, factors, {(cond.rope, cond.payload): shapers})
    residual = metrics.residual_swing(r, cfg.residual_window)
    peak = metrics.peak_swing(r)
    settle = metrics.settling_time(r, np.radians(cfg.settle_deg))
    base = {z: residual[runs.index(("original", z))] for z in cfg.design_zetas}
    rows = [ConditionRow(
        condition=cond.number, method=n, design_zeta=z,
        residual_deg=float(np.degrees(residual[i])), peak_deg=float(np.degrees(peak[i])),
        suppression_pct=float(metrics.suppression_rate(residual[i], base[z])),
        move_time_s=float(cmds[i].end_time), settling_time_s=float(settle[i]),
        impulses=len(shapers[(n, z)]), rope_m=cond.rope, payload_m=cond.payload,
        distance_m=cond.distance, unshaped_move_time_s=cond.move_time)
        for i, (n, z) in enumerate(runs)]
    return rows, (r.time, r.theta3, runs)


def run_conditions(cfg: StudyConfig, factors, progress=None, executor=None) -> ConditionsResult:
    """Simulate every condition x method x design damping.

    Parameters
    ----------
    cfg : StudyConfig
    factors : tuple of float
        Calibrated (low, high) frequency factors.
    progress : callable, optional
        ``progress(done, total)`` per condition.
    executor : Executor, optional
        Designs one task per distinct crane, then simulates one task per condition.

    Returns
    -------
    ConditionsResult
    """

    cache = design_conditions(cfg, factors, {}, executor)
    tasks = [(cfg, cond, tuple(factors), cache[(cond.rope, cond.payload)])
             for cond in cfg.conditions]
    rows, responses = [], {}
    for cond, (cond_rows, response) in zip(cfg.conditions,
                                           run_all(_condition_task, tasks, executor, progress)):
        rows += cond_rows
        responses[cond.number] = response
    return ConditionsResult(rows, responses, cache)
