(* A flag per redundant sensor. *)
TYPE T_Bool2 : ARRAY[1..2] OF BOOL; END_TYPE
