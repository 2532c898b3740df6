FUNCTION_BLOCK FB_PosRefs
(* Two DGNSS position references: lever-arm correction to the vessel origin,
   rejection, and averaging; when both are usable but disagree, the one nearer
   the prediction is used. *)
VAR_INPUT
    arNorth : T_Real2;                  (* antenna north (m) *)
    arEast : T_Real2;
    aiQuality : T_Int2;
    rPsi : REAL;                        (* heading (rad) *)
    rPredN : REAL;                      (* predicted origin (m) *)
    rPredE : REAL;
    rVelN : REAL;                       (* predicted velocity (m/s) *)
    rVelE : REAL;
END_VAR
VAR_OUTPUT
    rNorth : REAL;
    rEast : REAL;
    xValid : BOOL;
    xDisagree : BOOL;
    axUsable : T_Bool2;
END_VAR
VAR
    fbCheck1 : FB_RefCheck;
    fbCheck2 : FB_RefCheck;
END_VAR
VAR_TEMP
    arN : T_Real2;                      (* origin by each reference (m) *)
    arE : T_Real2;
    rCos : REAL;
    rSin : REAL;
    i : INT;
    k : INT;
    rD0 : REAL;
    rD1 : REAL;
    diFreezeN : DINT;
    diRecoverN : DINT;
END_VAR
    rCos := COS(rPsi);
    rSin := SIN(rPsi);
    FOR i := 1 TO 2 DO
        arN[i] := arNorth[i] - (rCos * GVL_PAR.arAntX[i] - rSin * GVL_PAR.arAntY[i]);
        arE[i] := arEast[i] - (rSin * GVL_PAR.arAntX[i] + rCos * GVL_PAR.arAntY[i]);
    END_FOR;
    diFreezeN := FC_Scans(GVL_PAR.rPosFreezeS, GVL_PAR.rCycleS);
    diRecoverN := FC_Scans(GVL_PAR.rPosRecoverS, GVL_PAR.rCycleS);
    fbCheck1(xGood := aiQuality[1] >= GVL_PAR.iPosMinQuality, rV1 := arNorth[1],
        rV2 := arEast[1], rRate1 := rVelN, rRate2 := rVelE, xAngular := FALSE,
        rJump := GVL_PAR.rPosJumpM, diFreezeN := diFreezeN, diRecoverN := diRecoverN);
    axUsable[1] := fbCheck1.xUsable;
    fbCheck2(xGood := aiQuality[2] >= GVL_PAR.iPosMinQuality, rV1 := arNorth[2],
        rV2 := arEast[2], rRate1 := rVelN, rRate2 := rVelE, xAngular := FALSE,
        rJump := GVL_PAR.rPosJumpM, diFreezeN := diFreezeN, diRecoverN := diRecoverN);
    axUsable[2] := fbCheck2.xUsable;
    xDisagree := axUsable[1] AND axUsable[2]
        AND SQRT((arN[1] - arN[2]) * (arN[1] - arN[2]) + (arE[1] - arE[2]) * (arE[1] - arE[2]))
            > GVL_PAR.rPosDisagreeM;
    IF axUsable[1] AND axUsable[2] AND NOT xDisagree THEN
        rNorth := REAL#0.5 * (arN[1] + arN[2]);
        rEast := REAL#0.5 * (arE[1] + arE[2]);
    ELSIF axUsable[1] AND axUsable[2] THEN
        rD0 := SQRT((arN[1] - rPredN) * (arN[1] - rPredN) + (arE[1] - rPredE) * (arE[1] - rPredE));
        rD1 := SQRT((arN[2] - rPredN) * (arN[2] - rPredN) + (arE[2] - rPredE) * (arE[2] - rPredE));
        IF rD0 <= rD1 THEN
            k := 1;
        ELSE
            k := 2;
        END_IF;
        rNorth := arN[k];
        rEast := arE[k];
    ELSIF axUsable[1] OR axUsable[2] THEN
        IF axUsable[1] THEN
            k := 1;
        ELSE
            k := 2;
        END_IF;
        rNorth := arN[k];
        rEast := arE[k];
    END_IF;
    xValid := axUsable[1] OR axUsable[2];
END_FUNCTION_BLOCK
