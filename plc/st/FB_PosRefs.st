FUNCTION_BLOCK FB_PosRefs
(* Two DGNSS position references: lever-arm correction to the vessel origin,
   rejection, and averaging; when both are usable but disagree, the one nearer
   the prediction is used. *)
VAR_INPUT
    arNorth : ARRAY[1..2] OF REAL;      (* antenna north (m) *)
    arEast : ARRAY[1..2] OF REAL;
    aiQuality : ARRAY[1..2] OF INT;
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
    axUsable : ARRAY[1..2] OF BOOL;
END_VAR
VAR
    afbCheck : ARRAY[1..2] OF FB_RefCheck;
    arN : ARRAY[1..2] OF REAL;
    arE : ARRAY[1..2] OF REAL;
    rC : REAL;
    rS : REAL;
    i : INT;
    k : INT;
    rD0 : REAL;
    rD1 : REAL;
END_VAR
    rC := COS(rPsi);
    rS := SIN(rPsi);
    FOR i := 1 TO 2 DO
        arN[i] := arNorth[i] - (rC * GVL_PAR.arAntX[i] - rS * GVL_PAR.arAntY[i]);
        arE[i] := arEast[i] - (rS * GVL_PAR.arAntX[i] + rC * GVL_PAR.arAntY[i]);
        afbCheck[i](
            xGood := aiQuality[i] >= GVL_PAR.iPosMinQuality,
            rV1 := arNorth[i], rV2 := arEast[i], rRate1 := rVelN, rRate2 := rVelE,
            xAngular := FALSE, rJump := GVL_PAR.rPosJumpM,
            diFreezeN := FC_Scans(GVL_PAR.rPosFreezeS),
            diRecoverN := FC_Scans(GVL_PAR.rPosRecoverS));
        axUsable[i] := afbCheck[i].xUsable;
    END_FOR;
    xDisagree := axUsable[1] AND axUsable[2]
        AND SQRT((arN[1] - arN[2]) * (arN[1] - arN[2]) + (arE[1] - arE[2]) * (arE[1] - arE[2]))
            > GVL_PAR.rPosDisagreeM;
    IF axUsable[1] AND axUsable[2] AND NOT xDisagree THEN
        rNorth := 0.5 * (arN[1] + arN[2]);
        rEast := 0.5 * (arE[1] + arE[2]);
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
