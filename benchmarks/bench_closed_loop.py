"""Closed-loop simulation: 64 cranes x 60 s at 10 ms against a per-crane solve_ivp loop.

Both drive the same controller (observer and LQR, 10 Hz sway frames with 50 ms latency,
drive lag 0.2 s) on the example gantry's rig over a spread of rope and payload lengths.
The solve_ivp loop integrates the chain and the drive between every two samples (DOP853,
rtol 1e-10); it is run on a few cranes and its time per crane scaled to the batch.
"""
import math
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

from antisway.control import Drive, Sensors, SwaySensor, simulate_closed_loop
from antisway.control.scenario import build_controller
from antisway.motion import TrapezoidalMove
from antisway.plants import build_plant

DT = 0.01
T_END = 60.0
N_BATCH = 64
N_BASELINE = int(sys.argv[1]) if len(sys.argv) > 1 else 2


def rig(l):
    return build_plant("slender", l, length=3.0, mass=2000.0, hook_mass=300.0)


def ivp_loop(crane, controller, drive, l0):
    n = crane.n_links
    K = int(round(T_END / DT)) + 1
    s = np.zeros(2 * n + 3)
    controller.start(1, [l0])
    sway = controller.design.sensors.sway
    every, delay = sway.frame_samples(DT), sway.delay_samples(DT)
    pending = {}
    r = 0.0
    L0 = float(crane.links[0].length)
    for k in range(K - 1):
        if k % every == 0:
            pending[k + delay] = (k, np.array([L0 * math.sin(s[0])]))
        sp, _ = controller.step(np.array([s[2 * n]]), np.array([l0]), pending.pop(k, None))
        r1 = float(drive.ramp(r, sp[0], DT))
        alpha = (r1 - r) / DT

        def f(t, y):
            d = crane.rhs(y[:2 * n], y[-1]).ravel()
            return np.concatenate([d, [y[2 * n + 1], y[-1], (alpha - y[-1]) / drive.lag]])
        s = solve_ivp(f, (k * DT, (k + 1) * DT), s, method="DOP853", rtol=1e-10, atol=1e-12).y[:, -1]
        r = r1


def main():
    drive = Drive(1.0, 0.4, 0.2)
    sensors = Sensors(SwaySensor("offset", "hook", 0.0, 0.0, 0.1, 0.05, 0.0), 0.0, 0.0, 0.0)
    nominal = rig(11.0)
    cmd = TrapezoidalMove.from_limits(12.0, 1.0, 0.4)
    factors = np.linspace(0.9, 1.1, N_BATCH)
    batch = nominal.scaled(factors, factors[::-1])
    make = lambda: build_controller(rig, (11.0, 11.0), nominal, drive, sensors, DT, cmd, T_END,
                                    engage="always")
    simulate_closed_loop(batch.take(slice(0, 2)), make(), 1.0)  # compile the kernel
    c = make()
    t0 = time.perf_counter()
    simulate_closed_loop(batch, c, T_END, rope_error=factors)
    ours = time.perf_counter() - t0
    t0 = time.perf_counter()
    for i in range(N_BASELINE):
        ivp_loop(nominal.scaled(factors[i], factors[::-1][i]), make(), drive, 11.0)
    per_crane = (time.perf_counter() - t0) / N_BASELINE
    base = per_crane * N_BATCH
    print(f"closed loop, {N_BATCH} cranes x {T_END:g} s at {1000 * DT:g} ms: antisway {ours:.2f} s; "
          f"solve_ivp loop {per_crane:.1f} s per crane (timed on {N_BASELINE}), {base:.0f} s for "
          f"the batch; speed-up {base / ours:.0f}x (target >= 50x)")


if __name__ == "__main__":
    main()
