"""Thruster drives, steering, bollard thrust and power, faults and command loss on the psv."""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from vessel_model import load_vessel
from vessel_model.params import DATA_DIR
from vessel_model.thrusters import S_ANGLE, S_N, S_PITCH, S_POWER, S_READY, S_THRUST

DT = 0.05
RHO = 1025.0  # from psv_shipx_hydro.json
# psv.yaml: azimuths D 4.0 m, 130 rpm, K_T(0) 0.450, K_Q(0) 0.0550, η 0.95, 26 rpm/s, 12 deg/s
AZ_D, AZ_N, AZ_KT0, AZ_KQ0, AZ_ETA = 4.0, 130.0 / 60.0, 0.450, 0.0550, 0.95
# tunnels D 2.6 m, 225 rpm, K_T(1) 0.450, K_Q(1) 0.0650, η 0.95, pitch 10 %/s, T_p 0.5 s, T_n 2 s
BT_D, BT_N, BT_KT1, BT_KQ1, BT_ETA = 2.6, 225.0 / 60.0, 0.450, 0.0650, 0.95

AZ_PS, AZ_SB, BT1, BT2 = range(4)


def steps(v, seconds: float, hold_at_rest: bool = True) -> None:
    for _ in range(round(seconds / DT)):
        if hold_at_rest:
            v.set_state([0.0, 0.0, 0.0])
        v.step()


def rpm(v, i: int) -> float:
    return 60.0 * v.thrusters.s[i, S_N]


def angle_deg(v, i: int) -> float:
    return math.degrees(v.thrusters.s[i, S_ANGLE])


def test_small_rpm_step_follows_first_order_lag():
    """A 10 rpm step (below the rate limit) reaches 1 − e^{−1} of the step after T_n = 1 s."""
    v = load_vessel("psv")
    v.commands["az_ps_rpm_sp"] = 60.0
    steps(v, 20.0)
    n0 = rpm(v, AZ_PS)
    assert n0 == pytest.approx(60.0, abs=1e-5)
    v.commands["az_ps_rpm_sp"] = 70.0
    steps(v, 1.0)
    assert rpm(v, AZ_PS) == pytest.approx(n0 + (70.0 - n0) * (1.0 - math.exp(-1.0)), rel=1e-9)
    steps(v, 2.0)
    assert rpm(v, AZ_PS) == pytest.approx(n0 + (70.0 - n0) * (1.0 - math.exp(-3.0)), rel=1e-9)


def test_big_rpm_step_is_rate_limited():
    """0 → 130 rpm ramps at 26 rpm/s while the lag would ask for more (below ~103 rpm)."""
    v = load_vessel("psv")
    v.commands["az_ps_rpm_sp"] = 130.0
    seen = []
    for _ in range(60):
        v.set_state([0.0, 0.0, 0.0])
        v.step()
        seen.append(rpm(v, AZ_PS))
    seen = np.array(seen)
    assert seen[0] == pytest.approx(26.0 * DT, rel=1e-9)
    assert np.allclose(np.diff(seen), 26.0 * DT, rtol=1e-9)  # 3 s of ramp: 78 rpm
    assert seen[-1] == pytest.approx(78.0, rel=1e-9)
    steps(v, 30.0)
    assert rpm(v, AZ_PS) == pytest.approx(130.0, rel=1e-9)


def test_azimuth_slews_at_its_rate_the_short_way():
    """12 deg/s; from 10° to 350° it turns through 0 (20° in 5/3 s), never near 180°."""
    v = load_vessel("psv")
    v.commands["az_ps_angle_sp_deg"] = 10.0
    steps(v, 0.5)
    assert angle_deg(v, AZ_PS) == pytest.approx(6.0, rel=1e-9)  # 12 deg/s × 0.5 s
    steps(v, 1.0)
    assert angle_deg(v, AZ_PS) == pytest.approx(10.0, abs=1e-9)
    v.commands["az_ps_angle_sp_deg"] = 350.0
    path = []
    for _ in range(60):
        v.step()
        path.append(angle_deg(v, AZ_PS))
    path = np.array(path)
    assert path[19] == pytest.approx(10.0 - 12.0, abs=1e-9)  # after 1 s: −2°
    assert np.all(np.abs(path) <= 10.0 + 1e-9)  # stayed within ±10° of 0, short way
    assert path[-1] % 360.0 == pytest.approx(350.0, abs=1e-9)


def test_tunnel_pitch_rate_limited_for_a_big_step():
    """0 → 100 % pitch moves at 10 %/s."""
    v = load_vessel("psv")
    v.commands["bt1_pitch_sp_pct"] = 100.0
    steps(v, 2.0)
    assert 100.0 * v.thrusters.s[BT1, S_PITCH] == pytest.approx(20.0, rel=1e-9)
    steps(v, 3.0)
    assert 100.0 * v.thrusters.s[BT1, S_PITCH] == pytest.approx(50.0, rel=1e-9)


def test_tunnel_pitch_lag_for_a_small_step():
    """A 2 % step (rate limit not reached) is a first-order lag with T_p = 0.5 s."""
    v = load_vessel("psv")
    v.commands["bt2_pitch_sp_pct"] = -2.0
    steps(v, 0.5)
    assert 100.0 * v.thrusters.s[BT2, S_PITCH] == pytest.approx(-2.0 * (1 - math.exp(-1)), rel=1e-9)
    steps(v, 1.0)
    assert 100.0 * v.thrusters.s[BT2, S_PITCH] == pytest.approx(-2.0 * (1 - math.exp(-3)), rel=1e-9)


def test_azimuth_bollard_thrust_and_power():
    """Full rpm at rest: T = ρ K_T(0) n² D⁴ ≈ 554 kN, P = 2πρ K_Q(0) n³ D⁵ / η ≈ 3.88 MW."""
    v = load_vessel("psv")
    v.commands["az_ps_rpm_sp"] = 130.0
    v.commands["az_sb_rpm_sp"] = 130.0
    steps(v, 40.0)
    thrust = RHO * AZ_KT0 * AZ_N**2 * AZ_D**4
    power = 2 * math.pi * RHO * AZ_KQ0 * AZ_N**3 * AZ_D**5 / AZ_ETA
    assert thrust == pytest.approx(554.32e3, rel=1e-4)
    for i in (AZ_PS, AZ_SB):
        assert v.thrusters.s[i, S_THRUST] == pytest.approx(thrust, rel=1e-6)
        assert v.thrusters.s[i, S_POWER] == pytest.approx(power, rel=1e-6)
    # both push forward along x at angle 0, no yaw moment (symmetric about the centreline)
    assert v.thrusters.force[0] == pytest.approx(2 * thrust, rel=1e-6)
    assert abs(v.thrusters.force[1]) < 1e-6 * thrust
    assert abs(v.thrusters.force[2]) < 1e-6 * thrust * 37.0
    assert v.max_thrust_n()["az_ps"] == pytest.approx(thrust, rel=1e-12)


def test_tunnel_bollard_thrust_and_power():
    """Full pitch at constant 225 rpm: T = ρ K_T(1) n² D⁴ ≈ 296 kN, P = 2πρ K_Q(1) n³ D⁵ / η."""
    v = load_vessel("psv")
    v.commands["bt1_pitch_sp_pct"] = 100.0
    v.commands["bt2_pitch_sp_pct"] = -100.0
    steps(v, 20.0)
    thrust = RHO * BT_KT1 * BT_N**2 * BT_D**4
    power = 2 * math.pi * RHO * BT_KQ1 * BT_N**3 * BT_D**5 / BT_ETA
    assert thrust == pytest.approx(296.4e3, rel=1e-3)
    assert v.thrusters.s[BT1, S_THRUST] == pytest.approx(thrust, rel=1e-6)
    assert v.thrusters.s[BT1, S_POWER] == pytest.approx(power, rel=1e-6)
    # full astern: K_T(−1) = −0.430, K_Q(−1) = 0.0620
    assert v.thrusters.s[BT2, S_THRUST] == pytest.approx(-0.430 / 0.450 * thrust, rel=1e-6)
    assert v.thrusters.s[BT2, S_POWER] == pytest.approx(0.0620 / 0.0650 * power, rel=1e-6)
    # sway forces at x = 32 and 29 m
    t1, t2 = thrust, -0.430 / 0.450 * thrust
    assert v.thrusters.force[1] == pytest.approx(t1 + t2, rel=1e-6)
    assert v.thrusters.force[2] == pytest.approx(32.0 * t1 + 29.0 * t2, rel=1e-6)


def test_trip_runs_the_tunnel_down_with_its_time_constant():
    """Tripped tunnel at full pitch: n = n0 e^{−t/2 s}, so thrust T0 e^{−t}; ready drops at once."""
    v = load_vessel("psv")
    v.commands["bt1_pitch_sp_pct"] = 100.0
    steps(v, 20.0)
    t0 = v.thrusters.s[BT1, S_THRUST]
    v.set_thruster_fault("bt1", "trip")
    steps(v, DT)
    assert v.thrusters.s[BT1, S_READY] == 0.0
    assert v.sensors.frame["bt1_ready"] == 0.0
    assert v.thrusters.s[BT1, S_THRUST] == pytest.approx(t0 * math.exp(-DT), rel=1e-9)
    steps(v, 1.0 - DT)
    assert v.thrusters.s[BT1, S_THRUST] == pytest.approx(t0 * math.exp(-1.0), rel=1e-9)
    steps(v, 19.0)
    assert v.thrusters.s[BT1, S_THRUST] == pytest.approx(t0 * math.exp(-20.0), rel=1e-6)


def test_trip_runs_the_azimuth_down():
    """Tripped azimuth: 130 rpm ramps down at 26 rpm/s to 26 rpm (4 s), then lags: 26 e^{−(t−4)}."""
    v = load_vessel("psv")
    v.commands["az_sb_rpm_sp"] = 130.0
    steps(v, 40.0)
    v.set_thruster_fault("az_sb", "trip")
    steps(v, 2.0)
    assert v.thrusters.s[AZ_SB, S_READY] == 0.0
    assert rpm(v, AZ_SB) == pytest.approx(78.0, rel=1e-9)
    t_full = RHO * AZ_KT0 * AZ_N**2 * AZ_D**4
    assert v.thrusters.s[AZ_SB, S_THRUST] == pytest.approx(t_full * (78.0 / 130.0) ** 2, rel=1e-6)
    steps(v, 8.0)
    assert rpm(v, AZ_SB) == pytest.approx(26.0 * math.exp(-6.0), rel=1e-6)
    assert v.thrusters.s[AZ_SB, S_THRUST] < 1e-6 * t_full
    # the command is still there: clearing the trip brings it back
    v.set_thruster_fault("az_sb", "trip", False)
    steps(v, 40.0)
    assert v.thrusters.s[AZ_SB, S_READY] == 1.0
    assert rpm(v, AZ_SB) == pytest.approx(130.0, rel=1e-9)


def test_stuck_angle_holds_while_the_command_changes():
    """stuck_angle: the angle stays at 30° while the command goes to 90°; clearing frees it."""
    v = load_vessel("psv")
    v.commands["az_ps_angle_sp_deg"] = 30.0
    steps(v, 5.0)
    assert angle_deg(v, AZ_PS) == pytest.approx(30.0, abs=1e-9)
    v.set_thruster_fault("az_ps", "stuck_angle")
    v.commands["az_ps_angle_sp_deg"] = 90.0
    steps(v, 10.0)
    assert angle_deg(v, AZ_PS) == pytest.approx(30.0, abs=1e-9)
    assert v.thrusters.s[AZ_PS, S_READY] == 1.0
    v.set_thruster_fault("az_ps", "stuck_angle", False)
    steps(v, 1.0)
    assert angle_deg(v, AZ_PS) == pytest.approx(42.0, abs=1e-9)  # 12 deg/s again


def test_stuck_pitch_holds_pitch():
    """stuck_pitch at 40 %: pitch and thrust stay while the command goes to −100 %."""
    v = load_vessel("psv")
    v.commands["bt1_pitch_sp_pct"] = 40.0
    steps(v, 15.0)
    assert 100.0 * v.thrusters.s[BT1, S_PITCH] == pytest.approx(40.0, rel=1e-9)
    thrust = v.thrusters.s[BT1, S_THRUST]
    # K_T(0.4) interpolated between 0.25 (0.110) and 0.5 (0.220): 0.176
    assert thrust == pytest.approx(RHO * 0.176 * BT_N**2 * BT_D**4, rel=1e-9)
    v.set_thruster_fault("bt1", "stuck_pitch")
    v.commands["bt1_pitch_sp_pct"] = -100.0
    steps(v, 10.0)
    assert 100.0 * v.thrusters.s[BT1, S_PITCH] == pytest.approx(40.0, rel=1e-9)
    assert v.thrusters.s[BT1, S_THRUST] == pytest.approx(thrust, rel=1e-9)


def vessel_copy(tmp_path: Path, policy: str) -> Path:
    text = (DATA_DIR / "psv.yaml").read_text(encoding="utf-8")
    text = text.replace("on_command_loss: hold", f"on_command_loss: {policy}")
    shutil.copy(DATA_DIR / "psv_shipx_hydro.json", tmp_path / "psv_shipx_hydro.json")
    path = tmp_path / f"psv_{policy}.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def test_command_loss_zero_policy(tmp_path):
    """on_command_loss: zero brings azimuth rpm and tunnel pitch to zero; tunnels keep turning."""
    v = load_vessel(vessel_copy(tmp_path, "zero"))
    v.commands["az_ps_rpm_sp"] = 20.0
    v.commands["bt1_pitch_sp_pct"] = 4.0
    steps(v, 20.0)
    assert rpm(v, AZ_PS) == pytest.approx(20.0, rel=1e-6)
    v.set_command_loss(True)
    steps(v, 1.0)  # small steps, pure lags: T_n 1 s, T_p 0.5 s
    assert rpm(v, AZ_PS) == pytest.approx(20.0 * math.exp(-1.0), rel=1e-6)
    assert 100 * v.thrusters.s[BT1, S_PITCH] == pytest.approx(4.0 * math.exp(-2.0), rel=1e-6)
    steps(v, 30.0)
    assert rpm(v, AZ_PS) < 1e-6
    assert abs(v.thrusters.s[BT1, S_PITCH]) < 1e-8
    assert rpm(v, BT1) == pytest.approx(225.0, rel=1e-12)
    v.set_command_loss(False)
    steps(v, 30.0)
    assert rpm(v, AZ_PS) == pytest.approx(20.0, rel=1e-6)


def test_command_loss_hold_policy_keeps_last_command_unchanged():
    """hold (psv.yaml): rpm and pitch stay at their values under command loss."""
    v = load_vessel("psv")
    v.commands["az_ps_rpm_sp"] = 60.0
    v.commands["bt1_pitch_sp_pct"] = 30.0
    steps(v, 20.0)
    v.set_command_loss(True)
    steps(v, 10.0)
    assert rpm(v, AZ_PS) == pytest.approx(60.0, rel=1e-9)
    assert 100 * v.thrusters.s[BT1, S_PITCH] == pytest.approx(30.0, rel=1e-9)


def test_command_loss_hold_ignores_set_points_written_after_the_loss():
    """hold: commands written while the link is lost did not arrive; the last one is held."""
    v = load_vessel("psv")
    v.commands["az_ps_rpm_sp"] = 60.0
    v.commands["bt1_pitch_sp_pct"] = 30.0
    steps(v, 20.0)
    v.set_command_loss(True)
    v.commands["az_ps_rpm_sp"] = 120.0
    v.commands["bt1_pitch_sp_pct"] = -50.0
    steps(v, 10.0)
    assert rpm(v, AZ_PS) == pytest.approx(60.0, rel=1e-9)
    assert 100 * v.thrusters.s[BT1, S_PITCH] == pytest.approx(30.0, rel=1e-9)
