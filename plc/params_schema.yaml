# The schema of the DP regulator's parameters: each parameter of plc/params.yaml, once.
#
# It drives reading plc/params.yaml (units, bounds, lengths; an error names the file,
# line and key), the Python reference's dataclass (plc.reference.RegulatorParameters)
# and the writer of plc/st/GVL_PAR.st (`python -m plc.gvl_par`). A new parameter is
# one entry here, its value in params.yaml, and its use in the reference and the ST.
#
# key: section.name in params.yaml; field: its name in RegulatorParameters;
# gvl: its GVL_PAR variable; type: REAL (default) or INT; unit: of the value;
# doc: what it is (the comment in GVL_PAR.st).
# Shape (scalar if none): length: N, a list of N numbers (ARRAY[1..N] OF REAL);
# columns: {GVL: doc, ...}, a list of `length` [x, y, ...] rows, one GVL array per
# column; table: NAME, a lookup table of at most table_len points, padded to
# table_len in the GVL; every table of one NAME has the same length, written as
# iNAMEN. Bounds: min, max, positive (> 0), increasing (strictly, a table's points).
# fits: {per: KEY, at_most: N, in: POU}: the value, in units of KEY, rounds to at
# most N (an array of N entries in the POU that uses it).
table_len: 20
parameters:
  - {key: cycle_s, field: cycle_s, gvl: rCycleS, unit: s, min: 0.001, max: 1.0,
     doc: task interval the regulator integrates over}

  - {key: estimator, field: estimator, gvl: iEstimator, type: INT, unit: "-",
     choices: [lowpass, observer], doc: "the controller's estimate: 0 low-pass, 1 observer"}

  - {key: filter.time_constant_s, field: filter_t_s, gvl: rFilterTs, unit: s, positive: true,
     doc: low-pass stage time constant}

  - {key: observer.wave_period_s, field: observer_wave_period_s, gvl: rObsWavePeriodS,
     unit: s, positive: true, doc: "wave peak period, the notch at 2 pi / it"}
  - {key: observer.notch_damping, field: observer_notch_damping, gvl: rObsNotchDamping,
     unit: "-", positive: true, doc: notch damping zeta_n}
  - {key: observer.wave_damping, field: observer_wave_damping, gvl: rObsWaveDamping,
     unit: "-", positive: true, max: 1.0, doc: wave model damping lambda}
  - {key: observer.cutoff_ratio, field: observer_cutoff_ratio, gvl: rObsCutoffRatio,
     unit: "-", positive: true, doc: "cut-off omega_c over the wave peak frequency"}
  - {key: observer.bias_time_constant_s, field: observer_bias_t_s, gvl: rObsBiasTs, unit: s,
     positive: true, doc: bias time constant T}
  - {key: observer.k3_per_mass, field: observer_k3, gvl: arObsK3, length: 3, unit: 1/s3,
     min: 0.0, doc: bias gain K3 over the mass}
  - {key: observer.k4_per_mass, field: observer_k4, gvl: arObsK4, length: 3, unit: 1/s2,
     min: 0.0, doc: velocity gain K4 over the mass}
  - {key: observer.resume_s, field: observer_resume_s, gvl: rObsResumeS, unit: s,
     positive: true, doc: a returning position reference ramps in over}
  - {key: observer.lf_mass, field: observer_mass, gvl: arObsMass, length: 3,
     unit: "t, t, t.m2", vessel: lf_mass, doc: "low-frequency mass M_RB + M_A(0), diagonal"}
  - {key: observer.lf_damping, field: observer_damping, gvl: arObsDamp, length: 3,
     unit: "kN.s/m, kN.s/m, kN.m.s/rad", vessel: lf_damping,
     doc: "low-frequency linear damping D_L(0), diagonal"}

  - {key: position_references.antenna_m, field: antenna_m, length: 2, unit: m,
     columns: {arAntX: DGNSS antenna x, arAntY: DGNSS antenna y}}
  - {key: position_references.min_quality, field: pos_min_quality, gvl: iPosMinQuality,
     type: INT, unit: GGA quality, min: 0, max: 9, doc: GGA quality below this is invalid}
  - {key: position_references.freeze_s, field: pos_freeze_s, gvl: rPosFreezeS, unit: s,
     positive: true, doc: DGNSS unchanged this long is frozen}
  - {key: position_references.jump_m, field: pos_jump_m, gvl: rPosJumpM, unit: m,
     positive: true, doc: DGNSS change beyond the prediction is a jump}
  - {key: position_references.disagree_m, field: pos_disagree_m, gvl: rPosDisagreeM, unit: m,
     positive: true, doc: DGNSS further apart disagree}
  - {key: position_references.recover_s, field: pos_recover_s, gvl: rPosRecoverS, unit: s,
     positive: true, doc: good this long is re-admitted}

  - {key: gyros.freeze_s, field: gyro_freeze_s, gvl: rGyroFreezeS, unit: s, positive: true,
     doc: gyro frozen after}
  - {key: gyros.jump_deg, field: gyro_jump_deg, gvl: rGyroJumpDeg, unit: deg, positive: true,
     doc: gyro jump}
  - {key: gyros.disagree_deg, field: gyro_disagree_deg, gvl: rGyroDisagreeDeg, unit: deg,
     positive: true, doc: gyros disagree}
  - {key: gyros.recover_s, field: gyro_recover_s, gvl: rGyroRecoverS, unit: s, positive: true,
     doc: gyro re-admitted after}

  - {key: wind_sensor.freeze_s, field: wind_freeze_s, gvl: rWindFreezeS, unit: s,
     positive: true, doc: wind sensor frozen after}
  - {key: wind_sensor.filter_time_constant_s, field: wind_filter_t_s, gvl: rWindFilterTs,
     unit: s, positive: true, doc: mean-wind filter time constant}

  - {key: reference_filter.natural_period_s, field: ref_period_s, gvl: rRefPeriodS, unit: s,
     positive: true, doc: reference filter natural period}
  - {key: reference_filter.max_speed_m_s, field: ref_max_speed_m_s, gvl: rRefMaxSpeed,
     unit: m/s, positive: true, doc: reference speed limit}
  - {key: reference_filter.max_yaw_rate_deg_s, field: ref_max_yaw_rate_deg_s,
     gvl: rRefMaxYawRateDeg, unit: deg/s, positive: true, doc: reference yaw-rate limit}

  - {key: controller.kp, field: kp, gvl: arKp, length: 3, unit: "kN/m, kN/m, kN.m/rad",
     min: 0.0, doc: proportional gains}
  - {key: controller.kd, field: kd, gvl: arKd, length: 3, unit: "kN.s/m, kN.s/m, kN.m.s/rad",
     min: 0.0, doc: derivative gains}
  - {key: controller.average_window_s, field: average_window_s, gvl: rAvgWindowS, unit: s,
     positive: true, doc: moving-average window,
     fits: {per: controller.average_bin_s, at_most: 600, in: FB_MovingAverage}}
  - {key: controller.average_bin_s, field: average_bin_s, gvl: rAvgBinS, unit: s,
     positive: true, doc: moving-average bin}
  - {key: controller.average_limit, field: average_limit, gvl: arAvgLimit, length: 3,
     unit: "kN, kN, kN.m", min: 0.0, doc: moving-average limits}
  - {key: controller.wind_feedforward_gain, field: wind_ff_gain, gvl: rWindFfGain, unit: "-",
     min: 0.0, doc: wind feed-forward gain}

  - {key: wind_model.rho_air_kg_m3, field: rho_air, gvl: rRhoAir, unit: kg/m3, positive: true,
     doc: air density}
  - {key: wind_model.from_rel_deg, field: wind_deg, gvl: arWindDeg, table: Wind, unit: deg,
     min: 0.0, max: 180.0, increasing: true, doc: relative wind from}
  - {key: wind_model.x_m2, field: wind_x_m2, gvl: arWindX, table: Wind, unit: m2,
     doc: X per dynamic pressure}
  - {key: wind_model.y_m2, field: wind_y_m2, gvl: arWindY, table: Wind, unit: m2,
     doc: Y per dynamic pressure}
  - {key: wind_model.n_m3, field: wind_n_m3, gvl: arWindN, table: Wind, unit: m3,
     doc: N per dynamic pressure}

  - {key: allocation.azimuth_xy_m, field: az_xy_m, length: 2, unit: m,
     columns: {arAzX: azimuth x, arAzY: azimuth y}}
  - {key: allocation.azimuth_max_thrust_kn, field: az_max_kn, gvl: arAzMax, length: 2,
     unit: kN, positive: true, doc: azimuth max thrust}
  - {key: allocation.tunnel_x_m, field: bt_x_m, gvl: arBtX, length: 2, unit: m, doc: tunnel x}
  - {key: allocation.tunnel_max_thrust_kn, field: bt_max_kn, gvl: arBtMax, length: 2,
     unit: kN, positive: true, doc: tunnel max thrust}
  - {key: allocation.hysteresis_knm, field: hysteresis_knm, gvl: rHystKnm, unit: kN.m,
     positive: true, doc: switching margin a of Eq. (6)}
  - {key: allocation.min_dwell_s, field: min_dwell_s, gvl: rMinDwellS, unit: s, min: 0.0,
     doc: minimum time in a configuration}
  - {key: allocation.reverse_band_kn, field: reverse_band_kn, gvl: rReverseBandKn, unit: kN,
     min: 0.0, doc: azimuth keeps its angle below this thrust}

  - {key: combinator.azimuth_thrust_kn, field: az_curve_kn, gvl: arAzCurveKn, table: AzCurve,
     unit: kN, increasing: true, doc: azimuth thrust}
  - {key: combinator.azimuth_rpm, field: az_curve_rpm, gvl: arAzCurveRpm, table: AzCurve,
     unit: rpm, increasing: true, doc: azimuth rpm}
  - {key: combinator.tunnel_thrust_kn, field: bt_curve_kn, gvl: arBtCurveKn, table: BtCurve,
     unit: kN, increasing: true, doc: tunnel thrust}
  - {key: combinator.tunnel_pitch_pct, field: bt_curve_pct, gvl: arBtCurvePct, table: BtCurve,
     unit: "%", min: -100.0, max: 100.0, increasing: true, doc: tunnel pitch}

  - {key: supervision.position_alarm_m, field: position_alarm_m, gvl: rPosAlarmM, unit: m,
     positive: true, doc: position error alarm}
  - {key: supervision.heading_alarm_deg, field: heading_alarm_deg, gvl: rHeadAlarmDeg,
     unit: deg, positive: true, doc: heading error alarm}
  - {key: supervision.bench_watchdog_s, field: watchdog_s, gvl: rWatchdogS, unit: s,
     positive: true, doc: bench heartbeat stale after}
  - {key: supervision.watchdog_hold_s, field: watchdog_hold_s, gvl: rWatchdogHoldS, unit: s,
     min: 0.0, doc: hold set-points this long then zero}
