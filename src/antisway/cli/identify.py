"""``antisway identify LOG.csv``: frequencies and damping of the swing from an angle log, and
the correction factors of a crane file."""
from __future__ import annotations

import argparse
import json

import numpy as np

from ..cranefile.reader import load
from ..constants import STANDARD_GRAVITY
from ..files import MAX_LOG_FILE, read_limited
from ..identify.fit import correction_factors, identify_log
from ..identify.logs import TIME_UNITS, read_log
from ..plotting import identify_figure, save
from ..cranefile.sections import LogSection
from ._common import UsageError, crane_from_args

__all__ = ["cmd_identify", "register"]


def _log_options(args, cf):
    """Columns, trolley column, time unit, band and modes: flags, else the file's [log]."""
    given = cf.log if cf is not None and cf.log is not None else LogSection()
    cols = tuple(c.strip() for c in args.columns.split(",")) if args.columns else None
    if cols is not None and len(cols) != 2:
        raise UsageError("antisway identify: --columns takes two names: time,angle")
    if cols is None and given.time is not None:  # the file names both or neither
        cols = (given.time, given.angle)
    band = None
    if args.band:
        try:
            band = tuple(float(v) for v in args.band.split(","))
        except ValueError:
            raise UsageError(f"antisway identify: --band takes LO,HI in Hz (got {args.band!r})") from None
        if len(band) != 2:
            raise UsageError(f"antisway identify: --band takes LO,HI in Hz (got {args.band!r})")
    elif given.band_hz is not None:
        band = tuple(given.band_hz)
    modes = None
    if args.modes not in (None, "auto"):
        try:
            modes = int(args.modes)
        except ValueError:
            raise UsageError(f"antisway identify: --modes takes a number or auto (got {args.modes!r})") from None
    return (cols, args.trolley or given.trolley, args.time_unit or given.time_unit,
            band, modes, args.max_modes if args.max_modes is not None else given.max_modes)


def cmd_identify(args) -> int:
    cf = load(args.config) if args.config else None
    if cf is not None and args.rope is not None:
        cf.rope_in_range(args.rope, "--rope")  # factors for a rope the crane never has: refused
    raw = read_limited(args.log, MAX_LOG_FILE, "log")  # before the (slow) work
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
    p = sub.add_parser("identify", help="frequencies and damping of the swing from an angle log")
    p.add_argument("log", metavar="LOG.csv", help="CSV with a header: time (s) and angle (rad, or "
                                                  "a column name ending in _deg)")
    p.add_argument("--columns", help="time and angle column names, e.g. t,theta (default: found "
                                     "by name; the first two of a two-column log)")
    p.add_argument("--trolley", metavar="NAME|none",
                   help="trolley position or speed column: fit only after the drive stopped "
                        "(default: found by name)")
    p.add_argument("--time-unit", choices=TIME_UNITS, default=None,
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
