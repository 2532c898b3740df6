"""Security by default, as SECURITY.md states it: loopback binds, a warning for Modbus off
loopback, safe YAML for every file a user hands the product, private keys at mode 0600,
and a scenario that cannot make the bench write outside its run folder."""

from __future__ import annotations

import argparse
import dataclasses
import inspect
import io
import stat
from pathlib import Path
from urllib.parse import urlparse

import pytest
from clirun import hil_bench
from rich.console import Console

from dpkit.certs import ensure_certificate
from dpkit.yamlfile import ParameterError
from hil_bench.certs import ensure_client_certificate
from hil_bench.scenario import load_scenario
from hil_bench.session import run_scenario
from plc.softplc import cli as softplc_cli
from plc.softplc.modbus_server import ModbusServer
from plc.softplc.opcua_server import OpcUaServer

pytestmark = [pytest.mark.network]

ROOT = Path(__file__).resolve().parents[2]
CALM_BOX = ROOT / "scenarios" / "calm_box.yaml"
EXPLOIT = "!!python/object/apply:os.system ['touch {marker}']"


def _plc_args(*argv: str) -> argparse.Namespace:
    parser = argparse.ArgumentParser()
    softplc_cli.add_arguments(parser)
    return parser.parse_args(list(argv))


def test_every_listening_socket_defaults_to_loopback():
    config = softplc_cli.config_from_args(_plc_args(), Console(file=io.StringIO()))
    assert config.modbus == ("127.0.0.1", 5020)
    assert urlparse(config.opcua).hostname == "127.0.0.1"
    # the servers' own defaults, for library use
    assert inspect.signature(ModbusServer).parameters["host"].default == "127.0.0.1"
    endpoint = inspect.signature(OpcUaServer).parameters["endpoint"].default
    assert urlparse(endpoint).hostname == "127.0.0.1"


@pytest.mark.parametrize(
    ("modbus", "warned"), [("127.0.0.1:5020", False), ("0.0.0.0:5020", True), ("off", False)]
)
def test_modbus_beyond_loopback_is_warned_and_can_be_switched_off(modbus, warned):
    out = io.StringIO()
    config = softplc_cli.config_from_args(_plc_args("--modbus", modbus), Console(file=out))
    assert ("no authentication" in out.getvalue()) == warned
    assert (config.modbus is None) == (modbus == "off")


def test_private_keys_are_made_readable_by_their_owner_only(tmp_path):
    client = ensure_client_certificate(pki_dir=tmp_path / "bench")
    server = ensure_certificate(
        tmp_path / "plc" / "cert.der", tmp_path / "plc" / "key.pem", "urn:test:plc", "plc",
        server=True,
    )  # fmt: skip
    for key in (client.key_path, server.key_path):
        assert stat.S_IMODE(Path(key).stat().st_mode) == 0o600, key


@pytest.mark.parametrize("where", ["scenario", "tags", "vessel"])
def test_yaml_that_would_run_code_is_refused_and_runs_nothing(tmp_path, where):
    marker = tmp_path / "pwned"
    exploit = EXPLOIT.format(marker=marker)
    scenario = tmp_path / "case.yaml"
    body = f"extends: {CALM_BOX}\nname: safe\n"
    if where == "scenario":
        body += f"description: {exploit}\n"
    elif where == "tags":
        (tmp_path / "tags.yaml").write_text(f"tags: {exploit}\n")
        body += "link: {tags: tags.yaml}\n"
    else:
        (tmp_path / "boat.yaml").write_text(f"name: {exploit}\n")
        body += "vessel: boat.yaml\n"
    scenario.write_text(body)
    res = hil_bench("validate", str(scenario))
    assert res.returncode == 2, res.stdout + res.stderr
    assert "Traceback" not in res.stderr and "python/object" in res.stderr
    assert not marker.exists()


def test_a_scenario_name_cannot_lead_the_run_folder_out_of_runs(tmp_path, monkeypatch):
    """The folder name comes from the scenario's name: a file's name with a separator is
    refused at its line, and one made otherwise (a program's Scenario) is defused."""
    case = tmp_path / "case.yaml"
    text = (f"extends: {CALM_BOX}\nname: ../../../escaped\ntarget: sil\n"
            "duration_s: 4\ncriteria: {settle_s: 1}\ntimeline: []\n")  # fmt: skip
    case.write_text(text)
    with pytest.raises(ParameterError, match=r"case\.yaml:2: name: must not hold '/'"):
        load_scenario(case)
    case.write_text(text.replace("../../../escaped", "escaped"))
    scenario = dataclasses.replace(load_scenario(case), name="../../../escaped")
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    result = run_scenario(scenario, report=False)
    runs = (work / "runs").resolve()
    assert result.folder.resolve().parent == runs
    assert sorted(p.name for p in tmp_path.iterdir()) == ["case.yaml", "work"]
    assert sorted(p.name for p in work.iterdir()) == ["runs"]


@pytest.mark.parametrize("key", ["certificate", "private_key", "server_certificate"])
def test_a_scenario_names_certificates_it_never_makes_them(tmp_path, key):
    """The bench makes its own key pair only in its PKI folder; a scenario that names a
    missing file (anywhere, e.g. outside its run folder) is refused and nothing is made."""
    target = tmp_path / "elsewhere" / "made.pem"
    case = tmp_path / "case.yaml"
    link = f"{{security: 'Basic256Sha256,SignAndEncrypt', {key}: {target}}}"
    case.write_text(
        f"extends: {CALM_BOX}\nname: certs\ntarget: opc.tcp://127.0.0.1:4840/dp\nlink: {link}\n"
    )
    res = hil_bench("validate", str(case))
    assert res.returncode == 2, res.stdout + res.stderr
    assert f"link.{key}" in res.stderr and "no such file" in res.stderr
    assert not target.parent.exists()
