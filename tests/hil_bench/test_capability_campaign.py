"""Time-domain capability campaigns (issue 15): serial, LocalCluster, resumed, and on a real
dask cluster that loses a worker midway, all give the same numbers.

The campaign is tiny: two steps (nearly calm; 60 m/s, Hs 16 m and 3 m/s of current, which
no PSV holds within 5 m), four headings, 30 s trials after a 20 s pre-roll.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from clirun import ROOT, hil_bench
from daskcluster import dask_cluster

TABLE = """name: two
steps:
  - {number: 1, wind_m_s: 1.5, hs_m: 0.1, tp_s: 3.5, current_m_s: 0.25}
  - {number: 2, wind_m_s: 60.0, hs_m: 16.0, tp_s: 14.0, current_m_s: 3.0}
"""


def campaign_args(tmp: Path, out: Path, *extra: str) -> list[str]:
    table = tmp / "two.yaml"
    table.write_text(TABLE)
    return [
        "capability", "--method", "time-domain", "--table", str(table),
        "--headings-step", "90", "--cases", "intact", "--duration-s", "30",
        "--preroll-s", "20", "--criteria", "l3-secondary", "--out", str(out), *extra,
    ]  # fmt: skip


def numbers(out: Path) -> tuple[list[int], list[tuple]]:
    """The capability numbers and every trial's (id, step, passed, max position error)."""
    doc = json.loads((out / "capability.json").read_text())
    runs = [(r["id"], r["step"], r["passed"], r["position_max_m"]) for r in doc["runs"]]
    return doc["cases"]["intact"]["number"], runs


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("serial")
    r = hil_bench(*campaign_args(tmp, tmp / "out", "--scheduler", "serial"), timeout=900)
    assert r.returncode == 0, r.stderr
    return tmp / "out", numbers(tmp / "out")


@pytest.mark.slow
def test_each_limit_holds_and_the_step_above_fails(serial):
    out, (number, _) = serial
    assert number == [1, 1, 1, 1]
    doc = json.loads((out / "capability.json").read_text())
    for i, h in enumerate(doc["headings_deg"]):
        mine = [r for r in doc["runs"] if r["heading_deg"] == h]
        at = [r["passed"] for r in mine if r["step"] == number[i]]
        above = [r["passed"] for r in mine if r["step"] == number[i] + 1]
        assert at and all(at), h
        assert above and not any(above), h
        for r in mine:  # the point at the limit opens as a normal report; no other is drawn
            assert (out / r["folder"] / "summary.json").exists()
            limiting = r["step"] == max(number[i], 1)
            assert (out / r["folder"] / "report.html").exists() == limiting, r
    assert doc["cases"]["intact"]["limiting_wind_m_s"] == [1.5] * 4


@pytest.mark.slow
def test_any_other_trial_is_drawn_on_demand(serial):
    """A trial the page does not link has its log and summary: ``hil-bench report`` draws
    it as a normal report."""
    out, (number, _) = serial
    doc = json.loads((out / "capability.json").read_text())
    other = next(r for r in doc["runs"] if r["step"] == number[0] + 1)
    folder = out / other["folder"]
    assert not (folder / "report.html").exists()
    drawn = hil_bench("report", str(folder), timeout=300)
    assert drawn.returncode in (0, 1), drawn.stderr  # the step above the limit fails
    assert "<html" in (folder / "report.html").read_text()


@pytest.mark.slow
def test_local_cluster_and_a_resume_give_the_serial_numbers(serial, tmp_path):
    _, expected = serial
    out = tmp_path / "out"
    r = hil_bench(*campaign_args(tmp_path, out, "--workers", "2"), timeout=900)
    assert r.returncode == 0, r.stderr
    assert numbers(out) == expected
    # lose two trials as a crash would: one folder whole, one without its trial.json
    trials = sorted((out / "trials").iterdir())
    kept = {p.name: (p / "trial.json").stat().st_mtime_ns for p in trials[2:]}
    shutil.rmtree(trials[0])
    (trials[1] / "trial.json").unlink()
    r = hil_bench(*campaign_args(tmp_path, out, "--scheduler", "serial"), timeout=900)
    assert r.returncode == 0, r.stderr
    assert numbers(out) == expected
    for name, mtime in kept.items():  # the trials on disk were read back, not run again
        assert (out / "trials" / name / "trial.json").stat().st_mtime_ns == mtime
    assert (trials[0] / "trial.json").exists() and (trials[1] / "trial.json").exists()


@pytest.mark.slow
@pytest.mark.network
def test_a_real_cluster_that_loses_a_worker_gives_the_same_numbers(serial, tmp_path):
    _, expected = serial
    out = tmp_path / "out"
    with dask_cluster(tmp_path, 2) as (address, cluster):
        campaign = subprocess.Popen(
            [sys.executable, "-m", "hil_bench.cli",
             *campaign_args(tmp_path, out, "--scheduler", address)],
            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
            env={**os.environ, "COLUMNS": "1000"},
        )  # fmt: skip
        try:
            deadline = time.monotonic() + 600
            while not list((out / "trials").glob("*/trial.json")):  # midway: one trial is in
                assert campaign.poll() is None, campaign.communicate()
                assert time.monotonic() < deadline
                time.sleep(0.2)
            os.killpg(cluster[1].pid, signal.SIGKILL)
            cluster[1].wait()
            _, stderr = campaign.communicate(timeout=900)
        finally:
            if campaign.poll() is None:
                campaign.kill()
                campaign.communicate()
    assert campaign.returncode == 0, stderr
    assert numbers(out) == expected
    assert len(list((out / "trials").glob("*/trial.json"))) == 8


@pytest.mark.slow
def test_ctrl_c_keeps_what_is_done_and_a_rerun_completes(serial, tmp_path):
    _, expected = serial
    out = tmp_path / "out"
    args = campaign_args(tmp_path, out, "--scheduler", "serial")
    campaign = subprocess.Popen(
        [sys.executable, "-m", "hil_bench.cli", *args], cwd=ROOT, stdout=subprocess.PIPE,
        stderr=subprocess.PIPE, text=True, env={**os.environ, "COLUMNS": "1000"},
    )  # fmt: skip
    try:
        deadline = time.monotonic() + 600
        while not list((out / "trials").glob("*/trial.json")):
            assert campaign.poll() is None, campaign.communicate()
            assert time.monotonic() < deadline
            time.sleep(0.1)
        campaign.send_signal(signal.SIGINT)
        stdout, stderr = campaign.communicate(timeout=300)
    finally:
        if campaign.poll() is None:
            campaign.kill()
    assert campaign.returncode == 130, stderr
    assert "run the same command again to resume" in stdout
    assert "Traceback" not in stderr
    done = {p.parent.name for p in (out / "trials").glob("*/trial.json")}
    assert 1 <= len(done) < 8
    assert not (out / "capability.json").exists()
    r = hil_bench(*args, timeout=900)
    assert r.returncode == 0, r.stderr
    assert numbers(out) == expected
