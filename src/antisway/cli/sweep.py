"""``antisway sweep``: a design-space sweep of a crane file's ``[sweep]`` section."""
from __future__ import annotations

import json
import sys

from ..progress import progress_bar
from ..cranefile.sweep import load_spec, require_parquet, run_sweep
from ._common import add_executor_flags, executor_from

__all__ = ["cmd_sweep", "register"]


def cmd_sweep(args) -> int:
    spec = load_spec(args.config)
    require_parquet()  # before the workers and the progress bar start
    with executor_from(args) as ex, progress_bar("sweep", spec.n_chunks, args.quiet) as bar:
        try:
            summary = run_sweep(spec, args.out, ex, resume=args.resume, force=args.force,
                                progress=bar)
        except KeyboardInterrupt:
            print(f"antisway: interrupted; finished chunks are kept in {args.out}/parts: "
                  "run the same command with --resume to finish", file=sys.stderr)
            return 130
    if args.json:
        print(json.dumps(summary, indent=2, sort_keys=True))
        return 0
    print(f"{summary['points']} points in {summary['chunks']} chunks "
          f"({summary['computed_chunks']} computed, {summary['reused_chunks']} reused) "
          f"on {summary['executor']}; {summary['failed_points']} points the model could not carry")
    for name, s in summary["per_shaper"].items():
        print(f"  {name:<6} {s['points']:>7} points, mean worst residual "
              f"{s['mean_residual_max_deg']:.4f} deg")
    print(f"written to {args.out}/sweep.parquet")
    return 0


def register(sub):
    p = sub.add_parser("sweep", help="simulate and score every point of a crane file's [sweep]")
    p.add_argument("config", metavar="CONFIG.toml")
    p.add_argument("--out", metavar="DIR", default="antisway-sweep",
                   help="output directory (default antisway-sweep)")
    p.add_argument("--resume", action="store_true",
                   help="continue an interrupted sweep in --out without recomputing its chunks")
    p.add_argument("--force", action="store_true", help="replace an output directory that antisway wrote (never one holding anything else)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    add_executor_flags(p)
    p.set_defaults(func=cmd_sweep)
