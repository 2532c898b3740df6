(* A flag per thruster: az_ps, az_sb, bt1, bt2. *)
TYPE T_Bool4 : ARRAY[1..4] OF BOOL; END_TYPE
