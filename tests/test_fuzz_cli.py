"""CLI fuzzing: argument vectors for the fast sub-commands."""
import contextlib
import io
import warnings

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from antisway.cli import main

BAD = ["0", "-1", "nan", "inf", "-inf", "1e308", "1e-300", "abc", ""]
GOOD = ["3", "0.5", "1.2", "6", "0.05"]
NUMBERS = st.sampled_from(GOOD * 4 + BAD)  # mostly plausible values, so runs go deep
FLAGS = {
    "modes": ["--rope", "--payload", "--payload-mass", "--hook-mass", "--rigging", "--g"],
    "shaper zvd": ["--omega", "--zeta", "--vtol", "--prune"],
    "shaper si": ["--omega", "--zeta", "--vtol"],
    "shaper ei": ["--omega", "--zeta", "--vtol"],
    "simulate": ["--rope", "--payload", "--distance", "--move-time", "--accel-time", "--zeta",
                 "--hoist-to", "--hoist-time", "--hoist-start", "--wind", "--window", "--distance-y"],
}


VALID = {"modes": ["--rope", "4"], "shaper zvd": ["--omega", "1.5"],
         "shaper si": ["--omega", "1", "--omega", "2"], "shaper ei": ["--omega", "2"],
         "simulate": ["--rope", "4", "--distance", "2", "--move-time", "4"]}
SEEN = {0: 0, 2: 0}
# the count is per process: the check that reads it runs on the fuzzing's worker
pytestmark = pytest.mark.xdist_group("fuzz_cli")


@st.composite
def argv(draw):
    cmd = draw(st.sampled_from(sorted(FLAGS)))
    out = cmd.split()
    if draw(st.booleans()):  # a valid core, so the fuzzed flags reach the library
        out += VALID[cmd]
    for _ in range(draw(st.integers(0, 4))):
        flag = draw(st.sampled_from(FLAGS[cmd] + ["--unknown", "--json"]))
        out.append(flag)
        if flag != "--json" and draw(st.booleans()) or flag in ("--rope", "--omega"):
            out.append(draw(NUMBERS))
    return out


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(args=argv())
def test_fuzzed_command_lines(args):
    out_buf, err_buf = io.StringIO(), io.StringIO()
    with warnings.catch_warnings(), contextlib.redirect_stdout(out_buf), \
            contextlib.redirect_stderr(err_buf):
        warnings.simplefilter("error")  # a numpy warning fails the case
        rc = main(args)
    out, err = out_buf.getvalue(), err_buf.getvalue()
    assert rc in (0, 2), (args, rc)
    SEEN[rc] += 1
    if rc == 2:
        assert len(err.strip().splitlines()) == 1, (args, err)
    assert "Traceback" not in err
    assert "nan" not in out.lower().replace("nan_dropped", ""), (args, out)


def test_the_fuzzing_reached_both_outcomes():
    # runs after the fuzzing in this module: both successes and refusals were exercised
    assert SEEN[0] >= 10 and SEEN[2] >= 10, SEEN


STUDY_FLAGS = {
    "boundary": ["--rope-min", "--rope-max", "--payload-min", "--payload-max", "--step",
                 "--threshold-deg"],
    "calibrate": ["--rope-min", "--rope-max", "--step", "--threshold-deg"],
    "robustness": ["--runs", "--spread", "--accel-fraction", "--step"],
    "reproduce": ["--runs", "--spread", "--accel-fraction", "--rope-max", "--step"],
    "shaper robust": ["--rope", "--payload", "--spread", "--zeta", "--vtol"],
    "plan": ["--rope", "--distance", "--hoist-to"],
}


@st.composite
def refused_argv(draw, tmp):
    """A study or planning command with at least one out-of-range number: it must refuse
    quickly, with one line, and write nothing."""
    cmd = draw(st.sampled_from(sorted(STUDY_FLAGS)))
    out = cmd.split()
    if cmd == "plan":
        out.append("examples/gantry-hoisting.toml")
    flags = draw(st.lists(st.sampled_from(STUDY_FLAGS[cmd]), min_size=1, max_size=3, unique=True))
    for k, flag in enumerate(flags):
        out += [flag, draw(st.sampled_from(["0", "-1", "nan", "inf", "-inf", "1e308", "abc", ""]))
                if k == 0 else draw(NUMBERS)]
    if cmd != "shaper robust" and cmd != "plan":
        out += ["--quiet", "--out", str(tmp / "out")]
    return out


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                  HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_fuzzed_study_and_planning_refusals(data, tmp_path):
    args = data.draw(refused_argv(tmp_path))
    err_buf = io.StringIO()
    with warnings.catch_warnings(), contextlib.redirect_stdout(io.StringIO()), \
            contextlib.redirect_stderr(err_buf):
        warnings.simplefilter("error")
        rc = main(args)
    err = err_buf.getvalue()
    assert rc == 2, (args, rc)
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, (args, err)
    assert not (tmp_path / "out").exists(), args
