"""
Shaping while hoisting
======================

The gantry hauls its load in from 18 m to 4 m while the trolley travels 12 m. A shaper
designed for one rope length leaves swing when the rope changes under it; the rope-following
shaper spaces its impulses in phase along the rope profile and arrives sway-free. Each bar
is a simulation on the nonlinear chain.
"""
import os
from pathlib import Path

import numpy as np

from antisway.cranefile.reader import load
from antisway.plotting import pyplot
from antisway.study.hoisting import TIMINGS, hoisting_comparison

here = Path(__file__).parent if "__file__" in globals() else Path(".")  # the gallery runs in examples/
cf = load(here / "gantry-hoisting.toml")
quick = bool(os.environ.get("ANTISWAY_DOCS_QUICK"))
drive = cf.drive
rows = hoisting_comparison(cf.plant(), cf.crane.rope_min, cf.crane.rope_max, drive.travel,
                           drive.v_max, drive.a_max, drive.hoist_speed, drive.hoist_accel,
                           timings=TIMINGS[:1] if quick else TIMINGS)
cases = list(dict.fromkeys(r.case for r in rows))
methods = list(dict.fromkeys(r.method for r in rows))
plt = pyplot()
fig, axes = plt.subplots(len(cases), 1, figsize=(8, 2.4 * len(cases) + 0.6), squeeze=False)
for ax, case in zip(axes[:, 0], cases):
    vals = [next(r.residual_deg for r in rows if r.case == case and r.method == m) for m in methods]
    ax.barh(np.arange(len(methods)), vals, color="tab:blue")
    ax.set_yticks(np.arange(len(methods)), methods, fontsize=8)
    ax.set_xscale("log")
    ax.set_title(case, fontsize=9)
    ax.grid(alpha=0.3, axis="x")
axes[-1, 0].set_xlabel("residual swing after the move (deg, log scale)")
fig.tight_layout()
for r in rows:
    print(f"{r.case[:40]:<40} {r.method:<20} {r.residual_deg:9.4f} deg  {r.move_time_s:6.2f} s")
