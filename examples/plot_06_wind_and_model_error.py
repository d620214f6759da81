"""
Wind and model error
====================

Feedforward removes the swing it would cause, and nothing else. Left: the gantry's shaped
move in still air and with a 2 kN gust on the load after it. Right: the residual of a ZVD
and an EI shaper designed for 11 m of rope when the real rope is longer or shorter.
"""
import numpy as np

from antisway import Wind
from antisway.simulation import metrics
from antisway.motion import TrapezoidalMove, shape
from antisway.plants import build_plant
from antisway.plotting import pyplot
from antisway.shapers import design_for_crane
from antisway.simulation.simulate import simulate

crane = build_plant("slender", 11.0, length=3.0, mass=2000.0, hook_mass=300.0)
cmd = shape(TrapezoidalMove.from_limits(12.0, 1.0, 0.4), design_for_crane("zvd", crane))
gust = Wind(0.0, gust=([cmd.end_time + 5, cmd.end_time + 7, cmd.end_time + 10], [0.0, 2000.0, 0.0]))
still = simulate(crane, cmd, cmd.end_time + 40)
windy = simulate(crane, cmd, cmd.end_time + 40, wind=gust)
plt = pyplot()
fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
a.plot(still.time, np.degrees(still.theta3), label="still air")
a.plot(windy.time, np.degrees(windy.theta3), label="2 kN gust after the move")
a.axvline(cmd.end_time, color="0.5", ls=":")
a.set_xlabel("time (s)")
a.set_ylabel("load angle (deg)")
a.legend()
errors = np.linspace(-0.3, 0.3, 25)
for family in ("zvd", "ei"):
    s = design_for_crane(family, crane)
    c = shape(TrapezoidalMove.from_limits(12.0, 1.0, 0.4), s)
    r = simulate(crane.scaled(1 + errors, 1.0), c, c.end_time + 30)
    b.plot(100 * errors, np.degrees(metrics.residual_swing(r, 30.0)), "o-", ms=3, label=family)
b.set_xlabel("rope length error (%)")
b.set_ylabel("residual swing (deg)")
b.legend()
for ax in (a, b):
    ax.grid(alpha=0.3)
fig.tight_layout()
print(f"residual in still air {np.degrees(metrics.residual_swing(still, 30.0)):.5f} deg, "
      f"after the gust {np.degrees(np.abs(windy.theta3[windy.time > cmd.end_time + 10]).max()):.2f} deg")

# %%
# Every response draws itself (``Response.plot``: the load angle and the trolley speed) and
# hands its samples to pandas, time as the index and one column per quantity.
fig2 = windy.plot(title="the shaped move, then a 2 kN gust")
df = windy.to_pandas()
print(df[["theta3", "velocity", "position"]].iloc[::1000].round(4).to_string())
