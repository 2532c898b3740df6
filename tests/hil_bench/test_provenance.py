"""Provenance: ``run.json`` hashes every input of the unit under test, ``compare`` names
the inputs its runs differ in, and the ``scenario.yaml`` as run reproduces the run with
the command line's overrides and what they changed.

Hashes are checked against ``hashlib`` over the files the test names itself.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from pathlib import Path

import numpy as np
import pytest
from clirun import hil_bench

from hil_bench.overrides import override
from hil_bench.provenance import input_differences, run_inputs
from hil_bench.runlog import read_run
from hil_bench.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]
PAPER = ROOT / "scenarios" / "paper_beam_sea.yaml"
DATA = ROOT / "vessel_model" / "data"


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _short(folder: Path, name: str, extra: str = "") -> Path:
    path = folder / f"{name}.yaml"
    path.write_text(f"extends: {PAPER}\nduration_s: 20\ncriteria: {{settle_s: 5}}\n{extra}",
                    encoding="utf-8")  # fmt: skip
    return path


def _meta(folder: Path) -> dict:
    return json.loads((folder / "run.json").read_text())


@pytest.mark.slow
def test_run_json_hashes_every_input_of_a_sil_st_run(tmp_path):
    out = tmp_path / "run"
    res = hil_bench("run", str(_short(tmp_path, "a")), "--target", "softplc", "--out", str(out))
    assert res.returncode == 0, res.stderr
    inputs = _meta(out)["inputs"]
    st = sorted((ROOT / "plc" / "st").glob("*.st"))
    assert st and {f"st/{p.name}": _sha(p) for p in st} == {
        k: v["sha256"] for k, v in inputs.items() if k.startswith("st/")
    }
    assert inputs["params"]["sha256"] == _sha(ROOT / "plc" / "params.yaml")
    assert inputs["tags"]["sha256"] == _sha(ROOT / "plc" / "tags.yaml")
    assert inputs["vessel"]["sha256"] == _sha(DATA / "psv.yaml")
    assert inputs["hydro"]["sha256"] == _sha(DATA / "psv_shipx_hydro.json")
    chain = (tmp_path / "a.yaml").read_bytes() + PAPER.read_bytes()
    assert inputs["scenario"]["sha256"] == hashlib.sha256(chain).hexdigest()
    assert "engine" in inputs and not any(k.startswith("reference/") for k in inputs)


def test_sil_hashes_the_reference_and_a_network_plc_says_what_it_cannot_hash():
    program, inputs = run_inputs(dataclasses.replace(load_scenario(PAPER), target="sil"))
    ref = sorted((ROOT / "plc" / "reference").glob("*.py"))
    assert {k for k in inputs if k.startswith("reference/")} == {f"reference/{p.name}" for p in ref}
    assert "Python reference" in program["runs"]
    scenario = load_scenario(ROOT / "scenarios" / "paper_beam_sea_modbus.yaml")
    program, inputs = run_inputs(scenario)
    assert "cannot be read" in program["runs"] and "engine" not in inputs
    assert any(k.startswith("st/") for k in inputs)


@pytest.mark.slow
def test_compare_names_the_inputs_two_real_runs_differ_in(tmp_path):
    tags = tmp_path / "tags.yaml"
    tags.write_text((ROOT / "plc" / "tags.yaml").read_text() + "# a FAT engineer's copy\n")
    same_a, same_b = _short(tmp_path, "same_a"), _short(tmp_path, "same_b")
    other = _short(tmp_path, "other", f"link: {{tags: {tags}}}\n")
    for path in (same_a, same_b, other):
        res = hil_bench("run", str(path), "--target", "sil", "--out", str(tmp_path / path.stem))
        assert res.returncode == 0, res.stderr
    a, b, c = (tmp_path / p.stem for p in (same_a, same_b, other))
    # two scenario files of the same text: the same unit under test
    res = hil_bench("compare", str(a), str(b), "--out", str(tmp_path / "ab.html"))
    assert res.returncode == 0 and "differ" not in res.stderr
    assert "differ in" not in (tmp_path / "ab.html").read_text()
    res = hil_bench("compare", str(a), str(c), "--out", str(tmp_path / "ac.html"))
    assert res.returncode == 0, res.stderr
    assert "the runs differ in scenario, tags" in res.stderr
    assert "These runs differ in scenario, tags" in (tmp_path / "ac.html").read_text()
    assert input_differences([_meta(a), _meta(c)]) == ["scenario", "tags"]


def test_input_differences_name_versions_and_runs_without_inputs():
    one = {"inputs": {"params": {"sha256": "1"}}, "versions": {"numpy": "2.0"}}
    two = {"inputs": {"params": {"sha256": "2"}}, "versions": {"numpy": "2.1"}}
    assert input_differences([one, two]) == ["params", "version of numpy"]
    assert input_differences([one, {"versions": {"numpy": "2.0"}}]) == [
        "inputs (not recorded in run 2)"
    ]


@pytest.mark.slow
def test_duration_override_is_in_the_scenario_as_run_and_reproduces_it(tmp_path):
    """--duration-s 40 on the paper's case: the default settle_s follows (half of a run
    shorter than 600 s: 20 s), is written, and the written file runs the same run."""
    first = tmp_path / "first"
    res = hil_bench("run", str(PAPER), "--target", "sil", "--duration-s", "40", "--out", str(first))
    assert res.returncode == 1, res.stderr  # 20 s after a start at rest: still off station
    meta = _meta(first)
    assert meta["overrides"] == {"target": "sil", "duration_s": 40.0, "criteria.settle_s": 20.0}
    as_run = load_scenario(first / "scenario.yaml")
    assert (as_run.target, as_run.duration_s, as_run.criteria.settle_s) == ("sil", 40.0, 20.0)
    assert as_run.criteria.to_dict() == meta["criteria"]
    assert as_run.environment == load_scenario(PAPER).environment
    again = tmp_path / "again"
    res = hil_bench("run", str(first / "scenario.yaml"), "--out", str(again))
    assert res.returncode == 1, res.stderr
    assert _meta(again)["criteria"] == meta["criteria"]
    verdicts = [json.loads((f / "summary.json").read_text())["criteria"] for f in (first, again)]
    assert verdicts[0] == verdicts[1]
    a, b = read_run(first).columns, read_run(again).columns
    for name in ("t_s", "vessel.north_m", "vessel.east_m", "load.thrust_y_kn"):
        np.testing.assert_array_equal(a[name], b[name])  # SIL is deterministic to the bit


@pytest.mark.parametrize("settle", [None, "10"])
def test_duration_override_keeps_a_settle_that_fits(tmp_path, settle):
    extra = f"criteria: {{settle_s: {settle}}}\n" if settle else ""
    path = tmp_path / "s.yaml"
    path.write_text(f"extends: {PAPER}\nduration_s: 1200\n{extra}", encoding="utf-8")
    s = override(load_scenario(path), duration_s=900.0)
    assert s.criteria.settle_s == (10.0 if settle else 300.0)
    assert s.overrides == {"duration_s": 900.0}
    assert s.data["duration_s"] == 900.0


def test_duration_override_recomputes_the_default_settle_and_records_it():
    """Issue 12, case 9: ``--duration-s 400`` on the paper's case (at rest, no settle_s
    stated) grades from half the run, 200 s, not the 300 s of its 1200 s, and says so."""
    s = override(load_scenario(PAPER), duration_s=400.0)
    assert s.criteria.settle_s == 200.0
    assert s.overrides == {"duration_s": 400.0, "criteria.settle_s": 200.0}


def test_speed_is_a_link_key_for_a_plc_and_no_key_in_process(tmp_path):
    opcua = load_scenario(ROOT / "scenarios" / "paper_beam_sea_opcua.yaml")
    s = override(opcua, speed=5.0)
    assert s.link["speed"] == 5.0 and s.data["link"]["speed"] == 5.0
    assert s.data["link"]["timeout_s"] == opcua.data["link"]["timeout_s"]  # merged, not replaced
    assert s.overrides == {"link.speed": 5.0}
    in_process = override(load_scenario(PAPER), target="softplc", speed=5.0)
    assert in_process.overrides == {"target": "softplc"}
    # no key: the link speed is the one the softplc target has without --speed
    assert (
        in_process.link["speed"] == override(load_scenario(PAPER), target="softplc").link["speed"]
    )
