FUNCTION_BLOCK FB_FAL
(* Force allocation, Eqs. (3)-(6), with degraded modes for DP-2.
   Configurations (iConfig):
     1 (6a) port azimuth along x, starboard azimuth across (sway to port aft)
     2 (6b) port azimuth across, starboard azimuth along x (sway to starboard)
     3 (6c) both azimuths along x
     4 only the port azimuth ready: it steers freely, with the tunnels
     5 only the starboard azimuth ready, likewise
     6 no tunnel ready: both azimuths steer, sharing sway equally
     7 one azimuth alone: X and Y, yaw not controlled
     8 tunnels alone: Y and N (two) or Y (one); X not controlled
     0 nothing ready
   1-3 switch by Eq. (6) with the margin a on entering and leaving and a
   minimum dwell. Past the thrusters' limits, N is kept and X and Y are scaled
   back by a common factor (heading first).
   Numbers only, whatever the demand: a share that comes out NaN is no share
   (MIN and MAX of a NaN differ between compilers), thrust components that
   leave the REAL range are no demand, a tunnel split that is no number is no
   tunnel thrust, and an azimuth angle is only taken from a finite thrust
   vector, so that the angle kept between scans is always a number; xFault
   says so for the scan. *)
VAR_INPUT
    arTau : ARRAY[1..3] OF REAL;        (* kN, kN, kN.m *)
    axReady : ARRAY[1..4] OF BOOL;      (* az_ps, az_sb, bt1, bt2 *)
    arAngleFb : ARRAY[1..2] OF REAL;    (* azimuth angles (rad) *)
    xReset : BOOL;
END_VAR
VAR_OUTPUT
    iConfig : INT := 3;
    arAngle : ARRAY[1..2] OF REAL;      (* azimuth angle set-points (rad) *)
    arAzThrust : ARRAY[1..2] OF REAL;   (* kN, >= 0 *)
    arBtThrust : ARRAY[1..2] OF REAL;   (* kN *)
    arAchieved : ARRAY[1..3] OF REAL;   (* loads the set thrusts give *)
    xSaturated : BOOL;
    xDegraded : BOOL;
    xFault : BOOL;
END_VAR
VAR
    fbDist : FB_FalDistribute;
    diDwellN : DINT;
    arCap : ARRAY[1..2] OF REAL;
    rCapBt : REAL;
    rXbt : REAL;
    xPsOk : BOOL;
    xSbOk : BOOL;
    iNew : INT;
    iCand : INT;
    xKeep : BOOL;
    rA : REAL;
    rD : REAL;
    rS : REAL;
    arFx : ARRAY[1..2] OF REAL;
    arFy : ARRAY[1..2] OF REAL;
    rTbt : REAL;
    rShare : REAL;
    rOver : REAL;
    rDbt : REAL;
    rBound : REAL;
    rDx : REAL;
    rDy : REAL;
    rQa : REAL;
    rQb : REAL;
    rQc : REAL;
    rMag : REAL;
    rThrust : REAL;
    rCand : REAL;
    arSplit : ARRAY[1..2] OF REAL;
    arGx : ARRAY[1..2] OF REAL;
    arGy : ARRAY[1..2] OF REAL;
    k : INT;
END_VAR
    IF xReset THEN
        iConfig := 3;
        diDwellN := 0;
        RETURN;
    END_IF;
    FOR k := 1 TO 2 DO
        IF axReady[2 + k] THEN
            arCap[k] := GVL_PAR.arBtMax[k];
        ELSE
            arCap[k] := 0.0;
        END_IF;
    END_FOR;
    rCapBt := arCap[1] + arCap[2];
    IF rCapBt > 0.0 THEN
        rXbt := (GVL_PAR.arBtX[1] * arCap[1] + GVL_PAR.arBtX[2] * arCap[2]) / rCapBt;
    ELSE
        rXbt := 0.0;
    END_IF;
    xPsOk := axReady[1];
    xSbOk := axReady[2];
    (* ---- which configuration ---- *)
    IF xPsOk AND xSbOk AND rCapBt > 0.0 THEN
        IF iConfig > 3 OR iConfig = 0 THEN
            iConfig := 3;
            diDwellN := 0;
        END_IF;
        rA := GVL_PAR.rHystKnm;
        rD := rXbt * arTau[2] - arTau[3];
        rS := ABS(GVL_PAR.arAzY[1] * arTau[1]);
        IF rD < -rA AND rS <= ABS(rD) - rA THEN
            iCand := 1;
        ELSIF rD >= rA AND rS <= ABS(rD) - rA THEN
            iCand := 2;
        ELSE
            iCand := 3;
        END_IF;
        CASE iConfig OF
            1: xKeep := rD < 0.0 AND rS <= ABS(rD) + rA;
            2: xKeep := rD > 0.0 AND rS <= ABS(rD) + rA;
        ELSE
            xKeep := iCand = 3;
        END_CASE;
        IF diDwellN < FC_Scans(GVL_PAR.rMinDwellS) OR xKeep THEN
            iNew := iConfig;
        ELSE
            iNew := iCand;
        END_IF;
    ELSIF rCapBt > 0.0 AND (xPsOk OR xSbOk) THEN
        IF xPsOk THEN
            iNew := 4;
        ELSE
            iNew := 5;
        END_IF;
    ELSIF xPsOk AND xSbOk THEN
        iNew := 6;
    ELSIF xPsOk OR xSbOk THEN
        iNew := 7;
    ELSIF rCapBt > 0.0 THEN
        iNew := 8;
    ELSE
        iNew := 0;
    END_IF;
    IF iNew <> iConfig THEN
        iConfig := iNew;
        diDwellN := 0;
    ELSE
        diDwellN := MIN(diDwellN + 1, 1000000);
    END_IF;
    xDegraded := iConfig > 3 OR iConfig = 0;
    (* ---- distribute, heading first when saturated ---- *)
    fbDist(arTau := arTau, rShare := 1.0, rXbt := rXbt, iConfig := iConfig, xPsOk := xPsOk);
    arFx := fbDist.arFx;
    arFy := fbDist.arFy;
    rTbt := fbDist.rTbt;
    xSaturated := NOT (SQRT(arFx[1] * arFx[1] + arFy[1] * arFy[1]) <= GVL_PAR.arAzMax[1]
        AND SQRT(arFx[2] * arFx[2] + arFy[2] * arFy[2]) <= GVL_PAR.arAzMax[2]
        AND ABS(rTbt) <= rCapBt);
    IF xSaturated AND iConfig <= 6 THEN
        (* Keep N, scale X and Y by the largest share that fits. The solution is
           linear in the share, so each limit gives it in closed form: a line
           for the tunnels, a quadratic for an azimuth's thrust circle. *)
        fbDist(arTau := arTau, rShare := 0.0, rXbt := rXbt, iConfig := iConfig, xPsOk := xPsOk);
        rShare := 1.0;
        rDbt := rTbt - fbDist.rTbt;
        IF ABS(fbDist.rTbt) > rCapBt THEN
            rShare := 0.0;
        ELSIF rDbt <> 0.0 THEN
            IF rDbt > 0.0 THEN
                rBound := rCapBt;
            ELSE
                rBound := -rCapBt;
            END_IF;
            rCand := (rBound - fbDist.rTbt) / rDbt;
            IF rCand = rCand THEN
                rShare := MIN(rShare, rCand);
            ELSE
                rShare := REAL#0.0;
            END_IF;
        END_IF;
        FOR k := 1 TO 2 DO
            rDx := arFx[k] - fbDist.arFx[k];
            rDy := arFy[k] - fbDist.arFy[k];
            rQa := rDx * rDx + rDy * rDy;
            rQb := 2.0 * (fbDist.arFx[k] * rDx + fbDist.arFy[k] * rDy);
            rQc := fbDist.arFx[k] * fbDist.arFx[k] + fbDist.arFy[k] * fbDist.arFy[k]
                - GVL_PAR.arAzMax[k] * GVL_PAR.arAzMax[k];
            IF rQc > 0.0 THEN
                rShare := 0.0;
            ELSIF rQa > 0.0 THEN
                rCand := (-rQb + SQRT(rQb * rQb - REAL#4.0 * rQa * rQc)) / (REAL#2.0 * rQa);
                IF rCand = rCand THEN
                    rShare := MIN(rShare, rCand);
                ELSE
                    rShare := REAL#0.0;
                END_IF;
            END_IF;
        END_FOR;
        rShare := MAX(0.0, rShare);
        FOR k := 1 TO 2 DO
            arFx[k] := fbDist.arFx[k] + rShare * (arFx[k] - fbDist.arFx[k]);
            arFy[k] := fbDist.arFy[k] + rShare * (arFy[k] - fbDist.arFy[k]);
        END_FOR;
        rTbt := fbDist.rTbt + rShare * rDbt;
    END_IF;
    xFault := NOT (FC_IsFinite(arFx[1]) AND FC_IsFinite(arFx[2]) AND FC_IsFinite(arFy[1])
        AND FC_IsFinite(arFy[2]) AND FC_IsFinite(rTbt));
    IF xFault THEN
        FOR k := 1 TO 2 DO
            arFx[k] := REAL#0.0;
            arFy[k] := REAL#0.0;
        END_FOR;
        rTbt := REAL#0.0;
    END_IF;
    (* ---- azimuths: thrust >= 0 and an angle ---- *)
    FOR k := 1 TO 2 DO
        rMag := SQRT(arFx[k] * arFx[k] + arFy[k] * arFy[k]);
        IF rMag > GVL_PAR.rReverseBandKn AND FC_IsFinite(rMag) THEN
            arAngle[k] := FC_Atan2(arFy[k], arFx[k]);
            rThrust := rMag;
        ELSE
            (* small demand: keep the angle, push only along it *)
            rThrust := MAX(0.0, arFx[k] * COS(arAngle[k]) + arFy[k] * SIN(arAngle[k]));
        END_IF;
        rThrust := MIN(rThrust, GVL_PAR.arAzMax[k]);
        IF axReady[k] THEN
            arAzThrust[k] := rThrust * MAX(0.0, COS(arAngle[k] - arAngleFb[k]));
        ELSE
            arAzThrust[k] := 0.0;
        END_IF;
    END_FOR;
    (* ---- tunnels: the equivalent thrust back by capacity ---- *)
    IF rCapBt <= 0.0 THEN
        arSplit[1] := 0.0;
        arSplit[2] := 0.0;
    ELSIF iConfig = 8 AND arCap[1] > 0.0 AND arCap[2] > 0.0 THEN
        arSplit[1] := (arTau[3] - GVL_PAR.arBtX[2] * arTau[2]) / (GVL_PAR.arBtX[1] - GVL_PAR.arBtX[2]);
        arSplit[2] := arTau[2] - arSplit[1];
    ELSE
        arSplit[1] := rTbt * arCap[1] / rCapBt;
        arSplit[2] := rTbt * arCap[2] / rCapBt;
    END_IF;
    rOver := MAX(ABS(arSplit[1]) / GVL_PAR.arBtMax[1], ABS(arSplit[2]) / GVL_PAR.arBtMax[2]);
    IF rOver > 1.0 THEN
        (* tunnels alone: scale both, so that Y and N keep their signs *)
        xSaturated := TRUE;
        arSplit[1] := arSplit[1] / rOver;
        arSplit[2] := arSplit[2] / rOver;
    END_IF;
    FOR k := 1 TO 2 DO
        IF NOT FC_IsFinite(arSplit[k]) THEN
            xFault := TRUE;
            arBtThrust[k] := REAL#0.0;
        ELSIF axReady[2 + k] THEN
            arBtThrust[k] := LIMIT(-GVL_PAR.arBtMax[k], arSplit[k], GVL_PAR.arBtMax[k]);
        ELSE
            arBtThrust[k] := REAL#0.0;
        END_IF;
    END_FOR;
    (* ---- the loads these thrusts give, for the moving average ---- *)
    FOR k := 1 TO 2 DO
        arGx[k] := arAzThrust[k] * COS(arAngle[k]);
        arGy[k] := arAzThrust[k] * SIN(arAngle[k]);
    END_FOR;
    arAchieved[1] := arGx[1] + arGx[2];
    arAchieved[2] := arGy[1] + arGy[2] + arBtThrust[1] + arBtThrust[2];
    arAchieved[3] := GVL_PAR.arAzX[1] * arGy[1] - GVL_PAR.arAzY[1] * arGx[1]
        + GVL_PAR.arAzX[2] * arGy[2] - GVL_PAR.arAzY[2] * arGx[2]
        + GVL_PAR.arBtX[1] * arBtThrust[1] + GVL_PAR.arBtX[2] * arBtThrust[2];
END_FUNCTION_BLOCK
