"""IEC 61131-3 Structured Text of the rope-following shaper (the stream the drive's
controller shapes its moves with: ``antisway_push_rope`` of :mod:`antisway.export.c_shaper`,
:class:`antisway.shapers.following.FollowingStream`).

``FB_AntiswayShaper`` holds the stream's state and tables; the functions
``AntiswayFollowValue`` and ``AntiswayFollowIndex`` read its history. The arithmetic is the
C's, in the same order: ``LREAL`` throughout, ``LINT`` sample counters, no dynamic memory,
every loop a ``FOR`` with bounds fixed on entry. The names follow the IEC style: ``FB_`` for
the function block, PascalCase variables, upper-case constants.
"""
from __future__ import annotations

from .. import __version__
from ..cranefile.design import following_modes
from ..shapers.following import ADIABATIC_EXPONENT, FollowingStream
from .st_model import StPou, StVar, max_lreal

__all__ = ["shaper_pous", "SHAPER_BLOCK"]

#: The function block's name.
SHAPER_BLOCK = "FB_AntiswayShaper"

VALUE_BODY = """IF Pos < 0.0 THEN
    AntiswayFollowValue := 0.0;
    RETURN;
END_IF;
I := TRUNC_LINT(Pos);
F := Pos - LINT_TO_LREAL(I);
IF I >= Count - 1 THEN
    AntiswayFollowValue := Buf[Row, (Count - 1) MOD HISTORY];
    RETURN;
END_IF;
AntiswayFollowValue := Buf[Row, I MOD HISTORY] * (1.0 - F) + Buf[Row, (I + 1) MOD HISTORY] * F;
"""

INDEX_BODY = """Lo := Count - HISTORY;
Hi := Count - 1;
IF Lo < 0 THEN
    Lo := 0;
END_IF;
IF Target < Buf[Row, Lo MOD HISTORY] THEN
    AntiswayFollowIndex := -1.0;
    RETURN;
END_IF;
FOR Halving := 1 TO SEARCH_STEPS DO
    IF Hi - Lo > 1 THEN
        Mid := (Lo + Hi) / 2;
        IF Buf[Row, Mid MOD HISTORY] <= Target THEN
            Lo := Mid;
        ELSE
            Hi := Mid;
        END_IF;
    END_IF;
END_FOR;
A := Buf[Row, Lo MOD HISTORY];
B := Buf[Row, Hi MOD HISTORY];
IF B <= A THEN
    AntiswayFollowIndex := LINT_TO_LREAL(Lo);
    RETURN;
END_IF;
F := (Target - A) / (B - A);
IF F < 1.0 THEN
    AntiswayFollowIndex := LINT_TO_LREAL(Lo) + F;
ELSE
    AntiswayFollowIndex := LINT_TO_LREAL(Lo) + 1.0;
END_IF;
"""

BLOCK_BODY = """IF Restart THEN  (* the history dropped: the stream starts anew with this sample *)
    Count := 0;
END_IF;
N := Count;
IF Rope >= -MAX_LREAL AND Rope <= MAX_LREAL THEN  (* finite *)
    R := Rope;
ELSIF N > 0 THEN
    R := Buf[1, (N - 1) MOD HISTORY];
ELSE
    R := FOLLOW_ROPES[{fp_hi}];
END_IF;
IF R < FOLLOW_ROPES[0] THEN
    R := FOLLOW_ROPES[0];
END_IF;
IF R > FOLLOW_ROPES[{fp_hi}] THEN
    R := FOLLOW_ROPES[{fp_hi}];
END_IF;
(* each mode's frequency at R, linear between the table's ropes *)
K := 0;
FOR J := 0 TO {fp_hi} - 2 DO
    IF K = J AND FOLLOW_ROPES[J + 1] <= R THEN
        K := J + 1;
    END_IF;
END_FOR;
W := (R - FOLLOW_ROPES[K]) / (FOLLOW_ROPES[K + 1] - FOLLOW_ROPES[K]);
FOR M := 0 TO {nm_hi} DO
    Om[M] := (1.0 - W) * FOLLOW_OMEGA[K][M] + W * FOLLOW_OMEGA[K + 1][M];
END_FOR;
FOR M := 0 TO {nm_hi} DO
    IF N > 0 THEN
        Prev := Buf[2 + M, (N - 1) MOD HISTORY];
        Inc := 0.5 * (OmegaPrev[M] + Om[M]) * SAMPLE_TIME;
    ELSE
        Prev := 0.0;
        Inc := 0.0;
    END_IF;
    Buf[2 + M, N MOD HISTORY] := Prev + Inc;
    OmegaPrev[M] := Om[M];
END_FOR;
Speed := 0.0;
IF N > 0 THEN
    Speed := (R - Buf[1, (N - 1) MOD HISTORY]) / SAMPLE_TIME;
END_IF;
Buf[0, N MOD HISTORY] := Setpoint;
Buf[1, N MOD HISTORY] := R;
Count := N + 1;
Pos[0, 0] := LINT_TO_LREAL(N);
Wt[0, 0] := 1.0;
Cur := 0;
Terms := 1;
FOR M := 0 TO {nm_hi} DO
    Now := Buf[2 + M, N MOD HISTORY];
    Shift := 0.0;
    Nxt := 1 - Cur;
    Made := 0;
    FOR I := 0 TO {mi_hi} DO
        Shift := Shift + FOLLOW_AMP[M, I] * FOLLOW_PHASE[M, I];
    END_FOR;
    FOR J := 0 TO Terms - 1 DO
        P := Pos[Cur, J];
        Weight := Wt[Cur, J];
        Total := 0.0;
        Used := 0;
        IF P >= 0.0 THEN
            Th := AntiswayFollowValue(Buf := Buf, Row := 2 + M, Count := Count, Pos := P);
        ELSE
            Th := -1.0;
        END_IF;
        FOR I := 0 TO {mi_hi} DO
            A := FOLLOW_AMP[M, I];
            IF A <> 0.0 THEN
                Target := Th - FOLLOW_PHASE[M, I];
                IF P >= 0.0 THEN
                    Tau := AntiswayFollowIndex(Buf := Buf, Row := 2 + M, Count := Count, Target := Target);
                ELSE
                    Tau := -1.0;
                END_IF;
                IF WEIGHTING AND NOT ConstantAmplitudes THEN
                    Centre := Target + Shift;
                    IF Centre <= Now THEN
                        Reach := AntiswayFollowIndex(Buf := Buf, Row := 2 + M, Count := Count, Target := Centre);
                        IF NOT (Reach > 0.0) THEN
                            Reach := 0.0;
                        END_IF;
                        Lc := AntiswayFollowValue(Buf := Buf, Row := 1, Count := Count, Pos := Reach);
                    ELSE
                        Lc := R + Speed * (Centre - Now) / Om[M];
                    END_IF;
                    IF NOT (Lc > 1.0E-9) THEN
                        Lc := 1.0E-9;
                    END_IF;
                    A := A * EXPT(Lc, EXPONENT);
                END_IF;
                Reads[Used] := Tau;
                Amps[Used] := A;
                Total := Total + A;
                Used := Used + 1;
            END_IF;
        END_FOR;
        FOR I := 0 TO Used - 1 DO
            Pos[Nxt, Made] := Reads[I];
            Wt[Nxt, Made] := Weight * Amps[I] / Total;
            Made := Made + 1;
        END_FOR;
    END_FOR;
    Terms := Made;
    Cur := Nxt;
END_FOR;
Y := 0.0;
FOR J := 0 TO Terms - 1 DO
    Y := Y + Wt[Cur, J] * AntiswayFollowValue(Buf := Buf, Row := 0, Count := Count, Pos := Pos[Cur, J]);
END_FOR;
Shaped := Y;
"""


def _history_reader(name, history, rows, last_input, body, more_locals, constants):
    """One of the two functions reading the shaper's history ``Buf``."""
    buf = StVar("Buf", "LREAL", ((0, rows - 1), (0, history - 1)),
                comment="rows: set-points, ropes, each mode's phase")
    return StPou("FUNCTION", name, {
        "VAR_IN_OUT": (buf,),
        "VAR_INPUT": (StVar("Row", "DINT"), StVar("Count", "LINT", comment="samples pushed so far"),
                      last_input),
        "VAR": more_locals,
        "VAR CONSTANT": (StVar("HISTORY", "LINT", init=history),) + constants},
        body, returns="LREAL")


def shaper_pous(cf) -> list:
    """The rope-following shaper of a crane file as Structured Text POUs.

    Parameters
    ----------
    cf : CraneFile

    Returns
    -------
    list of StPou
        ``AntiswayFollowValue``, ``AntiswayFollowIndex`` and ``FB_AntiswayShaper``.
    """
    follow = following_modes(cf)
    if follow.ropes.size < 2:
        raise ValueError("the rope-following shaper's table needs two ropes at least")
    dt = cf.controller.sample_time
    n_modes, per_mode = follow.phases.shape
    history = FollowingStream(follow, dt).size
    rows = n_modes + 2
    name = (cf.crane.name or "a crane").replace("*)", "* )").replace("(*", "( *")
    lreal = lambda *names: tuple(StVar(n, "LREAL") for n in names)  # noqa: E731
    dint = lambda *names: tuple(StVar(n, "DINT") for n in names)  # noqa: E731
    value = _history_reader(
        "AntiswayFollowValue", history, rows, StVar("Pos", "LREAL"), VALUE_BODY,
        (StVar("I", "LINT"), StVar("F", "LREAL")), ())
    value = StPou(**{**value.__dict__, "comment": (
        "Row's history at fractional sample Pos (linear between samples; 0 before the first, "
        f"the newest past the newest). Generated by antisway {__version__} for {name}; do not edit.")})
    index = _history_reader(
        "AntiswayFollowIndex", history, rows, StVar("Target", "LREAL"), INDEX_BODY,
        (StVar("Lo", "LINT"), StVar("Hi", "LINT"), StVar("Mid", "LINT"), StVar("Halving", "DINT"))
        + lreal("A", "B", "F"),
        (StVar("SEARCH_STEPS", "DINT", init=int(history).bit_length() + 1),))
    index = StPou(**{**index.__dict__, "comment": (
        "The fractional sample at which Row's non-decreasing phase reaches Target; -1.0 before "
        "the history's first. A bisection of at most SEARCH_STEPS halvings. Generated by "
        f"antisway {__version__} for {name}; do not edit.")})
    fp, nm, mi, terms = follow.ropes.size, n_modes, per_mode, per_mode ** n_modes
    block = StPou("FUNCTION_BLOCK", SHAPER_BLOCK, {
        "VAR_INPUT": (StVar("Setpoint", "LREAL", comment="m/s or m: the stream to shape"),
                      StVar("Rope", "LREAL", comment="m, measured this cycle"),
                      StVar("ConstantAmplitudes", "BOOL",
                            comment="TRUE: no weighting for the rope's change (a position stream)"),
                      StVar("Restart", "BOOL",
                            comment="TRUE: the history is dropped first (the stream starts anew)")),
        "VAR_OUTPUT": (StVar("Shaped", "LREAL"),),
        "VAR CONSTANT": (
            StVar("SAMPLE_TIME", "LREAL", init=dt, comment="s"),
            StVar("HISTORY", "LINT", init=history),
            StVar("WEIGHTING", "BOOL", init=bool(follow.weighting)),
            StVar("EXPONENT", "LREAL", init=ADIABATIC_EXPONENT),
            max_lreal(),
            StVar("FOLLOW_ROPES", "LREAL", ((0, fp - 1),), follow.ropes, "m"),
            StVar("FOLLOW_OMEGA", "LREAL", ((0, fp - 1), (0, nm - 1)), follow.omegas, "rad/s",
                  nested=True),
            StVar("FOLLOW_PHASE", "LREAL", ((0, nm - 1), (0, mi - 1)), follow.phases, "rad"),
            StVar("FOLLOW_AMP", "LREAL", ((0, nm - 1), (0, mi - 1)), follow.amplitudes)),
        "VAR": (
            StVar("Buf", "LREAL", ((0, rows - 1), (0, history - 1)),
                  comment="rows: set-points, ropes, each mode's phase"),
            StVar("OmegaPrev", "LREAL", ((0, nm - 1),)),
            StVar("Count", "LINT", comment="samples pushed so far"),
            StVar("Pos", "LREAL", ((0, 1), (0, terms - 1))),
            StVar("Wt", "LREAL", ((0, 1), (0, terms - 1))),
            StVar("Om", "LREAL", ((0, nm - 1),)),
            StVar("Reads", "LREAL", ((0, mi - 1),)),
            StVar("Amps", "LREAL", ((0, mi - 1),)),
            StVar("N", "LINT"))
        + lreal("R", "W", "Prev", "Inc", "Speed", "Now", "Shift", "P", "Weight", "Th", "Total",
                "A", "Target", "Tau", "Centre", "Reach", "Lc", "Y")
        + dint("K", "M", "I", "J", "Cur", "Nxt", "Made", "Used", "Terms")},
        BLOCK_BODY.format(fp_hi=fp - 1, nm_hi=nm - 1, mi_hi=mi - 1),
        comment=(f"{SHAPER_BLOCK}: the rope-following input shaper for {name}. Generated by "
                 f"antisway {__version__}; do not edit. Call once every SAMPLE_TIME s with the "
                 "set-point to shape and the rope length measured this cycle (m; a reading that "
                 "is not finite counts as the last one, every reading is clamped to "
                 "FOLLOW_ROPES' range); send Shaped to the drive."))
    return [value, index, block]
