(* One column of a GVL_PAR table (wind coefficients, combinator curves). *)
TYPE T_Table : ARRAY[1..20] OF REAL; END_TYPE
