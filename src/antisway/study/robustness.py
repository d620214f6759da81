"""Monte Carlo robustness (the paper's Sec. 4.3, Figs. 10-11).

Per condition, ``runs`` plants whose rope and payload lengths carry independent uniform
errors of +-``spread``; every shaper is designed from the nominal lengths. The error
factors for all conditions are drawn up front from one seeded generator, so a seed fixes
every output byte.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..simulation import metrics
from ..executors import run_all
from ..plants import build_plant
from .conditions import design_conditions, simulate_condition
from .settings import StudyConfig

__all__ = ["RobustnessSummaryRow", "RobustnessRun", "RobustnessResult", "run_robustness"]


@dataclass(frozen=True)
class RobustnessSummaryRow:
    """Statistics of one (condition, method, design damping) over the runs, deg."""

    condition: int
    method: str
    design_zeta: float
    mean_deg: float
    std_deg: float
    p95_deg: float
    max_deg: float


@dataclass(frozen=True)
class RobustnessRun:
    """One perturbed plant of one condition: its lengths (m) and each method's residual (deg)."""

    condition: int
    run: int
    rope_m: float
    payload_m: float
    residual_deg: dict  # (method, zeta) -> deg

    def csv_row(self) -> dict:
        row = {"condition": self.condition, "run": self.run, "rope_m": self.rope_m,
               "payload_m": self.payload_m}
        row.update({f"{n}_zeta{z:g}_residual_deg": v for (n, z), v in self.residual_deg.items()})
        return row


@dataclass(frozen=True, eq=False)
class RobustnessResult:
    runs: list  # (method, zeta) column order
    factors: np.ndarray  # (n_conditions, n_runs, 2): rope and payload factors
    residual_deg: np.ndarray  # (n_conditions, n_runs, n_methods x zetas)
    conditions: tuple

    def run_rows(self) -> list:
        """Every perturbed plant, as :class:`RobustnessRun`."""
        return [RobustnessRun(cond.number, k, float(cond.rope * self.factors[c, k, 0]),
                              float(cond.payload * self.factors[c, k, 1]),
                              {run: float(self.residual_deg[c, k, j])
                               for j, run in enumerate(self.runs)})
                for c, cond in enumerate(self.conditions) for k in range(self.factors.shape[1])]

    def summary_rows(self) -> list:
        """Mean, standard deviation, 95th percentile and maximum per condition and method."""
        rows = []
        for c, cond in enumerate(self.conditions):
            for j, (n, z) in enumerate(self.runs):
                x = self.residual_deg[c, :, j]
                rows.append(RobustnessSummaryRow(
                    cond.number, n, z, float(x.mean()),
                    float(x.std(ddof=1)) if x.size > 1 else 0.0,
                    float(np.percentile(x, 95)), float(x.max())))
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


def _robustness_task(task):
    cfg, cond, factors, shapers, draws = task
    plants = build_plant("slender", cond.rope * draws[:, 0:1], length=cond.payload * draws[:, 1:2])
    runs, _, r = simulate_condition(cfg, cond, factors, {(cond.rope, cond.payload): shapers},
                                    plants)  # (runs, methods)
    return runs, np.degrees(metrics.residual_swing(r, cfg.residual_window))


def run_robustness(cfg: StudyConfig, factors, shapers_cache=None, progress=None,
                   executor=None) -> RobustnessResult:
    """Simulate ``cfg.runs`` perturbed plants per condition for every method and zeta.

    Parameters
    ----------
    cfg : StudyConfig
    factors : tuple of float
        Calibrated (low, high) frequency factors.
    shapers_cache : dict, optional
        Designs from :func:`.conditions.run_conditions`, reused (and filled where missing).
    progress : callable, optional
        ``progress(done, total)`` per condition.
    executor : Executor, optional
        One task per condition.

    Returns
    -------
    RobustnessResult

    Notes
    -----
    The error factors of every run of every condition are drawn up front, in this
    process, from one generator seeded by ``cfg.seed``: the same draws whatever the
    executor or worker count, and the same as every earlier version of the study.
    """

    rng = np.random.default_rng(cfg.seed)
    draws = rng.uniform(1 - cfg.spread, 1 + cfg.spread, size=(len(cfg.conditions), cfg.runs, 2))
    cache = design_conditions(cfg, factors, {} if shapers_cache is None else shapers_cache,
                              executor)
    tasks = [(cfg, cond, tuple(factors), cache[(cond.rope, cond.payload)], draws[k])
             for k, cond in enumerate(cfg.conditions)]
    results = run_all(_robustness_task, tasks, executor, progress)
    runs = results[0][0]
    out = np.stack([res for _, res in results])
    return RobustnessResult(runs, draws, out, tuple(cfg.conditions))
