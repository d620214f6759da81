"""The drive's controller under two crane-file choices: ``[control] regulate`` and
``[drive] jerk_max``, on the example gantry at an 11 m rope (the nonlinear chain, the
file's camera and drive).

* ``regulate``: a steady 1 kN push from 2 s, and 600 N creeping in over 60 s, at rest on
  5 m for 90 s; where the trolley and the load end (the load's largest offset from the
  target over the last 10 s), for the trolley and the load objectives, with each law.
* ``jerk_max``: a 12 m move, and gusts at rest, with no limit and 2 m/s^3; the largest
  jerk of the set-points, when the trolley is within 1 mm of the move's end, and the
  load's offset at the end; and the limits the design refuses.

Run: ``python benchmarks/bench_drive_options.py``.
"""
from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np

from antisway.control.from_file import gust_wind, runtime_design_of
from antisway.control.runtime import RUNTIME_STATUS, RuntimeController
from antisway.control.runtime_simulation import run_runtime
from antisway.cranefile.reader import load
from antisway.plants.wind import Wind

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "gantry-hoisting.toml"
DT = 0.01


def _at(cf, rd, samples, commands, wind=None, seed=4):
    return run_runtime(cf.plant(11.0), RuntimeController(rd, 5.0, 11.0), rd, samples, commands,
                       wind=wind, start=5.0, seed=seed)


def regulate(cf):
    print("regulate: at rest on 5 m for 90 s; trolley at the end, and the load's largest offset "
          "from 5 m over the last 10 s")
    pushes = {"1 kN held from 2 s": Wind(0.0, gust=([2.0, 5.0, 1e4], [0.0, 1000.0, 1000.0])),
              "600 N creeping in over 60 s": Wind(0.0, gust=([2.0, 62.0, 1e4], [0.0, 600.0, 600.0]))}
    for law in ("lqr", "mpc"):
        for reg in ("trolley", "load"):
            rd = runtime_design_of(dataclasses.replace(cf, control=dataclasses.replace(
                cf.control, regulate=reg)), law=law)
            for name, wind in pushes.items():
                cells = []
                for seed in (4, 5):
                    run = _at(cf, rd, 9000, lambda k, t, s: {"target": 5.0, "hoist_target": 11.0},
                              wind, seed)
                    load = run.trolley[-1000:] + run.load_offset[-1000:]
                    cells.append(f"trolley {run.trolley[-1]:.3f} m, load {1000 * np.abs(load - 5.0).max():6.1f} mm")
                print(f"  {law.upper():<3} {reg:<7} {name:<28} " + "; ".join(cells))


def jerk(cf):
    print("jerk_max: a 12 m move (5 -> 17 m) and gusts at rest on 5 m, 50 s each")
    cases = {"12 m move": (lambda k, t, s: {"target": 17.0, "hoist_target": 11.0}, None),
             "1.5 kN gust": (lambda k, t, s: {"target": 5.0, "hoist_target": 11.0},
                             gust_wind(1500.0, 2.0, 2.0, 3.0)),
             "2 kN gust": (lambda k, t, s: {"target": 5.0, "hoist_target": 11.0},
                           gust_wind(2000.0, 2.0, 2.0, 3.0))}
    for law in ("lqr", "mpc"):
        for j in (None, 2.0):
            rd = runtime_design_of(dataclasses.replace(cf, drive=dataclasses.replace(cf.drive, jerk_max=j)), law=law)
            for name, (commands, wind) in cases.items():
                run = _at(cf, rd, 5000, commands, wind, seed=2)
                c = np.concatenate([[0.0, 0.0], run.command])
                peak = np.abs(np.diff(c, 2)).max() / DT ** 2
                off = np.flatnonzero(np.abs(run.trolley - run.trolley[-1]) > 1e-3)
                within = run.time[off[-1] + 1] if off.size else 0.0
                print(f"  {law.upper():<3} {'none' if j is None else f'{j:g} m/s^3':<8} "
                      f"(n = {rd.jerk_samples:3d}) {name:<12} peak jerk {peak:7.3f} m/s^3, "
                      f"within 1 mm from {within:6.2f} s, load at the end "
                      f"{1000 * np.abs(run.load_offset[-1000:]).max():7.1f} mm, acted "
                      f"{((run.status & RUNTIME_STATUS['acting']) != 0).sum() * DT:5.1f} s")
    for j in (1.0, 0.5):
        try:
            runtime_design_of(dataclasses.replace(cf, drive=dataclasses.replace(cf.drive, jerk_max=j)), law="lqr")
            print(f"  {j:g} m/s^3: taken")
        except ValueError as err:
            print(f"  {j:g} m/s^3: refused: {err}")


def main() -> int:
    cf = load(EXAMPLE)
    regulate(cf)
    jerk(cf)
    return 0


if __name__ == "__main__":
    sys.exit(main())
