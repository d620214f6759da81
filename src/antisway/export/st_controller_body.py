"""The statements of the runtime controller's Structured Text blocks (:mod:`antisway.export.st_controller`):
``antisway_control.c``'s step (:mod:`antisway.export.c_runtime`) in the same order, joining
the functions printed from the one source; what arithmetic is left here is written as the
C's, each C ``x += e`` written ``X := X + (e)`` so that it rounds alike. ST names are not case
sensitive, so the C's ``S``/``s``, ``H``/``h`` and ``P``/``p`` have names of their own here.
"""
from __future__ import annotations

__all__ = ["STEP_BODY", "CRANE_BODY", "LQR_RATE"]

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
    RopeRate[0] := Trolley;
    RopeRate[3] := Trolley;
    Su[0] := Trolley;
    Su[1] := 0.0;
    X := Trolley;
    Cmd[0] := Trolley;
    D := Trolley;
    LastS := Trolley;
    CmdFlags[0] := 0;
    RestSamples := SETTLE_SAMPLES + 1;  (* at rest from the start *)
    WasEngaged := TRUE;
    Stream(Setpoint := 0.0, Rope := Rope, ConstantAmplitudes := TRUE, Restart := TRUE);
    Hoist[0] := Rope;  (* the hoist's reference, speed, target, set-point *)
    Hoist[2] := Rope;
    RopeEnc[0] := Rope;  (* the encoders' monitors: the rope estimate, the last readings *)
    RopeEnc[1] := Rope;
    TrolleyEnc[0] := Trolley;
    SwayLastOk := FALSE;
    WinRing[1] := -1;  (* no frame yet *)
    FOR A := 0 TO MA - 1 DO
        Cov[A * MA + A] := 1.0E-10;
    END_FOR;
    Cov[MA * MA - 1] := 1.0;
    Z[XI] := Trolley;
    FOR I := 0 TO HN - 1 DO
        HistYOk[I] := FALSE;
        HistRope[I] := Rope;
    END_FOR;
END_IF;
TNow := LINT_TO_LREAL(Samples) * SAMPLE_TIME;
Replan := FALSE;
Acting := FALSE;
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
(* the encoders *)
Code := AntiswayRopeReading(rope_in := Rope, setpoint := Hoist[3], dt := SAMPLE_TIME,
    lo := ROPE_LO, hi := ROPE_HI, margin := ROPE_MARGIN, frozen_travel := FROZEN_TRAVEL,
    jump := ROPE_JUMP, resync := ROPE_RESYNC, rope := RopeEnc);
IF Code = 1 THEN
    St := St OR ST_ROPE_INVALID;
ELSIF Code = 2 THEN
    St := St OR ST_ROPE_JUMP;
END_IF;
RopeNow := RopeEnc[0];
AntiswayTrolleyReading(x_in := Trolley, sent := Sent, dt := SAMPLE_TIME, lo := RUNWAY_LO,
    hi := RUNWAY_HI, margin := RUNWAY_MARGIN, frozen_travel := FROZEN_TRAVEL,
    timeout := POSITION_TIMEOUT, x := TrolleyEnc, fault := Fault, out := Judged);
XOk := Judged[0] <> 0;
IF Judged[1] <> 0 THEN
    St := St OR ST_TROLLEY_INVALID;
END_IF;
IF Judged[2] <> 0 THEN
    St := St OR ST_TROLLEY_FROZEN;
END_IF;
IF Judged[3] <> 0 THEN
    Replan := TRUE;
END_IF;
IF Fault[0] <> 0 THEN
    St := St OR ST_FAULT_STOP;
END_IF;
(* the commands *)
Request := AntiswayCommands(mode_in := Mode, target_in := Target, speed_in := Speed,
    stop_in := Stop, fault := Fault[0] <> 0, r := R, runway_lo := RUNWAY_LO,
    runway_hi := RUNWAY_HI, cmd := Cmd, flags := CmdFlags, said := Said);
IF Said[0] <> 0 THEN
    St := St OR ST_TARGET_REJECTED;
END_IF;
IF Said[1] <> 0 THEN
    Replan := TRUE;
END_IF;
Onset := Said[2] <> 0;
IF Said[3] <> 0 THEN  (* a quick stop released: the reference restarts where the trolley is *)
    Xr := D + 0.5 * R * SAMPLE_TIME;
    Origin := Xr;
    Su[0] := Xr;
    Su[1] := 0.0;
    X := Xr;
    LastS := Xr;
    Stream(Setpoint := 0.0, Rope := RopeEnc[0], ConstantAmplitudes := TRUE, Restart := TRUE);
    RopeRateReset := TRUE;
    RefFlags[0] := 0;
END_IF;
StopNow := CmdFlags[1];
IF StopNow <> 0 THEN
    St := St OR ST_STOPPING;
END_IF;
(* the hoist *)
IF AntiswayHoistStep(mode_in := HoistMode, target_in := HoistTarget, speed_in := HoistSpeed,
        stop := StopNow <> 0, t_now := TNow, dt := SAMPLE_TIME, hoist_v := HOIST_V,
        hoist_a := HOIST_A, rope_lo := ROPE_LO, rope_hi := ROPE_HI, hz := Hoist,
        hm := HoistFlags, prof := HProf) <> 0 THEN
    St := St OR ST_HOIST_REJECTED;
END_IF;
(* only a shortening rope makes the shaped set-point run ahead of the profile *)
Hoisting := Hoist[1] < 0.0 OR Hoist[3] < 0.0 OR (HoistFlags[1] <> 0 AND HProf[10] > TNow AND HProf[3] < Hoist[0]);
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
(* the rope the shaper follows next cycle: the hoist's plan, or the encoder *)
IF ROPE_PLANNED THEN
    RopeNext := Hoist[0];
ELSE
    RopeNext := RopeNow + Hoist[3] * SAMPLE_TIME;
END_IF;
(* the rigid profile, one sample on *)
Replan := AntiswayTrolleyReference(stop := StopNow, onset := Onset, mode := CmdFlags[0],
    replan := Replan, request := Request, fv := Fv, fa := Fa, t_now := TNow, dt := SAMPLE_TIME,
    v_max := VMaxNow, a_max := AMaxNow, runway_lo := RUNWAY_LO, runway_hi := RUNWAY_HI,
    x_ref := X, d := D, r := R, was_acting := WasActing, target := Cmd[0], lean := Lean,
    su := Su, prof := Prof, flags := RefFlags, aim := Aim);
IF StopNow <> 2 THEN
    Moving := Su[1] <> 0.0 OR Su[0] <> LastS;
    IF Moving THEN
        RestSamples := 0;
    ELSE
        RestSamples := RestSamples + 1;
    END_IF;
    Stream(Setpoint := Su[0] - Origin, Rope := RopeNext, ConstantAmplitudes := TRUE, Restart := FALSE);
    Shaped := Origin + Stream.Shaped;
    XNext := AntiswayRopeRateOffset(shaped := Shaped, rope := RopeNext, rope_speed := Hoist[3],
        omega := AntiswayOmega0(rope := RopeNext, points := FP, modes := NM), dt := SAMPLE_TIME,
        smooth := ROPE_RATE_SMOOTH, reset := RopeRateReset, reset_speed := 0.0, state := RopeRate);
    RopeRateReset := FALSE;
    RFf := (XNext - X) / SAMPLE_TIME;
    X := XNext;
    LastS := Su[0];
ELSE
    RFf := 0.0;
END_IF;
(* the observer: this sample kept for the frames that arrive late *)
Hi := LINT_TO_DINT(Samples MOD HN);
FOR A := 0 TO MA - 1 DO
    HistZ[Hi, A] := Z[A];
END_FOR;
FOR A := 0 TO MA * MA - 1 DO
    HistCov[Hi, A] := Cov[A];
END_FOR;
HistY[Hi] := Trolley;
HistYOk[Hi] := XOk;
HistRope[Hi] := RopeNow;
AntiswayTablesAt(rope := RopeNow, points := NP, ma := MA, nl := NL, phi := TabPhi, gam := TabGamma,
    k := TabK, eq := TabEq, sway := TabSway, load := TabLoad, qd := TabQd, weight := TabW);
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
        END_FOR;
        FOR A := 0 TO MA * MA - 1 DO
            Pf[A] := HistCov[Hc, A];
        END_FOR;
        AntiswayTrolleyUpdate(ma := MA, xi := XI, z := Zf, p := Pf, y := HistY[Hc],
            noise := TROLLEY_VAR, valid := HistYOk[Hc]);
        AntiswayTablesAt(rope := HistRope[Hc], points := NP, ma := MA, nl := NL, phi := TabPhi, gam := TabGamma,
            k := TabK, eq := TabEq, sway := TabSway, load := TabLoad, qd := TabQd, weight := TabW);
        FOR A := 0 TO MA - 1 DO
            Row[A] := 0.0;
        END_FOR;
        FOR A := 0 TO NL - 1 DO
            Row[A] := TabSway[A];
        END_FOR;
        AntiswayKfUpdate(ma := MA, z := Zf, p := Pf, row := Row, y := Sway, noise := SWAY_VAR);
        SwayAgeNow := Age;
        AntiswayPushFrame(win := Win, window := WINDOW, ring := WinRing, value := Sway - HistNom[Hc]);
        FOR Q := Jc + 1 TO Samples DO
            Hp := LINT_TO_DINT((Q - 1) MOD HN);
            Hq := LINT_TO_DINT(Q MOD HN);
            AntiswayTablesAt(rope := HistRope[Hp], points := NP, ma := MA, nl := NL, phi := TabPhi, gam := TabGamma,
                k := TabK, eq := TabEq, sway := TabSway, load := TabLoad, qd := TabQd, weight := TabW);
            AntiswayKfPredict(ma := MA, z := Zf, p := Pf, phi := TabPhi, gam := TabGamma,
                qd := TabQd, alpha := HistAlpha[Hp]);
            FOR A := 0 TO MA - 1 DO
                HistZ[Hq, A] := Zf[A];
            END_FOR;
            FOR A := 0 TO MA * MA - 1 DO
                HistCov[Hq, A] := Pf[A];
            END_FOR;
            AntiswayTrolleyUpdate(ma := MA, xi := XI, z := Zf, p := Pf, y := HistY[Hq],
                noise := TROLLEY_VAR, valid := HistYOk[Hq]);
        END_FOR;
        FOR A := 0 TO MA - 1 DO
            Z[A] := Zf[A];
        END_FOR;
        FOR A := 0 TO MA * MA - 1 DO
            Cov[A] := Pf[A];
        END_FOR;
        Fused := TRUE;
    END_IF;
END_IF;
IF NOT Fused THEN
    AntiswayTrolleyUpdate(ma := MA, xi := XI, z := Z, p := Cov, y := Trolley,
        noise := TROLLEY_VAR, valid := XOk);
END_IF;
IF HAS_SWAY AND SwayAgeNow > FRAME_SAMPLES + DELAY + 1 THEN
    St := St OR ST_SWAY_LOST;
END_IF;
Engaged := StopNow = 0 AND RestSamples > 1 AND ABS(X - Su[0]) <= 1.0E-9 AND ABS(RFf) <= 1.0E-9;
AntiswayTablesAt(rope := RopeNow, points := NP, ma := MA, nl := NL, phi := TabPhi, gam := TabGamma,
    k := TabK, eq := TabEq, sway := TabSway, load := TabLoad, qd := TabQd, weight := TabW);
RReq := RFf;
IF Engaged THEN
    St := St OR ST_ENGAGED;
END_IF;
IF Engaged AND NOT WasEngaged THEN
    WinRing[1] := 0;  (* a move just ended: its frames are judged from now *)
END_IF;
WasEngaged := Engaged;
(* the swing over the last period of frames (-1.0 until there is one) *)
Frames := 0.0;
Sw := 0.0;
IF ACT AND FRAME_SAMPLES > 0 THEN
    Sw := AntiswayFrameSwing(omega := AntiswayOmega0(rope := RopeNow, points := FP, modes := NM),
        frame_time := LINT_TO_LREAL(FRAME_SAMPLES) * SAMPLE_TIME, win := Win, window := WINDOW,
        win_i := WinRing[0], win_n := WinRing[1], noise := SWAY_VAR, frames := FrameMean);
    Frames := FrameMean[0];
    IF Sw >= 0.0 AND SWAY_ANGLE THEN  (* an angle's swing counts at the hook, m *)
        Sw := Sw * RopeNow;
    END_IF;
END_IF;
Held := AntiswayStopHold(stop := StopNow, fault := Fault[0] <> 0, r := R, d := D,
    band := HOLD_BAND, runway_lo := RUNWAY_LO, runway_hi := RUNWAY_HI, hold := Hold);
IF (Held OR Engaged) AND ACT THEN
    IF Held THEN
        (* a quick stop at rest: the swing it left taken out by the quickest plan, then
           damped, about where the trolley stopped *)
        AntiswayRegulatedError(m := MA - 1, xi := XI, z := Z, eq := TabEq, lean := 0.0, aim := 0.0,
            x_ref := Hold[1], regulate_load := FALSE, err := Err);
        HeldRate := AntiswayHoldRate(m := MA - 1, nl := NL, xi := XI, load := TabLoad, err := Err,
            omega := AntiswayOmega0(rope := RopeNow, points := FP, modes := NM), a_max := AMaxNow,
            v_max := VMaxNow, lag := DRIVE_LAG, d := D, dt := SAMPLE_TIME,
            lost := (St AND ST_SWAY_LOST) <> ST_OK, gain := DAMPER_GAIN, slow := DAMPER_RETURN,
            track := DAMPER_TRACK, lead := DAMPER_LEAD, hold := Hold);
        Acting := (St AND ST_SWAY_LOST) = ST_OK;
    ELSIF Engaged THEN
        AntiswayRegulatedError(m := MA - 1, xi := XI, z := Z, eq := TabEq, lean := Lean, aim := Aim[0],
            x_ref := X, regulate_load := REGULATE_LOAD, err := Err);
        Acting := Sw > ACT_ABOVE OR (WasActing AND Sw > ACT_BELOW);
        IF REGULATE_LOAD THEN  (* the stand-off the frames show: at a hand-back, or calm past the deadband *)
            Lean := AntiswayStandOff(nl := NL, xi := XI, sway := TabSway, eq := TabEq, frames := Frames,
                swing := Sw, lean := Lean, acting := Acting, was_acting := WasActing,
                act_below := ACT_BELOW, lost := (St AND ST_SWAY_LOST) <> ST_OK, taken := Taken);
            IF Taken[0] <> 0 THEN
                RefFlags[1] := 1;
            END_IF;
        END_IF;
    END_IF;
    IF Acting AND Held THEN
        RReq := R + HeldRate * SAMPLE_TIME;
    ELSIF Acting THEN
        Rate := AntiswayLqrBounded(m := MA - 1, nl := NL, xi := XI, gain_k := TabK, load := TabLoad,
            err := Err, omega := AntiswayOmega0(rope := RopeNow, points := FP, modes := NM),
            a_max := AMaxNow, gain := DAMPER_GAIN, slow := DAMPER_RETURN, track := DAMPER_TRACK,
            lead := DAMPER_LEAD, leave := DAMPER_EXIT, starting := NOT WasActing, damping := LqrDamping);
        RReq := R + Rate * SAMPLE_TIME;
    END_IF;
END_IF;
(* the last stage: the drive's limits *)
StopLim := StopNow;
LimLo := RUNWAY_LO;
LimHi := RUNWAY_HI;
IF Hold[0] <> 0.0 THEN  (* the quick stop's hold: both ways, within its ends *)
    StopLim := 0;
    LimLo := Hold[2];
    LimHi := Hold[3];
END_IF;
RNew := AntiswayLimitSetpoint(r_req := RReq, stop := StopLim, r := R, d := D,
    stop_dir := Cmd[1], v_max := VMaxNow, a_max := AMaxNow, dt := SAMPLE_TIME,
    runway_lo := LimLo, runway_hi := LimHi, slack := RUNWAY_SLACK, limited := LimFlag);
Limited := LimFlag[0] <> 0;
D := D + 0.5 * (R + RNew) * SAMPLE_TIME;
WasActing := Acting;
IF Limited AND StopNow = 0 THEN
    St := St OR ST_LIMITED;
END_IF;
(* the jerk limit: the average of the last JERK set-points is sent *)
Sent := AntiswayJerkAverage(buf := JerkBuf, n := LINT_TO_DINT(JERK), slot := LINT_TO_DINT(Samples MOD JERK),
    r_new := RNew);
Alpha := (RNew - R) / SAMPLE_TIME;  (* the model's input: its lag stands in for the average *)
AntiswayKfPredict(ma := MA, z := Z, p := Cov, phi := TabPhi, gam := TabGamma, qd := TabQd,
    alpha := Alpha);
HistAlpha[LINT_TO_DINT(Samples MOD HN)] := Alpha;
(* the nominal swing the feedforward leaves: what the frames are judged against *)
IF Acting THEN
    Un := 0.0;
ELSE
    Un := Alpha;
END_IF;
AntiswayNominalStep(m := MA - 1, ma := MA, phi := TabPhi, gam := TabGamma, zn := Zn, u := Un,
    acting := Acting, calm := Engaged AND Sw >= 0.0 AND Sw < ACT_BELOW, held := NomHeld);
R := RNew;
IF Acting THEN
    St := St OR ST_ACTING;
END_IF;
IF Sw >= 0.0 THEN
    SwingSeen := TRUE;
END_IF;
IF CmdFlags[0] = 0 AND Engaged AND NOT Acting AND XOk AND SwingSeen THEN
    Goal := Cmd[0] + Lean;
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
HoistSetpoint := Hoist[3];
Status := St;
ModeInForce := CmdFlags[0];
TargetInForce := Cmd[0];
ProfilePosition := Su[0];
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
LQR_RATE = STEP_BODY[STEP_BODY.index("        Rate := AntiswayLqrBounded("):
                     STEP_BODY.index("        RReq := R + Rate * SAMPLE_TIME;\n")]
