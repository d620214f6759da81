"""Planning time for the example gantry against the nonlinear simulations that verify it.

The example: rope 11 m, slender 3 m, +-10 % rope and payload, 12 m at 1 m/s and 0.4 m/s^2,
residual tolerance 0.1 deg, controller sample time 0.01 s. Timed: `plan_move` (linear
programmes, bisection and its own nonlinear check), best of 3, after a warm-up that loads
the compiled kernel; and, for scale, the nonlinear verification alone (9 cranes of the box,
the move plus 30 s). The target is planning under 2 s on 2 cores. Then 200 m and 1 km on
the example gantry's file (its 2 t rod under a 300 kg hook): a ramp, a cruise and the
mirrored ramp, whose programmes do not grow with the distance (target under 2 s each).
Last the fast gantry, where the linear model's plan fails on the chain and successive
linear programmes on the chain take over: a point mass on 12 m, 20 m at 2.94 m/s and
2.45 m/s^2, beside the shortest shaped move at the limits that meets the same tolerance
over the same box (target under 10 s each). Then a real jerk limit (the acceleration
linear between block edges) on the example and the fast gantry, beside the shortest
shaped S-curve at the limits that meets the tolerance. Last the move time against block
length, down to the 10 ms sample time, with the planning cost (one run each). And
``antisway plan`` itself, a fresh process with the drive check through the lag, against
the library's planning time (target: within 2x, and 1 km under 3 s).

    python benchmarks/bench_plan.py
"""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np
from _timing import best_of

from antisway import PointMassCrane, SlenderPayloadCrane
from antisway.cranefile.reader import load
from antisway.planning.plan import box_residuals, plan_move, shaped_moves


def cli_against_library(cf_text: str):
    """``antisway plan FILE --no-compare --distance D`` (a fresh process: imports, the
    plan, its nonlinear check and the drive check through the lag) against ``plan_move``
    of the same crane in this warm process, at 1 nm, 200 m and 1 km."""
    import os
    import subprocess
    import sys
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "crane.toml"
        path.write_text(cf_text)
        cf = load(path)
        crane = cf.plant()
        opts = cf.plan_options()
        for distance in (1e-9, 200.0, 1000.0):
            t_lib, _ = best_of(lambda: plan_move(
                crane, distance, cf.drive.v_max, cf.drive.a_max, sample_time=cf.controller.sample_time,
                spread=(cf.design.rope_uncertainty, cf.design.payload_uncertainty), **opts))
            cmd = [sys.executable, "-m", "antisway", "plan", str(path), "--no-compare",
                   "--distance", repr(distance)]
            t_cli, p = best_of(lambda: subprocess.run(cmd, capture_output=True, text=True,
                                                      env={**os.environ}))
            assert p.returncode == 0, p.stderr
            km = f"; 1 km under 3 s: {'met' if t_cli < 3 else 'missed'}" if distance == 1000.0 else ""
            print(f"CLI plan {distance:g} m: {t_cli:.2f} s, library {t_lib:.2f} s: CLI / library "
                  f"= {t_cli / t_lib:.1f} (target < 2: {'met' if t_cli < 2 * t_lib else 'missed'}"
                  f"{km})")


def main():
    crane = SlenderPayloadCrane(11.0, 3.0)
    args = dict(tolerance=np.radians(0.1), sample_time=0.01, spread=(0.1, 0.1))
    plan_move(crane, 12.0, 1.0, 0.4, **args)  # warm-up: kernel from numba's cache
    t_plan, p = best_of(lambda: plan_move(crane, 12.0, 1.0, 0.4, **args))
    t_check, _ = best_of(lambda: box_residuals(crane, p.command, (0.1, 0.1)))
    print(f"planned move {p.duration:.2f} s (rigid-body {p.rigid_body_time:.2f} s, "
          f"{100 * (p.duration / p.rigid_body_time - 1):+.1f} %), worst residual "
          f"{np.degrees(p.worst_residual):.4f} deg")
    print(f"planning: {t_plan:.3f} s (best of 3; target < 2 s: "
          f"{'met' if t_plan < 2 else 'missed'})")
    print(f"nonlinear verification alone: {t_check:.3f} s; planning / verification = "
          f"{t_plan / t_check:.1f}")
    cf = load(Path(__file__).resolve().parents[1] / "examples" / "gantry-hoisting.toml")
    gantry = cf.plant(11.0)
    for distance in (200.0, 1000.0):
        t, q = best_of(lambda: plan_move(gantry, distance, cf.drive.v_max, cf.drive.a_max, **args))
        print(f"{distance:g} m: planned move {q.duration:.2f} s (rigid-body {q.rigid_body_time:.2f} s, "
              f"+{q.duration - q.rigid_body_time:.2f} s), worst residual "
              f"{np.degrees(q.worst_residual):.4f} deg; planning {t:.3f} s (target < 2 s: "
              f"{'met' if t < 2 else 'missed'})")
    fast = PointMassCrane(12.0)
    for spread, tol in ((0.25, 0.02), (0.25, 0.05), (0.1, 0.05), (0.0, 0.05)):
        kw = dict(tolerance=np.radians(tol), sample_time=0.01, spread=(spread, 0.0))
        t, q = best_of(lambda: plan_move(fast, 20.0, 2.94, 2.45, **kw))
        ok = [r for r in shaped_moves(fast, 20.0, 2.94, 2.45, (spread, 0.0))
              if r["worst_residual_deg"] <= tol]
        best = min(ok, key=lambda r: r["move_time_s"]) if ok else None
        its = "; ".join(" > ".join(f"{np.degrees(r):.3f}" for r in it) for it in q.chain_iterations)
        shaped = (f"{best['shaper']} {best['how']} {best['move_time_s']:.2f} s" if best
                  else "no shaped move meets it")
        print(f"fast gantry +-{100 * spread:.0f} %, {tol} deg: planned move {q.duration:.2f} s, worst "
              f"residual {np.degrees(q.worst_residual):.4f} deg over {q.residuals.size} cranes "
              f"(chain iterations, deg: {its or 'none'}); shortest shaped: {shaped}; planning "
              f"{t:.2f} s (target < 10 s: {'met' if t < 10 else 'missed'})")


    print("jerk limit (acceleration linear between the block edges):")
    for name, c, d, v, a, J, box, tol in (
            ("example gantry", crane, 12.0, 1.0, 0.4, 0.5, (0.1, 0.1), 0.1),
            ("example gantry", crane, 12.0, 1.0, 0.4, 2.0, (0.1, 0.1), 0.1),
            ("fast gantry", fast, 20.0, 2.94, 2.45, 10.0, (0.1, 0.0), 0.05)):
        t0 = time.perf_counter()
        q = plan_move(c, d, v, a, tolerance=np.radians(tol), sample_time=0.01, spread=box,
                      jerk_max=J)
        t = time.perf_counter() - t0
        rows = shaped_moves(c, d, v, a, box, jerk_max=J)
        ok = [r for r in rows if r["profile"] == "s-curve" and r["worst_residual_deg"] <= tol]
        best = min(ok, key=lambda r: r["move_time_s"]) if ok else None
        shaped = (f"{best['shaper']} {best['how']} {best['move_time_s']:.2f} s" if best
                  else "no shaped S-curve meets it")
        print(f"  {name} +-{100 * box[0]:.0f} %, {tol} deg, jerk {J:g} m/s^3: planned {q.duration:.2f} s "
              f"(fastest S-curve {q.rigid_body_time:.2f} s), peak jerk "
              f"{np.max(np.abs(q.command.jerk)):.4f}, worst residual "
              f"{np.degrees(q.worst_residual):.4f} deg; shortest shaped S-curve: {shaped}; "
              f"planning {t:.2f} s")
    print("move time against block length (one run each):")
    print(f"  {'case':<34} {'block (s)':>9} {'move (s)':>9} {'residual (deg)':>15} {'planning (s)':>13}")
    for name, c, d, v, a, box, tol in (
            ("example gantry +-10 %, 0.1 deg", crane, 12.0, 1.0, 0.4, (0.1, 0.1), 0.1),
            ("fast gantry +-25 %, 0.02 deg", fast, 20.0, 2.94, 2.45, (0.25, 0.0), 0.02),
            ("fast gantry 0, 0.05 deg", fast, 20.0, 2.94, 2.45, (0.0, 0.0), 0.05)):
        for block in (0.2, 0.1, 0.05, 0.02, 0.01):
            t0 = time.perf_counter()
            q = plan_move(c, d, v, a, tolerance=np.radians(tol), sample_time=0.01, spread=box,
                          block_time=block)
            t = time.perf_counter() - t0
            print(f"  {name:<34} {block:>9g} {q.duration:>9.2f} {np.degrees(q.worst_residual):>15.4f} "
                  f"{t:>13.2f}")
    # the command line, a fresh process each run, on the example file (runway widened to 1 km)
    example = (Path(__file__).resolve().parents[1] / "examples" / "gantry-hoisting.toml").read_text()
    cli_against_library(example.replace("runway_max = 30.0", "runway_max = 1100.0"))


if __name__ == "__main__":
    main()
