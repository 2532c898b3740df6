FUNCTION_BLOCK FB_RefFilter
(* Critically damped second-order reference with speed limits: the desired
   north, east (m) and heading (rad) follow the operator's set-point smoothly.
   A step that leaves the REAL range (a velocity or position that is no number)
   starts the reference again at rest at arStart, and says so in xFault: what
   LIMIT makes of a NaN (compilers differ) is never kept. *)
VAR_INPUT
    arSetpoint : T_Real3;   (* m, m, rad *)
    xReset : BOOL;          (* start at rest at arStart *)
    arStart : T_Real3;      (* where to start, and to restart on a fault *)
END_VAR
VAR_OUTPUT
    arPos : T_Real3;
    arVel : T_Real3;
    xFault : BOOL;
END_VAR
VAR_TEMP
    arErr : ARRAY[1..3] OF REAL;
    arMax : ARRAY[1..3] OF REAL;
    rW : REAL;
    rAcc : REAL;
    rVelNext : REAL;
    k : INT;
END_VAR
VAR CONSTANT
    TWO_PI : REAL := 6.28318530717959;
    DEG : REAL := 0.0174532925199433;   (* rad per degree *)
END_VAR
    xFault := FALSE;
    IF xReset THEN
        FOR k := 1 TO 3 DO
            arPos[k] := arStart[k];
            arVel[k] := 0.0;
        END_FOR;
        RETURN;
    END_IF;
    rW := TWO_PI / GVL_PAR.rRefPeriodS;
    arErr[1] := arSetpoint[1] - arPos[1];
    arErr[2] := arSetpoint[2] - arPos[2];
    arErr[3] := FC_WrapPi(arSetpoint[3] - arPos[3]);
    arMax[1] := GVL_PAR.rRefMaxSpeed;
    arMax[2] := GVL_PAR.rRefMaxSpeed;
    arMax[3] := GVL_PAR.rRefMaxYawRateDeg * DEG;
    FOR k := 1 TO 3 DO
        rAcc := rW * rW * arErr[k] - REAL#2.0 * rW * arVel[k];
        rVelNext := arVel[k] + rAcc * GVL_PAR.rCycleS;
        xFault := xFault OR NOT FC_IsFinite(rVelNext);
        arVel[k] := LIMIT(-arMax[k], rVelNext, arMax[k]);
        arPos[k] := arPos[k] + arVel[k] * GVL_PAR.rCycleS;
        xFault := xFault OR NOT FC_IsFinite(arPos[k]);
    END_FOR;
    IF xFault THEN
        FOR k := 1 TO 3 DO
            arPos[k] := arStart[k];
            arVel[k] := REAL#0.0;
        END_FOR;
    END_IF;
    arPos[3] := FC_WrapPi(arPos[3]);
END_FUNCTION_BLOCK
