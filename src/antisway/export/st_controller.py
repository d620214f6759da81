"""IEC 61131-3 Structured Text of the runtime controller (:class:`antisway.control.RuntimeController`,
``antisway_control.c`` of :mod:`antisway.export.c_runtime`).

``FB_AntiswayController`` holds the controller's state, steps it once per call with that
cycle's readings and commands, and shapes with an ``FB_AntiswayShaper`` of
:mod:`antisway.export.st_shaper`. Its helpers are functions: the feedback tables at a rope
(``AntiswayTablesAt``, the tables as ``VAR CONSTANT`` arrays), the rigid profile
(``AntiswayProfilePlan``, ``AntiswayProfileAt``), a speed
ramp (``AntiswayRampSpeed``, ``AntiswayRampPosition``), the first mode's frequency
(``AntiswayOmega0``) and the observer's prediction and updates. Those printed from the one
source (:mod:`antisway.export.one_source`) are the same text the C and Python run; the
block's own arithmetic is the C's in the same order (:mod:`antisway.export.st_controller_body`);
``LREAL`` throughout, no dynamic memory, every loop a ``FOR`` with bounds fixed on entry.

For a crane with a bridge (:func:`crane_pous`), ``FB_AntiswayBridgeController`` is the same
block on the bridge's tables, and ``FB_AntiswayCrane`` steps both axes and the hoist as
``antisway_crane.c`` does (one stop, a fault stop of either axis stopping the other, a new
pair of targets moving both along the straight line to them).

With the MPC (``[control] controller = "mpc"``) the block also holds the MPC's solver,
printed from its one source, and builds its tables at start-up (:mod:`antisway.export.st_mpc`).
With the planned moves (``[control] feedforward = "plan"``) the block plays them from their
tables, whose lookup is printed from its one source (:mod:`antisway.export.st_plan`). Two
axes with planned moves have no Structured Text form yet, and are refused by
:func:`st_refusal`.
"""
from __future__ import annotations

import numpy as np

from .. import __version__

from ..control.encoder_kernels import rope_reading, trolley_reading
from ..control.hoist_kernel import hoist_step
from ..control.hold_kernels import hold_rate
from ..control.observer_kernels import kf_predict, kf_trolley, kf_update, nominal_step, tables_at
from ..control.profile import PROFILE_LAYOUT, ramp_position, ramp_speed, rigid_at, rigid_plan
from ..control.regulator_kernels import (first_omega, frame_swing, lqr_bounded, push_frame,
                                         regulated_error, stand_off)
from ..control.runtime import ROPE_RATE_SMOOTH, RUNTIME_STATUS, RUNWAY_SLACK, RuntimeDesign
from ..control.runtime_kernels import (accept_limits, commands, jerk_average, limit_setpoint,
                                       rope_rate_offset, stop_hold)
from ..control.runtime_laws import DAMPER, LqrLaw, MpcLaw, damper_lead
from ..control.trolley_kernel import trolley_reference
from ..control.two_axes import TwoAxisDesign
from .st_controller_body import CRANE_BODY, LQR_RATE, STEP_BODY
from .one_source import read, to_st
from .st_mpc import mpc_body, mpc_pous, mpc_variables
from .st_plan import plan_body, plan_pous, plan_variables
from .st_model import StPou, StVar, max_lreal
from .st_shaper import SHAPER_BLOCK

__all__ = ["controller_pous", "crane_pous", "st_refusal", "CONTROLLER_BLOCK", "BRIDGE_BLOCK",
           "CRANE_BLOCK", "STATUS_CONSTANTS"]

#: The function blocks' names: one axis's controller, the bridge's copy, both axes.
CONTROLLER_BLOCK = "FB_AntiswayController"
BRIDGE_BLOCK = "FB_AntiswayBridgeController"
CRANE_BLOCK = "FB_AntiswayCrane"

#: The status bits as DWORD constants: ``ST_<NAME>`` -> the bit of :data:`RUNTIME_STATUS`.
STATUS_CONSTANTS = {f"ST_{k.upper()}": v for k, v in RUNTIME_STATUS.items()}


#: The feedback laws the Structured Text block carries (the LQR's part is in its body; the
#: MPC's is :mod:`antisway.export.st_mpc`).
ST_LAWS = (LqrLaw.name, MpcLaw.name)


def st_refusal(law: str, plans: bool, two_axes: bool = False) -> str | None:
    """Why a runtime controller has no Structured Text form, in one line; None if it has.

    Parameters
    ----------
    law : {"lqr", "mpc"}
        Its feedback law.
    plans : bool
        Whether its feedforward is the planned moves' tables (``feedforward = "plan"``).
    two_axes : bool
        Whether it drives a bridge too (``[drive] travel_y``).

    Returns
    -------
    str or None
    """
    if law not in ST_LAWS:
        return (f"[control] controller = {law!r} has no Structured Text form (the block "
                f"carries {', '.join(ST_LAWS)}): antisway control runs it in Python only")
    if plans and two_axes:
        return ("[control] feedforward = 'plan' on two axes ([drive] travel_y) has no Structured "
                "Text form yet (one axis has): set feedforward = 'shaper' for the PLC, or use "
                "antisway export c")
    return None


def _lreal(*names):
    return tuple(StVar(n, "LREAL") for n in names)


def _dint(*names):
    return tuple(StVar(n, "DINT") for n in names)


def _lint(*names):
    return tuple(StVar(n, "LINT") for n in names)


def _bool(*names):
    return tuple(StVar(n, "BOOL") for n in names)


def _vec(name, n, comment=""):
    return StVar(name, "LREAL", ((0, n - 1),), comment=comment)


def _mat(name, n, m, comment=""):
    return StVar(name, "LREAL", ((0, n - 1), (0, m - 1)), comment=comment)


def _int_const(name, v, kind="DINT", comment=""):
    return StVar(name, kind, init=int(v), comment=comment)


def _real_const(name, v, comment=""):
    return StVar(name, "LREAL", init=float(v), comment=comment)


def _status_constants():
    return tuple(StVar(k, "DWORD", init=v) for k, v in STATUS_CONSTANTS.items())


def _stamp(name, what):
    return f"{what} Generated by antisway {__version__} for {name}; do not edit."


def _tables(rd: RuntimeDesign, name: str, function: str) -> StPou:
    """The function giving an axis's feedback tables at a rope length, named ``function``
    (:func:`~antisway.control.observer_kernels.tables_at`, the axis's tables its constants)."""
    d = rd.design
    ma, nl = d.n_states + 1, d.n_links
    flat = lambda a: np.asarray(a, float).reshape(-1)  # noqa: E731
    return to_st(read(tables_at), {"phi": ma * ma, "gam": ma, "k": ma - 1, "eq": ma - 1,
                                   "sway": nl, "load": nl, "qd": ma * ma, "weight": 1},
                 name=function, constants={
                     "ropes": (d.ropes, 1), "phi_t": (flat(d.Phi), ma), "gam_t": (flat(d.Gamma), ma),
                     "k_t": (flat(d.K), ma - 1), "eq_t": (flat(d.equilibrium), ma - 1),
                     "sway_t": (flat(d.sway_arms), nl), "load_t": (flat(d.load_arms), nl),
                     "qd_t": (flat(d.Qd), ma)},
                 comment=_stamp(name, (
                     "The feedback tables at rope length rope (m), linear between the table's "
                     "ropes (held at the ends); the result is the interval's left point.")))


def _helpers(rd: RuntimeDesign, name: str) -> list:
    """The functions the block calls, each with the constants it needs."""
    d = rd.design
    ma, nl = d.n_states + 1, d.n_links
    tables = _tables(rd, name, "AntiswayTablesAt")
    omega = to_st(read(first_omega), {}, name="AntiswayOmega0", constants={
        "ropes": (rd.modes.ropes, 1), "omegas": (rd.modes.omegas.reshape(-1), rd.modes.n_modes)},
        comment=_stamp(name, "The first swing mode's frequency at rope length rope, rad/s."))
    push = to_st(read(push_frame), {"win": rd.window_frames, "ring": 2}, name="AntiswayPushFrame",
                 comment=_stamp(name, "One sway frame kept in the ring (filled with the first)."))
    swing = to_st(read(frame_swing), {"win": rd.window_frames, "frames": 1},
                  name="AntiswayFrameSwing", comment=_stamp(name, (
                      "The swing's amplitude over the last period of sway frames (-1 until "
                      "there is one); their mean in frames[0].")))
    error = to_st(read(regulated_error), {"z": ma, "eq": ma - 1, "err": ma - 1},
                  name="AntiswayRegulatedError", comment=_stamp(name, "The regulated error."))
    lean = to_st(read(stand_off), {"sway": nl, "eq": ma - 1, "taken": 1}, name="AntiswayStandOff",
                 comment=_stamp(name, "The stand-off under a steady push, m (regulate = load)."))
    lqr = to_st(read(lqr_bounded), {"gain_k": ma - 1, "load": nl, "err": ma - 1, "damping": 1},
                name="AntiswayLqrBounded", comment=_stamp(name, (
                    "The LQR's ramp rate, or its saturated swing damper's, m/s2.")))
    held = to_st(read(hold_rate), {"load": nl, "err": ma - 1, "hold": 12}, name="AntiswayHoldRate",
                 comment=_stamp(name, (
                     "The set-point's rate while a quick stop is held, m/s2: the quickest "
                     "bang-bang plan that takes out the swing the stop left, then the "
                     "saturated swing damper.")))
    prof = {"prof": len(PROFILE_LAYOUT)}
    plan = to_st(read(rigid_plan), prof, name="AntiswayProfilePlan", comment=_stamp(name, (
        "The fastest rigid move within speed v (m/s) and acceleration a (m/s2) from position "
        "s0 and speed u0 at time t0 to rest at target, into prof (t0 s, s0 m, u0 m/s, target "
        "m, three accelerations m/s2, three durations s, end s); TRUE.")))
    at = to_st(read(rigid_at), prof, name="AntiswayProfileAt", comment=_stamp(
        name, "The profile's position at time tq (m), or its speed (m/s)."))
    ramp = to_st(read(ramp_speed), {}, name="AntiswayRampSpeed", comment=_stamp(name, (
        "One sample of the speed u ramped toward request at a, m/s.")))
    ramp_at = to_st(read(ramp_position), {}, name="AntiswayRampPosition", comment=_stamp(name, (
        "The position at the end of that sample from s, m.")))
    predict = to_st(read(kf_predict), {"z": ma, "p": ma * ma, "phi": ma * ma, "gam": ma,
                                       "qd": ma * ma, "z1": ma, "tmp": ma * ma, "p1": ma * ma},
                    name="AntiswayKfPredict", scratch=("z1", "tmp", "p1"), comment=_stamp(
                        name, "The observer's state z and covariance p predicted one sample on."))
    update = to_st(read(kf_update), {"z": ma, "p": ma * ma, "row": ma, "ph": ma},
                   name="AntiswayKfUpdate", scratch=("ph",), comment=_stamp(
                       name, "The observer updated with one measurement y of row . z."))
    trolley = to_st(read(kf_trolley), {"z": ma, "p": ma * ma, "row": ma, "ph": ma},
                    name="AntiswayTrolleyUpdate", scratch=("row", "ph"), comment=_stamp(name, (
                        "The observer updated with a trolley reading y if it is valid.")))
    reference = to_st(read(trolley_reference), {"su": 2, "prof": len(PROFILE_LAYOUT), "flags": 2,
                                                "aim": 1, "brake": len(PROFILE_LAYOUT)},
                      name="AntiswayTrolleyReference", scratch=("brake",), comment=_stamp(name, (
                          "One sample of the trolley's rigid reference; whether to plan anew.")))
    hoist = to_st(read(hoist_step), {"hz": 4, "hm": 2, "prof": len(PROFILE_LAYOUT),
                                     "brake": len(PROFILE_LAYOUT)}, name="AntiswayHoistStep",
                  scratch=("brake",), comment=_stamp(name, (
                      "One sample of the hoist: its state hz, hm and profile prof one sample "
                      "on; 1 when a command was refused.")))
    rope = to_st(read(rope_reading), {"rope": 4}, name="AntiswayRopeReading",
                 comment=_stamp(name, "The rope encoder's reading judged (0 good, 1 bad, 2 a jump)."))
    x = to_st(read(trolley_reading), {"x": 4, "fault": 1, "out": 4}, name="AntiswayTrolleyReading",
              comment=_stamp(name, "The trolley encoder's reading judged, and the fault stop."))
    said = to_st(read(commands), {"cmd": 2, "flags": 2, "said": 4}, name="AntiswayCommands",
                 comment=_stamp(name, "The commands taken; the operator's speed asked for, m/s."))
    jerk = to_st(read(jerk_average), {"buf": rd.jerk_samples}, name="AntiswayJerkAverage",
                 comment=_stamp(name, "The set-point sent: the average of the last n, m/s."))
    nominal = to_st(read(nominal_step), {"phi": ma * ma, "gam": ma, "zn": ma - 1, "held": 1,
                                             "zn1": ma - 1},
                    name="AntiswayNominalStep", scratch=("zn1",), comment=_stamp(
                        name, "The nominal chain one sample on, or at rest."))
    return [tables, omega, push, swing, error, lean, lqr, held, plan, at, ramp, ramp_at, hoist,
            rope, x, said, jerk, predict, update, trolley, nominal, reference]


def _block(rd: RuntimeDesign, name: str, block: str = CONTROLLER_BLOCK,
           tables: str = "AntiswayTablesAt", prefix: str = "Antisway") -> StPou:
    d = rd.design
    ma, nl = d.n_states + 1, d.n_links
    sway = d.sensors.sway
    hn = (sway.delay_samples(d.dt) if sway is not None else 0) + 1
    constants = _block_constants(rd, ma, hn)
    state = _block_state(rd, ma, hn)
    scratch = _block_scratch(ma, nl)
    inputs, outputs = _block_io(d)
    body = STEP_BODY
    if rd.law == "mpc":
        more_constants, more_state = mpc_variables(rd)
        constants, state = constants + more_constants, state + more_state
        body = mpc_body(body, LQR_RATE, prefix)
    if rd.plan is not None:
        more_constants, more_state = plan_variables(rd)
        constants, state = constants + more_constants, state + more_state
        body = plan_body(body)
    law = {"lqr": "the scheduled LQR", "mpc": "the constrained MPC"}[rd.law]
    return StPou("FUNCTION_BLOCK", block, {
        "VAR_INPUT": inputs, "VAR_OUTPUT": outputs, "VAR": state + scratch,
        "VAR CONSTANT": constants}, body.replace("AntiswayTablesAt(", f"{tables}("), comment=(
            f"{block}: the runtime anti-sway controller for {name} (feedforward "
            f"{'by planned moves from tables, else ' if rd.plan is not None else ''}"
            f"through the rope-following shaper, {law} on a delayed-frame observer, "
            f"the drive's limits last). Generated by antisway {__version__}; do not edit. Call "
            f"once every SAMPLE_TIME s; the first call with finite readings (Rope > 0) starts "
            "it, and until then it sends 0.0 with ST_FAULT_STOP. A PLC needs no NaN: hold "
            "Target and HoistTarget, send the limits in force, SwayAge -1 without a frame. A "
            "NaN that arrives anyway is taken as in the C: a missing reading or no new command."))


def _block_constants(rd: RuntimeDesign, ma: int, hn: int) -> tuple:
    """The controller block's constants: the status bits, the design's sizes, limits,
    thresholds and the sensor's timing."""
    d = rd.design
    sway = d.sensors.sway
    nl, xi = d.n_links, d.x_index
    window, jerk = rd.window_frames, rd.jerk_samples
    return _status_constants() + (
        _real_const("SAMPLE_TIME", d.dt, "s: call the block this often"), max_lreal(),
        _int_const("MA", ma, comment="the observer's states"), _int_const("NL", nl),
        _int_const("XI", xi, comment="the trolley's state"),
        _int_const("NP", d.ropes.size, comment="the design's table ropes"),
        _int_const("HN", hn, "LINT", "samples kept for late frames"),
        _int_const("WINDOW", window, comment="sway frames judged"),
        _int_const("FP", rd.modes.ropes.size, comment="the shaper's table ropes"),
        _int_const("NM", rd.modes.n_modes, comment="and modes"),
        _int_const("JERK", jerk, "LINT", "set-points averaged before they are sent"),
        _real_const("V_MAX", d.drive.v_max, "m/s"), _real_const("A_MAX", d.drive.a_max, "m/s2"),
        _real_const("V_FLOOR", rd.v_floor, "m/s: the lowest speed limit accepted"),
        _real_const("A_FLOOR", rd.a_floor, "m/s2: the lowest acceleration limit accepted"),
        _real_const("RUNWAY_LO", rd.runway[0], "m"), _real_const("RUNWAY_HI", rd.runway[1], "m"),
        _real_const("RUNWAY_SLACK", RUNWAY_SLACK, "m: how far past an end a braking trolley may rest"),
        _real_const("ROPE_LO", rd.rope_range[0], "m"), _real_const("ROPE_HI", rd.rope_range[1], "m"),
        _real_const("HOIST_V", rd.hoist_v, "m/s (0: the hoist is not commanded)"),
        _real_const("HOIST_A", rd.hoist_a, "m/s2"),
        _real_const("SPEED_FACTOR", rd.speed_factor), _real_const("ACCEL_FACTOR", rd.accel_factor),
        StVar("ROPE_PLANNED", "BOOL", init=rd.rope_source == "planned",
              comment="the shaper follows the hoist's profile, not the encoder"),
        _real_const("FROZEN_TRAVEL", rd.frozen_travel, "m"),
        _real_const("POSITION_TIMEOUT", rd.position_timeout, "s"),
        _real_const("ROPE_JUMP", rd.rope_jump, "m"), _real_const("ROPE_RESYNC", rd.rope_resync, "s"),
        _real_const("SWAY_MAX", rd.sway_max, "the sensor's unit"),
        _real_const("ROPE_MARGIN", rd.rope_margin, "m"),
        _real_const("RUNWAY_MARGIN", rd.runway_margin, "m"),
        StVar("SWAY_ANGLE", "BOOL", init=sway is not None and sway.kind == "angle"),
        _int_const("FROZEN_FRAMES", rd.frozen_frames, "LINT"),
        StVar("CHECK_FROZEN_SWAY", "BOOL", init=bool(
            sway is not None and rd.frozen_frames > 0 and sway.noise > sway.quantum)),
        _real_const("ARRIVE_TOL", rd.arrive_tol, "m"),
        _real_const("ROPE_RATE_SMOOTH", ROPE_RATE_SMOOTH, "s: the rope's-rate offset's lag"),
        StVar("ACT", "BOOL", init=bool(rd.acts), comment="the regulator may act"),
        StVar("HAS_SWAY", "BOOL", init=sway is not None),
        _real_const("ACT_ABOVE", rd.act_above, "m"), _real_const("ACT_BELOW", rd.act_below, "m"),
        _real_const("HOLD_BAND", rd.hold_band, "m: a held quick stop's damping, either way of its rest"),
        _real_const("DRIVE_LAG", d.drive.lag, "s: the drive's declared lag (the hold's plan)"),
        _real_const("DAMPER_GAIN", DAMPER["gain"], "the LQR's swing damper, per rad/s"),
        _real_const("DAMPER_RETURN", DAMPER["return"]), _real_const("DAMPER_EXIT", DAMPER["exit"]),
        _real_const("DAMPER_TRACK", DAMPER["track"], "1/s"), _real_const("DAMPER_LEAD", damper_lead(d), "s"),
        StVar("REGULATE_LOAD", "BOOL", init=rd.regulate == "load"),
        _real_const("SWAY_VAR", sway.variance if sway is not None else 1.0),
        _real_const("TROLLEY_VAR", d.sensors.trolley_variance, "m2"),
        _int_const("FRAME_SAMPLES", sway.frame_samples(d.dt) if sway is not None else 0, "LINT"),
        _int_const("DELAY", sway.delay_samples(d.dt) if sway is not None else 0, "LINT"),
        _int_const("SETTLE_SAMPLES", rd.settle_samples, "LINT",
                   "the shaper drained, at the longest rope"))


def _block_state(rd: RuntimeDesign, ma: int, hn: int) -> tuple:
    """The controller block's state, kept from cycle to cycle."""
    window, jerk = rd.window_frames, rd.jerk_samples
    prof = ((0, 10),)
    return (
        StVar("Stream", SHAPER_BLOCK, comment="shapes the profile's position"),
        *_bool("Started"), *_lint("Samples"),
        StVar("VMaxNow", "LREAL", comment="m/s: the limits in force"), *_lreal("AMaxNow"),
        *_lreal("Origin", "X", "R", "D", "LastS"),
        StVar("Su", "LREAL", ((0, 1),), comment="the rigid reference: m, m/s"),
        StVar("RopeRate", "LREAL", ((0, 3),), comment=(
            "AntiswayRopeRateOffset's: the ideal load m, m/s, the offset m, the last shaped m")),
        StVar("RopeRateReset", "BOOL", comment="the ideal load restarts next cycle, at rest"),
        StVar("RefFlags", "DINT", ((0, 1),), comment=(
            "1: its profile planned; 1: the stand-off taken anew (plan to it)")),
        StVar("Aim", "LREAL", ((0, 0),), comment=(
            "m: the profile aims past the goal by the travel the limiter cut")),
        StVar("Cmd", "LREAL", ((0, 1),), comment="the target in force m, the stop's direction"),
        StVar("CmdFlags", "DINT", ((0, 1),), comment="the mode in force, the stop in force"),
        StVar("Lean", "LREAL", comment="m: the stand-off under a push (regulate = load)"),
        StVar("Sent", "LREAL", comment="m/s: the set-point sent"),
        StVar("JerkBuf", "LREAL", ((0, jerk - 1),)),
        *_bool("WasHoisting", "WasActing", "WasEngaged", "SwingSeen", "SwayLastOk"),
        StVar("LqrDamping", "DINT", ((0, 0),), comment="1: the LQR's rate passed the limit, its damper acts"),
        StVar("LimFlag", "DINT", ((0, 0),), comment="the limiter cut the request"),
        StVar("LimitsNew", "LREAL", ((0, 1),), comment="limits taken this cycle"),
        StVar("Code", "DINT", comment="the limits kernel's answer"),
        *_lint("SwaySame", "RestSamples", "SwayAgeNow"),
        StVar("Prof", "LREAL", prof, comment="the trolley's rigid profile"),
        StVar("Hoist", "LREAL", ((0, 3),), comment=(
            "the hoist's reference m, its speed m/s, its target m, the set-point sent m/s")),
        StVar("HoistFlags", "DINT", ((0, 1),), comment="the hoist mode in force; 1: a profile planned"),
        StVar("HProf", "LREAL", prof, comment="the hoist's rigid profile"),
        StVar("RopeEnc", "LREAL", ((0, 3),), comment=(
            "the rope encoder's monitor: the estimate m, the last good reading m, the travel "
            "while it stood still m, the time off the prediction s")),
        StVar("TrolleyEnc", "LREAL", ((0, 3),), comment=(
            "the trolley encoder's: the last good reading m, the travel while it stood still m, "
            "the time bad s, the time good s")),
        StVar("Fault", "DINT", ((0, 0),), comment="1: the position timeout's fault stop"),
        *_lreal("SwayLast"),
        StVar("Win", "LREAL", ((0, window - 1),), comment="the sway frames less the nominal swing"),
        StVar("Hold", "LREAL", ((0, 11),), comment=(
            "the quick stop's hold: 1 held, where the trolley stopped m, the ends held to m; "
            "the damping's phase, its time s, its plan (T s, sign, two switches s) and the limits it was made for")),
        StVar("WinRing", "DINT", ((0, 1),), comment=(
            "the next slot; the frames since the last move (-1 before the first frame)")),
        _vec("Z", ma, "the observer's state"), _vec("Cov", ma * ma, "and covariance, row after row"),
        _mat("HistZ", hn, ma),
        _mat("HistCov", hn, ma * ma),
        StVar("HistY", "LREAL", ((0, hn - 1),)), StVar("HistYOk", "BOOL", ((0, hn - 1),)),
        StVar("HistRope", "LREAL", ((0, hn - 1),)), StVar("HistAlpha", "LREAL", ((0, hn - 1),)),
        StVar("HistNom", "LREAL", ((0, hn - 1),)),
        _vec("Zn", ma - 1, "the nominal swing the feedforward leaves"),
        StVar("NomHeld", "DINT", ((0, 0),), comment=(
            "1: the regulator has acted, and the load has not been calm since")))


def _block_scratch(ma: int, nl: int) -> tuple:
    """The controller block's scratch variables, each cycle's own."""
    return (
        StVar("St", "DWORD"),
        _vec("TabPhi", ma * ma, "row after row"), _vec("TabGamma", ma), _vec("TabK", ma - 1),
        _vec("TabEq", ma - 1), _vec("TabSway", nl), _vec("TabLoad", nl),
        _vec("TabQd", ma * ma, "row after row"), _vec("TabW", 1),
        _vec("Zf", ma), _vec("Pf", ma * ma), _vec("Row", ma), _vec("Err", ma - 1),
        *_lreal("TNow", "Request", "RopeNow", "Xr", "Fv", "Fa", "Goal",
                "RopeNext", "Shaped", "XNext", "RFf", "Nom", "Frames",
                "Sw", "Rate", "HeldRate", "RReq",
                "RNew", "Alpha", "Un"),
        _vec("FrameMean", 1), StVar("Taken", "DINT", ((0, 0),)),
        StVar("Judged", "DINT", ((0, 3),)), StVar("Said", "DINT", ((0, 3),)),
        *_bool("Replan", "XOk", "Onset", "Hoisting", "Moving", "Fused",
               "FrameOk", "Engaged", "Held", "Acting", "Limited"),
        *_lreal("LimLo", "LimHi"),
        *_dint("StopNow", "StopLim", "A", "I", "Hi", "Hc", "Hp", "Hq"),
        *_lint("Age", "Jc", "Q"))


def _block_io(d) -> tuple:
    """(inputs, outputs) of the controller block."""
    inputs = (
        StVar("Trolley", "LREAL", comment="m, the trolley encoder"),
        StVar("Rope", "LREAL", comment="m, the rope encoder"),
        StVar("Sway", "LREAL", comment="a sway frame arriving this cycle (m or rad)"),
        StVar("SwayAge", "DINT", init=-1, comment="cycles since its capture; -1: no frame this cycle"),
        StVar("Mode", "DINT", comment="0 to Target, 1 at the operator's Speed"),
        StVar("Target", "LREAL", comment="m"),
        StVar("Speed", "LREAL", comment="m/s, the operator's request"),
        StVar("HoistMode", "DINT", comment="0 to HoistTarget, 1 at HoistSpeed"),
        StVar("HoistTarget", "LREAL", comment="m"), StVar("HoistSpeed", "LREAL", comment="m/s"),
        StVar("Stop", "DINT", comment="0 run, 1 stop shaped, 2 stop now; any other: 1"),
        StVar("VMax", "LREAL", init=float(d.drive.v_max), comment="m/s, the speed limit in force"),
        StVar("AMax", "LREAL", init=float(d.drive.a_max),
              comment="m/s2, the acceleration limit in force"))
    return inputs, (
        StVar("TrolleySetpoint", "LREAL", comment="m/s, to the trolley drive"),
        StVar("HoistSetpoint", "LREAL", comment="m/s, to the hoist drive"),
        StVar("Status", "DWORD", comment="the ST_ bits"),
        StVar("ModeInForce", "DINT", comment="the mode in force after this cycle"),
        StVar("TargetInForce", "LREAL", comment="m, the target in force"),
        StVar("ProfilePosition", "LREAL", comment="m, where the rigid profile is"))


def controller_pous(rd: RuntimeDesign, name: str = "a crane") -> list:
    """The runtime controller of ``rd`` as Structured Text POUs (without the shaper's, which
    :func:`antisway.export.st_shaper.shaper_pous` gives).

    Parameters
    ----------
    rd : RuntimeDesign
        A design :func:`st_refusal` accepts.
    name : str
        The crane's name, for the comments.

    Returns
    -------
    list of StPou
        The helper functions, then ``FB_AntiswayController``.

    Raises
    ------
    ValueError
        The design has no Structured Text form (:func:`st_refusal`'s line).
    """
    why = st_refusal(rd.law, rd.plan is not None)
    if why is not None:
        raise ValueError(why)
    name = name.replace("*)", "* )").replace("(*", "( *")
    mpc = mpc_pous(rd) if rd.law == "mpc" else []
    limit = to_st(read(limit_setpoint), {"limited": 1}, name="AntiswayLimitSetpoint")
    hold = to_st(read(stop_hold), {"hold": 12}, name="AntiswayStopHold")
    limits = to_st(read(accept_limits), {"limits": 2}, name="AntiswayAcceptLimits")
    rate = to_st(read(rope_rate_offset), {"state": 4}, name="AntiswayRopeRateOffset")
    plans = plan_pous(rd) if rd.plan is not None else []
    return _helpers(rd, name) + [limit, limits, hold, rate] + mpc + plans + [_block(rd, name)]


def _crane_block(design: TwoAxisDesign, name: str) -> StPou:
    x, y = design.trolley, design.bridge
    pair = lambda a, b, n, c: StVar(n, "LREAL", ((0, 1), (0, 1)), [a, b], c, nested=True)  # noqa: E731
    constants = _status_constants() + (max_lreal(),
        pair([x.design.drive.v_max, x.design.drive.a_max], [y.design.drive.v_max, y.design.drive.a_max],
             "FULL", "each axis's (v_max m/s, a_max m/s2), x then y"),
        pair([x.v_floor, x.a_floor], [y.v_floor, y.a_floor], "FLOOR", "the lowest limits in force"),
        pair(list(x.runway), list(y.runway), "RUNWAY", "m"))
    inputs = (
        StVar("Trolley", "LREAL", comment="m, the trolley encoder (x)"),
        StVar("Bridge", "LREAL", comment="m, the bridge encoder (y)"),
        StVar("Rope", "LREAL", comment="m, the rope encoder"),
        StVar("SwayX", "LREAL", comment="the sway frame arriving this cycle, along x"),
        StVar("SwayY", "LREAL", comment="and along y"),
        StVar("SwayAge", "DINT", init=-1, comment="cycles since its capture; -1: no frame"),
        StVar("Mode", "DINT", comment="0 to the targets, 1 at the operator's speeds (both axes)"),
        StVar("TargetX", "LREAL", comment="m"), StVar("TargetY", "LREAL", comment="m"),
        StVar("SpeedX", "LREAL", comment="m/s"), StVar("SpeedY", "LREAL", comment="m/s"),
        StVar("HoistMode", "DINT", comment="0 to HoistTarget, 1 at HoistSpeed"),
        StVar("HoistTarget", "LREAL", comment="m"), StVar("HoistSpeed", "LREAL", comment="m/s"),
        StVar("Stop", "DINT", comment="0 run, 1 stop shaped, 2 stop now (both axes); any other: 1"))
    outputs = (
        StVar("TrolleySetpoint", "LREAL", comment="m/s, to the trolley drive"),
        StVar("BridgeSetpoint", "LREAL", comment="m/s, to the bridge drive"),
        StVar("HoistSetpoint", "LREAL", comment="m/s, to the hoist drive"),
        StVar("StatusX", "DWORD", comment="the trolley's ST_ bits"),
        StVar("StatusY", "DWORD", comment="the bridge's ST_ bits"))
    state = (
        StVar("X", CONTROLLER_BLOCK, comment="the trolley's controller"),
        StVar("Y", BRIDGE_BLOCK, comment="the bridge's"),
        StVar("Started", "BOOL"),
        StVar("Targets", "LREAL", ((0, 1),), comment="m: the pair the line's limits are for"),
        StVar("TargetsSet", "BOOL"),
        StVar("Limits", "LREAL", ((0, 1), (0, 1)), comment="each axis's (v, a) in force",
              nested=True),
        StVar("Faulted", "BOOL", comment="an axis's fault stop in the last cycle"),
        *_dint("ModeX"), *_lreal("TargetInX", "TargetInY", "PosX", "PosY"),
        StVar("Share", "LREAL", ((0, 1),)),
        *_dint("StopNow", "ModeNow", "I"),
        *_lreal("Tx", "Ty", "Dx", "Dy", "Dist", "VPath", "APath", "Vl", "Al"),
        *_bool("VSet", "ASet"))
    return StPou("FUNCTION_BLOCK", CRANE_BLOCK, {
        "VAR_INPUT": inputs, "VAR_OUTPUT": outputs, "VAR": state, "VAR CONSTANT": constants},
        CRANE_BODY, comment=(
            f"{CRANE_BLOCK}: both travel axes and the hoist of {name}. Generated by antisway "
            f"{__version__}; do not edit. Call once every SAMPLE_TIME s of the axes' blocks; "
            "send the set-points to the trolley, bridge and hoist drives. A stop stops both "
            "axes; a fault stop of either stops the other from the next cycle; a new pair of "
            "targets moves both axes along the straight line to them, ending together, each "
            "within its own limits. Each axis has its own status word."))


def crane_pous(design: TwoAxisDesign, name: str = "a crane") -> list:
    """Both travel axes' runtime controllers and the block stepping them together, as
    Structured Text POUs (without the shaper's).

    Parameters
    ----------
    design : TwoAxisDesign
        Both axes' designs, each one :func:`st_refusal` accepts.
    name : str

    Returns
    -------
    list of StPou
        The trolley's (:func:`controller_pous`), the bridge's tables and block, then
        ``FB_AntiswayCrane``.
    """
    x, y = design.trolley, design.bridge
    if x.modes.ropes.tobytes() != y.modes.ropes.tobytes() or \
            x.modes.omegas.tobytes() != y.modes.omegas.tobytes():
        raise ValueError("the axes' rope-following shapers differ: both must shape with the "
                         "crane's one shaper")
    why = st_refusal(y.law, x.plan is not None or y.plan is not None, two_axes=True)
    if why is not None:
        raise ValueError(why)
    pous = controller_pous(x, name)
    name = name.replace("*)", "* )").replace("(*", "( *")
    mpc = mpc_pous(y, "AntiswayBridge") if y.law == "mpc" else []
    return pous + [_tables(y, name, "AntiswayBridgeTablesAt"), *mpc,
                   _block(y, name, BRIDGE_BLOCK, "AntiswayBridgeTablesAt", "AntiswayBridge"),
                   _crane_block(design, name)]
