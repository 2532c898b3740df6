FUNCTION FC_ThrusterUsable : BOOL
(* A thruster the allocation may use: ready, its feedback flagged valid, and
   every REAL of its feedback a number. A value that is NaN or infinite is a
   failed feedback, whatever its flag says. *)
VAR_INPUT
    xReady : BOOL;
    xValid : BOOL;
    rRpm : REAL;            (* rpm *)
    rAngle : REAL;          (* azimuth angle (deg) or tunnel pitch (%) *)
    rPower : REAL;          (* kW *)
END_VAR
    FC_ThrusterUsable := xReady AND xValid AND FC_IsFinite(rRpm) AND FC_IsFinite(rAngle)
        AND FC_IsFinite(rPower);
END_FUNCTION
