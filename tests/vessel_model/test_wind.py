"""Wind: Blendermann's coefficients, beam-wind loads on the PSV, NORSOK gusts.

Independent answers: Blendermann's formula evaluated by hand at chosen angles with
the windage values read straight from ``psv.yaml`` (``yaml.safe_load``), the
dynamic-pressure hand computation ½ρV²C A, the NORSOK formula of the reference
evaluated by hand, and numerical integrals of the gust spectrum written here.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import yaml

from vessel_model import Environment, load_vessel
from vessel_model.directions import KNOT_M_S
from vessel_model.params import DATA_DIR
from vessel_model.wind import GustField, blendermann, norsok_spectrum, wind_load_kernel
from vessel_model.wind_params import Windage


@pytest.fixture(scope="module")
def windage_yaml() -> dict:
    """The ``windage`` mapping of psv.yaml, read without the package."""
    with open(DATA_DIR / "psv.yaml", encoding="utf-8") as fh:
        return yaml.safe_load(fh)["windage"]


@pytest.fixture(scope="module")
def p(windage_yaml) -> np.ndarray:
    return Windage(**windage_yaml).as_array()


@pytest.fixture(scope="module")
def vessel():
    return load_vessel("psv")


def _den(wy: dict, gamma: float, stern: bool) -> float:
    """Blendermann's den = 1 − ½δ(1 − CD_l/CD_t) sin²2γ with CD_l = CD_lAF·A_F/A_L."""
    cd_l_af = wy["cd_l_af_stern"] if stern else wy["cd_l_af_bow"]
    cd_l = cd_l_af * wy["frontal_area_m2"] / wy["lateral_area_m2"]
    return 1.0 - 0.5 * wy["delta"] * (1.0 - cd_l / wy["cd_t"]) * math.sin(2.0 * gamma) ** 2


def test_windage_yaml_values_are_the_reference_coefficients(windage_yaml) -> None:
    """psv.yaml holds the reference's OSV coefficients (CD_t 0.90, 0.55/0.80, δ 0.55, ρ 1.224)."""
    assert windage_yaml["cd_t"] == 0.90
    assert windage_yaml["cd_l_af_bow"] == 0.55
    assert windage_yaml["cd_l_af_stern"] == 0.80
    assert windage_yaml["delta"] == 0.55
    assert windage_yaml["rho_air_kg_m3"] == 1.224


def test_vessel_reads_the_same_windage(vessel, windage_yaml) -> None:
    """The loaded vessel's windage equals the yaml mapping."""
    assert vessel.params.windage == Windage(**windage_yaml)


def test_blendermann_wind_from_ahead(p, windage_yaml) -> None:
    """γ = 0: C_X = −CD_lAF(bow), C_Y = C_N = 0 (den = 1 since sin 0 = 0)."""
    cx, cy, cn = blendermann(0.0, p)
    assert cx == pytest.approx(-windage_yaml["cd_l_af_bow"], rel=1e-12)
    assert cy == 0.0
    assert cn == 0.0


def test_blendermann_wind_from_astern(p, windage_yaml) -> None:
    """γ = ±π: C_X = +CD_lAF(stern), C_Y ≈ 0."""
    for g in (math.pi, -math.pi):
        cx, cy, cn = blendermann(g, p)
        assert cx == pytest.approx(windage_yaml["cd_l_af_stern"], rel=1e-12)
        assert abs(cy) < 1e-12
        assert abs(cn) < 1e-12


def test_blendermann_beam(p, windage_yaml) -> None:
    """γ = ±π/2: den = 1, C_X ≈ 0, |C_Y| = CD_t, C_N = (s_L/L_oa)·C_Y, sign of γ."""
    ratio = windage_yaml["lateral_centroid_m"] / windage_yaml["length_overall_m"]
    for g, sign in ((math.pi / 2, 1.0), (-math.pi / 2, -1.0)):
        cx, cy, cn = blendermann(g, p)
        assert abs(cx) < 1e-12
        assert cy == pytest.approx(sign * windage_yaml["cd_t"], rel=1e-12)
        assert cn == pytest.approx(ratio * cy, rel=1e-12)


def test_blendermann_45_degrees_by_hand(p, windage_yaml) -> None:
    """γ = 45°: den = 1 − 0.275(1 − 0.1682/0.90) = 0.7764; C_X = −0.5009, C_Y = 0.8197."""
    g = math.pi / 4
    den = _den(windage_yaml, g, stern=False)
    assert den == pytest.approx(0.77641, abs=1e-5)  # the numbers in the docstring, by hand
    cx, cy, cn = blendermann(g, p)
    assert cx == pytest.approx(-0.55 * math.cos(g) / den, rel=1e-12)
    assert cy == pytest.approx(0.90 * math.sin(g) / den, rel=1e-12)
    assert cx == pytest.approx(-0.5009, abs=1e-4)
    assert cy == pytest.approx(0.8197, abs=1e-4)
    s_l, loa = windage_yaml["lateral_centroid_m"], windage_yaml["length_overall_m"]
    assert cn == pytest.approx((s_l / loa - 0.18 * (g - math.pi / 2)) * cy, rel=1e-12)


def test_blendermann_135_degrees_uses_stern_coefficient(p, windage_yaml) -> None:
    """γ = 135° (wind from the quarter): CD_lAF(stern) = 0.80 in C_X and in den; den = 0.7998."""
    g = 0.75 * math.pi
    den = _den(windage_yaml, g, stern=True)
    assert den == pytest.approx(0.79977, abs=1e-5)
    cx, cy, _ = blendermann(g, p)
    assert cx == pytest.approx(-0.80 * math.cos(g) / den, rel=1e-12)
    assert cx == pytest.approx(0.7073, abs=1e-4)
    assert cy == pytest.approx(0.90 * math.sin(g) / den, rel=1e-12)


@pytest.mark.parametrize("deg", [10.0, 30.0, 60.0, 89.0, 100.0, 150.0, 179.0])
def test_blendermann_symmetry(p, deg: float) -> None:
    """Port-starboard symmetry: C_X even, C_Y and C_N odd in γ."""
    g = math.radians(deg)
    cx_p, cy_p, cn_p = blendermann(g, p)
    cx_m, cy_m, cn_m = blendermann(-g, p)
    assert cx_m == pytest.approx(cx_p, rel=1e-12)
    assert cy_m == pytest.approx(-cy_p, rel=1e-12)
    assert cn_m == pytest.approx(-cn_p, rel=1e-12)
    assert cy_p > 0.0


def _beam_load(wy: dict, speed_kn: float) -> float:
    """½ρ_air V² CD_t A_L, the beam-wind side force magnitude (N)."""
    v = speed_kn * 1852.0 / 3600.0
    return 0.5 * wy["rho_air_kg_m3"] * v**2 * wy["cd_t"] * wy["lateral_area_m2"]


def test_beam_wind_from_starboard_on_psv(vessel, windage_yaml) -> None:
    """20 kn from 090° on heading 000°: Y = −½ρV²CD_t A_L ≈ −49.6 kN, N = Y·s_L, X ≈ 0."""
    env = Environment.from_dict({"wind": {"speed_kn": 20.0, "from_deg": 90.0}})
    f = vessel.mean_environment_loads(env, 0.0)
    expected = -_beam_load(windage_yaml, 20.0)
    assert expected == pytest.approx(-49.57e3, abs=50.0)  # the hand number, about 50 kN
    assert f[1] == pytest.approx(expected, rel=1e-9)
    assert f[2] == pytest.approx(expected * windage_yaml["lateral_centroid_m"], rel=1e-9)
    assert abs(f[0]) < 1e-6 * abs(expected)


def test_beam_wind_from_port_on_east_heading(vessel, windage_yaml) -> None:
    """20 kn from 000° on heading 090°: wind on the port beam, Y = +½ρV²CD_t A_L."""
    env = Environment.from_dict({"wind": {"speed_kn": 20.0, "from_deg": 0.0}})
    f = vessel.mean_environment_loads(env, math.radians(90.0))
    assert f[1] == pytest.approx(_beam_load(windage_yaml, 20.0), rel=1e-9)
    assert f[2] == pytest.approx(f[1] * windage_yaml["lateral_centroid_m"], rel=1e-9)


def test_head_wind_on_psv(vessel, windage_yaml) -> None:
    """20 kn from dead ahead: X = −½ρV² CD_lAF(bow) A_F ≈ −9.27 kN, no side force."""
    env = Environment.from_dict({"wind": {"speed_kn": 20.0, "from_deg": 45.0}})
    f = vessel.mean_environment_loads(env, math.radians(45.0))
    v = 20.0 * 1852.0 / 3600.0
    expected = -0.5 * windage_yaml["rho_air_kg_m3"] * v**2 * 0.55 * windage_yaml["frontal_area_m2"]
    assert f[0] == pytest.approx(expected, rel=1e-9)
    assert f[0] == pytest.approx(-9.27e3, abs=10.0)
    assert abs(f[1]) < 1e-6 * abs(expected)


def test_wind_kernel_relative_velocity(p, windage_yaml) -> None:
    """A hull moving at 10 kn to port in still air feels a 10 kn wind on its port beam."""
    out = np.zeros(3)
    speed, gamma = wind_load_kernel(0.0, -10.0 * KNOT_M_S, 0.3, 0.0, 0.0, p, out)
    assert speed == pytest.approx(10.0 * KNOT_M_S, rel=1e-12)
    assert gamma == pytest.approx(math.pi / 2, rel=1e-12)  # from port: +π/2
    assert out[1] == pytest.approx(_beam_load(windage_yaml, 10.0), rel=1e-9)


def test_wind_kernel_cancels_when_moving_with_the_air(p) -> None:
    """A hull drifting with the wind (same velocity as the air) feels no wind load."""
    out = np.ones(3)
    psi = math.radians(30.0)
    wn, we = 3.0, -4.0  # air velocity, NED
    u = math.cos(psi) * wn + math.sin(psi) * we
    v = -math.sin(psi) * wn + math.cos(psi) * we
    speed, _ = wind_load_kernel(u, v, psi, wn, we, p, out)
    assert speed == pytest.approx(0.0, abs=1e-12)
    assert np.allclose(out, 0.0, atol=1e-9)


# ------------------------------------------------------------------- gusts
@pytest.mark.parametrize(
    ("f_hz", "u10", "z"), [(0.01, 10.0, 10.0), (0.1, 20.0, 10.0), (0.002, 15.0, 30.0)]
)
def test_norsok_spectrum_by_hand(f_hz: float, u10: float, z: float) -> None:
    """S(f) = 320 (U/10)² (z/10)^0.45 / (1 + x^n)^(5/(3n)), x = 172 f (z/10)^(2/3) (U/10)^−0.75."""
    n = 0.468
    x = 172.0 * f_hz * (z / 10.0) ** (2.0 / 3.0) * (u10 / 10.0) ** -0.75
    expected = 320.0 * (u10 / 10.0) ** 2 * (z / 10.0) ** 0.45 / (1.0 + x**n) ** (5.0 / (3.0 * n))
    assert float(norsok_spectrum(np.array([f_hz]), u10, z)[0]) == pytest.approx(expected, rel=1e-12)


def test_norsok_spectrum_numbers() -> None:
    """U10 10 m/s, z 10 m, f 0.01 Hz: x = 1.72, x^n = 1.2889, 2.2889^3.5613 = 19.09, S = 16.77."""
    assert float(norsok_spectrum(np.array([0.01]), 10.0)[0]) == pytest.approx(16.77, abs=0.01)
    # low-frequency limit (x^n → 0 slowly, n = 0.468): S → 320 (U/10)² (z/10)^0.45
    assert float(norsok_spectrum(np.array([1e-20]), 20.0)[0]) == pytest.approx(1280.0, rel=1e-6)


def _band_variance(u10: float, f_lo: float = 1.0 / 1800.0, f_hi: float = 0.5) -> float:
    """∫S df over the gust band, on a fine log grid written here."""
    f = np.geomspace(f_lo, f_hi, 40_001)
    n = 0.468
    x = 172.0 * f * (u10 / 10.0) ** -0.75
    s = 320.0 * (u10 / 10.0) ** 2 / (1.0 + x**n) ** (5.0 / (3.0 * n))
    return float(np.trapezoid(s, f))


@pytest.mark.parametrize(("u10", "seed"), [(10.3, 0), (10.3, 1), (20.0, 2), (5.0, 3)])
def test_gust_field_variance_matches_spectrum(u10: float, seed: int) -> None:
    """Σ amp²/2 of 40 components ≈ ∫S df over 1/1800..0.5 Hz within 3 %."""
    g = GustField(u10, 40, np.random.default_rng(seed))
    assert np.sum(g.amp**2) / 2.0 == pytest.approx(_band_variance(u10), rel=0.03)


def test_gust_time_series_std() -> None:
    """Gust speed sampled at 2e5 random times over 2e6 s: std ≈ √(Σa²/2) ≈ √∫S df, mean ≈ 0."""
    u10 = 20.0 * KNOT_M_S
    g = GustField(u10, 40, np.random.default_rng(4))
    times = np.random.default_rng(9).uniform(0.0, 2e6, 200_000)
    series = np.array([g.speed_m_s(float(t)) for t in times])
    sigma_sum = math.sqrt(np.sum(g.amp**2) / 2.0)
    assert series.std() == pytest.approx(sigma_sum, rel=0.02)
    assert series.std() == pytest.approx(math.sqrt(_band_variance(u10)), rel=0.04)
    assert abs(series.mean()) < 0.02 * sigma_sum
