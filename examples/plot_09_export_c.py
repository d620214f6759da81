"""
Exporting C and running it from a small harness
===============================================

``antisway export c`` writes a dependency-free C99 streaming shaper for a crane file: the
drive calls ``antisway_push`` once per cycle with the operator's speed request and sends
what it returns. Here the C is compiled with the system compiler, driven by a joystick
signal, and compared with the Python ``StreamingShaper`` sample by sample. The whole
runtime controller, which the same command writes for a file with ``[control]``, is
driven through a hoisting move and a fault in the next example.
"""
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from antisway.cranefile.reader import load
from antisway.cranefile.design import rope_filter
from antisway.export.c_shaper import export_c
from antisway.plotting import pyplot
from antisway.shapers import StreamingShaper

HARNESS = r"""
#include <stdio.h>
#include "antisway_shaper.h"
int main(void) {
    antisway_shaper s;
    double x;
    antisway_init(&s, &antisway_nominal_filter);
    while (scanf("%lf", &x) == 1) printf("%.17g\n", antisway_push(&s, x));
    return 0;
}
"""
here = Path(__file__).parent if "__file__" in globals() else Path(".")  # the gallery runs in examples/
cf = load(here / "gantry-hoisting.toml")
dt = cf.controller.sample_time
t = dt * np.arange(3000)
request = np.where((t > 1) & (t < 12), 1.0, 0.0) - np.where((t > 16) & (t < 19), 0.6, 0.0)
stream = StreamingShaper(rope_filter(cf), dt)
python = np.array([stream.push(float(v)) for v in request])
cc = shutil.which("cc") or shutil.which("gcc")
with tempfile.TemporaryDirectory() as tmp:
    facts = export_c(cf, tmp)
    print("wrote " + ", ".join(facts["files"]))
    if cc is None:
        c_out = None
        print("no C compiler on this machine: the comparison is skipped")
    else:
        (Path(tmp) / "harness.c").write_text(HARNESS)
        subprocess.run([cc, "-std=c99", "-O2", "-Wall", "-Wextra", "-pedantic", "-Werror",
                        "-ffp-contract=off", "-o", "harness", "harness.c", "antisway_shaper.c",
                        "-lm"], cwd=tmp, check=True)
        out = subprocess.run(["./harness"], cwd=tmp, input="\n".join(repr(float(v)) for v in request),
                             capture_output=True, text=True, check=True).stdout
        c_out = np.array(out.split(), float)
        print(f"largest difference C - Python over {t.size} samples: "
              f"{np.max(np.abs(c_out - python)):.2e} m/s")
plt = pyplot()
fig, ax = plt.subplots(figsize=(8, 3.8))
ax.plot(t, request, color="0.6", label="operator's request")
ax.plot(t, python, lw=2, label="StreamingShaper (Python)")
if c_out is not None:
    ax.plot(t, c_out, "--", color="tab:red", label="antisway_push (C)")
ax.set_xlabel("time (s)")
ax.set_ylabel("speed set-point (m/s)")
ax.grid(alpha=0.3)
_ = ax.legend()
fig.tight_layout()
