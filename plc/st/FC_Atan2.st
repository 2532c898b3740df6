FUNCTION FC_Atan2 : REAL
(* Four-quadrant arc tangent of rY / rX (rad), from the standard ATAN. *)
VAR_INPUT
    rY : REAL;
    rX : REAL;
END_VAR
VAR CONSTANT
    PI : REAL := 3.14159265358979;
    HALF_PI : REAL := 1.5707963267949;
END_VAR
    IF rX > REAL#0.0 THEN
        FC_Atan2 := ATAN(rY / rX);
    ELSIF rX < REAL#0.0 AND rY >= REAL#0.0 THEN
        FC_Atan2 := ATAN(rY / rX) + PI;
    ELSIF rX < REAL#0.0 THEN
        FC_Atan2 := ATAN(rY / rX) - PI;
    ELSIF rY > REAL#0.0 THEN
        FC_Atan2 := HALF_PI;
    ELSIF rY < REAL#0.0 THEN
        FC_Atan2 := -HALF_PI;
    ELSE
        FC_Atan2 := REAL#0.0;
    END_IF;
END_FUNCTION
