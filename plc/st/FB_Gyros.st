FUNCTION_BLOCK FB_Gyros
(* Two gyros: rejection and averaging on the circle (heading out in rad). *)
VAR_INPUT
    arHeadingDeg : T_Real2;             (* deg *)
    axGood : T_Bool2;
    rPred : REAL;                       (* predicted heading (rad) *)
    rRate : REAL;                       (* predicted rate (rad/s) *)
END_VAR
VAR_OUTPUT
    rHeading : REAL;
    xValid : BOOL;
    xDisagree : BOOL;
    axUsable : T_Bool2;
END_VAR
VAR
    fbCheck1 : FB_RefCheck;
    fbCheck2 : FB_RefCheck;
END_VAR
VAR_TEMP
    arH : T_Real2;                      (* rad *)
    rDiff : REAL;
    diFreezeN : DINT;
    diRecoverN : DINT;
END_VAR
VAR CONSTANT
    DEG : REAL := 0.0174532925199433;   (* rad per degree *)
END_VAR
    diFreezeN := FC_Scans(GVL_PAR.rGyroFreezeS, GVL_PAR.rCycleS);
    diRecoverN := FC_Scans(GVL_PAR.rGyroRecoverS, GVL_PAR.rCycleS);
    arH[1] := arHeadingDeg[1] * DEG;
    fbCheck1(xGood := axGood[1], rV1 := arHeadingDeg[1], rV2 := 0.0, rRate1 := rRate / DEG,
        rRate2 := 0.0, xAngular := TRUE, rJump := GVL_PAR.rGyroJumpDeg,
        diFreezeN := diFreezeN, diRecoverN := diRecoverN);
    axUsable[1] := fbCheck1.xUsable;
    arH[2] := arHeadingDeg[2] * DEG;
    fbCheck2(xGood := axGood[2], rV1 := arHeadingDeg[2], rV2 := 0.0, rRate1 := rRate / DEG,
        rRate2 := 0.0, xAngular := TRUE, rJump := GVL_PAR.rGyroJumpDeg,
        diFreezeN := diFreezeN, diRecoverN := diRecoverN);
    axUsable[2] := fbCheck2.xUsable;
    rDiff := FC_WrapPi(arH[2] - arH[1]);
    xDisagree := axUsable[1] AND axUsable[2] AND ABS(rDiff) > GVL_PAR.rGyroDisagreeDeg * DEG;
    IF axUsable[1] AND axUsable[2] AND NOT xDisagree THEN
        rHeading := FC_WrapPi(arH[1] + REAL#0.5 * rDiff);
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
