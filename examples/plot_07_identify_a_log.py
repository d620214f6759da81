"""
Identify a crane's swing from a measured log
============================================

A drive log as it comes off a rig: the trolley makes a short move, then the load swings
freely; a sway camera updates at 29 Hz and the PLC logs its last value at 140 Hz, with noise,
a slow drift and lost rows. ``antisway identify`` finds the columns by name, the held
updates, the free swing after the trolley stopped, the number of modes the log supports,
and a 95 % interval for every frequency and damping ratio. The figure shows the log, the
fitted window with the fit, the residual and the window's periodogram.

Run it with ``python examples/plot_07_identify_a_log.py [FIGURE.png]``.
"""
import sys

import numpy as np

from antisway.identify.fit import identify_log
from antisway.identify.logs import read_log
from antisway.motion import TrapezoidalMove
from antisway.plants import build_plant
from antisway.plotting import identify_figure, save
from antisway.simulation.simulate import simulate

# %%
# A log from the nonlinear chain: a 2 t load under a 1.5 t hook on 8 m of rope.
crane = build_plant("slender", 8.0, length=3.0, mass=2000.0, hook_mass=1500.0)
r = simulate(crane, TrapezoidalMove(0.15, 4.0, 0.3), 64.0, dt=0.002)
rng = np.random.default_rng(1)
t_sensor = np.arange(0.013, r.time[-1], 1 / 29)
reading = np.interp(t_sensor, r.time, r.theta3) + rng.normal(0, 3e-4, t_sensor.size) + 2e-5 * t_sensor
t_log = np.arange(0.0, r.time[-1], 1 / 140)
held = reading[np.maximum(np.searchsorted(t_sensor, t_log, side="right") - 1, 0)]
held[rng.random(t_log.size) < 0.02] = np.nan
trolley = np.interp(t_log, r.time, r.position)
rows = ["time_ms;brake_cmd;sway_angle_rad;trolley_x_m"] + [
    f"{1000 * a:.3f};0;{'' if np.isnan(b) else repr(float(b))};{c:.5f}"
    for a, b, c in zip(t_log, held, trolley)]
text = "\n".join(rows)

# %%
# Identify it, as ``antisway identify LOG.csv`` does.
log = read_log(text)
fit = identify_log(log)
print(f"columns: {log.columns}")
print(f"fitted {fit.window[0]:.2f} .. {fit.window[1]:.2f} s ({fit.window_reason}); "
      f"{fit.update_rate_hz:.1f} fresh samples/s, {100 * fit.repeated:.0f} % held")
for w, ci in zip(fit.modes.omegas, fit.modes.omega_ci):
    print(f"mode at {w / (2 * np.pi):.5f} Hz, 95 % [{ci[0] / (2 * np.pi):.5f}, "
          f"{ci[1] / (2 * np.pi):.5f}]")
print("model: " + ", ".join(f"{w / (2 * np.pi):.5f}" for w in crane.natural_frequencies()) + " Hz")

# %%
# The figure.
fig = identify_figure(log, fit)
if len(sys.argv) > 1 and sys.argv[1].endswith((".png", ".pdf", ".svg")):
    save(fig, sys.argv[1])
