FUNCTION_BLOCK FB_PassiveObserver
(* The nonlinear passive wave-filtering observer of Fossen & Strand (1999), one cycle
   per call, explicit Euler, fixed gains. Per degree of freedom k (north, east,
   heading): a second-order wave model, a bias and the low-frequency kinetics,
     y~      = y - (eta + xi2)                     (heading wrapped to +-pi)
     xi1'    = xi2 + K1a y~
     xi2'    = -w0^2 xi1 - 2 lambda w0 xi2 + K1b y~
     eta'    = R(psi) nu + K2 y~
     b'      = -b / T + K3 y~
     M nu'   = -D nu + R(psi)^T (b + K4 y~) + tau
   with K1a = -2 (zeta_n - lambda) wc / w0, K1b = 2 w0 (zeta_n - lambda), K2 = wc,
   K3 = k3 M, K4 = k4 M (GVL_PAR.rObs*, arObs*; M and D from the vessel file).
   Units: m, rad, s; kN, kN.m; t, t.m2. Positions are kept relative to the first fix
   (the local origin), so that REAL keeps its resolution.
   Dead reckoning: without a position reference (xPosValid FALSE) the position
   innovation is zero and the model runs on tau and the bias it learned; without a
   gyro the heading's is zero too. A returning reference is ramped in over
   GVL_PAR.rObsResumeS, so that the estimate, and the thrust, does not jump.
   A state that leaves the REAL range starts the observer again at the fix, with
   xFault for the scan. *)
VAR_INPUT
    arY : T_Real3;                 (* voted north, east (m), heading (rad) *)
    xPosValid : BOOL;
    xPsiValid : BOOL;
    arTau : T_Real3;               (* commanded forces, body frame (kN, kN, kN.m) *)
    xReset : BOOL;                 (* start at rest at arY *)
END_VAR
VAR_OUTPUT
    arPos : T_Real3;               (* filtered north, east (m), heading (rad, [-pi, pi)) *)
    arVel : T_Real3;               (* earth-frame velocity (m/s, m/s, rad/s) *)
    arBias : T_Real3;              (* bias, earth frame (kN, kN, kN.m) *)
    xFault : BOOL;
END_VAR
VAR
    arXi1 : T_Real3;
    arXi2 : T_Real3;
    arEta : T_Real3;               (* from the origin; heading absolute *)
    arNu : T_Real3;                (* body frame *)
    arB : T_Real3;
    arOrigin : T_Real2;            (* north, east of the local origin (m) *)
    rResume : REAL := REAL#1.0;    (* innovation weight of the position, 0..1 *)
END_VAR
VAR_TEMP
    arYt : T_Real3;
    arF : T_Real3;
    arFBody : T_Real3;
    arNuE : T_Real3;
    rDt : REAL;
    rW0 : REAL;
    rWc : REAL;
    rDz : REAL;
    rK1a : REAL;
    rK1b : REAL;
    rLw0 : REAL;
    rPsi : REAL;
    rCos : REAL;
    rSin : REAL;
    rXi1 : REAL;
    rXi2 : REAL;
    rNu : REAL;
    xOk : BOOL;
    k : INT;
END_VAR
VAR CONSTANT
    TWO_PI : REAL := 6.28318530717959;
END_VAR
    xFault := FALSE;
    IF xReset THEN
        FOR k := 1 TO 3 DO
            arXi1[k] := REAL#0.0;
            arXi2[k] := REAL#0.0;
            arEta[k] := REAL#0.0;
            arNu[k] := REAL#0.0;
            arB[k] := REAL#0.0;
        END_FOR;
        arOrigin[1] := arY[1];
        arOrigin[2] := arY[2];
        arEta[3] := FC_WrapPi(arY[3]);
        rResume := REAL#1.0;
    ELSE
        rDt := GVL_PAR.rCycleS;
        rW0 := TWO_PI / GVL_PAR.rObsWavePeriodS;
        rWc := GVL_PAR.rObsCutoffRatio * rW0;
        rDz := GVL_PAR.rObsNotchDamping - GVL_PAR.rObsWaveDamping;
        rK1a := -REAL#2.0 * rDz * rWc / rW0;
        rK1b := REAL#2.0 * rW0 * rDz;
        rLw0 := GVL_PAR.rObsWaveDamping * rW0;
        IF xPosValid THEN
            rResume := MIN(REAL#1.0, rResume + rDt / GVL_PAR.rObsResumeS);
            arYt[1] := rResume * (arY[1] - arOrigin[1] - arEta[1] - arXi2[1]);
            arYt[2] := rResume * (arY[2] - arOrigin[2] - arEta[2] - arXi2[2]);
        ELSE
            rResume := REAL#0.0;
            arYt[1] := REAL#0.0;
            arYt[2] := REAL#0.0;
        END_IF;
        IF xPsiValid THEN
            arYt[3] := FC_WrapPi(arY[3] - arEta[3] - arXi2[3]);
            rPsi := arY[3];
        ELSE
            arYt[3] := REAL#0.0;
            rPsi := arEta[3];
        END_IF;
        rCos := COS(rPsi);
        rSin := SIN(rPsi);
        FOR k := 1 TO 3 DO
            arF[k] := arB[k] + GVL_PAR.arObsK4[k] * GVL_PAR.arObsMass[k] * arYt[k];
        END_FOR;
        arFBody[1] := rCos * arF[1] + rSin * arF[2];
        arFBody[2] := -rSin * arF[1] + rCos * arF[2];
        arFBody[3] := arF[3];
        arNuE[1] := rCos * arNu[1] - rSin * arNu[2];
        arNuE[2] := rSin * arNu[1] + rCos * arNu[2];
        arNuE[3] := arNu[3];
        xOk := TRUE;
        FOR k := 1 TO 3 DO
            rXi1 := arXi1[k];
            rXi2 := arXi2[k];
            arXi1[k] := rXi1 + rDt * (rXi2 + rK1a * arYt[k]);
            arXi2[k] := rXi2 + rDt * (-rW0 * rW0 * rXi1 - REAL#2.0 * rLw0 * rXi2 + rK1b * arYt[k]);
            arEta[k] := arEta[k] + rDt * (arNuE[k] + rWc * arYt[k]);
            rNu := arNu[k];
            arNu[k] := rNu + rDt * (-GVL_PAR.arObsDamp[k] * rNu + arFBody[k] + arTau[k])
                / GVL_PAR.arObsMass[k];
            arB[k] := arB[k] + rDt * (-arB[k] / GVL_PAR.rObsBiasTs
                + GVL_PAR.arObsK3[k] * GVL_PAR.arObsMass[k] * arYt[k]);
            xOk := xOk AND FC_IsFinite(arXi1[k]) AND FC_IsFinite(arXi2[k])
                AND FC_IsFinite(arEta[k]) AND FC_IsFinite(arNu[k]) AND FC_IsFinite(arB[k]);
        END_FOR;
        arEta[3] := FC_WrapPi(arEta[3]);
        IF NOT xOk THEN
            (* start again at rest at the fix, or where the estimate last was *)
            IF xPosValid THEN
                arOrigin[1] := arY[1];
                arOrigin[2] := arY[2];
            ELSE
                arOrigin[1] := arPos[1];
                arOrigin[2] := arPos[2];
            END_IF;
            FOR k := 1 TO 3 DO
                arXi1[k] := REAL#0.0;
                arXi2[k] := REAL#0.0;
                arEta[k] := REAL#0.0;
                arNu[k] := REAL#0.0;
                arB[k] := REAL#0.0;
            END_FOR;
            arEta[3] := FC_WrapPi(rPsi);
            rResume := REAL#1.0;
            xFault := TRUE;
        END_IF;
    END_IF;
    rCos := COS(arEta[3]);
    rSin := SIN(arEta[3]);
    arPos[1] := arOrigin[1] + arEta[1];
    arPos[2] := arOrigin[2] + arEta[2];
    arPos[3] := arEta[3];
    arVel[1] := rCos * arNu[1] - rSin * arNu[2];
    arVel[2] := rSin * arNu[1] + rCos * arNu[2];
    arVel[3] := arNu[3];
    arBias := arB;
END_FUNCTION_BLOCK
