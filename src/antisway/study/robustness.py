"""Monte Carlo robustness (the paper's Sec. 4.3, Figs. 10-11).

Per condition, ``runs`` plants whose rope and payload lengths carry independent uniform
errors of +-``spread``; every shaper is designed from the nominal lengths. The error
factors for all conditions are drawn up front from one seeded generator, so a seed fixes
every output byte.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import metrics
from ..motion import shape
from ..plants import SlenderPayloadCrane
from ..simulate import simulate
from .conditions import condition_move
from .config import StudyConfig
from .methods import design_all


@dataclass(frozen=True, eq=False)
class RobustnessResult:
    runs: list  # (method, zeta) column order
    factors: np.ndarray  # (n_conditions, n_runs, 2): rope and payload factors
    residual_deg: np.ndarray  # (n_conditions, n_runs, n_methods x zetas)
    conditions: tuple

    def summary_rows(self) -> list:
        rows = []
        for c, cond in enumerate(self.conditions):
            for j, (n, z) in enumerate(self.runs):
                x = self.residual_deg[c, :, j]
                rows.append({"condition": cond.number, "method": n, "design_zeta": z,
                             "mean_deg": float(x.mean()), "std_deg": float(x.std(ddof=1))
                             if x.size > 1 else 0.0,
                             "p95_deg": float(np.percentile(x, 95)), "max_deg": float(x.max())})
        return rows

    def best(self, zeta) -> dict:
        """Per condition, the method with the lowest mean residual at that design damping."""
        out = {}
        for c, cond in enumerate(self.conditions):
            cols = [j for j, (_, z) in enumerate(self.runs) if z == zeta]
            means = self.residual_deg[c, :, cols].mean(axis=-1)
            j = cols[int(np.argmin(means))]
            out[cond.number] = (self.runs[j][0], float(means.min()))
        return out


def run_robustness(cfg: StudyConfig, factors, shapers_cache=None, progress=None) -> RobustnessResult:
    """Simulate ``cfg.runs`` perturbed plants per condition for every method and zeta."""
    rng = np.random.default_rng(cfg.seed)
    draws = rng.uniform(1 - cfg.spread, 1 + cfg.spread, size=(len(cfg.conditions), cfg.runs, 2))
    names = cfg.method_names()
    runs = [(n, z) for z in cfg.design_zetas for n in names]
    out = np.empty((len(cfg.conditions), cfg.runs, len(runs)))
    cache = {} if shapers_cache is None else shapers_cache
    for k, cond in enumerate(cfg.conditions):
        nominal = SlenderPayloadCrane(cond.rope, cond.payload)
        key = (cond.rope, cond.payload)
        if key not in cache:
            cache[key] = design_all(nominal, cfg.design_zetas, cfg.vtol, factors, cfg, names)
        move = condition_move(cond, cfg)
        cmds = [shape(move, cache[key][run]) for run in runs]
        plants = SlenderPayloadCrane(cond.rope * draws[k, :, 0:1], cond.payload * draws[k, :, 1:2])
        t_end = max(c.end_time for c in cmds) + cfg.residual_window
        r = simulate(plants, cmds, t_end, dt=cfg.dt, model=cfg.plant)  # (runs, methods)
        out[k] = np.degrees(metrics.residual_swing(r, cfg.residual_window))
        if progress is not None:
            progress(k + 1, len(cfg.conditions))
    return RobustnessResult(runs, draws, out, tuple(cfg.conditions))
