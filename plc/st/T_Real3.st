(* North or surge, east or sway, heading or yaw: a position, load or set-point triple. *)
TYPE T_Real3 : ARRAY[1..3] OF REAL; END_TYPE
