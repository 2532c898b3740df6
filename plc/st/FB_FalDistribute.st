FUNCTION_BLOCK FB_FalDistribute
(* Unsaturated thrust components, in configuration iConfig, for the demand
   (rShare * X, rShare * Y, N): the 3x3 system of Eqs. (5)-(6), solved by
   Cramer's rule. Thrust acts on the hull; index 1 is port, 2 starboard. *)
VAR_INPUT
    arTau : ARRAY[1..3] OF REAL;        (* kN, kN, kN.m *)
    rShare : REAL;
    rXbt : REAL;                        (* equivalent bow thruster x (m) *)
    iConfig : INT;
    xPsOk : BOOL;
END_VAR
VAR_OUTPUT
    arFx : ARRAY[1..2] OF REAL;
    arFy : ARRAY[1..2] OF REAL;
    rTbt : REAL;
END_VAR
VAR
    A : ARRAY[1..3, 1..3] OF REAL;
    b : ARRAY[1..3] OF REAL;
    u : ARRAY[1..3] OF REAL;
    rDet : REAL;
    xp : REAL;
    yp : REAL;
    xs : REAL;
    ys : REAL;
    i : INT;
    j : INT;
END_VAR
    b[1] := rShare * arTau[1];
    b[2] := rShare * arTau[2];
    b[3] := arTau[3];
    arFx[1] := 0.0;
    arFx[2] := 0.0;
    arFy[1] := 0.0;
    arFy[2] := 0.0;
    rTbt := 0.0;
    xp := GVL_PAR.arAzX[1];
    yp := GVL_PAR.arAzY[1];
    xs := GVL_PAR.arAzX[2];
    ys := GVL_PAR.arAzY[2];
    IF iConfig >= 1 AND iConfig <= 6 THEN
        (* columns: what one unit of each unknown gives in X, Y and N *)
        FOR i := 1 TO 3 DO
            FOR j := 1 TO 3 DO
                A[i, j] := 0.0;
            END_FOR;
        END_FOR;
        CASE iConfig OF
            1:  A[1, 1] := 1.0;  A[3, 1] := -yp;
                A[2, 2] := 1.0;  A[3, 2] := xs;
                A[2, 3] := 1.0;  A[3, 3] := rXbt;
            2:  A[2, 1] := 1.0;  A[3, 1] := xp;
                A[1, 2] := 1.0;  A[3, 2] := -ys;
                A[2, 3] := 1.0;  A[3, 3] := rXbt;
            3:  A[1, 1] := 1.0;  A[3, 1] := -yp;
                A[1, 2] := 1.0;  A[3, 2] := -ys;
                A[2, 3] := 1.0;  A[3, 3] := rXbt;
            4:  A[1, 1] := 1.0;  A[3, 1] := -yp;
                A[2, 2] := 1.0;  A[3, 2] := xp;
                A[2, 3] := 1.0;  A[3, 3] := rXbt;
            5:  A[1, 1] := 1.0;  A[3, 1] := -ys;
                A[2, 2] := 1.0;  A[3, 2] := xs;
                A[2, 3] := 1.0;  A[3, 3] := rXbt;
            6:  A[1, 1] := 1.0;  A[3, 1] := -yp;
                A[1, 2] := 1.0;  A[3, 2] := -ys;
                A[2, 3] := 2.0;  A[3, 3] := xp + xs;
        END_CASE;
        rDet := A[1, 1] * (A[2, 2] * A[3, 3] - A[2, 3] * A[3, 2])
            - A[1, 2] * (A[2, 1] * A[3, 3] - A[2, 3] * A[3, 1])
            + A[1, 3] * (A[2, 1] * A[3, 2] - A[2, 2] * A[3, 1]);
        IF ABS(rDet) < 1.0E-6 THEN
            u[1] := 0.0;
            u[2] := 0.0;
            u[3] := 0.0;
        ELSE
            u[1] := (b[1] * (A[2, 2] * A[3, 3] - A[2, 3] * A[3, 2])
                - A[1, 2] * (b[2] * A[3, 3] - A[2, 3] * b[3])
                + A[1, 3] * (b[2] * A[3, 2] - A[2, 2] * b[3])) / rDet;
            u[2] := (A[1, 1] * (b[2] * A[3, 3] - A[2, 3] * b[3])
                - b[1] * (A[2, 1] * A[3, 3] - A[2, 3] * A[3, 1])
                + A[1, 3] * (A[2, 1] * b[3] - b[2] * A[3, 1])) / rDet;
            u[3] := (A[1, 1] * (A[2, 2] * b[3] - b[2] * A[3, 2])
                - A[1, 2] * (A[2, 1] * b[3] - b[2] * A[3, 1])
                + b[1] * (A[2, 1] * A[3, 2] - A[2, 2] * A[3, 1])) / rDet;
        END_IF;
        CASE iConfig OF
            1:  arFx[1] := u[1];  arFy[2] := u[2];  rTbt := u[3];
            2:  arFy[1] := u[1];  arFx[2] := u[2];  rTbt := u[3];
            3:  arFx[1] := u[1];  arFx[2] := u[2];  rTbt := u[3];
            4:  arFx[1] := u[1];  arFy[1] := u[2];  rTbt := u[3];
            5:  arFx[2] := u[1];  arFy[2] := u[2];  rTbt := u[3];
            6:  arFx[1] := u[1];  arFx[2] := u[2];  arFy[1] := u[3];  arFy[2] := u[3];
        END_CASE;
    ELSIF iConfig = 7 THEN
        IF xPsOk THEN
            arFx[1] := b[1];
            arFy[1] := b[2];
        ELSE
            arFx[2] := b[1];
            arFy[2] := b[2];
        END_IF;
    ELSIF iConfig = 8 THEN
        rTbt := b[2];
    END_IF;
END_FUNCTION_BLOCK
