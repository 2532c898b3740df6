# Parameters of the DP regulator for the case-study PSV.
#
# This file is the one source of the regulator's parameters. The Python reference
# reads it, and `python -m plc.gvl_par` writes plc/st/GVL_PAR.st from it, so the ST
# and the reference always run with the same numbers (a test checks GVL_PAR.st is
# current). Units: SI with kN, kN·m, degrees, rpm and % where the names say so.
# plc/params_schema.yaml gives each value its unit, bounds, shape and GVL_PAR name.
cycle_s: 0.05                  # the PLC task interval the regulator integrates over
vessel: psv                    # the vessel file the observer's mass and damping come from

# What the controller acts on: `lowpass`, the paper's two-stage filter with the moving
# average of the commanded forces as feed-forward, or `observer`, the passive
# wave-filtering observer (Fossen & Strand 1999) with its bias estimate as feed-forward.
estimator: lowpass

filter:
  # Two cascaded first-order low-pass stages on north, east and heading: they take
  # the wave-frequency motion out (10 s waves are cut about 12 dB), and velocity
  # comes from the stages' difference, without numerical differentiation.
  time_constant_s: 4.0

observer:
  # The nonlinear passive observer: a notch at the wave peak, a low-pass cut-off above
  # it, a bias and the vessel's low-frequency kinetics (M and D from the vessel file).
  wave_period_s: 10.4            # Tp of the sea it is tuned for
  notch_damping: 1.0             # zeta_n
  wave_damping: 0.05             # lambda: notch depth about lambda / zeta_n (-26 dB)
  cutoff_ratio: 1.2              # omega_c / omega_0
  # T: long. The bias leaks (K4 + D K2) / (T K3) of the load back into the PD, as a
  # standing position offset and as drift when dead-reckoning: 3.5 % at 1000 s (p95 2.2 m
  # and 8 m drift 60 s into a loss, paper's case, SIL-ST), 0.2 % at 20000 s (0.8 m, 1.8 m).
  bias_time_constant_s: 20000.0
  # K3 = k3 M, K4 = k4 M: the low-frequency error poles near 0.05 rad/s, about
  # critically damped, with 1/T << K3/K4 (about 0.03 rad/s) < omega_0 < omega_c.
  # Faster poles (k3 0.0073, k4 0.161: 0.1 rad/s) pass twice the wave-frequency thrust.
  k3_per_mass: [0.0025, 0.0025, 0.0025]
  k4_per_mass: [0.08, 0.08, 0.08]
  resume_s: 20.0                 # a returning position reference ramps in over this

position_references:
  antenna_m: [[10.0, -2.0], [10.0, 2.0]]   # body x, y of each DGNSS antenna
  min_quality: 1                           # GGA quality below this is invalid
  freeze_s: 3.0                            # no change for this long: frozen
  jump_m: 5.0                              # off the prediction by more: rejected
  disagree_m: 4.0                          # refs further apart: alarm
  recover_s: 10.0                          # back within limits this long: re-admitted

gyros:
  freeze_s: 2.0
  jump_deg: 5.0
  disagree_deg: 3.0
  recover_s: 10.0

wind_sensor:
  freeze_s: 5.0
  filter_time_constant_s: 10.0   # feed-forward of the mean wind, not the gusts

reference_filter:
  # Set-point changes are followed by a critically damped second-order model
  # with speed limits, so that a step does not saturate the thrusters.
  natural_period_s: 60.0
  max_speed_m_s: 0.3
  max_yaw_rate_deg_s: 0.5

controller:
  # PD on north, east and heading errors (earth frame), rotated into the body.
  # Tuned in closed loop (SIL): with the filter's lag, stiffer gains make a calm-water
  # limit cycle of the azimuths turning; these settle a 20 m step within 2 m overshoot.
  kp: [30.0, 40.0, 25000.0]       # kN/m, kN/m, kN·m/rad
  kd: [1100.0, 1400.0, 700000.0]  # kN·s/m, kN·s/m, kN·m·s/rad
  # τ̄_PD: the mean, over the window, of the forces the controller asked for less
  # the wind feed-forward, kept in 1 s bins. It estimates the current and wave
  # loads and stands in for integral action (integral time about half the window).
  average_window_s: 240.0
  average_bin_s: 1.0
  average_limit: [1100.0, 1150.0, 60000.0]   # kN, kN, kN·m: no more than the thrusters give
  wind_feedforward_gain: 1.0

wind_model:
  # Wind load per dynamic pressure ½ρ_air·V² of the relative wind, against the
  # relative direction the wind comes from (0 ahead, 90 from starboard), from the
  # vessel's Blendermann coefficients; mirrored for 180..360.
  rho_air_kg_m3: 1.224
  from_rel_deg: [0, 15, 30, 45, 60, 75, 90, 105, 120, 135, 150, 165, 180]
  x_m2: [-143.0, -146.31, -148.79, -130.24, -85.91, -39.2, 0.0, 56.67, 122.38, 183.9, 211.96, 211.5, 208.0]
  y_m2: [0.0, -209.72, -459.57, -696.72, -795.99, -782.68, -765.0, -777.87, -779.58, -676.36, -450.09, -208.43, 0.0]
  n_m3: [0.0, -5606.8, -10380.5, -12848.0, -11377.8, -7941.8, -4590.0, -1441.5, 1788.2, 4356.3, 4765.4, 3071.1, 0.0]

allocation:
  # Thruster geometry (body x, y in m) and limits; order: az_ps, az_sb, bt1, bt2.
  azimuth_xy_m: [[-37.0, -5.0], [-37.0, 5.0]]
  azimuth_max_thrust_kn: [554.3, 554.3]
  tunnel_x_m: [32.0, 29.0]
  tunnel_max_thrust_kn: [296.4, 296.4]
  hysteresis_knm: 1000.0          # a of Eq. (6): dead band and switching margin
  min_dwell_s: 5.0                # a configuration is kept at least this long
  reverse_band_kn: 20.0           # an azimuth along x turns round only past this
  # While an azimuth turns, its thrust is scaled by cos(angle error), not below 0.

combinator:
  # Azimuth: fixed pitch, thrust (bollard) against rpm; T = ρ K_T n² D⁴.
  azimuth_thrust_kn: [0.0, 5.54, 22.17, 49.89, 88.69, 138.58, 199.56, 271.62, 354.76, 449.0, 554.32]
  azimuth_rpm: [0.0, 13.0, 26.0, 39.0, 52.0, 65.0, 78.0, 91.0, 104.0, 117.0, 130.0]
  # Tunnels: constant 225 rpm, thrust against pitch.
  tunnel_thrust_kn: [-283.24, -210.78, -138.32, -65.87, 0.0, 72.46, 144.91, 217.37, 296.41]
  tunnel_pitch_pct: [-100.0, -75.0, -50.0, -25.0, 0.0, 25.0, 50.0, 75.0, 100.0]

supervision:
  position_alarm_m: 10.0
  heading_alarm_deg: 5.0
  bench_watchdog_s: 2.0          # bench heartbeat unchanged this long: watchdog alarm
  watchdog_hold_s: 10.0          # then hold the last set-points this long, then zero
