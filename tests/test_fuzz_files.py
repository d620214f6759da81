"""CLI fuzzing of the sub-commands that read files or write directories.

Inputs: crane files and logs that are valid, empty, binary, over the size limit, endless
(``/dev/zero``), a directory, a path under a regular file (unreadable), or TOML with
fuzzed values; outputs into a fresh, existing, occupied or impossible directory. Every
case must exit 0 or 2, print one line on stderr when it refuses, never a traceback or a
warning, and leave no partial output behind.
"""
import contextlib
import io
import shutil
import tempfile
import warnings
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from antisway.cli import main
from antisway.files import MAX_CRANE_FILE, OUTPUT_MARK

VALUES = ["0", "-1", "nan", "inf", "1e308", "1e-300", '"abc"', "[]", "true", "3", "0.5", "12"]
CRANE = """[crane]
rope_length = {rope}
[payload]
type = "{kind}"
length = {length}
mass = {mass}
[drive]
v_max = {v_max}
a_max = {a_max}
[design]
shaper = "{shaper}"
zeta = {zeta}
[controller]
sample_time = {ts}
"""
GOOD = dict(rope="6.0", kind="slender", length="3.0", mass="1000", v_max="0.8", a_max="0.5",
            shaper="zvd", zeta="0.0", ts="0.004")
LOG_GOOD = "t,theta\n" + "".join(f"{k * 0.01},{0.1 * __import__('math').cos(1.3 * k * 0.01)}\n"
                                 for k in range(3000))
SEEN = {0: 0, 2: 0}
# the count is per process: the check that reads it runs on the fuzzing's worker
pytestmark = pytest.mark.xdist_group("fuzz_files")


def _file(kind, where: Path, crane_values) -> str:
    path = where / "input"
    if kind == "valid-crane":
        path.write_text(CRANE.format(**{**GOOD, **crane_values}))
    elif kind == "valid-log":
        path.write_text(LOG_GOOD)
    elif kind == "empty":
        path.write_bytes(b"")
    elif kind == "binary":
        path.write_bytes(bytes(range(256)) * 16)
    elif kind == "huge":
        path.write_bytes(b"#" * (MAX_CRANE_FILE + 10))
    elif kind == "endless":
        return "/dev/zero"
    elif kind == "directory":
        path.mkdir()
    elif kind == "unreadable":  # a path under a regular file: no permission bit helps here
        path.write_text("x")
        return str(path / "child")
    elif kind == "missing":
        return str(where / "missing.toml")
    return str(path)


COMMANDS = {
    "design": lambda f, o: ["design", f] + (["--out", o] if o else []),
    "export": lambda f, o: ["export", "c", f, "--out", o or "ctrl"],
    "plan": lambda f, o: ["plan", f, "--no-compare"] + (["--out", o] if o else []),
    "identify": lambda f, o: ["identify", f, "--modes", "1"],
    "identify-config": lambda f, o: ["identify", f, "--config", f],
    "modes": lambda f, o: ["modes", "--config", f],
    "simulate": lambda f, o: ["simulate", "--config", f, "--distance", "2", "--move-time", "4"],
    "sweep": lambda f, o: ["sweep", f, "--quiet", "--out", o or "s"],
    "robustness": lambda f, o: ["robustness", "--calibration", f, "--runs", "0",
                                "--out", o or "r"],
}
FILE_KINDS = ["valid-crane", "valid-log", "empty", "binary", "huge", "endless", "directory",
              "unreadable", "missing"]
OUT_KINDS = [None, "fresh", "occupied", "file-in-the-way", "under-a-file"]


def _out(kind, where: Path):
    if kind is None:
        return None
    if kind == "fresh":
        return str(where / "out" / "deeper")
    if kind == "occupied":
        (where / "occupied").mkdir()
        (where / "occupied" / "keep.txt").write_text("mine")
        return str(where / "occupied")
    if kind == "file-in-the-way":
        (where / "blocker").write_text("mine")
        return str(where / "blocker")
    (where / "plain").write_text("mine")
    return str(where / "plain" / "out")


def _snapshot(where: Path) -> dict:
    return {p.relative_to(where).as_posix(): p.read_bytes() if p.is_file() else None
            for p in sorted(where.rglob("*"))}


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(command=st.sampled_from(sorted(COMMANDS)), file_kind=st.sampled_from(FILE_KINDS),
       out_kind=st.sampled_from(OUT_KINDS),
       crane_values=st.dictionaries(st.sampled_from(sorted(GOOD)), st.sampled_from(VALUES),
                                    max_size=2))
def test_fuzzed_files_and_outputs(command, file_kind, out_kind, crane_values):
    where = Path(tempfile.mkdtemp())
    try:
        path = _file(file_kind, where, crane_values)
        out = _out(out_kind, where)
        before = _snapshot(where)
        args = COMMANDS[command](path, out)
        out_buf, err_buf = io.StringIO(), io.StringIO()
        with warnings.catch_warnings(), contextlib.redirect_stdout(out_buf), \
                contextlib.redirect_stderr(err_buf), contextlib.chdir(where):
            warnings.simplefilter("error")
            rc = main(args)
        err = err_buf.getvalue()
        assert rc in (0, 2), (args, rc, err)
        SEEN[rc] += 1
        assert "Traceback" not in err
        printed = out_buf.getvalue().lower().replace("nan samples dropped", "")
        assert "nan" not in printed, (args, printed)
        after = _snapshot(where)
        leftovers = [p for p in after if ".partial-" in p or "/." in "/" + p and p not in before
                     and Path(p).name != OUTPUT_MARK]  # the mark is antisway's own output
        assert not leftovers, (args, leftovers)
        if rc == 2:
            assert len(err.strip().splitlines()) == 1, (args, err)
            assert after == before, (args, set(after) ^ set(before))  # nothing written
        else:
            for p, content in before.items():  # nothing of the user's was touched
                assert after.get(p, "gone") == content or out_kind == "occupied", (args, p)
    finally:
        shutil.rmtree(where, ignore_errors=True)


def test_the_file_fuzzing_reached_both_outcomes():
    assert SEEN[0] >= 5 and SEEN[2] >= 30, SEEN
