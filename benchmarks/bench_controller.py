"""The C runtime controller over a long simulated shift: per-sample time against the sample.

A shift of random targets in the runway (0-30 m) with random hoisting (4-18 m) and
random gusts (up to 1 kN) runs in closed loop on the nonlinear chain of the example
gantry, the controller being the generated C (hook camera, drive lag 0.2 s). Its
inputs, sample by sample, are then replayed through a C harness compiled with the same
flags, which times every call of ``antisway_ctl_step`` (CLOCK_MONOTONIC) and reports
the median, p99.9 and max against the 10 ms sample, for the file's law and for the other
law compiled and replayed on the same inputs. The shift's own record is printed too:
arrivals, the load after each stop, and the time against the rigid-body move, the planned
move of each distance, and the larger of the trolley's and the hoist's rigid-body moves.
Before the shift: each fixed-rope move against ``antisway plan``, with the file's shaper
and with the planned moves' tables (``feedforward = "plan"``), and the tender's stop from
full speed.

First each feedback law at rest through gusts of 1-6 kN (the LQR hands over to its
saturated swing damper while its rate would pass a_max; the MPC keeps the limits inside its
programme), and with a drive lag and a crane the design does not know (the box's corners,
the true lag 0 to twice the declared), with when the load is back within 50 mm. Then the hoisting
scenarios of the runtime controller's issue through the same C: a
12 m move while the rope goes 18 -> 4 m and 4 -> 18 m, at the file's hoist limits and at
the issue's (18 -> 4 m in 14.5 s), with and without the sway sensor: the end error, when
the trolley is within 1 mm for good, and the swing left against the unshaped trapezoid's
(the plain move with the same hoist, through the same plant).

    python benchmarks/bench_controller.py [cycles]      (default 200)
"""
import dataclasses
import math
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from antisway.export.compiled import build_c_controller, compile_controller, compiler, pack_inputs
from antisway.cranefile.reader import parse
from antisway.control.from_file import gust_wind, runtime_design_of
from antisway.control.drive import Drive
from antisway.control.mpc import HORIZON
from antisway.control.runtime import RUNTIME_STATUS, RuntimeController, hoist_margins
from antisway.control.runtime_simulation import run_runtime
from antisway.control.shift import rigid_move_time, run_shift
from antisway.motion import HoistMove, TrapezoidalMove, as_command
from antisway.planning.plan import plan_move

CYCLES = int(sys.argv[1]) if len(sys.argv) > 1 else 200
ROOT = Path(__file__).resolve().parents[1]

HARNESS = r"""
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "antisway_control.h"
#define REPEATS 5
int main(int argc, char **argv)
{
    FILE *f = fopen(argv[1], "rb"), *g;
    long n, i, r;
    antisway_ctl_in *in;
    double *ns, *st;
    static antisway_ctl c;
    antisway_ctl_out out;
    (void)argc;
    fseek(f, 0, SEEK_END); n = ftell(f) / (long)sizeof(antisway_ctl_in); fseek(f, 0, SEEK_SET);
    in = malloc((size_t)n * sizeof *in); ns = malloc((size_t)(n * REPEATS) * sizeof *ns);
    st = malloc((size_t)n * sizeof *st);
    if (fread(in, sizeof *in, (size_t)n, f) != (size_t)n) return 1;
    fclose(f);
    for (r = 0; r < REPEATS; r++) {  /* the same shift again: each sample's time per run */
        antisway_ctl_init(&c, atof(argv[3]), atof(argv[4]));
        for (i = 0; i < n; i++) {
            struct timespec a, b;
            clock_gettime(CLOCK_MONOTONIC, &a);
            antisway_ctl_step(&c, &in[i], &out);
            clock_gettime(CLOCK_MONOTONIC, &b);
            ns[r * n + i] = (double)(b.tv_sec - a.tv_sec) * 1e9 + (double)(b.tv_nsec - a.tv_nsec);
            st[i] = (double)out.status;
        }
    }
    g = fopen(argv[2], "wb");
    fwrite(ns, sizeof *ns, (size_t)(n * REPEATS), g);
    fwrite(st, sizeof *st, (size_t)n, g);
    fclose(g);
    return 0;
}
"""


class _Unshaped:
    """The plain trapezoid and the hoist at its limits, as set-points."""

    def __init__(self, move, hoist, dt):
        self.move, self.hoist, self.dt, self.k = as_command(move), hoist, dt, 0

    def step(self, inp):
        t = (self.k + 1) * self.dt
        self.k += 1
        return float(self.move.evaluate(np.array([t]))[1][0]), float(self.hoist.speed(t)), 0


def scenarios(cf, tmp):
    period = 2 * math.pi / float(cf.plant(18.0).natural_frequencies()[0])
    print(f"hoisting during a 12 m move (budget: the planned move 17.5 s + a period at 18 m "
          f"{period:.2f} s = {17.5 + period:.2f} s)")
    for sensor in ("none", None):
        base = runtime_design_of(cf, sensor=sensor)
        for hv, ha in ((cf.drive.hoist_speed, cf.drive.hoist_accel), (1.2, 0.4)):
            fv, fa = hoist_margins(base.modes, hv, base.rope_range)
            rd = dataclasses.replace(base, hoist_v=hv, hoist_a=ha, speed_factor=fv, accel_factor=fa)
            work = Path(tmp) / f"s{sensor}{hv}"
            work.mkdir()
            make = build_c_controller(cf, rd, work)
            for l0, l1 in ((18.0, 4.0), (4.0, 18.0)):
                K = 6000
                run = run_runtime(cf.plant(l0), make(0.0, l0), rd, K,
                                  lambda k, t, s: {"target": 12.0, "hoist_target": l1})
                raw = run_runtime(cf.plant(l0), _Unshaped(TrapezoidalMove.from_limits(12.0, cf.drive.v_max, cf.drive.a_max),
                                                          HoistMove.from_limits(l0, l1, hv, ha), rd.dt),
                                  rd, K, lambda k, t, s: {})
                off = np.flatnonzero(np.abs(run.trolley - 12.0) > 1e-3)
                t1 = run.time[off[-1] + 1] if off.size and off[-1] + 1 < K else float("nan")
                quiet = run.time >= 45.0
                left, plain = np.abs(run.load_offset[quiet]).max(), np.abs(raw.load_offset[quiet]).max()
                print(f"  {'camera' if sensor is None else 'encoders only'}, hoist {hv:g} m/s, "
                      f"{l0:g} -> {l1:g} m: end {run.trolley[-1] - 12.0:+.1e} m, within 1 mm from "
                      f"{t1:.2f} s, swing left {1e3 * left:.1f} mm (unshaped {1e3 * plain:.0f} mm, "
                      f"{100 * left / plain:.2f} %)")


def _settled_after(run, end, t_from, until=math.inf):
    """When the load is within 50 mm of ``end`` for good before ``until``, s after
    ``t_from`` (inf: not by then)."""
    n = int(np.searchsorted(run.time, until))
    off = np.flatnonzero(np.abs(run.load_position[:n] - end) > 0.05)
    if off.size and off[-1] + 1 >= n:
        return math.inf
    return float(run.time[off[-1] + 1]) - t_from if off.size else 0.0


def laws_at_a_gust(cf):
    """Each feedback law of the drive's controller (Python) at rest through a 3 s gust on the
    load: how large a swing it leaves, and when the load is back within 50 mm."""
    print("a gust at rest (rising 2 s from 2 s, gone 3 s later), rope 11 m: peak load offset "
          "/ the largest over the last 10 s of 80 s / back within 50 mm, s after the gust ends "
          "(target 20 s); the same gust from 12 s, on a controller long in operation")
    for law in ("lqr", "mpc"):
        rd = runtime_design_of(cf, law=law)
        cells = []
        for force in (1000.0, 2000.0, 2500.0, 3000.0, 4000.0, 5000.0, 6000.0):
            run = run_runtime(cf.plant(11.0), RuntimeController(rd, 5.0, 11.0), rd, 8000,
                              lambda k, t, s: {"target": 5.0, "hoist_target": 11.0},
                              wind=gust_wind(force, 2.0, 2.0, 3.0), start=5.0, seed=2)
            late = run_runtime(cf.plant(11.0), RuntimeController(rd, 5.0, 11.0), rd, 8000,
                               lambda k, t, s: {"target": 5.0, "hoist_target": 11.0},
                               wind=gust_wind(force, 12.0, 2.0, 3.0), start=5.0, seed=2)
            cells.append(f"{force / 1000:g} kN {np.abs(run.load_offset).max():.2f} / "
                         f"{np.abs(run.load_offset[-1000:]).max():.3f} m / "
                         f"{_settled_after(run, 5.0, 7.0):.1f} s (from 12 s: "
                         f"{_settled_after(late, 5.0, 17.0):.1f} s)")
        print(f"  {law.upper()}: " + "; ".join(cells))


def laws_on_an_unknown_drive(cf):
    """Each law with a true drive lag of 0, the declared 0.2 s and twice that, at the box's
    rope and payload corners: a gust at rest, then a 12 m move; the largest load offset
    over the last 10 s of 100 s, and when the load is back within 50 mm after the gust."""
    print("a drive and a crane the design does not know (declared lag 0.2 s; a gust, then "
          "12 m from 30 s): largest load offset over the last 10 s of 100 s / back within "
          "50 mm, s after the gust ends (target 20 s; inf: not before the move), worst of the "
          "box's 5 points")
    box = ((1.0, 1.0), (0.9, 0.9), (1.1, 1.1), (0.9, 1.1), (1.1, 0.9))
    for law in ("lqr", "mpc"):
        rd = runtime_design_of(cf, law=law)
        for force in (1500.0, 3000.0, 6000.0):
            cells = []
            for lag in (0.0, 0.2, 0.4):
                worst, off, settle = 0.0, 0.0, 0.0
                for rope, payload in box:
                    run = run_runtime(cf.plant(11.0).scaled(rope, payload),
                                      RuntimeController(rd, 5.0, 11.0), rd, 10000,
                                      lambda k, t, s: {"target": 5.0 if t < 30 else 17.0,
                                                       "hoist_target": 11.0},
                                      wind=gust_wind(force, 2.0, 2.0, 3.0),
                                      drive=Drive(cf.drive.v_max, cf.drive.a_max, lag), start=5.0, seed=2)
                    worst = max(worst, float(np.abs(run.load_offset[-1000:]).max()))
                    off = max(off, abs(float(run.trolley[-1]) - 17.0))
                    settle = max(settle, _settled_after(run, 5.0, 7.0, until=30.0))
                cells.append(f"lag {lag:g} s: {worst:.3f} m, {settle:.1f} s (trolley off by {off:.3f} m)")
            print(f"  {law.upper()}, {force / 1000:g} kN: " + "; ".join(cells))


def fixed_rope_moves_against_the_plan(cf, rd, planned, ropes=None, start=2.0):
    """Each fixed-rope move of the drive's controller against ``antisway plan``'s move of the
    same distance at the same rope (0.1 deg over the box): when the trolley is within 1 mm
    for good and the load within +-50 mm, with the file's shaper and with the planned
    moves' tables (``feedforward = "plan"``, ``planned``), and when the tables' set-points
    end. ``ropes`` (default): the table ropes of the first, a middle and the last cell,
    halfway (geometrically) along each, and the range's top."""
    pt = planned.plan
    if ropes is None:
        e = pt.edges
        ropes = sorted({float(r) for i in (0, e.size // 2 - 1, e.size - 2)
                        for r in (e[i], math.sqrt(e[i] * e[i + 1]))} | {float(e[-1])})
    print(f"fixed-rope moves from {start:g} m, the drive's controller against antisway plan (0.1 deg "
          f"over the box); the planned moves' tables: {pt.ropes.size} ropes, {pt.nbytes / 1024:.0f} "
          f"KiB in C (target < 256 KiB)")
    spread = (cf.design.rope_uncertainty, cf.design.payload_uncertainty)
    gaps = {"shaper": [], "plan": [], "sent": []}
    for rope in ropes:
        for d in (2.0, 5.0, 10.0, 20.0):
            plan = plan_move(cf.plant(rope), d, cf.drive.v_max, cf.drive.a_max, sample_time=rd.dt,
                             spread=spread, **cf.plan_options()).duration
            K = int((plan + 40.0) / rd.dt)
            done = {}
            for name, design in (("shaper", rd), ("plan", planned)):
                run = run_runtime(cf.plant(rope), RuntimeController(design, start, rope), design, K,
                                  lambda k, t, s, d=d: {"target": start + d, "hoist_target": rope},
                                  seed=3, start=start)
                off = (np.abs(run.trolley - start - d) > 1e-3) | (np.abs(run.load_position - start - d) > 0.05)
                done[name] = float(run.time[np.flatnonzero(off)[-1] + 1])
                gaps[name].append(done[name] - plan)
                sent = float(run.time[np.flatnonzero(run.command)[-1] + 1])  # the last set-point that moved
            gaps["sent"].append(sent - plan)
            print(f"  rope {rope:4.1f} m, {d:5.1f} m: plan {plan:6.2f} s; shaper {done['shaper']:6.2f} s "
                  f"(+{done['shaper'] - plan:.2f}); planned tables {done['plan']:6.2f} s "
                  f"(+{done['plan'] - plan:.2f}; target within 0.2 s), their set-points end at "
                  f"{sent:6.2f} s (the rest is the drive's lag)")
    print(f"  worst gap: shaper +{max(gaps['shaper']):.2f} s, planned tables +{max(gaps['plan']):.2f} s "
          f"(median +{np.median(gaps['plan']):.2f} s); the tables' set-points end at worst "
          f"+{max(gaps['sent']):.2f} s (median +{np.median(gaps['sent']):.2f} s, "
          f"{sum(g <= 0.2 + 1e-9 for g in gaps['sent'])} of {len(gaps['sent'])} within 0.2 s)")


def _timed_in_c(folder, packed, n, start):
    """Replay ``packed`` inputs through the controller generated in ``folder``, timing each
    call: (times us (5 passes, n samples), status words (n,))."""
    folder = Path(folder)
    (folder / "inputs.bin").write_bytes(packed)
    (folder / "harness.c").write_text(HARNESS)
    exe = folder / "harness"
    # _POSIX_C_SOURCE for clock_gettime under -std=c99; the controller's own flags
    compile_controller(compiler(), folder, exe, [folder / "harness.c"],
                       flags=["-D_POSIX_C_SOURCE=199309L"])
    subprocess.run([str(exe), str(folder / "inputs.bin"), str(folder / "ns.bin"),
                    repr(start[0]), repr(start[1])], check=True)
    got = np.frombuffer((folder / "ns.bin").read_bytes(), dtype=np.float64)
    return got[:5 * n].reshape(5, -1) / 1e3, got[5 * n:].astype(np.int64)


def tender_stop(cf, rd, rope=10.0):
    """The tender's stop: the rated load on a 10 m rope, a stop from full speed; the load
    within +-50 mm (of the trolley at rest) in under 5 s? Then the trolley sent back to
    where the stop began."""
    print(f"the tender's stop: {rope:g} m rope, the rated load, a stop from full speed "
          f"({cf.drive.v_max:g} m/s) held until the load settles, then a return to where it began:")
    stops = rd.stop_distances(cf.drive.a_max)
    for kind, name in ((2, "quick"), (1, "shaped")):
        state = {"onset": None, "rest": None, "x0": None}

        def commands(k, t, s):
            out = {"target": 29.0, "hoist_target": rope}
            if t >= 16.0 and state["rest"] is None:
                out["stop"] = kind
            elif state["rest"] is not None:
                out["target"] = state["x0"]  # back to where the stop began
            return out

        def on_sample(k, s):
            t = k * rd.dt
            if t >= 16.0 and state["x0"] is None:
                state["x0"] = s["trolley"]
            return False

        run = run_runtime(cf.plant(rope), RuntimeController(rd, 0.0, rope), rd, 9000, commands,
                          on_sample=on_sample, seed=2)
        k0 = int(16.0 / rd.dt)
        # at rest: the set-point zero for good after the onset (the stop still held)
        moving = np.abs(run.command[k0:]) > 0.0
        k_rest = k0 + (np.flatnonzero(moving)[0] + np.argmin(moving[np.flatnonzero(moving)[0]:]))
        held = slice(k_rest, k_rest + int(20.0 / rd.dt))
        off = np.abs(run.load_offset[held]) > 0.05
        settle = float(np.flatnonzero(off)[-1] + 1) * rd.dt if off.any() else 0.0
        travel = run.trolley[k_rest] - run.trolley[k0]
        print(f"  {name:6} stop: {travel:.2f} m from the onset (bound {stops[name]:.2f} m), at rest "
              f"{(k_rest - k0) * rd.dt:.2f} s after it; the load within +-50 mm of the trolley "
              + (f"{settle:.2f} s after the trolley stopped" if settle < 20.0 else "not within 20 s")
              + f" ({'met' if settle < 5.0 else 'missed'}: under 5 s); largest swing at rest "
              f"{np.abs(run.load_offset[held]).max() * 1e3:.0f} mm; the trolley at most "
              f"{np.abs(run.trolley[k0:] - run.trolley[k0]).max():.2f} m from the onset while "
              f"held (bound {stops['hold' if kind == 2 else name]:.2f} m)")


def main():
    if compiler() is None:
        print("no C compiler on PATH")
        return 1
    cf = parse((ROOT / "examples" / "gantry-hoisting.toml").read_text())
    rd = runtime_design_of(cf)
    dt = rd.dt
    start = (0.0, 11.0)
    laws_at_a_gust(cf)
    laws_on_an_unknown_drive(cf)
    planned_cf = parse((ROOT / "examples" / "gantry-hoisting.toml").read_text().replace(
        'feedforward = "shaper"', 'feedforward = "plan"'))
    planned = runtime_design_of(planned_cf, design=rd.design)
    fixed_rope_moves_against_the_plan(cf, rd, planned)
    tender_stop(cf, rd)
    with tempfile.TemporaryDirectory() as tmp:
        scenarios(cf, tmp)
        make = build_c_controller(cf, rd, tmp)
        inputs = []
        res = run_shift(cf.plant, make, rd, CYCLES, seed=7, start=start, gust_n=1000.0,
                        inputs=inputs)
        packed = pack_inputs(inputs)
        runs, status = _timed_in_c(tmp, packed, len(inputs), start)
        # the other law, compiled and timed on the same inputs (its own answers to them)
        other = "lqr" if rd.law == "mpc" else "mpc"
        other_dir = Path(tmp) / other
        other_dir.mkdir()
        build_c_controller(cf, runtime_design_of(cf, law=other), str(other_dir))
        other_runs, _ = _timed_in_c(other_dir, packed, len(inputs), start)
    us = runs[0]
    own = runs.min(axis=0)  # what each sample costs itself, the machine's interruptions left out
    limit_us = dt * 1e6
    print(f"shift: {CYCLES} targets, {res.samples} samples ({res.samples * dt / 3600:.2f} h of crane time)")
    print(f"per-sample time of antisway_ctl_step, one pass: median {np.median(us):.2f} us, "
          f"p99.9 {np.percentile(us, 99.9):.2f} us, max {us.max():.2f} us; "
          f"max / sample time = {us.max() / limit_us:.4f} (target <= 0.10)")
    print(f"each sample's least time over 5 passes (its own cost): median {np.median(own):.2f} us, "
          f"p99.9 {np.percentile(own, 99.9):.2f} us, max {own.max():.2f} us "
          f"= {own.max() / limit_us:.4f} of the sample; the one-pass max over all 5 passes "
          f"{runs.max():.0f} us")
    acting = (status & RUNTIME_STATUS["acting"]) != 0
    if rd.law == "mpc":
        # the samples that solve a programme: the regulator's first and every replan-th after
        start_k = np.flatnonzero(acting & ~np.concatenate([[False], acting[:-1]]))
        solving = np.zeros(acting.size, bool)
        for k0 in start_k:
            k1 = k0 + np.argmax(~acting[k0:]) if (~acting[k0:]).any() else acting.size
            solving[k0:k1:HORIZON["replan"]] = True
        solve_us = own[solving]
        fallback = int(((status & RUNTIME_STATUS["mpc_fallback"]) != 0).sum())
        if solve_us.size:
            print(f"MPC in C (150 ADMM iterations, {rd.design.ropes.size} programmes): "
                  f"{solve_us.size} samples solved one; their time median {np.median(solve_us):.0f} us, "
                  f"max {solve_us.max():.0f} us = {solve_us.max() / limit_us:.3f} of the sample "
                  f"(target 1 ms: {'met' if solve_us.max() <= 1000 else 'missed'}); "
                  f"fallbacks to the LQR {fallback}")
        else:
            print("MPC in C: the regulator never acted in this shift")
    other_own = other_runs.min(axis=0)
    print(f"the {other.upper()} in C on the same inputs: each sample's least time over 5 passes: "
          f"median {np.median(other_own):.2f} us, p99.9 {np.percentile(other_own, 99.9):.2f} us, "
          f"max {other_own.max():.2f} us = {other_own.max() / limit_us:.4f} of the sample")
    ok = np.abs(res.arrival_error) <= 1e-3
    print(f"arrivals within 1 mm: {int(ok.sum())} / {CYCLES} (worst {np.nanmax(np.abs(res.arrival_error)) * 1e3:.3f} mm)")
    settled = np.isfinite(res.settle_time)
    print(f"load within +-50 mm after the stop: {int(settled.sum())} / {CYCLES}; "
          f"largest load offset after arrival {res.load_error.max():.3f} m (median {np.median(res.load_error):.3f})")
    print(f"peak set-point {res.peak_speed:.4f} m/s (v_max {rd.design.drive.v_max:g}), peak step "
          f"{res.peak_step / dt:.4f} m/s^2 (a_max {rd.design.drive.a_max:g})")
    # the planned move of each distance, interpolated from plans at a few distances (nominal rope)
    dists = np.array([2.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0])
    opts = cf.plan_options()
    durations = np.array([plan_move(cf.plant(), float(d), cf.drive.v_max, cf.drive.a_max, sample_time=dt,
                                    spread=(cf.design.rope_uncertainty, cf.design.payload_uncertainty),
                                    **opts).duration for d in dists])
    prev = np.concatenate([[start[0]], res.targets[:-1]])
    planned = np.interp(np.abs(res.targets - prev), np.concatenate([[0.0], dists]),
                        np.concatenate([[0.0], durations]))
    total = float(np.nansum(res.arrival_time))
    print(f"total time to arrival {total:.0f} s; rigid-body moves {res.rigid_time.sum():.0f} s "
          f"(ratio {total / res.rigid_time.sum():.3f}; target <= 1.35); planned moves (0.1 deg "
          f"over the box, nominal rope) {planned.sum():.0f} s (ratio {total / planned.sum():.3f})")
    # every cycle of this shift hoists: the hoist's own rigid move bounds a cycle from below too
    prev_rope = np.concatenate([[start[1]], res.ropes[:-1]])
    hoist_rigid = np.array([rigid_move_time(r1 - r0, rd.hoist_v, rd.hoist_a)
                            for r0, r1 in zip(prev_rope, res.ropes)])
    floor = np.maximum(res.rigid_time, hoist_rigid)
    print(f"cycles whose rope changes: {int(np.sum(np.abs(res.ropes - prev_rope) > 1e-9))} / "
          f"{CYCLES}; the larger of the trolley's and the hoist's rigid-body moves "
          f"{floor.sum():.0f} s (ratio {total / floor.sum():.3f})")
    # a shaped move lasts its rigid move and the shaper's length: at each cycle's end rope,
    # the cascade's last impulse (every mode's last phase over its frequency there)
    length = np.array([float(np.sum(rd.modes.phases[:, -1] / np.array(rd.modes.omega_at(r))))
                       for r in res.ropes])
    shaped = res.rigid_time + length
    print(f"the shaper's length at each cycle's end rope, summed: {length.sum():.0f} s; rigid-body "
          f"moves so shaped {shaped.sum():.0f} s = {shaped.sum() / res.rigid_time.sum():.3f} times "
          f"the rigid ones (ratio of the shift to them {total / shaped.sum():.3f})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
