"""A ten-minute log at 10 kHz (6 million rows, four columns) through `antisway identify`.

The log: a 0.2 Hz swing with 1 mrad noise, a 0.35 Hz second mode, 1 % of the angle
samples lost, a trolley column that moves for the first 10 s, time in ms, semicolons. The
command runs in a child process under a 4 GiB address-space limit (RLIMIT_AS); the target
is under 60 s on 2 cores. For scale, the same log's identification from arrays (no CSV).

    python benchmarks/bench_identify.py
"""
from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

N = 6_000_000
RATE = 10_000.0


def _write(path: Path):
    rng = np.random.default_rng(0)
    t = np.arange(N) / RATE
    th = 0.02 * np.exp(-0.001 * t) * np.cos(2 * np.pi * 0.2 * t) \
        + 0.004 * np.cos(2 * np.pi * 0.35 * t + 1.0) + rng.normal(0, 1e-3, N)
    x = np.minimum(t, 10.0) * 0.5
    with open(path, "w") as f:
        f.write("time_ms;brake_cmd;sway_angle_rad;trolley_x_m\n")
        for k in range(0, N, 500_000):  # formatted in blocks: the file is ~200 MB
            s = slice(k, k + 500_000)
            angle = np.char.mod("%.6e", th[s])
            angle[rng.random(angle.size) < 0.01] = ""
            rows = np.char.add(np.char.add(np.char.mod("%.1f;0;", 1000 * t[s]), angle),
                               np.char.mod(";%.4f", x[s]))
            f.write("\n".join(rows.tolist()) + "\n")
    return t, th


def main():
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "log.csv"
        t0 = time.perf_counter()
        t, th = _write(path)
        print(f"wrote {path.stat().st_size / 2**20:.0f} MiB in {time.perf_counter() - t0:.1f} s")
        child = ("import resource, sys; resource.setrlimit(resource.RLIMIT_AS, (4 << 30, 4 << 30));"
                 "from antisway.cli import main; sys.exit(main(sys.argv[1:]))")
        t0 = time.perf_counter()
        out = subprocess.run([sys.executable, "-c", child, "identify", str(path), "--json"],
                             capture_output=True, text=True)
        wall = time.perf_counter() - t0
        if out.returncode != 0:
            print(out.stderr)
            raise SystemExit(1)
        rep = json.loads(out.stdout)
        print(f"antisway identify under RLIMIT_AS = 4 GiB: {wall:.1f} s (target < 60 s: "
              f"{'met' if wall < 60 else 'missed'})")
        print(f"  modes {[round(f, 5) for f in rep['frequencies_hz']]} Hz (true 0.2, 0.35), window "
              f"{rep['window_s'][0]:.2f} .. {rep['window_s'][1]:.1f} s, decimated to "
              f"{rep['decimated_to_hz']:.0f} Hz")
        from antisway.identify.from_log import identify_log
        from antisway.identify.logs import Log

        keep = np.isfinite(th)
        t0 = time.perf_counter()
        identify_log(Log(t[keep], th[keep], None, None, 0, {}))
        print(f"from arrays (no CSV): {time.perf_counter() - t0:.1f} s; reading the CSV is the "
              f"rest")


if __name__ == "__main__":
    main()
