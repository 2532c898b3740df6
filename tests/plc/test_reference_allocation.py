"""Force and thrust allocation of the reference regulator (plc/reference/allocation.py).

Independent answers: numpy.linalg.solve for the 3×3 solver; the body loads of the
allocated thrusts summed here from the geometry in params.yaml (X = ΣFx,
Y = ΣFy, N = Σ(x·Fy − y·Fx)); hand-solved force balances for a few cases; the
configuration rule of Eq. (6) stated in the test; and the vessel model's bollard
thrust ρ·K_T·n²·D⁴ (K_T and D from psv.yaml) for the combinator curves.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from plc.reference import load_parameters
from plc.reference.allocation import ForceAllocation, solve3, thrust_to_setpoints
from vessel_model import load_vessel

P = load_parameters()
ALL = (True, True, True, True)
DWELL_N = round(P.min_dwell_s / P.cycle_s)
AZ_MAX = P.az_max_kn
BT_MAX = P.bt_max_kn


def body_load(fal: ForceAllocation) -> tuple[float, float, float]:
    """X, Y, N of the thrusts the allocation set, from the geometry in params.yaml."""
    x = y = n = 0.0
    for k, (xa, ya) in enumerate(P.az_xy_m):
        fx = fal.az_thrust[k] * math.cos(fal.angle[k])
        fy = fal.az_thrust[k] * math.sin(fal.angle[k])
        x += fx
        y += fy
        n += xa * fy - ya * fx
    for k, xb in enumerate(P.bt_x_m):
        y += fal.bt_thrust[k]
        n += xb * fal.bt_thrust[k]
    return x, y, n


def settle(tau, ready=ALL, scans: int = DWELL_N + 20, fal: ForceAllocation | None = None):
    """Apply τ for ``scans`` scans with ideal azimuths (feedback = last angle set-point)."""
    fal = fal or ForceAllocation()
    for _ in range(scans):
        fal.update(tau, ready, tuple(fal.angle), P)
    return fal


def assert_reproduces(fal, tau, axes=(0, 1, 2), tol=1e-6) -> None:
    got = body_load(fal)
    for k in axes:
        assert got[k] == pytest.approx(tau[k], abs=tol), (k, got, tau)


def assert_within_limits(fal) -> None:
    for k in range(2):
        assert 0.0 <= fal.az_thrust[k] <= AZ_MAX[k] + 1e-9
        assert abs(fal.bt_thrust[k]) <= BT_MAX[k] + 1e-9


# ------------------------------------------------------------------ solve3
def test_solve3_matches_numpy_on_well_conditioned_systems() -> None:
    rng = np.random.default_rng(7)
    checked = 0
    while checked < 200:
        a = rng.uniform(-50.0, 50.0, (3, 3))
        if np.linalg.cond(a) > 100.0:
            continue
        b = rng.uniform(-1000.0, 1000.0, 3)
        got = solve3(a.tolist(), tuple(b))
        assert got is not None
        np.testing.assert_allclose(got, np.linalg.solve(a, b), rtol=1e-9, atol=1e-9)
        checked += 1


@pytest.mark.parametrize(
    "a",
    [
        [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0], [5.0, 7.0, 9.0]],  # row 3 = row 1 + row 2
        [[1.0, 0.0, -5.0], [0.0, 0.0, 0.0], [0.0, 1.0, 30.5]],  # a zero row
        [[2.0, 4.0, 1.0], [1.0, 2.0, 7.0], [3.0, 6.0, -2.0]],  # column 2 = 2 × column 1
    ],
)
def test_solve3_singular_is_none(a) -> None:
    assert np.linalg.matrix_rank(np.array(a)) < 3
    assert solve3(a, (1.0, 2.0, 3.0)) is None


# ------------------------------------------------------- intact: 1, 2, 3
@pytest.mark.parametrize(
    ("tau", "config"),
    [
        ((50.0, -200.0, 0.0), 1),
        ((150.0, -300.0, 2000.0), 1),
        ((50.0, 200.0, 0.0), 2),
        ((-120.0, 300.0, -1500.0), 2),
        ((300.0, 20.0, 0.0), 3),
        ((-400.0, 10.0, 300.0), 3),
    ],
)
def test_intact_configuration_reproduces_tau(tau, config) -> None:
    fal = settle(tau)
    assert fal.config == config
    assert not fal.saturated and not fal.degraded
    assert_within_limits(fal)
    assert_reproduces(fal, tau)
    np.testing.assert_allclose(fal.achieved, tau, atol=1e-6)


def test_large_positive_sway_picks_2_with_port_azimuth_to_starboard() -> None:
    fal = settle((30.0, 400.0, 0.0))
    assert fal.config == 2
    assert math.degrees(fal.angle[0]) == pytest.approx(90.0, abs=1e-9)
    assert fal.az_thrust[0] > 0.0  # port azimuth pushes to starboard
    assert abs(math.sin(fal.angle[1])) < 1e-12  # starboard azimuth along x


def test_large_negative_sway_picks_1_with_starboard_azimuth_to_port() -> None:
    fal = settle((30.0, -400.0, 0.0))
    assert fal.config == 1
    assert math.degrees(fal.angle[1]) == pytest.approx(-90.0, abs=1e-9)
    assert fal.az_thrust[1] > 0.0
    assert abs(math.sin(fal.angle[0])) < 1e-12


@pytest.mark.parametrize("tau", [(500.0, 60.0, 0.0), (-600.0, -40.0, 500.0), (400.0, 0.0, 0.0)])
def test_surge_dominated_demand_picks_3(tau) -> None:
    # Eq. (6): 1 or 2 only when |y_ps·X| <= |x_bt·Y − N| − a; here 5·|X| exceeds it.
    x_bt = 0.5 * (P.bt_x_m[0] + P.bt_x_m[1])  # equal tunnels: equivalent bow thruster midway
    assert abs(5.0 * tau[0]) > abs(x_bt * tau[1] - tau[2]) - P.hysteresis_knm
    fal = settle(tau)
    assert fal.config == 3
    assert_reproduces(fal, tau)


@pytest.mark.parametrize(
    "tau", [(0.0, 20.0, 0.0), (0.0, 0.0, 900.0), (5.0, -25.0, 200.0), (0.0, 30.0, -50.0)]
)
def test_small_demands_inside_the_band_keep_3(tau) -> None:
    x_bt = 0.5 * (P.bt_x_m[0] + P.bt_x_m[1])
    assert abs(x_bt * tau[1] - tau[2]) < P.hysteresis_knm  # inside the dead band a
    fal = ForceAllocation()
    for _ in range(3 * DWELL_N):
        fal.update(tau, ALL, tuple(fal.angle), P)
        assert fal.config == 3


@pytest.mark.parametrize(
    "tau_barely",
    [
        (0.0, 0.0, -(1000.0 - 50.0)),  # d = x_bt·Y − N = a − 50: short of the entry margin
        (420.0, 100.0, 0.0),  # d = 3050, s = 5·420 = 2100 > d − a = 2050, but < d + a
    ],
)
def test_hysteresis_keeps_2_for_a_demand_that_barely_fails_entry(tau_barely) -> None:
    fresh = settle(tau_barely, scans=3 * DWELL_N)
    assert fresh.config == 3  # from 3 the demand does not enter 2
    fal = settle((50.0, 200.0, 0.0))
    assert fal.config == 2
    for _ in range(3 * DWELL_N):
        fal.update(tau_barely, ALL, tuple(fal.angle), P)
        assert fal.config == 2
    assert_reproduces(fal, tau_barely)


def test_min_dwell_holds_a_configuration_for_min_dwell_s() -> None:
    fal = ForceAllocation()
    tau2 = (50.0, 200.0, 0.0)
    tau3 = (500.0, 0.0, 0.0)
    entered = None
    for k in range(3 * DWELL_N):
        fal.update(tau2, ALL, tuple(fal.angle), P)
        if fal.config == 2:
            entered = k
            break
    # from start-up, configuration 3 is kept min_dwell_s (100 scans) before 2 may come
    assert entered is not None and DWELL_N <= entered <= DWELL_N + 1
    history = []
    for _ in range(DWELL_N + 5):
        fal.update(tau3, ALL, tuple(fal.angle), P)
        history.append(fal.config)
    switch = history.index(3) + 1  # scans after entering 2
    assert all(c == 2 for c in history[: DWELL_N - 1])  # held at least min_dwell_s
    assert DWELL_N <= switch <= DWELL_N + 1
    assert all(c == 3 for c in history[switch - 1 :])


def test_thrust_is_scaled_by_cos_of_the_angle_error() -> None:
    tau = (50.0, 200.0, 0.0)
    fal = settle(tau)
    assert fal.config == 2
    # hand balance of configuration 2: port azimuth across (fy), starboard along x (fx),
    # bow thrust t at x_bt = 30.5 m: X = fx; Y = fy + t; N = −37·fy − 5·fx + 30.5·t.
    x_bt = 0.5 * (P.bt_x_m[0] + P.bt_x_m[1])
    (xp, _), (_, ys) = P.az_xy_m
    a = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 1.0], [xp, -ys, x_bt]])
    fy_ps, fx_sb, _ = np.linalg.solve(a, tau)
    set_angle = fal.angle[0]
    for lag_deg, factor in ((0.0, 1.0), (30.0, math.cos(math.radians(30.0))), (60.0, 0.5)):
        fal.update(tau, ALL, (set_angle - math.radians(lag_deg), fal.angle[1]), P)
        assert fal.az_thrust[0] == pytest.approx(fy_ps * factor, rel=1e-9)
        assert fal.az_thrust[1] == pytest.approx(fx_sb, rel=1e-9)
    fal.update(tau, ALL, (set_angle - math.radians(100.0), fal.angle[1]), P)
    assert fal.az_thrust[0] == 0.0  # more than 90° off: no thrust, never negative


# ------------------------------------------------------------- degraded
TAU_D = (100.0, 150.0, 800.0)


def test_port_azimuth_lost_gives_5_and_the_rest_reproduce_tau() -> None:
    # The module's list: 4 = only the port azimuth is ready, 5 = only the starboard one.
    fal = settle(TAU_D, ready=(False, True, True, True))
    assert fal.config == 5
    assert fal.degraded
    assert fal.az_thrust[0] == 0.0
    assert_within_limits(fal)
    assert_reproduces(fal, TAU_D)


def test_starboard_azimuth_lost_gives_4_and_the_rest_reproduce_tau() -> None:
    fal = settle(TAU_D, ready=(True, False, True, True))
    assert fal.config == 4
    assert fal.degraded
    assert fal.az_thrust[1] == 0.0
    assert_reproduces(fal, TAU_D)


@pytest.mark.parametrize(("lost", "kept"), [(0, 1), (1, 0)])
def test_one_tunnel_lost_moves_the_bow_thrust_to_the_other(lost, kept) -> None:
    ready = [True, True, True, True]
    ready[2 + lost] = False
    tau = (50.0, 200.0, 0.0)
    fal = settle(tau, ready=tuple(ready))
    assert fal.config == 2
    assert not fal.degraded
    assert fal.bt_thrust[lost] == 0.0
    assert_reproduces(fal, tau)
    # hand balance with the remaining tunnel's own x
    (xp, _), (_, ys) = P.az_xy_m
    a = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 1.0], [xp, -ys, P.bt_x_m[kept]]])
    fy_ps, fx_sb, t = np.linalg.solve(a, tau)
    assert fal.bt_thrust[kept] == pytest.approx(t, rel=1e-9)
    assert fal.az_thrust[0] == pytest.approx(fy_ps, rel=1e-9)
    assert fal.az_thrust[1] == pytest.approx(fx_sb, rel=1e-9)


def test_no_tunnels_gives_6_reproducing_tau() -> None:
    tau = (100.0, 50.0, 200.0)
    fal = settle(tau, ready=(True, True, False, False))
    assert fal.config == 6
    assert fal.degraded and not fal.saturated
    assert fal.bt_thrust == [0.0, 0.0]
    assert_within_limits(fal)
    assert_reproduces(fal, tau)


def test_tunnels_only_gives_8_with_y_and_n_from_both() -> None:
    tau = (0.0, 200.0, 6200.0)
    fal = settle(tau, ready=(False, False, True, True))
    assert fal.config == 8
    assert fal.degraded
    assert fal.az_thrust == [0.0, 0.0]
    # hand: t1 + t2 = Y, 32·t1 + 29·t2 = N  →  t1 = (N − 29·Y)/3 = 133.3, t2 = 66.7
    t1 = (tau[2] - P.bt_x_m[1] * tau[1]) / (P.bt_x_m[0] - P.bt_x_m[1])
    assert fal.bt_thrust[0] == pytest.approx(t1, rel=1e-9)
    assert fal.bt_thrust[1] == pytest.approx(tau[1] - t1, rel=1e-9)
    assert_reproduces(fal, tau, axes=(1, 2))


@pytest.mark.parametrize("k", [0, 1])
def test_one_azimuth_alone_gives_7_with_x_and_y(k) -> None:
    ready = [False, False, False, False]
    ready[k] = True
    tau = (100.0, 150.0, 800.0)
    fal = settle(tau, ready=tuple(ready))
    assert fal.config == 7
    assert fal.degraded
    assert fal.az_thrust[1 - k] == 0.0
    assert fal.az_thrust[k] == pytest.approx(math.hypot(100.0, 150.0), rel=1e-9)
    assert_reproduces(fal, tau, axes=(0, 1))


def test_nothing_ready_gives_0_and_no_thrust() -> None:
    fal = settle((300.0, 300.0, 3000.0), ready=(False, False, False, False))
    assert fal.config == 0
    assert fal.degraded
    assert fal.az_thrust == [0.0, 0.0]
    assert fal.bt_thrust == [0.0, 0.0]
    assert body_load(fal) == (0.0, 0.0, 0.0)


@pytest.mark.parametrize(
    ("ready", "degraded"),
    [
        ((True, True, True, True), False),
        ((True, True, True, False), False),
        ((True, True, False, True), False),
        ((True, False, True, True), True),
        ((False, True, True, True), True),
        ((True, True, False, False), True),
        ((True, False, False, False), True),
        ((False, False, True, True), True),
        ((False, False, False, True), True),
        ((False, False, False, False), True),
    ],
)
def test_degraded_flag(ready, degraded) -> None:
    fal = settle((50.0, 60.0, 100.0), ready=ready)
    assert fal.degraded is degraded
    assert (fal.config in (1, 2, 3)) is not degraded


def test_all_thrusters_back_after_a_loss_return_to_intact_switching() -> None:
    fal = settle((300.0, 20.0, 0.0), ready=(False, False, False, False), scans=10)
    assert fal.config == 0
    fal.update((300.0, 20.0, 0.0), ALL, (0.0, 0.0), P)
    assert fal.config == 3 and not fal.degraded


# ----------------------------------------------------------- saturation
def _share_solution(config: int, tau, share: float) -> np.ndarray:
    """Unknowns of configuration 1/2/3 for (share·X, share·Y, N), from the geometry."""
    (xp, yp), (xs, ys) = P.az_xy_m
    x_bt = 0.5 * (P.bt_x_m[0] + P.bt_x_m[1])
    # columns: the two thruster components used, then the bow thrust; rows X, Y, N
    cols = {
        1: ([1.0, 0.0, -yp], [0.0, 1.0, xs]),  # port along x, starboard across
        2: ([0.0, 1.0, xp], [1.0, 0.0, -ys]),  # port across, starboard along x
        3: ([1.0, 0.0, -yp], [1.0, 0.0, -ys]),  # both along x
    }[config]
    a = np.column_stack([cols[0], cols[1], [0.0, 1.0, x_bt]])
    return np.linalg.solve(a, [share * tau[0], share * tau[1], tau[2]])


def _fits(u: np.ndarray) -> bool:
    return abs(u[0]) <= AZ_MAX[0] and abs(u[1]) <= AZ_MAX[1] and abs(u[2]) <= sum(BT_MAX)


@pytest.mark.parametrize(
    ("tau", "config"),
    [
        ((1500.0, 100.0, 0.0), 3),
        ((900.0, 900.0, -3000.0), 2),
        ((-800.0, -700.0, 5000.0), 1),
        ((400.0, 1200.0, 0.0), 2),
    ],
)
def test_saturation_keeps_heading_and_scales_x_and_y_together(tau, config) -> None:
    fal = settle(tau)
    assert fal.config == config
    assert fal.saturated
    assert_within_limits(fal)
    x, y, n = body_load(fal)
    share = x / tau[0]
    assert 0.0 < share < 1.0
    assert y / tau[1] == pytest.approx(share, rel=1e-6)
    assert n == pytest.approx(tau[2], abs=1e-6)  # heading first: N kept in full
    # the share is the largest that fits (the search is good to 2^-10)
    assert _fits(_share_solution(config, tau, share * (1.0 - 1e-9)))
    assert not _fits(_share_solution(config, tau, share + 2.0e-3))


def test_unsaturated_demand_is_not_flagged() -> None:
    fal = settle((300.0, 100.0, 500.0))
    assert not fal.saturated


def test_tunnels_only_infeasible_split_is_flagged_saturated() -> None:
    # t1 = (N − 29·Y)/3 = −1183 kN, t2 = 1333 kN: both far beyond 296.4 kN
    fal = settle((0.0, 150.0, 800.0), ready=(False, False, True, True))
    assert fal.config == 8
    assert_within_limits(fal)
    assert fal.saturated


def test_tunnels_only_saturated_moment_keeps_its_sign() -> None:
    tau = (0.0, 150.0, 800.0)
    fal = settle(tau, ready=(False, False, True, True))
    _, _, n = body_load(fal)
    assert n * tau[2] > 0.0


# ------------------------------------------------------------------ TAL
@pytest.fixture(scope="module")
def vessel():
    return load_vessel("psv")


def _bollard_kn(thruster, rho: float, rpm: float | None = None, pitch: float | None = None):
    """ρ·K_T·n²·D⁴ of the vessel model at J = 0 (azimuth) or at the given pitch (tunnel)."""
    if thruster.kind == "azimuth":
        kt = float(np.interp(0.0, thruster.curve_x, thruster.curve_kt))
        n = rpm / 60.0
    else:
        kt = float(np.interp(pitch, thruster.curve_x, thruster.curve_kt))
        n = thruster.max_speed_rps
    return rho * kt * n * abs(n) * thruster.diameter_m**4 / 1000.0


@pytest.mark.parametrize("thrust_kn", [50.0, 100.0, 150.0, 222.0, 300.0, 400.0, 500.0, 554.0])
def test_tal_azimuth_rpm_gives_the_thrust_on_the_vessel_model(vessel, thrust_kn) -> None:
    rho = vessel.params.tables.rho_kg_m3
    fal = ForceAllocation()
    fal.az_thrust = [thrust_kn, thrust_kn]
    fal.angle = [math.radians(30.0), math.radians(-120.0)]
    sp = thrust_to_setpoints(fal, P)
    ps = vessel.params.thrusters[vessel.thrusters.index("az_ps")]
    sb = vessel.params.thrusters[vessel.thrusters.index("az_sb")]
    assert _bollard_kn(ps, rho, rpm=sp[0]) == pytest.approx(thrust_kn, rel=0.02)
    assert _bollard_kn(sb, rho, rpm=sp[2]) == pytest.approx(thrust_kn, rel=0.02)
    assert sp[1] == pytest.approx(30.0, abs=1e-9)
    assert sp[3] == pytest.approx(-120.0, abs=1e-9)


def test_tal_azimuth_ends(vessel) -> None:
    fal = ForceAllocation()
    fal.az_thrust = [0.0, 554.32]
    sp = thrust_to_setpoints(fal, P)
    assert sp[0] == 0.0
    ps = vessel.params.thrusters[vessel.thrusters.index("az_ps")]
    assert sp[2] == pytest.approx(ps.max_speed_rps * 60.0, rel=1e-6)  # full speed, 130 rpm


@pytest.mark.parametrize("thrust_kn", [-280.0, -150.0, -40.0, 0.0, 40.0, 150.0, 250.0, 296.0])
def test_tal_tunnel_pitch_gives_the_thrust_on_the_vessel_model(vessel, thrust_kn) -> None:
    rho = vessel.params.tables.rho_kg_m3
    fal = ForceAllocation()
    fal.bt_thrust = [thrust_kn, -0.5 * thrust_kn]
    sp = thrust_to_setpoints(fal, P)
    for k, name, target in ((0, "bt1", thrust_kn), (1, "bt2", -0.5 * thrust_kn)):
        t = vessel.params.thrusters[vessel.thrusters.index(name)]
        got = _bollard_kn(t, rho, pitch=sp[4 + k] / 100.0)
        assert got == pytest.approx(target, rel=0.02, abs=1e-3)
