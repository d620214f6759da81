"""The drive's planned moves with and without ``[plan] max_swing_deg``, on a fast gantry.

A point mass on a fixed 12 m rope, the drive at 2.94 m/s and 2.45 m/s^2, 0.1 deg residual
over +-10 % of the rope: the tables made without a swing bound and with one (4.8 deg by
default), each move run by the drive's controller (Python) on the nonlinear chain at the
box's ropes (0.9, 1.0 and 1.1 of the model's). For each distance: the move's time (the last
set-point that moves), the peak payload angle while moving and the largest after, worst of
the three ropes, and ``antisway plan``'s bounded move at the model's rope for scale.

    python benchmarks/bench_plan_swing.py [bound_deg] [distances_m]   (default 4.8 2,5,20)
"""
import math
import sys
import time

import numpy as np

from antisway.control.from_file import runtime_design_of
from antisway.control.plan_tables import plan_tables
from antisway.control.runtime import RuntimeController
from antisway.control.runtime_simulation import run_runtime
from antisway.cranefile.reader import parse
from antisway.planning.plan import plan_move

CRANE = """
[crane]
rope_length = 12.0
[payload]
type = "point-mass"
mass = 1500.0
[drive]
v_max = 2.94
a_max = 2.45
travel = 20.0
[design]
shaper = "zvd"
uncertainty = { rope = 0.1, payload = 0.0 }
[controller]
sample_time = 0.01
[plan]
tolerance_deg = 0.1
[control]
feedforward = "plan"
controller = "lqr"
runway_min = 0.0
runway_max = 30.0
"""
ROPE, START, FACTORS = 12.0, 1.0, (0.9, 1.0, 1.1)


def _moves(cf, pt, distances):
    """Per distance: (time s, peak deg, residual deg), worst over the box's ropes."""
    rd = runtime_design_of(cf, plan=pt, sensor="none")
    rows = []
    for d in distances:
        worst = [0.0, 0.0, 0.0]
        for f in FACTORS:
            run = run_runtime(cf.plant(ROPE * f), RuntimeController(rd, START, ROPE), rd, 4000,
                              lambda k, t, s: {"target": START + d}, rope_error=f, start=START)
            end = np.flatnonzero(run.command)[-1] + 1
            got = (end * rd.dt, np.degrees(np.abs(run.theta3).max()),
                   np.degrees(np.abs(run.theta3[end:]).max()))
            worst = [max(a, b) for a, b in zip(worst, got)]
        rows.append(worst)
    return rows


def main():
    bound = float(sys.argv[1]) if len(sys.argv) > 1 else 4.8
    distances = [float(d) for d in (sys.argv[2] if len(sys.argv) > 2 else "2,5,20").split(",")]
    cf = parse(CRANE)
    tol = math.radians(0.1)
    print(f"a point mass on {ROPE:g} m, 2.94 m/s, 2.45 m/s^2, residual 0.1 deg over +-10 % of the "
          f"rope; worst of the ropes {', '.join(f'{f:g}' for f in FACTORS)} x the model's, nonlinear chain")
    results = {}
    for label, max_swing in (("no bound", None), (f"{bound:g} deg", math.radians(bound))):
        t0 = time.perf_counter()
        pt = plan_tables(cf.plant, (ROPE, ROPE), 2.94, 2.45, 0.01, tolerance=tol, longest=30.0,
                         spread=(0.1, 0.0), max_swing=max_swing)
        made = time.perf_counter() - t0
        results[label] = _moves(cf, pt, distances)
        print(f"  tables, {label}: made in {made:.1f} s, {pt.nbytes / 1024:.1f} KiB")
    for i, d in enumerate(distances):
        plan = plan_move(cf.plant(), d, 2.94, 2.45, tolerance=tol, sample_time=0.01, spread=(0.1, 0.0),
                         max_swing=math.radians(bound))
        cells = "; ".join(f"{label}: {r[i][0]:.2f} s, peak {r[i][1]:.2f} deg, after {r[i][2]:.3f} deg"
                          for label, r in results.items())
        print(f"  {d:g} m: {cells}; antisway plan at {bound:g} deg: {plan.duration:.2f} s")


if __name__ == "__main__":
    main()
