"""hil-bench suite on dask.distributed (issue 15): through a real scheduler and worker on
loopback, a network PLC held by one run at a time, and Ctrl-C keeping the cases done."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from clirun import ROOT, hil_bench
from daskcluster import dask_cluster
from liveruns import scenario_file

from hil_bench.local_plc import softplc
from hil_bench.scenario import load_scenario
from hil_bench.suite import run_suite
from hil_bench.targets import target_of

CALM_BOX = ROOT / "scenarios" / "calm_box.yaml"
PAPER = ROOT / "scenarios" / "paper_beam_sea.yaml"


def _hold(folder: Path, name: str, duration_s: float = 60.0) -> Path:
    """Calm water in SIL: it passes."""
    path = folder / f"{name}.yaml"
    path.write_text(f"extends: {CALM_BOX}\nname: {name}\ntarget: sil\nduration_s: "
                    f"{duration_s}\ncriteria: {{settle_s: 30}}\ntimeline: []\n")  # fmt: skip
    return path


def _tiny_limit(folder: Path, name: str) -> Path:
    """The paper's case in SIL with a 1 cm position limit: it cannot pass."""
    path = folder / f"{name}.yaml"
    path.write_text(f"extends: {PAPER}\nname: {name}\ntarget: sil\nduration_s: 100\n"
                    "criteria: {settle_s: 50, position_max_m: 0.01}\n")  # fmt: skip
    return path


def _verdicts(junit: Path) -> dict[str, str]:
    out = {}
    for case in ET.parse(junit).getroot().iter("testcase"):
        failed = case.find("failure") is not None or case.find("error") is not None
        out[case.get("name")] = "failed" if failed else "ok"
    return out


def test_a_plc_is_known_by_its_host():
    assert target_of("sil").plc_host() is None and target_of("softplc").plc_host() is None
    assert target_of("embedded").plc_host() is None
    assert target_of("modbus://127.0.0.1:5020").plc_host() == "127.0.0.1"
    # the same PLC's other server
    assert target_of("opc.tcp://127.0.0.1:4840/dp").plc_host() == "127.0.0.1"
    assert target_of("opc.tcp://LOCALHOST:4840/dp").plc_host() == "127.0.0.1"


@pytest.mark.slow
@pytest.mark.network
def test_a_suite_through_a_real_scheduler_and_worker(tmp_path):
    """hil-bench suite --scheduler against `dask scheduler` and `dask worker` on loopback:
    the verdicts each case must have, in JUnit and the run folders, and the scheduler's
    own record of the scenario tasks it ran."""
    from distributed import Client

    cases = tmp_path / "cases"
    cases.mkdir()
    _hold(cases, "a_hold")
    _tiny_limit(cases, "b_tiny_limit")
    junit = tmp_path / "junit.xml"
    with dask_cluster(tmp_path, 1) as (address, _):
        res = hil_bench("suite", str(cases), "--scheduler", address, "--out",
                        str(tmp_path / "runs"), "--junit", str(junit), timeout=600)  # fmt: skip
        with Client(address, timeout="10s") as client:
            finished = client.run_on_scheduler(  # tasks that ever reached memory, by prefix
                lambda dask_scheduler: {
                    p: tp.state_counts["memory"] for p, tp in dask_scheduler.task_prefixes.items()
                }
            )
    assert res.returncode == 1, res.stdout + res.stderr
    assert _verdicts(junit) == {"a_hold [sil]": "ok", "b_tiny_limit [sil]": "failed"}
    assert finished.get("scenario") == 2, finished
    for k, name in enumerate(("a_hold", "b_tiny_limit")):
        assert (tmp_path / "runs" / f"{k:02d}-{name}" / "summary.json").exists()


@pytest.mark.slow
@pytest.mark.network
@pytest.mark.wallclock
def test_two_scenarios_against_one_network_plc_never_overlap(tmp_path):
    """Two scenarios against one soft-PLC (one through each of its servers) on a cluster
    of two workers: one run ends before the other starts, and both ran to their end
    against it. (Whether a loaded machine kept the link fresh is not what this tests.)"""
    with softplc("--speed", "5") as plc:
        paths = [
            scenario_file(tmp_path, f"opc.tcp://127.0.0.1:{plc['opcua']}/dp", 30.0, "a_opcua",
                          ", timeout_s: 0.1"),
            scenario_file(tmp_path, f"modbus://127.0.0.1:{plc['modbus']}", 30.0, "b_modbus",
                          ", timeout_s: 0.1"),
        ]  # fmt: skip
        results = run_suite([load_scenario(p) for p in paths], tmp_path / "runs", workers=2)
    for case in results:
        summary = json.loads((Path(case.folder) / "summary.json").read_text())
        assert case.verdict != "BROKEN" and summary["complete"], case.message
        assert summary["mode"] == "HIL"
    first, second = sorted(results, key=lambda c: c.start_unix_s)
    assert first.start_unix_s < first.end_unix_s <= second.start_unix_s < second.end_unix_s


@pytest.mark.slow
def test_ctrl_c_keeps_the_cases_done(tmp_path):
    """SIGINT after the first of three cases: exit 130, that case in the table and the
    JUnit, its run folder whole, no traceback."""
    cases = tmp_path / "cases"
    cases.mkdir()
    _hold(cases, "a_short", 40.0)
    _hold(cases, "b_long", 3600.0)
    _hold(cases, "c_never", 3600.0)
    junit = tmp_path / "junit.xml"
    runs = tmp_path / "runs"
    suite = subprocess.Popen(
        [sys.executable, "-m", "hil_bench.cli", "suite", str(cases), "--workers", "1",
         "--out", str(runs), "--junit", str(junit)],
        cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        env={**os.environ, "COLUMNS": "1000"},
    )  # fmt: skip
    try:
        deadline = time.monotonic() + 300
        while not (runs / "01-b_long" / "log.csv").exists():  # one worker: a_short is done
            assert suite.poll() is None, suite.communicate()
            assert time.monotonic() < deadline
            time.sleep(0.2)
        time.sleep(2.0)  # a_short's result with the client
        suite.send_signal(signal.SIGINT)
        stdout, stderr = suite.communicate(timeout=120)
    finally:
        if suite.poll() is None:
            suite.kill()
            suite.communicate()
    assert suite.returncode == 130, stdout + stderr
    assert "Traceback" not in stderr
    assert "1 of 3 scenarios done" in stderr
    assert _verdicts(junit) == {"a_short [sil]": "ok"}
    assert "a_short" in stdout and "PASS" in stdout
    assert not (runs / "02-c_never").exists()


@pytest.mark.parametrize(
    "command",
    [["suite", "scenarios/calm_box.yaml"], ["capability", "--method", "time-domain"]],
)
def test_a_scheduler_that_is_no_address_is_one_line(tmp_path, command):
    done = hil_bench(*command, "--scheduler", "nowhere", "--out", str(tmp_path / "out"))
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == [
        "error: --scheduler nowhere: expected tcp://HOST:PORT or serial "
        "(missing port number in address 'nowhere')"
    ]
