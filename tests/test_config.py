"""Crane files: examples parse, every error names its key, fuzzed input only raises ConfigError."""
import contextlib
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from antisway.cli import main
from antisway.cranefile.reader import ConfigError, load, parse

EXAMPLES = sorted((Path(__file__).parent.parent / "examples").glob("*.toml"))
BASE = """
[crane]
rope_length = 10.0
[payload]
type = "slender"
length = 3.0
[drive]
v_max = 1.0
a_max = 0.5
[controller]
sample_time = 0.01
"""


def test_examples_parse():
    assert len(EXAMPLES) >= 2
    for p in EXAMPLES:
        cf = load(p)
        assert cf.controller.sample_time > 0 and cf.crane.rope_min <= cf.crane.rope_max


def test_defaults_and_values():
    cf = parse(BASE)
    assert (cf.crane.rope_min, cf.crane.rope_max, cf.payload.sweep_length) == (10.0, 10.0, 3.0)
    assert cf.design.shaper == "zvd" and cf.design.zeta == 0.0 and cf.design.vtol == 0.05
    assert cf.drive.travel == pytest.approx(2 * 1.0**2 / 0.5)
    cf = parse(BASE.replace("rope_length = 10.0", "rope_length = { min = 4, max = 18 }"))
    assert cf.crane.hoisting and cf.crane.rope_nominal == 11.0


@pytest.mark.parametrize("edit, match", [
    (("rope_length = 10.0", "rope_lenght = 10.0"), "unknown key crane.rope_lenght"),
    (("rope_length = 10.0", "rope_length = -1"), r"crane.rope_length must lie in \[0.001, 10000.0\] m"),
    (("rope_length = 10.0", 'rope_length = "long"'), "crane.rope_length must be a number"),
    (("rope_length = 10.0", "rope_length = { min = 5, max = 2 }"), "max must be >= min"),
    (('type = "slender"', 'type = "rod"'), "payload.type must be"),
    (("v_max = 1.0", "v_max = 0"), "drive.v_max must lie in"),
    (("sample_time = 0.01", "sample_time = true"), "controller.sample_time must be a number"),
    (("[controller]", "[design]\nzeta = 1.5\n[controller]"), r"design.zeta must lie in \[0"),
    (("[controller]", "[design]\nshaper = 'magic'\n[controller]"), "design.shaper must be one of"),
    (("[controller]", "[extra]\n[controller]"), "unknown key file.extra"),
    (("sample_time = 0.01", "sample_time = 0.01\ntable_points = 1"), "table_points"),
    (("length = 3.0", ""), "payload.length is required"),
])
def test_errors_name_the_key(edit, match):
    with pytest.raises(ConfigError, match=match):
        parse(BASE.replace(*edit))


def test_unreadable_files(tmp_path):
    with pytest.raises(ConfigError, match="cannot read"):
        load(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_bytes(b"\xff\xfe[crane]")
    with pytest.raises(ConfigError, match="UTF-8"):
        load(bad)


@settings(max_examples=300, deadline=None)
@given(st.text(max_size=300))
def test_fuzzed_text_raises_only_config_errors(text):
    with contextlib.suppress(ConfigError):  # anything else fails the test
        parse(text)


values = st.one_of(st.integers(-5, 50), st.floats(allow_nan=True, allow_infinity=True),
                   st.text(max_size=5), st.booleans(), st.lists(st.integers(), max_size=2))


@settings(max_examples=200, deadline=None)
@given(st.sampled_from(["rope_length", "length", "v_max", "a_max", "sample_time", "g", "travel"]),
       values)
def test_fuzzed_values_raise_only_config_errors(key, value):
    import json

    lit = json.dumps(value) if not isinstance(value, float) or value == value and abs(value) != float("inf") \
        else ("nan" if value != value else ("inf" if value > 0 else "-inf"))
    lines = [ln for ln in BASE.splitlines() if not ln.startswith(f"{key} =")]
    section = {"rope_length": "[crane]", "g": "[crane]", "length": "[payload]", "v_max": "[drive]",
               "a_max": "[drive]", "travel": "[drive]", "sample_time": "[controller]"}[key]
    text = "\n".join(lines).replace(section, f"{section}\n{key} = {lit}")
    with contextlib.suppress(ConfigError):  # anything else fails the test
        parse(text)


def test_cli_reports_config_errors_in_one_line(tmp_path, capsys):
    p = tmp_path / "c.toml"
    p.write_text(BASE.replace("v_max = 1.0", "v_max = -2"))
    assert main(["design", str(p)]) == 2
    err = capsys.readouterr().err
    assert "drive.v_max" in err and len(err.strip().splitlines()) == 1


RIG = """
[crane]
rope_length = 12.0
[payload]
{payload}
[hook]
mass = 300.0
[drive]
v_max = 1.0
a_max = 0.5
hoist_speed = 0.4
hoist_accel = 0.2
[controller]
sample_time = 0.01
"""


def test_hook_and_load_file_builds_the_two_point_mass_pendulum():
    import numpy as np

    cf = parse(RIG.format(payload='type = "hook-and-load"\nrigging = 2.5\nmass = 1200.0'))
    assert (cf.drive.hoist_speed, cf.drive.hoist_accel) == (0.4, 0.2)
    # closed form of two point masses m1 (hook, at l1) and m2 (l2 below it)
    l1, m1, l2, m2, g = 12.0, 300.0, 2.5, 1200.0, 9.81
    M = m1 + m2
    root = np.sqrt((l1 + l2) ** 2 - 4 * m1 * l1 * l2 / M)
    want = np.sqrt(g * M / (2 * m1 * l1 * l2) * np.array([l1 + l2 - root, l1 + l2 + root]))
    np.testing.assert_allclose(cf.plant().natural_frequencies(), want, rtol=1e-12)


def test_profile_file_integrates_its_density():
    cf = parse(RIG.format(payload='type = "profile"\nlength = 20.0\ndensity = [900.0, 600.0, 300.0]'))
    pile = cf.plant().links[1]
    assert float(pile.mass) == pytest.approx(12000.0, rel=1e-12)  # (900 + 300) / 2 * 20
    assert float(pile.com) == pytest.approx(25.0 / 3.0, rel=1e-12)


@pytest.mark.parametrize("payload, key", [
    ('type = "hook-and-load"\nmass = 5.0', "payload.rigging"),
    ('type = "profile"\nlength = 4.0\ndensity = [1.0, 2.0]', "payload.density"),
    ('type = "profile"\nlength = 4.0\ndensity = [1.0, -2.0, 1.0]', "payload.density"),
    ('type = "point-mass"\nlength = 4.0', "payload.length"),
    ('type = "slender"\nlength = 3.0\nrigging = 1.0', "payload.rigging"),
    ('type = "slender"\nlength = 3.0\nmass = 0.0', "payload.mass"),
    ('type = "crate"', "payload.type"),
])
def test_rig_errors_name_the_key(payload, key):
    with pytest.raises(ConfigError, match=key.replace(".", r"\.")):
        parse(RIG.format(payload=payload))


def test_hook_mass_on_a_point_mass_is_refused():
    with pytest.raises(ConfigError, match=r"hook\.mass"):
        parse(RIG.format(payload='type = "point-mass"'))
