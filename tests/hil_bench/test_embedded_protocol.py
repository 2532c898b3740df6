"""The embedded soft-PLC over either protocol (``link: protocol``): the child serves only
the one asked for, the bench talks it, and the closed loop holds; another kind's target
refuses the key at its line, and an unknown protocol names the two there are."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from clirun import hil_bench
from textlines import line_of

from dpkit.yamlfile import ParameterError
from hil_bench.runlog import read_run
from hil_bench.scenario import load_scenario

pytestmark = [pytest.mark.network, pytest.mark.wallclock]

SCENARIO = """\
name: embedded_{protocol}
vessel: psv
target: embedded
duration_s: 8
dt_s: 0.05
environment: {{seed: 3}}
initial: {{state: rest}}
setpoint: {{north_m: 0.0, east_m: 0.0, heading_deg: 0.0}}
link: {{protocol: {protocol}}}
plc: {{speed: 4}}
criteria: {{settle_s: 0}}
"""
SERVES = {"modbus": "Modbus TCP 127.0.0.1:", "opcua": "OPC UA opc.tcp://127.0.0.1:"}


@pytest.mark.slow
@pytest.mark.parametrize("protocol", ["modbus", "opcua"])
def test_the_embedded_soft_plc_serves_and_is_run_over_the_protocol_asked(tmp_path, protocol):
    scenario = tmp_path / "s.yaml"
    scenario.write_text(SCENARIO.format(protocol=protocol), encoding="utf-8")
    out = hil_bench("run", str(scenario), "--out", str(tmp_path / "run"))
    assert out.returncode in (0, 1), out.stdout + out.stderr  # graded (a loaded CI may be late)
    banner = (tmp_path / "run" / "softplc.log").read_text(encoding="utf-8").splitlines()[0]
    served = banner.split("; serving ", 1)[1]
    other = next(p for p in SERVES if p != protocol)
    assert SERVES[protocol] in served and SERVES[other] not in served, banner
    run = read_run(tmp_path / "run")
    assert run.columns["t_s"][-1] >= 7.9  # to its end
    beats = run.columns["plc.GVL_IO.udiPlcHeartbeat"]
    # read over the protocol: the PLC's scan count rising (160 scans of 50 ms in 8 s, fewer
    # where a loaded machine makes the child late)
    assert np.all(np.diff(beats) >= 0) and beats[-1] - beats[0] >= 20


def _refused(tmp_path: Path, text: str) -> str:
    path = tmp_path / "s.yaml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ParameterError) as err:
        load_scenario(path)
    return str(err.value)


def test_protocol_is_an_option_of_the_embedded_target_only(tmp_path):
    text = SCENARIO.format(protocol="modbus").replace("target: embedded", "target: sil")
    message = _refused(tmp_path, text)
    assert message.startswith(f"{tmp_path / 's.yaml'}:{line_of(text, 'link:')}: link.protocol")
    assert "only embedded targets take it" in message


def test_an_unknown_protocol_is_refused_naming_the_two(tmp_path):
    text = SCENARIO.format(protocol="profinet")
    message = _refused(tmp_path, text)
    assert message.startswith(f"{tmp_path / 's.yaml'}:{line_of(text, 'link:')}: link.protocol")
    assert "opcua" in message and "modbus" in message
