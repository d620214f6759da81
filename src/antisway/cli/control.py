"""The drive's controller simulated on the command line: ``antisway control CONFIG.toml``.

It runs :class:`~antisway.control.runtime.RuntimeController`, the controller that
``antisway export c`` generates, on the nonlinear chain with the file's sensors and drive.
"""
from __future__ import annotations

import json

import numpy as np

from ..cranefile.reader import load
from ..constants import FEEDBACK_LAWS, SWAY_SENSOR_KINDS
from ..control.drive_scenario import drive_scenario, run_drive_scenario
from ..control.from_file import feedforward_words
from ..control.scores import SETTLE_TOLERANCE
from ..files import check_target, transactional_dir, write_csv, write_json
from ..plotting import closed_loop_figure, save
from .._validate import count
from ..progress import progress_bar
from ._common import UsageError, add_executor_flags
from .planned_tables import planned_tables
from .control_two_axes import cmd_two_axes

__all__ = ["cmd_control", "register"]

#: Reported figures of merit, in order.
FIELDS = ("settling_time_s", "cycle_time_s", "load_error_m", "trolley_error_m", "peak_speed_m_s",
          "peak_accel_m_s2", "residual_deg", "arrival_s")


def _numbers(text, flag, counts, form):
    """A flag's comma-separated numbers, as many as one of ``counts``."""
    try:
        parts = [float(v) for v in text.split(",")]
    except ValueError:
        parts = []
    if len(parts) not in counts:
        raise UsageError(f"antisway control: {flag} takes {form} (got {text!r})")
    return parts


def _gust(text):
    """``--gust F,START,RISE,FALL``; None: no gust."""
    return None if text is None else tuple(_numbers(text, "--gust", (4,),
                                                    "F,START,RISE,FALL (N, s, s, s)"))


def _targets(text):
    """``--target``: ``X`` (the trolley alone) or ``X,Y`` (both axes), m; None: the file's."""
    return None if text is None else _numbers(text, "--target", (1, 2), "X or X,Y (m)")


def _finite(v):
    return None if not np.isfinite(v) else float(v)


def cmd_control(args) -> int:
    cf = load(args.config)
    count("--seed", args.seed, 0, 2**63 - 1)  # before the run's progress lines start
    targets = _targets(args.target)
    args.target = None if targets is None else targets[0]
    # the drive's controller's checks, with the flags' names
    cf.rope_in_range(args.rope, "--rope")
    cf.target_in_runway(args.target, "--target")
    if targets is not None and len(targets) == 2:
        if args.out:
            check_target(args.out, args.force)
        return cmd_two_axes(args, cf, (targets[0], targets[1]), _gust(args.gust))
    if args.hoist_to is not None:
        cf.rope_in_range(args.hoist_to, "--hoist-to")
    if args.out:
        check_target(args.out, args.force)
    sc, r, s = _run(args, cf)
    report = _report(cf, sc, r, s)
    if args.out:
        _write(args, r, report)
    if args.plot:
        labels = [f"rope x{l['rope_factor']:.2f}, payload x{l['payload_factor']:.2f}"
                  for l in report["lanes"]]
        save(closed_loop_figure(r.time, r.load_position - r.target, np.degrees(r.theta3), r.commands,
                                r.trolley_velocity, labels, SETTLE_TOLERANCE,
                                f"{cf.crane.name or args.config}: the drive's controller, "
                                f"{report['controller'].upper()} feedback"), args.plot)
    if args.json:
        print(json.dumps(report))
        return 0
    _print_report(args, cf, sc.rd, r, report)
    return 0


def _run(args, cf):
    """(scenario, run, scores) of the file's move on the drive's controller, the planned
    moves' tables made first where the file plans on the drive."""
    plan = planned_tables(cf, args, args.quiet or args.json)
    sc = drive_scenario(cf, target=args.target, rope=args.rope, hoist_to=args.hoist_to,
                        gust=_gust(args.gust), sensor=args.sensor, mode=args.mode, box=args.box,
                        t_end=args.t_end, controller=args.controller, plan=plan)
    samples = int(np.ceil(sc.t_end / cf.controller.sample_time - 1e-9)) + 1
    with progress_bar("control (plant-samples)", len(sc.plants) * samples,
                      args.quiet or args.json) as bar:
        r, s = run_drive_scenario(sc, seed=args.seed, progress=bar)
    return sc, r, s


def _report(cf, sc, r, s) -> dict:
    """What ``antisway control`` reports (its JSON): the worst lane's scores, the law and
    its engagement, the limits held, and each lane's scores."""
    lanes = [{"rope_factor": float(f), "payload_factor": float(p),
              **{k: _finite(s[k][i]) for k in FIELDS}}
             for i, (f, p) in enumerate(zip(sc.rope_error, sc.payload_factor))]
    worst = {k: (None if any(l[k] is None for l in lanes) else max(l[k] for l in lanes)) for k in FIELDS}
    limits_ok = bool(np.all(np.abs(r.commands) <= cf.drive.v_max * (1 + 1e-12))
                     and np.all(np.abs(r.trolley_velocity) <= cf.drive.v_max * (1 + 1e-12))
                     and np.all(np.abs(r.trolley_accel) <= cf.drive.a_max * (1 + 1e-12)))
    rd = sc.rd
    acting = r.has("acting")
    ff_end = float(np.nanmax(r.feedforward_end)) if np.isfinite(r.feedforward_end).any() else None
    return {**worst, "target_m": r.target,
            "mode": "feedforward" if rd.feedback == "never" else "both",
            "feedforward": feedforward_words(cf, rd),
            "controller": rd.law if rd.feedback != "never" else "none",
            "engagement": _engagement(rd),
            "regulate": rd.regulate,
            "acted_s": float(acting.sum(axis=1).max() * cf.controller.sample_time),
            "feedforward_end_s": ff_end,
            "disturbed_until_s": max(ff_end or sc.move_estimate, sc.gust_end),
            "limits_held": limits_ok,
            "sensor": "none" if rd.design.sensors.sway is None else rd.design.sensors.sway.kind,
            "lanes": lanes}


def _write(args, r, report):
    """The nominal lane's trajectory and the report, into ``--out`` all or nothing."""
    with transactional_dir(args.out, args.force) as tmp:
        rows = [{"time_s": float(t), "trolley_m": float(r.trolley[0, k]),
                 "trolley_speed_m_s": float(r.trolley_velocity[0, k]),
                 "trolley_accel_m_s2": float(r.trolley_accel[0, k]),
                 "rope_m": float(r.rope_length[0, k]),
                 "load_offset_m": float(r.load_offset[0, k]), "load_m": float(r.load_position[0, k]),
                 "theta3_deg": float(np.degrees(r.theta3[0, k])),
                 "command_m_s": float(r.commands[0, k]),
                 "hoist_command_m_s": float(r.hoist_commands[0, k]),
                 "sway_measured": float(r.measurements["sway"][0, k]),
                 "force_estimate_n": float(r.force_estimate[0, k]),
                 "status": int(r.status[0, k])} for k, t in enumerate(r.time)]
        write_csv(tmp / "trajectory.csv", rows)
        write_json(tmp / "control.json", report)


def _print_report(args, cf, rd, r, report):
    """The report in words, times from the run's start with their JSON keys."""
    worst = report

    def at(v):
        return "not within the run" if v is None else f"{v:8.2f} s"
    lanes = report["lanes"]
    plants = f"{len(lanes)} plant{'s' if len(lanes) > 1 else ''}" + (" (the box's corners)" if args.box else "")
    law = "no feedback" if report["controller"] == "none" else f"{report['controller'].upper()} feedback"
    print(f"{cf.crane.name or args.config}: the drive's controller (as export c builds it) to "
          f"{r.target:g} m, {plants}")
    held = "" if report["controller"] == "none" else \
        f", holding the {rd.regulate} on target under a steady push"
    print(f"  feedforward: {report['feedforward']}; {law}, {report['engagement']}{held}; "
          f"sway sensor {report['sensor']}")
    print("times from the run's start (t = 0), the worst plant; the JSON keys in brackets:")

    def row(what, v, key):
        return f"  {what:<36} {at(v)}  [{key}]"
    print(row("the feedforward's move ends", report["feedforward_end_s"], "feedforward_end_s"))
    print(row("the last disturbance (move, gust)", report["disturbed_until_s"], "disturbed_until_s"))
    settle = worst["settling_time_s"]
    after = "never" if settle is None else f"{settle:.2f} s"
    print(row(f"the load within +-{1000 * SETTLE_TOLERANCE:g} mm for good", worst["cycle_time_s"],
              "cycle_time_s") + f", {after} after the last disturbance [settling_time_s]")
    print(row("the trolley's last move over 1 mm", worst["arrival_s"], "arrival_s"))
    print(f"  the feedback acted for {report['acted_s']:.2f} s [acted_s]")
    print(f"over the run's last 5 s: load error {worst['load_error_m']:.3f} m [load_error_m], trolley "
          f"error {worst['trolley_error_m']:.3f} m [trolley_error_m], swing {worst['residual_deg']:.3f} "
          f"deg [residual_deg]")
    print(f"peaks: speed {worst['peak_speed_m_s']:.4f} m/s (limit {cf.drive.v_max:g}), accel "
          f"{worst['peak_accel_m_s2']:.4f} m/s^2 (limit {cf.drive.a_max:g}); limits held: "
          f"{'yes' if report['limits_held'] else 'NO'}")
    if args.out:
        print(f"trajectory: {args.out}/trajectory.csv")


def _engagement(rd) -> str:
    """When the feedback acts, in words."""
    if not rd.acts:
        return "never acting" + (" (no sway sensor)" if rd.feedback == "sensor" else "")
    return (f"acting after the move when the swing beyond the model's exceeds "
            f"{1000 * rd.act_above:g} mm, until under {1000 * rd.act_below:g} mm")


def register(sub):
    p = sub.add_parser("control", help="closed-loop sway control of a crane file, simulated")
    p.add_argument("config", metavar="CONFIG.toml")
    p.add_argument("--target", default=None, metavar="X[,Y]",
                   help="travel in m (default drive.travel); X,Y: the trolley to X and the bridge "
                        "to Y at once, on the spatial chain (needs drive.travel_y)")
    p.add_argument("--rope", type=float, default=None, help="rope length at the start, m (default nominal)")
    p.add_argument("--hoist-to", type=float, default=None, metavar="L",
                   help="hoist to L m during the move, at drive.hoist_speed and hoist_accel")
    p.add_argument("--gust", default=None, metavar="F,START,RISE,FALL",
                   help="a gust on the load: peak N, start s, rise s, fall s")
    p.add_argument("--sensor", choices=SWAY_SENSOR_KINDS + ("none",), default=None,
                   help="the sway sensor's kind (default the file's [sensor]; none: encoders only)")
    p.add_argument("--mode", choices=("both", "feedforward"), default=None,
                   help="feedforward and feedback (default [control] mode), or feedforward alone")
    p.add_argument("--controller", choices=FEEDBACK_LAWS, default=None,
                   help="the feedback law (default [control] controller, else lqr)")
    p.add_argument("--box", action="store_true", help="also the corners of the uncertainty box")
    p.add_argument("--t-end", type=float, default=None, help="length of the run, s")
    p.add_argument("--seed", type=int, default=0, help="of the sensors' noise and dropouts")
    p.add_argument("--out", metavar="DIR", help="write trajectory.csv and control.json here")
    p.add_argument("--force", action="store_true", help="replace an output directory that antisway wrote (never one holding anything else)")
    p.add_argument("--plot", metavar="F.png", help="draw the load error, swing and speeds")
    p.add_argument("--json", action="store_true", help="print the figures of merit as JSON")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    add_executor_flags(p)
    p.set_defaults(func=cmd_control)
