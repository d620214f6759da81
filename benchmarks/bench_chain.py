"""Small batches with hoisting: the compiled chain integrator vs a solve_ivp loop, one run.

Batches of 1, 5 and 20 cranes (rope 11 m, hook 0.4 t, slender 3 m payload of 2 t and
spread lengths), each travelling 12 m at 1 m/s and 0.4 m/s^2 while the rope is hauled in
from 18 m to 4 m, for 60 s. The baseline: scipy's DOP853 at rtol 1e-10 crane by crane on a
lean numpy right-hand side (``_baseline.py``). Accuracy: both against DOP853 at rtol 1e-13.

    python benchmarks/bench_chain.py
"""
from __future__ import annotations

import time

import numpy as np
from _baseline import solve_loop

from antisway import PendulumChain
from antisway.motion import HoistMove, TrapezoidalMove
from antisway.simulation.simulate import simulate

T_END, DT = 60.0, 0.01


def batch(n):
    f = np.linspace(0.9, 1.1, n) if n > 1 else np.ones(1)
    return PendulumChain.slender(18.0, 3.0 * f, payload_mass=2000.0, hook_mass=400.0)


def main():
    move = TrapezoidalMove.from_limits(12.0, 1.0, 0.4)
    cmd = move.command()
    hoist = HoistMove(18.0, 4.0, 20.0, 4.0, start=3.0)
    bp = np.unique(np.concatenate([[0.0, T_END], cmd.breakpoints, hoist.breakpoints]))
    t_eval = DT * np.arange(int(round(T_END / DT)) + 1)

    def u(t):
        return float(cmd.evaluate(t)[0])

    rope = hoist.rope_command()

    def rope_state(t):
        a, v, x = rope.evaluate(t)
        return 18.0 + float(x), float(v), float(a)

    simulate(batch(2), cmd, T_END, DT, hoist=hoist)  # load the compiled kernel first
    print(f"{'cranes':>6} {'batched (s)':>12} {'loop (s)':>9} {'ratio':>7} "
          f"{'err batched':>12} {'err loop':>10}")
    for n in (1, 5, 20):
        chain = batch(n)
        times = []
        for _ in range(5):
            t0 = time.perf_counter()
            r = simulate(chain, cmd, T_END, DT, hoist=hoist)
            times.append(time.perf_counter() - t0)
        t_batch = min(times)
        rope_link, payload = chain.flat(chain.shape).links
        cranes = [((float(rope_link.length[i]), float(rope_link.mass[i]), float(rope_link.com[i])),
                   (float(payload.length[i]), float(payload.mass[i]), float(payload.com[i]),
                    float(payload.inertia[i])), chain.g) for i in range(n)]
        t0 = time.perf_counter()
        loop = solve_loop(cranes, bp, u, rope_state, t_eval)
        t_loop = time.perf_counter() - t0
        ref = solve_loop(cranes[:1], bp, u, rope_state, t_eval, rtol=1e-13, atol=1e-14)
        err_b = float(np.max(np.abs(r.angles.reshape(n, 2, -1)[0] - ref[0])))
        err_l = float(np.max(np.abs(loop[0] - ref[0])))
        print(f"{n:>6} {t_batch:>12.4f} {t_loop:>9.3f} {t_loop / t_batch:>6.0f}x "
              f"{err_b:>12.2e} {err_l:>10.2e}")


if __name__ == "__main__":
    main()
