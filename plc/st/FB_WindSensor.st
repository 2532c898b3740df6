FUNCTION_BLOCK FB_WindSensor
(* Anemometer check and mean-wind filter on the relative wind vector
   (speed times cos and sin of the direction it comes from, off the bow).
   The filtered wind is held while the sensor is unusable (a speed or direction
   that is no number makes it unusable). A filtered wind that a step takes out
   of the REAL range starts again at calm; xFault says so for the scan. *)
VAR_INPUT
    rSpeed : REAL;          (* m/s *)
    rFromRelDeg : REAL;     (* deg *)
    xGood : BOOL;
END_VAR
VAR_OUTPUT
    rU : REAL;
    rV : REAL;
    xValid : BOOL;
    xFault : BOOL;
END_VAR
VAR
    fbCheck : FB_RefCheck;
END_VAR
VAR_TEMP
    rA : REAL;              (* filter gain of this scan *)
    rG : REAL;              (* direction (rad) *)
END_VAR
VAR CONSTANT
    DEG : REAL := 0.0174532925199433;   (* rad per degree *)
END_VAR
    fbCheck(xGood := xGood, rV1 := rSpeed, rV2 := rFromRelDeg, rRate1 := 0.0, rRate2 := 0.0,
        xAngular := FALSE, rJump := 1.0E6, diFreezeN := FC_Scans(GVL_PAR.rWindFreezeS, GVL_PAR.rCycleS),
        diRecoverN := FC_Scans(GVL_PAR.rGyroRecoverS, GVL_PAR.rCycleS));
    xValid := fbCheck.xUsable;
    xFault := FALSE;
    IF xValid THEN
        rA := REAL#1.0 - EXP(-GVL_PAR.rCycleS / GVL_PAR.rWindFilterTs);
        rG := rFromRelDeg * DEG;
        rU := rU + rA * (rSpeed * COS(rG) - rU);
        rV := rV + rA * (rSpeed * SIN(rG) - rV);
        IF NOT (FC_IsFinite(rU) AND FC_IsFinite(rV)) THEN
            xFault := TRUE;
            rU := REAL#0.0;
            rV := REAL#0.0;
        END_IF;
    END_IF;
END_FUNCTION_BLOCK
