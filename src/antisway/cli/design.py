"""``antisway design CONFIG.toml``: the shaper of a crane file, its predictions and report."""
from __future__ import annotations

import json

from ..cranefile.reader import load
from ..cranefile.design import design_summary
from ..cranefile.design_report import write_design_report
from ..constants import FEEDBACK_LAWS
from ..control.from_file import runtime_design_of
from ._common import add_executor_flags, limits_lines, shown_limits
from .planned_tables import planned_tables
from ..files import check_target, transactional_dir

__all__ = ["cmd_design", "register"]


def cmd_design(args) -> int:
    cf = load(args.config)
    if args.out:
        check_target(args.out, args.force)  # before the work, not after
    summary = design_summary(cf)
    stops, why, plan = _stops(cf, args)
    summary["stops_m"] = stops
    limits = [] if stops is None else shown_limits(
        cf, FEEDBACK_LAWS, lambda law: runtime_design_of(cf, law=law, plan=plan))
    summary["law_limits"] = [lim.to_dict() for lim in limits]
    if args.out:
        with transactional_dir(args.out, args.force) as tmp:
            write_design_report(cf, summary, tmp)
    if args.json:
        print(json.dumps(summary, indent=2))
        return 0
    sh = summary["shaper"]
    print(f"{cf.crane.name or args.config}: {sh['name']} shaper of {len(sh['times_s'])} impulses; a "
          f"shaped move arrives {summary['added_delay_s']:.3f} s later than the unshaped one "
          f"(the added delay); as a digital filter, {len(summary['digital']['delays'])} taps "
          f"(its non-zero coefficients, at whole {cf.controller.sample_time:g} s samples of delay)")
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
    if stops is not None:
        at, floor = stops["at_a_max"], stops["at_a_floor"]
        print(f"stops of the drive's controller, the farthest from any state at full speed "
              f"{cf.drive.v_max:g} m/s: quick (stop = 2) {at['quick']:.2f} m, shaped (stop = 1) "
              f"{at['shaped']:.2f} m, after a trolley-encoder fault {at['fault']:.2f} m at a_max "
              f"{cf.drive.a_max:g} m/s^2; at the lowest a_max a limits change may set "
              f"({stops['a_floor_m_s2']:g} m/s^2): {floor['quick']:.2f}, {floor['shaped']:.2f}, "
              f"{floor['fault']:.2f} m")
        if at["hold"] > at["quick"]:
            print(f"a quick stop held: at rest within its distance, then the quickest bang-bang "
                  f"plan within the limits takes out the swing it left and the swing damper "
                  f"follows, within {at['hold'] - at['quick']:.2f} m either way of where the "
                  f"trolley stopped (on the runway): at most {at['hold']:.2f} m from the onset "
                  f"({floor['hold']:.2f} m at the lowest a_max)")
    elif why:
        print(f"stops: no drive's controller for this file ({why})")
    for line in limits_lines(cf, limits):
        print(line)
    if args.out:
        print(f"design report: {args.out}/design.md")
    else:
        print("(--out DIR writes the design report: impulses, predictions, sensitivity curve)")
    return 0


def _stops(cf, args):
    """(the drive's controller's stop bounds at the file's a_max and at the floor, None, its
    planned moves' tables made once for every design here), or (None, why, None) where the
    file has no ``[control]`` or one the drive cannot run."""
    if cf.control is None:
        return None, None, None
    try:
        plan = planned_tables(cf, args, quiet=args.json)
        rd = runtime_design_of(cf, plan=plan)
    except ValueError as err:
        return None, str(err), None
    return {"at_a_max": rd.stop_distances(cf.drive.a_max), "at_a_floor": rd.stop_distances(),
            "a_floor_m_s2": rd.a_floor}, None, plan


def register(sub):
    p = sub.add_parser("design", help="design the shaper of a crane file and report on it")
    p.add_argument("config", metavar="CONFIG.toml")
    p.add_argument("--out", metavar="DIR", help="write the design report here")
    p.add_argument("--force", action="store_true", help="replace an output directory that antisway wrote (never one holding anything else)")
    p.add_argument("--json", action="store_true", help="print the design as JSON")
    add_executor_flags(p)
    p.set_defaults(func=cmd_design)
