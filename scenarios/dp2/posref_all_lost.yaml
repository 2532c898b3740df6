# DP-2 beyond a single failure: both DGNSS drop out together for 60 s, then return. The
# voting has no position reference (posreflost alarm) and the regulator dead-reckons: with
# `estimator: lowpass` it holds its last estimate, with `estimator: observer` it runs on
# the vessel model and the bias it learned. The limit during the loss is the default
# position_max_m, Lpp/4 (20.7 m): from this settled start both keep within 3 m (SIL), but
# 60 s into a loss after the paper's start from rest the low-pass is 18 m off
# (benchmarks/wave_filter.py). When the references return they are re-admitted after
# 10 s of good behaviour, and the observer ramps its position innovation back in over
# observer.resume_s (20 s); tests/hil_bench/test_posref_all_lost.py checks, with each
# estimator, that the thrust demands then change no faster than on DP before the loss.
extends: ../paper_beam_sea.yaml
name: dp2_posref_all_lost
description: >
  The paper's beam-sea case; both DGNSS drop out from 600 s to 660 s.
target: softplc
initial: {state: settled, north_m: 0.0, east_m: 0.0, heading_deg: 0.0}  # on DP at t = 0
timeline:
  - {at_s: 600, event: sensor_dropout, sensor: pos1}
  - {at_s: 600, event: sensor_dropout, sensor: pos2}
  - {at_s: 660, event: sensor_restore, sensor: pos1}
  - {at_s: 660, event: sensor_restore, sensor: pos2}
criteria:
  settle_s: 0                    # settled at t = 0: the whole run is graded
  expected_alarms: [posreflost]
