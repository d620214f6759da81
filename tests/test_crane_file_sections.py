"""The crane file as typed sections: each value keeps its file key's name in the code, the
sections are what the file says (built here by hand), and a section refuses what it refuses
alone, without the rest of the file."""
import dataclasses
import math
import re

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from antisway.cranefile import sections
from antisway.cranefile.reader import SECTIONS, ConfigError, CraneFile, parse
from antisway.shapers import FAMILIES

BASE = """
[crane]
rope_length = { min = 4.0, max = 18.0 }
name = "yard 3"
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
uncertainty = { rope = 0.2, payload = 0.05 }
[controller]
sample_time = 0.01
"""


def test_a_file_is_its_sections_built_by_hand():
    expected = CraneFile(
        crane=sections.CraneSection(rope_min=4.0, rope_max=18.0, g=9.81, name="yard 3"),
        payload=sections.PayloadSection(type="slender", fields=(("length", 3.0), ("mass", 2000.0))),
        hook=sections.HookSection(mass=300.0),
        drive=sections.DriveSection(v_max=1.0, a_max=0.4, travel=12.0, hoist_speed=0.5,
                                    hoist_accel=0.25, lag=0.2),
        design=sections.DesignSection(shaper="zvd", zeta=0.0, vtol=0.05, rope_uncertainty=0.2,
                                      payload_uncertainty=0.05, prune=1e-3),
        controller=sections.ControllerSection(sample_time=0.01, table_points=8),
        correction=sections.CorrectionSection(factors=None))
    assert parse(BASE) == expected


def test_every_field_of_crane_file_is_a_section():
    for f in dataclasses.fields(CraneFile):
        assert f.name in SECTIONS, f.name
        assert f.type.split(" | ")[0].endswith("Section"), (f.name, f.type)


#: (section, key, low, high) of numbers whose file key is their field's name, in ranges the
#: README states; a value drawn inside reads back under that name.
SAME_NAME = [("crane", "g", 1.0, 30.0), ("drive", "v_max", 0.1, 5.0),
             ("drive", "a_max", 0.1, 3.0), ("drive", "travel", 1.0, 20.0),
             ("drive", "hoist_speed", 0.1, 2.0), ("drive", "hoist_accel", 0.1, 2.0),
             ("drive", "lag", 0.0, 1.0), ("drive", "jerk_max", 0.5, 50.0),
             ("design", "zeta", 0.0, 0.2), ("design", "vtol", 0.01, 0.2),
             ("design", "prune", 0.0, 0.05), ("controller", "sample_time", 0.002, 0.05),
             ("plan", "tolerance_deg", 0.01, 1.0), ("plan", "mass_spread", 0.0, 0.3),
             ("sensor", "noise", 0.0, 0.05), ("control", "load_m", 0.01, 1.0),
             ("control", "act_above_m", 0.05, 0.5)]


def _with(text, section, key, value):
    text = re.sub(rf"(?m)^{key} = .*\n", "", text)
    if f"[{section}]\n" in text:
        return text.replace(f"[{section}]\n", f"[{section}]\n{key} = {value!r}\n", 1)
    return text + f"[{section}]\n{key} = {value!r}\n"


@settings(max_examples=60, deadline=None)
@given(case=st.sampled_from(SAME_NAME), share=st.floats(0.0, 1.0))
def test_a_value_keeps_its_file_key_as_its_name(case, share):
    section, key, lo, hi = case
    value = lo + share * (hi - lo)
    text = BASE
    if key == "act_above_m":  # the hand-back threshold must stay below the start
        text = _with(text, "control", "act_below_m", lo / 2)
    cf = parse(_with(text, section, key, value))
    assert getattr(getattr(cf, section), key) == pytest.approx(value, rel=1e-15, abs=0)


@pytest.mark.parametrize("section, table, expected", [
    ("crane", {"rope_length": 5.0}, {"rope_min": 5.0, "rope_max": 5.0, "g": 9.81, "name": ""}),
    ("design", {"uncertainty": {"rope": 0.3}},
     {"rope_uncertainty": 0.3, "payload_uncertainty": 0.1}),
    ("controller", {"sample_time": 0.02}, {"sample_time": 0.02, "table_points": 8}),
])
def test_a_section_reads_its_table_alone_with_its_own_defaults(section, table, expected):
    kind = {"crane": sections.CraneSection, "design": sections.DesignSection,
            "controller": sections.ControllerSection}[section]
    got = kind.read(table)
    assert {k: getattr(got, k) for k in expected} == expected


def test_the_drive_reads_its_hoist_against_the_crane_it_is_given():
    crane = sections.CraneSection(4.0, 18.0)
    table = {"v_max": 1.0, "a_max": 0.5, "hoist_speed": 0.5, "hoist_accel": 0.25,
             "hoist_during_move": True}
    drive = sections.DriveSection.read(table, crane)
    assert drive.hoist_lengths == (18.0, 4.0) and drive.travel == pytest.approx(4.0)
    with pytest.raises(ConfigError, match=r"drive\.hoist_end_length must lie in the rope range "
                                          r"\[4, 18\] m"):
        sections.DriveSection.read({**table, "hoist_end_length": 2.0}, crane)


def test_a_correction_is_checked_against_the_rigs_modes_and_the_family():
    zv = sections.DesignSection(shaper="zv").family
    assert sections.CorrectionSection.read({"a2": 1.1}, 1, zv).factors == (1.1,)
    assert sections.CorrectionSection.read({"a1": 0.9, "a2": 1.1}, 2, zv).factors == (1.1, 0.9)
    with pytest.raises(ConfigError, match="list of 3 numbers"):
        sections.CorrectionSection.read({"factors": [1.0, 1.0]}, 3, zv)
    robust = next(f for f in FAMILIES.values() if f.needs_box)
    with pytest.raises(ConfigError, match="uncertainty box already covers"):
        sections.CorrectionSection.read({"a2": 1.1}, 1, robust)


def test_the_hook_is_checked_against_the_payloads_rig():
    point = sections.PayloadSection.read({"type": "point-mass"})
    with pytest.raises(ConfigError, match=r"hook\.mass does not apply to payload\.type = "
                                          r"'point-mass'"):
        sections.HookSection.read({"mass": 10.0}, point)
    hooked = sections.PayloadSection.read({"type": "hook-and-load", "mass": 100.0,
                                           "rigging": 2.0})
    with pytest.raises(ConfigError, match=r"hook\.mass is required"):
        sections.HookSection.read({}, hooked)
    assert sections.HookSection.read({"mass": 40.0}, hooked).mass == 40.0


def test_the_runways_are_checked_against_the_reference_move():
    ctl = sections.ControlSection.read({}, 12.0, None)
    assert ctl.runway(12.0) == (0.0, 12.0) and ctl.runway(-3.0) == (-3.0, 0.0)
    with pytest.raises(ConfigError, match="need drive.travel_y"):
        sections.ControlSection.read({"bridge_runway_min": 5.0, "bridge_runway_max": 1.0},
                                     12.0, None)
    with pytest.raises(ConfigError, match=r"bridge_runway_min must be < control\.bridge_runway_max"):
        sections.ControlSection.read({"bridge_runway_min": 5.0, "bridge_runway_max": 1.0},
                                     12.0, 8.0)
    assert sections.ControlSection.read({"bridge_runway_min": -1.0}, 12.0, 8.0) \
        .bridge_runway(8.0) == (-1.0, 8.0)


def test_the_rig_fields_join_the_payload_and_the_hook():
    cf = parse(BASE)
    assert cf.rig_fields() == {"length": 3.0, "mass": 2000.0, "hook_mass": 300.0}
    crane = cf.plant(11.0)
    assert math.isclose(float(crane.natural_frequencies()[0]), float(
        parse(BASE.replace("rope_length = { min = 4.0, max = 18.0 }", "rope_length = 11.0"))
        .plant().natural_frequencies()[0]), rel_tol=1e-12)
