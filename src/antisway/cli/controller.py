"""From design to the controller: design, export, identify."""
from __future__ import annotations

import argparse
import json

import numpy as np

from ..config import load
from ..constants import STANDARD_GRAVITY
from ..design import design_summary
from ..design_report import write_design_report
from ..export_c import export_c
from ..files import MAX_LOG_FILE, check_target, read_limited, transactional_dir
from ..identify import correction_factors, identify, read_log
from ._common import UsageError, crane_from_args

__all__ = ["cmd_design", "cmd_export", "cmd_identify", "register"]

# --- from design to the controller ------------------------------------------------------

def cmd_design(args) -> int:
    cf = load(args.config)
    if args.out:
        check_target(args.out, args.force)  # before the work, not after
    summary = design_summary(cf)
    if args.out:
        with transactional_dir(args.out, args.force) as tmp:
            write_design_report(cf, summary, tmp)
    if args.json:
        print(json.dumps(summary, indent=2))
        return 0
    sh = summary["shaper"]
    print(f"{cf.name or args.config}: {sh['name']} shaper, {len(sh['times_s'])} impulses, "
          f"added delay {summary['added_delay_s']:.3f} s, {len(summary['digital']['delays'])} taps "
          f"at {cf.sample_time:g} s")
    print(f"predicted residual swing of the full-speed move: nominal "
          f"{summary['nominal_residual_deg']:.4f} deg, worst case {summary['worst_residual_deg']:.4f} deg")
    if summary.get("diagonal"):
        dg = summary["diagonal"]
        print(f"diagonal full-speed move ({dg['travel_x_m']:g} m x {dg['travel_y_m']:g} m): residual "
              f"x {dg['shaped_residual_x_deg']:.4f} deg, y {dg['shaped_residual_y_deg']:.4f} deg "
              f"(unshaped {dg['unshaped_residual_deg']:.4f} deg)")
    for r in summary.get("hoisting") or []:
        print(f"hoisting during the move, {r['method']}: residual {r['residual_deg']:.4f} deg, "
              f"peak command {r['peak_command_m_s']:.4f} m/s, move {r['move_time_s']:.2f} s")
    if args.out:
        print(f"design report: {args.out}/design.md")
    return 0


def cmd_export(args) -> int:
    cf = load(args.config)
    with transactional_dir(args.out, args.force) as tmp:
        facts = export_c(cf, tmp)
    print(f"wrote {', '.join(facts['files'])} to {args.out}/ ({facts['taps']} taps, "
          f"{facts['table_points']}-point rope table, history {facts['history']} samples)")
    return 0


def cmd_identify(args) -> int:
    cols = tuple(c.strip() for c in args.columns.split(",")) if args.columns else None
    if cols is not None and len(cols) != 2:
        raise UsageError("antisway identify: --columns takes two names: time,angle")
    raw = read_limited(args.log, MAX_LOG_FILE, "log")  # before the (slow) imports
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise ValueError(f"log {args.log!r} is not UTF-8 text") from None

    t, th, gaps = read_log(text, cols)
    ident = identify(t, th, args.modes)
    crane = None
    if args.config:

        cf = load(args.config)
        if cf.hoisting and args.rope is None:
            raise UsageError("antisway identify: the crane file has a hoisting range; give the rope "
                             "length of the log with --rope")
        crane = cf.crane(args.rope)
    elif args.rope is not None:
        crane = crane_from_args(args)
    rep = {"samples": ident.samples, "nan_dropped": gaps, "span_s": float(t[-1] - t[0]),
           "omegas_rad_s": ident.omegas.tolist(), "zetas": ident.zetas.tolist(),
           "amplitudes_rad": ident.amplitudes.tolist(), "fit_rmse_rad": ident.rmse}
    if crane is not None:
        rep["model_omegas_rad_s"] = np.atleast_1d(crane.natural_frequencies()).tolist()
        rep["correction"] = correction_factors(ident, crane)
    if args.json:
        print(json.dumps(rep, indent=2))
        return 0
    print(f"{ident.samples} samples over {rep['span_s']:.2f} s ({gaps} NaN samples dropped); "
          f"fit RMSE {np.degrees(ident.rmse):.4f} deg")
    for k, (w, z) in enumerate(zip(ident.omegas, ident.zetas), 1):
        print(f"mode {k}: omega {w:.5f} rad/s ({w / (2 * np.pi):.5f} Hz), zeta {z:.4f}")
    if crane is not None:
        print("model: " + ", ".join(f"{w:.5f}" for w in rep["model_omegas_rad_s"]) + " rad/s")
        c = rep["correction"]
        print("[correction]  # measured / model frequency per mode, lowest first, for the crane file")
        print("factors = [" + ", ".join(f"{v:.5f}" for v in c["factors"]) + "]"
              + ("" if len(c["matched_modes"]) == len(c["factors"]) else
                 f"  # the log shows modes {', '.join(str(k + 1) for k in c['matched_modes'])}"))
    return 0


def register(sub):
    p = sub.add_parser("design", help="design the shaper of a crane file and report on it")
    p.add_argument("config", metavar="CONFIG.toml")
    p.add_argument("--out", metavar="DIR", help="write the design report here")
    p.add_argument("--force", action="store_true", help="replace a non-empty output directory")
    p.add_argument("--json", action="store_true", help="print the design as JSON")
    p.set_defaults(func=cmd_design)
    p = sub.add_parser("export", help="generate controller code for a crane file")
    p.add_argument("language", choices=["c"], help="target language (c: dependency-free C99)")
    p.add_argument("config", metavar="CONFIG.toml")
    p.add_argument("--out", metavar="DIR", required=True, help="output directory")
    p.add_argument("--force", action="store_true", help="replace a non-empty output directory")
    p.set_defaults(func=cmd_export)
    p = sub.add_parser("identify", help="frequencies and damping of the swing from an angle log")
    p.add_argument("log", metavar="LOG.csv", help="CSV with a header: time (s) and angle (rad, or "
                                                  "a column name ending in _deg)")
    p.add_argument("--columns", help="time and angle column names, e.g. t,theta (default: first two)")
    p.add_argument("--modes", type=int, default=2, help="number of modes to fit (default 2)")
    p.add_argument("--config", metavar="CONFIG.toml", help="crane file for the correction factors")
    p.add_argument("--rope", type=float, help="rope length in m (instead of, or with, --config)")
    p.add_argument("--payload", type=float, help="payload length in m (with --rope)")
    p.add_argument("--g", type=float, default=STANDARD_GRAVITY, help=argparse.SUPPRESS)
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_identify)
