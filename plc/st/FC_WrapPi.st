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
    FOUR_PI : REAL := 12.5663706143592;     (* beyond two turns: take them off at once *)
    MAX_ANGLE : REAL := 1.0E6;              (* rad *)
END_VAR
    IF NOT (ABS(rAngle) <= MAX_ANGLE) THEN
        FC_WrapPi := rAngle;
        RETURN;
    END_IF;
    IF ABS(rAngle) > FOUR_PI THEN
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
