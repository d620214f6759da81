"""
The fastest move against shaped moves
=====================================

``antisway plan`` finds the shortest rest-to-rest move whose residual swing stays under a
tolerance at every corner of the uncertainty box, by linear programming. Shaped trapezoids
are the alternative: here is what each costs in move time, and over how wide a box of
length errors each stays within 0.1 deg.
"""
import os

import numpy as np

from antisway.planning.plan import plan_move, rigid_body_time, tradeoff
from antisway.plants import build_plant
from antisway.plotting import tradeoff_figure

crane = build_plant("slender", 11.0, length=3.0)
tol = np.radians(0.1)
p = plan_move(crane, 12.0, 1.0, 0.4, tolerance=tol, sample_time=0.01, spread=(0.1, 0.1))
print(f"planned move: {p.duration:.2f} s (rigid body {p.rigid_body_time:.2f} s), worst residual "
      f"over +-10 %: {np.degrees(p.worst_residual):.4f} deg")
quick = bool(os.environ.get("ANTISWAY_DOCS_QUICK"))
widths = (0.0, 0.1, 0.2) if quick else (0.0, 0.05, 0.1, 0.15, 0.2, 0.25)
rows = tradeoff(crane, 12.0, 1.0, 0.4, tolerance=tol, sample_time=0.01, widths=widths)
for r in rows:
    print(f"{r['method']:<22} box +-{100 * r['width']:>4.0f} %: {r['move_time_s']:6.2f} s, "
          f"worst {r['worst_residual_deg']:.4f} deg{'' if r['within'] else '  (over tolerance)'}")
fig = tradeoff_figure(rows, 0.1, rigid_body_time(12.0, 1.0, 0.4))
