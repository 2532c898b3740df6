"""``scenarios/dp2/posref_all_lost.yaml`` with each estimator (SIL): the loss of both DGNSS
raises ``posreflost`` and clears when they are back, the position holds within the
scenario's limit, and the thrust does not step when the references return.

Independent answer for "no step": the largest change of the 5 s mean of each thrust
demand over 5 s, in the 90 s after the references return, against the same measure over
the 300 s on DP before the loss, in the same run (and 1 % of what the thrusters give:
the observer's yaw moment varies by a few hundred kN·m only).
"""

from __future__ import annotations

import csv
import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from hil_bench.scenario import load_scenario
from hil_bench.session import run_scenario
from plc.reference.params import load_parameters

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "scenarios" / "dp2" / "posref_all_lost.yaml"
LOSS_S, BACK_S = 600.0, 660.0
DEMANDS = ("GVL_IO.rTauX", "GVL_IO.rTauY", "GVL_IO.rTauN")


def _largest_5s_change(t: np.ndarray, x: np.ndarray) -> float:
    k = round(5.0 / float(np.median(np.diff(t))))
    mean = np.convolve(x, np.ones(k) / k, mode="valid")
    return float(np.max(np.abs(mean[k:] - mean[:-k])))


@pytest.mark.slow
@pytest.mark.parametrize("estimator", ["lowpass", "observer"])
def test_all_references_lost_and_back(tmp_path: Path, estimator: str) -> None:
    scenario = dataclasses.replace(
        load_scenario(SCENARIO), target="sil", estimator=estimator, duration_s=BACK_S + 100.0
    )
    result = run_scenario(scenario, tmp_path / "run", report=False)
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["estimator"] == estimator
    with (tmp_path / "run" / "log.csv").open(newline="") as f:
        rows = list(csv.reader(f))
    col = {name: k for k, name in enumerate(rows[0])}

    def column(name: str) -> np.ndarray:
        return np.array([float(r[col[name]]) for r in rows[1:]])

    t = column("t_s")
    lost = column("plc.GVL_IO.xAlmPosRefLost") > 0.5
    assert lost[(t > LOSS_S + 1.0) & (t < BACK_S)].all()
    assert not lost[t > BACK_S + 30.0].any()  # re-admitted after their recovery time
    limit = {c["name"]: c for c in result.summary["criteria"]}["position_max_m"]
    assert limit["passed"] and limit["value"] <= limit["limit"]
    before = (t >= LOSS_S - 300.0) & (t < LOSS_S)
    after = (t >= BACK_S) & (t < BACK_S + 90.0)
    capacity = load_parameters().average_limit  # kN, kN, kN.m the thrusters give
    for name, most in zip(DEMANDS, capacity, strict=True):
        x = column(f"plc.{name}")
        normal = _largest_5s_change(t[before], x[before])
        back = _largest_5s_change(t[after], x[after])
        # a step: beyond the run's own variation, and beyond 1 % of what the thrusters give
        assert back <= max(1.5 * normal, 0.01 * most), (name, back, normal)
