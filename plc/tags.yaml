# The signal interface between the bench and the PLC: every variable of GVL_IO.
#
# tag: ST path; type: IEC type; dir: to_plc (written by the bench) or from_plc;
# unit: engineering unit; modbus: holding register (%MW0.n on an AC500; REAL and
# UDINT take two, word order is a link setting); opcua: node id as an AC500 V3 /
# CODESYS symbol configuration publishes it; bench: the bench-side signal (vessel
# sensor frame, vessel command frame or operator); tolerance: absolute
# agreement of ST (float32) and reference (float64) outputs where relative 1e-5 is
# not the right test: filter rounding of ~3e-5 of tau is multiplied by the
# allocation's lever arms (x_bt / |y_az| = 3) into the thrusts and set-points.
# runtime: a status value of the PLC runtime, served beside the program's variables.
# range: [lo, hi], the values the signal can plausibly take (in its unit): hil-bench
# probe warns about one outside it, as a wrong register or word order reads.
# role: what the bench relies on the tag for, so that a tag file with other variable
# names works unchanged: plc_heartbeat, bench_heartbeat, alarm:NAME (the alarm name that
# criteria.expected_alarms uses; alarm:watchdog feeds no_watchdog_trip), demand:THRUSTER
# (the thrust demand of a thruster of the vessel file, drawn in the report), status:NAME
# (a runtime status: scans, cycle_min_ms, cycle_mean_ms, cycle_max_ms, overruns, stopped,
# comm_faults, the requests its protocol servers failed to answer;
# and mode, the regulator's mode 0 standby, 1 auto, 2 safe, which the bench waits on),
# estimate:NAME (what the estimator gives, drawn in the report's wave-filtering figure:
# north_m, east_m, heading_deg; bias_x_kn, bias_y_kn, bias_n_knm, the bias estimate as
# the environmental feed-forward, body frame: the observer's -R^T b or the moving average).
opcua_prefix: "ns=4;s=|var|AC500.Application."
tags:
  - {tag: GVL_IO.rPosRef1North, type: REAL, dir: to_plc, unit: "m", modbus: 0, bench: pos1_north_m}
  - {tag: GVL_IO.rPosRef1East, type: REAL, dir: to_plc, unit: "m", modbus: 2, bench: pos1_east_m}
  - {tag: GVL_IO.iPosRef1Quality, type: INT, dir: to_plc, unit: "GGA quality", modbus: 48, bench: pos1_quality, range: [0, 9]}
  - {tag: GVL_IO.rPosRef2North, type: REAL, dir: to_plc, unit: "m", modbus: 4, bench: pos2_north_m}
  - {tag: GVL_IO.rPosRef2East, type: REAL, dir: to_plc, unit: "m", modbus: 6, bench: pos2_east_m}
  - {tag: GVL_IO.iPosRef2Quality, type: INT, dir: to_plc, unit: "GGA quality", modbus: 49, bench: pos2_quality, range: [0, 9]}
  - {tag: GVL_IO.rGyro1Heading, type: REAL, dir: to_plc, unit: "deg", modbus: 8, bench: gyro1_heading_deg, range: [-360, 360]}
  - {tag: GVL_IO.xGyro1Valid, type: BOOL, dir: to_plc, unit: "", modbus: 50, bench: gyro1_valid}
  - {tag: GVL_IO.rGyro2Heading, type: REAL, dir: to_plc, unit: "deg", modbus: 10, bench: gyro2_heading_deg, range: [-360, 360]}
  - {tag: GVL_IO.xGyro2Valid, type: BOOL, dir: to_plc, unit: "", modbus: 51, bench: gyro2_valid}
  - {tag: GVL_IO.rWindSpeed, type: REAL, dir: to_plc, unit: "m/s", modbus: 12, bench: wind_speed_m_s, range: [0, 100]}
  - {tag: GVL_IO.rWindDirRel, type: REAL, dir: to_plc, unit: "deg", modbus: 14, bench: wind_from_rel_deg, range: [-360, 360]}
  - {tag: GVL_IO.xWindValid, type: BOOL, dir: to_plc, unit: "", modbus: 52, bench: wind_valid}
  - {tag: GVL_IO.rAzPsRpm, type: REAL, dir: to_plc, unit: "rpm", modbus: 16, bench: az_ps_rpm}
  - {tag: GVL_IO.rAzPsAngle, type: REAL, dir: to_plc, unit: "deg", modbus: 18, bench: az_ps_angle_deg, range: [-360, 360]}
  - {tag: GVL_IO.rAzPsPower, type: REAL, dir: to_plc, unit: "kW", modbus: 20, bench: az_ps_power_kw}
  - {tag: GVL_IO.xAzPsReady, type: BOOL, dir: to_plc, unit: "", modbus: 53, bench: az_ps_ready}
  - {tag: GVL_IO.xAzPsRunning, type: BOOL, dir: to_plc, unit: "", modbus: 54, bench: az_ps_running}
  - {tag: GVL_IO.xAzPsValid, type: BOOL, dir: to_plc, unit: "", modbus: 55, bench: az_ps_valid}
  - {tag: GVL_IO.rAzSbRpm, type: REAL, dir: to_plc, unit: "rpm", modbus: 22, bench: az_sb_rpm}
  - {tag: GVL_IO.rAzSbAngle, type: REAL, dir: to_plc, unit: "deg", modbus: 24, bench: az_sb_angle_deg, range: [-360, 360]}
  - {tag: GVL_IO.rAzSbPower, type: REAL, dir: to_plc, unit: "kW", modbus: 26, bench: az_sb_power_kw}
  - {tag: GVL_IO.xAzSbReady, type: BOOL, dir: to_plc, unit: "", modbus: 56, bench: az_sb_ready}
  - {tag: GVL_IO.xAzSbRunning, type: BOOL, dir: to_plc, unit: "", modbus: 57, bench: az_sb_running}
  - {tag: GVL_IO.xAzSbValid, type: BOOL, dir: to_plc, unit: "", modbus: 58, bench: az_sb_valid}
  - {tag: GVL_IO.rBt1Rpm, type: REAL, dir: to_plc, unit: "rpm", modbus: 28, bench: bt1_rpm}
  - {tag: GVL_IO.rBt1Pitch, type: REAL, dir: to_plc, unit: "%", modbus: 30, bench: bt1_pitch_pct, range: [-100, 100]}
  - {tag: GVL_IO.rBt1Power, type: REAL, dir: to_plc, unit: "kW", modbus: 32, bench: bt1_power_kw}
  - {tag: GVL_IO.xBt1Ready, type: BOOL, dir: to_plc, unit: "", modbus: 59, bench: bt1_ready}
  - {tag: GVL_IO.xBt1Running, type: BOOL, dir: to_plc, unit: "", modbus: 60, bench: bt1_running}
  - {tag: GVL_IO.xBt1Valid, type: BOOL, dir: to_plc, unit: "", modbus: 61, bench: bt1_valid}
  - {tag: GVL_IO.rBt2Rpm, type: REAL, dir: to_plc, unit: "rpm", modbus: 34, bench: bt2_rpm}
  - {tag: GVL_IO.rBt2Pitch, type: REAL, dir: to_plc, unit: "%", modbus: 36, bench: bt2_pitch_pct, range: [-100, 100]}
  - {tag: GVL_IO.rBt2Power, type: REAL, dir: to_plc, unit: "kW", modbus: 38, bench: bt2_power_kw}
  - {tag: GVL_IO.xBt2Ready, type: BOOL, dir: to_plc, unit: "", modbus: 62, bench: bt2_ready}
  - {tag: GVL_IO.xBt2Running, type: BOOL, dir: to_plc, unit: "", modbus: 63, bench: bt2_running}
  - {tag: GVL_IO.xBt2Valid, type: BOOL, dir: to_plc, unit: "", modbus: 64, bench: bt2_valid}
  - {tag: GVL_IO.iModeCmd, type: INT, dir: to_plc, unit: "0 standby, 1 auto", modbus: 65, bench: operator.mode, range: [0, 1]}
  - {tag: GVL_IO.rSpNorth, type: REAL, dir: to_plc, unit: "m", modbus: 40, bench: operator.north_m}
  - {tag: GVL_IO.rSpEast, type: REAL, dir: to_plc, unit: "m", modbus: 42, bench: operator.east_m}
  - {tag: GVL_IO.rSpHeading, type: REAL, dir: to_plc, unit: "deg", modbus: 44, bench: operator.heading_deg, range: [-360, 360]}
  - {tag: GVL_IO.udiBenchHeartbeat, type: UDINT, dir: to_plc, unit: "count", modbus: 46, role: bench_heartbeat}
  - {tag: GVL_IO.rAzPsRpmSp, type: REAL, dir: from_plc, unit: "rpm", modbus: 200, bench: az_ps_rpm_sp, tolerance: 0.5}
  - {tag: GVL_IO.rAzPsAngleSp, type: REAL, dir: from_plc, unit: "deg", modbus: 202, bench: az_ps_angle_sp_deg, tolerance: 0.5, range: [-360, 360]}
  - {tag: GVL_IO.rAzSbRpmSp, type: REAL, dir: from_plc, unit: "rpm", modbus: 204, bench: az_sb_rpm_sp, tolerance: 0.5}
  - {tag: GVL_IO.rAzSbAngleSp, type: REAL, dir: from_plc, unit: "deg", modbus: 206, bench: az_sb_angle_sp_deg, tolerance: 0.5, range: [-360, 360]}
  - {tag: GVL_IO.rBt1PitchSp, type: REAL, dir: from_plc, unit: "%", modbus: 208, bench: bt1_pitch_sp_pct, tolerance: 0.2, range: [-100, 100]}
  - {tag: GVL_IO.rBt2PitchSp, type: REAL, dir: from_plc, unit: "%", modbus: 210, bench: bt2_pitch_sp_pct, tolerance: 0.2, range: [-100, 100]}
  - {tag: GVL_IO.rAzPsThrustSp, type: REAL, dir: from_plc, unit: "kN", modbus: 212, tolerance: 0.5, role: demand:az_ps}
  - {tag: GVL_IO.rAzSbThrustSp, type: REAL, dir: from_plc, unit: "kN", modbus: 214, tolerance: 0.5, role: demand:az_sb}
  - {tag: GVL_IO.rBt1ThrustSp, type: REAL, dir: from_plc, unit: "kN", modbus: 216, tolerance: 0.5, role: demand:bt1}
  - {tag: GVL_IO.rBt2ThrustSp, type: REAL, dir: from_plc, unit: "kN", modbus: 218, tolerance: 0.5, role: demand:bt2}
  - {tag: GVL_IO.udiPlcHeartbeat, type: UDINT, dir: from_plc, unit: "count", modbus: 220, role: plc_heartbeat}
  - {tag: GVL_IO.iModeActive, type: INT, dir: from_plc, unit: "", modbus: 266, role: status:mode, range: [0, 2]}
  - {tag: GVL_IO.iFalConfig, type: INT, dir: from_plc, unit: "", modbus: 267}
  - {tag: GVL_IO.xAlmPosition, type: BOOL, dir: from_plc, unit: "", modbus: 268, role: alarm:position}
  - {tag: GVL_IO.xAlmHeading, type: BOOL, dir: from_plc, unit: "", modbus: 269, role: alarm:heading}
  - {tag: GVL_IO.xAlmPosRef1, type: BOOL, dir: from_plc, unit: "", modbus: 270, role: alarm:posref1}
  - {tag: GVL_IO.xAlmPosRef2, type: BOOL, dir: from_plc, unit: "", modbus: 271, role: alarm:posref2}
  - {tag: GVL_IO.xAlmPosRefLost, type: BOOL, dir: from_plc, unit: "", modbus: 272, role: alarm:posreflost}
  - {tag: GVL_IO.xAlmPosRefDisagree, type: BOOL, dir: from_plc, unit: "", modbus: 273, role: alarm:posrefdisagree}
  - {tag: GVL_IO.xAlmGyro1, type: BOOL, dir: from_plc, unit: "", modbus: 274, role: alarm:gyro1}
  - {tag: GVL_IO.xAlmGyro2, type: BOOL, dir: from_plc, unit: "", modbus: 275, role: alarm:gyro2}
  - {tag: GVL_IO.xAlmGyroLost, type: BOOL, dir: from_plc, unit: "", modbus: 276, role: alarm:gyrolost}
  - {tag: GVL_IO.xAlmGyroDisagree, type: BOOL, dir: from_plc, unit: "", modbus: 277, role: alarm:gyrodisagree}
  - {tag: GVL_IO.xAlmWind, type: BOOL, dir: from_plc, unit: "", modbus: 278, role: alarm:wind}
  - {tag: GVL_IO.xAlmThruster, type: BOOL, dir: from_plc, unit: "", modbus: 279, role: alarm:thruster}
  - {tag: GVL_IO.xAlmSaturation, type: BOOL, dir: from_plc, unit: "", modbus: 280, role: alarm:saturation}
  - {tag: GVL_IO.xAlmWatchdog, type: BOOL, dir: from_plc, unit: "", modbus: 281, role: alarm:watchdog}
  - {tag: GVL_IO.xAlmNumeric, type: BOOL, dir: from_plc, unit: "", modbus: 283, role: alarm:numeric}
  - {tag: GVL_IO.rTauX, type: REAL, dir: from_plc, unit: "kN", modbus: 222, tolerance: 0.5}
  - {tag: GVL_IO.rTauY, type: REAL, dir: from_plc, unit: "kN", modbus: 224, tolerance: 0.5}
  - {tag: GVL_IO.rTauN, type: REAL, dir: from_plc, unit: "kN·m", modbus: 226, tolerance: 20.0}
  - {tag: GVL_IO.rTauAvgX, type: REAL, dir: from_plc, unit: "kN", modbus: 228, tolerance: 0.5}
  - {tag: GVL_IO.rTauAvgY, type: REAL, dir: from_plc, unit: "kN", modbus: 230, tolerance: 0.5}
  - {tag: GVL_IO.rTauAvgN, type: REAL, dir: from_plc, unit: "kN·m", modbus: 232, tolerance: 20.0}
  - {tag: GVL_IO.rTauWindX, type: REAL, dir: from_plc, unit: "kN", modbus: 234, tolerance: 0.5}
  - {tag: GVL_IO.rTauWindY, type: REAL, dir: from_plc, unit: "kN", modbus: 236, tolerance: 0.5}
  - {tag: GVL_IO.rTauWindN, type: REAL, dir: from_plc, unit: "kN·m", modbus: 238, tolerance: 20.0}
  - {tag: GVL_IO.rEstNorth, type: REAL, dir: from_plc, unit: "m", modbus: 240, tolerance: 0.001, role: estimate:north_m}
  - {tag: GVL_IO.rEstEast, type: REAL, dir: from_plc, unit: "m", modbus: 242, tolerance: 0.001, role: estimate:east_m}
  - {tag: GVL_IO.rEstHeading, type: REAL, dir: from_plc, unit: "deg", modbus: 244, tolerance: 0.01, range: [-360, 360], role: estimate:heading_deg}
  - {tag: GVL_IO.rRefNorth, type: REAL, dir: from_plc, unit: "m", modbus: 246, tolerance: 0.001}
  - {tag: GVL_IO.rRefEast, type: REAL, dir: from_plc, unit: "m", modbus: 248, tolerance: 0.001}
  - {tag: GVL_IO.rRefHeading, type: REAL, dir: from_plc, unit: "deg", modbus: 250, tolerance: 0.01, range: [-360, 360]}
  - {tag: GVL_IO.rPosError, type: REAL, dir: from_plc, unit: "m", modbus: 252, tolerance: 0.001, range: [0, 100000]}
  - {tag: GVL_IO.rHeadingError, type: REAL, dir: from_plc, unit: "deg", modbus: 254, tolerance: 0.01, range: [-360, 360]}
  - {tag: GVL_IO.rBiasX, type: REAL, dir: from_plc, unit: "kN", modbus: 284, tolerance: 0.5, role: estimate:bias_x_kn}
  - {tag: GVL_IO.rBiasY, type: REAL, dir: from_plc, unit: "kN", modbus: 286, tolerance: 0.5, role: estimate:bias_y_kn}
  - {tag: GVL_IO.rBiasN, type: REAL, dir: from_plc, unit: "kN·m", modbus: 288, tolerance: 20.0, role: estimate:bias_n_knm}
  # Status of the PLC runtime (not of the program), as an AC500's system diagnostics show it.
  - {tag: SYS.udiScans, type: UDINT, dir: from_plc, unit: "count", modbus: 256, runtime: true, role: status:scans}
  - {tag: SYS.rCycleMinMs, type: REAL, dir: from_plc, unit: "ms", modbus: 258, runtime: true, role: status:cycle_min_ms, range: [0, 60000]}
  - {tag: SYS.rCycleAvgMs, type: REAL, dir: from_plc, unit: "ms", modbus: 260, runtime: true, role: status:cycle_mean_ms, range: [0, 60000]}
  - {tag: SYS.rCycleMaxMs, type: REAL, dir: from_plc, unit: "ms", modbus: 262, runtime: true, role: status:cycle_max_ms, range: [0, 60000]}
  - {tag: SYS.udiOverruns, type: UDINT, dir: from_plc, unit: "count", modbus: 264, runtime: true, role: status:overruns}
  - {tag: SYS.xStopped, type: BOOL, dir: from_plc, unit: "", modbus: 282, runtime: true, role: status:stopped}
  - {tag: SYS.udiCommFaults, type: UDINT, dir: from_plc, unit: "count", modbus: 290, runtime: true, role: status:comm_faults}
