(* The regulator's mode; GVL_IO carries it as an INT (iModeCmd, iModeActive).
     STANDBY  no thrust; the reference follows the vessel
     AUTO     station keeping
     SAFE     the bench heartbeat stopped: set-points held, then no thrust *)
TYPE E_DpMode : (STANDBY := 0, AUTO := 1, SAFE := 2) INT; END_TYPE
