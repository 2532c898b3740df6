"""Direction conventions: where waves, wind and current come from versus the table's β.

Every expected value is worked out by hand from the conventions in
``vessel_model/data/README.md``: β is the direction the waves travel relative to
the bow, positive to starboard (0 following, 90° from port, 180° head sea);
scenarios give the direction a flow comes *from*, in degrees true (NED).
"""

from __future__ import annotations

import math

import pytest

from vessel_model.directions import (
    KNOT_M_S,
    TWO_PI,
    flow_velocity_ned,
    travel_direction_rad,
    wave_beta_rad,
    wrap_2pi,
    wrap_pi,
)

D = math.radians


def _angle_close(a: float, b: float, tol: float = 1e-12) -> bool:
    """Angles equal modulo 2π."""
    d = (a - b) % TWO_PI
    return min(d, TWO_PI - d) < tol


@pytest.mark.parametrize(
    ("from_deg", "heading_deg", "beta_deg"),
    [
        (90.0, 0.0, 270.0),  # sea from starboard: waves travel to port
        (270.0, 0.0, 90.0),  # sea from port: waves travel to starboard
        (0.0, 0.0, 180.0),  # head sea: from where the bow points
        (180.0, 0.0, 0.0),  # following sea
        (90.0, 90.0, 180.0),  # head sea on an east heading
        (270.0, 90.0, 0.0),  # following sea on an east heading
        (0.0, 90.0, 90.0),  # heading east, sea from north = from port
        (180.0, 90.0, 270.0),  # heading east, sea from south = from starboard
        (45.0, 315.0, 270.0),  # heading NW, sea from NE = on the starboard beam
        (225.0, 10.0, 35.0),  # travels to 45° true: 35° to starboard of the bow
    ],
)
def test_wave_beta_by_hand(from_deg: float, heading_deg: float, beta_deg: float) -> None:
    """β = (from + 180° − heading) mod 360°, worked out by hand for each case."""
    beta = wave_beta_rad(D(from_deg), D(heading_deg))
    assert 0.0 <= beta < TWO_PI
    assert _angle_close(beta, D(beta_deg), 1e-12), math.degrees(beta)


def test_head_sea_for_any_heading() -> None:
    """Whatever the heading, a sea from dead ahead is β = 180° and from astern β = 0."""
    for heading_deg in range(0, 360, 7):
        psi = D(heading_deg)
        assert _angle_close(wave_beta_rad(psi, psi), math.pi)
        assert _angle_close(wave_beta_rad(psi + math.pi, psi), 0.0)


def test_travel_direction() -> None:
    """Something coming from the north travels south; from the east, west."""
    assert _angle_close(travel_direction_rad(0.0), math.pi)
    assert _angle_close(travel_direction_rad(D(90.0)), D(270.0))
    assert _angle_close(travel_direction_rad(D(300.0)), D(120.0))
    assert 0.0 <= travel_direction_rad(D(180.0)) < TWO_PI


@pytest.mark.parametrize(
    ("from_deg", "north", "east"),
    [
        (0.0, -1.0, 0.0),  # from north: flows south
        (90.0, 0.0, -1.0),  # from east: flows west
        (180.0, 1.0, 0.0),  # from south: flows north
        (270.0, 0.0, 1.0),  # from west: flows east
        (45.0, -math.sqrt(0.5), -math.sqrt(0.5)),  # from NE: flows SW
    ],
)
def test_flow_velocity_ned(from_deg: float, north: float, east: float) -> None:
    """Unit-speed flow components by hand; the speed scales them linearly."""
    vn, ve = flow_velocity_ned(2.5, D(from_deg))
    assert vn == pytest.approx(2.5 * north, abs=1e-12)
    assert ve == pytest.approx(2.5 * east, abs=1e-12)


def test_current_from_north_flows_south() -> None:
    """1.5 kn from north: north component −1.5·1852/3600 m/s, east component zero."""
    vn, ve = flow_velocity_ned(1.5 * KNOT_M_S, 0.0)
    assert vn == pytest.approx(-1.5 * 1852.0 / 3600.0, rel=1e-12)
    assert vn < 0.0
    assert abs(ve) < 1e-12


def test_knot() -> None:
    """One international knot is 1852 m per hour."""
    assert pytest.approx(0.514444, rel=1e-6) == KNOT_M_S


@pytest.mark.parametrize(
    ("angle", "expected"),
    [
        (0.0, 0.0),
        (1.0, 1.0),
        (-1.0, TWO_PI - 1.0),
        (TWO_PI, 0.0),
        (7.0, 7.0 - TWO_PI),
        (-7.0, 2.0 * TWO_PI - 7.0),
        (5.0 * TWO_PI + 0.5, 0.5),
    ],
)
def test_wrap_2pi(angle: float, expected: float) -> None:
    """Hand values of the wrap into [0, 2π)."""
    got = wrap_2pi(angle)
    assert 0.0 <= got < TWO_PI
    assert got == pytest.approx(expected, abs=1e-12)


@pytest.mark.parametrize(
    ("angle", "expected"),
    [
        (0.0, 0.0),
        (1.0, 1.0),
        (-1.0, -1.0),
        (math.pi, -math.pi),  # [−π, π): +π maps to −π
        (-math.pi, -math.pi),
        (D(270.0), D(-90.0)),
        (D(-270.0), D(90.0)),
        (7.0, 7.0 - TWO_PI),
        (-7.0, TWO_PI - 7.0),
    ],
)
def test_wrap_pi(angle: float, expected: float) -> None:
    """Hand values of the wrap into [−π, π)."""
    got = wrap_pi(angle)
    assert -math.pi <= got < math.pi
    assert got == pytest.approx(expected, abs=1e-12)


def test_wrap_2pi_tiny_negative_stays_below_two_pi() -> None:
    """The documented range [0, 2π) for angles just below zero (a right answer is 0.0 or 2π−ulp)."""
    assert 0.0 <= wrap_2pi(-1e-20) < TWO_PI
    assert 0.0 <= wave_beta_rad(math.pi, 1e-17) < TWO_PI
