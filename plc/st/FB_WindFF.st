FUNCTION_BLOCK FB_WindFF
(* tau_W of Eq. (2): minus the wind load of the filtered relative wind, from the
   vessel's coefficient tables (0..180 deg off the bow, mirrored to port).
   A load that is no number (a wind beyond the REAL range, or not a number) gives
   no feed-forward, and xFault for the scan. *)
VAR_INPUT
    rU : REAL;              (* filtered relative wind: speed * COS(from) (m/s) *)
    rV : REAL;              (* speed * SIN(from) (m/s) *)
END_VAR
VAR_OUTPUT
    arTau : T_Real3;        (* kN, kN, kN.m *)
    xFault : BOOL;
END_VAR
VAR_TEMP
    rSpeed : REAL;          (* m/s *)
    rAng : REAL;            (* deg off the bow *)
    rSide : REAL;           (* +1 starboard, -1 port *)
    rQ : REAL;              (* dynamic pressure (kPa) *)
    rG : REAL;
    k : INT;
END_VAR
VAR CONSTANT
    CALM : REAL := 0.001;                   (* m/s: below this, no wind load *)
    DEG_PER_RAD : REAL := 57.2957795130823;  (* deg per rad *)
END_VAR
    xFault := FALSE;
    rSpeed := SQRT(rU * rU + rV * rV);
    IF rSpeed < CALM THEN
        arTau[1] := 0.0;
        arTau[2] := 0.0;
        arTau[3] := 0.0;
        RETURN;
    END_IF;
    rAng := FC_Atan2(ABS(rV), rU) * DEG_PER_RAD;
    IF rV >= REAL#0.0 THEN
        rSide := 1.0;
    ELSE
        rSide := -1.0;
    END_IF;
    rQ := REAL#0.5 * GVL_PAR.rRhoAir * rSpeed * rSpeed / REAL#1000.0;
    rG := GVL_PAR.rWindFfGain;
    arTau[1] := -rG * rQ * FC_Interp(rAng, GVL_PAR.iWindN, GVL_PAR.arWindDeg, GVL_PAR.arWindX);
    arTau[2] := -rG * rQ * rSide
        * FC_Interp(rAng, GVL_PAR.iWindN, GVL_PAR.arWindDeg, GVL_PAR.arWindY);
    arTau[3] := -rG * rQ * rSide
        * FC_Interp(rAng, GVL_PAR.iWindN, GVL_PAR.arWindDeg, GVL_PAR.arWindN);
    xFault := NOT (FC_IsFinite(arTau[1]) AND FC_IsFinite(arTau[2]) AND FC_IsFinite(arTau[3]));
    IF xFault THEN
        FOR k := 1 TO 3 DO
            arTau[k] := REAL#0.0;
        END_FOR;
    END_IF;
END_FUNCTION_BLOCK
