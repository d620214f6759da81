"""Sub-commands on one crane: modes, shaper, simulate."""
from __future__ import annotations

import json

import numpy as np

from .. import shapers
from ..simulation import metrics
from ..constants import LENGTH_RANGE
from ..motion import HoistMove, TrapezoidalMove, shape
from ..plotting import save, sensitivity_figure, two_axis_figure
from ..shapers import FAMILIES, box_frequency_bands
from ..simulation.simulate import simulate
from ..plants.wind import Wind
from ._common import UsageError, add_crane_args, check_flag_range, crane_from_args

__all__ = ["modes_report", "cmd_modes", "design_from_args", "box_comparison", "cmd_box",
           "cmd_shaper", "simulate_report", "cmd_simulate", "register"]

# --- modes --------------------------------------------------------------------------

def modes_report(crane) -> dict:
    """Frequencies, periods, mode shapes and modal damping of one crane as plain values."""
    om = crane.natural_frequencies()
    V = crane.mode_shapes()
    zeta = crane.damping_ratios()
    n = crane.n_links
    out = {
        "model": crane.describe(),
        "rope_length_m": float(crane.rope_length),
        "g_m_s2": crane.g,
        "links": [{"length_m": float(k.length), "mass_kg": float(k.mass), "com_m": float(k.com),
                   "inertia_kg_m2": float(k.inertia), "damping_N_m_s": float(k.damping)}
                  for k in crane.links],
        "modes": [],
    }
    for k in range(om.shape[-1]):
        mode = {
            "mode": k + 1,
            "omega_rad_s": float(om[k]),
            "frequency_hz": float(om[k] / (2 * np.pi)),
            "period_s": float(2 * np.pi / om[k]),
            "damping_ratio": float(zeta[k]),
            "shape": {f"theta{j + 1}": float(V[j, k]) for j in range(n)},
        }
        if n == 2:
            mode["paper_name"] = "omega2" if k == 0 else "omega1"
        out["modes"].append(mode)
    return out


def _print_modes(rep: dict) -> None:
    desc = rep["model"]
    print(f"{desc[0].upper() + desc[1:]}, g = {rep['g_m_s2']:g} m/s^2")
    n = len(rep["links"])
    shape_hdr = "shape " + " : ".join(f"th{j + 1}" for j in range(n))
    print(f"{'mode':>4}  {'omega (rad/s)':>13}  {'f (Hz)':>8}  {'period (s)':>10}  {'zeta':>7}  "
          f"{shape_hdr}" + ("  paper" if n == 2 else ""))
    for m in rep["modes"]:
        shape = " : ".join(format(v, "+.5f") for v in m["shape"].values())
        print(f"{m['mode']:>4}  {m['omega_rad_s']:>13.5f}  {m['frequency_hz']:>8.5f}  "
              f"{m['period_s']:>10.5f}  {m['damping_ratio']:>7.4f}  {shape}"
              + (f"  {m['paper_name']}" if n == 2 else ""))
    if n == 2:
        print("mode 1 = lower frequency; the paper calls it omega2 (its omega1 is our mode 2).")


def cmd_modes(args) -> int:
    rep = modes_report(crane_from_args(args))
    if args.json:
        print(json.dumps(rep, indent=2))
    else:
        _print_modes(rep)
    return 0


# --- shaper -------------------------------------------------------------------------

def design_from_args(family: str, omegas, zeta: float, vtol: float, prune: float):
    """The shaper the ``shaper`` command describes from frequencies: a family on one or
    several modes, or a band family (two ``--omega`` values, the band's edges)."""
    fam = shapers.get_family(family)
    if fam.needs_box:
        if fam.design_band is None or len(omegas) != 2:
            how = "exactly two --omega values (band edges), or " if fam.design_band else ""
            raise UsageError(f"antisway shaper: {fam.name} needs {how}--rope (and the rig flags) "
                             "for a crane's uncertainty box")
        return fam.design_band(min(omegas), max(omegas), vtol, zeta)
    if len(omegas) == 1:
        return shapers.design(fam, omegas[0], zeta, vtol)
    return shapers.multimode(fam, omegas, zeta, vtol, prune_tol=prune or None)


def box_comparison(family, crane, spread, vtol, zeta):
    """A box family's design beside the other families of the comparison: durations and
    worst residuals over the box."""
    fam = shapers.get_family(family)
    designs = [(fam.name, shapers.design_for_crane(fam, crane, zeta, vtol, spread))]
    for other in shapers.FAMILIES.values():
        if other.in_comparison and not other.needs_box:
            designs.append((f"multi-{other.name}",
                            shapers.design_for_crane(other, crane, zeta, vtol, spread)))
    rows = [{"design": name, "duration_s": s.duration, "impulses": len(s),
             "worst_residual_over_box": shapers.worst_residual_over_box(s, crane, spread, zeta)}
            for name, s in designs]
    return designs[0][1], rows


def cmd_box(args) -> int:
    crane = crane_from_args(args)
    s, rows = box_comparison(args.family, crane, args.spread, args.vtol, args.zeta)
    bands = box_frequency_bands(crane, args.spread)
    if args.json:
        rep = s.to_dict()
        rep["comparison"] = rows
        rep["bands_rad_s"] = bands.tolist()
        print(json.dumps(rep, indent=2))
        return 0
    print(f"{args.family} shaper for {crane.describe()}, every length within "
          f"+-{100 * args.spread:g} %: {len(s)} impulses, duration {s.duration:.6f} s")
    print(s.table())
    print("mode bands over the box: " + ", ".join(f"{lo:.4f}..{hi:.4f} rad/s" for lo, hi in bands))
    print(f"{'design':<20} {'duration (s)':>12} {'impulses':>9} {'worst residual over the box':>28}")
    for r in rows:
        print(f"{r['design']:<20} {r['duration_s']:>12.4f} {r['impulses']:>9d} "
              f"{100 * r['worst_residual_over_box']:>27.2f}%")
    return 0


def cmd_shaper(args) -> int:
    fam = shapers.get_family(args.family)
    if args.rope is not None or getattr(args, "config", None):
        if not fam.needs_box:
            raise UsageError(f"antisway shaper: {fam.name} is designed from --omega; --rope is "
                             "for the families designed over a crane's box "
                             f"({', '.join(f.name for f in FAMILIES.values() if f.needs_box)})")
        return cmd_box(args)
    if not args.omega:
        raise UsageError("antisway shaper: --omega is required (rad/s, or Hz with --hz)"
                         + (", or --rope for a crane's box" if fam.needs_box else ""))
    omegas = [2 * np.pi * w for w in args.omega] if args.hz else list(args.omega)
    s = design_from_args(args.family, omegas, args.zeta, args.vtol, args.prune)
    residuals = [float(s.residual_vibration(w, args.zeta)) for w in omegas]
    if args.plot:
        save(sensitivity_figure(s, omegas, args.zeta, args.vtol if fam.uses_vtol else None),
             args.plot)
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
    p = sub.add_parser("shaper", help="design an input shaper and print its impulses")
    p.add_argument("family", choices=list(FAMILIES), metavar="FAMILY",
                   help="one of: " + ", ".join(FAMILIES))
    p.add_argument("--omega", type=float, action="append",
                   help="mode frequency (rad/s; Hz with --hz); repeat for a multi-mode shaper, "
                        "or give the band edges of a band family (si)")
    add_crane_args(p, rope_required=False)
    p.add_argument("--spread", type=float, default=0.1,
                   help="box families (with --rope): relative uncertainty of every length "
                        "(default 0.1)")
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
                    window=30.0, settle_deg=0.5, hoist=None, wind=None, move_y=None):
    """Shape ``move`` for every mode of ``crane`` (at its rope length), simulate it with the
    optional ``hoist`` and ``wind``, and measure the swing after all motion has stopped."""

    if shaper_name in (None, "none"):
        shaper = shapers.Shaper.unit()
    else:
        shaper = shapers.design_for_crane(shaper_name, crane, zeta, vtol)
    cmd = shape(move, shaper)
    cmd_y = shape(move_y, shaper) if move_y is not None else None  # each axis on its own
    end = max(cmd.end_time, cmd_y.end_time if cmd_y is not None else 0.0,
              hoist.end_time if hoist is not None else 0.0)
    r = simulate(crane, cmd, end + window, model=model, hoist=hoist, wind=wind, command_y=cmd_y)
    rep = {
        "model": model, "inputs": list(r.inputs),
        "shaper": shaper.name, "shaper_zeta": zeta, "impulses": len(shaper),
        "distance_m": move.distance, "move_time_s": cmd.end_time,
        "unshaped_move_time_s": move.move_time, "accel_time_s": move.accel_time,
        "peak_swing_deg": float(np.degrees(metrics.peak_swing(r))),
        "residual_swing_deg": float(np.degrees(metrics.residual_swing(r, window))),
        "residual_window_s": window,
        "settling_time_s": float(metrics.settling_time(r, np.radians(settle_deg))),
        "settle_threshold_deg": settle_deg,
    }
    if hoist is not None:
        rep["hoist"] = {"start_length_m": hoist.start_length, "end_length_m": hoist.end_length,
                        "start_s": hoist.start, "move_time_s": hoist.move_time}
    if wind is not None:
        rep["wind_force_N"] = wind.force
    if move_y is not None:
        after = r.time >= float(np.max(r.command_end))
        rep["distance_y_m"] = move_y.distance
        rep["residual_swing_x_deg"] = float(np.degrees(np.max(np.abs(r.theta3_x[after]))))
        rep["residual_swing_y_deg"] = float(np.degrees(np.max(np.abs(r.theta3_y[after]))))
    return rep, r


def cmd_simulate(args) -> int:
    crane = crane_from_args(args)
    accel_time = args.accel_time if args.accel_time is not None else args.move_time / 5
    move = TrapezoidalMove(args.distance, args.move_time, accel_time)
    hoist = None
    if (args.hoist_to is None) != (args.hoist_time is None):
        raise UsageError("antisway simulate: --hoist-to and --hoist-time go together")
    if args.hoist_to is not None:
        hoist = HoistMove(float(np.mean(crane.rope_length)), args.hoist_to, args.hoist_time,
                          args.hoist_time / 5, args.hoist_start)
    wind = Wind(args.wind) if args.wind is not None else None
    move_y = None
    if args.distance_y is not None:
        check_flag_range("--distance-y", args.distance_y, *LENGTH_RANGE)
        if args.linear:
            raise UsageError("antisway simulate: --distance-y runs the nonlinear spatial model "
                             "(drop --linear)")
        move_y = TrapezoidalMove(args.distance_y, args.move_time, accel_time)
    rep, r = simulate_report(crane, move, args.shaper, args.zeta, args.vtol,
                             "linear" if args.linear else "nonlinear", args.window, args.settle_deg,
                             hoist, wind, move_y)
    if args.plot:
        title = f"{crane.describe()}; shaper {rep['shaper']}"
        if move_y is not None:

            save(two_axis_figure(r, title), args.plot)
        else:
            r.plot(args.plot, title=title)
    if args.json:
        print(json.dumps(rep, indent=2))
        return 0
    print(f"{crane.describe()}; {args.distance:g} m in {args.move_time:g} s "
          f"(ramps {accel_time:g} s); {rep['model']} model")
    if hoist is not None:
        print(f"hoist: rope {hoist.start_length:g} -> {hoist.end_length:g} m in "
              f"{hoist.move_time:g} s from t = {hoist.start:g} s (shaper designed at the start)")
    if wind is not None:
        print(f"wind: {wind.force:g} N on the load")
    print(f"shaper: {rep['shaper']} ({rep['impulses']} impulses, design zeta {args.zeta:g})")
    print(f"move time:       {rep['move_time_s']:.3f} s "
          f"(+{rep['move_time_s'] - rep['unshaped_move_time_s']:.3f} s for shaping)")
    print(f"peak swing:      {rep['peak_swing_deg']:.4f} deg")
    print(f"residual swing:  {rep['residual_swing_deg']:.4f} deg "
          f"(max |theta3| over {args.window:g} s after all motion ends)")
    print(f"settling time:   {rep['settling_time_s']:.2f} s (until |theta3| < {args.settle_deg:g} deg)")
    if move_y is not None:
        print(f"travel in y: {args.distance_y:g} m in the same time; residual per axis: "
              f"x {rep['residual_swing_x_deg']:.4f} deg, y {rep['residual_swing_y_deg']:.4f} deg")
    if args.plot:
        print(f"figure written to {args.plot}")
    return 0


def _register_simulate(sub):
    p = sub.add_parser("simulate", help="simulate a (shaped) trapezoidal move and measure the swing")
    add_crane_args(p)
    p.add_argument("--distance", type=float, required=True, help="travel distance in m")
    p.add_argument("--move-time", type=float, required=True, help="unshaped move time in s")
    p.add_argument("--distance-y", type=float, default=None, metavar="D",
                   help="also travel D m along y in the same time (a diagonal path; "
                        "each axis shaped on its own); --plot then shows the path from above")
    p.add_argument("--accel-time", type=float, default=None,
                   help="ramp time in s (default move-time / 5)")
    p.add_argument("--shaper", choices=["none"] + list(FAMILIES), default="none",
                   help="shaper family, designed on the crane's modes (default none; a box "
                        "family over +-10 %% of every length)")
    p.add_argument("--zeta", type=float, default=0.0, help="design damping ratio (default 0)")
    p.add_argument("--vtol", type=float, default=0.05, help="EI-family tolerance (default 0.05)")
    p.add_argument("--linear", action="store_true", help="use the (exact) linear model")
    p.add_argument("--hoist-to", type=float, default=None, metavar="L",
                   help="pay out or haul in the rope to L m during the run")
    p.add_argument("--hoist-time", type=float, default=None, metavar="T",
                   help="hoist duration in s (speed ramps over T/5)")
    p.add_argument("--hoist-start", type=float, default=0.0, metavar="S",
                   help="hoist start time in s (default 0)")
    p.add_argument("--wind", type=float, default=None, metavar="F",
                   help="steady horizontal wind force on the load in N")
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
