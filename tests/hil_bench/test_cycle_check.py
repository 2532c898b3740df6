"""The scenario's task cycle against the regulator's GVL_PAR.rCycleS (0.05 s, params.yaml's
cycle_s): refused when a scenario is read (shipped ST), when the in-process SIL-ST link
compiles another ST, and when the embedded soft-PLC starts on it."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from clirun import hil_bench

from dpkit.yamlfile import ParameterError
from hil_bench.links import SoftPlcLink
from hil_bench.scenario import load_scenario
from plc.cycle import CycleMismatchError
from plc.softplc.task import TaskConfig
from plc.tags import load_tags

ST_DIR = Path(__file__).resolve().parents[2] / "plc" / "st"
BASE = "name: cycle\nvessel: psv\nduration_s: 5\ndt_s: 0.05\n"


def _scenario(tmp_path: Path, body: str) -> Path:
    path = tmp_path / "cycle.yaml"
    path.write_text(BASE + body, encoding="utf-8")
    return path


@pytest.mark.parametrize("target", ["sil", "softplc", "embedded"])
def test_a_scenario_with_another_cycle_is_refused_naming_both(tmp_path, target) -> None:
    path = _scenario(tmp_path, f"target: {target}\nplc:\n  cycle_ms: 100\n")
    with pytest.raises(ParameterError) as exc:
        load_scenario(path)
    msg = str(exc.value)
    assert msg.startswith(f"{path}:7: plc.cycle_ms: ")
    assert "is 100 ms but GVL_PAR.rCycleS (plc/params.yaml) is 0.05 s" in msg


def test_the_regulators_own_cycle_and_a_network_plc_load(tmp_path) -> None:
    assert load_scenario(_scenario(tmp_path, "target: softplc\nplc: {cycle_ms: 50}\n"))
    # a network PLC's GVL_PAR is its own: not known when the scenario is read
    url = "target: opc.tcp://127.0.0.1:4840/dp\nplc: {cycle_ms: 100}\n"
    assert load_scenario(_scenario(tmp_path, url)).plc.cycle_ms == 100


def test_softplc_link_refuses_another_cycle() -> None:
    tags = load_tags()
    SoftPlcLink(tags, TaskConfig(cycle_ms=50)).close()
    with pytest.raises(CycleMismatchError, match=r"plc\.cycle_ms is 20 ms.*GVL_PAR\.rCycleS"):
        SoftPlcLink(tags, TaskConfig(cycle_ms=20))


def test_another_st_is_checked_when_it_starts(tmp_path) -> None:
    """A copy of the ST is not known to the scenario reader: SIL-ST in process and the
    embedded soft-PLC refuse it when they compile it, and the run says why."""
    shutil.copytree(ST_DIR, tmp_path / "st")
    body = "plc: {cycle_ms: 100, st: st}\n"
    for target in ("softplc", "embedded"):
        path = _scenario(tmp_path, f"target: {target}\n{body}")
        assert load_scenario(path).st_path == tmp_path / "st"
        res = hil_bench("run", str(path), "--out", str(tmp_path / target), timeout=120)
        assert res.returncode != 0, res.stdout + res.stderr
        assert "Traceback" not in res.stdout + res.stderr
        assert "is 100 ms but GVL_PAR.rCycleS is 0.05 s" in res.stdout + res.stderr, target
