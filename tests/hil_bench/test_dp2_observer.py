"""The DP-2 set with the other estimator: every ``scenarios/dp2/*.yaml`` with ``plc:
{estimator: observer}``, SIL-ST, graded, gives the verdict and the alarms the scenario
declares, as ``tests/hil_bench/test_dp2.py`` checks with the shipped ``lowpass``.

Each run is a short copy in tmp that ``extends`` the shipped file with ``duration_s: 700``
(every failure is at 600 s, the loss of all references returns at 660 s) and the
estimator, run by ``hil-bench suite``'s runner on two worker processes. Independent
answers: each file's own ``expect`` and ``expected_alarms``; that the observer ran, from
``summary.json`` and from the log, where the feed-forward the PD got (the bias) is not the
moving average of the commanded forces that the low-pass would have used.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from hil_bench.runlog import read_run
from hil_bench.scenario import load_scenario
from hil_bench.suite import run_suite

ROOT = Path(__file__).resolve().parents[2]
DP2 = sorted((ROOT / "scenarios" / "dp2").glob("*.yaml"))
SHORT_S = 700.0
ESTIMATOR = "observer"


@pytest.fixture(scope="module")
def suite(tmp_path_factory):
    """The short DP-2 copies with the observer; {scenario name: (scenario, result)}."""
    folder = tmp_path_factory.mktemp("dp2_observer")
    scenarios = []
    for path in DP2:
        short = folder / path.name
        text = f"extends: {path}\nduration_s: {SHORT_S}\nplc: {{estimator: {ESTIMATOR}}}\n"
        short.write_text(text, encoding="utf-8")
        scenarios.append(load_scenario(short))
    results = run_suite(scenarios, folder / "runs", workers=2)
    assert [r.name for r in results] == [s.name for s in scenarios]
    return {s.name: (s, r) for s, r in zip(scenarios, results, strict=True)}


@pytest.mark.slow
@pytest.mark.parametrize("path", DP2, ids=[p.stem for p in DP2])
def test_dp2_with_the_observer_gives_the_declared_verdict_and_alarms(suite, path):
    full = load_scenario(path)
    scenario, case = suite[full.name]
    assert scenario.estimator == ESTIMATOR and full.estimator is None  # the copy's only
    summary = json.loads((Path(case.folder) / "summary.json").read_text())
    assert summary["estimator"] == ESTIMATOR
    expected = "XFAIL" if full.criteria.expect == "fail" else "PASS"
    assert case.verdict == summary["verdict"] == expected, summary["criteria"]
    assert summary["complete"] is True
    assert summary["simulated_s"] == pytest.approx(SHORT_S)
    rows = {r["name"]: r for r in summary["criteria"]}
    assert sorted(n for n in rows if n.startswith("alarm ")) == sorted(
        f"alarm {a}" for a in full.criteria.expected_alarms
    )
    for name in full.criteria.expected_alarms:
        assert rows[f"alarm {name}"]["passed"], rows[f"alarm {name}"]


@pytest.mark.slow
def test_the_observers_bias_was_the_feedforward(suite):
    """On DP before the failures, the feed-forward each run logged is the observer's bias,
    not the moving average (which the regulator keeps computing): they differ by more than
    the ST's rounding somewhere in every run."""
    for scenario, case in suite.values():
        data = read_run(case.folder)
        before = data.columns["t_s"] < 600.0
        gap = np.abs(data.columns["plc.GVL_IO.rBiasY"] - data.columns["plc.GVL_IO.rTauAvgY"])
        assert np.max(gap[before]) > 5.0, scenario.name
