"""The DP-2 single-failure scenarios give the verdicts they predict, with the alarms they
expect, and the worst-thruster prediction follows from a force-and-moment balance.

Each shipped ``scenarios/dp2/*.yaml`` is run (SIL-ST, fast time) through a short copy in
tmp that ``extends`` it with ``duration_s: 700``: every fault there is at 600 s, so 700 s
holds the fault, the alarms and 100 s of the vessel's answer. They start settled
(``initial: {state: settled}``), so the whole run is graded (``settle_s: 0``). The suite
runs them on two worker processes, beside the calm-water box manoeuvre at its full length.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy.optimize import linprog

from hil_bench.runlog import read_run
from hil_bench.scenario import load_scenario
from hil_bench.suite import run_suite
from vessel_model import load_vessel

ROOT = Path(__file__).resolve().parents[2]
DP2 = sorted((ROOT / "scenarios" / "dp2").glob("*.yaml"))
CALM_BOX = ROOT / "scenarios" / "calm_box.yaml"
SHORT_S = 700.0
FAULT_S = 600.0
PARAMS = yaml.safe_load((ROOT / "plc" / "params.yaml").read_text())


@pytest.fixture(scope="module")
def suite(tmp_path_factory):
    """Run the short DP-2 copies and the calm box; {scenario name: (scenario, result)}."""
    folder = tmp_path_factory.mktemp("dp2")
    scenarios = []
    for path in DP2:
        short = folder / path.name
        short.write_text(f"extends: {path}\nduration_s: {SHORT_S}\n", encoding="utf-8")
        scenarios.append(load_scenario(short))
    scenarios.append(load_scenario(CALM_BOX))
    results = run_suite(scenarios, folder / "runs", workers=2)
    assert [r.name for r in results] == [s.name for s in scenarios]
    return {s.name: (s, r) for s, r in zip(scenarios, results, strict=True)}


def _summary(case) -> dict:
    return json.loads((Path(case.folder) / "summary.json").read_text())


@pytest.mark.slow
def test_the_short_copies_are_the_shipped_scenarios_cut_at_700_s(suite):
    for path in DP2:
        full = load_scenario(path)
        short, _ = suite[full.name]
        assert short.duration_s == SHORT_S
        assert short.timeline == full.timeline
        # the failure at FAULT_S (with its return, where it has one), all within the cut
        assert min(e.at_s for e in full.timeline) == FAULT_S
        assert max(e.at_s for e in full.timeline) < SHORT_S
        assert short.criteria.expected_alarms == full.criteria.expected_alarms
        assert short.criteria.expect == full.criteria.expect
        assert short.criteria.settle_s == full.criteria.settle_s == 0.0  # they start settled
        assert short.preroll == full.preroll is not None
        assert short.environment == full.environment


@pytest.mark.slow
@pytest.mark.parametrize("path", DP2, ids=[p.stem for p in DP2])
def test_dp2_verdict_is_the_predicted_one(suite, path):
    """PASS for every single failure but the worst thruster, which the design predicts lost
    (XFAIL: station keeping lost, every other criterion and alarm as expected)."""
    full = load_scenario(path)
    scenario, case = suite[full.name]
    summary = _summary(case)
    expected = "XFAIL" if scenario.criteria.expect == "fail" else "PASS"
    assert case.verdict == summary["verdict"] == expected, summary["criteria"]
    assert summary["estimator"] == PARAMS["estimator"]  # the shipped default; see test_dp2_observer
    assert summary["complete"] is True
    assert summary["simulated_s"] == pytest.approx(SHORT_S)
    rows = {r["name"]: r for r in summary["criteria"]}
    for name in ("thrusters_within_limits",):
        assert rows[name]["passed"], rows[name]
    if "no_watchdog_trip" in scenario.criteria:
        assert rows["no_watchdog_trip"]["passed"]
    if expected == "PASS":
        for name in ("position_max_m", "position_p95_m", "heading_max_deg"):
            assert rows[name]["passed"], rows[name]


def test_only_worst_thruster_predicts_a_loss():
    expects = {p.stem: load_scenario(p).criteria.expect for p in DP2}
    assert expects == {p.stem: ("fail" if p.stem == "worst_thruster" else "pass") for p in DP2}


@pytest.mark.slow
@pytest.mark.parametrize("path", DP2, ids=[p.stem for p in DP2])
def test_dp2_expected_alarms_come_after_the_fault(suite, path):
    """Each expected alarm row passed, raised at or a few seconds after the fault at 600 s;
    the position alarm of the lost case comes when the drift passes its threshold."""
    scenario, case = suite[load_scenario(path).name]
    rows = {r["name"]: r for r in _summary(case)["criteria"]}
    alarm_rows = sorted(n for n in rows if n.startswith("alarm "))
    assert alarm_rows == sorted(f"alarm {a}" for a in scenario.criteria.expected_alarms)
    for name in scenario.criteria.expected_alarms:
        row = rows[f"alarm {name}"]
        assert row["passed"] and row["value"] == 1, row
        if name == "position":
            # raised once the true error has grown past the PLC's position alarm limit
            data = read_run(case.folder)
            t, err = data.columns["t_s"], data.columns["error.position_m"]
            limit = PARAMS["supervision"]["position_alarm_m"]
            crossed = t[np.argmax((t > FAULT_S) & (err > limit))]
            assert crossed - 1.0 <= row["at_s"] <= crossed + 15.0, (crossed, row)
        elif name == "watchdog":
            # the heartbeat stands still from the loss: the alarm after bench_watchdog_s
            delay = PARAMS["supervision"]["bench_watchdog_s"]
            assert row["at_s"] == pytest.approx(FAULT_S + delay, abs=0.25), row
        else:
            assert FAULT_S <= row["at_s"] <= FAULT_S + 3.0, row


@pytest.mark.slow
def test_dp2_alarms_quiet_before_the_fault(suite):
    """No expected alarm is on in the 100 s before the fault (the alarms are the fault's)."""
    for scenario, case in suite.values():
        if scenario.name == "calm_box":
            continue
        data = read_run(case.folder)
        t = data.columns["t_s"]
        before = (t > FAULT_S - 100.0) & (t < FAULT_S - 1e-9)
        for name in scenario.criteria.expected_alarms:
            tag = data.meta["alarms"][name]
            assert not np.any(data.columns[f"plc.{tag}"][before] > 0.5), (scenario.name, name)


@pytest.mark.slow
def test_worst_thruster_drifts_off_after_the_trip(suite):
    """Held to 2 m before; with bt1 lost the error grows past twice Lpp/4 within 100 s."""
    _, case = suite["dp2_worst_thruster"]
    data = read_run(case.folder)
    t, err = data.columns["t_s"], data.columns["error.position_m"]
    lpp = data.meta["vessel"]["lpp_m"]
    settle = data.meta["criteria"]["settle_s"]
    assert np.max(err[(t >= settle) & (t < FAULT_S)]) < 2.0, "held before the trip"
    assert err[-1] > 2 * lpp / 4
    assert np.all(np.diff(err[t > FAULT_S + 60.0]) > -0.5), "drifting away, not coming back"


# ------------------------------------------------------------------ force balance
def _balance(lost: str, polygon: str) -> bool:
    """Whether the thrusters left after losing ``lost`` can balance the paper's mean beam load.

    Unknowns: each azimuth's (Fx, Fy) and each tunnel's side force. Equations: surge, sway
    and yaw balance of the thrusters against the mean environment load, with the thrusters
    at their positions in the vessel file (yaw moment x·Fy − y·Fx). Limits: the bollard
    thrust of each. An azimuth's disc |F| <= T is replaced by a 32-gon, circumscribed
    (``outer``, looser than the disc: infeasible there is infeasible for the disc) or
    inscribed (``inner``, tighter: feasible there is feasible for the disc).
    """
    vessel = load_vessel("psv")
    env = load_scenario(ROOT / "scenarios" / "dp2" / "worst_thruster.yaml").environment
    load = vessel.mean_environment_loads(env, 0.0)
    rho = vessel.params.tables.rho_kg_m3
    cols, bounds, a_ub, b_ub = [], [], [], []
    m = 32
    scale = 1.0 if polygon == "outer" else math.cos(math.pi / m)
    for t in vessel.params.thrusters:
        if t.name == lost:
            continue
        limit = t.bollard_thrust_n(rho)
        if t.kind == "azimuth":
            ix = len(cols)
            cols += [(1.0, 0.0, -t.y_m), (0.0, 1.0, t.x_m)]  # Fx, Fy into (X, Y, N)
            bounds += [(None, None), (None, None)]
            for j in range(m):
                th = 2 * math.pi * j / m
                row = [0.0] * 6
                row[ix], row[ix + 1] = math.cos(th), math.sin(th)
                a_ub.append(row)
                b_ub.append(scale * limit)
        else:
            cols.append((0.0, 1.0, t.x_m))
            bounds.append((-limit, limit))
    n = len(cols)
    a_ub = [r[:n] for r in a_ub]
    a_eq = np.array(cols).T
    res = linprog(np.zeros(n), A_ub=a_ub, b_ub=b_ub, A_eq=a_eq, b_eq=-load, bounds=bounds)
    assert res.status in (0, 2), res.message
    return res.status == 0


def test_worst_thruster_by_hand_bow_force_exceeds_one_tunnel():
    """The simple two-point balance of the scenario's comment: side force Y and yaw moment N
    of the beam load shared between the azimuths aft and the tunnel left forward."""
    vessel = load_vessel("psv")
    env = load_scenario(ROOT / "scenarios" / "dp2" / "worst_thruster.yaml").environment
    x_load, y_load, n_load = vessel.mean_environment_loads(env, 0.0)
    assert -900e3 < y_load < -800e3  # about 855 kN to port: the weather on the starboard beam
    assert abs(x_load) < 0.1 * abs(y_load)
    rho = vessel.params.tables.rho_kg_m3
    th = {t.name: t for t in vessel.params.thrusters}
    x_aft = th["az_ps"].x_m
    assert th["az_sb"].x_m == x_aft
    # F_bow + F_aft = -Y;  x_bow F_bow + x_aft F_aft = -N
    for gone, left in (("bt1", "bt2"), ("bt2", "bt1")):
        x_bow = th[left].x_m
        f_bow = (-n_load + x_aft * y_load) / (x_bow - x_aft)
        assert f_bow > th[left].bollard_thrust_n(rho), (gone, f_bow)
    # intact, the two tunnels together (at their thrust-weighted centre) carry it
    x_bow = 0.5 * (th["bt1"].x_m + th["bt2"].x_m)
    f_bow = (-n_load + x_aft * y_load) / (x_bow - x_aft)
    f_aft = -y_load - f_bow
    assert f_bow < th["bt1"].bollard_thrust_n(rho) + th["bt2"].bollard_thrust_n(rho)
    # and one azimuth alone carries the stern's share
    assert f_aft < th["az_sb"].bollard_thrust_n(rho)


def test_losing_bt1_leaves_no_feasible_split():
    """Even with the azimuths pulling against each other for a yaw couple, no set of
    thrusts within the bollard limits balances the load with bt1 lost."""
    assert not _balance("bt1", "outer")


def test_losing_an_azimuth_leaves_a_feasible_split():
    """With az_ps lost, az_sb and both tunnels still balance the load within their limits."""
    assert _balance("az_ps", "inner")
    assert _balance("az_sb", "inner")
    assert _balance("", "inner"), "intact, of course"


# ------------------------------------------------------------------ calm-water box
@pytest.mark.slow
def test_calm_box_passes(suite):
    scenario, case = suite["calm_box"]
    summary = _summary(case)
    assert case.verdict == summary["verdict"] == "PASS", summary["criteria"]
    assert summary["simulated_s"] == pytest.approx(scenario.duration_s)


@pytest.mark.slow
def test_calm_box_error_just_after_each_step_is_the_step(suite):
    """Right after a set-point step the vessel has not moved yet: the error is the step
    (10 m, or 10°), give or take the error just before (triangle inequality) and 0.2 m
    (or 0.2°) of motion over one log interval."""
    scenario, case = suite["calm_box"]
    data = read_run(case.folder)
    c = data.columns
    t = c["t_s"]
    sp = (scenario.setpoint[0], scenario.setpoint[1], scenario.setpoint[2])
    assert scenario.timeline, "the box has steps"
    for event in scenario.timeline:
        new = (
            event.args.get("north_m", sp[0]),
            event.args.get("east_m", sp[1]),
            event.args.get("heading_deg", sp[2]),
        )
        before = int(np.argmin(np.abs(t - event.at_s)))
        after = before + 1
        assert t[before] == pytest.approx(event.at_s)
        # the logged set-point changes between those two rows
        assert (c["sp.north_m"][before], c["sp.east_m"][before]) == pytest.approx(sp[:2])
        assert (c["sp.north_m"][after], c["sp.east_m"][after]) == pytest.approx(new[:2])
        step_m = math.hypot(new[0] - sp[0], new[1] - sp[1])
        step_deg = new[2] - sp[2]
        if step_m:
            assert step_m == pytest.approx(10.0)
            err_before = c["error.position_m"][before]
            assert abs(c["error.position_m"][after] - step_m) <= err_before + 0.2
            assert err_before < 2.0, "settled at the old set-point before the step"
        if step_deg:
            assert abs(step_deg) == pytest.approx(10.0)
            h_before = abs(c["error.heading_deg"][before])
            assert abs(c["error.heading_deg"][after] + step_deg) <= h_before + 0.2
        sp = new
