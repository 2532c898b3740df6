"""One row of the run's log (``log.csv``, :func:`hil_bench.recorder.log_columns`) filled in
one compiled call, from the vessel's arrays, the PLC's output frame and the step's
figures, each converted to the log's units as the columns name them."""

from __future__ import annotations

import math

from numba import njit

RPS_TO_RPM = 60.0
FRACTION_TO_PCT = 100.0
TO_KILO = 1e-3
"""N to kN, N·m to kN·m, W to kW."""


@njit(cache=True, nogil=True)
def fill_row(
    block, r, t_s, step, sp_north_m, sp_east_m, sp_heading_deg, sp_mode, position_error_m,
    heading_error_deg, late_max_s, compute_sum_s, every_steps, rtt_s, link_up, invalid, alive,
    missed, outputs, plc_at,
    state, eta_total, wind, waves, thrust, thrusters, commands, sensed, bus_load_w,
    bus_available_w, gen_load_w,
):  # pragma: no cover - compiled  # fmt: skip
    """Write row ``r`` of ``block``: the step's figures, then the vessel's arrays (pose and
    velocity ``state`` (m, rad, m/s, rad/s), sensed pose, loads (N, N·m), thruster states
    (rev/s, rad, fraction, N, W), commands, sensor frame, power (W)), then ``outputs`` at
    ``plc_at``, then the timing and link columns (times in s, written in ms)."""
    row = block[r]
    row[0] = t_s
    row[1] = step
    row[2] = sp_north_m
    row[3] = sp_east_m
    row[4] = sp_heading_deg
    row[5] = sp_mode
    row[6] = state[0]
    row[7] = state[1]
    row[8] = math.degrees(state[2])
    row[9] = eta_total[0]
    row[10] = eta_total[1]
    row[11] = math.degrees(eta_total[2])
    row[12] = state[3]
    row[13] = state[4]
    row[14] = math.degrees(state[5])
    row[15] = position_error_m
    row[16] = heading_error_deg
    k = 17
    for load in (wind, waves, thrust):
        for i in range(3):
            row[k + i] = load[i] * TO_KILO
        k += 3
    for i in range(thrusters.shape[0]):
        row[k] = thrusters[i, 0] * RPS_TO_RPM
        row[k + 1] = math.degrees(thrusters[i, 1])
        row[k + 2] = thrusters[i, 2] * FRACTION_TO_PCT
        row[k + 3] = thrusters[i, 3] * TO_KILO
        row[k + 4] = thrusters[i, 4] * TO_KILO
        k += 5
    for values in (commands, sensed):
        row[k : k + values.shape[0]] = values
        k += values.shape[0]
    for values in (bus_load_w, bus_available_w, gen_load_w):
        for i in range(values.shape[0]):
            row[k + i] = values[i] * TO_KILO
        k += values.shape[0]
    k = plc_at + outputs.shape[0]
    row[plc_at:k] = outputs
    row[k] = 1e3 * late_max_s
    row[k + 1] = 1e3 * compute_sum_s / every_steps
    row[k + 2] = 1e3 * rtt_s
    row[k + 3] = 1.0 if link_up else 0.0
    row[k + 4] = invalid
    row[k + 5] = 1.0 if alive else 0.0
    row[k + 6] = missed
