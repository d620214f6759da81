"""Crane files and flags from a hostile-input attack: values at the ends of their ranges and
past them, deep nesting, byte-order marks, runways and rope ranges the commands must apply.

Every case must give rc 0, or rc 2 with one line naming the key or flag; never a
traceback, a hang or a silently wrong run. The fuzzers' classes (extremes, nesting, BOM)
are each shown to catch a regression planted in a copy of the guard they test.
"""
import contextlib
import io
import re
import warnings

import pytest
from attack_cli import EXAMPLE, EXTREMES, with_value
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import antisway.cranefile.reader as config
import antisway.cranefile.sections.control_section as control_section
from antisway.cli import main
from antisway.cranefile.reader import ConfigError, nesting_depth, parse


def _run(tmp_path, text, argv):
    """(rc, stderr, stdout, exception) of ``antisway ARGV`` on a crane file of ``text``;
    the file's path goes where ``{}`` stands in ``argv``."""
    path = tmp_path / "crane.toml"
    path.write_text(text, encoding="utf-8")
    args = [str(path) if a == "{}" else str(tmp_path / "out") if a == "{out}" else a for a in argv]
    out, err = io.StringIO(), io.StringIO()
    exc = None
    with warnings.catch_warnings(), contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        warnings.simplefilter("error")  # a numpy warning fails the case
        try:
            rc = main(args)
        except BaseException as e:  # noqa: BLE001 - a traceback is what these tests look for
            rc, exc = None, e
    return rc, err.getvalue(), out.getvalue(), exc


def _problem(result, expect_rc, names=None):
    """What is wrong with a run (None: nothing)."""
    rc, err, out, exc = result
    if exc is not None:
        return f"traceback: {type(exc).__name__}: {exc}"
    if rc != expect_rc:
        return f"rc {rc} (expected {expect_rc}): {err.strip()[-300:]}"
    if rc == 2:
        lines = err.strip().splitlines()
        if len(lines) != 1:
            return f"{len(lines)} lines: {err!r}"
        if names and names not in lines[0]:
            return f"the line does not name {names!r}: {lines[0]}"
    if "nan" in out.lower():
        return f"a NaN printed: {out}"
    return None


NESTED = "[crane]\nrope_length = 4.0\nx = " + "[" * 500 + "]" * 500 + "\n"

REFUSED = [  # (what, file text, argv, the name the one line must hold)
    ("500-deep nesting", NESTED, ["design", "{}"], "line 3 nests arrays or inline tables 500 deep"),
    ("load_m = 1e-300", with_value(EXAMPLE, "control.load_m", "1e-300"), ["export", "c", "{}", "--out",
                                                                      "{out}"], "control.load_m"),
    ("v_max = 1e300", with_value(EXAMPLE, "drive.v_max", "1e300"), ["plan", "{}"], "drive.v_max"),
    ("a_max = 1e-12", with_value(EXAMPLE, "drive.a_max", "1e-12"), ["design", "{}"], "drive.a_max"),
    ("sample_time = 1e-5", with_value(EXAMPLE, "controller.sample_time", "1e-5"), ["control", "{}"],
     "controller.sample_time"),
    ("tolerance_deg = 1e-9", with_value(EXAMPLE, "plan.tolerance_deg", "1e-9"), ["plan", "{}"],
     "plan.tolerance_deg"),
    ("uncertainty 0.5", EXAMPLE.replace("rope = 0.1, payload", "rope = 0.5, payload"),
     ["design", "{}"], "design.uncertainty.rope"),
    ("runway_min > runway_max", with_value(EXAMPLE, "control.runway_min", "50.0"),
     ["control", "{}"], "control.runway_min"),
    ("runway_max = 5 under the reference move", with_value(EXAMPLE, "control.runway_max", "5.0"),
     ["control", "{}"], "off the runway [0, 5] m"),
    ("control --target 31", EXAMPLE, ["control", "{}", "--target", "31"], "--target"),
    ("plan --distance 31", EXAMPLE, ["plan", "{}", "--distance", "31"], "--distance"),
    ("plan --rope 100", EXAMPLE, ["plan", "{}", "--rope", "100"], "--rope"),
    ("plan --hoist-to 1e9", EXAMPLE, ["plan", "{}", "--hoist-to", "1e9"], "--hoist-to"),
    ("plan --hoist-to nan", EXAMPLE, ["plan", "{}", "--hoist-to", "nan"], "--hoist-to"),
    ("control --hoist-to nan", EXAMPLE, ["control", "{}", "--hoist-to", "nan"], "--hoist-to"),
    ("a reference move of a million samples", with_value(EXAMPLE, "drive.v_max", "1e-3"),
     ["design", "{}"], "controller.sample_time"),
    ("modes beyond 1000 rad/s", "[crane]\nrope_length = 1.0\n[payload]\ntype = 'hook-and-load'\n"
     "rigging = 0.01\nmass = 1e6\n[hook]\nmass = 1.0\n[drive]\nv_max = 1.0\na_max = 0.4\n"
     "[controller]\nsample_time = 0.01\n", ["design", "{}"], "crane.rope_length"),
]


@pytest.mark.parametrize("what, text, argv, names", REFUSED, ids=[c[0] for c in REFUSED])
def test_each_attack_case_is_refused_in_one_line_naming_what_to_change(tmp_path, what, text,
                                                                       argv, names):
    assert _problem(_run(tmp_path, text, argv), 2, names) is None


def test_a_byte_order_mark_is_read_past(tmp_path):
    assert _problem(_run(tmp_path, "\ufeff" + EXAMPLE, ["design", "{}"]), 0) is None
    assert parse("\ufeff" + EXAMPLE) == parse(EXAMPLE)


def test_a_lag_at_the_top_of_its_range_plans_through_the_drive(tmp_path, capsys):
    # the lag's settling outlasted the old 30 s window: an IndexError
    text = with_value(EXAMPLE, "drive.lag", "4.9")
    assert _problem(_run(tmp_path, text, ["plan", "{}", "--no-compare"]), 0) is None


def test_the_nesting_depth_skips_strings_and_comments():
    assert nesting_depth('a = "[[[["\nb = \'{{{{\'\n# [[[[[[\nc = """ [[[ """\n') == 0
    assert nesting_depth("a = [[1], [2, [3]]]\n[[payload.link]]\n") == 3
    assert nesting_depth('a = "\\"[[" \nb = [[[]]]') == 3
    assert nesting_depth(EXAMPLE) <= 2


def test_the_loader_takes_every_value_at_the_ends_of_its_range():
    # each key's documented ends load (or meet the work bound, or a rule joining two keys,
    # whose line names what to change);
    # values past them are refused naming the key
    for key, (inside, outside) in EXTREMES.items():
        for v in inside:
            try:
                parse(with_value(EXAMPLE, key, v))
            except ConfigError as err:  # the work bound, or a rule between two keys
                pair = set(re.findall(r"\b[a-z_]+\.[a-z_]+\b", str(err)))
                assert "samples" in str(err) or len(pair) >= 2, (key, v, err)
        for v in outside:
            with pytest.raises(ConfigError, match=key.rsplit(".", 1)[0] if "runway" not in key
                               else "control.runway_min must be < control.runway_max"):
                parse(with_value(EXAMPLE, key, v))


# the fuzzers: every class must keep its cases clear, and catch its planted regression

def _fuzz_case(tmp_path, kind, key=None, value=None):
    if kind == "extreme":
        return _run(tmp_path, with_value(EXAMPLE, key, value), ["design", "{}"]), None
    if kind == "nesting":
        return _run(tmp_path, "[crane]\nrope_length = 4.0\nx = " + "[" * value + "]" * value
                    + "\n", ["design", "{}"]), "nests arrays" if value > config.MAX_NESTING else None
    return _run(tmp_path, "\ufeff" * 1 + EXAMPLE, ["design", "{}"]), None


def _fuzz_problem(tmp_path, kind, key=None, value=None):
    result, names = _fuzz_case(tmp_path, kind, key, value)
    if kind == "bom":
        return _problem(result, 0)
    rc = result[0]
    return _problem(result, 2 if rc != 0 else 0, names)


CASES = st.one_of(
    st.tuples(st.just("extreme"), st.sampled_from(sorted(EXTREMES)), st.integers(0, 5)).map(
        lambda c: (c[0], c[1], sum(EXTREMES[c[1]], [])[c[2] % len(sum(EXTREMES[c[1]], []))])),
    st.tuples(st.just("nesting"), st.none(), st.integers(1, 3000)),
    st.tuples(st.just("bom"), st.none(), st.none()))


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                  HealthCheck.function_scoped_fixture])
@given(case=CASES)
def test_fuzzed_extremes_nesting_and_byte_order_marks(tmp_path, case):
    assert _fuzz_problem(tmp_path, *case) is None, case


@pytest.mark.parametrize("kind, key, value, plant", [
    ("nesting", None, 500, lambda mp: mp.setattr(config, "MAX_NESTING", 10 ** 9)),
    ("bom", None, None, lambda mp: mp.setattr(config, "_toml_text", lambda text: text)),
    ("extreme", "control.load_m", "1e-300",
     lambda mp: mp.setitem(control_section.CONTROL_RANGES, "load_m", (0.0, 100.0, True, "m"))),
])
def test_each_fuzz_class_catches_its_planted_regression(tmp_path, monkeypatch, kind, key, value,
                                                        plant):
    assert _fuzz_problem(tmp_path, kind, key, value) is None
    plant(monkeypatch)
    if kind == "extreme":  # design does not reach the weights: the export does
        result = _run(tmp_path, with_value(EXAMPLE, key, value), ["export", "c", "{}", "--out",
                                                                   "{out}"])
        assert _problem(result, 2, key) is not None
    else:
        assert _fuzz_problem(tmp_path, kind, key, value) is not None


def test_the_runway_is_the_exported_controllers_or_none():
    # with [control] the runtime controller's runway (default 0 to drive.travel) bounds
    # the targets; without it there is no controller to export, so no runway
    cf = parse(EXAMPLE)
    assert cf.runway == (0.0, 30.0)
    with pytest.raises(ValueError, match=r"off the runway \[0, 30\] m"):
        cf.target_in_runway(30.5)
    default = parse(EXAMPLE.replace("runway_min = 0.0", "").replace("runway_max = 30.0", ""))
    assert default.runway == (0.0, default.drive.travel)
    bare = parse(EXAMPLE[:EXAMPLE.index("[control]")])
    assert bare.runway is None and bare.target_in_runway(200.0) == 200.0
