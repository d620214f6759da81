"""The eight operating conditions (the paper's Tables 1-3, Figs. 8-9).

For every condition, every method of :mod:`.methods` and every design damping, the
shaped trapezoidal move is simulated on the (nonlinear by default) plant and measured:
maximum residual theta3 over the window after the shaped command ends, peak theta3,
settling time, shaped move time and suppression relative to the unshaped move.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import metrics
from ..motion import TrapezoidalMove, shape
from ..plants import SlenderPayloadCrane
from ..simulate import simulate
from .config import PAPER_EXCLUDED, StudyConfig
from .methods import design_all


def condition_move(cond, cfg: StudyConfig) -> TrapezoidalMove:
    return TrapezoidalMove(cond.distance, cond.move_time, cfg.accel_fraction * cond.move_time)


@dataclass(frozen=True, eq=False)
class ConditionsResult:
    rows: list  # dicts: condition, method, design_zeta, residual_deg, peak_deg, ...
    responses: dict  # condition number -> (Response, [(method, zeta)]) for the figures
    shapers: dict  # (rope, payload) -> {(method, zeta): Shaper}

    def table(self, zeta):
        return [r for r in self.rows if r["design_zeta"] == zeta]

    def averages(self, zeta, exclude=PAPER_EXCLUDED) -> dict:
        """Mean suppression (%) per method over the kept conditions and over all."""
        out = {}
        for name in dict.fromkeys(r["method"] for r in self.rows):
            rows = [r for r in self.table(zeta) if r["method"] == name]
            kept = [r["suppression_pct"] for r in rows if r["condition"] not in exclude]
            out[name] = {"kept": float(np.mean(kept)),
                         "all": float(np.mean([r["suppression_pct"] for r in rows])),
                         "mean_move_time_s": float(np.mean([r["move_time_s"] for r in rows]))}
        return out


def run_conditions(cfg: StudyConfig, factors, progress=None) -> ConditionsResult:
    """Simulate every condition x method x design damping; ``factors`` = (a_low, a_high)."""
    rows, responses, cache = [], {}, {}
    names = cfg.method_names()
    for k, cond in enumerate(cfg.conditions):
        crane = SlenderPayloadCrane(cond.rope, cond.payload)
        key = (cond.rope, cond.payload)
        if key not in cache:
            cache[key] = design_all(crane, cfg.design_zetas, cfg.vtol, factors, cfg, names)
        shapers = cache[key]
        move = condition_move(cond, cfg)
        runs = [(n, z) for z in cfg.design_zetas for n in names]
        cmds = [shape(move, shapers[run]) for run in runs]
        t_end = max(c.end_time for c in cmds) + cfg.residual_window
        r = simulate(crane, cmds, t_end, dt=cfg.dt, model=cfg.plant)
        residual = metrics.residual_swing(r, cfg.residual_window)
        peak = metrics.peak_swing(r)
        settle = metrics.settling_time(r, np.radians(cfg.settle_deg))
        base = {z: residual[runs.index(("original", z))] for z in cfg.design_zetas}
        for i, (n, z) in enumerate(runs):
            rows.append({
                "condition": cond.number, "rope_m": cond.rope, "payload_m": cond.payload,
                "distance_m": cond.distance, "unshaped_move_time_s": cond.move_time,
                "method": n, "design_zeta": z,
                "residual_deg": float(np.degrees(residual[i])),
                "peak_deg": float(np.degrees(peak[i])),
                "suppression_pct": float(metrics.suppression_rate(residual[i], base[z])),
                "settling_time_s": float(settle[i]),
                "move_time_s": float(cmds[i].end_time),
                "impulses": len(shapers[(n, z)]),
            })
        responses[cond.number] = (r, runs)
        if progress is not None:
            progress(k + 1, len(cfg.conditions))
    return ConditionsResult(rows, responses, cache)
