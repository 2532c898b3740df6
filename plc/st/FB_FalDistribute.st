FUNCTION_BLOCK FB_FalDistribute
(* Unsaturated thrust components, in configuration eConfig, for the demand
   (rShare * X, rShare * Y, N): the 3x3 system of Eqs. (5)-(6), solved by
   Cramer's rule. Thrust acts on the hull; index 1 is port, 2 starboard. *)
VAR_INPUT
    arTau : T_Real3;                    (* kN, kN, kN.m *)
    rShare : REAL;
    rXbt : REAL;                        (* equivalent bow thruster x (m) *)
    eConfig : E_FalConfig;
    xPsOk : BOOL;
END_VAR
VAR_OUTPUT
    arFx : T_Real2;
    arFy : T_Real2;
    rTbt : REAL;
END_VAR
VAR_TEMP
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
VAR CONSTANT
    SINGULAR : REAL := 1.0E-6;          (* a determinant below this: no solution *)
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
    IF eConfig >= E_FalConfig.SPLIT_PS AND eConfig <= E_FalConfig.NO_TUNNEL THEN
        (* columns: what one unit of each unknown gives in X, Y and N *)
        FOR i := 1 TO 3 DO
            FOR j := 1 TO 3 DO
                A[i, j] := 0.0;
            END_FOR;
        END_FOR;
        CASE eConfig OF
            E_FalConfig.SPLIT_PS:
                A[1, 1] := 1.0;  A[3, 1] := -yp;
                A[2, 2] := 1.0;  A[3, 2] := xs;
                A[2, 3] := 1.0;  A[3, 3] := rXbt;
            E_FalConfig.SPLIT_SB:
                A[2, 1] := 1.0;  A[3, 1] := xp;
                A[1, 2] := 1.0;  A[3, 2] := -ys;
                A[2, 3] := 1.0;  A[3, 3] := rXbt;
            E_FalConfig.ALONG:
                A[1, 1] := 1.0;  A[3, 1] := -yp;
                A[1, 2] := 1.0;  A[3, 2] := -ys;
                A[2, 3] := 1.0;  A[3, 3] := rXbt;
            E_FalConfig.PS_FREE:
                A[1, 1] := 1.0;  A[3, 1] := -yp;
                A[2, 2] := 1.0;  A[3, 2] := xp;
                A[2, 3] := 1.0;  A[3, 3] := rXbt;
            E_FalConfig.SB_FREE:
                A[1, 1] := 1.0;  A[3, 1] := -ys;
                A[2, 2] := 1.0;  A[3, 2] := xs;
                A[2, 3] := 1.0;  A[3, 3] := rXbt;
            E_FalConfig.NO_TUNNEL:
                A[1, 1] := 1.0;  A[3, 1] := -yp;
                A[1, 2] := 1.0;  A[3, 2] := -ys;
                A[2, 3] := 2.0;  A[3, 3] := xp + xs;
        END_CASE;
        rDet := A[1, 1] * (A[2, 2] * A[3, 3] - A[2, 3] * A[3, 2])
            - A[1, 2] * (A[2, 1] * A[3, 3] - A[2, 3] * A[3, 1])
            + A[1, 3] * (A[2, 1] * A[3, 2] - A[2, 2] * A[3, 1]);
        IF ABS(rDet) < SINGULAR THEN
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
        CASE eConfig OF
            E_FalConfig.SPLIT_PS:
                arFx[1] := u[1];  arFy[2] := u[2];  rTbt := u[3];
            E_FalConfig.SPLIT_SB:
                arFy[1] := u[1];  arFx[2] := u[2];  rTbt := u[3];
            E_FalConfig.ALONG:
                arFx[1] := u[1];  arFx[2] := u[2];  rTbt := u[3];
            E_FalConfig.PS_FREE:
                arFx[1] := u[1];  arFy[1] := u[2];  rTbt := u[3];
            E_FalConfig.SB_FREE:
                arFx[2] := u[1];  arFy[2] := u[2];  rTbt := u[3];
            E_FalConfig.NO_TUNNEL:
                arFx[1] := u[1];  arFx[2] := u[2];  arFy[1] := u[3];  arFy[2] := u[3];
        END_CASE;
    ELSIF eConfig = E_FalConfig.ONE_AZIMUTH THEN
        IF xPsOk THEN
            arFx[1] := b[1];
            arFy[1] := b[2];
        ELSE
            arFx[2] := b[1];
            arFy[2] := b[2];
        END_IF;
    ELSIF eConfig = E_FalConfig.TUNNELS_ONLY THEN
        rTbt := b[2];
    END_IF;
END_FUNCTION_BLOCK
