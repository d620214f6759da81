"""The drive's planned moves (``[control] feedforward = "plan"``) at one rope of the example
gantry, on the nonlinear chain at the box's five corners.

For tables made at several tolerances (0.1 deg, the file's, and looser ones whose residual
the drive's MPC then damps), each move from 2 m is timed until the trolley is within 1 mm
and the load within +-50 mm for good, at the worst corner, with how long the feedback
acted; and the tables' own move time against ``antisway plan`` at the same rope.

    python benchmarks/bench_plan_tables.py [rope_m] [tolerances_deg]   (default 11 0.1,0.3,0.6)
"""
import math
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from antisway.control.from_file import BOX_CORNERS, runtime_design_of
from antisway.control.plan_tables import plan_tables
from antisway.control.runtime import RUNTIME_STATUS, RuntimeController
from antisway.control.runtime_simulation import run_runtime
from antisway.cranefile.reader import load
from antisway.planning.plan import plan_move

ROOT = Path(__file__).resolve().parents[1]


def main():
    rope = float(sys.argv[1]) if len(sys.argv) > 1 else 11.0
    tolerances = [float(t) for t in (sys.argv[2] if len(sys.argv) > 2 else "0.1,0.3,0.6").split(",")]
    cf = load(ROOT / "examples" / "gantry-hoisting.toml")
    base = runtime_design_of(cf)
    start = 2.0
    spread = (cf.design.rope_uncertainty, cf.design.payload_uncertainty)
    lo, hi = cf.runway
    print(f"the example gantry at a fixed {rope:g} m rope, moves from {start:g} m, the worst of the box's "
          f"{len(BOX_CORNERS)} points (done: trolley within 1 mm, load within +-50 mm, for good)")
    for tol in tolerances:
        t0 = time.perf_counter()
        pt = plan_tables(cf.plant, (rope, rope), cf.drive.v_max, cf.drive.a_max, cf.controller.sample_time,
                         tolerance=math.radians(tol), longest=hi - lo, spread=spread,
                         block_time=cf.plan_options()["block_time"], points=1)
        made = time.perf_counter() - t0
        rd = replace(base, plan=pt)
        for d in (5.0, 10.0, 20.0):
            plan = plan_move(cf.plant(rope), d, cf.drive.v_max, cf.drive.a_max, sample_time=rd.dt, spread=spread,
                             **{**cf.plan_options(), "tolerance": math.radians(tol)}).duration
            move = pt.choose(rope, d).samples * rd.dt
            worst, acted = 0.0, 0.0
            for a, b in BOX_CORNERS:
                rf, pf = 1 + a * spread[0], 1 + b * spread[1]
                run = run_runtime(cf.plant(rope).scaled(rf, pf), RuntimeController(rd, start, rope), rd,
                                  int((plan + 60.0) / rd.dt),
                                  lambda k, t, s, d=d: {"target": start + d, "hoist_target": rope},
                                  rope_error=rf, seed=5, start=start)
                off = (np.abs(run.trolley - start - d) > 1e-3) | (np.abs(run.load_position - start - d) > 0.05)
                worst = max(worst, float(run.time[np.flatnonzero(off)[-1] + 1]) if off[-1] == 0 else math.inf)
                acted = max(acted, float(((run.status & RUNTIME_STATUS["acting"]) != 0).sum() * rd.dt))
            print(f"  {tol:4.2f} deg tables ({made:5.1f} s to make, {pt.nbytes / 1024:5.1f} KiB): {d:4.0f} m "
                  f"planned {move:6.2f} s against antisway plan's {plan:6.2f} s; done at {worst:6.2f} s; "
                  f"the feedback acted up to {acted:5.2f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
