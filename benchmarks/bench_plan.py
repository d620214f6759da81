"""Planning time for the example gantry against the nonlinear simulations that verify it.

The example: rope 11 m, slender 3 m, +-10 % rope and payload, 12 m at 1 m/s and 0.4 m/s^2,
residual tolerance 0.1 deg, controller sample time 0.01 s. Timed: `plan_move` (linear
programmes, bisection and its own nonlinear check), best of 3, after a warm-up that loads
the compiled kernel; and, for scale, the nonlinear verification alone (9 cranes of the box,
the move plus 30 s). The target is planning under 2 s on 2 cores.

    python benchmarks/bench_plan.py
"""
from __future__ import annotations

import numpy as np
from _timing import best_of

from antisway import SlenderPayloadCrane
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


if __name__ == "__main__":
    main()
