"""Quasi-static capability (issue 15): against a second formulation and its own properties.

The second formulation is written here from the vessel file's numbers: the largest load
factor λ that a polygon of thrust per azimuth (circumscribed, so a little generous) and a
tunnel's thrust range can balance, with power from the closed forms of a fixed-pitch
propeller (P ∝ T^1.5) and the tunnel's K_T/K_Q table, by scipy's linprog.
"""

from __future__ import annotations

import itertools
import json
import math

import numpy as np
import pytest
from clirun import hil_bench
from scipy.optimize import linprog

from hil_bench.capability.capacity import capacity
from hil_bench.capability.optimal import allocate_optimal
from hil_bench.capability.regulator import make_regulator_allocator, run_scans
from hil_bench.capability.study import QuasiStatic, headings, notation, worst_of
from hil_bench.capability.table import read_table
from plc.reference.allocation import ForceAllocation
from plc.reference.measurement import scans
from plc.reference.params import load_parameters
from vessel_model.environment import Current, Environment, Waves, Wind
from vessel_model.params import DATA_DIR
from vessel_model.vessel import load_vessel

# DNV-ST-0111 Table 2-1, rows 5 to 9 (wind m/s, Hs m, Tp s, current m/s)
ROWS = {5: (10.7, 2.1, 7.5, 0.75), 6: (13.8, 3.1, 8.5, 0.75), 7: (17.1, 4.2, 9.0, 0.75),
        8: (20.7, 5.7, 10.0, 0.75), 9: (24.4, 7.4, 10.5, 0.75)}  # fmt: skip
KNOT = 1852.0 / 3600.0
REGULATOR = make_regulator_allocator(load_parameters(), ("az_ps", "az_sb", "bt1", "bt2"))


@pytest.fixture(scope="module")
def vessel():
    return load_vessel("psv")


def load_factor(vessel, row: tuple[float, float, float, float], from_deg: float, daf: float):
    """Largest λ with which the intact PSV balances λ·daf·(mean loads), or 0."""
    wind, hs, tp, cur = row
    env = Environment(
        wind=Wind(wind / KNOT, from_deg, gusts=False),
        current=Current(cur / KNOT, from_deg),
        waves=Waves(hs, tp, from_deg, slow_drift=False),
    )
    tau = -daf * vessel.mean_environment_loads(env, 0.0)
    rho = vessel.params.tables.rho_kg_m3
    # the PSV's thrusters, by hand from psv.yaml: x, y, bollard thrust, its power
    az_t = rho * 0.450 * (130 / 60) ** 2 * 4.0**4
    az_p = 2 * math.pi * rho * 0.0550 * (130 / 60) ** 3 * 4.0**5 / 0.95
    n_bt = 225 / 60
    pitch = np.linspace(-1.0, 1.0, 201)
    kt = np.interp(pitch, [-1, -0.75, -0.5, -0.25, 0, 0.25, 0.5, 0.75, 1],
                   [-0.43, -0.32, -0.21, -0.10, 0, 0.11, 0.22, 0.33, 0.45])  # fmt: skip
    kq = np.interp(pitch, [-1, -0.75, -0.5, -0.25, 0, 0.25, 0.5, 0.75, 1],
                   [0.062, 0.042, 0.026, 0.014, 0.010, 0.014, 0.027, 0.044, 0.065])  # fmt: skip
    bt_t = rho * kt * n_bt**2 * 2.6**4
    bt_p = 2 * math.pi * rho * kq * n_bt**3 * 2.6**5 / 0.95
    azimuths = [(-37.0, -5.0), (-37.0, 5.0)]
    tunnels = [32.0, 29.0]
    # variables: fx1 fy1 fx2 fy2 f3 f4 p1 p2 p3 p4 lam
    n = 11
    a_ub, b_ub = [], []
    sides = 180
    for k in range(len(azimuths)):
        for j in range(sides):
            th = 2 * math.pi * j / sides
            r = np.zeros(n)
            r[2 * k], r[2 * k + 1] = math.cos(th), math.sin(th)
            a_ub.append(r)
            b_ub.append(az_t)  # circumscribed: a vertex reaches 1/cos(π/sides) beyond
            # power above its tangents at |T| = s·T_max: P ≥ P(s)+P'(s)(proj − s T_max)
            for s in np.linspace(0.05, 1.0, 20):
                r = np.zeros(n)
                slope = 1.5 * az_p * s**0.5 / az_t
                r[2 * k], r[2 * k + 1] = slope * math.cos(th), slope * math.sin(th)
                r[6 + k] = -1.0
                if j % 10 == 0:
                    a_ub.append(r)
                    b_ub.append(slope * s * az_t - az_p * s**1.5)
    for k in range(2):
        for a in range(pitch.size - 1):
            slope = (bt_p[a + 1] - bt_p[a]) / (bt_t[a + 1] - bt_t[a])
            r = np.zeros(n)
            r[4 + k], r[8 + k] = slope, -1.0
            a_ub.append(r)
            b_ub.append(slope * bt_t[a] - bt_p[a])
    r = np.zeros(n)
    r[6:10] = 1.0
    a_ub.append(r)
    b_ub.append(0.9 * 4 * 2800e3 - 600e3)
    a_eq = np.zeros((3, n))
    for k, (x, y) in enumerate(azimuths):
        a_eq[0, 2 * k], a_eq[1, 2 * k + 1] = 1.0, 1.0
        a_eq[2, 2 * k], a_eq[2, 2 * k + 1] = -y, x
    for k, x in enumerate(tunnels):
        a_eq[1, 4 + k], a_eq[2, 4 + k] = 1.0, x
    a_eq[:, 10] = -tau
    bounds = [(None, None)] * 4 + [(bt_t[0], bt_t[-1])] * 2 + [(0, None)] * 4 + [(0, None)]
    c = np.zeros(n)
    c[10] = -1.0
    res = linprog(c, A_ub=np.array(a_ub), b_ub=b_ub, A_eq=a_eq, b_eq=np.zeros(3),
                  bounds=bounds, method="highs")  # fmt: skip
    assert res.status == 0
    return float(res.x[10])


@pytest.mark.parametrize("from_deg", [0.0, 40.0, 90.0, 130.0, 180.0, 270.0])
def test_optimal_agrees_with_a_second_formulation(vessel, from_deg):
    study = QuasiStatic(vessel, read_table(), allocate_optimal, 1.25)
    cap = capacity(vessel.params, None, 0.10)
    decided = 0
    for number, row in ROWS.items():
        lam = load_factor(vessel, row, from_deg, 1.25)
        holds = study.holds(cap, float(number), from_deg).holds
        if lam >= 1.01:
            assert holds, (number, lam)
            decided += 1
        elif lam <= 0.99:
            assert not holds, (number, lam)
            decided += 1
    assert decided >= 4


def _plain_scans(fal, command, ready, angle_fb, params, n_scans):
    for _ in range(n_scans):
        fal.update(command, ready, angle_fb, params)
        angle_fb = list(fal.angle)
    return angle_fb


def test_counted_scans_leave_the_allocation_as_every_scan_does():
    """run_scans against the plain loop of fal.update: the same state, bit for bit, for
    demands small (inside the reverse band), switching and saturating, every readiness, a
    settle then a correction as the regulator allocator runs them."""
    params = load_parameters()
    n = scans(params.min_dwell_s, params.cycle_s) + 20
    rng = np.random.default_rng(15)
    demands = [(0.0, 0.0, 0.0), (0.5, -0.3, 2.0), (40.0, 0.0, 0.0), (-30.0, 60.0, -900.0),
               (5.0, -150.0, 1500.0), (900.0, 900.0, 9000.0)]  # fmt: skip
    demands += [tuple(rng.uniform(-1, 1, 3) * (300.0, 300.0, 6000.0)) for _ in range(40)]
    for ready in itertools.product((True, False), repeat=4):
        for tau in demands:
            fast, plain = ForceAllocation(), ForceAllocation()
            fb_fast = run_scans(fast, tau, ready, [0.0, 0.0], params, n)
            fb_plain = _plain_scans(plain, tau, ready, [0.0, 0.0], params, n)
            assert vars(fast) == vars(plain) and fb_fast == fb_plain, (ready, tau)
            again = tuple(1.1 * x - 3.0 for x in tau)
            fb_fast = run_scans(fast, again, ready, fb_fast, params, 10)
            fb_plain = _plain_scans(plain, again, ready, fb_plain, params, 10)
            assert vars(fast) == vars(plain) and fb_fast == fb_plain, (ready, tau)


@pytest.fixture(scope="module")
def coarse(vessel):
    """Every case at 30° steps, both allocations, dynamic allowances 1.25 and 1.5."""
    table = read_table()
    hs = headings(30.0)
    names = [t.name for t in vessel.params.thrusters]
    out = {}
    for alloc_name, alloc in (("optimal", allocate_optimal), ("regulator", REGULATOR)):
        for daf in (1.25, 1.5):
            study = QuasiStatic(vessel, table, alloc, daf)
            cases = {"intact": study.case(capacity(vessel.params, None), hs, names)}
            for g in vessel.params.redundancy_groups:
                cases[g.name] = study.case(capacity(vessel.params, g), hs, names)
            cases["worst"] = worst_of(
                {g.name: cases[g.name] for g in vessel.params.redundancy_groups}
            )
            out[(alloc_name, daf)] = cases
    return hs, out


@pytest.mark.slow
def test_intact_is_never_below_worst(coarse):
    hs, out = coarse
    for cases in out.values():
        for i in range(len(hs)):
            assert cases["intact"].number[i] >= cases["worst"].number[i]
            assert cases["intact"].level[i] >= cases["worst"].level[i] - 1e-3


@pytest.fixture(scope="module")
def symmetric_vessel(tmp_path_factory):
    """The PSV with its tunnels' astern half mirrored from ahead: a layout symmetric in y.

    (The PSV's own tunnels push 296 kN to starboard but 283 kN to port.)
    """
    folder = tmp_path_factory.mktemp("symmetric")
    text = (DATA_DIR / "psv.yaml").read_text()
    kt = "kt: [-0.430, -0.320, -0.210, -0.100, 0.000, 0.110, 0.220, 0.330, 0.450]"
    kq = "kq: [0.0620, 0.0420, 0.0260, 0.0140, 0.0100, 0.0140, 0.0270, 0.0440, 0.0650]"
    assert text.count(kt) == 1 and text.count(kq) == 1
    text = text.replace(
        kt, "kt: [-0.450, -0.330, -0.220, -0.110, 0.000, 0.110, 0.220, 0.330, 0.450]"
    )
    text = text.replace(
        kq, "kq: [0.0650, 0.0440, 0.0270, 0.0140, 0.0100, 0.0140, 0.0270, 0.0440, 0.0650]"
    )
    (folder / "sym.yaml").write_text(text)
    (folder / "psv_shipx_hydro.json").symlink_to(DATA_DIR / "psv_shipx_hydro.json")
    return load_vessel(folder / "sym.yaml")


@pytest.mark.parametrize("alloc", ["optimal", "regulator"])
def test_mirrored_weather_gives_the_mirrored_result(symmetric_vessel, alloc):
    v = symmetric_vessel
    allocate = allocate_optimal if alloc == "optimal" else REGULATOR
    hs = headings(30.0)
    names = [t.name for t in v.params.thrusters]
    r = QuasiStatic(v, read_table(), allocate, 1.25).case(capacity(v.params, None), hs, names)
    assert len(set(r.number)) > 2  # the weather decides: there is something to mirror
    for i, h in enumerate(hs):
        j = hs.index((360.0 - h) % 360.0)
        assert r.number[i] == r.number[j], h
        assert r.level[i] == pytest.approx(r.level[j], abs=2e-3), h
        assert r.utilisation["az_ps"][i] == pytest.approx(r.utilisation["az_sb"][j], abs=0.02)


def test_a_larger_dynamic_allowance_never_raises_a_number(coarse):
    _, out = coarse
    for alloc in ("optimal", "regulator"):
        for case in out[(alloc, 1.25)]:
            low, high = out[(alloc, 1.25)][case], out[(alloc, 1.5)][case]
            assert all(b <= a for a, b in zip(low.number, high.number, strict=True)), case
            assert all(b <= a + 1e-3 for a, b in zip(low.level, high.level, strict=True)), case


def test_the_regulator_never_beats_the_hardware(coarse):
    _, out = coarse
    for daf in (1.25, 1.5):
        for case, opt in out[("optimal", daf)].items():
            reg = out[("regulator", daf)][case]
            assert all(r <= o for r, o in zip(reg.number, opt.number, strict=True)), case


def test_notation_takes_the_lowest_in_each_sector():
    from hil_bench.capability.study import CaseResult

    hs = [0.0, 30.0, 60.0, 90.0, 180.0, 270.0, 300.0, 330.0]
    intact = CaseResult(number=[9, 8, 4, 6, 11, 6, 3, 7])
    worst = CaseResult(number=[8, 5, 2, 3, 10, 3, 2, 6])
    assert notation(intact, worst, hs) == {"A": 7, "B": 3, "C": 5, "D": 2}


def test_cli_writes_json_and_csv_with_a_user_table(tmp_path):
    table = tmp_path / "site.yaml"
    table.write_text(
        "name: site\nsteps:\n"
        "  - {number: 1, wind_m_s: 5.0, hs_m: 1.0, tp_s: 6.0, current_m_s: 0.3}\n"
        "  - {number: 2, wind_m_s: 15.0, hs_m: 3.0, tp_s: 8.0, current_m_s: 0.5}\n"
        "  - {number: 3, wind_m_s: 40.0, hs_m: 14.0, tp_s: 13.0, current_m_s: 1.5}\n"
    )
    out = tmp_path / "cap"
    r = hil_bench("capability", "--table", str(table), "--headings-step", "90",
                  "--cases", "intact,worst,bus_A", "--out", str(out))  # fmt: skip
    assert r.returncode == 0, r.stderr
    doc = json.loads((out / "capability.json").read_text())
    assert doc["headings_deg"] == [0.0, 90.0, 180.0, 270.0]
    assert "FROM" in doc["direction_convention"]
    assert [s["wind_m_s"] for s in doc["table"]["steps"]] == [5.0, 15.0, 40.0]
    assert set(doc["cases"]) == {"intact", "worst", "bus_A"}
    intact = doc["cases"]["intact"]
    # on the beam, Table 2-1 row 7 (17.1 m/s, Hs 4.2 m) holds and row 8 does not: so
    # step 2 holds there and step 3 (40 m/s, Hs 14 m) does not; head on, all three hold
    assert intact["number"][1] == 2
    assert 15.0 <= intact["limiting_wind_m_s"][1] < 40.0
    assert intact["number"][0] == 3
    assert doc["cases"]["worst"]["group"][1] in ("bus_A", "bus_B")
    assert doc["cases"]["bus_A"]["utilisation"]["az_ps"] == [None] * 4
    rows = (out / "capability.csv").read_text().splitlines()
    assert rows[0].startswith("case,heading_deg,number,limiting_level,limiting_wind_m_s,group")
    assert len(rows) == 1 + 3 * 4
    assert doc["notation"]["text"].startswith("DP Capability-L2(")


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--cases", "intact,nope"], "--cases: unknown case 'nope'"),
        (["--headings-step", "7"], "--headings-step 7"),
        (["--dynamic-allowance", "0.5"], "--dynamic-allowance 0.5"),
    ],
)
def test_bad_options_are_one_clear_line(tmp_path, args, needle):
    r = hil_bench("capability", *args, "--out", str(tmp_path / "x"))
    assert r.returncode == 2
    assert needle in r.stderr
    assert "Traceback" not in r.stderr


def test_a_bad_table_names_its_file_line_and_key(tmp_path):
    table = tmp_path / "bad.yaml"
    table.write_text(
        "name: bad\nsteps:\n"
        "  - {number: 1, wind_m_s: 5.0, hs_m: 1.0, tp_s: 6.0, current_m_s: 0.3}\n"
        "  - {number: 2, wind_m_s: 4.0, hs_m: 3.0, tp_s: 8.0, current_m_s: 0.5}\n"
    )
    r = hil_bench("capability", "--table", str(table), "--out", str(tmp_path / "x"))
    assert r.returncode == 2
    assert str(table) in r.stderr and "wind_m_s" in r.stderr and "4" in r.stderr
    assert "Traceback" not in r.stderr
