"""A sensor's parameters and output channels (:mod:`vessel_model.sensors` samples them),
apart from the kernels so that reading a vessel file or a fault loads no numba."""

from __future__ import annotations

from dataclasses import dataclass, field

# channel sources
SRC_NORTH, SRC_EAST, SRC_HEADING, SRC_WIND_SPEED, SRC_WIND_FROM = range(5)
SRC_RPM, SRC_ANGLE, SRC_PITCH, SRC_POWER, SRC_READY, SRC_RUNNING = range(5, 11)


@dataclass(frozen=True)
class SensorParameters:
    """One sensor as the vessel file describes it.

    Attributes
    ----------
    name, kind : str
        ``kind`` is ``dgnss``, ``gyro``, ``wind`` or ``thruster``.
    rate_hz : float
        Sample rate; the output is held in between.
    noise_std, bias_std : dict
        Per channel (channel name to std, in the channel's unit).
    bias_time_constant_s : float
        Correlation time of the bias.
    antenna_m : tuple of float
        DGNSS antenna position in body axes (x, y) (m).
    thruster : int
        Thruster index, for thruster feedback.
    """

    name: str
    kind: str
    rate_hz: float
    noise_std: dict[str, float] = field(default_factory=dict)
    bias_std: dict[str, float] = field(default_factory=dict)
    bias_time_constant_s: float = 300.0
    antenna_m: tuple[float, float] = (0.0, 0.0)
    thruster: int = -1
    thruster_kind: str = "azimuth"


def channels_of(p: SensorParameters) -> list[tuple[str, int, float]]:
    """(channel name, source, wrap) for each output of a sensor, the flag excluded."""
    if p.kind == "dgnss":
        return [("north_m", SRC_NORTH, 0.0), ("east_m", SRC_EAST, 0.0)]
    if p.kind == "gyro":
        return [("heading_deg", SRC_HEADING, 360.0)]
    if p.kind == "wind":
        return [("speed_m_s", SRC_WIND_SPEED, 0.0), ("from_rel_deg", SRC_WIND_FROM, 360.0)]
    steer = ("angle_deg", SRC_ANGLE, 0.0) if p.thruster_kind == "azimuth" else (
        "pitch_pct", SRC_PITCH, 0.0
    )  # fmt: skip
    return [
        ("rpm", SRC_RPM, 0.0), steer, ("power_kw", SRC_POWER, 0.0),
        ("ready", SRC_READY, 0.0), ("running", SRC_RUNNING, 0.0),
    ]  # fmt: skip


def value_channels(p: SensorParameters) -> list[str]:
    """Names of the channels that carry a measured number (not a thruster's ready or
    running state): the ones a ``nan`` fault makes read NaN or an infinity."""
    return [ch for ch, src, _ in channels_of(p) if src not in (SRC_READY, SRC_RUNNING)]


def flag_of(p: SensorParameters) -> tuple[str, float]:
    """Name and good value of the sensor's status flag (DGNSS: GGA quality 2 = differential)."""
    return ("quality", 2.0) if p.kind == "dgnss" else ("valid", 1.0)
