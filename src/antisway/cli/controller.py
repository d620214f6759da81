"""From design to the controller: design, export, identify."""
from __future__ import annotations

import argparse
import json

import numpy as np

from ..config import load
from ..constants import STANDARD_GRAVITY
from ..control.from_file import runtime_design_of
from ..design import design_summary
from ..design_report import write_design_report
from ..export_c import export_c
from ..export_control import export_control
from ..files import MAX_LOG_FILE, check_target, read_limited, transactional_dir
from ..identify import correction_factors, identify_log
from ..logs import read_log
from ..plotting import identify_figure, save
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
    print(f"{cf.name or args.config}: {sh['name']} shaper of {len(sh['times_s'])} impulses; a "
          f"shaped move arrives {summary['added_delay_s']:.3f} s later than the unshaped one "
          f"(the added delay); as a digital filter, {len(summary['digital']['delays'])} taps "
          f"(its non-zero coefficients, at whole {cf.sample_time:g} s samples of delay)")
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
    else:
        print("(--out DIR writes the design report: impulses, predictions, sensitivity curve)")
    return 0


def cmd_export(args) -> int:
    cf = load(args.config)
    rd = runtime_design_of(cf) if cf.control is not None else None
    with transactional_dir(args.out, args.force) as tmp:
        facts = export_c(cf, tmp)
        if rd is not None:
            facts["files"] += export_control(rd, tmp, cf.name or "a crane")
    print(f"wrote {', '.join(facts['files'])} to {args.out}/ (a shaper of {facts['taps']} taps, "
          f"tabulated at {facts['table_points']} rope lengths; {facts['history']} samples of "
          f"command history)")
    if rd is not None:
        print(f"runtime controller: {rd.design.ropes.size}-point feedback table over "
              f"{rd.rope_range[0]:g}-{rd.rope_range[1]:g} m, runway {rd.runway[0]:g}-{rd.runway[1]:g} m, "
              f"{'sway sensor' if rd.design.sensors.sway is not None else 'encoders only'}; "
              f"while the hoist moves, the trolley's profile keeps to 1/{rd.speed_factor:.3f} of "
              f"v_max and 1/{rd.accel_factor:.3f} of a_max (room for the rope-following shaper)")
    return 0


def _log_options(args, cf):
    """Columns, trolley column, time unit, band and modes: flags, else the file's [log]."""
    given = dict(cf.log or ()) if cf is not None else {}
    cols = tuple(c.strip() for c in args.columns.split(",")) if args.columns else None
    if cols is not None and len(cols) != 2:
        raise UsageError("antisway identify: --columns takes two names: time,angle")
    if cols is None and "time" in given and "angle" in given:
        cols = (given["time"], given["angle"])
    band = None
    if args.band:
        try:
            band = tuple(float(v) for v in args.band.split(","))
        except ValueError:
            raise UsageError(f"antisway identify: --band takes LO,HI in Hz (got {args.band!r})") from None
        if len(band) != 2:
            raise UsageError(f"antisway identify: --band takes LO,HI in Hz (got {args.band!r})")
    elif "band_hz" in given:
        band = tuple(given["band_hz"])
    modes = None
    if args.modes not in (None, "auto"):
        try:
            modes = int(args.modes)
        except ValueError:
            raise UsageError(f"antisway identify: --modes takes a number or auto (got {args.modes!r})") from None
    return (cols, args.trolley or given.get("trolley"), args.time_unit or given.get("time_unit"),
            band, modes, args.max_modes if args.max_modes is not None else given.get("max_modes", 3))


def cmd_identify(args) -> int:
    raw = read_limited(args.log, MAX_LOG_FILE, "log")  # before the (slow) work
    cf = load(args.config) if args.config else None
    cols, trolley, unit, band, modes, max_modes = _log_options(args, cf)
    log = read_log(raw, cols, trolley, unit)
    fit = identify_log(log, modes, max_modes, band)
    ident = fit.modes
    crane = None
    if cf is not None:
        if cf.hoisting and args.rope is None:
            raise UsageError("antisway identify: the crane file has a hoisting range; give the rope "
                             "length of the log with --rope")
        crane = cf.crane(args.rope)
    elif args.rope is not None:
        crane = crane_from_args(args)
    two_pi = 2 * np.pi
    rep = {"samples": ident.samples, "nan_dropped": log.dropped,
           "span_s": float(log.t[-1] - log.t[0]), "columns": log.columns,
           "window_s": list(fit.window), "window_reason": fit.window_reason,
           "forced_until_s": fit.forced_until, "band_hz": list(fit.band_hz),
           "update_rate_hz": fit.update_rate_hz, "repeated_fraction": fit.repeated,
           "decimated_to_hz": fit.decimated_to_hz,
           "bic": {str(k): v for k, v in fit.bic.items()},
           "omegas_rad_s": ident.omegas.tolist(), "omega_ci_rad_s": ident.omega_ci.tolist(),
           "frequencies_hz": (ident.omegas / two_pi).tolist(),
           "zetas": ident.zetas.tolist(), "zeta_ci": ident.zeta_ci.tolist(),
           "amplitudes_rad": ident.amplitudes.tolist(), "fit_rmse_rad": ident.rmse}
    if crane is not None:
        rep["model_omegas_rad_s"] = np.atleast_1d(crane.natural_frequencies()).tolist()
        rep["correction"] = correction_factors(ident, crane)
    if args.plot:
        save(identify_figure(log, fit), args.plot)
    if args.json:
        print(json.dumps(rep, indent=2))
        return 0
    c = log.columns
    print(f"{len(log.t)} samples over {rep['span_s']:.2f} s ({log.dropped} NaN samples dropped); "
          f"columns {c['time']!r} ({c['time_unit']}), {c['angle']!r}"
          + (f", trolley {c['trolley']!r}" if c["trolley"] else ""))
    if fit.repeated:
        print(f"held updates: {100 * fit.repeated:.0f} % of the samples repeat; "
              f"{fit.update_rate_hz:.3g} fresh samples/s")
    print(f"fitted {fit.window[0]:.3f} .. {fit.window[1]:.3f} s: {fit.window_reason}; band "
          f"{fit.band_hz[0]:.3g} .. {fit.band_hz[1]:.3g} Hz; fit RMSE {np.degrees(ident.rmse):.4f} deg")
    print(f"modes by evidence: {len(ident.omegas)} (BIC " + ", ".join(
        f"{k}: {v:.1f}" for k, v in fit.bic.items()) + ")")
    for k, (w, ci, z, zc) in enumerate(zip(ident.omegas, ident.omega_ci, ident.zetas,
                                           ident.zeta_ci), 1):
        print(f"mode {k}: {w / two_pi:.5f} Hz [{ci[0] / two_pi:.5f}, {ci[1] / two_pi:.5f}] "
              f"({w:.5f} rad/s), zeta {z:.4f} [{zc[0]:.4f}, {zc[1]:.4f}]  (95 %)")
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
    p.add_argument("--columns", help="time and angle column names, e.g. t,theta (default: found "
                                     "by name; the first two of a two-column log)")
    p.add_argument("--trolley", metavar="NAME|none",
                   help="trolley position or speed column: fit only after the drive stopped "
                        "(default: found by name)")
    p.add_argument("--time-unit", choices=["s", "ms", "us"], default=None,
                   help="time unit (default: from the column name, else the sample spacing)")
    p.add_argument("--band", metavar="LO,HI", help="frequencies to search, Hz")
    p.add_argument("--modes", default=None, metavar="N|auto",
                   help="number of modes to fit (default auto: chosen by evidence)")
    p.add_argument("--max-modes", type=int, default=None, help="most modes tried by auto (default 3)")
    p.add_argument("--plot", metavar="FILE.png",
                   help="draw the log, the fitted window and fit, and the periodogram")
    p.add_argument("--config", metavar="CONFIG.toml", help="crane file for the correction factors")
    p.add_argument("--rope", type=float, help="rope length in m (instead of, or with, --config)")
    p.add_argument("--payload", type=float, help="payload length in m (with --rope)")
    p.add_argument("--g", type=float, default=STANDARD_GRAVITY, help=argparse.SUPPRESS)
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_identify)
