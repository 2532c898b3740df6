"""Power plant: load reduction, bus-tie islands, blackout and generator load sharing."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from vessel_model import load_vessel
from vessel_model.params import DATA_DIR
from vessel_model.thrusters import S_DEMAND, S_N, S_POWER, S_READY, S_THRUST

DT = 0.05
AZ_PS, AZ_SB, BT1, BT2 = range(4)
RHO = 1025.0
GEN_W = 2800e3  # each of DG1..DG4 (psv.yaml)
HOTEL_W = 300e3  # hotel_A and hotel_B
# bollard figures hand-computed from psv.yaml (see test_thrusters.py)
AZ_FULL_W = 2 * math.pi * RHO * 0.0550 * (130 / 60) ** 3 * 4.0**5 / 0.95  # 3.883 MW
AZ_FULL_N = RHO * 0.450 * (130 / 60) ** 2 * 4.0**4  # 554 kN
BT_IDLE_W = 2 * math.pi * RHO * 0.0100 * (225 / 60) ** 3 * 2.6**5 / 0.95  # 0.425 MW
BT_FULL_W = 2 * math.pi * RHO * 0.0650 * (225 / 60) ** 3 * 2.6**5 / 0.95  # 2.62 MW
BT_FULL_N = RHO * 0.450 * (225 / 60) ** 2 * 2.6**4  # 296 kN


def steps(v, seconds: float) -> None:
    """Step with the hull held at rest, so that thrust is bollard thrust."""
    for _ in range(round(seconds / DT)):
        v.set_state([0.0, 0.0, 0.0])
        v.step()


def island_a_w(v) -> float:
    s = v.thrusters.s
    return s[AZ_PS, S_POWER] + s[BT1, S_POWER] + HOTEL_W


def test_all_thrusters_full_is_phased_back_to_the_online_rating():
    """All at full asks 2·3.88 + 2·2.62 + 0.6 = 13.6 MW of 11.2 MW: cut to exactly 11.2 MW."""
    v = load_vessel("psv")
    for k in ("az_ps_rpm_sp", "az_sb_rpm_sp"):
        v.commands[k] = 130.0
    for k in ("bt1_pitch_sp_pct", "bt2_pitch_sp_pct"):
        v.commands[k] = 100.0
    steps(v, 40.0)
    s = v.thrusters.s
    assert 2 * AZ_FULL_W + 2 * BT_FULL_W + 2 * HOTEL_W > 4 * GEN_W
    total = s[:, S_POWER].sum() + 2 * HOTEL_W
    assert total == pytest.approx(4 * GEN_W, rel=1e-6)
    assert total <= 4 * GEN_W * (1 + 1e-9)
    # fast load reduction: the same factor on every thruster
    ratio = s[:, S_POWER] / s[:, S_DEMAND]
    assert np.all(ratio < 1.0)
    assert np.allclose(ratio, ratio[0], rtol=1e-6)
    assert np.allclose(v.plant.bus_load_w.sum(), total, rtol=1e-9)


def test_generator_trip_with_tie_open_phases_back_bus_a_only():
    """Tie open, DG1 trips: island A has 2.8 MW for 0.3 MW hotel + az_ps + bt1; B is untouched."""
    v = load_vessel("psv")
    v.plant.set_tie("tie_AB", False)
    v.commands["az_ps_rpm_sp"] = 130.0
    v.commands["az_sb_rpm_sp"] = 130.0  # bt1, bt2 idle at zero pitch
    steps(v, 40.0)
    s = v.thrusters.s
    # before: A needs 3.88 + 0.43 + 0.3 = 4.6 MW of 5.6 MW, no limit
    assert s[AZ_PS, S_THRUST] == pytest.approx(AZ_FULL_N, rel=1e-6)
    assert island_a_w(v) == pytest.approx(AZ_FULL_W + BT_IDLE_W + HOTEL_W, rel=1e-6)
    v.plant.trip_generator("DG1")
    steps(v, DT)
    # within one step: every A thruster gets the fraction f of its demand, and T ∝ P^{2/3}
    f = (GEN_W - HOTEL_W) / (AZ_FULL_W + BT_IDLE_W)
    assert island_a_w(v) <= GEN_W * (1 + 1e-9)
    assert island_a_w(v) == pytest.approx(GEN_W, rel=1e-6)
    assert s[AZ_PS, S_POWER] == pytest.approx(f * AZ_FULL_W, rel=1e-6)
    assert s[AZ_PS, S_THRUST] == pytest.approx(AZ_FULL_N * f ** (2 / 3), rel=1e-6)
    assert s[AZ_PS, S_READY] == 1.0
    # island B (DG3 + DG4, tie open) keeps full thrust and power
    assert s[AZ_SB, S_THRUST] == pytest.approx(AZ_FULL_N, rel=1e-6)
    assert s[AZ_SB, S_POWER] == pytest.approx(AZ_FULL_W, rel=1e-6)
    assert s[BT2, S_POWER] == pytest.approx(BT_IDLE_W, rel=1e-6)
    steps(v, 20.0)
    assert island_a_w(v) <= GEN_W * (1 + 1e-9)
    assert s[AZ_SB, S_THRUST] == pytest.approx(AZ_FULL_N, rel=1e-6)
    assert v.plant.bus_available_w[0] == pytest.approx(GEN_W - HOTEL_W)
    assert v.plant.bus_available_w[1] == pytest.approx(2 * GEN_W - HOTEL_W)


def test_closed_tie_merges_islands():
    """Tie open after DG1 trips: A 2.5 MW, B 5.3 MW available; closing it shares 7.9 MW."""
    v = load_vessel("psv")
    v.plant.set_tie("tie_AB", False)
    v.plant.trip_generator("DG1")
    v.commands["az_ps_rpm_sp"] = 130.0
    steps(v, 30.0)
    avail = v.plant.bus_available_w
    assert avail[0] == pytest.approx(GEN_W - HOTEL_W)
    assert avail[1] == pytest.approx(2 * GEN_W - HOTEL_W)
    assert v.thrusters.s[AZ_PS, S_THRUST] < 0.95 * AZ_FULL_N  # limited by island A
    v.plant.set_tie("tie_AB", True)
    assert v.plant.island[0] == v.plant.island[1]
    steps(v, 30.0)
    assert avail[0] == avail[1] == pytest.approx(3 * GEN_W - 2 * HOTEL_W)
    # 7.9 MW is enough for az_ps at full plus two idle tunnels
    assert v.thrusters.s[AZ_PS, S_THRUST] == pytest.approx(AZ_FULL_N, rel=1e-6)


def test_blackout_island_thrusters_not_ready_and_run_down():
    """DG1 and DG2 off with the tie open: A thrusters not ready, draw 0 W, thrust runs to 0."""
    v = load_vessel("psv")
    v.plant.set_tie("tie_AB", False)
    v.commands["az_ps_rpm_sp"] = 100.0
    v.commands["bt1_pitch_sp_pct"] = 100.0
    v.commands["az_sb_rpm_sp"] = 100.0
    steps(v, 40.0)
    t_bt = v.thrusters.s[BT1, S_THRUST]
    assert t_bt == pytest.approx(BT_FULL_N, rel=1e-6)  # A not overloaded before
    v.plant.trip_generator("DG1")
    v.plant.trip_generator("DG2")
    steps(v, DT)
    s = v.thrusters.s
    for i in (AZ_PS, BT1):
        assert s[i, S_READY] == 0.0
        assert s[i, S_POWER] == 0.0
    assert v.sensors.frame["az_ps_ready"] == 0.0 and v.sensors.frame["bt1_ready"] == 0.0
    assert v.plant.bus_available_w[0] == 0.0
    assert v.plant.gen_load_w[0] == 0.0 and v.plant.gen_load_w[1] == 0.0
    steps(v, 20.0)
    assert s[AZ_PS, S_THRUST] < 1e-6 * AZ_FULL_N
    assert s[BT1, S_THRUST] < 1e-6 * BT_FULL_N  # tunnel shaft coasts: T ∝ e^{−t}, ~e^{−20}
    assert s[AZ_SB, S_READY] == 1.0
    assert s[AZ_SB, S_THRUST] == pytest.approx(AZ_FULL_N * (100 / 130) ** 2, rel=1e-6)


def test_blackout_coast_down_starts_at_the_blackout():
    """Tunnel at full pitch coasting from the blackout: n = n0 e^{−t/2 s}, so T = T0 e^{−t}.

    Reference: the same tunnel tripped instead (a drive that loses power at once).
    """
    v = load_vessel("psv")
    v.plant.set_tie("tie_AB", False)
    v.commands["bt1_pitch_sp_pct"] = 100.0
    steps(v, 40.0)
    t0 = v.thrusters.s[BT1, S_THRUST]
    v.plant.trip_generator("DG1")
    v.plant.trip_generator("DG2")
    steps(v, 1.0)
    assert v.thrusters.s[BT1, S_THRUST] == pytest.approx(t0 * math.exp(-1.0), rel=1e-6)


def test_blackout_thrust_never_rises():
    """After its island dies, a thruster's speed and thrust can only fall (no power to drive it)."""
    v = load_vessel("psv")
    v.plant.set_tie("tie_AB", False)
    v.commands["az_ps_rpm_sp"] = 130.0
    v.commands["bt1_pitch_sp_pct"] = 100.0  # 3.88 + 2.62 MW > 5.3 MW: phased back
    steps(v, 40.0)
    s = v.thrusters.s
    assert s[AZ_PS, S_POWER] < s[AZ_PS, S_DEMAND]
    prev_n, prev_t = s[AZ_PS, S_N], s[AZ_PS, S_THRUST]
    v.plant.trip_generator("DG1")
    v.plant.trip_generator("DG2")
    for _ in range(40):
        steps(v, DT)
        assert s[AZ_PS, S_N] <= prev_n
        assert s[AZ_PS, S_THRUST] <= prev_t
        prev_n, prev_t = s[AZ_PS, S_N], s[AZ_PS, S_THRUST]


def test_generator_loads_sum_to_island_load_tie_closed():
    """Tie closed: gen_load_w sums to thrusters + hotel, equal shares for equal ratings."""
    v = load_vessel("psv")
    v.commands["az_ps_rpm_sp"] = 110.0
    v.commands["bt2_pitch_sp_pct"] = -60.0
    steps(v, 30.0)
    load = v.thrusters.s[:, S_POWER].sum() + 2 * HOTEL_W
    g = v.plant.gen_load_w
    assert g.sum() == pytest.approx(load, rel=1e-9)
    assert np.allclose(g, load / 4, rtol=1e-9)
    v.plant.trip_generator("DG3")
    steps(v, DT)
    load = v.thrusters.s[:, S_POWER].sum() + 2 * HOTEL_W
    assert g[2] == 0.0
    assert g[[0, 1, 3]] == pytest.approx([load / 3] * 3, rel=1e-9)


def unequal_generators_file(tmp_path: Path) -> Path:
    text = (DATA_DIR / "psv.yaml").read_text(encoding="utf-8")
    text = text.replace(
        "hydro_tables: psv_shipx_hydro.json",
        f"hydro_tables: {DATA_DIR / 'psv_shipx_hydro.json'}",
    )
    text = text.replace(
        "{name: DG1, bus: A, rated_kw: 2800.0}", "{name: DG1, bus: A, rated_kw: 2000.0}"
    )
    text = text.replace(
        "{name: DG2, bus: A, rated_kw: 2800.0}", "{name: DG2, bus: A, rated_kw: 3600.0}"
    )
    text = text.replace(
        "{name: DG3, bus: B, rated_kw: 2800.0}", "{name: DG3, bus: B, rated_kw: 1000.0}"
    )
    path = tmp_path / "unequal.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def test_generator_loads_shared_by_rating(tmp_path):
    """Ratings 2000/3600 kW (A), 1000/2800 kW (B): each island's load split in rating ratio."""
    v = load_vessel(unequal_generators_file(tmp_path))
    v.plant.set_tie("tie_AB", False)
    v.commands["az_ps_rpm_sp"] = 90.0
    v.commands["az_sb_rpm_sp"] = 70.0
    v.commands["bt1_pitch_sp_pct"] = 50.0
    steps(v, 30.0)
    s = v.thrusters.s
    load_a = s[AZ_PS, S_POWER] + s[BT1, S_POWER] + HOTEL_W
    load_b = s[AZ_SB, S_POWER] + s[BT2, S_POWER] + HOTEL_W
    g = v.plant.gen_load_w
    assert g == pytest.approx(
        [load_a * 2000 / 5600, load_a * 3600 / 5600, load_b * 1000 / 3800, load_b * 2800 / 3800],
        rel=1e-9,
    )
    assert v.plant.bus_load_w == pytest.approx([load_a, load_b], rel=1e-9)
    v.plant.set_tie("tie_AB", True)
    steps(v, DT)
    load = s[:, S_POWER].sum() + 2 * HOTEL_W
    assert g == pytest.approx(np.array([2000, 3600, 1000, 2800]) / 9400 * load, rel=1e-9)
