(* The force allocation's configuration; GVL_IO carries it as an INT (iFalConfig). *)
TYPE E_FalConfig : (
    NOTHING := 0,       (* nothing ready *)
    SPLIT_PS := 1,      (* (6a) port azimuth along x, starboard across *)
    SPLIT_SB := 2,      (* (6b) port azimuth across, starboard along x *)
    ALONG := 3,         (* (6c) both azimuths along x *)
    PS_FREE := 4,       (* only the port azimuth ready: it steers freely, with the tunnels *)
    SB_FREE := 5,       (* only the starboard azimuth ready, likewise *)
    NO_TUNNEL := 6,     (* no tunnel ready: both azimuths steer, sharing sway equally *)
    ONE_AZIMUTH := 7,   (* one azimuth alone: X and Y, yaw not controlled *)
    TUNNELS_ONLY := 8   (* tunnels alone: Y and N (two) or Y (one); X not controlled *)
) INT; END_TYPE
