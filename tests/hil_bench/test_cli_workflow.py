"""The command line as an engineer and a CI job use it, in real subprocesses: exit statuses,
JUnit XML, the suite, and the SIL-against-SIL-ST comparison."""

from __future__ import annotations

import base64
import json
import os
import re
import signal
import socket
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from clirun import hil_bench

ROOT = Path(__file__).resolve().parents[2]
PAPER = ROOT / "scenarios" / "paper_beam_sea.yaml"
CALM_BOX = ROOT / "scenarios" / "calm_box.yaml"
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _lines(text: str) -> list[str]:
    return [line for line in text.splitlines() if line.strip()]


def _calm(folder: Path, name: str, extra: str = "", duration_s: float = 120.0) -> Path:
    """A short calm-water case: the box file with its own name, duration and timeline."""
    path = folder / f"{name}.yaml"
    path.write_text(
        f"extends: {CALM_BOX}\nname: {name}\ntarget: sil\nduration_s: {duration_s}\n"
        f"criteria: {{settle_s: 60}}\n{extra or 'timeline: []'}\n",
        encoding="utf-8",
    )
    return path


def _tiny_limit(folder: Path, name: str = "tiny_limit") -> Path:
    """The paper's case in SIL with a 1 cm position limit: it cannot pass."""
    path = folder / f"{name}.yaml"
    path.write_text(
        f"extends: {PAPER}\nname: {name}\ntarget: sil\nduration_s: 150\n"
        "criteria: {settle_s: 50, position_max_m: 0.01}\n",
        encoding="utf-8",
    )
    return path


def _junit(path: Path) -> ET.Element:
    root = ET.parse(path).getroot()
    assert root.tag == "testsuites"
    return root


def _counts(node: ET.Element) -> tuple[int, int, int]:
    return int(node.get("tests")), int(node.get("failures")), int(node.get("errors"))


def _check_counts(root: ET.Element) -> None:
    """The counts the document claims are the cases it holds."""
    cases = root.findall(".//testcase")
    failures = sum(c.find("failure") is not None for c in cases)
    errors = sum(c.find("error") is not None for c in cases)
    assert _counts(root) == (len(cases), failures, errors)
    for suite in root.findall("testsuite"):
        assert _counts(suite) == _counts(root)


# ------------------------------------------------------------------ exit statuses
def test_run_passing_case_exits_0_and_writes_junit(tmp_path):
    out, junit = tmp_path / "run", tmp_path / "junit.xml"
    res = hil_bench("run", str(PAPER), "--target", "softplc", "--duration-s", "300",
               "--out", str(out), "--junit", str(junit))  # fmt: skip
    assert res.returncode == 0, res.stdout + res.stderr
    assert "verdict: PASS" in res.stdout
    summary = json.loads((out / "summary.json").read_text())
    assert summary["verdict"] == "PASS" and summary["complete"] is True
    assert summary["target"] == "softplc" and summary["mode"] == "SIL-ST"
    assert summary["simulated_s"] == pytest.approx(300.0)
    for name in ("scenario.yaml", "run.json", "log.csv", "events.csv", "report.html"):
        assert (out / name).is_file(), name
    meta = json.loads((out / "run.json").read_text())
    # the default settle_s (half of a run shorter than 600 s) followed the duration
    overrides = {"target": "softplc", "duration_s": 300.0, "criteria.settle_s": 150.0}
    assert meta["overrides"] == overrides
    root = _junit(junit)
    assert _counts(root) == (1, 0, 0)
    _check_counts(root)
    (case,) = root.findall(".//testcase")
    assert case.get("name") == "paper_beam_sea [softplc]"
    assert "verdict PASS" in case.find("system-out").text


def test_run_failing_case_exits_1_and_junit_has_the_failure(tmp_path):
    case_file = _tiny_limit(tmp_path)
    out, junit = tmp_path / "run", tmp_path / "junit.xml"
    res = hil_bench("run", str(case_file), "--out", str(out), "--junit", str(junit))
    assert res.returncode == 1, res.stdout + res.stderr
    assert "verdict: FAIL" in res.stdout
    assert "Traceback" not in res.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["verdict"] == "FAIL"
    rows = {r["name"]: r for r in summary["criteria"]}
    assert rows["position_max_m"]["limit"] == 0.01
    assert rows["position_max_m"]["value"] > 0.01
    assert rows["position_max_m"]["passed"] is False
    root = _junit(junit)
    assert _counts(root) == (1, 1, 0)
    _check_counts(root)
    failure = root.find(".//testcase/failure")
    assert failure.get("type") == "FAIL"
    assert "position_max_m" in failure.get("message")


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["run", "{bad}"], ["{bad}:3: speeed: unknown key"]),
        (["run", "{missing}"], ["nope.yaml"]),
        (["run", str(PAPER), "--target", "plc9000"], ["--target", "plc9000"]),
        (["run", str(PAPER), "--target", "softplc", "--speed", "0"], ["--speed"]),
        (["run", str(CALM_BOX), "--duration-s", "300"], ["--duration-s 300", "500 s"]),
        (["suite", "{empty}"], ["no scenario files"]),
        (["report", "{empty}"], ["{empty}", "not a run folder"]),
    ],
    ids=[
        "bad-file",
        "missing-file",
        "bad-target",
        "bad-speed",
        "event-past-end",
        "empty-suite",
        "report-not-a-run",
    ],
)
def test_bad_input_exits_2_with_one_line(tmp_path, args, words):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\ntarget: sil\nspeeed: 3\nduration_s: 10\n")
    (tmp_path / "empty").mkdir()
    subs = {"{bad}": str(bad), "{missing}": str(tmp_path / "nope.yaml"),
            "{empty}": str(tmp_path / "empty")}  # fmt: skip
    args = [subs.get(a, a) for a in args]
    words = [w.replace("{bad}", str(bad)).replace("{empty}", subs["{empty}"]) for w in words]
    out = [] if args[0] == "report" else ["--out", str(tmp_path / "out")]
    res = hil_bench(*args, *out)
    assert res.returncode == 2, res.stdout + res.stderr
    assert "Traceback" not in res.stderr
    lines = _lines(res.stderr)
    assert len(lines) == 1, res.stderr
    for w in words:
        assert w in lines[0]
    assert not (tmp_path / "out").exists(), "nothing runs on bad input"


@pytest.mark.network
def test_no_plc_at_the_address_exits_3(tmp_path):
    """Nothing listens on 127.0.0.1:9: the run is broken, said in one line naming it."""
    res = hil_bench("run", str(PAPER), "--target", "modbus://127.0.0.1:9", "--duration-s", "60",
               "--out", str(tmp_path / "run"))  # fmt: skip
    assert res.returncode == 3, res.stdout + res.stderr
    assert "Traceback" not in res.stderr
    lines = _lines(res.stderr)
    assert len(lines) == 1, res.stderr
    assert "127.0.0.1:9" in lines[0]
    assert "verdict" not in res.stdout


@pytest.mark.wallclock
def test_sigterm_stops_a_run_with_130_graded_as_far_as_it_got(tmp_path):
    out = tmp_path / "run"
    case_file = _calm(tmp_path, "long_calm", duration_s=1000.0)
    proc = subprocess.Popen(
        [sys.executable, "-m", "hil_bench.cli", "run", str(case_file), "--speed", "20",
         "--out", str(out)],
        cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        env={**os.environ, "COLUMNS": "1000"},
    )  # fmt: skip
    try:
        deadline = time.monotonic() + 120.0
        log = out / "log.csv"
        while not log.exists() or log.read_text().count("\n") < 50:
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline
            time.sleep(0.05)
        proc.send_signal(signal.SIGTERM)
        stdout, stderr = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 130, stdout + stderr
    assert "Traceback" not in stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] is False
    assert summary["verdict"] == "INCOMPLETE"
    assert 0.0 < summary["simulated_s"] < 1000.0
    events = (out / "events.csv").read_text()
    assert "run_stopped" in events and "run_end" not in events


# ------------------------------------------------------------------ suite and JUnit
@pytest.mark.slow
def test_suite_junit_counts_the_failure(tmp_path):
    """Two passing short cases and one failing: exit 1, JUnit tests=3 failures=1 errors=0."""
    folder = tmp_path / "cases"
    folder.mkdir()
    _calm(folder, "a_hold")
    _calm(folder, "b_step", "timeline:\n  - {at_s: 30, event: setpoint, north_m: 5.0}")
    _tiny_limit(folder, "c_tiny_limit")
    junit = tmp_path / "ci" / "junit.xml"
    res = hil_bench("suite", str(folder), "--workers", "2", "--out", str(tmp_path / "runs"),
               "--junit", str(junit))  # fmt: skip
    assert res.returncode == 1, res.stdout + res.stderr
    root = _junit(junit)
    assert _counts(root) == (3, 1, 0)
    _check_counts(root)
    verdicts = {}
    for case in root.findall(".//testcase"):
        name = case.get("name").removesuffix(" [sil]")
        verdicts[name] = "FAIL" if case.find("failure") is not None else "ok"
    assert verdicts == {"a_hold": "ok", "b_step": "ok", "c_tiny_limit": "FAIL"}
    for k, name in enumerate(("a_hold", "b_step", "c_tiny_limit")):
        summary = json.loads((tmp_path / "runs" / f"{k:02d}-{name}" / "summary.json").read_text())
        assert summary["verdict"] == ("FAIL" if name == "c_tiny_limit" else "PASS")


@pytest.mark.slow
@pytest.mark.network
def test_suite_with_a_broken_case_exits_3_and_junit_counts_an_error(tmp_path):
    folder = tmp_path / "cases"
    folder.mkdir()
    _calm(folder, "a_hold")
    (folder / "b_nowhere.yaml").write_text(
        f"extends: {CALM_BOX}\nname: b_nowhere\ntarget: modbus://127.0.0.1:9\n"
        "duration_s: 60\ncriteria: {settle_s: 30}\ntimeline: []\n"
    )
    junit = tmp_path / "junit.xml"
    res = hil_bench("suite", str(folder), "--out", str(tmp_path / "runs"), "--junit", str(junit))
    assert res.returncode == 3, res.stdout + res.stderr
    assert "Traceback" not in res.stderr
    root = _junit(junit)
    assert _counts(root) == (2, 0, 1)
    _check_counts(root)
    error = root.find(".//testcase/error")
    assert "127.0.0.1:9" in error.get("message")


# ------------------------------------------------------------------ compare
@pytest.mark.slow
def test_compare_sil_against_softplc(tmp_path):
    """The same short case in SIL and SIL-ST: `compare` prints the criteria rows of both
    and writes compare.html with its figures."""
    case_file = _calm(tmp_path, "box_step", "timeline:\n  - {at_s: 30, event: setpoint, "
                      "east_m: 5.0}")  # fmt: skip
    runs = []
    for target in ("sil", "softplc"):
        out = tmp_path / target
        res = hil_bench("run", str(case_file), "--target", target, "--out", str(out))
        assert res.returncode == 0, res.stdout + res.stderr
        runs.append(out)
    res = hil_bench("compare", *(str(r) for r in runs))
    assert res.returncode == 0, res.stdout + res.stderr
    assert "Traceback" not in res.stderr
    page = runs[0] / "compare.html"
    assert page.is_file()
    assert str(page) in res.stdout.replace("\n", "")
    summaries = [json.loads((r / "summary.json").read_text()) for r in runs]
    assert [s["mode"] for s in summaries] == ["SIL", "SIL-ST"]
    for row in summaries[0]["criteria"]:
        line = next(
            (x for x in res.stdout.splitlines() if re.search(rf"\b{row['name']}\b", x)), None
        )
        assert line is not None, (row["name"], res.stdout)
    assert "SIL-ST" in res.stdout
    html = page.read_text(encoding="utf-8")
    images = re.findall(r'<img[^>]*src="data:image/png;base64,([^"]+)"', html)
    assert images
    for b64 in images:
        assert base64.b64decode(b64, validate=True).startswith(PNG_MAGIC)


def test_a_link_password_stays_out_of_the_run_folder(tmp_path):
    """The scenario as run is in the folder, but not the OPC UA password it names. The
    port is bound and not listening, so the PLC refuses at once: the run breaks (3) after
    writing the folder."""
    with socket.socket() as closed:
        closed.bind(("127.0.0.1", 0))
        case = tmp_path / "secret.yaml"
        case.write_text(
            f"extends: {PAPER}\nname: secret\nduration_s: 20\n"
            f"target: 'opc.tcp://127.0.0.1:{closed.getsockname()[1]}/dp'\n"
            "link: {speed: 1, username: operator, password: s3cret-Pa55}\n"
        )
        out = hil_bench("run", str(case), "--out", str(tmp_path / "run"))
    assert out.returncode == 3, out.stdout + out.stderr
    assert "password: <not recorded>" in (tmp_path / "run" / "scenario.yaml").read_text()
    written = "".join(f.read_text(errors="replace") for f in (tmp_path / "run").iterdir())
    assert "s3cret-Pa55" not in written
    assert "username: operator" in (tmp_path / "run" / "scenario.yaml").read_text()
