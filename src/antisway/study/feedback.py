"""The closed-loop study: feedforward, feedback and both on the example gantry.

``antisway study control`` runs, over the nominal crane and the corners of its
uncertainty box (rope and payload +-10 %), with the file's sensor (a hook camera, 1 cm, 10
Hz, 50 ms) and drive (0.2 s lag):

1. **The full-speed move** (12 m at 1 m/s, 0.4 m/s^2) in still air: cycle time to +-50 mm
   at the load, for the drive's controller (the one ``antisway export c`` generates: the
   file's shaper and the MPC after the move) and, by the batch closed loop, feedforward
   (the planned move over the box) alone, feedback alone (the LQR moving the trolley to
   the target), both, and both with the MPC.
2. **Gusts** of 500 N and 2 kN (2 s rise, 3 s fall) during and after the move: settling
   to +-50 mm after the gust's end, and the swing left.
3. **Sensor latency** 0-200 ms and **noise** 0-3 cm, with the 2 kN gust after the move.
4. **Drive lag** 0-0.5 s: what it costs the feedforward and the loop.
5. **Hoisting** 18 -> 4 m during the move.
6. **Both travel axes** on the spatial chain, the gantry given an 8 m bridge
   (:mod:`antisway.study.two_axes_part`): full-speed diagonals over the box, while
   hoisting, and a gust across the move; the coupling of the swing planes against each
   axis alone on the planar chain.

It writes ``index.html`` with every table and three figures (settling time against
latency; the gust response beside feedforward alone; both axes: a gust across the bridge's
move from above and the hoisting diagonal's swing), each table as CSV and all as JSON.
"""
from __future__ import annotations

import html
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np

from ..cranefile.reader import load, parse
from ..constants import CONTROL_MODES
from ..control.drive_scenario import drive_scenario, run_drive_scenario
from ..control.from_file import feedforward_of, run, scenario
from ..control.scores import SETTLE_TOLERANCE
from ..files import write_csv, write_json
from ..motion import HoistMove
from ..plotting import pyplot, save
from ..progress import progress_bar
from .two_axes_part import two_axes_cases, two_axes_figure, two_axes_table

__all__ = ["GANTRY", "StudyRow", "run_control_study"]

#: The example gantry's file, typed here for an installed package without the examples.
GANTRY = """[crane]
name = "gantry 2, rudder stock"
rope_length = { min = 4.0, max = 18.0 }
[payload]
type = "slender"
length = 3.0
mass = 2000.0
[hook]
mass = 300.0
[drive]
v_max = 1.0
a_max = 0.4
travel = 12.0
hoist_speed = 0.5
hoist_accel = 0.25
lag = 0.2
[design]
shaper = "zvd"
uncertainty = { rope = 0.1, payload = 0.1 }
[controller]
sample_time = 0.01
[plan]
tolerance_deg = 0.1
block_time = 0.1
[sensor]
kind = "offset"
point = "hook"
noise = 0.01
period = 0.1
latency = 0.05
[control]
mode = "both"
feedforward = "plan"
"""


@dataclass(frozen=True)
class StudyRow:
    """One case over the box: the worst and the nominal figures of merit."""

    part: str
    case: str
    method: str
    cycle_time_s: float | None
    settling_time_s: float | None
    worst_settling_time_s: float | None
    residual_deg: float
    load_error_m: float
    peak_accel_m_s2: float


def _worst(values):
    v = np.asarray(values, float)
    return None if np.any(np.isnan(v)) else float(v.max())


def _case(cf, part, case, method, command, **kw):
    mode, controller = {"feedforward": ("feedforward", None), "feedback": ("feedback", None),
                        "both": ("both", "lqr"), "both (MPC)": ("both", "mpc")}[method]
    sc = scenario(cf, mode=mode, controller=controller, box=True, command=command, **kw)
    r, s = run(sc)
    return _row(part, case, method, s), r


def _row(part, case, method, s):
    """A StudyRow of a case's per-lane scores (the nominal lane first)."""
    return StudyRow(part, case, method, _worst(s["cycle_time_s"]),
                    None if np.isnan(s["settling_time_s"][0]) else float(s["settling_time_s"][0]),
                    _worst(s["settling_time_s"]), float(np.max(s["residual_deg"])),
                    float(np.max(s["load_error_m"])), float(np.max(s["peak_accel_m_s2"])))


#: The row name of the drive's controller (what ``antisway export c`` generates).
DRIVE = "drive (shaper + MPC)"


def _drive_case(cf, part, case, **kw):
    """One case on the drive's controller over the box: (StudyRow, DriveRuns)."""
    sc = drive_scenario(cf, box=True, **kw)
    r, s = run_drive_scenario(sc)
    return _row(part, case, DRIVE, s), r


def _drive_file(cf):
    """The study's crane file as the drive runs it: the ``[design]`` shaper as feedforward,
    the MPC as the law."""
    ctl = replace(cf.control, feedforward="shaper", controller="mpc", plan_tolerance_deg=None,
                  stated=cf.control.stated | {"feedforward", "controller"})
    return replace(cf, control=ctl)


def run_control_study(out, quiet: bool = False, quick: bool = False) -> dict:
    """Run the study and write its report into ``out``.

    Parameters
    ----------
    out : Path
        An empty directory.
    quiet : bool
        No progress bar.
    quick : bool
        Fewer cases (two latencies, one noise and lag level, no batch MPC, the drive's
        controller on the 2 kN gust after its move only): for tests.

    Returns
    -------
    dict
        The headline numbers and the time each part took.
    """
    out = Path(out)
    example = Path(__file__).resolve().parents[3] / "examples" / "gantry-hoisting.toml"
    cf = load(example) if example.is_file() else parse(GANTRY)
    drive_cf = _drive_file(cf)
    # the study's feedforward is the planned move (to 0.2 deg: the load need only come inside
    # +-50 mm, the feedback damps the rest), whatever the example's drive runs
    cf = replace(cf, control=replace(cf.control, feedforward="plan", plan_tolerance_deg=0.2))
    nominal = cf.plant()
    plan = feedforward_of(cf, nominal, cf.drive.travel)
    end = plan.end_time
    methods, cases = _batch_cases(end, quick)
    drive_cases = _drive_cases(drive_scenario(drive_cf).move_estimate, quick)
    rows, runs, times = [], {}, {}
    with progress_bar("control study", len(cases) + len(drive_cases) + 3, quiet) as bar:
        for part, case, kw in drive_cases:
            t = time.perf_counter()
            row, r = _drive_case(drive_cf, part, case, **kw)
            times[part] = times.get(part, 0.0) + time.perf_counter() - t
            rows.append(row)
            runs[(part, case, DRIVE)] = r
            bar(1)
        for part, case, method, kw in cases:
            t = time.perf_counter()
            row, r = _case(cf, part, case, method, plan, **kw)
            times[part] = times.get(part, 0.0) + time.perf_counter() - t
            rows.append(row)
            runs[(part, case, method)] = r
            bar(1)
        t = time.perf_counter()
        hoist = HoistMove(cf.crane.rope_max, cf.crane.rope_min, move_time=end, accel_time=end / 5)
        hoist_plan = feedforward_of(cf, cf.plant(cf.crane.rope_max), cf.drive.travel, hoist)
        for method in ("feedforward", "both"):
            row, _ = _case(cf, "hoisting", f"{cf.crane.rope_max:g} -> {cf.crane.rope_min:g} m in {end:.1f} s",
                           method, hoist_plan, rope=cf.crane.rope_max, hoist=hoist)
            rows.append(row)
        times["hoisting"] = time.perf_counter() - t
        bar(2)
        t = time.perf_counter()
        axes_rows, axes_runs, axes_label = two_axes_cases(drive_cf, quick)
        times["two axes"] = time.perf_counter() - t
        bar(1)
    write_csv(out / "control.csv", rows)
    write_csv(out / "two_axes.csv", axes_rows)
    write_json(out / "control.json", {"rows": [asdict(r) for r in rows], "seconds": times,
                                      "plan_s": end,
                                      "two_axes": [asdict(r) for r in axes_rows]})
    _latency_figure(out, rows)
    _gust_figure(out, runs, methods + (DRIVE,))
    if axes_runs:
        two_axes_figure(out, axes_runs)
    (out / "index.html").write_text(_page(cf, rows, times, end, two_axes_table(axes_rows, axes_label)))
    both = [r for r in rows if r.part == "move" and r.method == "both"][0]
    gust = [r for r in rows if r.case == "2000 N after" and r.method == "both"][0]
    return {"seconds": times, "cycle_time_s": both.cycle_time_s,
            "gust_settling_s": gust.worst_settling_time_s}


def _lags(quick):
    """The true drive lags the study runs, s."""
    return (0.5,) if quick else (0.0, 0.2, 0.5)


def _batch_cases(end, quick):
    """(methods, cases) of the batch closed loop on the planned move that ends at ``end``
    s: (part, case, method, keyword arguments) each."""
    methods = CONTROL_MODES + (() if quick else ("both (MPC)",))
    latencies = (0.0, 0.2) if quick else (0.0, 0.05, 0.1, 0.15, 0.2)
    noises = (0.03,) if quick else (0.0, 0.01, 0.03)
    gust_after = (2000.0, end + 1.0, 2.0, 3.0)
    cases = ([("move", "still air", m, {}) for m in methods]
             + [("gust", f"{f:g} N {when}", m, {"gust": (f, t0, 2.0, 3.0)})
                for f in (500.0, 2000.0) for when, t0 in (("during", 0.4 * end), ("after", end + 1.0))
                for m in methods if not (quick and f == 500.0)]
             + [("latency", f"{1000 * lat:g} ms", m, {"gust": gust_after, "latency": lat})
                for lat in latencies for m in ("both",) + (() if quick else ("both (MPC)",))]
             + [("noise", f"{100 * nz:g} cm", "both", {"gust": gust_after, "noise": nz}) for nz in noises]
             + [("lag", f"{lag:g} s", m, {"lag": lag}) for lag in _lags(quick)
                for m in ("feedforward", "both")])
    return methods, cases


def _drive_cases(drive_end, quick):
    """The drive's controller's cases (its own move, ending at ``drive_end`` s, times the
    gusts): (part, case, keyword arguments) each."""
    return ([] if quick else [("move", "still air", {})]) + [
        ("gust", f"{f:g} N {when}", {"gust": (f, t0, 2.0, 3.0)})
        for f in (500.0, 2000.0)
        for when, t0 in (("during", 0.4 * drive_end), ("after", drive_end + 1.0))
        if not (quick and (f == 500.0 or when == "during"))] + (
        [] if quick else [("lag", f"{lag:g} s", {"lag": lag}) for lag in _lags(quick)])


def _latency_figure(out, rows):
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6, 3.5))
    for method in ("both", "both (MPC)"):
        pts = [(float(r.case.split()[0]), r.worst_settling_time_s) for r in rows
               if r.part == "latency" and r.method == method]
        if pts:
            x, y = zip(*pts)
            ax.plot(x, [np.nan if v is None else v for v in y], "o-", label=f"{method}, worst of the box")
    ax.set_xlabel("sway sensor latency (ms)")
    ax.set_ylabel("settling after the 2 kN gust (s)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    save(fig, out / "settling_vs_latency.png")


def _gust_figure(out, runs, methods):
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 3.5))
    for method in methods:
        r = runs.get(("gust", "2000 N after", method))
        if r is not None:
            ax.plot(r.time, r.load_position[0] - r.target, lw=1, label=method)
    for s in (-SETTLE_TOLERANCE, SETTLE_TOLERANCE):
        ax.axhline(s, color="grey", ls="--", lw=0.8)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("load - target (m)")
    ax.set_ylim(-2.0, 2.0)
    ax.legend(fontsize=8)
    ax.set_title("2 kN gust after the move, nominal crane")
    fig.tight_layout()
    save(fig, out / "gust_response.png")


def _fmt(v):
    return "not settled" if v is None else (f"{v:.2f}" if isinstance(v, float) else html.escape(str(v)))


def _page(cf, rows, times, end, two_axes_html: str) -> str:
    cols = ["part", "case", "method", "cycle_time_s", "settling_time_s", "worst_settling_time_s",
            "residual_deg", "load_error_m", "peak_accel_m_s2"]
    table = ["<table><tr>" + "".join(f"<th>{c}</th>" for c in cols) + "</tr>"]
    for r in rows:
        d = asdict(r)
        table.append("<tr>" + "".join(f"<td>{_fmt(d[c])}</td>" for c in cols) + "</tr>")
    table.append("</table>")
    return "\n".join([
        "<!doctype html><html><head><meta charset='utf-8'><title>antisway control study</title>",
        "<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;line-height:1.4}"
        "table{border-collapse:collapse;font-size:13px}td,th{border:1px solid #bbb;padding:3px 7px}"
        "th{background:#eee}</style></head><body>",
        "<h1>Sway feedback on the example gantry</h1>",
        f"<p>{html.escape(cf.crane.name)}: rope {cf.crane.rope_nominal:g} m (4-18 m when hoisting), a "
        f"{cf.drive.travel:g} m move at {cf.drive.v_max:g} m/s and {cf.drive.a_max:g} m/s^2, drive lag "
        f"{cf.drive.lag:g} s; the feedforward is the planned move over the box ({end:.2f} s). "
        f"Each case runs the nominal crane and the four corners of the +-10 % box; times are "
        f"to +-{1000 * SETTLE_TOLERANCE:g} mm at the load (cycle: from the start; settling: "
        "after the later of the move's end and the gust's end; worst: over the box). The "
        "feedback engages when the feedforward's move ends. The rows <i>" + html.escape(DRIVE)
        + "</i> run the drive's controller, the one <code>antisway export c</code> generates: "
        "the [design] shaper following the rope on a rigid-body profile, and the MPC acting "
        "after the move while the swing beyond the model's is over 5 cm (the other rows are "
        "the batch closed loop on the planned move, for comparison). Every number was computed by this "
        f"run ({sum(times.values()):.0f} s).</p>",
        "\n".join(table),
        "<h2>Settling against latency</h2><img src='settling_vs_latency.png'>",
        "<h2>The gust, closed loop and feedforward alone</h2><img src='gust_response.png'>",
        two_axes_html,
        "</body></html>"])
