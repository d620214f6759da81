"""The drive's MPC solve in the exported C against the 10 ms sample, and its answers against
OSQP's.

The example's MPC solves a programme every 5 samples while the regulator acts. This
records every programme the Python controller solved through gusts of 2-6 kN at rest and a
12 m move while hoisting at the box's corners, then calls the exported C's
``antisway_mpc_rate`` on each (compiled with the controller's own flags), timing every
call with CLOCK_MONOTONIC over 5 passes: the median, p99.9 and the worst against the
target of 1 ms (a tenth of the sample). The work is fixed (150 iterations whatever the
state), so the spread is the machine's. Then the same programmes through OSQP at tight
settings: the largest difference of the first move, m/s^2.

    python benchmarks/bench_mpc_solver.py
"""
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from antisway.control.drive import Drive
from antisway.control.from_file import gust_wind, runtime_design_of
from antisway.control.mpc import HORIZON
from antisway.control.mpc_solver import ADMM, flops_per_solve
from antisway.control.runtime import RuntimeController
from antisway.control.runtime_laws import MpcLaw
from antisway.control.runtime_simulation import run_runtime
from antisway.cranefile.reader import load
from antisway.export.c_mpc import export_mpc
from antisway.export.compiled import C_FLAGS, compiler

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

HARNESS = r"""
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "antisway_mpc.h"
int main(int argc, char **argv)
{
    FILE *f, *g;
    int m;
    if (argc < 4) return 1;
    f = fopen(argv[1], "rb");
    g = fopen(argv[2], "wb");
    m = atoi(argv[3]);
    double row[64];
    long n = 0, i, pass;
    double (*rows)[64] = malloc(sizeof(double[64]) * 100000);
    while (fread(row, sizeof(double), (size_t)(m + 4), f) == (size_t)(m + 4) && n < 100000) {
        for (i = 0; i < m + 4; i++) rows[n][i] = row[i];
        n++;
    }
    for (pass = 0; pass < 5; pass++)
        for (i = 0; i < n; i++) {
            struct timespec a, b;
            int fb;
            double rate, ns;
            clock_gettime(CLOCK_MONOTONIC, &a);
            rate = antisway_mpc_rate(rows[i][0], rows[i] + 4, rows[i][1], rows[i][2], rows[i][3], 0.0, &fb);
            clock_gettime(CLOCK_MONOTONIC, &b);
            ns = (double)(b.tv_sec - a.tv_sec) * 1e9 + (double)(b.tv_nsec - a.tv_nsec);
            fwrite(&ns, sizeof ns, 1, g);
            if (pass == 0) fwrite(&rate, sizeof rate, 1, g);
        }
    fclose(g);
    return 0;
}
"""


def programmes(cf, rd):
    """Every programme the Python MPC solved: (rope, r, v_max, a_max, err..., its rate)."""
    seen = []

    class Recording(MpcLaw):
        def rate(self, k, starting, err, tab, rope, omega, r, v_max, a_max):
            out = super().rate(k, starting, err, tab, rope, omega, r, v_max, a_max)
            if not (k - self.k0) % self.replan:
                seen.append([rope, r, v_max, a_max, *err, out[0]])
            return out

    for force in (2000.0, 4000.0, 6000.0):
        for rope, payload in ((1.0, 1.0), (0.9, 1.1), (1.1, 0.9)):
            ctl = RuntimeController(rd, 5.0, 11.0)
            ctl.law = Recording(rd.design)
            run_runtime(cf.plant(11.0).scaled(rope, payload), ctl, rd, 6000,
                        lambda k, t, s: {"target": 5.0 if t < 30 else 17.0,
                                         "hoist_target": 11.0 if t < 30 else 6.0},
                        wind=gust_wind(force, 2.0, 2.0, 3.0), drive=Drive(cf.drive.v_max, cf.drive.a_max, 0.2),
                        start=5.0, seed=2)
    return np.array(seen)


def main():
    if compiler() is None:
        print("no C compiler on PATH")
        return 1
    cf = load(ROOT / "examples" / "gantry-hoisting.toml")
    rd = runtime_design_of(cf, law="mpc")
    d = rd.design
    rows = programmes(cf, rd)
    m = d.n_states
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        export_mpc(MpcLaw(d), folder, cf.crane.name)
        (folder / "harness.c").write_text(HARNESS)
        (folder / "in.bin").write_bytes(np.ascontiguousarray(rows[:, :m + 4]).tobytes())
        exe = folder / "harness"
        subprocess.run([compiler(), *C_FLAGS, "-D_POSIX_C_SOURCE=199309L", "-o", str(exe),
                        str(folder / "harness.c"), str(folder / "antisway_mpc.c"), "-lm"],
                       check=True)
        subprocess.run([str(exe), str(folder / "in.bin"), str(folder / "out.bin"), str(m)], check=True)
        out = np.frombuffer((folder / "out.bin").read_bytes(), dtype=np.float64)
    n = rows.shape[0]
    first = out[:2 * n].reshape(n, 2)
    times_us = np.concatenate([first[:, 0], out[2 * n:]]) / 1e3
    rates_c = first[:, 1]
    print(f"{n} programmes of the example's MPC (gusts of 2-6 kN at rest and a 12 m move while "
          f"hoisting, at the box's corners); {flops_per_solve(m, HORIZON['blocks'], ADMM['iterations']):,} "
          "floating-point operations a solve")
    print(f"C solve, 5 passes: median {np.median(times_us):.0f} us, p99.9 "
          f"{np.percentile(times_us, 99.9):.0f} us, max {times_us.max():.0f} us = "
          f"{times_us.max() / 10000:.3f} of the 10 ms sample (target 1 ms: "
          f"{'met' if times_us.max() <= 1000 else 'missed'})")
    print(f"C against Python (the same kernel): largest difference of the rate "
          f"{np.abs(rates_c - rows[:, -1]).max():.1e} m/s^2")
    from test_mpc_solver import _osqp_first_move
    from antisway.control.mpc_solver import point_of
    diffs = [abs(row[-1] - _osqp_first_move(d, point_of(d, row[0]), row[4:4 + m], row[1], row[2], row[3]))
             for row in rows[::3]]
    print(f"against OSQP at tight settings (every third programme, {len(diffs)}): largest "
          f"difference of the first move {max(diffs):.1e} m/s^2, median {np.median(diffs):.1e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
