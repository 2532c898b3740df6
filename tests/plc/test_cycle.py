"""The task's cycle against the regulator's GVL_PAR.rCycleS: refused when they differ,
by the soft-PLC process and its command line.

Independent answer: the shipped GVL_PAR.rCycleS is 0.05 s (params.yaml's cycle_s), so
50 ms agrees and any other whole number of ms does not.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from plc.cycle import CycleMismatchError, check_cycle, shipped_cycle_s
from plc.softplc.process import ST_DIR, SoftPlc, SoftPlcConfig
from plc.softplc.task import TaskConfig

ROOT = Path(__file__).resolve().parents[2]


def test_agreeing_cycles_pass_also_as_a_real() -> None:
    check_cycle(50, 0.05)
    check_cycle(50, float(np.float32(0.05)))  # as the ST holds it
    check_cycle(1, 0.001)


@pytest.mark.parametrize(("cycle_ms", "cycle_s"), [(100, 0.05), (50, 0.1), (49, 0.05)])
def test_a_mismatch_names_both(cycle_ms, cycle_s) -> None:
    with pytest.raises(CycleMismatchError) as exc:
        check_cycle(cycle_ms, cycle_s, "plc.cycle_ms", "GVL_PAR.rCycleS")
    msg = str(exc.value)
    assert f"plc.cycle_ms is {cycle_ms} ms" in msg and f"GVL_PAR.rCycleS is {cycle_s:g} s" in msg


def test_shipped_cycle_is_params_yaml_and_only_for_the_shipped_st(tmp_path) -> None:
    assert shipped_cycle_s(ST_DIR) == 0.05
    assert shipped_cycle_s(tmp_path) is None


def test_softplc_process_refuses_another_cycle() -> None:
    with pytest.raises(CycleMismatchError, match=r"is 100 ms but GVL_PAR\.rCycleS is 0\.05 s"):
        SoftPlc(SoftPlcConfig(task=TaskConfig(cycle_ms=100), modbus=None, opcua=None))


def test_softplc_command_line_refuses_another_cycle_in_one_line() -> None:
    out = subprocess.run(
        [sys.executable, "-m", "plc.softplc", "--cycle-ms", "100", "--modbus", "off",
         "--opcua", "off"],
        cwd=ROOT, capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert out.returncode == 2, out.stdout + out.stderr
    lines = [ln for ln in out.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "Traceback" not in out.stderr
    assert lines[0].startswith("error: the task cycle cycle_ms (--cycle-ms) is 100 ms")
    assert "GVL_PAR.rCycleS is 0.05 s" in lines[0]
