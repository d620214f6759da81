"""The planner on the command line: ``antisway plan CONFIG.toml``."""
from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np

from ..cranefile.reader import MAX_OPEN_LOOP_SAMPLES, load
from ..control.from_file import through_drive
from ..files import check_target, transactional_dir, write_csv, write_json
from ..motion import HoistMove
from ..planning.plan import corrected_lengths, matched_vtol, plan_move, shaped_moves, tradeoff
from ..plotting import save, tradeoff_figure
from ..progress import progress_bar
from ._common import UsageError

__all__ = ["cmd_plan", "register"]


def _hoist(args, cf, crane):
    if args.hoist_to is None:
        return None
    if cf.drive.hoist_speed is None or cf.drive.hoist_accel is None:
        raise UsageError("antisway plan: --hoist-to needs drive.hoist_speed and drive.hoist_accel "
                         "in the crane file")
    end = cf.rope_in_range(args.hoist_to, "--hoist-to")
    return HoistMove.from_limits(float(crane.rope_length), end, cf.drive.hoist_speed, cf.drive.hoist_accel)


def cmd_plan(args) -> int:
    cf = load(args.config)
    crane = cf.plant(cf.rope_in_range(args.rope, "--rope"))
    # the plan's only simulation is its open-loop check through the drive
    distance = cf.target_in_runway(args.distance, "--distance", limit=MAX_OPEN_LOOP_SAMPLES)
    hoist = _hoist(args, cf, crane)
    # while hoisting the rope length follows the hoist: only the payload spread applies
    spread = (0.0 if hoist else cf.design.rope_uncertainty, cf.design.payload_uncertainty)
    opts = cf.plan_options(hoisting=hoist is not None)
    got = _planned(args, cf, crane, distance, hoist, spread, opts)
    p, free, rows, vtol, lag = got.move, got.free, got.rows, got.vtol, got.lag
    if args.out:
        _write(args, cf, crane, distance, spread, opts, p, rows, vtol)
    if args.json:
        rep = p.to_dict()
        rep["unbounded_duration_s"] = None if free is None else free.duration
        rep["unbounded_peak_swing_deg"] = None if free is None else float(np.degrees(free.peak_swing))
        rep["shaped_moves"] = rows
        rep["through_drive"] = lag
        print(json.dumps(rep))
        return 0
    _print_move(args, cf, crane, distance, hoist, spread, opts, p, free)
    _print_checks(cf, p, rows, vtol, lag)
    if args.out:
        print(f"written to {args.out}/")
    return 0


@dataclass(frozen=True, eq=False)
class _Planned:
    """What ``antisway plan`` computes: the move, the move without the swing bound (or
    None), the shaped moves and their matched tolerance, and the check through the drive."""

    move: object
    free: object
    rows: list
    vtol: float | None
    lag: dict | None


def _planned(args, cf, crane, distance, hoist, spread, opts) -> _Planned:
    """The plan and what it is compared with, under one progress bar."""
    compare = not (args.no_compare or hoist)  # shaped moves are compared on a fixed rope
    drive_check = cf.drive.lag > 0 and hoist is None
    bounded = opts["max_swing"] is not None
    steps = 1 + bounded + compare + drive_check
    parts = ["programmes, nonlinear check"] + ["the move without the swing bound"] * bounded + \
        ["shaped moves"] * compare + ["drive check"] * drive_check
    with progress_bar(f"plan ({'; '.join(parts)})", steps, args.quiet or args.json) as bar:
        p = plan_move(crane, distance, cf.drive.v_max, cf.drive.a_max, sample_time=cf.controller.sample_time,
                      spread=spread, hoist=hoist, **opts)
        free = plan_move(crane, distance, cf.drive.v_max, cf.drive.a_max, sample_time=cf.controller.sample_time,
                         spread=spread, hoist=hoist, **{**opts, "max_swing": None}) \
            if bounded else None
        bar(1 + bounded)
        vtol = matched_vtol(crane, distance, cf.drive.v_max, cf.drive.a_max, opts["tolerance"]) \
            if compare else None
        rows = shaped_moves(crane, distance, cf.drive.v_max, cf.drive.a_max, spread, vtol,
                            jerk_max=opts["jerk_max"], correction=opts["correction"]) \
            if compare else []
        bar(1 + bounded + compare)
        lag = through_drive(cf, crane, p.command, spread, exact=False) if drive_check else None
        bar(steps)
    return _Planned(p, free, rows, vtol, lag)


def _print_move(args, cf, crane, distance, hoist, spread, opts, p, free):
    """The move in words: the box, the hoist or the correction, the time and the swing."""
    print(f"{cf.crane.name or args.config}: {distance:g} m at {cf.drive.v_max:g} m/s, {cf.drive.a_max:g} m/s^2; box "
          f"rope +-{100 * spread[0]:g} %, payload +-{100 * spread[1]:g} %")
    if hoist is not None:
        print(f"hoist: rope {hoist.start_length:g} -> {hoist.end_length:g} m in "
              f"{hoist.move_time:.3f} s during the move")
        if cf.correction.factors is not None or (cf.plan is not None and (cf.plan.mass_spread or
                                                               cf.plan.zeta_max)):
            print("while hoisting the plan is made on the model: the file's correction, "
                  "plan.mass_spread and plan.zeta_max are not applied")
    elif opts["correction"] is not None:
        lengths = corrected_lengths(crane, opts["correction"])
        print(f"box from the model to the corrected crane (frequencies x "
              f"{', '.join(f'{c:g}' for c in opts['correction'])}: rope x {lengths[0]:.4f}, "
              f"payload x {lengths[1]:.4f})")
    shorter = ("no move one block shorter meets the tolerance" if p.shorter_infeasible else
               "a move one block shorter was not ruled out")
    print(f"planned move: {p.duration:.3f} s ({100 * (p.duration / p.rigid_body_time - 1):+.1f} % "
          f"over the rigid-body minimum {p.rigid_body_time:.3f} s; blocks of {p.block_time:g} s "
          f"of constant acceleration; {shorter})")
    if free is not None:
        print(f"swing during the move held within {np.degrees(p.max_swing):g} deg (plan.max_swing_deg): "
              f"its peak {np.degrees(p.peak_swing):.3f} deg on the nominal crane, where the move "
              f"without the bound swings {np.degrees(free.peak_swing):.3f} deg in "
              f"{free.duration:.3f} s: the bound costs {p.duration - free.duration:+.3f} s")
    else:
        print(f"swing during the move: peak {np.degrees(p.peak_swing):.3f} deg on the nominal crane "
              f"(plan.max_swing_deg bounds it)")
    if p.jerk_max is not None:
        print(f"jerk limited to {p.jerk_max:g} m/s^3 at every instant (acceleration linear between "
              f"the blocks' edges; the rigid-body minimum is the fastest S-curve)")


def _print_checks(cf, p, rows, vtol, lag):
    """The checks in words: the nonlinear residual, the chain's programmes, the drive and
    the shaped moves."""
    print(f"worst nonlinear residual over {p.residuals.size} cranes of the box (its grid of "
          f"corners, edge midpoints and centre, and interior points): "
          f"{np.degrees(p.worst_residual):.4f} deg (tolerance {np.degrees(p.tolerance):g} deg)")
    for it in p.chain_iterations:
        print("the linear model's plan failed on the chain; linear programmes on the chain: "
              + " > ".join(f"{np.degrees(r):.4f}" for r in it) + " deg")
    if lag is not None:
        print(f"through the drive (set-points every {cf.controller.sample_time:g} s, speed-loop lag "
              f"{lag['lag_s']:g} s): worst residual {lag['residual_deg']:.4f} deg over the nominal and the box "
              f"corners (the nonlinear check above has the exact acceleration), " +
              ("the trolley not within 1 mm of the target by the window's end"
               if lag["arrival_delay_s"] is None else
               f"the trolley within 1 mm of the target {abs(lag['arrival_delay_s']):.2f} s "
               f"{'after' if lag['arrival_delay_s'] >= 0 else 'before'} the plan's end"))
    if rows:
        print(f"shaped moves (EI and robust designed for vtol = {100 * vtol:.2f} % of the unshaped "
              f"residual, the same {np.degrees(p.tolerance):g} deg):")
        print(f"{'shaper':<17} {'profile':<10} {'':<10} {'move time (s)':>13} "
              f"{'worst residual (deg)':>21} {'peak jerk (m/s^3)':>18}")
        for r in rows:
            jerk = "steps" if r["peak_jerk_m_s3"] is None else f"{r['peak_jerk_m_s3']:.3f}"
            print(f"{r['shaper']:<17} {r['profile']:<10} {r['how']:<10} {r['move_time_s']:>13.3f} "
                  f"{r['worst_residual_deg']:>21.4f} {jerk:>18}")


def _write(args, cf, crane, distance, spread, opts, p, rows, vtol):
    check_target(args.out, args.force)
    trade = [] if vtol is None else tradeoff(
        crane, distance, cf.drive.v_max, cf.drive.a_max, sample_time=cf.controller.sample_time, vtol=vtol,
        design_spread=max(spread), **opts)
    with transactional_dir(args.out, args.force) as tmp:
        write_csv(tmp / "plan.csv", [{"time_s": t, "accel_m_s2": a, "velocity_m_s": v,
                                      "position_m": x}
                                     for t, a, v, x in zip(p.time, p.accel, p.velocity, p.position)])
        summary = {k: v for k, v in p.to_dict().items()
                   if k not in ("time_s", "accel", "velocity", "position")}
        write_json(tmp / "plan.json", {**summary, "shaped_moves": rows, "tradeoff": trade})
        if rows:
            write_csv(tmp / "shaped_moves.csv", rows)
        if trade:
            write_csv(tmp / "tradeoff.csv", trade)
            save(tradeoff_figure(trade, float(np.degrees(p.tolerance)), p.rigid_body_time),
                 tmp / "tradeoff.png")


def register(sub):
    p = sub.add_parser("plan", help="the fastest sway-free move of a crane file within its limits")
    p.add_argument("config", metavar="CONFIG.toml")
    p.add_argument("--rope", type=float, default=None, help="rope length in m (default nominal)")
    p.add_argument("--distance", type=float, default=None, help="travel in m (default drive.travel)")
    p.add_argument("--hoist-to", type=float, default=None, metavar="L",
                   help="hoist to L m during the move, at drive.hoist_speed and hoist_accel")
    p.add_argument("--out", metavar="DIR", help="write the plan (CSV, JSON), the shaped moves and "
                                                "the trade-off figure here")
    p.add_argument("--force", action="store_true", help="replace an output directory that antisway wrote (never one holding anything else)")
    p.add_argument("--json", action="store_true",
                   help="print the plan as JSON: arrays time_s, accel, velocity, position")
    p.add_argument("--no-compare", action="store_true", help="skip the table of shaped moves")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_plan)
