"""The FMUs as files (issue 24): fmpy's validation, the bench's names and types, the
system structure's connections, and the errors a user can make."""

from __future__ import annotations

import shutil
import xml.etree.ElementTree as ET

import pytest
import yaml
from clirun import hil_bench
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from hil_bench.fmu.build import PLC_FMU, VESSEL_FMU
from hil_bench.fmu.osp import OSP_FILE, OSP_NAMESPACE
from plc.tags import TAGS_FILE

PAPER = TAGS_FILE.parents[1] / "scenarios" / "paper_beam_sea.yaml"

IEC_TO_FMI = {"REAL": "Real", "BOOL": "Boolean", "INT": "Integer", "UDINT": "Integer"}
"""The FMI type each IEC type of the shipped tag file must have, written out by hand."""


def _raw_tags() -> list[dict]:
    """The shipped tag file's entries, read as plain YAML (not through plc.tags)."""
    return yaml.safe_load(TAGS_FILE.read_text(encoding="utf-8"))["tags"]


def _variables(fmu) -> dict:
    return {v.name: v for v in read_model_description(str(fmu)).modelVariables}


@pytest.mark.parametrize("name", [VESSEL_FMU, PLC_FMU])
def test_fmpy_finds_no_problem(fmu_system, name):
    assert validate_fmu(str(fmu_system / name)) == []


def test_plc_fmu_has_every_tag_by_its_bench_name_or_tag(fmu_system):
    found = _variables(fmu_system / PLC_FMU)
    for t in _raw_tags():
        name = t.get("bench", t["tag"])
        if t.get("runtime") and t["tag"] == "SYS.udiCommFaults":  # a protocol server's
            assert name not in found
            continue
        v = found[name]
        assert v.causality == ("input" if t["dir"] == "to_plc" else "output"), name
        assert v.type == IEC_TO_FMI[t["type"]], name
        assert t["tag"] in v.description


def test_vessel_fmu_takes_the_commands_and_gives_sensors_state_and_power(fmu_system, bench_run):
    found = _variables(fmu_system / VESSEL_FMU)
    for t in _raw_tags():
        bench = t.get("bench", "")
        if t["dir"] == "from_plc" and bench:
            assert found[bench].causality == "input" and found[bench].type == "Real"
        elif t["dir"] == "to_plc" and not bench.startswith("operator."):
            name = bench or t["tag"]  # the heartbeat has no bench name
            assert found[name].causality == "output", name
            assert found[name].type == IEC_TO_FMI[t["type"]], name
    header = (bench_run.folder / "log.csv").read_text(encoding="utf-8").splitlines()[0]
    state = [c for c in header.split(",") if c.split(".")[0] in ("vessel", "load", "thr", "power")]
    assert len(state) == 9 + 9 + 4 * 5 + 2 * 2 + 4  # pose, loads, thrusters, buses, generators
    outputs = [n for n, v in found.items() if v.causality == "output" and n in state]
    assert outputs == state  # every one, in the log's order
    parameters = {n for n, v in found.items() if v.causality == "parameter"}
    assert {"environment.wind.speed_kn", "environment.waves.hs_m", "environment.seed",
            "initial.heading_deg", "dt_s"} <= parameters  # fmt: skip


def test_structure_joins_every_signal_between_the_two_and_sets_the_panel(fmu_system):
    root = ET.parse(fmu_system / OSP_FILE).getroot()
    ns = {"o": OSP_NAMESPACE}
    joins = [
        tuple((v.get("simulator"), v.get("name")) for v in c.findall("o:Variable", ns))
        for c in root.findall("o:Connections/o:VariableConnection", ns)
    ]
    expected = []
    for t in _raw_tags():
        bench = t.get("bench", "")
        if t["dir"] == "from_plc" and bench:
            expected.append((("plc", bench), ("vessel", bench)))
        elif t["dir"] == "to_plc" and not bench.startswith("operator."):
            name = bench or t["tag"]
            expected.append((("vessel", name), ("plc", name)))
    assert joins == expected
    plc = root.find("o:Simulators/o:Simulator[@name='plc']", ns)
    panel = {v.get("variable"): v[0].get("value") for v in plc.findall("o:InitialValues/o:*", ns)}
    assert panel["operator.mode"] == "1"  # auto-position, at the paper's set-point
    assert float(panel["operator.north_m"]) == 0.0
    assert panel["plc.cycle_ms"] == "50"


def test_a_bad_st_is_refused_at_its_line_before_any_fmu_is_written(tmp_path):
    st = tmp_path / "st"
    shutil.copytree(TAGS_FILE.parent / "st", st)
    main = st / "DP_MAIN.st"
    lines = main.read_text(encoding="utf-8").splitlines()
    at = next(k for k, line in enumerate(lines) if line.strip().startswith("END_PROGRAM"))
    lines.insert(at, "    x := ;")
    main.write_text("\n".join(lines) + "\n", encoding="utf-8")
    out = tmp_path / "dp.fmu"
    result = hil_bench("fmu", "plc", "--out", str(out), "--st", str(st))
    assert result.returncode == 2, result.stderr
    assert f"DP_MAIN.st:{at + 1}:" in result.stderr
    assert "Traceback" not in result.stderr and len(result.stderr.strip().splitlines()) == 1
    assert not out.exists()


def test_a_scenario_error_names_its_file_and_key(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(PAPER.read_text(encoding="utf-8").replace("hs_m: 6.2", "hs_m: -6.2"),
                   encoding="utf-8")  # fmt: skip
    result = hil_bench("fmu", "vessel", "--out", str(tmp_path / "v.fmu"), "--scenario", str(bad))
    assert result.returncode == 2
    assert "bad.yaml" in result.stderr and "hs_m" in result.stderr
    assert "Traceback" not in result.stderr
