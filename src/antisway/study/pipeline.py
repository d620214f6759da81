"""The study's stages, each writing its tables and figures into a directory.

``reproduce`` runs them all and writes the report; the CLI wraps each stage in a
transactional output directory (see :mod:`.output`).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import boundary as bnd
from ..correction import PAPER_MEANS, PARAMS, PAPER_NAMES, calibrate, corrected_theta3, \
    nonlinear_impulse_reference, sample_times
from ..plants import SlenderPayloadCrane
from . import figures
from .conditions import run_conditions
from .config import StudyConfig
from .output import write_csv, write_json
from .progress import Progress
from .robustness import run_robustness

EXAMPLE = (31.5, 19.0)  # the paper's Fig. 7 configuration


def _figdir(out: Path) -> Path:
    d = Path(out) / "figures"
    d.mkdir(exist_ok=True)
    return d


def stage_boundary(cfg: StudyConfig, out, quiet=False):
    out = Path(out)
    with Progress("boundary", 3, enabled=not quiet) as bar:
        rope = bnd.grid_axis(cfg.rope_min, cfg.rope_max, cfg.grid_step, "rope")
        payload = bnd.grid_axis(cfg.payload_min, cfg.payload_max, cfg.grid_step, "payload")
        result = bnd.sweep(rope, payload, cfg.threshold_deg)
        bar.update(1)
        fit = bnd.fit_boundary(result)
        bar.update(2)
        L, LP = np.meshgrid(result.rope, result.payload, indexing="ij")
        write_csv(out / "boundary_grid.csv", [
            {"rope_m": float(a), "payload_m": float(b), "peak_deg": float(np.degrees(p)),
             "valid": int(v)} for a, b, p, v in zip(L.ravel(), LP.ravel(), result.peak.ravel(),
                                                    result.valid.ravel())])
        write_json(out / "boundary.json", {
            "valid_count": result.valid_count, "grid_points": int(result.valid.size),
            "threshold_deg": cfg.threshold_deg, "constants": fit.constants(),
            "fit_rmse_m": fit.rmse, "misclassified_points": fit.misclassified,
            "transition_rope_lengths_m": bnd.transition_points(result)[0].tolist(),
            "paper": {"valid_count": bnd.PAPER_VALID_COUNT, "constants": bnd.PAPER_CONSTANTS}})
        fd = _figdir(out)
        figures.save(figures.boundary_map_figure(result, fit), fd / "boundary_map.png")
        figures.save(figures.boundary_fit_figure(result, fit, bnd.transition_points(result),
                                                 bnd.PAPER_CONSTANTS), fd / "boundary_fit.png")
    return result, fit


def stage_calibration(cfg: StudyConfig, out, result=None, quiet=False):
    out = Path(out)
    if result is None:
        rope = bnd.grid_axis(cfg.rope_min, cfg.rope_max, cfg.grid_step, "rope")
        payload = bnd.grid_axis(cfg.payload_min, cfg.payload_max, cfg.grid_step, "payload")
        result = bnd.sweep(rope, payload, cfg.threshold_deg)
    l, lp = result.valid_configurations()
    with Progress("calibrate", l.size, enabled=not quiet) as bar:
        cal = calibrate(l, lp, progress=bar.update)
    rows = []
    for i in range(l.size):
        row = {"rope_m": float(l[i]), "payload_m": float(lp[i])}
        row.update({PAPER_NAMES[k]: float(cal.params[i, j]) for j, k in enumerate(PARAMS)})
        row.update({"rmse_before_deg": float(np.degrees(cal.rmse_before[i])),
                    "rmse_after_deg": float(np.degrees(cal.rmse_after[i])),
                    "improvement_pct": float(cal.improvement_pct[i])})
        rows.append(row)
    write_csv(out / "calibration.csv", rows)
    summary = cal.summary()
    summary["paper"] = PAPER_MEANS
    summary["naming"] = "a1, phi1 scale the higher mode (the paper's omega1); a2, phi2 the lower"
    write_json(out / "calibration.json", summary)
    fd = _figdir(out)
    figures.save(figures.calibration_distribution_figure(cal), fd / "calibration_distribution.png")
    ex = SlenderPayloadCrane(np.array([EXAMPLE[0]]), np.array([EXAMPLE[1]]))
    t = sample_times()
    i = int(np.argmin(np.abs(l - EXAMPLE[0]) + np.abs(lp - EXAMPLE[1])))
    ref = nonlinear_impulse_reference(ex, t)[0]
    raw = corrected_theta3(ex, np.array([[1, 1, 0, 0, 0, 1, 0.0]]), t)[0]
    corr = corrected_theta3(ex, cal.params[i:i + 1], t)[0]
    figures.save(figures.calibration_example_figure(t, ref, raw, corr, *EXAMPLE),
                 fd / "calibration_example.png")
    return cal


def stage_conditions(cfg: StudyConfig, out, factors, quiet=False):
    out = Path(out)
    with Progress("conditions", len(cfg.conditions), enabled=not quiet) as bar:
        res = run_conditions(cfg, factors, progress=bar.update)
    cols = ["condition", "method", "design_zeta", "residual_deg", "peak_deg", "suppression_pct",
            "move_time_s", "settling_time_s", "impulses", "rope_m", "payload_m", "distance_m",
            "unshaped_move_time_s"]
    write_csv(out / "conditions.csv", res.rows, cols)
    write_json(out / "conditions.json", {
        "averages": {str(z): res.averages(z) for z in cfg.design_zetas},
        "excluded_from_kept_average": [6], "factors_low_high": list(factors)})
    fd = _figdir(out)
    shown = [m for m in ("original", "zvd", "dual-zvd", "corrected-dual-zvd", "zvdd")
             if m in cfg.method_names()]
    for z in cfg.design_zetas:
        figures.save(figures.conditions_figure(res, cfg.conditions, z, shown),
                     fd / f"conditions_zeta{z:g}.png")
        figures.save(figures.ranking_figure(res.rows, cfg.conditions, z, cfg.method_names()),
                     fd / f"ranking_zeta{z:g}.png")
    return res


def stage_robustness(cfg: StudyConfig, out, factors, shapers_cache=None, quiet=False):
    out = Path(out)
    with Progress("robustness", len(cfg.conditions), enabled=not quiet) as bar:
        rob = run_robustness(cfg, factors, shapers_cache, progress=bar.update)
    rows = []
    for c, cond in enumerate(rob.conditions):
        for k in range(rob.residual_deg.shape[1]):
            row = {"condition": cond.number, "run": k,
                   "rope_m": float(cond.rope * rob.factors[c, k, 0]),
                   "payload_m": float(cond.payload * rob.factors[c, k, 1])}
            for j, (n, z) in enumerate(rob.runs):
                row[f"{n}_zeta{z:g}_residual_deg"] = float(rob.residual_deg[c, k, j])
            rows.append(row)
    write_csv(out / "robustness.csv", rows)
    write_csv(out / "robustness_summary.csv", rob.summary_rows())
    write_json(out / "robustness.json", {
        "runs": cfg.runs, "spread": cfg.spread, "seed": cfg.seed,
        "best": {str(z): {str(k): {"method": v[0], "mean_deg": v[1]} for k, v in rob.best(z).items()}
                 for z in cfg.design_zetas}})
    fd = _figdir(out)
    for z in cfg.design_zetas:
        figures.save(figures.robustness_box_figure(rob, z, cfg.method_names()),
                     fd / f"robustness_box_zeta{z:g}.png")
        figures.save(figures.robustness_best_figure(rob, z), fd / f"robustness_best_zeta{z:g}.png")
    return rob


def reproduce(cfg: StudyConfig, out, quiet=False) -> dict:
    """Every stage, then ``index.html``. Returns the headline numbers."""
    from .report import write_report

    out = Path(out)
    result, fit = stage_boundary(cfg, out, quiet)
    cal = stage_calibration(cfg, out, result, quiet)
    factors = cal.frequency_factors()
    res = stage_conditions(cfg, out, factors, quiet)
    rob = stage_robustness(cfg, out, factors, res.shapers, quiet)
    write_report(out, cfg, result, fit, cal, res, rob)
    return {"valid_count": result.valid_count, "calibration": cal.summary(),
            "averages": {z: res.averages(z) for z in cfg.design_zetas}}


__all__ = ["stage_boundary", "stage_calibration", "stage_conditions", "stage_robustness",
           "reproduce"]
