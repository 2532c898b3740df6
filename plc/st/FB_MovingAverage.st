FUNCTION_BLOCK FB_MovingAverage
(* tau_PD of Eq. (2): the mean, over the window, of the forces the thrusters were
   set to give less the wind feed-forward. Samples are averaged into bins of
   rAvgBinS; the output is the sum of the last N bins over N (history starts
   at zero), summed in LREAL and limited to what the thrusters can give.
   A sample that is NaN or infinite counts as zero, with xFault for the scan:
   the sums then hold finite REALs only, which LREAL cannot overflow. *)
VAR_INPUT
    arSample : T_Real3;                 (* kN, kN, kN.m *)
    xReset : BOOL;
END_VAR
VAR_OUTPUT
    arOut : T_Real3;
    xFault : BOOL;
END_VAR
VAR
    alrBins : ARRAY[0..599, 1..3] OF LREAL;
    alrAcc : ARRAY[1..3] OF LREAL;
    alrTotal : ARRAY[1..3] OF LREAL;
    diCount : DINT;
    iHead : INT;
    xClear : BOOL := TRUE;
END_VAR
VAR_TEMP
    diPerBin : DINT;
    iBins : INT;
    k : INT;
    b : INT;
    lrMean : LREAL;
END_VAR
    xFault := FALSE;
    IF xReset AND xClear THEN
        RETURN;  (* already cleared: standby costs nothing *)
    ELSIF xReset THEN
        xClear := TRUE;
        FOR b := 0 TO 599 DO
            FOR k := 1 TO 3 DO
                alrBins[b, k] := 0.0;
            END_FOR;
        END_FOR;
        FOR k := 1 TO 3 DO
            alrAcc[k] := 0.0;
            alrTotal[k] := 0.0;
            arOut[k] := 0.0;
        END_FOR;
        diCount := 0;
        iHead := 0;
        RETURN;
    END_IF;
    xClear := FALSE;
    diPerBin := MAX(1, FC_Scans(GVL_PAR.rAvgBinS, GVL_PAR.rCycleS));
    iBins := DINT_TO_INT(MIN(600, MAX(1, REAL_TO_DINT(GVL_PAR.rAvgWindowS / GVL_PAR.rAvgBinS))));
    FOR k := 1 TO 3 DO
        IF FC_IsFinite(arSample[k]) THEN
            alrAcc[k] := alrAcc[k] + REAL_TO_LREAL(arSample[k]);
        ELSE
            xFault := TRUE;
        END_IF;
    END_FOR;
    diCount := diCount + 1;
    IF diCount >= diPerBin THEN
        FOR k := 1 TO 3 DO
            lrMean := alrAcc[k] / DINT_TO_LREAL(diPerBin);
            alrTotal[k] := alrTotal[k] + lrMean - alrBins[iHead, k];
            alrBins[iHead, k] := lrMean;
            alrAcc[k] := 0.0;
        END_FOR;
        diCount := 0;
        iHead := (iHead + 1) MOD iBins;
        FOR k := 1 TO 3 DO
            arOut[k] := LIMIT(-GVL_PAR.arAvgLimit[k],
                LREAL_TO_REAL(alrTotal[k] / INT_TO_LREAL(iBins)), GVL_PAR.arAvgLimit[k]);
        END_FOR;
    END_IF;
END_FUNCTION_BLOCK
