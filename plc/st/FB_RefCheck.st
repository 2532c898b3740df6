FUNCTION_BLOCK FB_RefCheck
(* Health of one redundant reference: flag, number, freeze, jump and recovery.
   Usable when its flag is good, its values are numbers (not NaN, not
   infinite), its value changed within the freeze time, and its last change was
   within rJump of what the predicted rates explain; once rejected it comes
   back only after diRecoverN scans of good behaviour. A scan whose values are
   no number is a gap: the last numbers are kept, and the gap is timed like a
   held value, so that the jump test on return measures against them. *)
VAR_INPUT
    xGood : BOOL;
    rV1 : REAL;
    rV2 : REAL;
    rRate1 : REAL;          (* predicted rate of rV1, per second *)
    rRate2 : REAL;
    xAngular : BOOL;        (* rV1 is an angle in degrees *)
    rJump : REAL;
    diFreezeN : DINT;
    diRecoverN : DINT;
END_VAR
VAR_OUTPUT
    xUsable : BOOL;
    xRejected : BOOL;
END_VAR
VAR
    rLast1 : REAL;
    rLast2 : REAL;
    diStillN : DINT;
    diGoodN : DINT;
    xJumped : BOOL;
    xStarted : BOOL;
END_VAR
VAR_TEMP
    xOk : BOOL;
    rSpan : REAL;           (* s since the last change *)
    rD1 : REAL;
    rE1 : REAL;
    rE2 : REAL;
    xFinite : BOOL;
END_VAR
VAR CONSTANT
    HALF_TURN : REAL := 180.0;          (* deg *)
    TURN : REAL := 360.0;               (* deg *)
END_VAR
    xFinite := FC_IsFinite(rV1) AND FC_IsFinite(rV2);
    IF NOT xFinite OR (xStarted AND rV1 = rLast1 AND rV2 = rLast2) THEN
        diStillN := MIN(diStillN + 1, 1000000);
    ELSE
        IF xStarted THEN
            rSpan := DINT_TO_REAL(diStillN + 1) * GVL_PAR.rCycleS;
            rD1 := rV1 - rLast1;
            IF xAngular AND rD1 > HALF_TURN THEN
                rD1 := rD1 - TURN;
            ELSIF xAngular AND rD1 < -HALF_TURN THEN
                rD1 := rD1 + TURN;
            END_IF;
            rE1 := rD1 - rRate1 * rSpan;
            rE2 := rV2 - rLast2 - rRate2 * rSpan;
            (* NOT (... <= ...): a prediction that is no number counts as a jump *)
            xJumped := NOT (SQRT(rE1 * rE1 + rE2 * rE2) <= rJump);
        END_IF;
        diStillN := 0;
    END_IF;
    IF xFinite THEN
        xStarted := TRUE;
        rLast1 := rV1;
        rLast2 := rV2;
    END_IF;
    xOk := xGood AND xFinite AND diStillN < diFreezeN AND NOT xJumped;
    IF xOk THEN
        diGoodN := MIN(diGoodN + 1, 1000000);
    ELSE
        diGoodN := 0;
    END_IF;
    IF NOT xOk THEN
        xRejected := TRUE;
    ELSIF xRejected AND diGoodN >= diRecoverN THEN
        xRejected := FALSE;
    END_IF;
    xUsable := xOk AND NOT xRejected;
END_FUNCTION_BLOCK
