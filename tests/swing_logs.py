"""Swing logs made the way a rig makes them, from the nonlinear chain.

The trolley makes a move, then the load swings freely. A sway sensor samples the load's
angle at its own rate (29 Hz by default) with noise and a slow drift; a logger records the
last value it has at its own, faster rate (140 Hz), so values repeat; some log rows are
lost (NaN). The true modes are the chain's linear natural frequencies (the swing is kept
small, so the amplitude's effect on the frequency is far below the noise).
"""
from __future__ import annotations

import numpy as np

from antisway.motion import TrapezoidalMove
from antisway.plants import build_plant
from antisway.simulation.simulate import simulate


def rig(kind: str, rope: float):
    if kind == "one":
        return build_plant("point-mass", rope, mass=2000.0)
    return build_plant("slender", rope, length=3.0, mass=2000.0, hook_mass=1500.0)


def make_log(seed: int, kind: str = "one", rope: float = 8.0, sensor_hz: float = 29.0,
             log_hz: float = 140.0, free_s: float = 60.0, noise: float = 3e-4,
             drift: float = 2e-5, dropout: float = 0.02):
    """(columns dict, true omegas rad/s, move end time s) of one synthetic log."""
    rng = np.random.default_rng(seed)
    crane = rig(kind, rope * rng.uniform(0.9, 1.1))
    move = TrapezoidalMove(rng.uniform(0.1, 0.2), rng.uniform(3.0, 5.0), 0.3)  # ~0.5 deg of swing
    end = move.move_time
    r = simulate(crane, move, end + free_s, dt=0.002)
    t_fine, th_fine = r.time, r.theta3
    # the sensor: updates at its own instants, noisy, drifting
    t_sensor = np.arange(rng.uniform(0, 1 / sensor_hz), t_fine[-1], 1 / sensor_hz)
    value = np.interp(t_sensor, t_fine, th_fine) + rng.normal(0, noise, t_sensor.size) \
        + drift * t_sensor
    # the logger: the last update at each of its rows
    t_log = np.arange(0.0, t_fine[-1], 1 / log_hz)
    k = np.searchsorted(t_sensor, t_log, side="right") - 1
    angle = np.where(k >= 0, value[np.maximum(k, 0)], value[0])
    lost = rng.random(t_log.size) < dropout
    angle[lost] = np.nan
    x = np.interp(t_log, r.time, r.position)
    return {"t_log": t_log, "angle": angle, "trolley": x,
            "omegas": np.atleast_1d(crane.natural_frequencies()), "move_end": end}


def to_csv(cols, *, time_ms=False, sep=",", angle_name="sway_angle_rad", trolley=True,
           extra=True):
    """The log as CSV text: time (s or ms), a control signal, the angle and the trolley."""
    t = cols["t_log"] * (1000.0 if time_ms else 1.0)
    names = ["time_ms" if time_ms else "time"]
    data = [t]
    if extra:  # a control signal before the angle: "the first two columns" would pick it
        names.append("brake_cmd")
        data.append(np.zeros_like(t))
    names.append(angle_name)
    data.append(cols["angle"])
    if trolley:
        names.append("trolley_x_m")
        data.append(cols["trolley"])
    rows = [sep.join(names)]
    for vals in zip(*data):
        rows.append(sep.join("" if np.isnan(v) else repr(float(v)) for v in vals))
    return "\n".join(rows) + "\n"
