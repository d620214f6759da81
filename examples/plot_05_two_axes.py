"""
Two axes, and the path from above
=================================

A diagonal move, 12 m along the runway and 5 m across it, each axis shaped on its own by
ZVD and simulated on the spatial chain (the links on spherical joints). The top view shows
the load's path beside the trolley's.
"""
import numpy as np

from antisway.motion import TrapezoidalMove, shape
from antisway.plants import build_plant
from antisway.plotting import two_axis_figure
from antisway.shapers import design_for_crane
from antisway.simulation.simulate import simulate

crane = build_plant("slender", 11.0, length=3.0, mass=2000.0, hook_mass=300.0)
zvd = design_for_crane("zvd", crane)
mx = TrapezoidalMove.from_limits(12.0, 1.0, 0.4)
my = TrapezoidalMove(5.0, mx.move_time, mx.accel_time)  # the same time across
for label, (cx, cy) in (("unshaped", (mx.command(), my.command())),
                        ("ZVD on each axis", (shape(mx, zvd), shape(my, zvd)))):
    end = max(cx.end_time, cy.end_time)
    r = simulate(crane, cx, end + 30.0, command_y=cy)
    after = r.time >= end
    print(f"{label:<18} residual x {np.degrees(np.abs(r.theta3_x[after]).max()):.4f} deg, "
          f"y {np.degrees(np.abs(r.theta3_y[after]).max()):.4f} deg")
fig = two_axis_figure(r, "ZVD on each axis: 12 m x 5 m")
