"""The tender's quick stop: from full speed with the rated load, ``stop = 2`` held. The
trolley brakes at ``a_max`` to rest, then the quickest bang-bang plan takes out the swing
the stop left and the swing damper follows (``antisway.control.hold_kernels``).

For each law, rope (4, 10 and 18 m) and point of the box (rope and payload scaled by 0.9
to 1.1, a crane the design does not know), on the nonlinear chain of the example gantry:
the travel to rest against the quick stop's bound; the time from rest until the load stays
within +-50 mm of the trolley (the tender's target: 5 s); and the farthest the trolley goes
from the onset against the held stop's bound.

Beside each rope, the oracle: the shortest time in which any trolley motion within
``a_max`` and ``v_max``, starting at rest under the swing the stop left and ending at rest,
brings a simple pendulum of the rope's first mode within 50 mm (a linear programme on a
10 ms grid, no drive lag). It shows what the 5 s target asks. The drive's trolley still
coasts on through its lag when the set-point rests (0.08 m/s on 10 m), a start the oracle
does not have, so a law can come within a few hundredths of a second of it or pass it.

    python benchmarks/bench_quick_stop.py
"""
import math
import sys
from pathlib import Path

import numpy as np
from scipy.optimize import linprog

from antisway.control.from_file import runtime_design_of
from antisway.control.runtime import RuntimeController
from antisway.control.runtime_simulation import run_runtime
from antisway.cranefile import parse

ROOT = Path(__file__).resolve().parents[1]
ONSET = 16.0  # s: at full speed by then, on the way to the far end
BOX = ((1.0, 1.0), (0.9, 0.9), (1.1, 1.1), (0.9, 1.1), (1.1, 0.9))
TOL = 0.05  # m


def oracle(omega, y0, v0, a_max, v_max, dt=0.01, tol=TOL, longest=12.0):
    """The shortest time, s, to bring a pendulum (frequency ``omega``) whose load is ``y0``
    m off the trolley moving at ``v0`` m/s from it within ``tol`` of the trolley, the
    trolley starting and ending at rest (bisection on feasibility)."""
    def feasible(tau):
        n = int(round(tau / dt))
        t = (np.arange(n) + 0.5) * dt
        c, s = np.cos(omega * (tau - t)), np.sin(omega * (tau - t))
        # the offset and its speed at tau: the free swing plus each sample's push -u dt
        free = np.array([y0 * math.cos(omega * tau) + v0 / omega * math.sin(omega * tau),
                         -y0 * omega * math.sin(omega * tau) + v0 * math.cos(omega * tau)])
        push = np.vstack([-s / omega * dt, -c * dt])
        rows, bounds = [], []
        for th in np.linspace(0.0, 2.0 * math.pi, 24, endpoint=False):
            d = np.array([math.cos(th), math.sin(th) / omega])
            rows.append(d @ push)
            bounds.append(tol * math.cos(math.pi / 24) - d @ free)
        speed = np.tril(np.ones((n, n))) * dt
        res = linprog(np.zeros(n), A_ub=np.vstack([rows, speed, -speed]),
                      b_ub=np.concatenate([bounds, np.full(2 * n, v_max)]),
                      A_eq=np.full((1, n), dt), b_eq=[0.0], bounds=[(-a_max, a_max)] * n,
                      method="highs")
        return res.status == 0

    lo, hi = 0.0, longest
    if not feasible(hi):
        return math.inf
    while hi - lo > 0.05:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if feasible(mid) else (mid, hi)
    return hi


def held_stop(cf, rd, rope, scale):
    def commands(k, t, s):
        return {"target": 29.0, "hoist_target": rope, "stop": 2 if t >= ONSET else 0}

    run = run_runtime(cf.plant(rope).scaled(*scale), RuntimeController(rd, 0.0, rope), rd,
                      int((ONSET + 20.0) / rd.dt), commands, seed=2)
    k0 = int(round(ONSET / rd.dt))
    rest = k0 + int(np.flatnonzero(run.command[k0:] == 0.0)[0])
    off = np.flatnonzero(np.abs(run.load_offset[rest:]) > TOL)
    settle = (off[-1] + 1) * rd.dt if off.size else 0.0
    y = run.load_offset
    return (float(run.trolley[rest] - run.trolley[k0]), settle,
            float(np.abs(run.trolley[k0:] - run.trolley[k0]).max()),
            float(np.abs(y[rest:]).max()), float(y[rest]), float((y[rest + 1] - y[rest - 1]) / (2 * rd.dt)))


def main():
    cf = parse((ROOT / "examples" / "gantry-hoisting.toml").read_text())
    v, a = cf.drive.v_max, cf.drive.a_max
    print(f"the quick stop from full speed ({v:g} m/s, a_max {a:g} m/s^2), the rated load, held; "
          f"the load within +-{TOL * 1e3:.0f} mm of the trolley after it comes to rest "
          "(target 5 s), worst of the box's 5 points:")
    for law in ("lqr", "mpc"):
        rd = runtime_design_of(cf, law=law)
        bounds = rd.stop_distances(a)
        for rope in (4.0, 10.0, 18.0):
            got = [held_stop(cf, rd, rope, scale) for scale in BOX]
            travel, settle, farthest, swing = (max(g[i] for g in got) for i in range(4))
            omega = float(rd.modes.omega_at(rope)[0])
            best = oracle(omega, got[0][4], got[0][5], a, v)  # the nominal crane's state at rest
            print(f"  {law.upper()}, {rope:4.1f} m: at rest {travel:.2f} m from the onset (bound "
                  f"{bounds['quick']:.2f} m), swing left {swing * 1e3:.0f} mm, within 50 mm "
                  f"{settle:.2f} s after ({'met' if settle <= 5.0 else 'missed'}; the oracle "
                  f"{best:.2f} s), farthest {farthest:.2f} m (held bound {bounds['hold']:.2f} m)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
