# The case-study platform supply vessel of "Rapid prototyping for enhanced dynamic
# positioning systems": Lpp 82.8 m, B 19.2 m, T 6.0 m, 6362 t, Class-2 DP.
# Body axes: origin at midship on the waterline, x forward, y to starboard.
# Units are SI unless a key says otherwise (_kn, _deg, _rpm, _kw, _pct).
name: psv
description: Platform supply vessel, 2 azimuths aft, 2 bow tunnels, 4 diesel generators on 2 bus sections

# ShipX (VERES) tables from the MSS Marine Systems Simulator (MIT licence,
# (c) Thor I. Fossen); see README.md beside this file. Main particulars, mass,
# added mass, linear damping, RAOs and drift QTF all come from here.
hydro_tables: psv_shipx_hydro.json

hull:
  # Quadratic surge resistance X = -X_|u|u |u_r| u_r: 1/2 rho S C_T with S 1820 m^2
  # and C_T 0.004 (friction plus form at ~2 m/s). Small against the ShipX linear
  # damping at DP speeds, and it keeps transit speeds sane.
  surge_quadratic_n_s2_m2: 3730.0
  # Cross-flow drag in sway and yaw, integrated over the strips along Lpp.
  # The ShipX linear viscous damping alone gives 64 kN on the beam at 1.5 kn; a
  # cross-flow C_d of 0.25 on top brings the beam current load to about 100 kN,
  # the budget in the project reference.
  crossflow_cd: 0.25
  crossflow_strips: 20

windage:
  # Projected areas of a PSV with a forward superstructure: 50 kN beam load at
  # 20 kn (the reference budget) needs A_L about 850 m^2.
  frontal_area_m2: 260.0
  lateral_area_m2: 850.0
  lateral_centroid_m: 6.0      # s_L, forward of midship
  length_overall_m: 88.0
  # Blendermann's coefficients for an offshore supply vessel.
  cd_t: 0.90
  cd_l_af_bow: 0.55
  cd_l_af_stern: 0.80
  delta: 0.55
  rho_air_kg_m3: 1.224

# Thruster sizing (recorded reasoning)
# ------------------------------------
# The paper's case puts wind (20 kn), current (1.5 kn) and waves (Hs 6.2 m,
# Tp 10.4 s) on the beam. Mean sway loads: waves 704 kN, wind ~50 kN, current
# ~100 kN, about 854 kN in all, with almost no yaw moment. In beam seas the
# paper's allocation (6a/6b) puts one azimuth along y, so sway is carried by
# the two bow tunnels (equivalent thruster at x = 30.5 m) and one azimuth
# (x = -37 m). Yaw balance splits 854 kN as 37/67.5 = 468 kN on the tunnels
# and 386 kN on the azimuth. Intact utilisation must stay at or below ~85 %:
#   tunnels: 2 x 296 kN = 592 kN -> 79 %;  azimuth: 554 kN -> 70 %.
# Bollard-pull efficiency: azimuths 0.143 kN/kW (554 kN at 3880 kW electrical),
# tunnels 0.107 kN/kW (296 kN at 2760 kW), within the usual 0.13-0.15 and
# 0.10-0.11 kN/kW. Thrusts follow from K_T, diameter and full speed below.
curves:
  ducted_fpp:
    # Ducted fixed-pitch propeller (shape typical of a Ka 4-70 in a 19A nozzle,
    # P/D 1.0), K_T total of propeller and nozzle, against J = V_a/(n D).
    advance_ratio: [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8]
    kt: [0.450, 0.420, 0.385, 0.345, 0.300, 0.250, 0.190, 0.120, 0.040]
    kq: [0.0550, 0.0530, 0.0500, 0.0470, 0.0430, 0.0390, 0.0340, 0.0280, 0.0210]
  tunnel_cpp:
    # Controllable-pitch tunnel propeller at J = 0, against pitch as a fraction of
    # full pitch; zero-pitch torque is about 15 % of full (idle power ~425 kW).
    pitch: [-1.0, -0.75, -0.5, -0.25, 0.0, 0.25, 0.5, 0.75, 1.0]
    kt: [-0.430, -0.320, -0.210, -0.100, 0.000, 0.110, 0.220, 0.330, 0.450]
    kq: [0.0620, 0.0420, 0.0260, 0.0140, 0.0100, 0.0140, 0.0270, 0.0440, 0.0650]

thrusters:
  - name: az_ps
    type: azimuth
    position_m: [-37.0, -5.0]
    bus: A
    diameter_m: 4.0
    max_rpm: 130.0               # propeller; motor 1040 rpm through the gearbox
    gear_ratio: 8.0
    rpm_time_constant_s: 1.0     # electric drive, as in Fossen's supply model
    rpm_rate_max_rpm_s: 26.0     # 0 to full in 5 s
    slew_rate_deg_s: 12.0        # 30 s per revolution (0.21 rad/s, under the MSS 0.3)
    rated_power_kw: 3900.0
    efficiency: 0.95             # motor and drive
    wake_fraction: 0.1
    on_command_loss: hold
    curve: ducted_fpp
  - name: az_sb
    type: azimuth
    position_m: [-37.0, 5.0]
    bus: B
    diameter_m: 4.0
    max_rpm: 130.0
    gear_ratio: 8.0
    rpm_time_constant_s: 1.0
    rpm_rate_max_rpm_s: 26.0
    slew_rate_deg_s: 12.0
    rated_power_kw: 3900.0
    efficiency: 0.95
    wake_fraction: 0.1
    on_command_loss: hold
    curve: ducted_fpp
  - name: bt1
    type: tunnel
    position_m: [32.0, 0.0]
    bus: A
    diameter_m: 2.6
    constant_rpm: 225.0
    gear_ratio: 5.3
    rpm_time_constant_s: 2.0     # induction motor run-up and run-down
    pitch_time_constant_s: 0.5
    pitch_rate_pct_s: 10.0       # hydraulic servo: full ahead to full astern in 20 s
    rated_power_kw: 2800.0
    efficiency: 0.95
    on_command_loss: hold
    curve: tunnel_cpp
  - name: bt2
    type: tunnel
    position_m: [29.0, 0.0]
    bus: B
    diameter_m: 2.6
    constant_rpm: 225.0
    gear_ratio: 5.3
    rpm_time_constant_s: 2.0
    pitch_time_constant_s: 0.5
    pitch_rate_pct_s: 10.0
    rated_power_kw: 2800.0
    efficiency: 0.95
    on_command_loss: hold
    curve: tunnel_cpp

power_plant:
  # 4 x 2800 kW on a two-section 690 V main bus. The paper's case draws about
  # 6.5 MW intact (one azimuth at 70 %, both tunnels at 79 %, hotel 600 kW),
  # 58 % of 11.2 MW; slow-drift peaks stay under the online rating.
  buses: [A, B]
  bus_ties:
    - {name: tie_AB, between: [A, B], closed: true}
  generators:
    - {name: DG1, bus: A, rated_kw: 2800.0}
    - {name: DG2, bus: A, rated_kw: 2800.0}
    - {name: DG3, bus: B, rated_kw: 2800.0}
    - {name: DG4, bus: B, rated_kw: 2800.0}
  consumers:
    - {name: hotel_A, bus: A, load_kw: 300.0}
    - {name: hotel_B, bus: B, load_kw: 300.0}

# Redundancy groups (DP class 2 worst-case single failure): what one failure takes out.
# Each bus section is a group: its thrusters, its generators and the section itself (a
# switchboard fault with the tie open). The capability study removes each in turn.
redundancy_groups:
  - {name: bus_A, thrusters: [az_ps, bt1], generators: [DG1, DG2], buses: [A]}
  - {name: bus_B, thrusters: [az_sb, bt2], generators: [DG3, DG4], buses: [B]}

sensors:
  # DGNSS: 1 Hz, white noise 0.3 m and a slowly wandering bias of 0.5 m.
  - name: pos1
    type: dgnss
    rate_hz: 1.0
    antenna_m: [10.0, -2.0]
    noise_std_m: 0.3
    bias_std_m: 0.5
    bias_time_constant_s: 300.0
  - name: pos2
    type: dgnss
    rate_hz: 1.0
    antenna_m: [10.0, 2.0]
    noise_std_m: 0.3
    bias_std_m: 0.5
    bias_time_constant_s: 300.0
  - name: gyro1
    type: gyro
    rate_hz: 10.0
    noise_std_deg: 0.05
  - name: gyro2
    type: gyro
    rate_hz: 10.0
    noise_std_deg: 0.05
  - name: wind
    type: wind
    rate_hz: 1.0
    speed_noise_std_m_s: 0.2
    direction_noise_std_deg: 2.0

# Feedback of every thruster: shaft rpm, angle or pitch, power, ready, running.
thruster_feedback:
  rate_hz: 20.0
  rpm_noise_std: 0.2
  power_noise_std_kw: 5.0
