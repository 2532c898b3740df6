FUNCTION_BLOCK FB_WindFF
(* tau_W of Eq. (2): minus the wind load of the filtered relative wind, from the
   vessel's coefficient tables (0..180 deg off the bow, mirrored to port). *)
VAR_INPUT
    rU : REAL;              (* filtered relative wind: speed * COS(from) (m/s) *)
    rV : REAL;              (* speed * SIN(from) (m/s) *)
END_VAR
VAR_OUTPUT
    arTau : ARRAY[1..3] OF REAL;   (* kN, kN, kN.m *)
END_VAR
VAR
    rSpeed : REAL;
    rAng : REAL;
    rSide : REAL;
    rQ : REAL;
    rG : REAL;
END_VAR
    rSpeed := SQRT(rU * rU + rV * rV);
    IF rSpeed < 0.001 THEN
        arTau[1] := 0.0;
        arTau[2] := 0.0;
        arTau[3] := 0.0;
        RETURN;
    END_IF;
    rAng := FC_Atan2(ABS(rV), rU) * 57.2957795130823;
    IF rV >= 0.0 THEN
        rSide := 1.0;
    ELSE
        rSide := -1.0;
    END_IF;
    rQ := 0.5 * GVL_PAR.rRhoAir * rSpeed * rSpeed / 1000.0;
    rG := GVL_PAR.rWindFfGain;
    arTau[1] := -rG * rQ * FC_Interp(rAng, GVL_PAR.iWindN, GVL_PAR.arWindDeg, GVL_PAR.arWindX);
    arTau[2] := -rG * rQ * rSide
        * FC_Interp(rAng, GVL_PAR.iWindN, GVL_PAR.arWindDeg, GVL_PAR.arWindY);
    arTau[3] := -rG * rQ * rSide
        * FC_Interp(rAng, GVL_PAR.iWindN, GVL_PAR.arWindDeg, GVL_PAR.arWindN);
END_FUNCTION_BLOCK
