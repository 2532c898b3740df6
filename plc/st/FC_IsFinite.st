FUNCTION FC_IsFinite : BOOL
(* TRUE when a REAL is a number: neither NaN nor an infinity. IEC 61131-3 has
   no ISNAN, so this is built from what every compiler evaluates as IEEE 754
   does: NaN is the one value unequal to itself, and every comparison with it
   is FALSE; an infinity is the one value beyond the largest finite REAL. *)
VAR_INPUT
    rX : REAL;
END_VAR
VAR CONSTANT
    REAL_MAX_FINITE : REAL := REAL#3.4028235E38;    (* the largest finite REAL *)
END_VAR
    FC_IsFinite := (rX = rX) AND (ABS(rX) <= REAL_MAX_FINITE);
END_FUNCTION
