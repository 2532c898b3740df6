"""FC_WrapPi (ST) and wrap_pi (reference) on angles of many turns and on values that are no
angle: bounded work, the same answer as whole turns taken off one by one."""

from __future__ import annotations

import math
import shutil
import threading
from pathlib import Path

import numpy as np
import pytest

from plc.reference.measurement import wrap_pi
from plc.softplc import compile_st

ST_DIR = Path(__file__).resolve().parents[2] / "plc" / "st"
PROBE = """PROGRAM WRAP_PROBE
VAR
    rIn : REAL;
    rOut : REAL;
END_VAR
    rOut := FC_WrapPi(rIn);
END_PROGRAM
"""


@pytest.fixture(scope="module")
def st_wrap(tmp_path_factory):
    """FC_WrapPi of the regulator's sources, called from a one-line program."""
    folder = tmp_path_factory.mktemp("st")
    for f in ST_DIR.glob("*.st"):
        shutil.copy(f, folder)
    (folder / "WRAP_PROBE.st").write_text(PROBE)
    inst = compile_st(folder).instance("WRAP_PROBE")

    def wrap(x: float) -> float:
        result: list[float] = []

        def scan() -> None:
            inst["rIn"] = x
            inst.scan()
            result.append(inst["rOut"])

        worker = threading.Thread(target=scan, daemon=True)
        worker.start()
        worker.join(10.0)
        assert result, f"FC_WrapPi({x!r}) did not return within 10 s"
        return result[0]

    return wrap


@pytest.mark.parametrize("x", [1e30, -1e30, math.inf, -math.inf, 1e6 * 1.5])
def test_no_angle_comes_back_unchanged(st_wrap, x):
    """Beyond a million radians, or infinite: no loop of turns, the value as it was."""
    assert st_wrap(x) == np.float32(x)
    assert wrap_pi(x) == x


def test_nan_stays_nan(st_wrap):
    assert math.isnan(st_wrap(math.nan)) and math.isnan(wrap_pi(math.nan))


@pytest.mark.parametrize("x", [1e5, -1e5, 999_000.0, 12345.678, -77.0, 40.0])
def test_many_turns_come_off_at_once(st_wrap, x):
    """The remainder of whole turns, in [-pi, pi), to REAL's resolution at ``x``."""
    x32 = float(np.float32(x))
    expected = x32 - 2.0 * math.pi * round(x32 / (2.0 * math.pi))
    tolerance = 8 * abs(float(np.spacing(np.float32(x))))  # REAL cannot resolve x finer than this
    for got in (st_wrap(x32), wrap_pi(x32)):
        assert -math.pi - 1e-6 <= got < math.pi + 1e-6
        assert abs(math.remainder(got - expected, 2.0 * math.pi)) <= tolerance


def _turns_off(x: float, dtype) -> float:
    """Whole turns taken off one by one, in ``dtype`` arithmetic: the definition."""
    a, pi, two_pi = dtype(x), dtype(3.14159265358979), dtype(6.28318530717959)
    while a >= pi:
        a = dtype(a - two_pi)
    while a < -pi:
        a = dtype(a + two_pi)
    return float(a)


@pytest.mark.parametrize("x", [0.0, 3.0, 3.2, -3.2, 7.0, -10.0, 12.0])
def test_a_few_turns_take_the_loop_as_before(st_wrap, x):
    """Up to two turns nothing changed: turns come off one by one, REAL in the ST."""
    assert st_wrap(x) == _turns_off(x, np.float32)
    assert wrap_pi(x) == pytest.approx(_turns_off(x, np.float64), abs=1e-12)
