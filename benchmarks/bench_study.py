"""Speed of the study: calibration of the whole valid grid, and `antisway reproduce`.

1. Calibration (nonlinear impulse references + fits) of every valid configuration of the
   paper's grid: the compiled Levenberg-Marquardt (the default engine) against the same
   iteration on arrays (``engine="batched"``) and against a per-configuration loop of
   solve_ivp(DOP853, rtol=1e-10, atol=1e-12) for the reference plus
   scipy.optimize.least_squares (same model, Jacobian, bounds and windows), timed on a
   seeded sample and scaled to the grid.
2. `antisway reproduce` end to end, as a user runs it, into a temporary directory: warm
   (compiled kernels cached) in this process (``--executor local``) and on a pool of
   processes (the default), against the 8 s target; then cold, with an empty numba
   cache as on the first run after install, against the 15 s target.
3. The wall time of each stage in this process and on a pool of two processes (figures are
   drawn beside the next stage on the pool, so a stage's time there includes drawing the
   last one's).

    python benchmarks/bench_study.py [--sample 30] [--skip-reproduce] [--skip-cold]
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

from antisway import SlenderPayloadCrane
from antisway.study.boundary import grid_axis, sweep
from antisway.study.correction import calibrate, nonlinear_impulse_reference, sample_times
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
    parser.add_argument("--skip-cold", action="store_true")
    args = parser.parse_args()

    result = sweep(grid_axis(1, 35, 0.5, "l"), grid_axis(0.5, 20, 0.5, "lp"), BOUNDARY_THRESHOLD_DEG)
    l, lp = result.valid_configurations()
    t = sample_times()
    calibrate(l[:2], lp[:2])  # compile (or load) the kernels outside the timing
    ref = nonlinear_impulse_reference(SlenderPayloadCrane(l, lp), t)
    fits = {}
    for engine in ("compiled", "batched"):
        t0 = time.perf_counter()
        fits[engine] = calibrate(l, lp, reference=ref, engine=engine)
        fits[engine + " time"] = time.perf_counter() - t0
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
    a, b = fits["compiled"], fits["batched"]
    print(f"fits alone: compiled {fits['compiled time']:.2f} s, batched arrays "
          f"{fits['batched time']:.2f} s ({fits['batched time'] / fits['compiled time']:.2f}x)")
    print(f"  compiled vs arrays: max RMSE difference "
          f"{np.max(np.abs(a.rmse_after / b.rmse_after - 1)):.1e} relative, max parameter "
          f"difference {np.max(np.abs(a.params - b.params) / b.std_errors):.1e} of its "
          "standard error")
    print(f"calibration with its references: {t_batch:.2f} s (limit 60 s)")
    print(f"max |RMSE batched - RMSE loop| on the sample: {np.degrees(worst):.2e} deg")
    print(f"calibration speedup {t_loop / t_batch:.1f}x")

    if not args.skip_reproduce:
        for executor in ("local", "processes"):
            t_rep = reproduce_time(executor)
            print(f"antisway reproduce --executor {executor:<9} warm: {t_rep:5.1f} s "
                  f"({t_rep / 8:.2f}x the 8 s target)")
        if not args.skip_cold:
            with tempfile.TemporaryDirectory() as cache:
                t_rep = reproduce_time("processes", {"NUMBA_CACHE_DIR": cache})
            print(f"antisway reproduce, cold (empty numba cache): {t_rep:5.1f} s "
                  f"({t_rep / 15:.2f}x the 15 s target)")
        print("stages, in this process:")
        stages(None)
        from antisway.executors import make_executor
        with make_executor("processes", 2) as pool:
            print("stages, on a pool of 2 processes (started before timing):")
            stages(pool)


def reproduce_time(executor, env=None):
    """Wall time of one `antisway reproduce` run in a fresh process, s."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "report"
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "antisway", "reproduce", "--quiet", "--out",
                        str(out), "--executor", executor], check=True,
                       stdout=subprocess.DEVNULL, env={**os.environ, **(env or {})})
        t_rep = time.perf_counter() - t0
        assert (out / "index.html").exists()
    return t_rep


def stages(executor):
    """Wall time of each stage on ``executor`` (None: this process)."""
    from antisway.study import pipeline
    from antisway.study.settings import StudyConfig
    from antisway.study.report import write_report

    cfg = StudyConfig()
    if executor is not None:
        executor.map(len, [[0]] * 4)  # the workers are up before the clock starts
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        draw = pipeline.Drawing(executor)
        t = t_all = time.perf_counter()
        result, fit = pipeline.stage_boundary(cfg, out, True, executor, draw)
        times = {"boundary (sweep, fit, figures)": time.perf_counter() - t}
        t = time.perf_counter()
        cal = pipeline.stage_calibration(cfg, out, result, True, executor, draw)
        times["calibration (references, fits, figures)"] = time.perf_counter() - t
        t = time.perf_counter()
        res = pipeline.stage_conditions(cfg, out, cal.frequency_factors(), True, executor, draw)
        times["conditions (designs, 160 runs, figures)"] = time.perf_counter() - t
        t = time.perf_counter()
        rob = pipeline.stage_robustness(cfg, out, cal.frequency_factors(), res.shapers, True,
                                        executor, draw)
        times["robustness (8000 runs, figures)"] = time.perf_counter() - t
        t = time.perf_counter()
        draw.wait()
        times["figures still drawing"] = time.perf_counter() - t
        t = time.perf_counter()
        write_report(out, cfg, result, fit, cal, res, rob)
        times["report"] = time.perf_counter() - t
        times["all stages"] = time.perf_counter() - t_all
    for name, sec in times.items():
        print(f"  {name:<42} {sec:6.1f} s")


if __name__ == "__main__":
    main()
