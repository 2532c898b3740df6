"""The regulator's parameters, read from ``plc/params.yaml``."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from dpkit.yamlfile import Section, load_yaml

PARAMS_FILE = Path(__file__).resolve().parents[1] / "params.yaml"


@dataclass(frozen=True)
class RegulatorParameters:
    """Every number of the regulator, SI inside except where a name says otherwise."""

    cycle_s: float
    filter_t_s: float
    antenna_m: tuple[tuple[float, float], tuple[float, float]]
    pos_min_quality: int
    pos_freeze_s: float
    pos_jump_m: float
    pos_disagree_m: float
    pos_recover_s: float
    gyro_freeze_s: float
    gyro_jump_deg: float
    gyro_disagree_deg: float
    gyro_recover_s: float
    wind_freeze_s: float
    wind_filter_t_s: float
    ref_period_s: float
    ref_max_speed_m_s: float
    ref_max_yaw_rate_deg_s: float
    kp: tuple[float, float, float]
    kd: tuple[float, float, float]
    average_window_s: float
    average_bin_s: float
    average_limit: tuple[float, float, float]
    wind_ff_gain: float
    rho_air: float
    wind_deg: tuple[float, ...]
    wind_x_m2: tuple[float, ...]
    wind_y_m2: tuple[float, ...]
    wind_n_m3: tuple[float, ...]
    az_xy_m: tuple[tuple[float, float], tuple[float, float]]
    az_max_kn: tuple[float, float]
    bt_x_m: tuple[float, float]
    bt_max_kn: tuple[float, float]
    hysteresis_knm: float
    min_dwell_s: float
    reverse_band_kn: float
    az_curve_kn: tuple[float, ...]
    az_curve_rpm: tuple[float, ...]
    bt_curve_kn: tuple[float, ...]
    bt_curve_pct: tuple[float, ...]
    position_alarm_m: float
    heading_alarm_deg: float
    watchdog_s: float
    watchdog_hold_s: float


def _pairs(s: Section, key: str) -> tuple[tuple[float, float], tuple[float, float]]:
    value = s.raw(key)
    if not (isinstance(value, list) and len(value) == 2 and all(
        isinstance(v, list) and len(v) == 2 for v in value
    )):  # fmt: skip
        raise s.error(key, "expected two [x, y] pairs")
    return (tuple(float(v) for v in value[0]), tuple(float(v) for v in value[1]))  # type: ignore[return-value]


def load_parameters(path: str | Path = PARAMS_FILE) -> RegulatorParameters:
    """Read and validate the regulator parameter file."""
    root = Section(load_yaml(path), str(path))
    f = root.section("filter")
    pr = root.section("position_references")
    gy = root.section("gyros")
    ws = root.section("wind_sensor")
    rf = root.section("reference_filter")
    c = root.section("controller")
    wm = root.section("wind_model")
    al = root.section("allocation")
    cb = root.section("combinator")
    sv = root.section("supervision")
    n_wind = len(wm.vector("from_rel_deg"))
    n_az = len(cb.vector("azimuth_rpm"))
    n_bt = len(cb.vector("tunnel_pitch_pct"))
    p = RegulatorParameters(
        cycle_s=root.number("cycle_s", positive=True),
        filter_t_s=f.number("time_constant_s", positive=True),
        antenna_m=_pairs(pr, "antenna_m"),
        pos_min_quality=pr.integer("min_quality"),
        pos_freeze_s=pr.number("freeze_s", positive=True),
        pos_jump_m=pr.number("jump_m", positive=True),
        pos_disagree_m=pr.number("disagree_m", positive=True),
        pos_recover_s=pr.number("recover_s", positive=True),
        gyro_freeze_s=gy.number("freeze_s", positive=True),
        gyro_jump_deg=gy.number("jump_deg", positive=True),
        gyro_disagree_deg=gy.number("disagree_deg", positive=True),
        gyro_recover_s=gy.number("recover_s", positive=True),
        wind_freeze_s=ws.number("freeze_s", positive=True),
        wind_filter_t_s=ws.number("filter_time_constant_s", positive=True),
        ref_period_s=rf.number("natural_period_s", positive=True),
        ref_max_speed_m_s=rf.number("max_speed_m_s", positive=True),
        ref_max_yaw_rate_deg_s=rf.number("max_yaw_rate_deg_s", positive=True),
        kp=tuple(c.vector("kp", 3)),
        kd=tuple(c.vector("kd", 3)),
        average_window_s=c.number("average_window_s", positive=True),
        average_bin_s=c.number("average_bin_s", positive=True),
        average_limit=tuple(c.vector("average_limit", 3)),
        wind_ff_gain=c.number("wind_feedforward_gain", min_value=0.0),
        rho_air=wm.number("rho_air_kg_m3", positive=True),
        wind_deg=tuple(wm.vector("from_rel_deg")),
        wind_x_m2=tuple(wm.vector("x_m2", n_wind)),
        wind_y_m2=tuple(wm.vector("y_m2", n_wind)),
        wind_n_m3=tuple(wm.vector("n_m3", n_wind)),
        az_xy_m=_pairs(al, "azimuth_xy_m"),
        az_max_kn=tuple(al.vector("azimuth_max_thrust_kn", 2)),
        bt_x_m=tuple(al.vector("tunnel_x_m", 2)),
        bt_max_kn=tuple(al.vector("tunnel_max_thrust_kn", 2)),
        hysteresis_knm=al.number("hysteresis_knm", positive=True),
        min_dwell_s=al.number("min_dwell_s", min_value=0.0),
        reverse_band_kn=al.number("reverse_band_kn", min_value=0.0),
        az_curve_kn=tuple(cb.vector("azimuth_thrust_kn", n_az)),
        az_curve_rpm=tuple(cb.vector("azimuth_rpm")),
        bt_curve_kn=tuple(cb.vector("tunnel_thrust_kn", n_bt)),
        bt_curve_pct=tuple(cb.vector("tunnel_pitch_pct")),
        position_alarm_m=sv.number("position_alarm_m", positive=True),
        heading_alarm_deg=sv.number("heading_alarm_deg", positive=True),
        watchdog_s=sv.number("bench_watchdog_s", positive=True),
        watchdog_hold_s=sv.number("watchdog_hold_s", min_value=0.0),
    )
    for s in (f, pr, gy, ws, rf, c, wm, al, cb, sv, root):
        s.done()
    return p
