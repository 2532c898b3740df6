"""Direction conventions, converted in exactly one place each.

Scenarios give wind, waves and current as the direction they come *from*, in
degrees true (NED, clockwise from north). The ShipX tables use β, the
direction the waves *travel*, relative to the bow and positive to starboard.
"""

from __future__ import annotations

import math

TWO_PI = 2.0 * math.pi


def wrap_2pi(angle_rad: float) -> float:
    """Wrap an angle into [0, 2π)."""
    r = angle_rad % TWO_PI
    return 0.0 if r >= TWO_PI else r  # a tiny negative angle rounds up to 2π itself


def wrap_pi(angle_rad: float) -> float:
    """Wrap an angle into [-π, π)."""
    return (angle_rad + math.pi) % TWO_PI - math.pi


def travel_direction_rad(from_rad: float) -> float:
    """Direction of travel (true, NED) of something coming from ``from_rad``."""
    return wrap_2pi(from_rad + math.pi)


def wave_beta_rad(from_rad: float, heading_rad: float) -> float:
    """Table wave direction β for a sea coming from ``from_rad`` true.

    Parameters
    ----------
    from_rad : float
        Direction the waves come from, true (rad, clockwise from north).
    heading_rad : float
        Vessel heading ψ (rad).

    Returns
    -------
    float
        β in [0, 2π): travel direction relative to the bow, positive to
        starboard (0 following sea, π/2 sea from port, π head sea).
    """
    return wrap_2pi(travel_direction_rad(from_rad) - heading_rad)


def flow_velocity_ned(speed_m_s: float, from_rad: float) -> tuple[float, float]:
    """North and east velocity (m/s) of a flow coming from ``from_rad`` true."""
    to = from_rad + math.pi
    return speed_m_s * math.cos(to), speed_m_s * math.sin(to)


KNOT_M_S = 1852.0 / 3600.0
"""One knot in m/s."""
