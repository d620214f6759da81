"""
The runtime controller in C: a hoisting move and an encoder fault
=================================================================

``antisway export c`` also writes the whole runtime controller of a crane file with a
``[control]`` section (``antisway_control.h/.c``). Here it is compiled and called once per
10 ms sample on the nonlinear chain. The trolley is sent to 12 m while the hoist hauls the
load in from 18 m to 6 m, then on to 20 m at 30 s. At 36 s, in that second move, the
trolley encoder fails for 1.5 s (NaN): the controller sets ``trolley_invalid`` and, once
the reading has been bad for its timeout, stops the trolley (``fault_stop``); when the
encoder returns, it replans and reaches 20 m. Without a C compiler the Python twin, which
agrees with the C to rounding, runs instead.
"""
import math
import tempfile
from pathlib import Path

import numpy as np

from antisway.export.compiled import build_c_controller, compiler
from antisway.cranefile.reader import load
from antisway.control.from_file import runtime_design_of
from antisway.control.runtime import RUNTIME_STATUS, RuntimeController
from antisway.control.runtime_simulation import run_runtime
from antisway.plotting import pyplot

here = Path(__file__).parent if "__file__" in globals() else Path(".")  # the gallery runs in examples/
cf = load(here / "gantry-hoisting.toml")
rd = runtime_design_of(cf)
dt = cf.controller.sample_time
K = int(75.0 / dt)
FAULT = (36.0, 37.5)  # s: the trolley encoder reads NaN, in the second move


def commands(k, t, state):
    return {"target": 12.0 if t < 30.0 else 20.0, "hoist_target": 6.0}


def corrupt(k, t, readings):
    if FAULT[0] <= t < FAULT[1]:
        readings["trolley"] = math.nan
    return readings


with tempfile.TemporaryDirectory() as tmp:
    if compiler() is not None:
        make = build_c_controller(cf, rd, tmp)
        which = "the generated C (antisway_ctl_step)"
    else:
        make = lambda trolley, rope: RuntimeController(rd, trolley, rope)  # noqa: E731
        which = "the Python RuntimeController (no C compiler here)"
    run = run_runtime(cf.plant(18.0), make(0.0, 18.0), rd, K, commands, corrupt=corrupt)

print(f"controller: {which}")
print(f"trolley at the end {run.trolley[-1]:.4f} m (target 20 m); rope {run.rope[-1]:.3f} m")
fault = np.flatnonzero((run.status & RUNTIME_STATUS["fault_stop"]) != 0)
print(f"fault_stop from {run.time[fault[0]]:.2f} s to {run.time[fault[-1]]:.2f} s")
print(f"largest trolley set-point {np.abs(run.command).max():.4f} m/s (v_max {cf.drive.v_max:g})")

plt = pyplot()
fig, (top, mid, bits) = plt.subplots(3, 1, figsize=(9, 8), sharex=True,
                                    gridspec_kw={"height_ratios": [2, 2, 2.4]})
top.plot(run.time, run.command, label="trolley set-point (m/s)")
top.plot(run.time, run.hoist_command, label="hoist set-point (m/s)")
top.axvspan(*FAULT, color="tab:red", alpha=0.15, label="trolley encoder NaN")
top.set_ylabel("set-points")
top.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
top.grid(alpha=0.3)
mid.plot(run.time, 1000 * run.load_offset, color="tab:green")
mid.set_ylabel("load offset from\nthe trolley (mm)")
mid.grid(alpha=0.3)
names = [n for n, v in RUNTIME_STATUS.items() if v and ((run.status & v) != 0).any()]
for row, name in enumerate(names):
    on = (run.status & RUNTIME_STATUS[name]) != 0
    bits.fill_between(run.time, row - 0.4, row + 0.4, where=on, step="post", color="tab:blue")
bits.set_yticks(range(len(names)), names, fontsize=8)
bits.set_xlabel("time (s)")
bits.set_title("status bits set", fontsize=9)
fig.suptitle(f"{cf.crane.name}: {which}", fontsize=10)
fig.tight_layout()
