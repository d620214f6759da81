"""``antisway control CONFIG --target X,Y``: both travel axes on the spatial chain."""
from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np

from ..control.from_file import gust_wind, two_axis_design_of
from ..control.profile import Profile
from ..control.runtime import RUNTIME_STATUS
from ..control.two_axes import TwoAxisController, TwoAxisDesign, line_limits
from ..control.two_axes_simulation import run_two_axes
from ..control.closed_loop import MAX_RUN_TIME
from ..files import transactional_dir, write_csv, write_json
from ..progress import progress_bar
from ._common import UsageError

__all__ = ["cmd_two_axes"]

#: How close an axis must come to its target to have arrived, m.
ARRIVE = 1e-3


def _move_estimate(d: TwoAxisDesign, targets, rope, hoist_to) -> float:
    """When both axes' shaped moves end at the latest, s (the straight line's rigid profile
    at the limits in force, slowed while hoisting, and the shaper's longest length)."""
    x, y = d.trolley, d.bridge
    lx, ly = line_limits(targets[0], targets[1], (x.design.drive.v_max, x.design.drive.a_max),
                         (y.design.drive.v_max, y.design.drive.a_max),
                         (x.v_floor, x.a_floor), (y.v_floor, y.a_floor))
    fv, fa = (x.speed_factor, x.accel_factor) if hoist_to < rope else (1.0, 1.0)
    move = max(Profile(0.0, 0.0, 0.0, t, v / fv, a / fa).t_end if t else 0.0
               for t, (v, a) in zip(targets, (lx, ly)))
    if hoist_to != rope:
        move = max(move, Profile(0.0, rope, 0.0, hoist_to, x.hoist_v, x.hoist_a).t_end)
    return move + (max(x.settle_samples, y.settle_samples) + 1) * x.dt


def cmd_two_axes(args, cf, targets, gust) -> int:
    """Run both axes to ``targets`` (x, y) m from (0, 0), print or write the figures."""
    for flag, given in (("--box", args.box), ("--plot", args.plot)):
        if given:
            raise UsageError(f"antisway control: {flag} is for one axis; with --target X,Y use "
                             "--out for the trajectory")
    d = two_axis_design_of(cf, args.sensor, law=args.controller)
    mode = args.mode or (cf.control.mode if cf.control else "both")
    if mode == "feedforward":
        d = TwoAxisDesign(replace(d.trolley, feedback="never"), replace(d.bridge, feedback="never"))
    lo, hi = d.bridge.runway
    if not (math.isfinite(targets[1]) and lo <= targets[1] <= hi):
        raise ValueError(f"--target's Y must lie on the bridge's runway [{lo:g}, {hi:g}] m "
                         f"([control] bridge_runway_min/max, default 0 to [drive] travel_y) "
                         f"(got {targets[1]!r})")
    rope = cf.rope_in_range(args.rope, "--rope")
    hoist_to = rope if args.hoist_to is None else cf.rope_in_range(args.hoist_to, "--hoist-to")
    if hoist_to != rope and (cf.drive.hoist_speed is None or cf.drive.hoist_accel is None):
        raise ValueError("--hoist-to needs drive.hoist_speed and drive.hoist_accel in the crane file")
    wind = None if gust is None else gust_wind(*gust)
    t_end = _run_end(args, d, targets, rope, hoist_to, wind)
    K = int(math.ceil(t_end / d.dt - 1e-9)) + 1
    controller = TwoAxisController(d, 0.0, 0.0, rope)

    def commands(k, t):
        return {"target_x": targets[0], "target_y": targets[1], "hoist_target": hoist_to}
    with progress_bar("control, two axes (samples)", K, args.quiet or args.json) as bar:
        def ticking(k, t):
            if k % 100 == 0 or k == K - 1:
                bar(k + 1)
            return commands(k, t)
        run = run_two_axes(cf.plant(rope), controller, d, K, ticking, wind=wind, seed=args.seed)
    report = {"targets_m": list(targets), "controller": d.trolley.law if d.trolley.acts else "none",
              "regulate": d.trolley.regulate, "t_end_s": t_end,
              "axes": [_axis_report(run, d, i, targets[i]) for i in range(2)]}
    if args.out:
        with transactional_dir(args.out, args.force) as tmp:
            rows = [{"time_s": float(t), "trolley_m": float(run.position[0, k]),
                     "bridge_m": float(run.position[1, k]), "rope_m": float(run.rope[k]),
                     "load_x_m": float(run.load_position[0, k]),
                     "load_y_m": float(run.load_position[1, k]),
                     "trolley_command_m_s": float(run.command[0, k]),
                     "bridge_command_m_s": float(run.command[1, k]),
                     "hoist_command_m_s": float(run.hoist_command[k]),
                     "trolley_status": int(run.status[0, k]), "bridge_status": int(run.status[1, k])}
                    for k, t in enumerate(run.time)]
            write_csv(tmp / "trajectory.csv", rows)
            write_json(tmp / "control.json", report)
    if args.json:
        print(json.dumps(report))
        return 0
    print(f"{cf.crane.name or args.config}: the drive's controller on both axes to ({targets[0]:g}, "
          f"{targets[1]:g}) m along a straight line, on the spatial chain; "
          f"{report['controller'].upper() if report['controller'] != 'none' else 'no'} feedback")
    for a in report["axes"]:
        when = "not within the run" if a["arrival_s"] is None else f"{a['arrival_s']:.2f} s"
        print(f"  {a['axis']}: within 1 mm of {a['target_m']:g} m from {when} (error "
              f"{1000 * a['error_m']:.3f} mm); the load within {1000 * a['load_error_m']:.1f} mm "
              f"over the last 5 s; peaks {a['peak_speed_m_s']:.3f} m/s, {a['peak_accel_m_s2']:.3f} "
              f"m/s^2 (limits {a['v_max_m_s']:g}, {a['a_max_m_s2']:g}: "
              f"{'held' if a['limits_held'] else 'NOT held'})")
    if args.out:
        print(f"trajectory: {args.out}/trajectory.csv")
    return 0


def _run_end(args, d, targets, rope, hoist_to, wind) -> float:
    """How long the run lasts, s: ``--t-end``, by default 15 s after the move and the gust;
    refused where the drive's limits make the move itself too long."""
    move = _move_estimate(d, targets, rope, hoist_to)
    gust_end = float(wind.breakpoints[-1]) if wind is not None else 0.0
    if move > MAX_RUN_TIME:  # the limits, not --t-end, make the run too long
        raise ValueError(f"the move to ({targets[0]:g}, {targets[1]:g}) m takes {move:.4g} s at the "
                         f"drive's limits in force (trolley {d.trolley.design.drive.v_max:g} m/s, "
                         f"bridge {d.bridge.design.drive.v_max:g} m/s: [drive] v_max, v_max_y), "
                         f"past the longest run of {MAX_RUN_TIME:g} s: raise the limits or "
                         "shorten the move")
    t_end = max(move, gust_end) + 15.0 if args.t_end is None else float(args.t_end)
    if not (math.isfinite(t_end) and move <= t_end <= MAX_RUN_TIME):
        raise ValueError(f"--t-end must lie in [{move:.3f}, {MAX_RUN_TIME:g}] s (the move's end "
                         f"to the longest run) (got {t_end!r})")
    return t_end


def _axis_report(run, d, i, target) -> dict:
    """One axis's arrival, errors, peaks against its drive's limits and time acting."""
    name, rd = (("trolley", d.trolley), ("bridge", d.bridge))[i]
    dt = d.dt
    tail = run.time >= run.time[-1] - 5.0
    off = np.abs(run.position[i] - target) > ARRIVE
    arrival = float(run.time[np.flatnonzero(off)[-1] + 1]) if off.any() and not off[-1] else (
        0.0 if not off.any() else None)
    c = np.concatenate([[0.0], run.command[i]])
    drive = rd.design.drive
    return {"axis": name, "target_m": target,
            "error_m": float(run.position[i, -1] - target),
            "arrival_s": arrival,
            "load_error_m": float(np.abs(run.load_position[i, tail] - target).max()),
            "peak_speed_m_s": float(np.abs(c).max()),
            "peak_accel_m_s2": float(np.abs(np.diff(c)).max() / dt),
            "v_max_m_s": drive.v_max, "a_max_m_s2": drive.a_max,
            "limits_held": bool(np.abs(c).max() <= drive.v_max * (1 + 1e-12)
                                and np.abs(np.diff(c)).max() <= drive.a_max * dt * (1 + 1e-9)),
            "acted_s": float(((run.status[i] & RUNTIME_STATUS["acting"]) != 0).sum() * dt)}
