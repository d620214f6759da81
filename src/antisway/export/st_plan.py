"""The drive's planned moves in Structured Text (``feedforward = "plan"``): the tables'
lookup printed from its one source, and the planned stage of the controller block.

The lookup is :func:`~antisway.control.plan_kernels.plan_lookup` as
:mod:`antisway.export.one_source` prints it, ``AntiswayPlanLookup``, which holds the tables
(:attr:`~antisway.control.plan_tables.PlanTables.flat`) as its own constants, once. The
block's planned stage is the C's (:mod:`antisway.export.c_runtime`), statement for
statement: a move starts from rest on a new target with the hoist still and the design's
limits in force, plays its set-points, and at its end the shaper restarts where it
arrived; anything that interrupts it (a stop, a new target or mode, new limits, the hoist)
hands it to the shaper at the plan's speed.
"""
from __future__ import annotations

from ..control.plan_kernels import plan_lookup
from ..control.runtime import RuntimeDesign
from ..rope_following import FollowingStream
from .one_source import read, to_st
from .st_model import StVar

__all__ = ["PLAN_LOOKUP", "plan_pous", "plan_variables", "plan_body"]

#: The lookup's name in Structured Text.
PLAN_LOOKUP = "AntiswayPlanLookup"

#: The tables the lookup holds as its constants.
_TABLES = ("edges", "short_first", "short_count", "ramp_first", "ramp_count", "plan_len",
           "reach", "run0", "runs", "run_count", "run_at", "values")

_STAGE = """(* the planned move: started from rest on a new target, handed over when interrupted *)
Planning := FALSE;
PlanStill := Hoist[1] = 0.0 AND Hoist[3] = 0.0 AND (HoistFlags[1] = 0 OR HProf[10] <= TNow);
IF PlanOn THEN
    IF StopNow <> 0 OR Replan OR CmdFlags[0] <> 0 OR NOT PlanStill THEN
        (* handed to the shaper at the plan's speed: the stream's past filled at that speed *)
        PlanV := Su[1];
        FOR J := 0 TO FOLLOW_N - 1 DO
            Stream(Setpoint := -PlanV * SAMPLE_TIME * DINT_TO_LREAL(FOLLOW_N - 1 - J),
                Rope := RopeNext, ConstantAmplitudes := TRUE, Restart := J = 0);
        END_FOR;
        Origin := X - Stream.Shaped;
        Su[0] := Origin;
        LastS := Origin;
        RopeRateReset := TRUE;
        RopeRateSpeed := PlanV;
        PlanOn := FALSE;
        RefFlags[0] := 0;
        Replan := TRUE;
    ELSE
        Planning := TRUE;
    END_IF;
ELSIF Replan AND StopNow = 0 AND CmdFlags[0] = 0 AND PlanStill AND Su[1] = 0.0
        AND ABS(X - Su[0]) <= 1.0E-9 AND ABS(R) <= 1.0E-12 AND RestSamples > SETTLE_SAMPLES
        AND NOT WasActing AND VMaxNow = PLAN_V_MAX AND AMaxNow = PLAN_A_MAX
        AND PLAN_LO <= RopeNext AND RopeNext <= PLAN_HI THEN
    PlanAim := X - (D + 0.5 * R * SAMPLE_TIME);
    IF ABS(PlanAim - Aim[0]) > 1.0E-9 THEN
        Aim[0] := PlanAim;
    END_IF;
    RefFlags[1] := 0;
    PlanGoal := Cmd[0] + Lean;
    IF PlanGoal < RUNWAY_LO THEN
        PlanGoal := RUNWAY_LO;
    ELSIF PlanGoal > RUNWAY_HI THEN
        PlanGoal := RUNWAY_HI;
    END_IF;
    PlanGoal := PlanGoal + Aim[0];
    (* onto a runway end: the shaper, whose arrival the guard allows *)
    IF RUNWAY_LO + PLAN_ROOM <= PlanGoal AND PlanGoal <= RUNWAY_HI - PLAN_ROOM THEN
        IF AntiswayPlanLookup(choose := TRUE, m := 0, rope := RopeNext, distance := PlanGoal - X,
                dt := SAMPLE_TIME, points := PLAN_R, unit := PLAN_UNIT, block := PLAN_BLOCK,
                pick := PlanPick, scale := PlanScale) > 0.0 THEN
            PlanOn := TRUE;
            PlanK0 := Samples;
            Planning := TRUE;
            Replan := FALSE;
        END_IF;
    END_IF;
END_IF;
IF Planning THEN
    PlanM := LINT_TO_DINT(Samples - PlanK0) + 1;
    PlanRFf := AntiswayPlanLookup(choose := FALSE, m := PlanM, rope := RopeNext, distance := 0.0,
        dt := SAMPLE_TIME, points := PLAN_R, unit := PLAN_UNIT, block := PLAN_BLOCK,
        pick := PlanPick, scale := PlanScale);
    X := X + PlanRFf * SAMPLE_TIME;
    Su[0] := X;
    Su[1] := PlanRFf;
    LastS := X;
    RestSamples := 0;
    IF PlanM >= PlanPick[3] THEN  (* at rest: the shaper restarts where it arrived *)
        PlanOn := FALSE;
        Origin := X;
        Stream(Setpoint := 0.0, Rope := RopeNext, ConstantAmplitudes := TRUE, Restart := TRUE);
        RopeRateReset := TRUE;
        RopeRateSpeed := 0.0;
        Su[1] := 0.0;
        AntiswayProfilePlan(prof := Prof, t0 := TNow, s0 := X, u0 := 0.0, target := X,
            v := VMaxNow, a := AMaxNow);
        RefFlags[0] := 1;
        RestSamples := SETTLE_SAMPLES + 1;
    END_IF;
END_IF;
"""

#: The block's statements this module changes, and what they become.
_EDITS = (
    ("(* the rigid profile, one sample on *)\nReplan := AntiswayTrolleyReference(",
     _STAGE + "(* the rigid profile, one sample on *)\nIF NOT Planning THEN\n"
     "Replan := AntiswayTrolleyReference("),
    ("su := Su, prof := Prof, flags := RefFlags, aim := Aim);\nIF StopNow <> 2 THEN\n",
     "su := Su, prof := Prof, flags := RefFlags, aim := Aim);\nEND_IF;\nIF Planning THEN\n"
     "    RFf := PlanRFf;\nELSIF StopNow <> 2 THEN\n"),
    ("reset := RopeRateReset, reset_speed := 0.0, state := RopeRate);\n"
     "    RopeRateReset := FALSE;\n",
     "reset := RopeRateReset, reset_speed := RopeRateSpeed, state := RopeRate);\n"
     "    RopeRateReset := FALSE;\n    RopeRateSpeed := 0.0;\n"),
)


def plan_pous(rd: RuntimeDesign) -> list:
    """The planned moves' lookup for ``rd``'s tables, as one ``FUNCTION``.

    Parameters
    ----------
    rd : RuntimeDesign
        A design with planned moves (``rd.plan``).

    Returns
    -------
    list of StPou
    """
    f = rd.plan.flat
    return [to_st(read(plan_lookup), {"pick": 4, "scale": 2}, name=PLAN_LOOKUP,
                  constants={n: (f[n], 1) for n in _TABLES}, comment=(
                      "The planned moves' tables and their lookup: with choose, the fastest "
                      "move of distance m at rope m into pick and scale (1.0 if one was "
                      "chosen); else the set-point m samples into it, m/s."))]


def plan_variables(rd: RuntimeDesign) -> tuple:
    """The block's constants and state for the planned moves.

    Parameters
    ----------
    rd : RuntimeDesign

    Returns
    -------
    constants, state : tuple of StVar
    """
    pt = rd.plan
    constants = (
        StVar("PLAN_R", "DINT", init=int(pt.ropes.size), comment="the tables' ropes"),
        StVar("PLAN_BLOCK", "DINT", init=int(pt.block), comment="samples per block"),
        StVar("PLAN_UNIT", "LREAL", init=float(pt.unit), comment="m/s: a velocity's unit"),
        StVar("PLAN_V_MAX", "LREAL", init=float(pt.v_max), comment="m/s: the limits they hold"),
        StVar("PLAN_A_MAX", "LREAL", init=float(pt.a_max), comment="m/s2"),
        StVar("PLAN_LO", "LREAL", init=float(pt.edges[0]), comment="m: the ropes they cover"),
        StVar("PLAN_HI", "LREAL", init=float(pt.edges[-1]), comment="m"),
        StVar("PLAN_ROOM", "LREAL", init=float(pt.room),
              comment="m short of a runway end a planned move must end"),
        StVar("FOLLOW_N", "DINT", init=int(FollowingStream(rd.modes, rd.dt).size),
              comment="the shaper's history, samples"))
    state = (
        StVar("PlanOn", "BOOL", comment="a planned move under way"),
        StVar("PlanPick", "DINT", ((0, 3),), comment="its point, entry, cruise and samples"),
        StVar("PlanScale", "LREAL", ((0, 1),), comment="its velocities' signed scale, its stretch"),
        StVar("PlanK0", "LINT", comment="the cycle it started"),
        StVar("RopeRateSpeed", "LREAL", comment="m/s: the ideal load's speed at its restart"),
        StVar("Planning", "BOOL"), StVar("PlanStill", "BOOL"), StVar("PlanM", "DINT"),
        StVar("J", "DINT"),
        *(StVar(n, "LREAL") for n in ("PlanV", "PlanAim", "PlanGoal", "PlanRFf")))
    return constants, state


def plan_body(step_body: str) -> str:
    """The block's statements with the planned stage before the rigid profile.

    Parameters
    ----------
    step_body : str

    Returns
    -------
    str
    """
    for old, new in _EDITS:
        if step_body.count(old) != 1:
            raise ValueError("the block's statements do not hold the planned stage's place once")
        step_body = step_body.replace(old, new)
    return step_body
