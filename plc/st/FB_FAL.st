FUNCTION_BLOCK FB_FAL
(* Force allocation, Eqs. (3)-(6), with degraded modes for DP-2.
   Configurations (eConfig, E_FalConfig):
     SPLIT_PS (6a) port azimuth along x, starboard azimuth across (sway to port aft)
     SPLIT_SB (6b) port azimuth across, starboard azimuth along x (sway to starboard)
     ALONG (6c) both azimuths along x
     PS_FREE only the port azimuth ready: it steers freely, with the tunnels
     SB_FREE only the starboard azimuth ready, likewise
     NO_TUNNEL no tunnel ready: both azimuths steer, sharing sway equally
     ONE_AZIMUTH one azimuth alone: X and Y, yaw not controlled
     TUNNELS_ONLY tunnels alone: Y and N (two) or Y (one); X not controlled
     NOTHING nothing ready
   The first three switch by Eq. (6) with the margin a on entering and leaving and a
   minimum dwell. Past the thrusters' limits, N is kept and X and Y are scaled
   back by a common factor (heading first).
   Numbers only, whatever the demand: a share that comes out NaN is no share
   (MIN and MAX of a NaN differ between compilers), thrust components that
   leave the REAL range are no demand, a tunnel split that is no number is no
   tunnel thrust, and an azimuth angle is only taken from a finite thrust
   vector, so that the angle kept between scans is always a number; xFault
   says so for the scan. *)
VAR_INPUT
    arTau : T_Real3;                    (* kN, kN, kN.m *)
    axReady : T_Bool4;                  (* az_ps, az_sb, bt1, bt2 *)
    arAngleFb : T_Real2;                (* azimuth angles (rad) *)
    xReset : BOOL;
END_VAR
VAR_OUTPUT
    eConfig : E_FalConfig := E_FalConfig.ALONG;
    arAngle : T_Real2;                  (* azimuth angle set-points (rad) *)
    arAzThrust : T_Real2;               (* kN, >= 0 *)
    arBtThrust : T_Real2;               (* kN *)
    arAchieved : T_Real3;               (* loads the set thrusts give *)
    xSaturated : BOOL;
    xDegraded : BOOL;
    xFault : BOOL;
END_VAR
VAR
    fbDist : FB_FalDistribute;
    diDwellN : DINT;
END_VAR
VAR_TEMP
    arCap : T_Real2;                    (* tunnel capacities (kN) *)
    rCapBt : REAL;
    rXbt : REAL;
    xPsOk : BOOL;
    xSbOk : BOOL;
    eNew : E_FalConfig;
    eCand : E_FalConfig;
    xKeep : BOOL;
    rA : REAL;
    rD : REAL;
    rSurge : REAL;                      (* |yaw moment of the surge demand| (kN.m) *)
    arFx : T_Real2;
    arFy : T_Real2;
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
    arSplit : T_Real2;
    arGx : T_Real2;
    arGy : T_Real2;
    k : INT;
END_VAR
    IF xReset THEN
        eConfig := E_FalConfig.ALONG;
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
    IF rCapBt > REAL#0.0 THEN
        rXbt := (GVL_PAR.arBtX[1] * arCap[1] + GVL_PAR.arBtX[2] * arCap[2]) / rCapBt;
    ELSE
        rXbt := 0.0;
    END_IF;
    xPsOk := axReady[1];
    xSbOk := axReady[2];
    (* ---- which configuration ---- *)
    IF xPsOk AND xSbOk AND rCapBt > REAL#0.0 THEN
        IF eConfig > E_FalConfig.ALONG OR eConfig = E_FalConfig.NOTHING THEN
            eConfig := E_FalConfig.ALONG;
            diDwellN := 0;
        END_IF;
        rA := GVL_PAR.rHystKnm;
        rD := rXbt * arTau[2] - arTau[3];
        rSurge := ABS(GVL_PAR.arAzY[1] * arTau[1]);
        IF rD < -rA AND rSurge <= ABS(rD) - rA THEN
            eCand := E_FalConfig.SPLIT_PS;
        ELSIF rD >= rA AND rSurge <= ABS(rD) - rA THEN
            eCand := E_FalConfig.SPLIT_SB;
        ELSE
            eCand := E_FalConfig.ALONG;
        END_IF;
        CASE eConfig OF
            E_FalConfig.SPLIT_PS: xKeep := rD < REAL#0.0 AND rSurge <= ABS(rD) + rA;
            E_FalConfig.SPLIT_SB: xKeep := rD > REAL#0.0 AND rSurge <= ABS(rD) + rA;
        ELSE
            xKeep := eCand = E_FalConfig.ALONG;
        END_CASE;
        IF diDwellN < FC_Scans(GVL_PAR.rMinDwellS, GVL_PAR.rCycleS) OR xKeep THEN
            eNew := eConfig;
        ELSE
            eNew := eCand;
        END_IF;
    ELSIF rCapBt > REAL#0.0 AND (xPsOk OR xSbOk) THEN
        IF xPsOk THEN
            eNew := E_FalConfig.PS_FREE;
        ELSE
            eNew := E_FalConfig.SB_FREE;
        END_IF;
    ELSIF xPsOk AND xSbOk THEN
        eNew := E_FalConfig.NO_TUNNEL;
    ELSIF xPsOk OR xSbOk THEN
        eNew := E_FalConfig.ONE_AZIMUTH;
    ELSIF rCapBt > REAL#0.0 THEN
        eNew := E_FalConfig.TUNNELS_ONLY;
    ELSE
        eNew := E_FalConfig.NOTHING;
    END_IF;
    IF eNew <> eConfig THEN
        eConfig := eNew;
        diDwellN := 0;
    ELSE
        diDwellN := MIN(diDwellN + 1, 1000000);
    END_IF;
    xDegraded := eConfig > E_FalConfig.ALONG OR eConfig = E_FalConfig.NOTHING;
    (* ---- distribute, heading first when saturated ---- *)
    fbDist(arTau := arTau, rShare := 1.0, rXbt := rXbt, eConfig := eConfig, xPsOk := xPsOk);
    arFx := fbDist.arFx;
    arFy := fbDist.arFy;
    rTbt := fbDist.rTbt;
    xSaturated := NOT (SQRT(arFx[1] * arFx[1] + arFy[1] * arFy[1]) <= GVL_PAR.arAzMax[1]
        AND SQRT(arFx[2] * arFx[2] + arFy[2] * arFy[2]) <= GVL_PAR.arAzMax[2]
        AND ABS(rTbt) <= rCapBt);
    IF xSaturated AND eConfig <= E_FalConfig.NO_TUNNEL THEN
        (* Keep N, scale X and Y by the largest share that fits. The solution is
           linear in the share, so each limit gives it in closed form: a line
           for the tunnels, a quadratic for an azimuth's thrust circle. *)
        fbDist(arTau := arTau, rShare := 0.0, rXbt := rXbt, eConfig := eConfig, xPsOk := xPsOk);
        rShare := 1.0;
        rDbt := rTbt - fbDist.rTbt;
        IF ABS(fbDist.rTbt) > rCapBt THEN
            rShare := 0.0;
        ELSIF rDbt <> REAL#0.0 THEN
            IF rDbt > REAL#0.0 THEN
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
            rQb := REAL#2.0 * (fbDist.arFx[k] * rDx + fbDist.arFy[k] * rDy);
            rQc := fbDist.arFx[k] * fbDist.arFx[k] + fbDist.arFy[k] * fbDist.arFy[k]
                - GVL_PAR.arAzMax[k] * GVL_PAR.arAzMax[k];
            IF rQc > REAL#0.0 THEN
                rShare := 0.0;
            ELSIF rQa > REAL#0.0 THEN
                rCand := (-rQb + SQRT(rQb * rQb - REAL#4.0 * rQa * rQc)) / (REAL#2.0 * rQa);
                IF rCand = rCand THEN
                    rShare := MIN(rShare, rCand);
                ELSE
                    rShare := REAL#0.0;
                END_IF;
            END_IF;
        END_FOR;
        rShare := MAX(REAL#0.0, rShare);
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
            rThrust := MAX(REAL#0.0, arFx[k] * COS(arAngle[k]) + arFy[k] * SIN(arAngle[k]));
        END_IF;
        rThrust := MIN(rThrust, GVL_PAR.arAzMax[k]);
        IF axReady[k] THEN
            arAzThrust[k] := rThrust * MAX(REAL#0.0, COS(arAngle[k] - arAngleFb[k]));
        ELSE
            arAzThrust[k] := 0.0;
        END_IF;
    END_FOR;
    (* ---- tunnels: the equivalent thrust back by capacity ---- *)
    IF rCapBt <= REAL#0.0 THEN
        arSplit[1] := 0.0;
        arSplit[2] := 0.0;
    ELSIF eConfig = E_FalConfig.TUNNELS_ONLY AND arCap[1] > REAL#0.0 AND arCap[2] > REAL#0.0 THEN
        arSplit[1] := (arTau[3] - GVL_PAR.arBtX[2] * arTau[2]) / (GVL_PAR.arBtX[1] - GVL_PAR.arBtX[2]);
        arSplit[2] := arTau[2] - arSplit[1];
    ELSE
        arSplit[1] := rTbt * arCap[1] / rCapBt;
        arSplit[2] := rTbt * arCap[2] / rCapBt;
    END_IF;
    rOver := MAX(ABS(arSplit[1]) / GVL_PAR.arBtMax[1], ABS(arSplit[2]) / GVL_PAR.arBtMax[2]);
    IF rOver > REAL#1.0 THEN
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
