(* Small functions shared by the regulator's blocks. *)

FUNCTION FC_WrapPi : REAL
(* An angle wrapped by whole turns into [-pi, pi) (rad). Beyond a million radians
   (REAL then cannot tell a turn apart), infinite or NaN, it is no angle and comes
   back unchanged: the loops below would never end on it. *)
VAR_INPUT
    rAngle : REAL;
END_VAR
VAR CONSTANT
    PI : REAL := 3.14159265358979;
    TWO_PI : REAL := 6.28318530717959;
    LIMIT : REAL := 1.0E6;
END_VAR
    IF NOT (ABS(rAngle) <= LIMIT) THEN
        FC_WrapPi := rAngle;
        RETURN;
    END_IF;
    IF ABS(rAngle) > 2.0 * TWO_PI THEN  (* many turns: take them off at once *)
        rAngle := rAngle - TWO_PI * DINT_TO_REAL(REAL_TO_DINT(rAngle / TWO_PI));
    END_IF;
    WHILE rAngle >= PI DO
        rAngle := rAngle - TWO_PI;
    END_WHILE;
    WHILE rAngle < -PI DO
        rAngle := rAngle + TWO_PI;
    END_WHILE;
    FC_WrapPi := rAngle;
END_FUNCTION

FUNCTION FC_Atan2 : REAL
(* Four-quadrant arc tangent of rY / rX (rad), from the standard ATAN. *)
VAR_INPUT
    rY : REAL;
    rX : REAL;
END_VAR
VAR CONSTANT
    PI : REAL := 3.14159265358979;
END_VAR
    IF rX > 0.0 THEN
        FC_Atan2 := ATAN(rY / rX);
    ELSIF rX < 0.0 AND rY >= 0.0 THEN
        FC_Atan2 := ATAN(rY / rX) + PI;
    ELSIF rX < 0.0 THEN
        FC_Atan2 := ATAN(rY / rX) - PI;
    ELSIF rY > 0.0 THEN
        FC_Atan2 := PI / 2.0;
    ELSIF rY < 0.0 THEN
        FC_Atan2 := -PI / 2.0;
    ELSE
        FC_Atan2 := 0.0;
    END_IF;
END_FUNCTION

FUNCTION FC_Interp : REAL
(* Linear interpolation in the first iN points of a table, clamped at its ends. *)
VAR_INPUT
    rX : REAL;
    iN : INT;
END_VAR
VAR_IN_OUT
    arXs : ARRAY[1..20] OF REAL;
    arYs : ARRAY[1..20] OF REAL;
END_VAR
VAR
    k : INT;
END_VAR
    IF rX <= arXs[1] THEN
        FC_Interp := arYs[1];
        RETURN;
    END_IF;
    FOR k := 2 TO iN DO
        IF rX <= arXs[k] THEN
            FC_Interp := arYs[k - 1] + (arYs[k] - arYs[k - 1]) * (rX - arXs[k - 1])
                / (arXs[k] - arXs[k - 1]);
            RETURN;
        END_IF;
    END_FOR;
    FC_Interp := arYs[iN];
END_FUNCTION

FUNCTION FC_Scans : DINT
(* A duration in whole scans of the task (nearest). *)
VAR_INPUT
    rSeconds : REAL;
END_VAR
    FC_Scans := REAL_TO_DINT(rSeconds / GVL_PAR.rCycleS);
END_FUNCTION
