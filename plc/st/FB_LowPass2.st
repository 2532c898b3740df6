FUNCTION_BLOCK FB_LowPass2
(* Two cascaded first-order stages; the velocity is (rX1 - rX2) / T.
   With xWrap (a heading in rad), both states move by a whole turn when the
   output leaves [-pi, pi); rShift says by how much.
   Numbers only: an input that is NaN or infinite is not followed (the states
   hold), and states that a step takes out of the REAL range start again at
   rest at the input; xFault says so for the scan. *)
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
    xFault : BOOL;
END_VAR
VAR CONSTANT
    PI : REAL := 3.14159265358979;
    TWO_PI : REAL := 6.28318530717959;
END_VAR
    rShift := REAL#0.0;
    xFault := NOT FC_IsFinite(rIn);
    IF xFault THEN
        RETURN;
    END_IF;
    IF xReset THEN
        rX1 := rIn;
        rX2 := rIn;
        RETURN;
    END_IF;
    rX1 := rX1 + rGain * (rIn - rX1);
    rX2 := rX2 + rGain * (rX1 - rX2);
    IF NOT (FC_IsFinite(rX1) AND FC_IsFinite(rX2)) THEN
        xFault := TRUE;
        rX1 := rIn;
        rX2 := rIn;
    END_IF;
    IF xWrap AND rX2 >= PI THEN
        rShift := TWO_PI;
    ELSIF xWrap AND rX2 < -PI THEN
        rShift := -TWO_PI;
    END_IF;
    rX1 := rX1 - rShift;
    rX2 := rX2 - rShift;
END_FUNCTION_BLOCK
