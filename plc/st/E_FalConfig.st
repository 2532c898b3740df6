(* The force allocation's configuration; GVL_IO carries it as an INT (iFalConfig).
     NOTHING       nothing ready
     SPLIT_PS      (6a) port azimuth along x, starboard across
     SPLIT_SB      (6b) port azimuth across, starboard along x
     ALONG         (6c) both azimuths along x
     PS_FREE       only the port azimuth ready: it steers freely, with the tunnels
     SB_FREE       only the starboard azimuth ready, likewise
     NO_TUNNEL     no tunnel ready: both azimuths steer, sharing sway equally
     ONE_AZIMUTH   one azimuth alone: X and Y, yaw not controlled
     TUNNELS_ONLY  tunnels alone: Y and N (two) or Y (one); X not controlled *)
TYPE E_FalConfig : (
    NOTHING := 0,
    SPLIT_PS := 1,
    SPLIT_SB := 2,
    ALONG := 3,
    PS_FREE := 4,
    SB_FREE := 5,
    NO_TUNNEL := 6,
    ONE_AZIMUTH := 7,
    TUNNELS_ONLY := 8
) INT; END_TYPE
