"""Hull dynamics against closed forms: steady speeds, first-order response, free decay, current."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vessel_model import Current, Environment, load_vessel
from vessel_model.directions import KNOT_M_S
from vessel_model.hull import Hull
from vessel_model.hull_params import HullParameters

DT = 0.05

# Diagonal, decoupled hull with the psv's order of magnitude (x_g = 0, no cross-flow strips).
M, IZ = 6.36e6, 2.91e9
A11, A22, A66 = 8.5e5, 2.8e6, 1.16e9


def decoupled_hull(d11: float, d22: float, d66: float, xuu: float = 0.0) -> Hull:
    params = HullParameters(
        rigid_body_mass=np.diag([M, M, IZ]),
        added_mass=np.diag([A11, A22, A66]),
        linear_damping=np.diag([d11, d22, d66]),
        surge_quadratic_n_s2_m2=xuu,
        strip_x_m=np.zeros(0),
        strip_weight=np.zeros(0),
    )
    return Hull(params)


def run(hull: Hull, tau, seconds: float, current=(0.0, 0.0)) -> None:
    tau = np.asarray(tau, float)
    cur = np.asarray(current, float)
    for _ in range(round(seconds / DT)):
        hull.step(tau, cur, DT)


def test_steady_surge_speed_matches_quadratic_root():
    """psv hull under X = 200 kN: u solves X_|u|u u² + D11 u − X = 0 (positive root)."""
    hull = Hull(load_vessel("psv").params.hull)
    p = hull.params
    d11, xuu = p.linear_damping[0, 0], p.surge_quadratic_n_s2_m2
    x = 2.0e5
    expected = (-d11 + math.sqrt(d11**2 + 4.0 * xuu * x)) / (2.0 * xuu)
    run(hull, [x, 0.0, 0.0], 800.0)  # > 14 linear time constants M11/D11 ≈ 55 s
    assert hull.nu[0] == pytest.approx(expected, rel=1e-6)
    assert abs(hull.nu[1]) < 1e-9 and abs(hull.nu[2]) < 1e-12
    assert expected == pytest.approx(1.48, abs=0.01)  # the hand number, sanity of the root


def test_steady_yaw_rate_is_moment_over_damping():
    """Decoupled hull, pure yaw moment N: r → N/D66; no sway or surge appears."""
    d66 = (IZ + A66) / 20.0
    hull = decoupled_hull(1e5, 1e5, d66)
    n = 5.0e6
    run(hull, [0.0, 0.0, n], 600.0)
    assert hull.nu[2] == pytest.approx(n / d66, rel=1e-9)
    assert abs(hull.nu[0]) < 1e-12 and abs(hull.nu[1]) < 1e-12


def test_steady_sway_speed_is_force_over_damping():
    """Decoupled hull, pure sway force Y: v → Y/D22."""
    d22 = (M + A22) / 20.0
    hull = decoupled_hull(1e5, d22, 1e8)
    y = -1.2e5
    run(hull, [0.0, y, 0.0], 600.0)
    assert hull.nu[1] == pytest.approx(y / d22, rel=1e-9)
    assert abs(hull.nu[0]) < 1e-12 and abs(hull.nu[2]) < 1e-12


def test_surge_step_response_first_order_closed_form():
    """Linear surge from rest: u(t) = X/D11 (1 − exp(−t D11/M11)), checked at t = M11/D11."""
    m11 = M + A11
    d11 = m11 / 50.0  # time constant exactly 50 s = 1000 steps
    hull = decoupled_hull(d11, 1e5, 1e8)
    x = 1.0e5
    run(hull, [x, 0.0, 0.0], 50.0)
    assert hull.nu[0] == pytest.approx(x / d11 * (1.0 - math.exp(-1.0)), rel=1e-6)
    # surge position: ∫u dt = X/D11 (t − T(1 − e^{−t/T}))
    assert hull.eta[0] == pytest.approx(x / d11 * (50.0 - 50.0 * (1.0 - math.exp(-1.0))), rel=1e-6)


def test_free_decay_energy_falls_monotonically_to_zero():
    """No forcing or current: ½νᵀMν is a Lyapunov function (C skew, D > 0): falls every step."""
    hull = Hull(load_vessel("psv").params.hull)
    hull.state[3:] = [1.0, 0.6, 0.02]
    e0 = hull.kinetic_energy_j()
    assert e0 == pytest.approx(0.5 * hull.nu @ hull.params.mass_matrix @ hull.nu)
    prev = e0
    tau = np.zeros(3)
    cur = np.zeros(2)
    for _ in range(round(1500.0 / DT)):
        hull.step(tau, cur, DT)
        e = hull.kinetic_energy_j()
        assert e < prev
        prev = e
    assert prev < 1e-6 * e0


def test_vessel_floats_with_the_current():
    """At rest in 1.5 kn from 90° true, heading 0: drifts west and its velocity → the current's."""
    v = load_vessel("psv")
    v.set_environment(Environment(current=Current(speed_kn=1.5, from_deg=90.0)))
    vc = 1.5 * 1852.0 / 3600.0  # 0.7717 m/s towards the west
    for _ in range(round(800.0 / DT)):
        v.step()
    east0, north0 = v.eta[1], v.eta[0]
    for _ in range(20):
        v.step()
    v_east = (v.eta[1] - east0) / 1.0
    v_north = (v.eta[0] - north0) / 1.0
    assert v.eta[1] < -100.0
    assert v_east == pytest.approx(-vc, rel=0.02)
    assert abs(v_north) < 0.02 * vc
    assert v.nu[1] == pytest.approx(-vc, rel=0.02)


def test_beam_current_load_at_rest():
    """Y = −(D22 Vc + Σ w_k Vc²) for a beam current on the hull at rest (~ −100 kN)."""
    v = load_vessel("psv")
    hp = v.params.hull
    vc = 1.5 * KNOT_M_S
    loads = v.mean_environment_loads(Environment(current=Current(1.5, 90.0)), heading_rad=0.0)
    expected_y = -(hp.linear_damping[1, 1] * vc + hp.strip_weight.sum() * vc**2)
    assert loads[1] == pytest.approx(expected_y, rel=1e-9)
    assert expected_y == pytest.approx(-1.0e5, rel=0.05)
    assert abs(loads[0]) < 1e-6 * abs(expected_y)
    # yaw: only the small D_L coupling −D62 v_r (the strips are symmetric about midship)
    assert loads[2] == pytest.approx(-hp.linear_damping[2, 1] * vc, rel=1e-6, abs=1.0)
