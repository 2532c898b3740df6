"""Waves: JONSWAP, mean and slow drift (Newman), first-order motion, directions, seeding.

Independent answers used here: the check values of the hydrodynamic data's README
(704 kN beam-sea sway drift, −33 kN head-sea surge drift), the Pierson–Moskowitz
closed form (JONSWAP with γ = 1), DNV's normalising factor A_γ = 1 − 0.287 ln γ,
numerical integrals written in the tests, an explicit O(N²) double sum for the slow
drift, and the Rayleigh property of a Gaussian narrow-band response.
"""

from __future__ import annotations

import itertools
import json
import math
from dataclasses import replace

import numpy as np
import pytest

from vessel_model import Environment, load_vessel
from vessel_model.hydro import load_hydro
from vessel_model.params import DATA_DIR
from vessel_model.waves import WaveField, dnv_gamma, jonswap, mean_drift_force

HYDRO_PATH = DATA_DIR / "psv_shipx_hydro.json"
HS, TP, GAMMA = 6.2, 10.4, 3.3
BEAM_SWAY_DRIFT_N = 704e3  # data README check value
HEAD_SURGE_DRIFT_N = -33e3  # data README check value
SURGE, SWAY, YAW = 0, 1, 2


@pytest.fixture(scope="module")
def tables():
    return load_hydro(HYDRO_PATH)


@pytest.fixture(scope="module")
def raw():
    """The hydrodynamic tables as plain JSON, for answers computed without the package."""
    return json.loads(HYDRO_PATH.read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def vessel():
    return load_vessel("psv")


def _waves_env(from_deg: float, **extra) -> Environment:
    waves = {"hs_m": HS, "tp_s": TP, "from_deg": from_deg, "gamma": GAMMA, **extra}
    return Environment.from_dict({"waves": waves, "seed": 1})


def _pm(omega: np.ndarray, hs: float, tp: float) -> np.ndarray:
    """Pierson–Moskowitz in closed form: S = 5/16 Hs² ωp⁴ ω⁻⁵ exp(−5/4 (ωp/ω)⁴)."""
    wp = 2.0 * math.pi / tp
    return 5.0 / 16.0 * hs**2 * wp**4 * omega**-5 * np.exp(-1.25 * (wp / omega) ** 4)


def _my_jonswap(omega: np.ndarray, hs: float, tp: float, gamma: float) -> np.ndarray:
    """A second JONSWAP: the formula of the reference, normalised on its own wide grid."""
    wp = 2.0 * math.pi / tp

    def shape(w):
        sigma = np.where(w <= wp, 0.07, 0.09)
        r = np.exp(-((w - wp) ** 2) / (2.0 * sigma**2 * wp**2))
        return w**-5 * np.exp(-1.25 * (wp / w) ** 4) * gamma**r

    grid = np.linspace(0.2 * wp, 60.0 * wp, 200_001)
    return shape(omega) * (hs**2 / 16.0) / np.trapezoid(shape(grid), grid)


# ------------------------------------------------------------------ spectrum
@pytest.mark.parametrize(
    ("hs", "tp", "gamma"), [(6.2, 10.4, 3.3), (2.0, 7.0, 1.0), (4.0, 9.0, 5.0)]
)
def test_jonswap_m0_is_hs_squared_over_16(hs: float, tp: float, gamma: float) -> None:
    """m0 = ∫S dω by a fine trapezoid over 0.01..40 rad/s equals Hs²/16."""
    w = np.linspace(0.01, 40.0, 400_001)
    m0 = np.trapezoid(jonswap(w, hs, tp, gamma), w)
    assert m0 == pytest.approx(hs**2 / 16.0, rel=2e-4)


@pytest.mark.parametrize(("tp", "gamma"), [(10.4, 3.3), (6.0, 1.0), (14.0, 7.0)])
def test_jonswap_peak_at_two_pi_over_tp(tp: float, gamma: float) -> None:
    """The maximum of S on a fine grid sits at ω_p = 2π/Tp (to the grid step)."""
    w = np.linspace(0.05, 4.0, 400_001)
    step = w[1] - w[0]
    w_peak = w[np.argmax(jonswap(w, 3.0, tp, gamma))]
    assert abs(w_peak - 2.0 * math.pi / tp) <= 2.0 * step


def test_jonswap_gamma_one_is_pierson_moskowitz() -> None:
    """With γ = 1 the spectrum is the Pierson–Moskowitz closed form (normalisation exact)."""
    w = np.linspace(0.2, 3.0, 500)
    assert np.allclose(jonswap(w, HS, TP, 1.0), _pm(w, HS, TP), rtol=1e-4, atol=0.0)


@pytest.mark.parametrize("gamma", [2.0, 3.3, 5.0])
def test_jonswap_against_dnv_normalising_factor(gamma: float) -> None:
    """DNV-RP-C205: S_J ≈ (1 − 0.287 ln γ) S_PM γ^r, an accurate fit (within 1 %)."""
    w = np.linspace(0.25, 3.0, 600)
    wp = 2.0 * math.pi / TP
    sigma = np.where(w <= wp, 0.07, 0.09)
    r = np.exp(-((w - wp) ** 2) / (2.0 * sigma**2 * wp**2))
    expected = (1.0 - 0.287 * math.log(gamma)) * _pm(w, HS, TP) * gamma**r
    assert np.allclose(jonswap(w, HS, TP, gamma), expected, rtol=1e-2, atol=0.0)


@pytest.mark.parametrize(
    ("hs", "tp", "expected"),
    [
        (4.0, 6.0, 5.0),  # k = 3.0 ≤ 3.6
        (1.0, 3.6, 5.0),  # k = 3.6 exactly: still the first branch
        (4.0, 8.0, math.exp(5.75 - 1.15 * 4.0)),  # k = 4.0: 3.158
        (6.2, 10.4, math.exp(5.75 - 1.15 * 10.4 / math.sqrt(6.2))),  # paper case: 2.577
        (1.0, 4.5, math.exp(5.75 - 1.15 * 4.5)),  # k = 4.5: 1.677
        (1.0, 5.0, 1.0),  # k = 5: exp(0) = 1 either way
        (1.0, 6.0, 1.0),  # k = 6 > 5
        (2.0, 12.0, 1.0),  # k = 8.49
    ],
)
def test_dnv_gamma_rule(hs: float, tp: float, expected: float) -> None:
    """DNV's rule with k = Tp/√Hs, branch by branch, evaluated by hand."""
    assert dnv_gamma(hs, tp) == pytest.approx(expected, rel=1e-12)


def test_dnv_gamma_hand_numbers() -> None:
    """Two numbers of the middle branch written out: k = 4 → 3.158, paper case → 2.577."""
    assert dnv_gamma(4.0, 8.0) == pytest.approx(3.158, abs=1e-3)
    assert dnv_gamma(6.2, 10.4) == pytest.approx(2.577, abs=1e-3)


# ---------------------------------------------------------------- mean drift
def test_mean_drift_readme_check_beam_sea(tables) -> None:
    """Beam sea (β = 90°, from port): mean sway drift ≈ +704 kN (data README), within 3 %."""
    f = mean_drift_force(tables, HS, TP, GAMMA, math.pi / 2)
    assert f[SWAY] == pytest.approx(BEAM_SWAY_DRIFT_N, rel=0.03)


def test_mean_drift_readme_check_head_sea(tables) -> None:
    """Head sea (β = 180°): mean surge drift ≈ −33 kN (data README), within 3 %; no sway."""
    f = mean_drift_force(tables, HS, TP, GAMMA, math.pi)
    assert f[SURGE] == pytest.approx(HEAD_SURGE_DRIFT_N, rel=0.03)
    assert abs(f[SWAY]) < 1e3


def test_mean_drift_against_integral_of_raw_json(tables, raw) -> None:
    """F̄ = 2∫S D dω computed here from the raw JSON column with a separate JONSWAP."""
    freqs = np.asarray(raw["freqs_rad_s"])
    heads = np.asarray(raw["headings_rad"])
    w = np.linspace(freqs[0], freqs[-1], 20_001)
    s = _my_jonswap(w, HS, TP, GAMMA)
    for beta_deg, dof in ((90.0, "sway"), (180.0, "surge"), (270.0, "sway"), (40.0, "surge")):
        col = int(np.argmin(np.abs(heads - math.radians(beta_deg))))
        d = np.asarray(raw["drift_qtf"][dof])[:, col]
        expected = 2.0 * np.trapezoid(s * np.interp(w, freqs, d), w)
        got = mean_drift_force(tables, HS, TP, GAMMA, math.radians(beta_deg))
        assert got[("surge", "sway").index(dof)] == pytest.approx(expected, rel=2e-3)


def test_mean_drift_between_table_headings_is_linear(tables) -> None:
    """At β = 95°, halfway between the 90° and 100° rows, the load is the mean of both."""
    half = 0.5 * (
        mean_drift_force(tables, HS, TP, GAMMA, math.radians(90.0))
        + mean_drift_force(tables, HS, TP, GAMMA, math.radians(100.0))
    )
    got = mean_drift_force(tables, HS, TP, GAMMA, math.radians(95.0))
    assert np.allclose(got, half, rtol=1e-9, atol=1e-6)


def test_vessel_mean_loads_sea_from_starboard(vessel) -> None:
    """Sea from 090° true, heading 000°: waves travel to port, sway ≈ −704 kN."""
    f = vessel.mean_environment_loads(_waves_env(90.0), 0.0)
    assert f[SWAY] == pytest.approx(-BEAM_SWAY_DRIFT_N, rel=0.03)
    assert f[SWAY] < 0.0


def test_vessel_mean_loads_sea_from_port(vessel) -> None:
    """Sea from 270° true on heading 000°, or from 000° on heading 090°: sway ≈ +704 kN."""
    for from_deg, heading_deg in ((270.0, 0.0), (0.0, 90.0)):
        f = vessel.mean_environment_loads(_waves_env(from_deg), math.radians(heading_deg))
        assert f[SWAY] == pytest.approx(BEAM_SWAY_DRIFT_N, rel=0.03)


def test_vessel_mean_loads_head_sea(vessel) -> None:
    """Sea from 090° on heading 090° is a head sea: surge ≈ −33 kN, no sway."""
    f = vessel.mean_environment_loads(_waves_env(90.0), math.radians(90.0))
    assert f[SURGE] == pytest.approx(HEAD_SURGE_DRIFT_N, rel=0.03)
    assert abs(f[SWAY]) < 1e3


def test_vessel_mean_loads_default_gamma_follows_dnv(vessel, tables) -> None:
    """Without γ in the scenario, the mean drift equals the one at DNV's γ (2.577 here)."""
    env = Environment.from_dict({"waves": {"hs_m": HS, "tp_s": TP, "from_deg": 270.0}})
    got = vessel.mean_environment_loads(env, 0.0)
    gamma_dnv = math.exp(5.75 - 1.15 * TP / math.sqrt(HS))  # k = 4.18: middle branch
    expected = mean_drift_force(tables, HS, TP, gamma_dnv, math.pi / 2)
    assert got[SWAY] == pytest.approx(expected[SWAY], rel=1e-9)
    assert got[SWAY] != pytest.approx(
        mean_drift_force(tables, HS, TP, 5.0, math.pi / 2)[SWAY], rel=1e-3
    )


# ------------------------------------------------------------ wave field
def _field(tables, seed: int = 3, n: int = 200, from_deg: float = 90.0) -> WaveField:
    return WaveField(tables, HS, TP, GAMMA, math.radians(from_deg), n, np.random.default_rng(seed))


def _record(field: WaveField, times: np.ndarray, eta=(0.0, 0.0, 0.0)):
    eta = np.asarray(eta, float)
    motion = np.empty((times.size, 3))
    drift = np.empty((times.size, 3))
    m, d = np.zeros(3), np.zeros(3)
    for i, t in enumerate(times):
        field.evaluate(float(t), eta, m, d)
        motion[i] = m
        drift[i] = d
    return motion, drift


def test_component_amplitudes_carry_the_variance(tables) -> None:
    """Σ a²/2 ≈ Hs²/16 (the band keeps all but a sliver of the spectrum): within 2 %."""
    f = _field(tables)
    assert np.sum(f.amp**2) / 2.0 == pytest.approx(HS**2 / 16.0, rel=0.02)


@pytest.fixture(scope="module")
def beam_record(tables):
    """200 components, sea from 090° on heading 000° (β = 270°), 1e5 random times in 1e6 s."""
    field = _field(tables)
    times = np.random.default_rng(5).uniform(0.0, 1e6, 100_000)
    motion, drift = _record(field, times)
    return field, motion, drift


def test_drift_time_average_equals_sum_of_a2_d(beam_record, raw) -> None:
    """Time-mean slow drift → Σ a_i² D(ω_i, β) with D interpolated here from the raw JSON."""
    field, _, drift = beam_record
    freqs = np.asarray(raw["freqs_rad_s"])
    d_sway = np.interp(field.omega, freqs, np.asarray(raw["drift_qtf"]["sway"])[:, 27])
    d_surge = np.interp(field.omega, freqs, np.asarray(raw["drift_qtf"]["surge"])[:, 27])
    expected_sway = np.sum(field.amp**2 * d_sway)
    expected_surge = np.sum(field.amp**2 * d_surge)
    # sampling error: std ≈ mean, 1e5 samples → ≈ 0.3 %
    assert drift[:, SWAY].mean() == pytest.approx(expected_sway, rel=0.015)
    assert drift[:, SURGE].mean() == pytest.approx(expected_surge, rel=0.03)


def test_drift_time_average_close_to_spectral_mean(beam_record, tables) -> None:
    """The realisation's mean drift is within 3 % of 2∫S D dω (and of −704 kN)."""
    _, _, drift = beam_record
    spectral = mean_drift_force(tables, HS, TP, GAMMA, 1.5 * math.pi)
    assert drift[:, SWAY].mean() == pytest.approx(spectral[SWAY], rel=0.03)
    assert drift[:, SWAY].mean() == pytest.approx(-BEAM_SWAY_DRIFT_N, rel=0.04)


def _double_sum_drift(field: WaveField, t: float, eta, d: np.ndarray) -> float:
    """Σ_i Σ_j a_i a_j ½(D_i + D_j) cos(θ_i − θ_j), the O(N²) Newman slow drift."""
    theta = field.omega * t + field.phase  # phases at the earth-fixed datum
    a = field.amp
    q = 0.5 * (d[:, None] + d[None, :])
    return float(np.sum(a[:, None] * a[None, :] * q * np.cos(theta[:, None] - theta[None, :])))


@pytest.mark.parametrize(
    ("heading_deg", "eta_ne"),
    [(0.0, (0.0, 0.0)), (0.0, (120.0, -45.0)), (5.0, (-30.0, 260.0)), (-93.0, (15.0, 7.0))],
)
def test_newman_factorisation_equals_double_sum(tables, heading_deg, eta_ne) -> None:
    """O(N) evaluate equals the explicit O(N²) double sum (QTF rows interpolated linearly in β)."""
    field = _field(tables, seed=7)
    psi = math.radians(heading_deg)
    eta = np.array([eta_ne[0], eta_ne[1], psi])
    beta = (field.travel_rad - psi) % (2.0 * math.pi)
    pos = beta / math.radians(10.0)
    j = math.floor(pos)
    w = pos - j
    for t in (0.0, 37.3, 1234.5, 98765.4):
        m, drift = np.zeros(3), np.zeros(3)
        field.evaluate(t, eta, m, drift)
        for dof in (SURGE, SWAY):
            d = (1.0 - w) * field.qtf[j, dof] + w * field.qtf[j + 1, dof]
            expected = _double_sum_drift(field, t, eta, d)
            scale = float(np.sum(field.amp**2 * np.abs(d)))
            assert drift[dof] == pytest.approx(expected, rel=1e-9, abs=1e-9 * scale)


def test_sway_motion_std_matches_rao_spectrum(beam_record, tables, raw) -> None:
    """σ_sway of the record ≈ √Σ a_i²|H_i|²/2 ≈ √∫S|RAO|²dω from the raw tables (2 %)."""
    field, motion, _ = beam_record
    freqs = np.asarray(raw["freqs_rad_s"])
    rao_amp = np.asarray(raw["motion_rao"]["sway"]["amp"])[:, 27]
    spectral_sum = math.sqrt(np.sum(field.amp**2 * np.interp(field.omega, freqs, rao_amp) ** 2) / 2)
    w = np.linspace(freqs[0], freqs[-1], 20_001)
    integral = math.sqrt(
        np.trapezoid(_my_jonswap(w, HS, TP, GAMMA) * np.interp(w, freqs, rao_amp) ** 2, w)
    )
    assert spectral_sum == pytest.approx(integral, rel=0.02)
    assert motion[:, SWAY].std() == pytest.approx(integral, rel=0.02)
    assert abs(motion[:, SWAY].mean()) < 0.02 * integral


def test_surge_and_yaw_small_in_beam_sea(beam_record) -> None:
    """In a beam sea the surge motion is under 5 % of the sway motion (RAO ≈ 0 vs ≈ 1)."""
    _, motion, _ = beam_record
    assert motion[:, SURGE].std() < 0.05 * motion[:, SWAY].std()
    assert motion[:, YAW].std() < math.radians(1.0)


def test_sway_significant_amplitude_is_two_sigma(tables, raw) -> None:
    """Rayleigh crests: the mean of the highest third of the sway crests ≈ 2σ (within 5 %)."""
    field = _field(tables, seed=11)
    times = np.arange(0.0, 20_000.0, 0.25)
    motion, _ = _record(field, times)
    y = motion[:, SWAY]
    freqs = np.asarray(raw["freqs_rad_s"])
    rao_amp = np.asarray(raw["motion_rao"]["sway"]["amp"])[:, 27]
    w = np.linspace(freqs[0], freqs[-1], 20_001)
    sigma = math.sqrt(
        np.trapezoid(_my_jonswap(w, HS, TP, GAMMA) * np.interp(w, freqs, rao_amp) ** 2, w)
    )
    up = np.flatnonzero((y[:-1] < 0.0) & (y[1:] >= 0.0))
    crests = np.sort([y[a:b].max() for a, b in itertools.pairwise(up)])
    assert len(crests) > 1000
    top_third = crests[-len(crests) // 3 :].mean()
    assert top_third == pytest.approx(2.0 * sigma, rel=0.05)


def test_sea_does_not_depend_on_the_vessel_position(tables) -> None:
    """Zero-speed tables: phases are at the datum, so motion and drift ignore north/east.

    A displaced vessel (but same heading) sees exactly the same first-order motion and
    drift loads; only the heading changes them.
    """
    field = _field(tables, seed=2, n=40)
    a_m, a_d, b_m, b_d = np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3)
    for t in (0.0, 3.3, 17.0):
        field.evaluate(t, np.array([0.0, 0.0, 0.2]), a_m, a_d)
        field.evaluate(t, np.array([85.0, -140.0, 0.2]), b_m, b_d)
        assert np.array_equal(a_m, b_m)
        assert np.array_equal(a_d, b_d)
    field.evaluate(3.3, np.array([0.0, 0.0, 0.5]), b_m, b_d)
    assert not np.array_equal(a_d, b_d)


def test_motion_follows_rao_phase_convention(tables) -> None:
    """Tables' convention x(t) = Σ |H| a cos(θ + φ): with a flat RAO (no interpolation error),
    motion equals Σ a_i |H| cos(ω_i t + ε_i + φ) written out here, per DOF."""
    amp = np.array([0.3, 1.2, 0.004])
    phi = np.array([-2.1, 0.7, 1.9])
    flat = np.broadcast_to((amp * np.exp(1j * phi))[:, None, None], tables.motion_rao.shape).copy()
    field = WaveField(
        replace(tables, motion_rao=flat), HS, TP, GAMMA, math.radians(30.0), 50,
        np.random.default_rng(8),
    )  # fmt: skip
    eta = np.array([40.0, -25.0, 0.4])
    motion, drift = np.zeros(3), np.zeros(3)
    for t in (0.0, 5.0, 333.3):
        field.evaluate(t, eta, motion, drift)
        theta = field.omega * t + field.phase
        for dof in range(3):
            expected = float(np.sum(field.amp * amp[dof] * np.cos(theta + phi[dof])))
            assert motion[dof] == pytest.approx(expected, rel=1e-9, abs=1e-12)


# --------------------------------------------------------------- directions
def _drift_free(from_deg: float, seconds: float = 60.0):
    v = load_vessel("psv")
    v.set_environment(_waves_env(from_deg))
    y_load = []
    for _ in range(round(seconds / 0.05)):
        v.step(0.05)
        y_load.append(v.loads["waves"][SWAY])
    return v, np.asarray(y_load)


def test_sea_from_starboard_pushes_to_port() -> None:
    """Heading 000°, sea from 090°: the hull moves west (to port) and the mean Y is negative."""
    v, y_load = _drift_free(90.0)
    assert v.eta[1] < -5.0
    assert abs(v.eta[1]) > abs(v.eta[0])
    assert y_load.mean() < -0.5 * BEAM_SWAY_DRIFT_N


def test_sea_from_port_pushes_to_starboard() -> None:
    """Heading 000°, sea from 270°: the hull moves east (to starboard), mean Y positive."""
    v, y_load = _drift_free(270.0)
    assert v.eta[1] > 5.0
    assert abs(v.eta[1]) > abs(v.eta[0])
    assert y_load.mean() > 0.5 * BEAM_SWAY_DRIFT_N


# -------------------------------------------------------------- determinism
def test_same_seed_is_bit_identical_other_seed_differs(tables) -> None:
    """Two fields with seed 42 agree bit for bit; seed 43 gives another sea."""
    times = np.array([0.0, 1.5, 60.0, 3600.0])
    eta = (10.0, -3.0, 0.2)
    a = _record(_field(tables, seed=42, n=100), times, eta)
    b = _record(_field(tables, seed=42, n=100), times, eta)
    c = _record(_field(tables, seed=43, n=100), times, eta)
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])
    assert not np.allclose(a[0], c[0]) and not np.allclose(a[1], c[1])


def test_vessel_environment_seed_is_deterministic() -> None:
    """Two vessels in the same seeded sea follow bit-identical paths; another seed does not."""

    def run(seed: int) -> np.ndarray:
        v = load_vessel("psv")
        waves = {"hs_m": HS, "tp_s": TP, "from_deg": 90.0, "gamma": GAMMA}
        v.set_environment(Environment.from_dict({"waves": waves, "seed": seed}))
        out = []
        for _ in range(100):
            v.step(0.05)
            out.append(np.concatenate([v.eta_total, v.loads["waves"]]))
        return np.asarray(out)

    a, b, c = run(1), run(1), run(2)
    assert np.array_equal(a, b)
    assert not np.allclose(a, c)


@pytest.mark.parametrize("tp_s", [2.5, 3.0, 4.0])
def test_short_seas_keep_their_variance_beyond_the_tables(tp_s):
    """Seas shorter than the tables reach keep m0 = Hs²/16 (RAOs and QTF held at the ends)."""
    tables = load_hydro(DATA_DIR / "psv_shipx_hydro.json")
    field = WaveField(tables, 0.5, tp_s, 3.3, 0.0, 200, np.random.default_rng(3))
    assert (field.amp**2 / 2).sum() == pytest.approx(0.5**2 / 16, rel=0.03)
