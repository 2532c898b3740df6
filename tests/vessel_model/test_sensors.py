"""Sensors: lever arms, heading wrap, sample-and-hold, faults and the wind sensor."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from vessel_model import Environment, Wind, load_vessel
from vessel_model.params import DATA_DIR

DT = 0.05


def quiet_vessel(tmp_path: Path):
    """The psv with every sensor noise and bias set to zero (a copy in tmp_path)."""
    text = (DATA_DIR / "psv.yaml").read_text(encoding="utf-8")
    text = text.replace(
        "hydro_tables: psv_shipx_hydro.json",
        f"hydro_tables: {DATA_DIR / 'psv_shipx_hydro.json'}",
    )
    text, n = re.subn(
        r"(noise_std_m|bias_std_m|noise_std_deg|speed_noise_std_m_s|direction_noise_std_deg"
        r"|rpm_noise_std|power_noise_std_kw): [0-9.]+",
        r"\1: 0.0",
        text,
    )
    assert n == 10
    path = tmp_path / "quiet.yaml"
    path.write_text(text, encoding="utf-8")
    return load_vessel(path)


def antenna_ne(eta, arm):
    """Antenna position: η + R(ψ)·(x, y), written out by hand."""
    n, e, psi = eta
    x, y = arm
    return n + x * math.cos(psi) - y * math.sin(psi), e + x * math.sin(psi) + y * math.cos(psi)


@pytest.mark.parametrize("heading_deg", [90.0, 30.0, 215.0])
def test_dgnss_reads_the_antenna_position(tmp_path, heading_deg):
    """pos1 antenna (10, −2), pos2 (10, 2): at ψ = 90° pos1 reads (102, 60)."""
    v = quiet_vessel(tmp_path)
    eta = (100.0, 50.0, math.radians(heading_deg))
    v.set_state(list(eta))
    f = v.sensors.frame
    for name, arm in (("pos1", (10.0, -2.0)), ("pos2", (10.0, 2.0))):
        n, e = antenna_ne(eta, arm)
        assert f[f"{name}_north_m"] == pytest.approx(n, abs=1e-9)
        assert f[f"{name}_east_m"] == pytest.approx(e, abs=1e-9)
        assert f[f"{name}_quality"] == 2.0
    if heading_deg == 90.0:
        assert (f["pos1_north_m"], f["pos1_east_m"]) == pytest.approx((102.0, 60.0), abs=1e-9)


def test_dgnss_with_noise_averages_to_the_antenna():
    """psv noise 0.3 m and bias 0.5 m: a 1 Hz sample mean over 300 s is within 2 m of truth."""
    v = load_vessel("psv", seed=3)
    eta = (100.0, 50.0, math.radians(90.0))
    v.set_state(list(eta))
    north, east = [], []
    for _ in range(300):
        v.set_state(list(eta))  # forces a sample now
        north.append(v.sensors.frame["pos1_north_m"])
        east.append(v.sensors.frame["pos1_east_m"])
    # bias σ 0.5 m with a 300 s correlation: the mean keeps most of it; 4σ bound
    assert np.mean(north) == pytest.approx(102.0, abs=2.0)
    assert np.mean(east) == pytest.approx(60.0, abs=2.0)
    assert 0.15 < np.std(np.diff(north)) / math.sqrt(2) < 0.6  # white noise ~0.3 m


@pytest.mark.parametrize(("heading_deg", "reads"), [(-30.0, 330.0), (370.0, 10.0), (0.0, 0.0)])
def test_gyro_heading_in_degrees_wrapped(tmp_path, heading_deg, reads):
    """Gyro in degrees in [0, 360): −30° reads 330°, 370° reads 10°."""
    v = quiet_vessel(tmp_path)
    v.set_state([0.0, 0.0, math.radians(heading_deg)])
    for g in ("gyro1", "gyro2"):
        assert v.sensors.frame[f"{g}_heading_deg"] == pytest.approx(reads, abs=1e-9)
        assert v.sensors.frame[f"{g}_valid"] == 1.0


def test_gyro_never_reads_360(tmp_path):
    """A heading a hair below north must read in [0, 360), not 360.0."""
    v = quiet_vessel(tmp_path)
    v.set_state([0.0, 0.0, -1e-20])
    assert 0.0 <= v.sensors.frame["gyro1_heading_deg"] < 360.0


def test_gyro_with_noise_stays_in_range():
    """psv gyro (noise 0.05°) near north: every reading in [0, 360), within 0.3° of 0 mod 360."""
    v = load_vessel("psv", seed=5)
    for k in range(400):
        v.set_state([0.0, 0.0, math.radians(0.01 * (k % 3 - 1))])
        h = v.sensors.frame["gyro1_heading_deg"]
        assert 0.0 <= h < 360.0
        assert min(h, 360.0 - h) < 0.3


def test_sample_and_hold_at_each_sensor_rate():
    """pos1 (1 Hz) changes only at whole seconds, gyro1 (10 Hz) every 0.1 s, feedback every step."""
    v = load_vessel("psv", seed=1)
    v.commands["az_ps_rpm_sp"] = 50.0
    names = ("pos1_north_m", "gyro1_heading_deg", "az_ps_rpm")
    prev = [v.sensors.frame[n] for n in names]
    changes = {n: [] for n in names}
    for k in range(1, 201):  # 10 s
        v.step()
        for j, n in enumerate(names):
            now = v.sensors.frame[n]
            if now != prev[j]:
                changes[n].append(k)
            prev[j] = now
    assert changes["pos1_north_m"] == list(range(20, 201, 20))  # t = 1, 2, ..., 10 s
    assert changes["gyro1_heading_deg"] == list(range(2, 201, 2))
    assert changes["az_ps_rpm"] == list(range(1, 201))


def test_freeze_holds_value_and_quality(tmp_path):
    """freeze: pos1 holds while the vessel moves, quality stays 2; none clears."""
    v = quiet_vessel(tmp_path)
    v.set_state([100.0, 50.0, 0.0])
    held = v.sensors.frame["pos1_north_m"]
    v.fail_sensor("pos1", "freeze")
    for k in range(100):
        v.set_state([100.0 + k, 50.0, 0.0])
        v.step()
        assert v.sensors.frame["pos1_north_m"] == held
        assert v.sensors.frame["pos1_quality"] == 2.0
    assert v.sensors.frame["pos2_north_m"] != held  # the other receiver still follows
    v.fail_sensor("pos1", "none")
    n, _ = antenna_ne(tuple(v.eta), (10.0, -2.0))
    assert v.sensors.frame["pos1_north_m"] == pytest.approx(n, abs=1e-9)


def test_dropout_holds_and_flags_quality_zero(tmp_path):
    """dropout: pos1 holds with quality 0; none restores quality 2 and the live value."""
    v = quiet_vessel(tmp_path)
    v.set_state([100.0, 50.0, 0.0])
    held = v.sensors.frame["pos1_east_m"]
    v.fail_sensor("pos1", "dropout")
    assert v.sensors.frame["pos1_quality"] == 0.0
    for _ in range(40):
        v.set_state([0.0, 80.0, 0.0])
        v.step()
        assert v.sensors.frame["pos1_east_m"] == held
        assert v.sensors.frame["pos1_quality"] == 0.0
    v.fail_sensor("pos1", "none")
    assert v.sensors.frame["pos1_quality"] == 2.0
    assert v.sensors.frame["pos1_east_m"] == pytest.approx(80.0 - 2.0, abs=1e-9)


def test_jump_adds_the_offset(tmp_path):
    """jump north_m 10: reading is the antenna north + 10 m; east unchanged."""
    v = quiet_vessel(tmp_path)
    eta = (100.0, 50.0, math.radians(90.0))
    v.set_state(list(eta))
    v.fail_sensor("pos1", "jump", {"north_m": 10.0})
    n, e = antenna_ne(eta, (10.0, -2.0))
    assert v.sensors.frame["pos1_north_m"] == pytest.approx(n + 10.0, abs=1e-9)
    assert v.sensors.frame["pos1_east_m"] == pytest.approx(e, abs=1e-9)
    assert v.sensors.frame["pos1_quality"] == 2.0
    v.fail_sensor("pos1", "none")
    assert v.sensors.frame["pos1_north_m"] == pytest.approx(n, abs=1e-9)


def test_drift_grows_at_its_rate(tmp_path):
    """drift 0.5 m/s on north: after 10 s the offset is 5 m, after 20 s 10 m."""
    v = quiet_vessel(tmp_path)
    v.set_state([0.0, 0.0, 0.0])
    for _ in range(37):  # start the fault off the whole second
        v.step()
    v.fail_sensor("pos1", "drift", {"north_m": 0.5})
    truth = 10.0  # antenna 10 m forward, heading 0, vessel at rest
    assert v.sensors.frame["pos1_north_m"] == pytest.approx(truth, abs=1e-9)
    for seconds in (10, 20):
        for _ in range(200):
            v.step()
        assert v.sensors.frame["pos1_north_m"] == pytest.approx(truth + 0.5 * seconds, abs=1e-6)
    assert v.sensors.frame["pos1_east_m"] == pytest.approx(-2.0, abs=1e-9)


def test_wind_and_feedback_dropout_flags():
    """Dropout of the wind sensor sets wind_valid 0; of az_ps feedback, az_ps_valid 0."""
    v = load_vessel("psv")
    v.step()
    assert v.sensors.frame["wind_valid"] == 1.0 and v.sensors.frame["az_ps_valid"] == 1.0
    v.fail_sensor("wind", "dropout")
    v.fail_sensor("az_ps", "dropout")
    v.step()
    assert v.sensors.frame["wind_valid"] == 0.0
    assert v.sensors.frame["az_ps_valid"] == 0.0
    assert v.sensors.frame["az_sb_valid"] == 1.0
    v.commands["az_ps_rpm_sp"] = 60.0
    held = v.sensors.frame["az_ps_rpm"]
    for _ in range(40):
        v.step()
    assert v.sensors.frame["az_ps_rpm"] == held  # held while the drive speeds up
    v.fail_sensor("az_ps", "none")
    assert v.sensors.frame["az_ps_valid"] == 1.0
    assert v.sensors.frame["az_ps_rpm"] == pytest.approx(60.0 * v.thrusters.s[0, 0], abs=1.0)


def test_nan_reads_nan_flagged_good_for_its_duration(tmp_path):
    """nan for 2 s on gyro1: NaN at once with valid 1, the other gyro live; the live
    heading again after 2 s (at once, not at the next sample)."""
    v = quiet_vessel(tmp_path)
    v.set_state([0.0, 0.0, math.radians(30.0)])
    v.fail_sensor("gyro1", "nan", {"heading_deg": math.nan}, duration_s=2.0)
    steps = round(2.0 / DT)
    for k in range(steps + 1):
        f = v.sensors.frame
        if k < steps:
            assert math.isnan(f["gyro1_heading_deg"]), k
        else:
            assert f["gyro1_heading_deg"] == pytest.approx(30.0, abs=1e-9), k
        assert f["gyro1_valid"] == 1.0
        assert f["gyro2_heading_deg"] == pytest.approx(30.0, abs=1e-9)
        v.step()


def test_nan_on_thruster_feedback_leaves_its_states(tmp_path):
    """+inf on az_ps: rpm, angle and power read +inf until restored; ready, running and
    valid stay as they are."""
    v = quiet_vessel(tmp_path)
    v.step()
    f = v.sensors.frame
    states = {k: f[f"az_ps_{k}"] for k in ("ready", "running", "valid")}
    inf = math.inf
    v.fail_sensor("az_ps", "nan", {"rpm": inf, "angle_deg": inf, "power_kw": inf})
    for _ in range(30):
        v.step()
        assert [f[f"az_ps_{k}"] for k in ("rpm", "angle_deg", "power_kw")] == [inf] * 3
        assert {k: f[f"az_ps_{k}"] for k in states} == states
        assert math.isfinite(f["az_sb_rpm"])
    v.fail_sensor("az_ps", "none")
    assert math.isfinite(f["az_ps_rpm"]) and math.isfinite(f["az_ps_angle_deg"])


def test_unknown_sensor_or_mode_rejected():
    """Failing an unknown sensor, mode or channel is a ValueError."""
    v = load_vessel("psv")
    with pytest.raises(ValueError, match="pos9"):
        v.fail_sensor("pos9", "freeze")
    with pytest.raises(ValueError, match="melt"):
        v.fail_sensor("pos1", "melt")
    with pytest.raises(ValueError, match="heading_deg"):
        v.fail_sensor("pos1", "jump", {"heading_deg": 1.0})
    with pytest.raises(ValueError, match="NaN or an infinity"):
        v.fail_sensor("gyro1", "nan", {"heading_deg": 1.0})


def test_wind_sensor_beam_wind():
    """20 kn from 90° true, heading 0, at rest, no gusts: 10.29 m/s from 90° relative."""
    v = load_vessel("psv", seed=2)
    v.set_environment(Environment(wind=Wind(speed_kn=20.0, from_deg=90.0, gusts=False)))
    speed, direction = [], []
    for _ in range(400):
        v.set_state([0.0, 0.0, 0.0])  # forces a sample now
        speed.append(v.sensors.frame["wind_speed_m_s"])
        direction.append(v.sensors.frame["wind_from_rel_deg"])
    # noise 0.2 m/s and 2°: σ of a 400-sample mean is 0.01 m/s and 0.1°
    assert np.mean(speed) == pytest.approx(20.0 * 1852.0 / 3600.0, abs=0.05)
    assert np.mean(direction) == pytest.approx(90.0, abs=0.5)
    assert 0.1 < np.std(speed) < 0.3


def test_wind_sensor_relative_to_heading(tmp_path):
    """Noise-free: wind from 90° true seen from heading 60° comes from 30° relative."""
    v = quiet_vessel(tmp_path)
    v.set_environment(Environment(wind=Wind(speed_kn=20.0, from_deg=90.0, gusts=False)))
    v.set_state([0.0, 0.0, math.radians(60.0)])
    assert v.sensors.frame["wind_from_rel_deg"] == pytest.approx(30.0, abs=1e-9)
    v.set_state([0.0, 0.0, math.radians(180.0)])
    assert v.sensors.frame["wind_from_rel_deg"] == pytest.approx(270.0, abs=1e-9)
    assert v.sensors.frame["wind_speed_m_s"] == pytest.approx(20.0 * 1852.0 / 3600.0, rel=1e-12)
