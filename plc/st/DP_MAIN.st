PROGRAM DP_MAIN
(* The DP regulator of "Rapid prototyping for enhanced dynamic positioning
   systems", one scan per task cycle:
     measurement handling (reference voting, rejection, low-pass filter, or the
     passive wave-filtering observer FB_PassiveObserver by GVL_PAR.iEstimator),
     controller Eq. (2): tau_R = R(psi)^T [-(Kp e + Kd e')] + tau_PD + tau_W,
     force allocation Eqs. (3)-(6) with degraded modes, thrust allocation by
     combinator curves, and supervision (modes, alarms, heartbeat, watchdog).
   No NaN or infinity reaches a set-point: every REAL input is checked for
   being a number (a sensor or thruster feedback that is not is rejected like a
   failed one, with its alarm); an operator set-point that is not leaves the
   last one in force; and any internal state or demand found beyond the REAL
   range is reset to a safe value, with xAlmNumeric for that scan.
   The I/O image is GVL_IO, the parameters GVL_PAR. *)
VAR
    fbGyros : FB_Gyros;
    fbPosRefs : FB_PosRefs;
    fbWind : FB_WindSensor;
    fbLpN : FB_LowPass2;                   (* north *)
    fbLpE : FB_LowPass2;                   (* east *)
    fbLpPsi : FB_LowPass2;                 (* heading *)
    fbObs : FB_PassiveObserver;            (* GVL_PAR.iEstimator = OBSERVER *)
    xObsOn : BOOL;                         (* the observer has started *)
    arEstPos : T_Real3;                    (* the estimate the controller acts on (m, m, rad) *)
    arEstVel : T_Real3;                    (* and its earth-frame rates (m/s, m/s, rad/s) *)
    arTauObs : T_Real3;                    (* last scan's commanded forces less tau_W *)
    fbRef : FB_RefFilter;
    fbAvg : FB_MovingAverage;
    fbWindFF : FB_WindFF;
    fbFal : FB_FAL;
    eMode : E_DpMode;                      (* GVL_IO.iModeActive, as an INT *)
    xHaveEst : BOOL;
    arHold : T_Real3;                      (* filter inputs, held when refs are lost *)
    udiLastBenchHb : UDINT;
    xHbStarted : BOOL;
    diWdN : DINT;
    diHoldN : DINT;
    arSp : T_Real3;                        (* the set-point in force (m, m, rad) *)
END_VAR
VAR_TEMP
    xStale : BOOL;
    xWasAuto : BOOL;
    rEstPsi : REAL;
    arGyroDeg : T_Real2;
    axGyroGood : T_Bool2;
    arRefN : T_Real2;
    arRefE : T_Real2;
    aiRefQ : T_Int2;
    rPsi : REAL;
    rGain : REAL;
    arE : T_Real3;
    arDe : T_Real3;
    arPd : T_Real3;
    arTau : T_Real3;
    arSample : T_Real3;
    axReady : T_Bool4;
    arAngleFb : T_Real2;
    arStart : T_Real3;
    arObsY : T_Real3;
    arFf : T_Real3;                        (* the environmental feed-forward (body) *)
    xNumFault : BOOL;                      (* a state or demand was no number this scan *)
    rCos : REAL;
    rSin : REAL;
    k : INT;
END_VAR
VAR CONSTANT
    DEG : REAL := 0.0174532925199433;      (* rad per degree *)
    TURN_DEG : REAL := 360.0;
    OBSERVER : INT := 1;                   (* GVL_PAR.iEstimator: the passive observer *)
END_VAR
    (* ---- supervision: heartbeat and the bench watchdog ---- *)
    GVL_IO.udiPlcHeartbeat := GVL_IO.udiPlcHeartbeat + 1;
    IF NOT xHbStarted OR GVL_IO.udiBenchHeartbeat <> udiLastBenchHb THEN
        diWdN := 0;
    ELSE
        diWdN := MIN(diWdN + 1, 1000000);
    END_IF;
    udiLastBenchHb := GVL_IO.udiBenchHeartbeat;
    xHbStarted := TRUE;
    xStale := diWdN >= FC_Scans(GVL_PAR.rWatchdogS, GVL_PAR.rCycleS);
    GVL_IO.xAlmWatchdog := xStale;
    IF xStale THEN
        (* hold the set-points, then the defined safe state: no thrust *)
        diHoldN := MIN(diHoldN + 1, 1000000);
        eMode := E_DpMode.SAFE;
        GVL_IO.iModeActive := eMode;
        IF diHoldN >= FC_Scans(GVL_PAR.rWatchdogHoldS, GVL_PAR.rCycleS) THEN
            GVL_IO.rAzPsRpmSp := 0.0;
            GVL_IO.rAzSbRpmSp := 0.0;
            GVL_IO.rBt1PitchSp := 0.0;
            GVL_IO.rBt2PitchSp := 0.0;
            GVL_IO.rAzPsThrustSp := 0.0;
            GVL_IO.rAzSbThrustSp := 0.0;
            GVL_IO.rBt1ThrustSp := 0.0;
            GVL_IO.rBt2ThrustSp := 0.0;
        END_IF;
        RETURN;
    END_IF;
    diHoldN := 0;

    (* ---- measurement handling ---- *)
    xNumFault := FALSE;
    (* the voting predicts from the low-pass filter, whichever estimator the controller
       uses: from the measurements alone, so that a model error never rejects them *)
    rEstPsi := FC_WrapPi(fbLpPsi.rX2);
    arGyroDeg[1] := GVL_IO.rGyro1Heading;
    arGyroDeg[2] := GVL_IO.rGyro2Heading;
    axGyroGood[1] := GVL_IO.xGyro1Valid;
    axGyroGood[2] := GVL_IO.xGyro2Valid;
    fbGyros(arHeadingDeg := arGyroDeg, axGood := axGyroGood, rPred := rEstPsi, rRate := (fbLpPsi.rX1 - fbLpPsi.rX2) / GVL_PAR.rFilterTs);
    IF fbGyros.xValid THEN
        rPsi := fbGyros.rHeading;
    ELSE
        rPsi := rEstPsi;
    END_IF;
    arRefN[1] := GVL_IO.rPosRef1North;
    arRefN[2] := GVL_IO.rPosRef2North;
    arRefE[1] := GVL_IO.rPosRef1East;
    arRefE[2] := GVL_IO.rPosRef2East;
    aiRefQ[1] := GVL_IO.iPosRef1Quality;
    aiRefQ[2] := GVL_IO.iPosRef2Quality;
    fbPosRefs(arNorth := arRefN, arEast := arRefE, aiQuality := aiRefQ, rPsi := rPsi,
        rPredN := fbLpN.rX2, rPredE := fbLpE.rX2,
        rVelN := (fbLpN.rX1 - fbLpN.rX2) / GVL_PAR.rFilterTs,
        rVelE := (fbLpE.rX1 - fbLpE.rX2) / GVL_PAR.rFilterTs);
    fbWind(rSpeed := GVL_IO.rWindSpeed, rFromRelDeg := GVL_IO.rWindDirRel,
        xGood := GVL_IO.xWindValid);
    GVL_IO.xAlmPosRef1 := NOT fbPosRefs.axUsable[1];
    GVL_IO.xAlmPosRef2 := NOT fbPosRefs.axUsable[2];
    GVL_IO.xAlmPosRefLost := NOT fbPosRefs.xValid;
    GVL_IO.xAlmPosRefDisagree := fbPosRefs.xDisagree;
    GVL_IO.xAlmGyro1 := NOT fbGyros.axUsable[1];
    GVL_IO.xAlmGyro2 := NOT fbGyros.axUsable[2];
    GVL_IO.xAlmGyroLost := NOT fbGyros.xValid;
    GVL_IO.xAlmGyroDisagree := fbGyros.xDisagree;
    GVL_IO.xAlmWind := NOT fbWind.xValid;
    IF NOT xHaveEst THEN
        IF fbPosRefs.xValid AND fbGyros.xValid THEN
            arHold[1] := fbPosRefs.rNorth;
            arHold[2] := fbPosRefs.rEast;
            arHold[3] := fbGyros.rHeading;
            fbLpN(rIn := arHold[1], xReset := TRUE);
            fbLpE(rIn := arHold[2], xReset := TRUE);
            fbLpPsi(rIn := arHold[3], xReset := TRUE);
            xHaveEst := TRUE;
        END_IF;
    ELSE
        IF fbPosRefs.xValid THEN
            arHold[1] := fbPosRefs.rNorth;
            arHold[2] := fbPosRefs.rEast;
        END_IF;
        IF fbGyros.xValid THEN
            arHold[3] := fbLpPsi.rX1 + FC_WrapPi(fbGyros.rHeading - fbLpPsi.rX1);
        END_IF;
        rGain := REAL#1.0 - EXP(-GVL_PAR.rCycleS / GVL_PAR.rFilterTs);
        fbLpN(rIn := arHold[1], rGain := rGain, xReset := FALSE, xWrap := FALSE);
        fbLpE(rIn := arHold[2], rGain := rGain, xReset := FALSE, xWrap := FALSE);
        fbLpPsi(rIn := arHold[3], rGain := rGain, xReset := FALSE, xWrap := TRUE);
        arHold[3] := arHold[3] - fbLpPsi.rShift;
        xNumFault := fbLpN.xFault OR fbLpE.xFault OR fbLpPsi.xFault;
    END_IF;
    xNumFault := xNumFault OR fbWind.xFault;
    (* ---- the estimate the controller acts on: the observer's or the low-pass's ---- *)
    IF GVL_PAR.iEstimator = OBSERVER AND xHaveEst THEN
        arObsY[1] := fbPosRefs.rNorth;
        arObsY[2] := fbPosRefs.rEast;
        arObsY[3] := fbGyros.rHeading;
        fbObs(arY := arObsY, xPosValid := fbPosRefs.xValid, xPsiValid := fbGyros.xValid,
            arTau := arTauObs, xReset := NOT xObsOn);
        xObsOn := TRUE;
        xNumFault := xNumFault OR fbObs.xFault;
        arEstPos := fbObs.arPos;
        arEstVel := fbObs.arVel;
    ELSE
        arEstPos[1] := fbLpN.rX2;
        arEstPos[2] := fbLpE.rX2;
        arEstPos[3] := FC_WrapPi(fbLpPsi.rX2);
        arEstVel[1] := (fbLpN.rX1 - fbLpN.rX2) / GVL_PAR.rFilterTs;
        arEstVel[2] := (fbLpE.rX1 - fbLpE.rX2) / GVL_PAR.rFilterTs;
        arEstVel[3] := (fbLpPsi.rX1 - fbLpPsi.rX2) / GVL_PAR.rFilterTs;
    END_IF;

    (* ---- mode ---- *)
    xWasAuto := eMode = E_DpMode.AUTO;
    IF GVL_IO.iModeCmd = E_DpMode.AUTO AND xHaveEst THEN
        eMode := E_DpMode.AUTO;
    ELSE
        eMode := E_DpMode.STANDBY;
    END_IF;
    GVL_IO.iModeActive := eMode;

    arStart := arEstPos;                   (* the vessel: where the reference starts *)
    IF eMode = E_DpMode.AUTO THEN
        IF NOT xWasAuto THEN
            (* entering auto: the reference starts at the vessel *)
            fbRef(xReset := TRUE, arStart := arStart);
            arSp := arStart;
        END_IF;
        (* ---- controller, Eq. (2) ---- *)
        IF FC_IsFinite(GVL_IO.rSpNorth) AND FC_IsFinite(GVL_IO.rSpEast)
                AND FC_IsFinite(GVL_IO.rSpHeading) THEN
            arSp[1] := GVL_IO.rSpNorth;
            arSp[2] := GVL_IO.rSpEast;
            arSp[3] := GVL_IO.rSpHeading * DEG;
        ELSE
            xNumFault := TRUE;  (* a set-point that is no number: the last one holds *)
        END_IF;
        fbRef(arSetpoint := arSp, arStart := arStart, xReset := FALSE);
        xNumFault := xNumFault OR fbRef.xFault;
        rPsi := arEstPos[3];
        arE[1] := arEstPos[1] - fbRef.arPos[1];
        arE[2] := arEstPos[2] - fbRef.arPos[2];
        arE[3] := FC_WrapPi(rPsi - fbRef.arPos[3]);
        FOR k := 1 TO 3 DO
            arDe[k] := arEstVel[k] - fbRef.arVel[k];
            arPd[k] := -(GVL_PAR.arKp[k] * arE[k] + GVL_PAR.arKd[k] * arDe[k]);
        END_FOR;
        rCos := COS(rPsi);
        rSin := SIN(rPsi);
        (* the environmental feed-forward: the moving average of the commanded forces, or
           the observer's bias in the body frame, -R(psi)^T b, within the same limits *)
        IF GVL_PAR.iEstimator = OBSERVER THEN
            arFf[1] := -(rCos * fbObs.arBias[1] + rSin * fbObs.arBias[2]);
            arFf[2] := -(-rSin * fbObs.arBias[1] + rCos * fbObs.arBias[2]);
            arFf[3] := -fbObs.arBias[3];
            FOR k := 1 TO 3 DO
                arFf[k] := LIMIT(-GVL_PAR.arAvgLimit[k], arFf[k], GVL_PAR.arAvgLimit[k]);
            END_FOR;
        ELSE
            arFf := fbAvg.arOut;
        END_IF;
        GVL_IO.rBiasX := arFf[1];
        GVL_IO.rBiasY := arFf[2];
        GVL_IO.rBiasN := arFf[3];
        fbWindFF(rU := fbWind.rU, rV := fbWind.rV);
        arTau[1] := (rCos * arPd[1] + rSin * arPd[2]) + arFf[1] + fbWindFF.arTau[1];
        arTau[2] := (-rSin * arPd[1] + rCos * arPd[2]) + arFf[2] + fbWindFF.arTau[2];
        arTau[3] := arPd[3] + arFf[3] + fbWindFF.arTau[3];
        xNumFault := xNumFault OR fbWindFF.xFault;
        IF NOT (FC_IsFinite(arTau[1]) AND FC_IsFinite(arTau[2]) AND FC_IsFinite(arTau[3])) THEN
            xNumFault := TRUE;  (* a demand beyond the REAL range: none this scan *)
            FOR k := 1 TO 3 DO
                arTau[k] := REAL#0.0;
            END_FOR;
        END_IF;

        (* ---- force and thrust allocation ---- *)
        axReady[1] := FC_ThrusterUsable(GVL_IO.xAzPsReady, GVL_IO.xAzPsValid, GVL_IO.rAzPsRpm,
            GVL_IO.rAzPsAngle, GVL_IO.rAzPsPower);
        axReady[2] := FC_ThrusterUsable(GVL_IO.xAzSbReady, GVL_IO.xAzSbValid, GVL_IO.rAzSbRpm,
            GVL_IO.rAzSbAngle, GVL_IO.rAzSbPower);
        axReady[3] := FC_ThrusterUsable(GVL_IO.xBt1Ready, GVL_IO.xBt1Valid, GVL_IO.rBt1Rpm,
            GVL_IO.rBt1Pitch, GVL_IO.rBt1Power);
        axReady[4] := FC_ThrusterUsable(GVL_IO.xBt2Ready, GVL_IO.xBt2Valid, GVL_IO.rBt2Rpm,
            GVL_IO.rBt2Pitch, GVL_IO.rBt2Power);
        arAngleFb[1] := GVL_IO.rAzPsAngle * DEG;
        arAngleFb[2] := GVL_IO.rAzSbAngle * DEG;
        fbFal(arTau := arTau, axReady := axReady, arAngleFb := arAngleFb, xReset := FALSE);
        FOR k := 1 TO 3 DO
            arSample[k] := fbFal.arAchieved[k] - fbWindFF.arTau[k];
        END_FOR;
        fbAvg(arSample := arSample, xReset := FALSE);
        arTauObs := arSample;              (* thrust plus the wind load tau_W stands for *)
        xNumFault := xNumFault OR fbFal.xFault OR fbAvg.xFault;
        GVL_IO.rAzPsRpmSp := FC_Interp(fbFal.arAzThrust[1], GVL_PAR.iAzCurveN,
            GVL_PAR.arAzCurveKn, GVL_PAR.arAzCurveRpm);
        GVL_IO.rAzPsAngleSp := fbFal.arAngle[1] / DEG;
        GVL_IO.rAzSbRpmSp := FC_Interp(fbFal.arAzThrust[2], GVL_PAR.iAzCurveN,
            GVL_PAR.arAzCurveKn, GVL_PAR.arAzCurveRpm);
        GVL_IO.rAzSbAngleSp := fbFal.arAngle[2] / DEG;
        GVL_IO.rBt1PitchSp := FC_Interp(fbFal.arBtThrust[1], GVL_PAR.iBtCurveN,
            GVL_PAR.arBtCurveKn, GVL_PAR.arBtCurvePct);
        GVL_IO.rBt2PitchSp := FC_Interp(fbFal.arBtThrust[2], GVL_PAR.iBtCurveN,
            GVL_PAR.arBtCurveKn, GVL_PAR.arBtCurvePct);
        GVL_IO.rAzPsThrustSp := fbFal.arAzThrust[1];
        GVL_IO.rAzSbThrustSp := fbFal.arAzThrust[2];
        GVL_IO.rBt1ThrustSp := fbFal.arBtThrust[1];
        GVL_IO.rBt2ThrustSp := fbFal.arBtThrust[2];
        GVL_IO.iFalConfig := fbFal.eConfig;
        (* any thruster not ready, or an allocation without yaw or surge control *)
        GVL_IO.xAlmThruster := fbFal.xDegraded
            OR NOT (axReady[1] AND axReady[2] AND axReady[3] AND axReady[4]);
        GVL_IO.xAlmSaturation := fbFal.xSaturated;
        GVL_IO.rTauX := arTau[1];
        GVL_IO.rTauY := arTau[2];
        GVL_IO.rTauN := arTau[3];
        GVL_IO.rTauWindX := fbWindFF.arTau[1];
        GVL_IO.rTauWindY := fbWindFF.arTau[2];
        GVL_IO.rTauWindN := fbWindFF.arTau[3];
    ELSE
        (* ---- standby: no thrust, the reference follows the vessel ---- *)
        fbRef(xReset := TRUE, arStart := arStart);
        fbAvg(xReset := TRUE);
        fbFal(xReset := TRUE);
        FOR k := 1 TO 3 DO
            arTauObs[k] := REAL#0.0;
        END_FOR;
        GVL_IO.rAzPsRpmSp := 0.0;
        GVL_IO.rAzSbRpmSp := 0.0;
        GVL_IO.rBt1PitchSp := 0.0;
        GVL_IO.rBt2PitchSp := 0.0;
        GVL_IO.rAzPsThrustSp := 0.0;
        GVL_IO.rAzSbThrustSp := 0.0;
        GVL_IO.rBt1ThrustSp := 0.0;
        GVL_IO.rBt2ThrustSp := 0.0;
        GVL_IO.rTauX := 0.0;
        GVL_IO.rTauY := 0.0;
        GVL_IO.rTauN := 0.0;
        GVL_IO.rTauWindX := 0.0;
        GVL_IO.rTauWindY := 0.0;
        GVL_IO.rTauWindN := 0.0;
        GVL_IO.rBiasX := REAL#0.0;
        GVL_IO.rBiasY := REAL#0.0;
        GVL_IO.rBiasN := REAL#0.0;
        GVL_IO.iFalConfig := E_FalConfig.NOTHING;
        GVL_IO.xAlmThruster := FALSE;
        GVL_IO.xAlmSaturation := FALSE;
    END_IF;

    (* ---- diagnostics and position alarms ---- *)
    GVL_IO.rTauAvgX := fbAvg.arOut[1];
    GVL_IO.rTauAvgY := fbAvg.arOut[2];
    GVL_IO.rTauAvgN := fbAvg.arOut[3];
    GVL_IO.rEstNorth := arEstPos[1];
    GVL_IO.rEstEast := arEstPos[2];
    GVL_IO.rEstHeading := arEstPos[3] / DEG;
    IF GVL_IO.rEstHeading < REAL#0.0 THEN
        GVL_IO.rEstHeading := GVL_IO.rEstHeading + TURN_DEG;
    END_IF;
    GVL_IO.rRefNorth := fbRef.arPos[1];
    GVL_IO.rRefEast := fbRef.arPos[2];
    GVL_IO.rRefHeading := fbRef.arPos[3] / DEG;
    IF GVL_IO.rRefHeading < REAL#0.0 THEN
        GVL_IO.rRefHeading := GVL_IO.rRefHeading + TURN_DEG;
    END_IF;
    GVL_IO.rPosError := SQRT((arEstPos[1] - fbRef.arPos[1]) * (arEstPos[1] - fbRef.arPos[1])
        + (arEstPos[2] - fbRef.arPos[2]) * (arEstPos[2] - fbRef.arPos[2]));
    GVL_IO.rHeadingError := FC_WrapPi(arEstPos[3] - fbRef.arPos[3]) / DEG;
    GVL_IO.xAlmPosition := GVL_IO.rPosError > GVL_PAR.rPosAlarmM;
    GVL_IO.xAlmHeading := ABS(GVL_IO.rHeadingError) > GVL_PAR.rHeadAlarmDeg;
    GVL_IO.xAlmNumeric := xNumFault;
END_PROGRAM
