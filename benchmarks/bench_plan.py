"""Planning time for the example gantry against the nonlinear simulations that verify it.

The example: rope 11 m, slender 3 m, +-10 % rope and payload, 12 m at 1 m/s and 0.4 m/s^2,
residual tolerance 0.1 deg, controller sample time 0.01 s. Timed: `plan_move` (linear
programmes, bisection and its own nonlinear check), best of 3, after a warm-up that loads
the compiled kernel; and, for scale, the nonlinear verification alone (9 cranes of the box,
the move plus 30 s). The target is planning under 2 s on 2 cores. Then 200 m and 1 km on
the example gantry's file (its 2 t rod under a 300 kg hook): a ramp, a cruise and the
mirrored ramp, whose programmes do not grow with the distance (target under 2 s each).

    python benchmarks/bench_plan.py
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from _timing import best_of

from antisway import SlenderPayloadCrane
from antisway.config import load
from antisway.plan import box_residuals, plan_move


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
    gantry = cf.crane(11.0)
    for distance in (200.0, 1000.0):
        t, q = best_of(lambda: plan_move(gantry, distance, cf.v_max, cf.a_max, **args))
        print(f"{distance:g} m: planned move {q.duration:.2f} s (rigid-body {q.rigid_body_time:.2f} s, "
              f"+{q.duration - q.rigid_body_time:.2f} s), worst residual "
              f"{np.degrees(q.worst_residual):.4f} deg; planning {t:.3f} s (target < 2 s: "
              f"{'met' if t < 2 else 'missed'})")


if __name__ == "__main__":
    main()
