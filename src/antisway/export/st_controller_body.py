"""The statements of the runtime controller's Structured Text (:mod:`antisway.export.st_controller`):
``antisway_control.c``'s arithmetic (:mod:`antisway.export.c_runtime`) in the same order, each
C ``x += e`` written ``X := X + (e)`` so that it rounds alike. ST names are not case
sensitive, so the C's ``S``/``s``, ``H``/``h`` and ``P``/``p`` have names of their own here.
"""
from __future__ import annotations

__all__ = ["TABLES_BODY", "OMEGA_BODY", "PLAN_BODY", "AT_BODY", "SPEED_BODY", "PREDICT_BODY",
           "UPDATE_BODY", "TROLLEY_UPDATE_BODY", "STEP_BODY", "CRANE_BODY"]

#: AntiswayTablesAt: the feedback tables at a rope length, linear between the table's ropes.
TABLES_BODY = """I := 0;
W := 0.0;
IF NP > 1 THEN
    FOR J := 0 TO NP - 2 DO  (* the last table rope at or below Rope *)
        IF I = J AND T_ROPES[J + 1] <= Rope THEN
            I := J + 1;
        END_IF;
    END_FOR;
    IF I > NP - 2 THEN
        I := NP - 2;
    END_IF;
    W := (Rope - T_ROPES[I]) / (T_ROPES[I + 1] - T_ROPES[I]);
    IF W < 0.0 THEN
        W := 0.0;
    ELSIF W > 1.0 THEN
        W := 1.0;
    END_IF;
END_IF;
Weight := W;
FOR A := 0 TO MA - 1 DO
    FOR B := 0 TO MA - 1 DO
        IF NP = 1 THEN
            Phi[A, B] := T_PHI[0][A][B];
            Qd[A, B] := T_QD[0][A][B];
        ELSE
            Phi[A, B] := T_PHI[I][A][B] * (1.0 - W) + T_PHI[I + 1][A][B] * W;
            Qd[A, B] := T_QD[I][A][B] * (1.0 - W) + T_QD[I + 1][A][B] * W;
        END_IF;
    END_FOR;
    IF NP = 1 THEN
        Gamma[A] := T_GAMMA[0][A];
    ELSE
        Gamma[A] := T_GAMMA[I][A] * (1.0 - W) + T_GAMMA[I + 1][A] * W;
    END_IF;
END_FOR;
FOR A := 0 TO MA - 2 DO
    IF NP = 1 THEN
        Gain[A] := T_K[0][A];
        Eq[A] := T_EQ[0][A];
    ELSE
        Gain[A] := T_K[I][A] * (1.0 - W) + T_K[I + 1][A] * W;
        Eq[A] := T_EQ[I][A] * (1.0 - W) + T_EQ[I + 1][A] * W;
    END_IF;
END_FOR;
FOR A := 0 TO NL - 1 DO
    IF NP = 1 THEN
        SwayArm[A] := T_SWAY[0][A];
    ELSE
        SwayArm[A] := T_SWAY[I][A] * (1.0 - W) + T_SWAY[I + 1][A] * W;
    END_IF;
    IF NP = 1 THEN
        LoadArm[A] := T_LOAD[0][A];
    ELSE
        LoadArm[A] := T_LOAD[I][A] * (1.0 - W) + T_LOAD[I + 1][A] * W;
    END_IF;
END_FOR;
AntiswayTablesAt := I;
"""

#: AntiswayOmega0: the first mode's frequency at a rope length, rad/s.
OMEGA_BODY = """R := Rope;
IF R < F_ROPES[0] THEN
    R := F_ROPES[0];
ELSIF R > F_ROPES[FP - 1] THEN
    R := F_ROPES[FP - 1];
END_IF;
K := 0;
FOR J := 0 TO FP - 3 DO
    IF K = J AND F_ROPES[J + 1] <= R THEN
        K := J + 1;
    END_IF;
END_FOR;
W := (R - F_ROPES[K]) / (F_ROPES[K + 1] - F_ROPES[K]);
AntiswayOmega0 := (1.0 - W) * F_OMEGA0[K] + W * F_OMEGA0[K + 1];
"""

#: AntiswayProfilePlan: the rigid profile from (S0, U0) at T0 to rest at Target.
PLAN_BODY = """D := Target - S0;
StopDist := U0 * ABS(U0) / (2.0 * A);
E := D - StopDist;
Prof[0] := T0;
Prof[1] := S0;
Prof[2] := U0;
Prof[3] := Target;
IF E = 0.0 THEN
    IF U0 > 0.0 THEN
        Sgn := 1.0;
    ELSE
        Sgn := -1.0;
    END_IF;
    Prof[4] := -Sgn * A;
    Prof[5] := 0.0;
    Prof[6] := 0.0;
    Prof[7] := ABS(U0) / A;
    Prof[8] := 0.0;
    Prof[9] := 0.0;
ELSE
    IF E > 0.0 THEN
        Sgn := 1.0;
    ELSE
        Sgn := -1.0;
    END_IF;
    Peak2 := A * Sgn * D + 0.5 * U0 * U0;
    IF Peak2 > 0.0 THEN
        Peak := SQRT(Peak2);
    ELSE
        Peak := SQRT(0.0);
    END_IF;
    IF Peak < V THEN
        Vp := Sgn * Peak;
    ELSE
        Vp := Sgn * V;
    END_IF;
    T1 := ABS(Vp - U0) / A;
    D1 := 0.5 * (U0 + Vp) * T1;
    T3 := ABS(Vp) / A;
    D3 := 0.5 * Vp * T3;
    D2 := D - D1 - D3;
    IF Vp <> 0.0 THEN
        T2 := D2 / Vp;
    ELSE
        T2 := 0.0;
    END_IF;
    IF Vp > U0 THEN
        Prof[4] := A;
    ELSE
        Prof[4] := -A;
    END_IF;
    Prof[5] := 0.0;
    Prof[6] := -Sgn * A;
    Prof[7] := T1;
    IF T2 > 0.0 THEN
        Prof[8] := T2;
    ELSE
        Prof[8] := 0.0;
    END_IF;
    Prof[9] := T3;
END_IF;
Prof[10] := T0 + Prof[7] + Prof[8] + Prof[9];
AntiswayProfilePlan := TRUE;
"""

#: AntiswayProfileAt: the profile's position and speed at time T.
AT_BODY = """IF Tq >= Prof[10] THEN
    S := Prof[3];
    U := 0.0;
    AntiswayProfileAt := TRUE;
    RETURN;
END_IF;
Sa := Prof[1];
Ua := Prof[2];
Rem := Tq - Prof[0];
FOR I := 0 TO 2 DO
    IF Rem > 0.0 THEN  (* once Rem is spent it stays so: the C's break *)
        IF Rem > Prof[7 + I] THEN
            H := Prof[7 + I];
        ELSE
            H := Rem;
        END_IF;
        Sa := Sa + (Ua * H + 0.5 * Prof[4 + I] * H * H);
        Ua := Ua + Prof[4 + I] * H;
        Rem := Rem - H;
    END_IF;
END_FOR;
S := Sa;
U := Ua;
AntiswayProfileAt := FALSE;
"""

#: AntiswayFollowSpeed: one sample ramping the speed U toward Request at A.
SPEED_BODY = """StepMax := A * SAMPLE_TIME;
Du := Request - U;
IF Du > StepMax THEN
    Du := StepMax;
ELSIF Du < -StepMax THEN
    Du := -StepMax;
END_IF;
U1 := U + Du;
S := S + 0.5 * (U + U1) * SAMPLE_TIME;
U := U1;
AntiswayFollowSpeed := U1;
"""

#: AntiswayKfPredict: the observer's prediction one sample on.
PREDICT_BODY = """FOR A := 0 TO MA - 1 DO
    Acc := 0.0;
    FOR B := 0 TO MA - 1 DO
        Acc := Acc + Phi[A, B] * Z[B];
    END_FOR;
    Z1[A] := Acc + Gamma[A] * Alpha;
END_FOR;
FOR A := 0 TO MA - 1 DO
    FOR B := 0 TO MA - 1 DO
        Acc := 0.0;
        FOR C := 0 TO MA - 1 DO
            Acc := Acc + Phi[A, C] * P[C, B];
        END_FOR;
        Tmp[A, B] := Acc;
    END_FOR;
END_FOR;
FOR A := 0 TO MA - 1 DO
    FOR B := 0 TO MA - 1 DO
        Acc := 0.0;
        FOR C := 0 TO MA - 1 DO
            Acc := Acc + Tmp[A, C] * Phi[B, C];
        END_FOR;
        P1[A, B] := Acc + Qd[A, B];
    END_FOR;
END_FOR;
FOR A := 0 TO MA - 1 DO
    Z[A] := Z1[A];
    FOR B := 0 TO MA - 1 DO
        P[A, B] := 0.5 * (P1[A, B] + P1[B, A]);
    END_FOR;
END_FOR;
AntiswayKfPredict := TRUE;
"""

#: AntiswayKfUpdate: the observer's update with one measurement Y = Row . Z.
UPDATE_BODY = """Sv := 0.0;
Inn := 0.0;
FOR A := 0 TO MA - 1 DO
    Acc := 0.0;
    FOR B := 0 TO MA - 1 DO
        Acc := Acc + P[A, B] * Row[B];
    END_FOR;
    Ph[A] := Acc;
END_FOR;
FOR A := 0 TO MA - 1 DO
    Sv := Sv + Row[A] * Ph[A];
END_FOR;
Sv := Sv + Variance;
FOR A := 0 TO MA - 1 DO
    Inn := Inn + Row[A] * Z[A];
END_FOR;
Inn := Y - Inn;
FOR A := 0 TO MA - 1 DO
    Z[A] := Z[A] + Ph[A] / Sv * Inn;
END_FOR;
FOR A := 0 TO MA - 1 DO
    FOR B := 0 TO MA - 1 DO
        P[A, B] := P[A, B] - Ph[A] / Sv * Ph[B];
    END_FOR;
END_FOR;
AntiswayKfUpdate := TRUE;
"""

#: AntiswayTrolleyUpdate: the update with a trolley reading, if it is good.
TROLLEY_UPDATE_BODY = """IF NOT Valid THEN
    AntiswayTrolleyUpdate := FALSE;
    RETURN;
END_IF;
FOR A := 0 TO MA - 1 DO
    Row[A] := 0.0;
END_FOR;
Row[XI] := 1.0;
AntiswayKfUpdate(Z := Z, P := P, Row := Row, Y := Y, Variance := TROLLEY_VAR);
AntiswayTrolleyUpdate := TRUE;
"""

#: FB_AntiswayController's body.
STEP_BODY = """St := ST_OK;
(* the first call: antisway_ctl_init with the first readings *)
IF NOT Started THEN
    IF NOT (Trolley >= -MAX_LREAL AND Trolley <= MAX_LREAL AND Rope >= -MAX_LREAL
            AND Rope <= MAX_LREAL AND Rope > 0.0) THEN
        TrolleySetpoint := 0.0;
        HoistSetpoint := 0.0;
        Status := ST_FAULT_STOP;
        IF NOT (Trolley >= -MAX_LREAL AND Trolley <= MAX_LREAL) THEN
            Status := Status OR ST_TROLLEY_INVALID;
        END_IF;
        IF NOT (Rope >= -MAX_LREAL AND Rope <= MAX_LREAL AND Rope > 0.0) THEN
            Status := Status OR ST_ROPE_INVALID;
        END_IF;
        RETURN;
    END_IF;
    Started := TRUE;
    VMaxNow := V_MAX;
    AMaxNow := A_MAX;
    Origin := Trolley;
    S := Trolley;
    U := 0.0;
    X := Trolley;
    TargetNow := Trolley;
    D := Trolley;
    LastS := Trolley;
    ModeNow := 0;
    RestSamples := SETTLE_SAMPLES + 1;  (* at rest from the start *)
    WasEngaged := TRUE;
    Stream(Setpoint := 0.0, Rope := Rope, ConstantAmplitudes := TRUE, Restart := TRUE);
    HoistPos := Rope;
    HoistVel := 0.0;
    HoistTargetNow := Rope;
    HoistModeNow := 0;
    HoistSp := 0.0;
    RopeEst := Rope;
    RopeLast := Rope;
    XLast := Trolley;
    SwayLastOk := FALSE;
    FOR A := 0 TO MA - 1 DO
        Cov[A, A] := 1.0E-10;
    END_FOR;
    Cov[MA - 1, MA - 1] := 1.0;
    Z[XI] := Trolley;
    FOR I := 0 TO HN - 1 DO
        HistYOk[I] := FALSE;
        HistRope[I] := Rope;
    END_FOR;
END_IF;
TNow := LINT_TO_LREAL(Samples) * SAMPLE_TIME;
Replan := FALSE;
Acting := FALSE;
Request := 0.0;
(* the limits *)
Code := AntiswayAcceptLimits(v_req := VMax, a_req := AMax, v_now := VMaxNow, a_now := AMaxNow,
    v_floor := V_FLOOR, v_top := V_MAX, a_floor := A_FLOOR, a_top := A_MAX, r := R, d := D,
    dt := SAMPLE_TIME, runway_lo := RUNWAY_LO, runway_hi := RUNWAY_HI, slack := RUNWAY_SLACK,
    limits := LimitsNew);
IF Code = 2 THEN
    St := St OR ST_LIMITS_REJECTED;
ELSIF Code = 1 THEN
    VMaxNow := LimitsNew[0];
    AMaxNow := LimitsNew[1];
    St := St OR ST_LIMITS_CHANGED;
    Replan := TRUE;
END_IF;
(* the rope encoder *)
Pred := RopeEst + HoistSp * SAMPLE_TIME;
LOk := Rope >= -MAX_LREAL AND Rope <= MAX_LREAL AND ROPE_LO - ROPE_MARGIN <= Rope
       AND Rope <= ROPE_HI + ROPE_MARGIN;
IF LOk AND Rope = RopeLast THEN
    LStill := LStill + ABS(HoistSp) * SAMPLE_TIME;
ELSE
    LStill := 0.0;
END_IF;
IF LOk THEN
    RopeLast := Rope;
END_IF;
IF LStill > FROZEN_TRAVEL THEN
    LOk := FALSE;
END_IF;
IF NOT LOk THEN
    St := St OR ST_ROPE_INVALID;
    RopeEst := Pred;
    JumpTime := 0.0;
ELSIF ABS(Rope - Pred) > ROPE_JUMP THEN
    JumpTime := JumpTime + SAMPLE_TIME;
    St := St OR ST_ROPE_JUMP;
    IF JumpTime >= ROPE_RESYNC THEN
        RopeEst := Rope;
    ELSE
        RopeEst := Pred;
    END_IF;
ELSE
    JumpTime := 0.0;
    RopeEst := Rope;
END_IF;
RopeNow := RopeEst;
(* the trolley encoder *)
XOk := Trolley >= -MAX_LREAL AND Trolley <= MAX_LREAL AND RUNWAY_LO - RUNWAY_MARGIN <= Trolley
       AND Trolley <= RUNWAY_HI + RUNWAY_MARGIN;
IF XOk AND Trolley = XLast THEN
    XStill := XStill + ABS(Sent) * SAMPLE_TIME;
ELSE
    XStill := 0.0;
END_IF;
IF XOk THEN
    XLast := Trolley;
END_IF;
IF NOT XOk THEN
    St := St OR ST_TROLLEY_INVALID;
ELSIF XStill > FROZEN_TRAVEL THEN
    XOk := FALSE;
    St := St OR ST_TROLLEY_FROZEN;
END_IF;
IF XOk THEN
    XBadTime := 0.0;
    XGoodTime := XGoodTime + SAMPLE_TIME;
ELSE
    XBadTime := XBadTime + SAMPLE_TIME;
    XGoodTime := 0.0;
END_IF;
IF XBadTime > POSITION_TIMEOUT THEN
    Fault := TRUE;
ELSIF Fault AND XGoodTime > POSITION_TIMEOUT THEN
    Fault := FALSE;
    Replan := TRUE;
END_IF;
IF Fault THEN
    St := St OR ST_FAULT_STOP;
END_IF;
(* the commands *)
IF Mode <> 0 AND Mode <> 1 THEN
    St := St OR ST_TARGET_REJECTED;
ELSIF Mode <> ModeNow THEN
    ModeNow := Mode;
    Replan := TRUE;
END_IF;
IF ModeNow = 0 THEN
    IF Target >= -MAX_LREAL AND Target <= MAX_LREAL AND RUNWAY_LO <= Target AND Target <= RUNWAY_HI THEN
        IF Target <> TargetNow THEN
            TargetNow := Target;
            Replan := TRUE;
        END_IF;
    ELSIF Target = Target THEN  (* NaN: no target this sample *)
        St := St OR ST_TARGET_REJECTED;
    END_IF;
ELSIF Speed >= -MAX_LREAL AND Speed <= MAX_LREAL THEN
    Request := Speed;
ELSE
    St := St OR ST_TARGET_REJECTED;
END_IF;
IF Stop = 0 OR Stop = 1 OR Stop = 2 THEN
    StopNow := Stop;
ELSE
    StopNow := 1;  (* an unknown code stops *)
END_IF;
IF Fault AND StopNow = 0 THEN
    StopNow := 1;
END_IF;
Onset := StopNow <> 0 AND StopKind = 0;
IF Onset THEN
    IF R > 0.0 THEN
        StopDir := 1.0;
    ELSIF R < 0.0 THEN
        StopDir := -1.0;
    ELSE
        StopDir := 0.0;
    END_IF;
END_IF;
IF StopKind <> 0 AND StopNow = 0 THEN
    Replan := TRUE;
    IF StopKind = 2 THEN
        Xr := D + 0.5 * R * SAMPLE_TIME;
        Origin := Xr;
        S := Xr;
        U := 0.0;
        X := Xr;
        LastS := Xr;
        Stream(Setpoint := 0.0, Rope := RopeEst, ConstantAmplitudes := TRUE, Restart := TRUE);
        ProfValid := FALSE;
    END_IF;
END_IF;
StopKind := StopNow;
IF StopNow <> 0 THEN
    St := St OR ST_STOPPING;
END_IF;
(* the hoist *)
TNext := TNow + SAMPLE_TIME;
IF HoistMode = 0 OR HoistMode = 1 THEN
    HoistModeNow := HoistMode;
ELSE  (* an unknown code: the hoist mode in force is kept *)
    St := St OR ST_HOIST_REJECTED;
END_IF;
IF HOIST_V <= 0.0 THEN  (* the hoist is not ours to command: a request to move it is refused *)
    IF HoistModeNow = 0 THEN
        Asked := HoistTarget;
        Moves := Asked <> HoistPos;
    ELSE
        Asked := HoistSpeed;
        Moves := Asked <> 0.0;
    END_IF;
    HoistSp := 0.0;
    IF Moves AND Asked = Asked THEN
        St := St OR ST_HOIST_REJECTED;
    END_IF;
ELSE
    IF StopNow <> 0 THEN
        HProfValid := FALSE;
        H1 := HoistPos;
        Hv1 := HoistVel;
        AntiswayFollowSpeed(S := H1, U := Hv1, Request := 0.0, A := HOIST_A);
    ELSIF HoistModeNow = 0 THEN
        IF HoistTarget >= -MAX_LREAL AND HoistTarget <= MAX_LREAL AND ROPE_LO <= HoistTarget
           AND HoistTarget <= ROPE_HI THEN
            IF NOT HProfValid OR HoistTarget <> HoistTargetNow THEN
                HoistTargetNow := HoistTarget;
                HProfValid := AntiswayProfilePlan(Prof := HProf, T0 := TNow, S0 := HoistPos,
                    U0 := HoistVel, Target := HoistTarget, V := HOIST_V, A := HOIST_A);
            END_IF;
        ELSE
            IF HoistTarget = HoistTarget THEN  (* NaN: no hoist target this sample *)
                St := St OR ST_HOIST_REJECTED;
            END_IF;
            IF NOT HProfValid THEN
                HProfValid := AntiswayProfilePlan(Prof := HProf, T0 := TNow, S0 := HoistPos,
                    U0 := HoistVel, Target := HoistTargetNow, V := HOIST_V, A := HOIST_A);
            END_IF;
        END_IF;
        AntiswayProfileAt(Prof := HProf, Tq := TNext, S := H1, U := Hv1);
    ELSE
        HReq := 0.0;
        IF HoistSpeed >= -MAX_LREAL AND HoistSpeed <= MAX_LREAL THEN
            HReq := HoistSpeed;
        END_IF;
        HProfValid := FALSE;
        IF NOT (HoistSpeed >= -MAX_LREAL AND HoistSpeed <= MAX_LREAL) THEN
            St := St OR ST_HOIST_REJECTED;
        END_IF;
        IF HReq < -HOIST_V THEN
            HReq := -HOIST_V;
        ELSIF HReq > HOIST_V THEN
            HReq := HOIST_V;
        END_IF;
        IF HoistVel >= 0.0 THEN
            Room := ROPE_HI - HoistPos;
        ELSE
            Room := HoistPos - ROPE_LO;
        END_IF;
        IF HoistVel * HoistVel / (2.0 * HOIST_A) + ABS(HoistVel) * SAMPLE_TIME >= Room
           AND HReq * HoistVel >= 0.0 THEN  (* brake onto the rope's end *)
            IF HoistVel >= 0.0 THEN
                HEnd := ROPE_HI;
            ELSE
                HEnd := ROPE_LO;
            END_IF;
            AntiswayProfilePlan(Prof := Brake, T0 := TNow, S0 := HoistPos, U0 := HoistVel,
                Target := HEnd, V := HOIST_V, A := HOIST_A);
            AntiswayProfileAt(Prof := Brake, Tq := TNext, S := H1, U := Hv1);
        ELSE
            H1 := HoistPos;
            Hv1 := HoistVel;
            AntiswayFollowSpeed(S := H1, U := Hv1, Request := HReq, A := HOIST_A);
        END_IF;
        HoistTargetNow := H1;
    END_IF;
    Sp := (H1 - HoistPos) / SAMPLE_TIME;
    StepA := HOIST_A * SAMPLE_TIME;
    IF Sp < HoistSp - StepA THEN
        Sp := HoistSp - StepA;
    ELSIF Sp > HoistSp + StepA THEN
        Sp := HoistSp + StepA;
    END_IF;
    IF Sp < -HOIST_V THEN
        Sp := -HOIST_V;
    ELSIF Sp > HOIST_V THEN
        Sp := HOIST_V;
    END_IF;
    HoistPos := H1;
    HoistVel := Hv1;
    HoistSp := Sp;
END_IF;
(* only a shortening rope makes the shaped set-point run ahead of the profile *)
Hoisting := HoistVel < 0.0 OR HoistSp < 0.0 OR (HProfValid AND HProf[10] > TNow AND HProf[3] < HoistPos);
IF Hoisting AND NOT WasHoisting THEN
    Replan := TRUE;
END_IF;
WasHoisting := Hoisting;
IF Hoisting THEN
    Fv := SPEED_FACTOR;
    Fa := ACCEL_FACTOR;
ELSE
    Fv := 1.0;
    Fa := 1.0;
END_IF;
(* the rigid profile, one sample on *)
IF StopNow = 1 THEN
    IF Onset OR NOT ProfValid THEN
        Aa := AMaxNow / Fa;
        ProfValid := AntiswayProfilePlan(Prof := Prof, T0 := TNow, S0 := S, U0 := U,
            Target := S + U * ABS(U) / (2.0 * Aa), V := VMaxNow, A := AMaxNow / Fa);
    END_IF;
    AntiswayProfileAt(Prof := Prof, Tq := TNext, S := S, U := U);
ELSIF StopNow = 2 THEN
    ProfValid := FALSE;
ELSIF ModeNow = 0 THEN
    AimNew := X - (D + 0.5 * R * SAMPLE_TIME);
    IF NOT WasActing AND ABS(AimNew - Aim) > 1.0E-9 THEN
        Aim := AimNew;
        Replan := TRUE;
    END_IF;
    IF Releaned THEN
        Releaned := FALSE;
        Replan := TRUE;
    END_IF;
    IF Replan OR NOT ProfValid THEN
        Goal := TargetNow + Lean;  (* the trolley's arrival kept to the runway, then the cut travel *)
        IF Goal < RUNWAY_LO THEN
            Goal := RUNWAY_LO;
        ELSIF Goal > RUNWAY_HI THEN
            Goal := RUNWAY_HI;
        END_IF;
        Goal := Goal + Aim;
        ProfValid := AntiswayProfilePlan(Prof := Prof, T0 := TNow, S0 := S, U0 := U,
            Target := Goal, V := VMaxNow / Fv, A := AMaxNow / Fa);
    END_IF;
    AntiswayProfileAt(Prof := Prof, Tq := TNext, S := S, U := U);
ELSE
    VLim := VMaxNow / Fv;
    ARate := AMaxNow / Fa;
    S1 := S;
    U1 := U;
    Req := Request;
    IF Req < -VLim THEN
        Req := -VLim;
    ELSIF Req > VLim THEN
        Req := VLim;
    END_IF;
    ProfValid := FALSE;
    (* the runway: the next state must still brake before an end, else brake onto it *)
    AntiswayFollowSpeed(S := S1, U := U1, Request := Req, A := ARate);
    Rest := S1 + U1 * ABS(U1) / (2.0 * ARate);
    IF Rest > RUNWAY_HI OR Rest < RUNWAY_LO THEN
        IF Rest > RUNWAY_HI THEN
            Goal := RUNWAY_HI;
        ELSE
            Goal := RUNWAY_LO;
        END_IF;
        AntiswayProfilePlan(Prof := Brake, T0 := TNow, S0 := S, U0 := U, Target := Goal,
            V := VLim, A := ARate);
        AntiswayProfileAt(Prof := Brake, Tq := TNext, S := S1, U := U1);
    END_IF;
    S := S1;
    U := U1;
END_IF;
IF StopNow <> 2 THEN
    Moving := U <> 0.0 OR S <> LastS;
    IF ROPE_PLANNED THEN
        RopeNext := HoistPos;
    ELSE
        RopeNext := RopeNow + HoistSp * SAMPLE_TIME;
    END_IF;
    IF Moving THEN
        RestSamples := 0;
    ELSE
        RestSamples := RestSamples + 1;
    END_IF;
    Stream(Setpoint := S - Origin, Rope := RopeNext, ConstantAmplitudes := TRUE, Restart := FALSE);
    XNext := Origin + Stream.Shaped;
    RFf := (XNext - X) / SAMPLE_TIME;
    X := XNext;
    LastS := S;
ELSE
    RFf := 0.0;
END_IF;
(* the observer: this sample kept for the frames that arrive late *)
Hi := LINT_TO_DINT(Samples MOD HN);
FOR A := 0 TO MA - 1 DO
    HistZ[Hi, A] := Z[A];
    FOR B := 0 TO MA - 1 DO
        HistCov[Hi, A, B] := Cov[A, B];
    END_FOR;
END_FOR;
HistY[Hi] := Trolley;
HistYOk[Hi] := XOk;
HistRope[Hi] := RopeNow;
AntiswayTablesAt(Rope := RopeNow, Phi := TabPhi, Gamma := TabGamma, Gain := TabK, Eq := TabEq,
    SwayArm := TabSway, LoadArm := TabLoad, Qd := TabQd, Weight := TabW);
Nom := 0.0;
FOR A := 0 TO NL - 1 DO
    Nom := Nom + TabSway[A] * Zn[A];
END_FOR;
HistNom[Hi] := Nom;
SwayAgeNow := SwayAgeNow + 1;
Fused := FALSE;
IF HAS_SWAY AND SwayAge >= 0 THEN
    Age := DINT_TO_LINT(SwayAge);
    FrameOk := Age < HN AND Age <= Samples AND Sway >= -MAX_LREAL AND Sway <= MAX_LREAL
               AND ABS(Sway) <= SWAY_MAX;
    IF FrameOk AND CHECK_FROZEN_SWAY THEN
        IF SwayLastOk AND Sway = SwayLast THEN
            SwaySame := SwaySame + 1;
        ELSE
            SwaySame := 0;
        END_IF;
        SwayLast := Sway;
        SwayLastOk := TRUE;
        IF SwaySame >= FROZEN_FRAMES - 1 THEN
            FrameOk := FALSE;
        END_IF;
    END_IF;
    IF NOT FrameOk AND Sway = Sway THEN
        St := St OR ST_SWAY_INVALID;
    END_IF;
    IF FrameOk THEN  (* back to the frame's capture, fused there, predicted to now *)
        Jc := Samples - Age;
        Hc := LINT_TO_DINT(Jc MOD HN);
        FOR A := 0 TO MA - 1 DO
            Zf[A] := HistZ[Hc, A];
            FOR B := 0 TO MA - 1 DO
                Pf[A, B] := HistCov[Hc, A, B];
            END_FOR;
        END_FOR;
        AntiswayTrolleyUpdate(Z := Zf, P := Pf, Y := HistY[Hc], Valid := HistYOk[Hc]);
        AntiswayTablesAt(Rope := HistRope[Hc], Phi := TabPhi, Gamma := TabGamma, Gain := TabK,
            Eq := TabEq, SwayArm := TabSway, LoadArm := TabLoad, Qd := TabQd, Weight := TabW);
        FOR A := 0 TO MA - 1 DO
            Row[A] := 0.0;
        END_FOR;
        FOR A := 0 TO NL - 1 DO
            Row[A] := TabSway[A];
        END_FOR;
        AntiswayKfUpdate(Z := Zf, P := Pf, Row := Row, Y := Sway, Variance := SWAY_VAR);
        SwayAgeNow := Age;
        Win[WinI] := Sway - HistNom[Hc];
        WinI := (WinI + 1) MOD WINDOW;
        WinN := WinN + 1;
        FOR Q := Jc + 1 TO Samples DO
            Hp := LINT_TO_DINT((Q - 1) MOD HN);
            Hq := LINT_TO_DINT(Q MOD HN);
            AntiswayTablesAt(Rope := HistRope[Hp], Phi := TabPhi, Gamma := TabGamma, Gain := TabK,
                Eq := TabEq, SwayArm := TabSway, LoadArm := TabLoad, Qd := TabQd, Weight := TabW);
            AntiswayKfPredict(Z := Zf, P := Pf, Phi := TabPhi, Gamma := TabGamma, Qd := TabQd,
                Alpha := HistAlpha[Hp]);
            FOR A := 0 TO MA - 1 DO
                HistZ[Hq, A] := Zf[A];
                FOR B := 0 TO MA - 1 DO
                    HistCov[Hq, A, B] := Pf[A, B];
                END_FOR;
            END_FOR;
            AntiswayTrolleyUpdate(Z := Zf, P := Pf, Y := HistY[Hq], Valid := HistYOk[Hq]);
        END_FOR;
        FOR A := 0 TO MA - 1 DO
            Z[A] := Zf[A];
            FOR B := 0 TO MA - 1 DO
                Cov[A, B] := Pf[A, B];
            END_FOR;
        END_FOR;
        Fused := TRUE;
    END_IF;
END_IF;
IF NOT Fused THEN
    AntiswayTrolleyUpdate(Z := Z, P := Cov, Y := Trolley, Valid := XOk);
END_IF;
IF HAS_SWAY AND SwayAgeNow > FRAME_SAMPLES + DELAY + 1 THEN
    St := St OR ST_SWAY_LOST;
END_IF;
Engaged := StopNow = 0 AND RestSamples > 1 AND ABS(X - S) <= 1.0E-9 AND ABS(RFf) <= 1.0E-9;
AntiswayTablesAt(Rope := RopeNow, Phi := TabPhi, Gamma := TabGamma, Gain := TabK, Eq := TabEq,
    SwayArm := TabSway, LoadArm := TabLoad, Qd := TabQd, Weight := TabW);
RReq := RFf;
IF Engaged THEN
    St := St OR ST_ENGAGED;
END_IF;
IF Engaged AND NOT WasEngaged THEN
    WinN := 0;  (* a move just ended: its frames are judged from now *)
END_IF;
WasEngaged := Engaged;
(* the swing over the last period of frames (-1.0 until there is one) *)
Frames := 0.0;
Sw := 0.0;
IF ACT AND FRAME_SAMPLES > 0 THEN
    Need := 2.0 * 3.141592653589793 / AntiswayOmega0(Rope := RopeNow)
            / (LINT_TO_LREAL(FRAME_SAMPLES) * SAMPLE_TIME);
    NeedN := TRUNC_LINT(Need);
    IF LINT_TO_LREAL(NeedN) < Need THEN  (* rounded up *)
        NeedN := NeedN + 1;
    END_IF;
    IF NeedN > WINDOW THEN
        NeedN := WINDOW;
    END_IF;
    IF WinN < NeedN THEN
        Sw := -1.0;
    ELSE
        Mean := 0.0;
        FOR Q := 0 TO NeedN - 1 DO
            Mean := Mean + Win[LINT_TO_DINT(((WinI - 1 - Q) MOD WINDOW + WINDOW) MOD WINDOW)];
        END_FOR;
        Mean := Mean / LINT_TO_LREAL(NeedN);
        Frames := Mean;
        Spread := 0.0;
        FOR Q := 0 TO NeedN - 1 DO
            Ew := Win[LINT_TO_DINT(((WinI - 1 - Q) MOD WINDOW + WINDOW) MOD WINDOW)] - Mean;
            Spread := Spread + Ew * Ew;
        END_FOR;
        Spread := Spread / LINT_TO_LREAL(NeedN) - SWAY_VAR;
        IF Spread > 0.0 THEN
            Spread := SQRT(2.0 * Spread);
        ELSE
            Spread := 0.0;
        END_IF;
        IF SWAY_ANGLE THEN  (* an angle's swing counts at the hook, m *)
            Sw := Spread * RopeNow;
        ELSE
            Sw := Spread;
        END_IF;
    END_IF;
END_IF;
IF Engaged AND ACT THEN
    FOR A := 0 TO MA - 2 DO
        Err[A] := Z[A] - TabEq[A] * Z[MA - 1];
    END_FOR;
    IF REGULATE_LOAD THEN
        Err[XI] := Err[XI] + Lean;
    ELSE
        Err[XI] := Z[XI];
    END_IF;
    Err[XI] := Err[XI] - (X - Aim);
    Acting := Sw > ACT_ABOVE OR (WasActing AND Sw > ACT_BELOW);
    IF REGULATE_LOAD THEN  (* the stand-off the frames show: at a hand-back, or calm past the deadband *)
        PerNewton := 0.0;
        FOR A := 0 TO NL - 1 DO
            PerNewton := PerNewton + TabSway[A] * TabEq[A];
        END_FOR;
        IF Sw >= 0.0 AND PerNewton <> 0.0 THEN
            LeanNew := TabEq[XI] * Frames / PerNewton;
            IF (WasActing AND NOT Acting) OR (NOT Acting AND Sw < ACT_BELOW
                AND (St AND ST_SWAY_LOST) = ST_OK AND ABS(LeanNew - Lean) > ACT_BELOW) THEN
                Lean := LeanNew;
                Releaned := TRUE;
            END_IF;
        END_IF;
    END_IF;
    IF Acting THEN
        Fb := 0.0;
        FOR A := 0 TO MA - 2 DO
            Fb := Fb + TabK[A] * Err[A];
        END_FOR;
        Rate := -Fb;
        IF NOT WasActing THEN
            LqrDamping := FALSE;
        END_IF;
        IF ABS(Rate) > AMaxNow THEN
            LqrDamping := TRUE;
        ELSIF ABS(Rate) <= DAMPER_EXIT * AMaxNow THEN
            LqrDamping := FALSE;
        END_IF;
        IF LqrDamping THEN  (* the LQR's rate would pass the limit: the saturated swing damper *)
            VRel := 0.0;
            FOR A := 0 TO NL - 1 DO
                VRel := VRel + TabLoad[A] * Err[NL + A];
            END_FOR;
            Om := AntiswayOmega0(Rope := RopeNow);
            Cw := DAMPER_RETURN * Om;
            Rate := DAMPER_GAIN * Om * VRel - Cw * Cw * Err[XI] - 2.0 * Cw * Err[XI + 1];
            IF Rate < -AMaxNow THEN
                Rate := -AMaxNow;
            ELSIF Rate > AMaxNow THEN
                Rate := AMaxNow;
            END_IF;
        END_IF;
        RReq := R + Rate * SAMPLE_TIME;
    END_IF;
END_IF;
(* the last stage: the drive's limits *)
RNew := AntiswayLimitSetpoint(r_req := RReq, stop := StopNow, r := R, d := D,
    stop_dir := StopDir, v_max := VMaxNow, a_max := AMaxNow, dt := SAMPLE_TIME,
    runway_lo := RUNWAY_LO, runway_hi := RUNWAY_HI, slack := RUNWAY_SLACK, limited := LimFlag);
Limited := LimFlag[0] <> 0;
D := D + 0.5 * (R + RNew) * SAMPLE_TIME;
WasActing := Acting;
IF Limited AND StopNow = 0 THEN
    St := St OR ST_LIMITED;
END_IF;
(* the jerk limit: the average of the last JERK set-points is sent *)
JerkBuf[LINT_TO_DINT(Samples MOD JERK)] := RNew;
Total := 0.0;
FOR Q := 0 TO JERK - 1 DO
    Total := Total + JerkBuf[Q];
END_FOR;
Sent := Total / LINT_TO_LREAL(JERK);
Alpha := (RNew - R) / SAMPLE_TIME;  (* the model's input: its lag stands in for the average *)
AntiswayKfPredict(Z := Z, P := Cov, Phi := TabPhi, Gamma := TabGamma, Qd := TabQd, Alpha := Alpha);
HistAlpha[LINT_TO_DINT(Samples MOD HN)] := Alpha;
(* the nominal swing the feedforward leaves: what the frames are judged against *)
IF Acting THEN
    Un := 0.0;
ELSE
    Un := Alpha;
END_IF;
FOR A := 0 TO MA - 2 DO
    Acc := 0.0;
    FOR B := 0 TO MA - 2 DO
        Acc := Acc + TabPhi[A, B] * Zn[B];
    END_FOR;
    Zn1[A] := Acc + TabGamma[A] * Un;
END_FOR;
FOR A := 0 TO MA - 2 DO
    Zn[A] := Zn1[A];
    IF Acting OR (Engaged AND Sw >= 0.0 AND Sw < ACT_BELOW) THEN
        Zn[A] := 0.0;
    END_IF;
END_FOR;
R := RNew;
IF Acting THEN
    St := St OR ST_ACTING;
END_IF;
IF Sw >= 0.0 THEN
    SwingSeen := TRUE;
END_IF;
IF ModeNow = 0 AND Engaged AND NOT Acting AND XOk AND SwingSeen THEN
    Goal := TargetNow + Lean;
    IF Goal < RUNWAY_LO THEN
        Goal := RUNWAY_LO;
    ELSIF Goal > RUNWAY_HI THEN
        Goal := RUNWAY_HI;
    END_IF;
    IF ABS(Trolley - Goal) <= ARRIVE_TOL THEN
        St := St OR ST_ARRIVED;
    END_IF;
END_IF;
Samples := Samples + 1;
TrolleySetpoint := Sent;
HoistSetpoint := HoistSp;
Status := St;
ModeInForce := ModeNow;
TargetInForce := TargetNow;
ProfilePosition := S;
"""

#: FB_AntiswayCrane's body: both axes and the hoist, as ``antisway_crane.c`` steps them.
CRANE_BODY = """IF NOT Started THEN  (* antisway_crane_init with the first readings *)
    IF NOT (Trolley >= -MAX_LREAL AND Trolley <= MAX_LREAL AND Bridge >= -MAX_LREAL
            AND Bridge <= MAX_LREAL AND Rope >= -MAX_LREAL AND Rope <= MAX_LREAL
            AND Rope > 0.0) THEN
        TrolleySetpoint := 0.0;
        BridgeSetpoint := 0.0;
        HoistSetpoint := 0.0;
        StatusX := ST_FAULT_STOP;
        StatusY := ST_FAULT_STOP;
        RETURN;
    END_IF;
    Started := TRUE;
    Targets[0] := Trolley;
    Targets[1] := Bridge;
    TargetsSet := TRUE;
    ModeX := 0;  (* the axes' mode, targets and profile positions, as they start *)
    TargetInX := Trolley;
    TargetInY := Bridge;
    PosX := Trolley;
    PosY := Bridge;
    FOR I := 0 TO 1 DO
        Limits[I][0] := FULL[I][0];
        Limits[I][1] := FULL[I][1];
    END_FOR;
    Faulted := FALSE;
END_IF;
IF Stop >= 0 AND Stop <= 2 THEN
    StopNow := Stop;
ELSE
    StopNow := 1;
END_IF;
IF StopNow = 0 AND Faulted THEN
    StopNow := 1;  (* the other axis lost its position: the crane stops as one *)
END_IF;
(* the line: a new pair of targets moves both axes along the straight line to them *)
IF Mode = 0 OR Mode = 1 THEN
    ModeNow := Mode;
ELSE
    ModeNow := ModeX;
END_IF;
IF ModeNow <> 0 THEN
    TargetsSet := FALSE;
    FOR I := 0 TO 1 DO
        Limits[I][0] := FULL[I][0];
        Limits[I][1] := FULL[I][1];
    END_FOR;
ELSE
    IF TargetX >= -MAX_LREAL AND TargetX <= MAX_LREAL AND RUNWAY[0][0] <= TargetX
       AND TargetX <= RUNWAY[0][1] THEN
        Tx := TargetX;
    ELSE
        Tx := TargetInX;
    END_IF;
    IF TargetY >= -MAX_LREAL AND TargetY <= MAX_LREAL AND RUNWAY[1][0] <= TargetY
       AND TargetY <= RUNWAY[1][1] THEN
        Ty := TargetY;
    ELSE
        Ty := TargetInY;
    END_IF;
    IF NOT (TargetsSet AND Tx = Targets[0] AND Ty = Targets[1]) THEN
        Targets[0] := Tx;
        Targets[1] := Ty;
        TargetsSet := TRUE;
        (* each axis's share of the line's speed and acceleration, kept to its floors *)
        Dx := Tx - PosX;
        Dy := Ty - PosY;
        Dist := SQRT(Dx * Dx + Dy * Dy);
        IF Dist = 0.0 THEN
            FOR I := 0 TO 1 DO
                Limits[I][0] := FULL[I][0];
                Limits[I][1] := FULL[I][1];
            END_FOR;
        ELSE
            Share[0] := ABS(Dx) / Dist;
            Share[1] := ABS(Dy) / Dist;
            VSet := FALSE;  (* the C's INFINITY: no axis has bounded the line yet *)
            ASet := FALSE;
            FOR I := 0 TO 1 DO
                IF Share[I] > 0.0 THEN
                    IF NOT VSet OR FULL[I][0] / Share[I] < VPath THEN
                        VPath := FULL[I][0] / Share[I];
                        VSet := TRUE;
                    END_IF;
                    IF NOT ASet OR FULL[I][1] / Share[I] < APath THEN
                        APath := FULL[I][1] / Share[I];
                        ASet := TRUE;
                    END_IF;
                END_IF;
            END_FOR;
            FOR I := 0 TO 1 DO
                IF Share[I] = 0.0 THEN
                    Limits[I][0] := FULL[I][0];
                    Limits[I][1] := FULL[I][1];
                ELSE
                    Vl := VPath * Share[I];
                    IF Vl < FLOOR[I][0] THEN
                        Vl := FLOOR[I][0];
                    END_IF;
                    IF Vl > FULL[I][0] THEN
                        Vl := FULL[I][0];
                    END_IF;
                    Al := APath * Share[I];
                    IF Al < FLOOR[I][1] THEN
                        Al := FLOOR[I][1];
                    END_IF;
                    IF Al > FULL[I][1] THEN
                        Al := FULL[I][1];
                    END_IF;
                    Limits[I][0] := Vl;
                    Limits[I][1] := Al;
                END_IF;
            END_FOR;
        END_IF;
    END_IF;
END_IF;
X(Trolley := Trolley, Rope := Rope, Sway := SwayX, SwayAge := SwayAge, Mode := Mode,
  Target := TargetX, Speed := SpeedX, HoistMode := HoistMode, HoistTarget := HoistTarget,
  HoistSpeed := HoistSpeed, Stop := StopNow, VMax := Limits[0][0], AMax := Limits[0][1]);
Y(Trolley := Bridge, Rope := Rope, Sway := SwayY, SwayAge := SwayAge, Mode := Mode,
  Target := TargetY, Speed := SpeedY, HoistMode := HoistMode, HoistTarget := HoistTarget,
  HoistSpeed := HoistSpeed, Stop := StopNow, VMax := Limits[1][0], AMax := Limits[1][1]);
Faulted := ((X.Status OR Y.Status) AND ST_FAULT_STOP) <> ST_OK;
ModeX := X.ModeInForce;
TargetInX := X.TargetInForce;
TargetInY := Y.TargetInForce;
PosX := X.ProfilePosition;
PosY := Y.ProfilePosition;
TrolleySetpoint := X.TrolleySetpoint;
BridgeSetpoint := Y.TrolleySetpoint;
HoistSetpoint := X.HoistSetpoint;
StatusX := X.Status;
StatusY := Y.Status;
"""


#: The LQR's part of :data:`STEP_BODY`, inside its ``IF Acting``: ``Rate`` from the gains
#: and, while the LQR's own would pass the limit, its saturated swing damper (the MPC's
#: block computes it on each programme's sample as the solve's fallback).
LQR_RATE = STEP_BODY[STEP_BODY.index("        Fb := 0.0;\n"):
                     STEP_BODY.index("        RReq := R + Rate * SAMPLE_TIME;\n")]
