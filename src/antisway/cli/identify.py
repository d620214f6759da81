"""``antisway identify LOG.csv``: frequencies and damping of the swing from an angle log, and
the correction factors of a crane file."""
from __future__ import annotations

import json

import numpy as np

from ..cranefile.reader import load
from ..cranefile.sections import LogSection
from ..files import MAX_LOG_FILE, read_limited
from ..identify.drive_lag import identify_lag
from ..identify.fit import correction_factors
from ..identify.from_log import identify_log
from ..identify.logs import ANGLE_UNITS, TIME_UNITS, LogError, read_drive_log, read_log
from ..plotting import identify_figure, refused_log_figure, save
from ._common import UsageError, add_crane_args, crane_from_args

__all__ = ["cmd_identify", "cmd_drive_lag", "register"]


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


def _cranes(args, cf, fit):
    """The crane model of the fit's rope and of every rope stretch: {rope m or None: Crane}."""
    ropes = [r.rope for r in fit.ropes if r.fit is not None]
    if cf is not None:
        if ropes and args.rope is None:
            out = {}
            for rope in ropes:
                out[rope] = cf.plant(cf.rope_in_range(rope, f"the logged rope {rope:.4g} m"))
            return out
        if cf.crane.hoisting and args.rope is None:
            raise UsageError("antisway identify: the crane file has a hoisting range; give the rope "
                             "length of the log with --rope, or log it (a rope column)")
        return {fit.rope: cf.plant(args.rope)}
    if args.rope is not None:
        return {fit.rope: crane_from_args(args)}
    return {}


def _report(log, fit, cranes) -> dict:
    two_pi = 2 * np.pi
    ident = fit.modes
    rep = {"rows": int(log.t.size), "samples": fit.samples, "nan_dropped": log.dropped,
           "span_s": float(log.t[-1] - log.t[0]), "columns": log.columns,
           "window_s": list(fit.window), "window_reason": fit.window_reason,
           "forced_until_s": fit.forced_until, "band_hz": list(fit.band_hz),
           "update_rate_hz": fit.update_rate_hz, "repeated_fraction": fit.repeated,
           "frame_hz": fit.frame_hz, "decimated_to_hz": fit.decimated_to_hz,
           "bic": {str(k): v for k, v in fit.bic.items()}, "order_note": fit.order_note,
           "omegas_rad_s": ident.omegas.tolist(), "omega_ci_rad_s": ident.omega_ci.tolist(),
           "frequencies_hz": (ident.omegas / two_pi).tolist(),
           "zetas": ident.zetas.tolist(), "zeta_ci": ident.zeta_ci.tolist(),
           "zeta_determined": [bool(hi < ZETA_UNDETERMINED) for _, hi in ident.zeta_ci],
           "amplitudes_rad": ident.amplitudes.tolist(), "fit_rmse_rad": ident.rmse,
           "sensor_noise_rad": fit.noise, "misfit_over_noise": fit.misfit_ratio,
           "explained": fit.explained,
           "harmonics": [{"order": h.order, "of_mode": h.mode + 1, "omega_rad_s": h.omega,
                          "omega_ci_rad_s": list(h.omega_ci), "amplitude_rad": h.amplitude}
                         for h in fit.harmonics],
           "warnings": list(fit.warnings), "rope_m": fit.rope}
    if fit.ropes:
        rep["ropes"] = [{"rope_m": r.rope, "span_s": list(r.span),
                         "omegas_rad_s": None if r.fit is None else r.fit.modes.omegas.tolist(),
                         "omega_ci_rad_s": None if r.fit is None else r.fit.modes.omega_ci.tolist(),
                         "effective_length_m": r.effective_length, "refused": r.reason}
                        for r in fit.ropes]
        offsets = [r.effective_length - r.rope for r in fit.ropes if r.fit is not None]
        rep["effective_length_offset_m"] = float(np.mean(offsets))
    if cranes:
        crane = cranes[fit.rope] if fit.rope in cranes else next(iter(cranes.values()))
        rep["model_omegas_rad_s"] = np.atleast_1d(crane.natural_frequencies()).tolist()
        rep["correction"] = correction_factors(ident, crane)
        if fit.ropes:
            for r, out in zip(fit.ropes, rep["ropes"]):
                if r.fit is not None and r.rope in cranes:
                    out["correction"] = correction_factors(r.fit.modes, cranes[r.rope])
    return rep


#: A damping interval reaching this is reported as not determined.
ZETA_UNDETERMINED = 0.999


def _print(log, fit, rep) -> None:
    two_pi = 2 * np.pi
    ident = fit.modes
    c = log.columns
    print(f"{rep['rows']} rows over {rep['span_s']:.2f} s ({log.dropped} NaN samples dropped); "
          f"columns {c['time']!r} ({c['time_unit']}), {c['angle']!r} ({c['angle_unit']})"
          + (f", trolley {c['trolley']!r}" if c["trolley"] else "")
          + (f", rope {c['rope']!r}" if c.get("rope") else ""))
    if c.get("equilibrium_rad"):
        print(f"angle taken about its equilibrium: the sensor reads {c['equilibrium_rad']:.5g} rad "
              "hanging down")
    if fit.repeated:
        clock = (f"; a {fit.frame_hz:.4g} Hz sensor, its fresh samples put on its own clock"
                 if fit.frame_hz else "")
        print(f"held updates: {100 * fit.repeated:.0f} % of the samples repeat; "
              f"{fit.update_rate_hz:.3g} fresh samples/s{clock}")
    t0 = float(log.t[0])
    since = (f", {fit.window[0] - t0:.3f} .. {fit.window[1] - t0:.3f} s from the first row"
             if abs(t0) >= 1e4 else "")  # an epoch clock
    print(f"fitted {fit.window[0]:.3f} .. {fit.window[1]:.3f} s ({fit.samples} samples{since}): "
          f"{fit.window_reason}; band {fit.band_hz[0]:.3g} .. {fit.band_hz[1]:.3g} Hz")
    print(f"fit RMSE {np.degrees(ident.rmse):.4f} deg ({fit.misfit_ratio:.3g} x the sensor's "
          f"noise, {np.degrees(fit.noise):.3g} deg); it explains {100 * fit.explained:.2f} % "
          "of the swing")
    print(f"modes by evidence: {len(ident.omegas)} (BIC " + ", ".join(
        f"{k}: {v:.1f}" for k, v in fit.bic.items()) + ")"
        + (f"; {fit.order_note}" if fit.order_note else ""))
    for k, (w, ci, z, zc) in enumerate(zip(ident.omegas, ident.omega_ci, ident.zetas,
                                           ident.zeta_ci), 1):
        damping = (f"zeta {z:.4f} [{zc[0]:.4f}, {zc[1]:.4f}]" if zc[1] < ZETA_UNDETERMINED else
                   "zeta not determined by this window (its interval reaches 1)")
        print(f"mode {k}: {w / two_pi:.5f} Hz [{ci[0] / two_pi:.5f}, {ci[1] / two_pi:.5f}] "
              f"({w:.5f} rad/s), {damping}  (95 %)")
    for h in fit.harmonics:
        print(f"harmonic: {h.omega / two_pi:.5f} Hz = {h.order} x mode {h.mode + 1} (the sensor's "
              "nonlinearity or the swing's shape, not a mode of the crane)")
    for w in fit.warnings:
        print(f"warning: {w}")
    for r, out in zip(fit.ropes, rep.get("ropes", [])):
        head = f"rope {r.rope:.4g} m, {r.span[0]:.3f} .. {r.span[1]:.3f} s: "
        if r.fit is None:
            print(head + f"not identified ({r.reason})")
            continue
        w, (lo, hi) = r.fit.modes.omegas[0], r.fit.modes.omega_ci[0]
        corr = out.get("correction")
        print(head + f"{w / two_pi:.5f} Hz [{lo / two_pi:.5f}, {hi / two_pi:.5f}], effective "
              f"length g/omega^2 {r.effective_length:.4f} m ({r.effective_length - r.rope:+.4f} m "
              "over the logged rope)"
              + (f"; factors [{', '.join(f'{v:.5f}' for v in corr['factors'])}]" if corr else ""))
    if "effective_length_offset_m" in rep:
        print(f"effective length - logged rope: {rep['effective_length_offset_m']:+.4f} m on average")
    if "correction" in rep:
        print("model: " + ", ".join(f"{w:.5f}" for w in rep["model_omegas_rad_s"]) + " rad/s"
              + (f" at the rope {fit.rope:.4g} m" if fit.rope is not None else ""))
        c = rep["correction"]
        print("[correction]  # measured / model frequency per mode, lowest first, for the crane file")
        print("factors = [" + ", ".join(f"{v:.5f}" for v in c["factors"]) + "]"
              + ("" if len(c["matched_modes"]) == len(c["factors"]) else
                 f"  # the log shows modes {', '.join(str(k + 1) for k in c['matched_modes'])}"))


def cmd_identify(args) -> int:
    cf = load(args.config, controller_required=False) if args.config else None
    if cf is not None and args.rope is not None:
        cf.rope_in_range(args.rope, "--rope")  # factors for a rope the crane never has: refused
    raw = read_limited(args.log, MAX_LOG_FILE, "log")  # before the (slow) work
    cols, trolley, unit, band, modes, max_modes = _log_options(args, cf)
    log = read_log(raw, cols, trolley, unit, args.angle_unit, args.rope_column)
    try:
        fit = identify_log(log, modes, max_modes, band)
    except LogError as err:
        if args.plot:  # what was refused is worth a look too
            save(refused_log_figure(log, str(err)), args.plot)
        raise
    rep = _report(log, fit, _cranes(args, cf, fit))
    if args.plot:
        save(identify_figure(log, fit), args.plot)
    if args.json:
        print(json.dumps(rep, indent=2))
        return 0
    _print(log, fit, rep)
    return 0


def cmd_drive_lag(args) -> int:
    raw = read_limited(args.log, MAX_LOG_FILE, "log")
    cols = tuple(c.strip() for c in args.columns.split(",")) if args.columns else None
    if cols is not None and len(cols) != 3:
        raise UsageError("antisway drive-lag: --columns takes three names: time,setpoint,speed")
    if args.max_delay is not None and not 0.0 <= args.max_delay <= 10.0:
        raise UsageError(f"antisway drive-lag: --max-delay must lie in [0, 10] s (got {args.max_delay!r})")
    log = read_drive_log(raw, cols, args.time_unit)
    res = identify_lag(log, args.max_delay)
    fits = [f for f in (res.lag, res.second) if f is not None]
    rep = {"rows": int(log.t.size), "span_s": list(res.window), "columns": log.columns,
           "first_order": res.first_order, "lag_s": res.lag_value,
           "lag_ci_s": None if np.isnan(res.lag_ci[0]) else list(res.lag_ci),
           "speed_noise_m_s": res.noise, "misfit_over_noise": res.misfit_ratio,
           "fits": [{"order": f.order, "params": f.params,
                     "ci": {k: list(v) for k, v in f.ci.items()}, "rmse_m_s": f.rmse,
                     "bic": f.bic} for f in fits],
           "response": [{"hz": f, "gain": g, "phase_deg": ph} for f, g, ph in res.response],
           "notes": list(res.notes)}
    if args.json:
        print(json.dumps(rep, indent=2))
        return 0
    c = log.columns
    print(f"{rep['rows']} rows over {res.window[1] - res.window[0]:.2f} s; columns {c['time']!r} "
          f"({c['time_unit']}), set-point {c['setpoint']!r}, speed {c['speed']!r}")
    p, ci = res.lag.params, res.lag.ci
    if not res.first_order:
        print(f"the best first-order lag ({p['tau']:.3g} s, dead time {p['delay']:.3g} s) leaves "
              f"{res.misfit_ratio:.3g} x the speed's noise ({res.noise:.3g} m/s)")
    else:
        print(f"first-order lag {p['tau']:.4g} s [{ci['tau'][0]:.4g}, {ci['tau'][1]:.4g}], steady gain "
              f"{p['gain']:.4f} [{ci['gain'][0]:.4f}, {ci['gain'][1]:.4f}], dead time {p['delay']:.3g} s "
              f"[{ci['delay'][0]:.3g}, {ci['delay'][1]:.3g}] (95 %); misfit {res.misfit_ratio:.3g} x "
              f"the speed's noise ({res.noise:.3g} m/s)")
    if res.second is not None:
        q = res.second.params
        print(f"second-order loop: {q['omega'] / (2 * np.pi):.4g} Hz, zeta {q['zeta']:.3f}, gain "
              f"{q['gain']:.4f} (information criterion {res.second.bic:.1f} against "
              f"{res.lag.bic:.1f} for the lag)")
    for note in res.notes:
        print(f"note: {note}")
    if res.response:
        lag_h = res.lag.response([f for f, _, _ in res.response])
        print("frequency response of the log, set-point to speed (and of the lag):")
        for (f, g, ph), h in zip(res.response, lag_h):
            print(f"  {f:.3g} Hz: gain {g:.3f}, phase {ph:.1f} deg  ({abs(h):.3f}, "
                  f"{np.degrees(np.angle(h)):.1f} deg)")
    print("[drive]")
    interval = ("" if rep["lag_ci_s"] is None else
                f"; 95 % [{res.lag_ci[0]:.4g}, {res.lag_ci[1]:.4g}]")
    print(f"lag = {res.lag_value:.4g}   # s, from the log{interval}")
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
    p.add_argument("--rope-column", metavar="NAME|none",
                   help="rope length column, m: each stretch at one rope identified on its own "
                        "(default: found by name)")
    p.add_argument("--time-unit", choices=TIME_UNITS, default=None,
                   help="time unit (default: from the column name, else the sample spacing)")
    p.add_argument("--angle-unit", choices=ANGLE_UNITS, default=None,
                   help="angle unit (default: deg for a column name ending in _deg, else rad)")
    p.add_argument("--band", metavar="LO,HI", help="frequencies to search, Hz")
    p.add_argument("--modes", default=None, metavar="N|auto",
                   help="number of modes to fit (default auto: chosen by evidence)")
    p.add_argument("--max-modes", type=int, default=None, help="most modes tried by auto (default 3)")
    p.add_argument("--plot", metavar="FILE.png",
                   help="draw the log, the fitted window and fit, and the periodogram (the log "
                        "and the reason, where it is refused)")
    add_crane_args(p, rope_required=False)
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_identify)
    d = sub.add_parser("drive-lag", help="the [drive] lag of a crane file from a log of speed "
                                         "set-points and measured speed")
    d.add_argument("log", metavar="LOG.csv", help="CSV with a header: time, speed set-point and "
                                                  "measured trolley speed (m/s)")
    d.add_argument("--columns", metavar="T,SETPOINT,SPEED",
                   help="the three column names (default: found by name)")
    d.add_argument("--time-unit", choices=TIME_UNITS, default=None,
                   help="time unit (default: from the column name, else the sample spacing)")
    d.add_argument("--max-delay", type=float, default=None, metavar="S",
                   help="longest dead time tried, s (default a tenth of the log, at most 1 s)")
    d.add_argument("--json", action="store_true", help="print JSON")
    d.set_defaults(func=cmd_drive_lag)
