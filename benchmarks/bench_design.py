"""`antisway design examples/gantry-hoisting.toml` end to end, as a user runs it.

Wall time of the whole command (interpreter start-up, imports, the compiled kernel loaded
from numba's cache, 3 batched nonlinear runs of 5 plants x 2 commands, the report and its
figure) into a temporary directory, best of 5; the target is under 2 s on 2 cores. The
first run after installing compiles the kernel and is not counted.

    python benchmarks/bench_design.py
"""
from __future__ import annotations

import subprocess
import sys
import tempfile
import time
from pathlib import Path

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "gantry-hoisting.toml"


def run_once(out: Path) -> float:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "antisway", "design", str(EXAMPLE), "--out", str(out)],
                   check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def main():
    with tempfile.TemporaryDirectory() as tmp:
        warm = run_once(Path(tmp) / "warm")
        times = [run_once(Path(tmp) / f"run{k}") for k in range(5)]
    print(f"first run (may compile the kernel): {warm:.2f} s")
    print(f"antisway design, best of 5: {min(times):.2f} s (median {sorted(times)[2]:.2f} s); "
          f"target < 2 s: {'met' if min(times) < 2 else 'missed'}")


if __name__ == "__main__":
    main()
