"""
Identify a crane's swing from a measured log
============================================

A drive log as it comes off a rig: the trolley makes a short move, then the load swings
freely. A sway camera takes 30 frames a second and the PLC logs its last frame at 140 Hz,
so four rows in five repeat one, each frame showing up to a log period late; the reading
is noisy, drifts slowly and loses rows. The trolley is unbraked: after the move the swing
pushes it back and forth, and it creeps by a few millimetres.

``antisway identify`` finds the columns by name, takes each frame once at the camera's own
clock, judges the trolley at rest against the swing's push (the creep is not a move),
checks the window against the free swing, picks the number of modes the log supports and
gives a 95 % interval for every frequency and damping ratio. The figure shows the log, the
fitted window with the fit, the residual of the fresh frames against the sensor's noise,
and the window's periodogram.

Run it with ``python examples/plot_07_identify_a_log.py [FIGURE.png]``.
"""
import sys

import numpy as np

from antisway.identify.from_log import identify_log
from antisway.identify.logs import read_log
from antisway.motion import TrapezoidalMove
from antisway.plants import build_plant
from antisway.plotting import identify_figure, save
from antisway.simulation.simulate import simulate

# %%
# A log from the nonlinear chain: a 2 t load under a 1.5 t hook on 8 m of rope.
crane = build_plant("slender", 8.0, length=3.0, mass=2000.0, hook_mass=1500.0)
move = TrapezoidalMove(0.15, 4.0, 0.3)
r = simulate(crane, move, 64.0, dt=0.002)
rng = np.random.default_rng(1)
frames = np.arange(0.013, r.time[-1], 1 / 30)
reading = np.interp(frames, r.time, r.theta3) + rng.normal(0, 3e-4, frames.size) + 2e-5 * frames
t_log = np.arange(0.0, r.time[-1], 1 / 140)
held = reading[np.maximum(np.searchsorted(frames, t_log, side="right") - 1, 0)]
held[rng.random(t_log.size) < 0.02] = np.nan
# the trolley after the move: pushed by the swing and creeping, by millimetres
trolley = np.interp(t_log, r.time, r.position)
after = t_log > move.move_time
swing = np.interp(t_log, r.time, r.theta3)
trolley[after] += 0.01 * swing[after] + 4e-4 * np.minimum(t_log[after] - move.move_time, 5.0)
rows = ["time_ms;brake_cmd;sway_angle_rad;trolley_x_m"] + [
    f"{1000 * a:.3f};0;{'' if np.isnan(b) else repr(float(b))};{c:.5f}"
    for a, b, c in zip(t_log, held, trolley)]
text = "\n".join(rows)
print(f"the move ends at {move.move_time:.2f} s; after it the trolley moves "
      f"{1000 * np.ptp(trolley[after]):.1f} mm")

# %%
# Identify it, as ``antisway identify LOG.csv`` does.
log = read_log(text)
fit = identify_log(log)
print(f"columns: {log.columns}")
print(f"fitted {fit.window[0]:.2f} .. {fit.window[1]:.2f} s ({fit.window_reason}); "
      f"{fit.update_rate_hz:.1f} fresh samples/s, {100 * fit.repeated:.0f} % held, camera "
      f"clock {fit.frame_hz:.3f} Hz")
print(f"misfit {fit.misfit_ratio:.2f} x the sensor's noise ({np.degrees(fit.noise):.4f} deg)")
for w, ci in zip(fit.modes.omegas, fit.modes.omega_ci):
    print(f"mode at {w / (2 * np.pi):.5f} Hz, 95 % [{ci[0] / (2 * np.pi):.5f}, "
          f"{ci[1] / (2 * np.pi):.5f}]")
print("model: " + ", ".join(f"{w / (2 * np.pi):.5f}" for w in crane.natural_frequencies()) + " Hz")

# %%
# The figure.
fig = identify_figure(log, fit)
if len(sys.argv) > 1 and sys.argv[1].endswith((".png", ".pdf", ".svg")):
    save(fig, sys.argv[1])
