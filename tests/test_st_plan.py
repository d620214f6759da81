"""``antisway export st`` with the planned moves (``feedforward = "plan"``): the block plays
the tables' moves as the Python controller and the C do, sample by sample, through a
planned move's end, a hand-over to the shaper mid-move, a stop and lowered limits; the
export writes the tables' lookup; two axes with planned moves are refused in one line."""
import math

import numpy as np
import pytest

from antisway.cli import main
from antisway.cranefile.reader import load
from antisway.control.from_file import runtime_design_of
from antisway.control.runtime import Inputs, RuntimeController
from antisway.control.runtime_simulation import run_runtime
from antisway.export.compiled import build_c_controller
from antisway.export.st_controller import CONTROLLER_BLOCK, controller_pous
from antisway.export.st_model import st_text
from antisway.export.st_plan import PLAN_LOOKUP
from antisway.export.st_shaper import shaper_pous
from gantry import HAS_CC, has, scratch
from st_eval import Program
from test_export_st_controller import FIELDS, _agree
from test_export_st import CONTROLLER_FILES, SHAPER_FILES, schema  # noqa: F401 (a fixture)
from test_plan_tables import PLANNED

#: One parse of the generated text for the module's tests.
pytestmark = pytest.mark.xdist_group("st_plan")


#: The planned moves' crane, hoisting between 8 and 10 m (two table ropes of each kind).
HOISTING = PLANNED.format(mass="mass = 1500.0", shaper="zvd", kind="offset",
                          control="plan_points = 2").replace(
    "rope_length = 10.0", "rope_length = { min = 8.0, max = 10.0 }").replace(
    "travel = 10.0", "travel = 10.0\nhoist_speed = 0.3\nhoist_accel = 0.2").replace(
    "sample_time = 0.01", "sample_time = 0.01\ntable_points = 2")


@pytest.fixture(scope="module")
def planned(tmp_path_factory):
    """The planned moves' crane (8-10 m of rope, 10 m of runway), its design, its block
    parsed and (with a compiler) its C."""
    folder = tmp_path_factory.mktemp("st-plan")
    (folder / "crane.toml").write_text(HOISTING)
    cf = load(folder / "crane.toml")
    rd = runtime_design_of(cf)
    program = Program(*(st_text(p) for p in shaper_pous(cf) + controller_pous(rd, "a test crane")))
    make = build_c_controller(cf, rd, scratch()) if HAS_CC else None
    return cf, rd, program, make, folder / "crane.toml"


#: When each planned move is handed to the shaper (a new target, the hoist, a stop), s.
HANDED = (17.0, 28.0, 42.0)


def _commands(k, t, s):
    """A planned move to its end; three more, handed to the shaper mid-move by a new target,
    by the hoist starting (the rope moving on after it) and by a shaped stop; then a move
    under a lowered speed limit (the shaper's: the tables hold the design's limits only)."""
    out = {"target": 4.0 if t < 14 else (8.0 if t < HANDED[0] else 6.0), "hoist_target": 10.0}
    if t >= 26:
        out["target"] = 2.0
        out["hoist_target"] = 8.5 if t >= HANDED[1] else 10.0
    if t >= 40:
        out["target"] = 7.0
    out["stop"] = 1 if HANDED[2] <= t < HANDED[2] + 0.5 else 0
    if t >= 52:
        out.update(target=4.0, v_max=0.5)
    return out


def _step(fb, inp):
    args = {name: int(getattr(inp, f)) if name in ("SwayAge", "Mode", "HoistMode", "Stop")
            else float(getattr(inp, f)) for f, name in FIELDS.items()}
    fb(**args)
    return fb["TrolleySetpoint"], fb["HoistSetpoint"], fb["Status"]


def test_planned_moves_agree_with_python_and_c(planned):
    cf, rd, program, make, _ = planned
    run = run_runtime(cf.plant(10.0), RuntimeController(rd, 1.0, 10.0), rd, 6600, _commands,
                      seed=3, start=1.0)
    inputs = run.inputs
    fb = program.instance(CONTROLLER_BLOCK)
    py = RuntimeController(rd, inputs[0].trolley, inputs[0].rope)
    c = make(inputs[0].trolley, inputs[0].rope) if make is not None else None
    got, want, want_c, playing = [], [], [], []
    for inp in inputs:
        got.append(_step(fb, inp))
        want.append(py.step(inp))
        playing.append(py.planned is not None)
        if c is not None:
            want_c.append(c.step(inp))
    got, want = np.array(got), np.array(want)
    _agree(got, want)
    if c is not None:
        _agree(got, np.array(want_c))
    # what the run went through: four planned moves, one played to its end, three handed
    # over, and a shaped move under the lowered limit
    playing = np.concatenate([[False], playing])
    starts = np.flatnonzero(playing[1:] & ~playing[:-1])
    ends = np.flatnonzero(playing[:-1] & ~playing[1:])
    t = np.arange(len(inputs)) * rd.dt
    assert len(starts) == 4 and len(ends) == 4, (t[starts], t[ends])
    assert np.allclose(t[ends[1:]], HANDED, atol=0.02), t[ends]
    assert np.ptp(run.rope[t > HANDED[1]]) > 1.0  # hoisted after its hand-over
    assert not playing[1:][t >= 52].any() and np.abs(got[t >= 52, 0]).max() > 0.1
    assert abs(run.trolley[-1] - 4.0) <= 1e-3 and has(got[-1:, 2].astype(int), "arrived").all()


def test_a_planned_move_ends_on_target_in_the_block(planned):
    """The block alone, on a drive that follows its set-points exactly: a planned move ends
    within 1e-9 m of the target, in the time the Python controller's plan takes."""
    cf, rd, program, _, _ = planned
    fb = program.instance(CONTROLLER_BLOCK)
    x, r, sent = 1.0, 0.0, []
    for k in range(1400):
        r_new, _, _ = _step(fb, Inputs(x, 10.0, target=6.5 if k == 0 else math.nan,
                                       hoist_target=10.0))
        x += 0.5 * (r + r_new) * rd.dt
        r = r_new
        sent.append(r_new)
    move = rd.plan.choose(10.0, 5.5)
    moving = np.flatnonzero(sent)
    assert abs(x - 6.5) <= 1e-9
    assert moving[-1] + 1 == move.samples - 1  # the last set-point that moves
    assert np.max(np.abs(np.diff(sent))) <= cf.drive.a_max * rd.dt + 1e-12


def test_export_st_writes_the_lookup_for_a_planned_file(planned, tmp_path, capsys, schema):
    """The export writes the lookup beside the block, says what the block moves by, and its
    PLCopen XML (the tables' values in it) validates against the official schema."""
    from lxml import etree

    path = planned[-1]
    out = tmp_path / "st"
    assert main(["export", "st", str(path), "--out", str(out)]) == 0
    assert sorted(p.name for p in out.glob("*.st")) == sorted(
        SHAPER_FILES + CONTROLLER_FILES + [f"{PLAN_LOOKUP}.st"])
    assert f"FUNCTION {PLAN_LOOKUP} : LREAL" in (out / f"{PLAN_LOOKUP}.st").read_text()
    assert "feedforward planned moves from tables" in capsys.readouterr().out
    doc = etree.parse(str(out / "antisway.xml"))
    assert schema.validate(doc), schema.error_log.last_error
    names = {p.get("name") for p in doc.findall(".//{http://www.plcopen.org/xml/tc6_0201}pou")}
    assert {PLAN_LOOKUP, CONTROLLER_BLOCK} <= names
