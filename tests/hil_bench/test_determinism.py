"""Seeded runs are bit-for-bit repeatable; each seed moves only what it should."""

from __future__ import annotations

import math

import numpy as np

from vessel_model import Current, Environment, Waves, Wind, load_vessel

STEPS = 2000


def paper_environment(seed: int) -> Environment:
    """Section 5 of the paper: wind 20 kn, current 1.5 kn, Hs 6.2 m Tp 10.4 s, all from 90°."""
    return Environment(
        wind=Wind(speed_kn=20.0, from_deg=90.0),
        current=Current(speed_kn=1.5, from_deg=90.0),
        waves=Waves(hs_m=6.2, tp_s=10.4, from_deg=90.0),
        seed=seed,
    )


def open_loop(v, k: int) -> None:
    """A fixed command schedule, independent of the sensors."""
    c = v.commands
    c["az_ps_rpm_sp"] = 60.0 + 40.0 * math.sin(0.01 * k)
    c["az_ps_angle_sp_deg"] = 90.0
    c["az_sb_rpm_sp"] = 80.0
    c["az_sb_angle_sp_deg"] = (3.0 * k) % 360.0
    c["bt1_pitch_sp_pct"] = 70.0 * math.cos(0.02 * k)
    c["bt2_pitch_sp_pct"] = -50.0 if (k // 300) % 2 else 50.0


def closed_loop(v, k: int) -> None:
    """Commands that react to the sensor frame (a crude sway/yaw hold on pos1 and gyro1)."""
    f = v.sensors.frame
    east = f["pos1_east_m"] - (-2.0)
    yaw = ((f["gyro1_heading_deg"] + 180.0) % 360.0) - 180.0
    c = v.commands
    c["bt1_pitch_sp_pct"] = max(-100.0, min(100.0, 40.0 - 20.0 * east - 5.0 * yaw))
    c["bt2_pitch_sp_pct"] = max(-100.0, min(100.0, 40.0 - 20.0 * east + 5.0 * yaw))
    c["az_ps_angle_sp_deg"] = 90.0
    c["az_ps_rpm_sp"] = max(0.0, min(130.0, 60.0 - 30.0 * east))
    c["az_sb_rpm_sp"] = 20.0 + (k % 7)


def make(env_seed: int, sensor_seed: int):
    v = load_vessel("psv", seed=sensor_seed)
    v.set_environment(paper_environment(env_seed))
    return v


def run_pair(a, b, policy):
    """Step both vessels interleaved; return (states, frames) traces of each."""
    traces = {id(a): ([], []), id(b): ([], [])}
    for k in range(STEPS):
        for v in (a, b):
            policy(v, k)
            v.step()
            st, fr = traces[id(v)]
            st.append(np.concatenate([v.hull.state, v.eta_total, v.thrusters.s.ravel()]))
            fr.append(v.sensors.frame.values.copy())
    return [(np.array(traces[id(v)][0]), np.array(traces[id(v)][1])) for v in (a, b)]


def test_same_seeds_give_bit_identical_runs():
    """Same environment and sensor seeds, same closed-loop commands: identical every step."""
    (sa, fa), (sb, fb) = run_pair(make(7, 11), make(7, 11), closed_loop)
    assert np.array_equal(sa, sb)
    assert np.array_equal(fa, fb)
    # the run is not trivial: the vessel moved and the sensors are noisy
    assert np.ptp(sa[:, 1]) > 0.1 and np.ptp(fa[:, 0]) > 0.1


def test_different_environment_seed_differs():
    """Another environment seed gives another sea, so another motion."""
    (sa, fa), (sb, fb) = run_pair(make(7, 11), make(8, 11), open_loop)
    assert not np.array_equal(sa[:, :6], sb[:, :6])
    assert np.max(np.abs(sa[:, 6:9] - sb[:, 6:9])) > 0.1  # wave-frequency motion, metres
    assert not np.array_equal(fa, fb)


def test_sensor_seed_changes_only_the_sensors():
    """Open-loop commands: another sensor seed leaves the physics bit-identical."""
    (sa, fa), (sb, fb) = run_pair(make(7, 11), make(7, 12), open_loop)
    assert np.array_equal(sa, sb)
    assert not np.array_equal(fa, fb)


def test_sensor_seed_changes_a_closed_loop_run():
    """With commands that read the sensors, another sensor seed changes the motion too."""
    (sa, _), (sb, _) = run_pair(make(7, 11), make(7, 12), closed_loop)
    assert not np.array_equal(sa[:, :6], sb[:, :6])


def test_rerunning_one_vessel_after_another_reproduces_it():
    """A vessel built after another has run (shared state, caches) repeats the first run."""
    first = make(3, 4)
    ref = []
    for k in range(STEPS):
        open_loop(first, k)
        first.step()
        ref.append(first.hull.state.copy())
    second = make(3, 4)
    for k in range(STEPS):
        open_loop(second, k)
        second.step()
        assert np.array_equal(second.hull.state, ref[k])
