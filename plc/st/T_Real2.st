(* A pair of REALs, one per redundant sensor or per azimuth (index 1 port, 2 starboard). *)
TYPE T_Real2 : ARRAY[1..2] OF REAL; END_TYPE
