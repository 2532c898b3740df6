"""An embedded soft-PLC that cannot start ends the run at once: status 3, its own error.

The child compiles the ST and checks the tag file itself, so these errors are its own:
``hil-bench run`` must show them (one line, file:line or file and tag) instead of waiting
out the port timeout, and keep the child's output in the run folder.
"""

from __future__ import annotations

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
