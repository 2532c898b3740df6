(* An INT per redundant sensor (the DGNSS quality). *)
TYPE T_Int2 : ARRAY[1..2] OF INT; END_TYPE
