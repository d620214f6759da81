"""Batched nonlinear simulation vs a Python loop of solve_ivp, measured in one run.

The batch: the valid configurations of the paper's grid (l 1..35 m, lp 0.5..20 m, step
0.5 m), topped up with the invalid ones closest to the threshold to make 2657 (the
paper's valid count), each released with a unit impulse of trolley acceleration and
simulated for 30 s at dt = 0.01 s. The loop: scipy's DOP853 (rtol 1e-10, atol 1e-12)
per configuration on a lean numpy right-hand side (``_baseline.py``), timed on a seeded
sample and scaled to the whole batch.

    python benchmarks/bench_simulate.py [--sample 60]
"""
from __future__ import annotations

import argparse
import time

import numpy as np
from _baseline import two_link_rhs
from _timing import best_of
from scipy.integrate import solve_ivp

from antisway import SlenderPayloadCrane
from antisway.study.boundary import grid_axis, sweep
from antisway.motion import AccelCommand
from antisway.simulation.simulate import simulate
from antisway.study.paper import BOUNDARY_THRESHOLD_DEG

N_CONFIGS = 2657
T_END, DT = 30.0, 0.01


def batch_configurations():
    result = sweep(grid_axis(1, 35, 0.5, "l"), grid_axis(0.5, 20, 0.5, "lp"), BOUNDARY_THRESHOLD_DEG)
    L, LP = np.meshgrid(result.rope, result.payload, indexing="ij")
    order = np.argsort(result.peak.ravel(), kind="stable")[:N_CONFIGS]
    return L.ravel()[order], LP.ravel()[order], result.valid_count


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sample", type=int, default=60, help="configurations in the timed loop")
    args = parser.parse_args()

    l, lp, valid = batch_configurations()
    crane = SlenderPayloadCrane(l, lp)
    _, B = crane.linear_system()  # the state just after a unit impulse
    zero = AccelCommand.zero()
    print(f"batch: {l.size} configurations ({valid} valid on the grid), {T_END:g} s at dt {DT:g} s")

    t_nl, r = best_of(lambda: simulate(crane, zero, T_END, DT, "nonlinear", initial_state=B))
    t_lin, _ = best_of(lambda: simulate(crane, zero, T_END, DT, "linear", initial_state=B))

    rng = np.random.default_rng(0)
    pick = rng.choice(l.size, size=args.sample, replace=False)
    t_eval = r.time
    worst = 0.0
    t0 = time.perf_counter()
    for i in pick:
        one = SlenderPayloadCrane(l[i], lp[i])
        f = two_link_rhs((l[i], 0.0, l[i]), (lp[i], 1.0, lp[i] / 2, lp[i] ** 2 / 12), one.g,
                         lambda t: 0.0, lambda t, li=l[i]: (li, 0.0, 0.0))
        sol = solve_ivp(f, (0, T_END), B[i], method="DOP853", rtol=1e-10, atol=1e-12,
                        t_eval=t_eval)
        th3 = one.payload_angle(sol.y[0], sol.y[1])
        worst = max(worst, float(np.max(np.abs(th3 - r.theta3[i]))))
    t_loop_sample = time.perf_counter() - t0
    t_loop = t_loop_sample / args.sample * l.size

    print(f"solve_ivp loop:   {t_loop_sample:.2f} s for {args.sample} configurations "
          f"-> {t_loop:.1f} s scaled to {l.size}")
    print(f"batched nonlinear: {t_nl:.3f} s (best of 3)")
    print(f"batched linear (exact): {t_lin:.3f} s (best of 3)")
    print(f"max |theta3 batch - theta3 loop| on the sample: {worst:.2e} rad")
    print(f"speedup {t_loop / t_nl:.0f}x")


if __name__ == "__main__":
    main()
