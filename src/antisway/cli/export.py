"""``antisway export c CONFIG.toml``: the shaper, the plan table and the runtime controller
of a crane file as C for the drive (both travel axes' when the file gives the bridge's
``[drive] travel_y``)."""
from __future__ import annotations

from .. import __version__
from ..cranefile.reader import load
from ..control.from_file import (feedforward_words, plans_on_the_drive, runtime_design_of,
                                 two_axis_design_of)
from ..control.margins import regulator_margins
from ..control.mpc import HORIZON
from ..control.mpc_solver import ADMM, flops_per_solve
from ..export.c_runtime import c_refusal, export_control
from ..export.c_shaper import export_c
from ..export.c_two_axes import export_two_axes
from ..export.st_model import plcopen_xml, st_text
from ..export.st_controller import (BRIDGE_BLOCK, CONTROLLER_BLOCK, CRANE_BLOCK, controller_pous,
                                    crane_pous, st_refusal)
from ..export.st_shaper import SHAPER_BLOCK, shaper_pous
from ..constants import FEEDBACK_LAWS
from ..files import transactional_dir
from ._common import add_executor_flags, limits_lines, shown_limits
from .planned_tables import planned_tables

__all__ = ["cmd_export", "cmd_export_st", "register"]


def cmd_export_st(args, cf) -> int:
    """``antisway export st``: the rope-following shaper's POUs, and with ``[control]`` the
    runtime controller's, as Structured Text files and one PLCopen XML project."""
    pous = shaper_pous(cf)
    rd = None
    if cf.control is not None:  # refused before the tables are made
        why = st_refusal(args.controller or cf.control.controller, plans_on_the_drive(cf),
                         cf.drive.travel_y is not None)
        if why is not None:
            raise ValueError(why)
        if cf.drive.travel_y is not None:  # a bridge too: both axes and the block stepping them
            axes = two_axis_design_of(cf, law=args.controller)
            rd = axes.trolley
            pous += crane_pous(axes, cf.crane.name or "a crane")
        else:
            rd = runtime_design_of(cf, law=args.controller, plan=planned_tables(cf, args))
            pous += controller_pous(rd, cf.crane.name or "a crane")
    xml = plcopen_xml(pous, cf.crane.name or "antisway", __version__)  # before anything is written
    with transactional_dir(args.out, args.force) as tmp:
        names = []
        for pou in pous:
            (tmp / f"{pou.name}.st").write_text(st_text(pou))
            names.append(f"{pou.name}.st")
        (tmp / "antisway.xml").write_text(xml)
        names.append("antisway.xml")
    print(f"wrote {', '.join(names)} to {args.out}/: the rope-following shaper as IEC 61131-3 "
          f"Structured Text ({SHAPER_BLOCK}, called every {cf.controller.sample_time:g} s; LREAL, fixed "
          "memory, bounded loops) and as a PLCopen XML (TC6 v2.01) project for CODESYS or "
          "TwinCAT")
    if rd is not None:
        law = {"lqr": "the scheduled LQR", "mpc": "the constrained MPC, its programme solved in "
               f"{ADMM['iterations']} ADMM iterations ({flops_per_solve(rd.design.n_states, HORIZON['blocks'], ADMM['iterations']):,} "
               "floating-point operations a solve, one every "
               f"{HORIZON['replan']} cycles; the block builds its solver's tables over its "
               f"first {rd.design.ropes.size} cycles)"}[rd.law]
        print(f"runtime controller: {CONTROLLER_BLOCK} (feedforward {feedforward_words(cf, rd)}; {law} "
              f"on the delayed-frame observer, {rd.design.ropes.size}-point tables over "
              f"{rd.rope_range[0]:g}-{rd.rope_range[1]:g} m, runway {rd.runway[0]:g}-"
              f"{rd.runway[1]:g} m), the same arithmetic as antisway export c --controller "
              f"{rd.law}; call it every {rd.dt:g} s and send TrolleySetpoint and HoistSetpoint "
              "to the drives; Status holds the ST_ bits")
        for line in limits_lines(cf, shown_limits(cf, [rd.law], lambda law: rd)):
            print(line)
        if cf.drive.travel_y is not None:
            print(f"both axes: {BRIDGE_BLOCK} (the bridge's tables) and {CRANE_BLOCK} stepping "
                  "both and the hoist as antisway_crane.c does (one stop, a straight line to a "
                  "pair of targets, a status word per axis): call FB_AntiswayCrane alone")
    return 0


def _margins(rd, cf):
    """The regulator's least margins over the table ropes and the box's corners: (loops,
    the words)."""
    rows = regulator_margins(rd.design, cf.plant, (cf.design.rope_uncertainty, cf.design.payload_uncertainty))
    gm = min((abs(r.gain_margin_db) for r in rows), default=float("inf"))
    return len(rows), (f"gain {gm:.1f} dB, phase {min(r.phase_margin_deg for r in rows):.1f} deg, "
                       f"delay {min(r.delay_margin_s for r in rows):.3f} s; stable up to a true "
                       f"drive lag of {min(r.lag_limit_s for r in rows):.2f} s")


def cmd_export(args) -> int:
    cf = load(args.config)
    if args.language == "st":
        return cmd_export_st(args, cf)
    if cf.control is not None:  # refused before any work
        why = c_refusal(args.controller or cf.control.controller)
        if why is not None:
            raise ValueError(why)
    plan = planned_tables(cf, args)
    axes = None
    if cf.control is not None and cf.drive.travel_y is not None:  # a bridge too: both axes
        axes = two_axis_design_of(cf, law=args.controller, plan=plan)
        rd = axes.trolley
    else:
        rd = runtime_design_of(cf, plan=plan, law=args.controller) if cf.control is not None else None
    with transactional_dir(args.out, args.force) as tmp:
        facts = export_c(cf, tmp)
        if axes is not None:
            facts["files"] += export_two_axes(axes, tmp, cf.crane.name or "a crane")
        elif rd is not None:
            facts["files"] += export_control(rd, tmp, cf.crane.name or "a crane")
    print(f"wrote {', '.join(facts['files'])} to {args.out}/ (a shaper of {facts['taps']} taps, "
          f"tabulated at {facts['table_points']} rope lengths; {facts['history']} samples of "
          f"command history)")
    if rd is not None:
        law = {"lqr": "the scheduled LQR", "mpc": "the MPC (its programme solved in "
               f"{ADMM['iterations']} ADMM iterations, {flops_per_solve(rd.design.n_states, HORIZON['blocks'], ADMM['iterations']):,} "
               "floating-point operations a solve, in antisway_mpc.c)"}[rd.law]
        acts = "never acts" if rd.feedback == "never" else (
            "acts at rest on the sway sensor's frames" if rd.design.sensors.sway is not None
            else "has no sway sensor to act on")
        print(f"runtime controller: feedforward {feedforward_words(cf, rd)}; feedback {law}, which "
              f"{acts}; {rd.design.ropes.size}-point "
              f"feedback table over {rd.rope_range[0]:g}-{rd.rope_range[1]:g} m, runway "
              f"{rd.runway[0]:g}-{rd.runway[1]:g} m; while the hoist moves, the trolley's "
              f"profile keeps to 1/{rd.speed_factor:.3f} of v_max and 1/{rd.accel_factor:.3f} "
              "of a_max (room for the rope-following shaper)")
        n = rd.jerk_samples
        if n > 1:
            print(f"jerk limit {rd.design.drive.jerk_max:g} m/s^3: the set-points sent are the "
                  f"average of the last {n} (ANTISWAY_CTL_JERK), each move's {(n - 1) * rd.dt:.2f} s "
                  "longer; the regulator is designed with that average as a lag")
        if rd.feedback != "never":
            n_loops, words = _margins(rd, cf)
            who = "the LQR's (the MPC's first move, unconstrained)" if rd.law == "mpc" else "the LQR's"
            declared = (f"{rd.design.drive.model_lag(rd.dt):g} s with the jerk limit's average"
                        if n > 1 else f"{rd.design.drive.lag:g} s")
            print(f"margins at the plant input, {who}, state feedback, over the "
                  f"{rd.design.ropes.size} table ropes and the box's corners ({n_loops} loops): "
                  f"{words} (declared {declared}); the observer and the drive's limits take more")
        stops = rd.stop_distances(rd.design.drive.a_max)
        print(f"stops from full speed at a_max, the farthest: quick {stops['quick']:.2f} m, shaped "
              f"{stops['shaped']:.2f} m, after a trolley-encoder fault {stops['fault']:.2f} m "
              f"(antisway design prints them at the lowest a_max too)"
              + (f"; a quick stop held damps the swing it left, at most {stops['hold']:.2f} m "
                 "from the onset" if stops["hold"] > stops["quick"] else ""))
        if axes is not None:
            by = axes.bridge
            bstops = by.stop_distances(by.design.drive.a_max)
            print(f"the bridge too ([drive] v_max_y {by.design.drive.v_max:g} m/s, a_max_y "
                  f"{by.design.drive.a_max:g} m/s^2, runway {by.runway[0]:g}-{by.runway[1]:g} m): "
                  "its own controller in antisway_bridge_control.[ch], and antisway_crane.[ch] "
                  "stepping both axes and the hoist (one stop, a straight line to a pair of "
                  f"targets, a status word per axis); its stops from full speed: quick "
                  f"{bstops['quick']:.2f} m, shaped {bstops['shaped']:.2f} m, after a fault "
                  f"{bstops['fault']:.2f} m")
            if by.feedback != "never":
                n_loops, words = _margins(by, cf)
                print(f"the bridge's margins ({n_loops} loops): {words}")
        for line in limits_lines(cf, shown_limits(cf, [rd.law], lambda law: rd)):
            print(line)
    return 0


def register(sub):
    p = sub.add_parser("export", help="generate controller code for a crane file")
    p.add_argument("language", choices=["c", "st"],
                   help="target language (c: C99 with no dependency, the MPC's fixed-iteration "
                   "solver included; st: IEC 61131-3 Structured Text and PLCopen XML of "
                   "the rope-following shaper and the runtime controller)")
    p.add_argument("config", metavar="CONFIG.toml")
    p.add_argument("--out", metavar="DIR", required=True, help="output directory")
    p.add_argument("--force", action="store_true", help="replace an output directory that antisway wrote (never one holding anything else)")
    p.add_argument("--controller", choices=FEEDBACK_LAWS, default=None,
                   help="the runtime controller's feedback law, over [control] controller (as "
                   "antisway control --controller)")
    add_executor_flags(p)
    p.set_defaults(func=cmd_export)
