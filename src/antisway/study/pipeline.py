"""The study's stages, each writing its tables and figures into a directory.

``reproduce`` runs them all and writes the report; the CLI wraps each stage in a
transactional output directory (see :mod:`.output`).
"""
from __future__ import annotations

from concurrent.futures import wait as wait_for
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import boundary as bnd
from .correction import (
    PAPER_NAMES,
    PARAMS,
    calibrate,
    corrected_theta3,
    nonlinear_impulse_reference,
    sample_times,
)
from ..files import write_csv, write_json
from ..plants import build_plant
from ..progress import progress_bar
from . import figures, paper
from .conditions import run_conditions
from .settings import StudyConfig
from .report import write_report
from .robustness import run_robustness


@dataclass(frozen=True)
class BoundaryPoint:
    """One grid point of the boundary sweep: lengths m, peak impulse-response angle deg."""

    rope_m: float
    payload_m: float
    peak_deg: float
    valid: int


@dataclass(frozen=True)
class CalibrationRow:
    """The fitted correction of one configuration, in the paper's parameter names, with
    the standard error of each parameter (``se_`` columns, same units)."""

    rope_m: float
    payload_m: float
    a2: float
    a1: float
    phi2: float
    phi1: float
    b0: float
    b1: float
    b2: float
    rmse_before_deg: float
    rmse_after_deg: float
    improvement_pct: float
    se_a2: float
    se_a1: float
    se_phi2: float
    se_phi1: float
    se_b0: float
    se_b1: float
    se_b2: float


def _sweep(cfg: StudyConfig, executor=None):
    rope = bnd.grid_axis(cfg.rope_min, cfg.rope_max, cfg.grid_step, "rope")
    payload = bnd.grid_axis(cfg.payload_min, cfg.payload_max, cfg.grid_step, "payload")
    return bnd.sweep(rope, payload, cfg.threshold_deg, executor=executor)


class Drawing:
    """Where the study's figures are drawn: in this process as each stage ends, or, on a
    pool of processes on this machine, as jobs beside the next stage's chunks (so no stage
    waits for matplotlib). :meth:`wait` before anything reads them.

    Parameters
    ----------
    executor : Executor, optional
        Figures go to it when it is a process pool (``kind == "processes"``); a Dask
        cluster's workers may not see this machine's files.
    """

    def __init__(self, executor=None):
        self.executor = executor if getattr(executor, "kind", None) == "processes" else None
        self.pending = []

    def __call__(self, name: str, path, *args) -> None:
        """Draw ``figures.FIGURES[name](*args)`` into ``path``."""
        if self.executor is None:
            figures.draw(name, str(path), *args)
        else:
            self.pending.append(self.executor.submit(figures.draw, name, str(path), *args))

    def wait(self) -> None:
        """Until every figure is written (and raise what a drawing raised)."""
        pending, self.pending = self.pending, []
        for job in pending:
            job.result()

    def abandon(self) -> None:
        """Cancel the figures not started and wait for the running ones (a failed run: its
        directory is about to go; its own error is the one to report)."""
        pending, self.pending = self.pending, []
        for job in pending:
            job.cancel()
        wait_for(pending)


def _figdir(out: Path) -> Path:
    d = Path(out) / "figures"
    d.mkdir(exist_ok=True)
    return d


def stage_boundary(cfg: StudyConfig, out, quiet=False, executor=None, draw=None):
    out = Path(out)
    draw = draw or Drawing()
    with progress_bar("boundary", 3, quiet) as bar:
        result = _sweep(cfg, executor)
        bar(1)
        fit = bnd.fit_boundary(result)
        bar(2)
        L, LP = np.meshgrid(result.rope, result.payload, indexing="ij")
        write_csv(out / "boundary_grid.csv", [
            BoundaryPoint(float(a), float(b), float(np.degrees(p)), int(v))
            for a, b, p, v in zip(L.ravel(), LP.ravel(), result.peak.ravel(),
                                  result.valid.ravel())])
        write_json(out / "boundary.json", {
            "valid_count": result.valid_count, "grid_points": int(result.valid.size),
            "threshold_deg": cfg.threshold_deg, "curve": fit.curve(),
            "threshold_rope_m": result.rope.tolist(),
            "threshold_payload_m": fit(result.rope).tolist(),
            "fit_rmse_m": fit.rmse, "misclassified_points": fit.misclassified,
            "transition_rope_lengths_m": bnd.transition_points(result)[0].tolist(),
            "paper": {"valid_count": paper.VALID_COUNT, "constants": paper.BOUNDARY_CONSTANTS,
                      "curve": bnd.reference_form(paper.BOUNDARY_CONSTANTS, fit.l_ref)}})
        fd = _figdir(out)
        draw("boundary_map_figure", fd / "boundary_map.png", result, fit)
        draw("boundary_fit_figure", fd / "boundary_fit.png", result, fit,
             bnd.transition_points(result), paper.BOUNDARY_CONSTANTS)
    return result, fit


def stage_calibration(cfg: StudyConfig, out, result=None, quiet=False, executor=None, draw=None):
    out = Path(out)
    draw = draw or Drawing()
    if result is None:
        result = _sweep(cfg, executor)
    l, lp = result.valid_configurations()
    with progress_bar("calibrate", l.size, quiet) as bar:
        cal = calibrate(l, lp, progress=bar, executor=executor)
    rows = [CalibrationRow(
        float(l[i]), float(lp[i]),
        **{PAPER_NAMES[k]: float(cal.params[i, j]) for j, k in enumerate(PARAMS)},
        rmse_before_deg=float(np.degrees(cal.rmse_before[i])),
        rmse_after_deg=float(np.degrees(cal.rmse_after[i])),
        improvement_pct=float(cal.improvement_pct[i]),
        # an uncertainty, so three significant digits
        **{"se_" + PAPER_NAMES[k]: float(f"{cal.std_errors[i, j]:.3g}")
           for j, k in enumerate(PARAMS)})
        for i in range(l.size)]
    write_csv(out / "calibration.csv", rows)
    summary = cal.summary()
    summary["paper"] = paper.CALIBRATION_MEANS
    summary["naming"] = "a1, phi1 scale the higher mode (the paper's omega1); a2, phi2 the lower"
    write_json(out / "calibration.json", summary)
    fd = _figdir(out)
    draw("calibration_distribution_figure", fd / "calibration_distribution.png", cal)
    example = paper.FIG7_CONFIGURATION
    ex = build_plant("slender", np.array([example[0]]), length=np.array([example[1]]))
    t = sample_times()
    i = int(np.argmin(np.abs(l - example[0]) + np.abs(lp - example[1])))
    ref = nonlinear_impulse_reference(ex, t)[0]
    raw = corrected_theta3(ex, np.array([[1, 1, 0, 0, 0, 1, 0.0]]), t)[0]
    corr = corrected_theta3(ex, cal.params[i:i + 1], t)[0]
    draw("calibration_example_figure", fd / "calibration_example.png", t, ref, raw, corr, *example)
    return cal


def stage_conditions(cfg: StudyConfig, out, factors, quiet=False, executor=None, draw=None):
    out = Path(out)
    draw = draw or Drawing()
    with progress_bar("conditions", len(cfg.conditions), quiet) as bar:
        res = run_conditions(cfg, factors, progress=bar, executor=executor)
    write_csv(out / "conditions.csv", res.rows)
    write_json(out / "conditions.json", {
        "averages": {str(z): res.averages(z) for z in cfg.design_zetas},
        "excluded_from_kept_average": list(paper.EXCLUDED_CONDITIONS), "factors_low_high": list(factors)})
    fd = _figdir(out)
    shown = [m for m in ("original", "zvd", "dual-zvd", "corrected-dual-zvd", "zvdd")
             if m in cfg.method_names()]
    for z in cfg.design_zetas:
        draw("conditions_figure", fd / f"conditions_zeta{z:g}.png", res, cfg.conditions, z, shown)
        draw("ranking_figure", fd / f"ranking_zeta{z:g}.png", res.rows, cfg.conditions, z,
             cfg.method_names())
    return res


def stage_robustness(cfg: StudyConfig, out, factors, shapers_cache=None, quiet=False,
                     executor=None, draw=None):
    out = Path(out)
    draw = draw or Drawing()
    with progress_bar("robustness", len(cfg.conditions), quiet) as bar:
        rob = run_robustness(cfg, factors, shapers_cache, progress=bar, executor=executor)
    write_csv(out / "robustness.csv", [r.csv_row() for r in rob.run_rows()])
    write_csv(out / "robustness_summary.csv", rob.summary_rows())
    write_json(out / "robustness.json", {
        "runs": cfg.runs, "spread": cfg.spread, "seed": cfg.seed,
        "best": {str(z): {str(k): {"method": v[0], "mean_deg": v[1]} for k, v in rob.best(z).items()}
                 for z in cfg.design_zetas}})
    fd = _figdir(out)
    for z in cfg.design_zetas:
        draw("robustness_box_figure", fd / f"robustness_box_zeta{z:g}.png", rob, z,
             cfg.method_names())
        draw("robustness_best_figure", fd / f"robustness_best_zeta{z:g}.png", rob, z)
    return rob


def reproduce(cfg: StudyConfig, out, quiet=False, executor=None) -> dict:
    """Every stage, then ``index.html``.

    Parameters
    ----------
    cfg : StudyConfig
    out : str or Path
        An existing, empty directory.
    quiet : bool
        No progress bars.
    executor : Executor, optional
        Where the stages' chunks run (:mod:`antisway.executors`); default this process.

    Returns
    -------
    dict
        The headline numbers: valid count, calibration summary, mean suppressions.
    """

    out = Path(out)
    draw = Drawing(executor)  # figures beside the next stage's work
    try:
        result, fit = stage_boundary(cfg, out, quiet, executor, draw)
        cal = stage_calibration(cfg, out, result, quiet, executor, draw)
        factors = cal.frequency_factors()
        res = stage_conditions(cfg, out, factors, quiet, executor, draw)
        rob = stage_robustness(cfg, out, factors, res.shapers, quiet, executor, draw)
        draw.wait()  # the report embeds them
    except BaseException:
        draw.abandon()
        raise
    write_report(out, cfg, result, fit, cal, res, rob)
    return {"valid_count": result.valid_count, "calibration": cal.summary(),
            "averages": {z: res.averages(z) for z in cfg.design_zetas}}


__all__ = ["Drawing", "BoundaryPoint", "CalibrationRow", "stage_boundary", "stage_calibration", "stage_conditions", "stage_robustness",
           "reproduce"]
