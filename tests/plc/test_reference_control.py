"""Controller parts of the reference regulator (plc/reference/control.py).

Independent answers: hand-evaluated table look-ups; the closed-form response of a
critically damped second-order filter (with its speed limit) for the reference
filter; hand sums for the moving average; and the vessel model's Blendermann wind
load (vessel_model.wind.wind_load_kernel with psv.yaml's windage, vessel at rest)
for the wind feed-forward.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from plc.reference import load_parameters
from plc.reference.control import (
    MovingAverage,
    ReferenceFilter,
    interp,
    limit,
    wind_feedforward,
)
from vessel_model import load_vessel
from vessel_model.wind import wind_load_kernel

P = load_parameters()


# --------------------------------------------------------- interp, limit
@pytest.mark.parametrize(
    ("x", "y"),
    [(-5.0, 0.0), (0.0, 0.0), (5.0, 50.0), (10.0, 100.0), (15.0, 250.0), (20.0, 400.0),
     (27.0, 400.0), (12.5, 175.0)],
)  # fmt: skip
def test_interp_hand_cases(x, y) -> None:
    assert interp(x, (0.0, 10.0, 20.0), (0.0, 100.0, 400.0)) == pytest.approx(y, abs=1e-12)


def test_interp_decreasing_values() -> None:
    xs, ys = (-1.0, 0.0, 1.0), (3.0, 1.0, -5.0)
    assert interp(-0.5, xs, ys) == pytest.approx(2.0)
    assert interp(0.25, xs, ys) == pytest.approx(-0.5)
    assert interp(9.0, xs, ys) == -5.0


@pytest.mark.parametrize(
    ("lo", "x", "hi", "out"),
    [(-1.0, 5.0, 2.0, 2.0), (-1.0, -3.0, 2.0, -1.0), (-1.0, 0.5, 2.0, 0.5), (0.0, 0.0, 0.0, 0.0)],
)
def test_limit(lo, x, hi, out) -> None:
    assert limit(lo, x, hi) == out


# ------------------------------------------------------ reference filter
def _time_to_one_metre(e0: float, v: float, w: float) -> float:
    """Root of (e0 + v·t)·e^{−wt} = 1 by bisection (the linear critically damped phase)."""
    lo, hi = 0.0, 50.0 / w
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if (e0 + v * mid) * math.exp(-w * mid) > 1.0:
            lo = mid
        else:
            hi = mid
    return lo


def test_reference_step_100_m_timing_speed_and_overshoot() -> None:
    rf = ReferenceFilter()
    rf.reset(0.0, 0.0, 0.0)
    dt = P.cycle_s
    vmax = P.ref_max_speed_m_s
    w = 2.0 * math.pi / P.ref_period_s
    north = [0.0]
    t99 = None
    for k in range(1, round(900.0 / dt)):
        rf.update(100.0, 0.0, 0.0, P)
        north.append(rf.pos[0])
        assert abs(rf.vel[0]) <= vmax + 1e-12
        assert abs(north[-1] - north[-2]) <= vmax * dt + 1e-12
        if t99 is None and rf.pos[0] >= 99.0:
            t99 = k * dt
    # closed form: at the speed limit until w²·e = 2w·vmax, i.e. e0 = 2·vmax/w (5.73 m left);
    # then critically damped from (e0, −vmax): e(t) = (e0 + vmax·t)·e^{−wt}, never past zero
    e0 = 2.0 * vmax / w
    expected = (100.0 - e0) / vmax + _time_to_one_metre(e0, vmax, w)
    assert t99 == pytest.approx(expected, abs=1.0)
    assert t99 < 6.0 * P.ref_period_s  # a few natural periods (here 5.6)
    assert max(north) <= 100.0 + 1.0  # no overshoot beyond 1 %
    assert north[-1] == pytest.approx(100.0, abs=1e-3)
    assert rf.pos[1] == 0.0 and rf.pos[2] == 0.0


def test_reference_small_step_follows_the_critically_damped_closed_form() -> None:
    rf = ReferenceFilter()
    rf.reset(0.0, 0.0, 0.0)
    w = 2.0 * math.pi / P.ref_period_s
    step = 2.0  # m: below 2·vmax/w, so the speed limit never acts
    for k in range(1, round(200.0 / P.cycle_s)):
        rf.update(0.0, step, 0.0, P)
        t = k * P.cycle_s
        expected = step * (1.0 - (1.0 + w * t) * math.exp(-w * t))
        assert rf.pos[1] == pytest.approx(expected, abs=0.01 * step)


def test_reference_heading_step_across_north_goes_the_short_way() -> None:
    rf = ReferenceFilter()
    rf.reset(0.0, 0.0, math.radians(359.0))
    w = 2.0 * math.pi / P.ref_period_s
    rate_max = math.radians(P.ref_max_yaw_rate_deg_s)
    prev = -1.0  # 359° seen from north
    for k in range(1, round(300.0 / P.cycle_s)):
        rf.update(0.0, 0.0, math.radians(1.0), P)
        deg = (math.degrees(rf.pos[2]) + 180.0) % 360.0 - 180.0
        assert -1.0 - 1e-9 <= deg <= 1.0 + 0.02  # never the long way round through 180°
        assert deg >= prev - 1e-12  # turning one way only (to starboard)
        assert abs(rf.vel[2]) <= rate_max + 1e-12
        t = k * P.cycle_s
        expected = 1.0 - 2.0 * (1.0 + w * t) * math.exp(-w * t)  # 2° critically damped
        assert deg == pytest.approx(expected, abs=0.02)
        prev = deg
    assert prev == pytest.approx(1.0, abs=1e-4)


# -------------------------------------------------------- moving average
PER_BIN = round(P.average_bin_s / P.cycle_s)
N_BINS = round(P.average_window_s / P.average_bin_s)


def test_moving_average_constant_sample_ramps_as_k_over_n() -> None:
    c = (96.0, -48.0, 2400.0)  # inside the limits
    avg = MovingAverage()
    for k in range(1, N_BINS + 30):
        for j in range(PER_BIN):
            before = list(avg.out)
            avg.update(c, P)
            if j < PER_BIN - 1:
                assert avg.out == before  # updated only when a bin completes
        expected = [ci * min(k, N_BINS) / N_BINS for ci in c]
        np.testing.assert_allclose(avg.out, expected, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(avg.out, c, rtol=1e-12)


def test_moving_average_window_slides() -> None:
    c1, c2 = (100.0, 20.0, -3000.0), (-60.0, 40.0, 1000.0)
    avg = MovingAverage()
    for _ in range(N_BINS * PER_BIN):
        avg.update(c1, P)
    for j in range(1, 100):
        for _ in range(PER_BIN):
            avg.update(c2, P)
        expected = [(a * (N_BINS - j) + b * j) / N_BINS for a, b in zip(c1, c2, strict=True)]
        np.testing.assert_allclose(avg.out, expected, rtol=1e-9, atol=1e-9)


def test_moving_average_bin_is_the_mean_of_its_samples() -> None:
    avg = MovingAverage()
    for j in range(PER_BIN):
        avg.update((float(j), 0.0, 0.0), P)
    mean = (PER_BIN - 1) / 2.0  # mean of 0, 1, …, 19
    assert avg.out[0] == pytest.approx(mean / N_BINS, rel=1e-12)


def test_moving_average_clamps_at_average_limit() -> None:
    c = (5000.0, -5000.0, 1.0e6)
    avg = MovingAverage()
    for k in range(1, N_BINS + 5):
        for _ in range(PER_BIN):
            avg.update(c, P)
        for i in range(3):
            free = c[i] * min(k, N_BINS) / N_BINS
            lim = P.average_limit[i]
            assert avg.out[i] == pytest.approx(max(-lim, min(free, lim)), rel=1e-12)
    assert avg.out == [1100.0, -1150.0, 60000.0]


# ------------------------------------------------------ wind feed-forward
@pytest.fixture(scope="module")
def windage() -> np.ndarray:
    return load_vessel("psv").params.windage.as_array()


def _model_load_kn(from_rel_deg: float, speed: float, windage) -> np.ndarray:
    """Blendermann load (kN, kN, kN·m) on the vessel at rest, heading north."""
    b = math.radians(from_rel_deg)
    out = np.zeros(3)
    # wind coming from b relative to the bow blows toward b + 180°
    wind_load_kernel(0.0, 0.0, 0.0, -speed * math.cos(b), -speed * math.sin(b), windage, out)
    return out / 1000.0


def _ff(from_rel_deg: float, speed: float) -> np.ndarray:
    b = math.radians(from_rel_deg)
    return np.array(wind_feedforward(speed * math.cos(b), speed * math.sin(b), P))


def _peaks(windage, speed: float) -> np.ndarray:
    return np.max(np.abs([_model_load_kn(a, speed, windage) for a in range(0, 360, 5)]), axis=0)


@pytest.mark.parametrize("from_deg", [*range(0, 181, 15), *range(195, 360, 15)])
def test_wind_feedforward_is_minus_blendermann_at_table_angles(windage, from_deg) -> None:
    speed = 15.0
    peaks = _peaks(windage, speed)
    for i in range(3):
        assert _ff(from_deg, speed)[i] == pytest.approx(
            -_model_load_kn(from_deg, speed, windage)[i], rel=0.01, abs=0.005 * peaks[i]
        )


@pytest.mark.parametrize(
    "from_deg", [7.5, 22.5, 37.0, 52.5, 82.0, 100.0, 127.5, 142.0, 172.5, 250.0]
)
def test_wind_feedforward_between_table_angles(windage, from_deg) -> None:
    speed = 10.3
    peaks = _peaks(windage, speed)
    ff = _ff(from_deg, speed)
    model = -_model_load_kn(from_deg, speed, windage)
    for i in range(3):
        assert ff[i] == pytest.approx(model[i], abs=0.05 * peaks[i])


def test_wind_feedforward_signs_from_starboard_and_port() -> None:
    sb = _ff(90.0, 12.0)
    port = _ff(270.0, 12.0)
    assert sb[1] > 0.0  # wind from starboard pushes to port: FF pushes to starboard
    assert port[1] < 0.0
    assert port[1] == pytest.approx(-sb[1])
    assert port[2] == pytest.approx(-sb[2])
    assert _ff(0.0, 12.0)[0] > 0.0  # head wind pushes astern: FF pushes ahead
    assert _ff(180.0, 12.0)[0] < 0.0


def test_wind_feedforward_quadratic_in_speed_and_zero_in_calm() -> None:
    assert wind_feedforward(0.0, 0.0, P) == (0.0, 0.0, 0.0)
    np.testing.assert_allclose(_ff(60.0, 20.0), 4.0 * _ff(60.0, 10.0), rtol=1e-12)
    # beam wind: Y = ½ρV²·C_D,t·A_L = ½·1.224·10²·0.90·850 N = 46.8 kN
    assert _ff(90.0, 10.0)[1] == pytest.approx(0.5 * 1.224 * 100.0 * 0.90 * 850.0 / 1000.0)
