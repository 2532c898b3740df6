"""``plc.estimator`` of a scenario: the in-process regulator runs the one it names, and
``summary.json`` says which.

Independent answers: the ST (SIL-ST) and the Python reference (SIL) run the same scenario
with the observer and log nearly the same estimate, far from the low-pass filter's; a
file that sets it for a network target is refused with its file and line.
"""

from __future__ import annotations

import csv
import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from dpkit.yamlfile import ParameterError
from hil_bench.scenario import load_scenario
from hil_bench.session import run_scenario

ROOT = Path(__file__).resolve().parents[2]
OBSERVER = ROOT / "scenarios" / "paper_beam_sea_observer.yaml"
DURATION_S = 40.0


def _estimate(scenario, folder: Path) -> tuple[str, np.ndarray]:
    result = run_scenario(dataclasses.replace(scenario, duration_s=DURATION_S), folder,
                          report=False)  # fmt: skip
    summary = json.loads((folder / "summary.json").read_text())
    with (folder / "log.csv").open(newline="") as f:
        rows = list(csv.reader(f))
    col = rows[0].index("plc.GVL_IO.rEstEast")
    assert result.summary["complete"]
    return summary["estimator"], np.array([float(r[col]) for r in rows[1:]])


def test_observer_runs_in_the_st_as_in_the_reference_and_summary_says_so(tmp_path) -> None:
    observer = load_scenario(OBSERVER)
    assert observer.estimator == "observer"
    lowpass = dataclasses.replace(observer, estimator="lowpass")
    st_name, st_est = _estimate(observer, tmp_path / "st")
    sil_name, sil_est = _estimate(dataclasses.replace(observer, target="sil"), tmp_path / "sil")
    lp_name, lp_est = _estimate(lowpass, tmp_path / "lp")
    assert (st_name, sil_name, lp_name) == ("observer", "observer", "lowpass")
    # SIL-ST adds the task's scan timing to SIL, so the two observers differ a little; the
    # ST's observer is still far nearer the reference's observer than the ST's low-pass
    to_sil = np.max(np.abs(st_est - sil_est))
    to_lowpass = np.max(np.abs(st_est - lp_est))
    assert to_lowpass > 0.5
    assert to_sil < to_lowpass / 3.0, (to_sil, to_lowpass)


def test_estimator_for_a_network_target_is_refused_with_its_line(tmp_path) -> None:
    text = f"extends: {ROOT / 'scenarios' / 'paper_beam_sea.yaml'}\nname: x\nplc:\n"
    path = tmp_path / "x.yaml"
    path.write_text(text + "  estimator: observer\n")
    with pytest.raises(ParameterError, match=r"x\.yaml:4: plc\.estimator: .*not embedded"):
        load_scenario(path)
    path.write_text(text + "  estimator: kalman\ntarget: softplc\n")
    with pytest.raises(ParameterError, match=r"x\.yaml:4: plc\.estimator: must be one of"):
        load_scenario(path)
