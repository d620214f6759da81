"""Speed of the study: calibration of the whole valid grid, and `antisway reproduce`.

1. Batched calibration (nonlinear impulse references + vectorised fits) of every valid
   configuration of the paper's grid, against a per-configuration loop of
   solve_ivp(DOP853, rtol=1e-10, atol=1e-12) for the reference plus
   scipy.optimize.least_squares (same model, Jacobian, bounds and windows), timed on a
   seeded sample and scaled to the grid.
2. `antisway reproduce` end to end, as a user runs it, into a temporary directory: in this
   process (``--executor local``) and on a pool of processes (``--executor processes``),
   against the 20 s target, with the time of each stage.

    python benchmarks/bench_study.py [--sample 30] [--skip-reproduce]
"""
from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

from antisway import SlenderPayloadCrane
from antisway.boundary import grid_axis, sweep
from antisway.correction import calibrate, sample_times
from antisway.study.paper import BOUNDARY_THRESHOLD_DEG


def loop_one(l, lp, t):
    crane = SlenderPayloadCrane(l, lp)
    _, B = crane.linear_system()
    sol = solve_ivp(lambda tt, x: crane.rhs(x, 0.0), (t[0], t[-1]), B, method="DOP853",
                    rtol=1e-10, atol=1e-12, t_eval=t)
    ref = crane.payload_angle(sol.y[0], sol.y[1])[None]
    return calibrate(np.array([l]), np.array([lp]), reference=ref, engine="scipy")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sample", type=int, default=30)
    parser.add_argument("--skip-reproduce", action="store_true")
    args = parser.parse_args()

    result = sweep(grid_axis(1, 35, 0.5, "l"), grid_axis(0.5, 20, 0.5, "lp"), BOUNDARY_THRESHOLD_DEG)
    l, lp = result.valid_configurations()
    t = sample_times()
    t0 = time.perf_counter()
    cal = calibrate(l, lp)
    t_batch = time.perf_counter() - t0

    pick = np.random.default_rng(1).choice(l.size, size=args.sample, replace=False)
    t0 = time.perf_counter()
    worst = 0.0
    for i in pick:
        one = loop_one(l[i], lp[i], t)
        worst = max(worst, abs(one.rmse_after[0] - cal.rmse_after[i]))
    t_sample = time.perf_counter() - t0
    t_loop = t_sample / args.sample * l.size
    print(f"calibration: {l.size} valid configurations, 3000 samples each")
    print(f"per-configuration loop: {t_sample:.2f} s for {args.sample} -> {t_loop:.1f} s scaled")
    print(f"batched calibration: {t_batch:.2f} s (limit 60 s)")
    print(f"max |RMSE batched - RMSE loop| on the sample: {np.degrees(worst):.2e} deg")
    print(f"calibration speedup {t_loop / t_batch:.1f}x")

    if not args.skip_reproduce:
        for executor in ("local", "processes"):
            with tempfile.TemporaryDirectory() as tmp:
                out = Path(tmp) / "report"
                t0 = time.perf_counter()
                subprocess.run([sys.executable, "-m", "antisway", "reproduce", "--quiet", "--out",
                                str(out), "--executor", executor], check=True,
                               stdout=subprocess.DEVNULL)
                t_rep = time.perf_counter() - t0
                assert (out / "index.html").exists()
            print(f"antisway reproduce --executor {executor:<9}: {t_rep:5.1f} s "
                  f"({t_rep / 20:.2f}x the 20 s target)")
        stages()


def stages():
    """Wall time of each stage, in this process (the local executor)."""
    from antisway.study import pipeline
    from antisway.study.config import StudyConfig
    from antisway.study.report import write_report

    cfg = StudyConfig()
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        t = time.perf_counter()
        result, fit = pipeline.stage_boundary(cfg, out, True)
        times = {"boundary (sweep, fit, figures)": time.perf_counter() - t}
        t = time.perf_counter()
        cal = pipeline.stage_calibration(cfg, out, result, True)
        times["calibration (references, fits, figures)"] = time.perf_counter() - t
        t = time.perf_counter()
        res = pipeline.stage_conditions(cfg, out, cal.frequency_factors(), True)
        times["conditions (designs, 160 runs, figures)"] = time.perf_counter() - t
        t = time.perf_counter()
        rob = pipeline.stage_robustness(cfg, out, cal.frequency_factors(), res.shapers, True)
        times["robustness (8000 runs, figures)"] = time.perf_counter() - t
        t = time.perf_counter()
        write_report(out, cfg, result, fit, cal, res, rob)
        times["report"] = time.perf_counter() - t
    for name, sec in times.items():
        print(f"  {name:<42} {sec:6.1f} s")


if __name__ == "__main__":
    main()
