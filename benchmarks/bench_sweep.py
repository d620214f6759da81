"""Speed of `antisway sweep`: the example sweep in this process, and on 1 and 2 workers.

Runs ``examples/sweep.toml`` (20 160 points) three ways in one run: the in-process path
(``--executor local``), then a pool of 1 and of 2 worker processes, each into a fresh
directory, and checks that the three results are identical. Prints wall time, per-point
cost and the ratios against the in-process path. ``--limit N`` sweeps only the first N
points (a quick look; the full example is the measurement).

    python benchmarks/bench_sweep.py [--limit N] [--executor processes|dask]
"""
from __future__ import annotations

import argparse
import dataclasses
import tempfile
import time
from pathlib import Path

from antisway.executors import make_executor
from antisway.cranefile.sweep import load_spec, run_sweep

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "sweep.toml"


def _limited(spec, limit):
    if limit is None or limit >= spec.n_points:
        return spec
    # keep the first axes' values that cover `limit` points (row-major: the tail varies fastest)
    axes, total = [], 1
    for name, values in reversed(spec.axes):
        keep = max(1, min(len(values), -(-limit // total)))
        axes.append((name, values[:keep]))
        total *= keep
    return dataclasses.replace(spec, axes=tuple(reversed(axes)))


def _run(spec, kind, workers, root):
    import pyarrow.parquet as pq

    out = root / f"{kind}-{workers}"
    with make_executor(kind, workers) as ex:
        t0 = time.perf_counter()
        run_sweep(spec, out, ex)
        wall = time.perf_counter() - t0
    return wall, pq.read_table(out / "sweep.parquet")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--limit", type=int, default=None)
    parser.add_argument("--executor", choices=["processes", "dask"], default="processes")
    args = parser.parse_args()
    spec = _limited(load_spec(EXAMPLE), args.limit)
    n = spec.n_points
    print(f"example sweep: {n} points in {spec.n_chunks} chunks of {spec.chunk}")
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        local, table = _run(spec, "local", None, root)
        print(f"in-process            {local:8.1f} s   {1e3 * local / n:6.2f} ms/point")
        results = {}
        for workers in (1, 2):
            wall, other = _run(spec, args.executor, workers, root)
            results[workers] = wall
            same = other.equals(table)
            print(f"{args.executor:<10} {workers} worker{'s' if workers > 1 else ' '} {wall:8.1f} s   "
                  f"{1e3 * wall / n:6.2f} ms/point   {local / wall:5.2f}x the in-process path"
                  f"   identical: {same}")
        print(f"speed-up of 2 workers over 1: {results[1] / results[2]:.2f}x")


if __name__ == "__main__":
    main()
