"""An embedded soft-PLC that cannot start ends the run at once, with its own error.

An ST that does not compile is refused before the child starts (status 2, a configuration
error, at its file:line, as on the in-process target). The child checks the tag file
itself, so that error is its own: ``hil-bench run`` must show it (one line, file and tag,
status 3) instead of waiting out the port timeout, and keep the child's output in the run
folder.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from clirun import hil_bench

ROOT = Path(__file__).resolve().parents[2]
BROKEN = 3

pytestmark = pytest.mark.network

SCENARIO = """\
name: broken_embedded
vessel: psv
target: embedded
duration_s: 10
dt_s: 0.05
environment: {{seed: 3}}
setpoint: {{north_m: 0.0, east_m: 0.0, heading_deg: 0.0}}
{extra}
"""


def _one_line(stderr: str) -> str:
    lines = [ln for ln in stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, stderr
    assert "Traceback" not in stderr
    return lines[0]


def test_an_st_compile_error_ends_the_run_with_its_file_and_line(tmp_path):
    st = tmp_path / "st"
    shutil.copytree(ROOT / "plc" / "st", st)
    gyros = st / "FB_Gyros.st"
    lines = gyros.read_text(encoding="utf-8").splitlines()
    row = next(i for i, ln in enumerate(lines) if ln.strip() == "rDiff : REAL;")
    lines[row] = "    rDiff : REAL := ;"  # an initializer without a value
    gyros.write_text("\n".join(lines) + "\n", encoding="utf-8")
    scenario = tmp_path / "s.yaml"
    scenario.write_text(SCENARIO.format(extra="plc: {st: st}"), encoding="utf-8")
    out = hil_bench("run", str(scenario), "--out", str(tmp_path / "run"))
    # a configuration error, found before the child is started: exit 2, as on softplc
    assert out.returncode == 2, out.stdout + out.stderr
    line = _one_line(out.stderr)
    assert f"{gyros}:{row + 1}:" in line and "syntax error" in line  # ST lines count from 1
    assert not (tmp_path / "run" / "softplc.log").exists()


def test_a_tag_the_st_program_lacks_ends_the_run_naming_file_and_tag(tmp_path):
    tags = tmp_path / "tags.yaml"
    text = (ROOT / "plc" / "tags.yaml").read_text(encoding="utf-8")
    assert "GVL_IO.rPosRef1North" in text
    tags.write_text(text.replace("GVL_IO.rPosRef1North", "GVL_IO.rPosRefXNorth"), "utf-8")
    scenario = tmp_path / "s.yaml"
    scenario.write_text(SCENARIO.format(extra="link: {tags: tags.yaml}"), encoding="utf-8")
    out = hil_bench("run", str(scenario), "--out", str(tmp_path / "run"))
    assert out.returncode == BROKEN, out.stdout + out.stderr
    line = _one_line(out.stderr)
    assert "did not start" in line and f"{tags}: tag GVL_IO.rPosRefXNorth" in line
    assert "no such variable in the ST program" in line
