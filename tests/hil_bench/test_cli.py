"""The hil-bench command line, run as a user runs it (a real subprocess)."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest
from clirun import hil_bench

ROOT = Path(__file__).resolve().parents[2]


def test_simulate_paper_case_prints_mean_loads():
    """The summary's mean sway load is the sum of the reference budget, about −855 kN."""
    out = hil_bench("simulate", "scenarios/paper_beam_sea.yaml", "--duration-s", "20")
    assert out.returncode == 0, out.stderr
    m = re.search(r"mean environment load X / Y\s*│\s*(-?[\d.]+) kN / (-?[\d.]+) kN", out.stdout)
    assert m, out.stdout
    sway_kn = float(m.group(2))
    # waves 704 + wind ~50 + current ~100 kN, from starboard: to port
    assert -900 < sway_kn < -800


def test_bad_scenario_exits_2_without_traceback(tmp_path):
    """Bad input: one clear line naming file, line and key; status 2; no traceback."""
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        "name: x\nduration_s: 10\nenvironment:\n  waves: {hs_m: 2, tp_s: 0.1, from_deg: 0}\n"
    )
    out = hil_bench("simulate", str(bad))
    assert out.returncode == 2
    assert "Traceback" not in out.stderr
    assert f"{bad}:4" in out.stderr.replace("\n", "")
    assert "tp_s" in out.stderr


def test_missing_scenario_file_exits_2(tmp_path):
    """A path that does not exist is bad input too."""
    out = hil_bench("simulate", str(tmp_path / "nope.yaml"))
    assert out.returncode == 2
    assert "Traceback" not in out.stderr
    assert "nope.yaml" in out.stderr


def test_benchmark_prints_json_last():
    """benchmarks/vessel_step.py keeps its contract: the last line is JSON with the keys."""
    out = subprocess.run(
        [sys.executable, "benchmarks/vessel_step.py", "--sim-s", "5"],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=300,
    )
    assert out.returncode == 0, out.stderr
    last = json.loads(out.stdout.strip().splitlines()[-1])
    assert last["dt_s"] == 0.05
    assert last["sim_s"] >= 5.0
    assert last["us_per_step"] > 0
    assert last["rtf"] == pytest.approx(0.05 / (last["us_per_step"] * 1e-6), rel=0.01)
    assert last["wave_components"] >= 100


@pytest.mark.slow
def test_run_paper_case_passes_the_criteria(tmp_path):
    """`hil-bench run` on the paper's case: the ST on the soft-PLC (in process) holds it; exit 0."""
    out = hil_bench(
        "run", "scenarios/paper_beam_sea.yaml", "--target", "softplc", "--duration-s", "600",
        "--out", str(tmp_path / "run"),
    )  # fmt: skip
    assert out.returncode == 0, out.stdout + out.stderr
    m = re.search(r"position_max_m\s*│\s*20\.70 m\s*│\s*([\d.]+) m\s*│", out.stdout)
    assert m, out.stdout
    assert float(m.group(1)) <= 20.7
    assert "verdict: PASS" in out.stdout


@pytest.mark.slow
def test_run_exits_1_when_the_criteria_fail(tmp_path):
    """With Newman slow drift the beam-on case is lost (the README's finding): exit 1."""
    text = (ROOT / "scenarios" / "paper_beam_sea.yaml").read_text()
    text = text.replace("slow_drift: false", "slow_drift: true")
    case = tmp_path / "slow_drift.yaml"
    case.write_text(text)
    out = hil_bench(
        "run", str(case), "--target", "sil", "--duration-s", "900", "--out", str(tmp_path / "run")
    )
    assert out.returncode == 1, out.stdout + out.stderr
    assert "verdict: FAIL" in out.stdout
