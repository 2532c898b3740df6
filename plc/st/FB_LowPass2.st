FUNCTION_BLOCK FB_LowPass2
(* Two cascaded first-order stages; the velocity is (rX1 - rX2) / T.
   With xWrap (a heading in rad), both states move by a whole turn when the
   output leaves [-pi, pi); rShift says by how much. *)
VAR_INPUT
    rIn : REAL;
    rGain : REAL;           (* 1 - EXP(-dt / T) *)
    xReset : BOOL;          (* start at rest at rIn *)
    xWrap : BOOL;
END_VAR
VAR_OUTPUT
    rX1 : REAL;
    rX2 : REAL;
    rShift : REAL;
END_VAR
VAR CONSTANT
    PI : REAL := 3.14159265358979;
    TWO_PI : REAL := 6.28318530717959;
END_VAR
    rShift := 0.0;
    IF xReset THEN
        rX1 := rIn;
        rX2 := rIn;
        RETURN;
    END_IF;
    rX1 := rX1 + rGain * (rIn - rX1);
    rX2 := rX2 + rGain * (rX1 - rX2);
    IF xWrap AND rX2 >= PI THEN
        rShift := TWO_PI;
    ELSIF xWrap AND rX2 < -PI THEN
        rShift := -TWO_PI;
    END_IF;
    rX1 := rX1 - rShift;
    rX2 := rX2 - rShift;
END_FUNCTION_BLOCK
