FUNCTION_BLOCK FB_Gyros
(* Two gyros: rejection and averaging on the circle (heading out in rad). *)
VAR_INPUT
    arHeadingDeg : ARRAY[1..2] OF REAL;
    axGood : ARRAY[1..2] OF BOOL;
    rPred : REAL;                       (* predicted heading (rad) *)
    rRate : REAL;                       (* predicted rate (rad/s) *)
END_VAR
VAR_OUTPUT
    rHeading : REAL;
    xValid : BOOL;
    xDisagree : BOOL;
    axUsable : ARRAY[1..2] OF BOOL;
END_VAR
VAR
    afbCheck : ARRAY[1..2] OF FB_RefCheck;
    arH : ARRAY[1..2] OF REAL;
    rDiff : REAL;
    i : INT;
END_VAR
VAR CONSTANT
    DEG : REAL := 0.0174532925199433;   (* rad per degree *)
END_VAR
    FOR i := 1 TO 2 DO
        arH[i] := arHeadingDeg[i] * DEG;
        afbCheck[i](
            xGood := axGood[i], rV1 := arHeadingDeg[i], rV2 := 0.0,
            rRate1 := rRate / DEG, rRate2 := 0.0, xAngular := TRUE,
            rJump := GVL_PAR.rGyroJumpDeg,
            diFreezeN := FC_Scans(GVL_PAR.rGyroFreezeS),
            diRecoverN := FC_Scans(GVL_PAR.rGyroRecoverS));
        axUsable[i] := afbCheck[i].xUsable;
    END_FOR;
    rDiff := FC_WrapPi(arH[2] - arH[1]);
    xDisagree := axUsable[1] AND axUsable[2] AND ABS(rDiff) > GVL_PAR.rGyroDisagreeDeg * DEG;
    IF axUsable[1] AND axUsable[2] AND NOT xDisagree THEN
        rHeading := FC_WrapPi(arH[1] + 0.5 * rDiff);
    ELSIF axUsable[1] AND axUsable[2] THEN
        IF ABS(FC_WrapPi(arH[1] - rPred)) <= ABS(FC_WrapPi(arH[2] - rPred)) THEN
            rHeading := FC_WrapPi(arH[1]);
        ELSE
            rHeading := FC_WrapPi(arH[2]);
        END_IF;
    ELSIF axUsable[1] THEN
        rHeading := FC_WrapPi(arH[1]);
    ELSIF axUsable[2] THEN
        rHeading := FC_WrapPi(arH[2]);
    END_IF;
    xValid := axUsable[1] OR axUsable[2];
END_FUNCTION_BLOCK
