"""Sub-commands on one crane: modes, shaper, simulate."""
from __future__ import annotations

import argparse
import json

import numpy as np

from ..plants import SlenderPayloadCrane
from ._common import UsageError, add_crane_args, crane_from_args


# --- modes --------------------------------------------------------------------------

def modes_report(crane) -> dict:
    """Frequencies, periods and mode shapes of one crane as plain values."""
    om = crane.natural_frequencies()
    V = crane.mode_shapes()
    slender = isinstance(crane, SlenderPayloadCrane)
    out = {
        "model": "slender" if slender else "point-mass",
        "rope_length_m": float(crane.rope_length),
        "g_m_s2": crane.g,
        "modes": [],
    }
    if slender:
        out["payload_length_m"] = float(crane.payload_length)
    for k in range(om.shape[-1]):
        mode = {
            "mode": k + 1,
            "omega_rad_s": float(om[k]),
            "frequency_hz": float(om[k] / (2 * np.pi)),
            "period_s": float(2 * np.pi / om[k]),
            "shape": {"theta1": float(V[0, k])},
        }
        if slender:
            mode["shape"]["theta2"] = float(V[1, k])
            mode["paper_name"] = "omega2" if k == 0 else "omega1"
        out["modes"].append(mode)
    return out


def _print_modes(rep: dict) -> None:
    if rep["model"] == "slender":
        print(f"Slender payload crane: rope l = {rep['rope_length_m']:g} m, "
              f"payload lp = {rep['payload_length_m']:g} m, g = {rep['g_m_s2']:g} m/s^2")
        print(f"{'mode':>4}  {'omega (rad/s)':>13}  {'f (Hz)':>8}  {'period (s)':>10}  "
              f"{'shape th1 : th2':>16}  paper")
        for m in rep["modes"]:
            print(f"{m['mode']:>4}  {m['omega_rad_s']:>13.5f}  {m['frequency_hz']:>8.5f}  "
                  f"{m['period_s']:>10.5f}  {'1 : ' + format(m['shape']['theta2'], '+.5f'):>16}"
                  f"  {m['paper_name']}")
        print("mode 1 = lower frequency (rod swings with the rope); the paper calls it omega2.")
    else:
        print(f"Point-mass crane: rope l = {rep['rope_length_m']:g} m, g = {rep['g_m_s2']:g} m/s^2")
        m = rep["modes"][0]
        print(f"omega = {m['omega_rad_s']:.5f} rad/s, f = {m['frequency_hz']:.5f} Hz, "
              f"period = {m['period_s']:.5f} s")


def cmd_modes(args) -> int:
    rep = modes_report(crane_from_args(args))
    if args.json:
        print(json.dumps(rep, indent=2))
    else:
        _print_modes(rep)
    return 0


# --- shaper -------------------------------------------------------------------------

def design_from_args(family: str, omegas, zeta: float, vtol: float, prune: float):
    """The shaper the ``shaper`` command describes (registry family, or ``si`` on a band)."""
    from .. import shapers

    if family == "si":
        if len(omegas) != 2:
            raise UsageError("antisway shaper: si needs exactly two --omega values (band edges)")
        return shapers.si(min(omegas), max(omegas), vtol, zeta)
    shapers.get_family(family)
    if len(omegas) == 1:
        return shapers.design(family, omegas[0], zeta, vtol)
    return shapers.multimode(family, omegas, zeta, vtol, prune_tol=prune or None)


def robust_comparison(crane, spread, vtol, zeta):
    """The robust box design beside Dual-ZVD and Dual-EI: durations and worst residuals."""
    from .. import shapers

    rows = []
    designs = [("robust", shapers.robust_box(crane, spread, vtol, zeta))]
    for fam in ("zvd", "ei"):
        designs.append((f"multi-{fam}", shapers.multimode(fam, crane.natural_frequencies(), zeta, vtol)))
    for name, s in designs:
        rows.append({"design": name, "duration_s": s.duration, "impulses": len(s),
                     "worst_residual_over_box": shapers.worst_residual_over_box(s, crane, spread,
                                                                                zeta)})
    return designs[0][1], rows


def cmd_robust(args) -> int:
    if args.rope is None:
        raise UsageError("antisway shaper: robust needs --rope (and --payload for a slender payload)")
    from ..shapers import box_frequency_bands

    crane = crane_from_args(args)
    s, rows = robust_comparison(crane, args.spread, args.vtol, args.zeta)
    bands = box_frequency_bands(crane, args.spread)
    if args.json:
        rep = s.to_dict()
        rep["comparison"] = rows
        rep["bands_rad_s"] = bands.tolist()
        print(json.dumps(rep, indent=2))
        return 0
    print(f"robust shaper for {crane.describe()}, every length within +-{100 * args.spread:g} %: "
          f"{len(s)} impulses, duration {s.duration:.6f} s")
    print(s.table())
    print("mode bands over the box: " + ", ".join(f"{lo:.4f}..{hi:.4f} rad/s" for lo, hi in bands))
    print(f"{'design':<12} {'duration (s)':>12} {'impulses':>9} {'worst residual over the box':>28}")
    for r in rows:
        print(f"{r['design']:<12} {r['duration_s']:>12.4f} {r['impulses']:>9d} "
              f"{100 * r['worst_residual_over_box']:>27.2f}%")
    return 0


def cmd_shaper(args) -> int:
    if args.family == "robust":
        return cmd_robust(args)
    if not args.omega:
        raise UsageError("antisway shaper: --omega is required (rad/s, or Hz with --hz)")
    omegas = [2 * np.pi * w for w in args.omega] if args.hz else list(args.omega)
    s = design_from_args(args.family, omegas, args.zeta, args.vtol, args.prune)
    residuals = [float(s.residual_vibration(w, args.zeta)) for w in omegas]
    if args.plot:
        from ..plotting import save, sensitivity_figure

        save(sensitivity_figure(s, omegas, args.zeta, args.vtol if args.family.startswith(
            ("ei", "si")) else None), args.plot)
    if args.json:
        rep = s.to_dict()
        rep["residual_at_design"] = residuals
        print(json.dumps(rep, indent=2))
        return 0
    print(f"{s.name} shaper: {len(s)} impulses, duration {s.duration:.6f} s, zeta = {args.zeta:g}")
    print(s.table())
    for w, v in zip(omegas, residuals):
        print(f"residual at {w:.5f} rad/s ({w / (2 * np.pi):.5f} Hz): {100 * v:.4g} %")
    if args.plot:
        print(f"sensitivity curve written to {args.plot}")
    return 0


def _register_shaper(sub):
    from ..shapers import FAMILIES

    p = sub.add_parser("shaper", help="design an input shaper and print its impulses")
    p.add_argument("family", choices=list(FAMILIES) + ["si", "robust"], metavar="FAMILY",
                   help="one of: " + ", ".join(list(FAMILIES) + ["si", "robust"]))
    p.add_argument("--omega", type=float, action="append",
                   help="mode frequency (rad/s; Hz with --hz); repeat for a multi-mode shaper, "
                        "or give the band edges for si")
    p.add_argument("--rope", type=float, help="robust: rope length in m")
    p.add_argument("--payload", type=float, help="robust: payload length in m (slender)")
    p.add_argument("--g", type=float, default=9.81, help=argparse.SUPPRESS)
    p.add_argument("--spread", type=float, default=0.1,
                   help="robust: relative uncertainty of every length (default 0.1)")
    p.add_argument("--hz", action="store_true", help="--omega values are in Hz")
    p.add_argument("--zeta", type=float, default=0.0, help="design damping ratio (default 0)")
    p.add_argument("--vtol", type=float, default=0.05, help="residual tolerance (default 0.05)")
    p.add_argument("--prune", type=float, default=1e-3,
                   help="multi-mode: drop impulses below this and renormalise (0 keeps all)")
    p.add_argument("--plot", metavar="FILE.png", help="write the sensitivity curve")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_shaper)


# --- simulate -----------------------------------------------------------------------

def simulate_report(crane, move, shaper_name=None, zeta=0.0, vtol=0.05, model="nonlinear",
                    window=30.0, settle_deg=0.5):
    """Shape ``move`` for every mode of ``crane``, simulate it and measure the swing."""
    from .. import metrics, shapers
    from ..motion import shape
    from ..simulate import simulate

    if shaper_name in (None, "none"):
        shaper = shapers.Shaper.unit()
    else:
        shaper = shapers.multimode(shaper_name, crane.natural_frequencies(), zeta, vtol)
    cmd = shape(move, shaper)
    r = simulate(crane, cmd, cmd.end_time + window, model=model)
    rep = {
        "model": model,
        "shaper": shaper.name, "shaper_zeta": zeta, "impulses": len(shaper),
        "distance_m": move.distance, "move_time_s": cmd.end_time,
        "unshaped_move_time_s": move.move_time, "accel_time_s": move.accel_time,
        "peak_swing_deg": float(np.degrees(metrics.peak_swing(r))),
        "residual_swing_deg": float(np.degrees(metrics.residual_swing(r, window))),
        "residual_window_s": window,
        "settling_time_s": float(metrics.settling_time(r, np.radians(settle_deg))),
        "settle_threshold_deg": settle_deg,
    }
    return rep, r


def cmd_simulate(args) -> int:
    from ..motion import TrapezoidalMove

    crane = crane_from_args(args)
    accel_time = args.accel_time if args.accel_time is not None else args.move_time / 5
    move = TrapezoidalMove(args.distance, args.move_time, accel_time)
    rep, r = simulate_report(crane, move, args.shaper, args.zeta, args.vtol,
                             "linear" if args.linear else "nonlinear", args.window, args.settle_deg)
    if args.plot:
        r.plot(args.plot, title=f"{crane.describe()}; shaper {rep['shaper']}")
    if args.json:
        print(json.dumps(rep, indent=2))
        return 0
    print(f"{crane.describe()}; {args.distance:g} m in {args.move_time:g} s "
          f"(ramps {accel_time:g} s); {rep['model']} model")
    print(f"shaper: {rep['shaper']} ({rep['impulses']} impulses, design zeta {args.zeta:g})")
    print(f"move time:       {rep['move_time_s']:.3f} s "
          f"(+{rep['move_time_s'] - rep['unshaped_move_time_s']:.3f} s for shaping)")
    print(f"peak swing:      {rep['peak_swing_deg']:.4f} deg")
    print(f"residual swing:  {rep['residual_swing_deg']:.4f} deg "
          f"(max |theta3| over {args.window:g} s after the command ends)")
    print(f"settling time:   {rep['settling_time_s']:.2f} s (until |theta3| < {args.settle_deg:g} deg)")
    if args.plot:
        print(f"figure written to {args.plot}")
    return 0


def _register_simulate(sub):
    from ..shapers import FAMILIES

    p = sub.add_parser("simulate", help="simulate a (shaped) trapezoidal move and measure the swing")
    add_crane_args(p)
    p.add_argument("--distance", type=float, required=True, help="travel distance in m")
    p.add_argument("--move-time", type=float, required=True, help="unshaped move time in s")
    p.add_argument("--accel-time", type=float, default=None,
                   help="ramp time in s (default move-time / 5)")
    p.add_argument("--shaper", choices=["none"] + list(FAMILIES), default="none",
                   help="shaper family, designed on every mode of the crane (default none)")
    p.add_argument("--zeta", type=float, default=0.0, help="design damping ratio (default 0)")
    p.add_argument("--vtol", type=float, default=0.05, help="EI-family tolerance (default 0.05)")
    p.add_argument("--linear", action="store_true", help="use the (exact) linear model")
    p.add_argument("--window", type=float, default=30.0, help="residual window in s (default 30)")
    p.add_argument("--settle-deg", type=float, default=0.5,
                   help="settling threshold in deg (default 0.5)")
    p.add_argument("--plot", metavar="FILE.png", help="draw theta3 and trolley velocity")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_simulate)


def register(sub):
    p = sub.add_parser("modes", help="natural frequencies and mode shapes of a crane")
    add_crane_args(p)
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.set_defaults(func=cmd_modes)
    _register_shaper(sub)
    _register_simulate(sub)
