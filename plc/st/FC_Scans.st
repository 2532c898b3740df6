FUNCTION FC_Scans : DINT
(* A duration in whole scans of the task (nearest); rCycleS is GVL_PAR.rCycleS. *)
VAR_INPUT
    rSeconds : REAL;        (* s *)
    rCycleS : REAL;         (* s *)
END_VAR
    FC_Scans := REAL_TO_DINT(rSeconds / rCycleS);
END_FUNCTION
