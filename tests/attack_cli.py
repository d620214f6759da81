"""The command line under attack: crane files with values at and past the ends of their
ranges, deep nesting and byte-order marks, run through every command that simulates.

Run as a script (it takes minutes)::

    python tests/attack_cli.py [--jobs N] [--timeout S] [--only KEY] > attack.jsonl

Each line of the output is one run: the case, the command, its exit status, its time and
its last line, and a class:

- ``ok``: exit 0;
- ``clear``: exit 2 with one line naming the key or flag, for a value outside its range
  or a run the limits refuse;
- ``unclear``: exit 2 with a line that does not name what to change;
- ``traceback``: any other exit, or a traceback;
- ``hang``: still running after the timeout;
- ``silent``: exit 0 for a case that must be refused (an answer that is wrong, or a
  choice ignored);
- ``lost``: a file that was in ``--out`` before the run is gone or changed.

The summary on stderr counts them.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import re
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = (ROOT / "examples" / "gantry-hoisting.toml").read_text()

#: Values at the ends of each key's documented range (inside) and past them (outside):
#: dotted key -> (inside, outside). 1e-300 and 1e300 probe the float extremes.
EXTREMES = {
    "crane.rope_length.min": (["1e-3", "17.9"], ["1e-300"]),
    "crane.rope_length.max": (["1e4", "4.0"], ["1e300"]),
    "drive.v_max": (["1e-3", "20.0"], ["1e300", "1e-300"]),
    "drive.a_max": (["1e-3", "20.0", "0.00995"], ["1e-300", "1e-12"]),
    "drive.travel": (["1e-9", "1e4"], ["1e300"]),
    "drive.hoist_speed": (["1e-3", "20.0"], ["1e300"]),
    "drive.hoist_accel": (["1e-3", "20.0"], ["1e-300"]),
    "drive.lag": (["0.0", "4.9", "5.0"], ["5.1"]),
    "design.zeta": (["0.0", "0.999"], ["1.0"]),
    "design.vtol": (["1e-300", "0.999"], ["1.0"]),
    "controller.sample_time": (["1e-4", "1.0"], ["1e-5"]),
    "controller.table_points": (["2", "64"], ["65"]),
    "plan.tolerance_deg": (["1e-3", "9.99"], ["1e-9"]),
    "plan.block_time": (["0.01", "9.99"], ["1e-300"]),
    "sensor.noise": (["0.0", "1.0"], ["1e300"]),
    "sensor.period": (["0.01", "10.0"], ["1e-300"]),
    "sensor.latency": (["0.0", "2.0"], ["1e300"]),
    "sensor.trolley_quantum": (["0.0", "0.1"], ["1e300"]),
    "control.plan_tolerance_deg": (["1e-3", "9.99"], ["1e-300"]),
    "control.load_m": (["1e-4", "100.0"], ["1e-300"]),
    "control.load_speed_m_s": (["1e-4", "100.0"], ["1e-300"]),
    "control.link_rate": (["1e-4", "100.0"], ["1e-300"]),
    "control.force_rate_n": (["1e-3", "1e9"], ["1e-300"]),
    "control.model_accel": (["1e-6", "100.0"], ["1e-300"]),
    "control.drive_accel": (["1e-6", "100.0"], ["1e-300"]),
    "control.runway_min": (["-1e5", "29.0"], ["50.0"]),
    "control.runway_max": (["1e5", "5.0"], ["-1.0"]),
    "drive.jerk_max": (["1e4", "0.08", "1e-3", "0.01"], ["1e-4"]),
    "plan.max_swing_deg": (["1e-9", "44.9"], ["45.0"]),
}
COMMANDS = {"design": ["design"], "plan": ["plan", "--no-compare"], "control": ["control"],
            "export": ["export", "c"]}
FLAG_CASES = [  # (name, command line after the crane file)
    ("plan --rope 100", ["plan", "--no-compare", "--rope", "100"]),
    ("plan --hoist-to 1e9", ["plan", "--no-compare", "--hoist-to", "1e9"]),
    ("plan --hoist-to nan", ["plan", "--no-compare", "--hoist-to", "nan"]),
    ("plan --distance 1e-9", ["plan", "--no-compare", "--distance", "1e-9"]),
    ("control --target 31", ["control", "--target", "31"]),
    ("control --target -1", ["control", "--target", "-1"]),
    ("control --rope 100", ["control", "--rope", "100"]),
    ("control --hoist-to nan", ["control", "--hoist-to", "nan"]),
]
_INVERTED = EXAMPLE.replace("runway_max = 30.0",
                            "runway_max = 30.0\nbridge_runway_min = 10.0\nbridge_runway_max = 2.0", 1)
_SLOW_BRIDGE = EXAMPLE.replace("travel = ", "travel_y = 8.0\nv_max_y = 1e-3\ntravel = ", 1)
#: Cases that must be refused (exit 0 is ``silent``), as templates: {crane} the file, {out}
#: a fresh directory, {log} a swing log, {wild} one whose last time is 1e308, {mine} a
#: directory holding a file antisway did not write (its loss is ``lost``).
MUST_REFUSE = [
    ("inverted bridge runway, no travel_y: control", _INVERTED, ["control", "{crane}"]),
    ("inverted bridge runway, no travel_y: export c", _INVERTED,
     ["export", "c", "{crane}", "--out", "{out}"]),
    ("inverted bridge runway, no travel_y: export st", _INVERTED,
     ["export", "st", "{crane}", "--controller", "lqr", "--out", "{out}"]),
    ("identify --rope 1e9 on a 4-18 m crane", EXAMPLE,
     ["identify", "{log}", "--config", "{crane}", "--rope", "1e9"]),
    ("identify a log whose last time is 1e308", EXAMPLE, ["identify", "{wild}"]),
    ("identify /dev/zero", EXAMPLE, ["identify", "/dev/zero"]),
    ("two axes at v_max_y = 1e-3", _SLOW_BRIDGE,
     ["control", "{crane}", "--target", "12,5", "--sensor", "none"]),
    ("sweep --force into a directory antisway did not write",
     (ROOT / "examples" / "sweep.toml").read_text(), ["sweep", "{crane}", "--out", "{mine}", "--force"]),
    ("design --force into a directory antisway did not write", EXAMPLE,
     ["design", "{crane}", "--out", "{mine}", "--force"]),
    ("sweep --resume of a manifest [1, 2]", (ROOT / "examples" / "sweep.toml").read_text(),
     ["sweep", "{crane}", "--out", "{manifest}", "--resume"]),
]


def with_value(text: str, key: str, value: str) -> str:
    """The example with ``key`` (section.name, or crane.rope_length.min/max) set."""
    section, _, name = key.partition(".")
    if key.startswith("crane.rope_length."):
        end = key.rsplit(".", 1)[1]
        return re.sub(rf"({end} = )[0-9.e+-]+", rf"\g<1>{value}", text, count=1)
    head = f"[{section}]"
    start = text.index(head)
    nxt = text.find("\n[", start + 1)
    nxt = len(text) if nxt < 0 else nxt
    block = text[start:nxt]
    line = re.compile(rf"^{name}\s*=.*$", re.M)
    block = line.sub(f"{name} = {value}", block, count=1) if line.search(block) \
        else block.replace(head, f"{head}\n{name} = {value}", 1)
    return text[:start] + block + text[nxt:]


def cases():
    """(case name, file text, command name, argv after ``antisway``)."""
    for key, (inside, outside) in EXTREMES.items():
        for v in inside + outside:
            for name, argv in COMMANDS.items():
                yield f"{key} = {v}", with_value(EXAMPLE, key, v), name, argv
    nested = "[crane]\nrope_length = 4.0\nx = " + "[" * 500 + "]" * 500 + "\n"
    for name, argv in COMMANDS.items():
        yield "500-deep nesting", nested, name, argv
        yield "byte-order mark", "\ufeff" + EXAMPLE, name, argv
    for name, argv in FLAG_CASES:
        yield name, EXAMPLE, name.split()[0], argv
    for name, text, argv in MUST_REFUSE:
        yield name, text, "must-refuse", argv


def classify(rc, err, timed_out):
    # a progress bar's lines (tqdm, on stderr) are not the message
    lines = [l for l in err.replace("\r", "\n").strip().splitlines()
             if l.strip() and not re.search(r"\d+%\||it/s\]|s/it\]|: \d+/\d+ \(\d+ %\)", l)]
    if timed_out:
        return "hang"
    if rc == 0:
        return "ok"
    if rc != 2 or "Traceback" in err or len(lines) != 1:
        return "traceback"
    # a clear line names a key (section.key or [section] key), a flag, a line of the file,
    # a row or column of a log, or the file it refuses
    names = re.search(r"\b[a-z_]+\.[a-z_]+\b|\[[a-z]+\] [a-z_]+|--[a-z-]+|\b(line|row) \d+\b|"
                      r"column '|^antisway: error: (log|crane file) '", lines[0])
    return "clear" if names else "unclear"


def _swing_log(wild: bool) -> str:
    rows = [f"{k * 0.01:.2f},{0.02 * math.cos(1.1 * k * 0.01) * math.exp(-0.002 * k):.6f}"
            for k in range(6000)]
    if wild:
        rows[-1] = "1e308," + rows[-1].split(",")[1]
    return "time,angle\n" + "\n".join(rows) + "\n"


def _templates(tmp: Path, path: Path, argv):
    """``argv`` with its placeholders filled, and the file that must survive (or None)."""
    mine = tmp / "mine"
    mine.mkdir()
    (mine / "thesis.tex").write_text("years of work")
    (tmp / "manifest").mkdir()
    (tmp / "manifest" / "sweep.json").write_text("[1, 2]")
    (tmp / "log.csv").write_text(_swing_log(False))
    (tmp / "wild.csv").write_text(_swing_log(True))
    places = {"crane": path, "out": tmp / "out", "mine": mine, "manifest": tmp / "manifest",
              "log": tmp / "log.csv", "wild": tmp / "wild.csv"}
    return [a.format(**{k: str(v) for k, v in places.items()}) for a in argv], mine / "thesis.tex"


def run_one(case, text, command, argv, timeout):
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "crane.toml"
        path.write_text(text, encoding="utf-8")
        precious = None
        if command == "must-refuse":
            filled, precious = _templates(Path(tmp), path, argv)
            full = [sys.executable, "-m", "antisway", *filled]
        else:
            full = [sys.executable, "-m", "antisway", *argv[:2 if command == "export" else 1],
                    str(path), *argv[2 if command == "export" else 1:], "--out",
                    str(Path(tmp) / "out")]
        t0 = time.monotonic()
        try:
            p = subprocess.run(full, capture_output=True, text=True, timeout=timeout,
                               env={**os.environ, "OMP_NUM_THREADS": "1"})
            rc, err, out, hung = p.returncode, p.stderr, p.stdout, False
        except subprocess.TimeoutExpired:
            rc, err, out, hung = None, "", "", True
        dt = time.monotonic() - t0
        kept = precious is None or (precious.is_file() and precious.read_text() == "years of work")
    last = (err.strip().splitlines() or out.strip().splitlines() or [""])[-1][:300]
    verdict = classify(rc, err, hung)
    if not kept:
        verdict = "lost"
    elif command == "must-refuse" and verdict == "ok":
        verdict = "silent"
    return {"case": case, "command": command, "rc": rc, "seconds": round(dt, 1),
            "class": verdict, "last": last}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--timeout", type=float, default=120.0)
    ap.add_argument("--only", default=None, help="cases whose name contains this")
    args = ap.parse_args(argv)
    todo = [c for c in cases() if args.only is None or args.only in c[0]]
    counts = {}
    with ThreadPoolExecutor(args.jobs) as pool:
        for rec in pool.map(lambda c: run_one(*c, args.timeout), todo):
            counts[rec["class"]] = counts.get(rec["class"], 0) + 1
            print(json.dumps(rec), flush=True)
    print(f"tried {len(todo)}: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())),
          file=sys.stderr)


if __name__ == "__main__":
    main()
