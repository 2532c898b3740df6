(* The regulator's mode; GVL_IO carries it as an INT (iModeCmd, iModeActive). *)
TYPE E_DpMode : (
    STANDBY := 0,   (* no thrust; the reference follows the vessel *)
    AUTO := 1,      (* station keeping *)
    SAFE := 2       (* the bench heartbeat stopped: set-points held, then no thrust *)
) INT; END_TYPE
