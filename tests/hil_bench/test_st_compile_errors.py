"""A compile error in the ST a scenario names is a configuration error: `hil-bench run`
on the soft-PLC targets (in-process and embedded) stops with exit 2 and one line naming
the ST's file:line, before the run; `hil-bench validate` compiles that ST and says so."""

from __future__ import annotations

from pathlib import Path

import pytest
from clirun import hil_bench

SCENARIO = """name: st_error
description: an ST the soft-PLC cannot compile
vessel: psv
target: {target}
duration_s: 10
dt_s: 0.05
environment: {{seed: 3}}
initial: {{state: settled, north_m: 0.0, east_m: 0.0, heading_deg: 0.0}}
setpoint: {{north_m: 0.0, east_m: 0.0, heading_deg: 0.0}}
plc: {{st: {st}}}
"""
TYPO = "PROGRAM DP_MAIN\nVAR i : INT; END_VAR\ni := j;\nEND_PROGRAM\n"


def _scenario(folder: Path, target: str, st: str) -> Path:
    (folder / "typo.st").write_text(TYPO)
    path = folder / f"{target}.yaml"
    path.write_text(SCENARIO.format(target=target, st=st))
    return path


def _one_error_line(out) -> str:
    assert "Traceback" not in out.stderr, out.stderr
    lines = [line for line in out.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, out.stderr
    return lines[0]


@pytest.mark.parametrize("target", ["softplc", "embedded"])
def test_run_stops_at_the_st_error_with_exit_2(tmp_path, target):
    path = _scenario(tmp_path, target, "typo.st")
    out = hil_bench("run", str(path), "--out", str(tmp_path / "run"))
    assert out.returncode == 2, out.stdout + out.stderr
    line = _one_error_line(out)
    assert line == f"error: {tmp_path / 'typo.st'}:3:6: unknown variable 'j'"


@pytest.mark.parametrize(
    ("st", "where"), [("typo.st", "typo.st:3:6: unknown variable 'j'"), ("/etc/passwd", ":1:")]
)
def test_validate_compiles_the_st_it_names(tmp_path, st, where):
    path = _scenario(tmp_path, "softplc", st)
    out = hil_bench("validate", str(path))
    assert out.returncode == 2, out.stdout + out.stderr
    line = _one_error_line(out)
    assert line.startswith("error: ") and where in line, line
    assert "ok" not in out.stdout
