FUNCTION FC_Interp : REAL
(* Linear interpolation in the first iN points of a table, clamped at its ends. *)
VAR_INPUT
    rX : REAL;
    iN : INT;
END_VAR
VAR_IN_OUT
    arXs : T_Table;
    arYs : T_Table;
END_VAR
VAR
    k : INT;
END_VAR
    IF rX <= arXs[1] THEN
        FC_Interp := arYs[1];
        RETURN;
    END_IF;
    FOR k := 2 TO iN DO
        IF rX <= arXs[k] THEN
            FC_Interp := arYs[k - 1] + (arYs[k] - arYs[k - 1]) * (rX - arXs[k - 1])
                / (arXs[k] - arXs[k - 1]);
            RETURN;
        END_IF;
    END_FOR;
    FC_Interp := arYs[iN];
END_FUNCTION
