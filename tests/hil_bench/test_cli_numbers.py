"""Numeric command-line options (issue 20): every one must be finite and in its range, or
it is refused in one line naming the option and the value, exit status 2, before anything
is built from it. Each command's options, through ``hil-bench`` itself (in process).

The refusals are bounded by what they would build if let through (a heading step of
1e-9 deg: 3.6e11 headings; a speed of 1e-300: a step of 5e298 s), so a test that
passes returns at once.
"""

from __future__ import annotations

import contextlib
import io
from pathlib import Path

import pytest

from hil_bench.cli import build_parser, main
from plc.softplc.cli import main as softplc_main

ROOT = Path(__file__).resolve().parents[2]
CALM = str(ROOT / "scenarios" / "calm_box.yaml")


def refused(entry, argv: list[str]) -> str:
    """Run ``entry(argv)``: exit 2 and one line on stderr, no traceback; that line."""
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            status = entry(argv)
        except SystemExit as exc:
            status = exc.code
    text = err.getvalue()
    assert status == 2, text
    assert "Traceback" not in text
    lines = text.splitlines()
    assert len(lines) == 1, text
    return lines[0]


RUNS = [["run", CALM], ["suite", str(ROOT / "scenarios" / "dp2")]]
BAD = [
    *((cmd, "--speed", v) for cmd in RUNS for v in ("nan", "inf", "-inf", "1e-300", "0", "2e3")),
    *((cmd, "--duration-s", v) for cmd in RUNS for v in ("nan", "inf", "-1", "0", "1e12")),
    (["simulate", CALM], "--duration-s", "nan"),
    (["simulate", CALM], "--duration-s", "1e300"),
    (["suite", "scenarios"], "--workers", "-2"),
    (["suite", "scenarios"], "--workers", "0"),
    (["suite", "scenarios"], "--workers", "100000"),
    (["probe", "modbus://127.0.0.1:9"], "--cycle-ms", "nan"),
    (["probe", "modbus://127.0.0.1:9"], "--cycle-ms", "0"),
    (["probe", "modbus://127.0.0.1:9"], "--speed", "inf"),
    (["probe", "modbus://127.0.0.1:9"], "--speed", "1e-300"),
    (["capability"], "--headings-step", "1e-9"),
    (["capability"], "--headings-step", "nan"),
    (["capability"], "--headings-step", "-10"),
    (["capability"], "--dynamic-allowance", "nan"),
    (["capability"], "--dynamic-allowance", "inf"),
    (["capability"], "--dynamic-allowance", "1e300"),
    (["capability"], "--power-reserve", "nan"),
    (["capability"], "--power-reserve", "1"),
    (["capability"], "--seeds", "0"),
    (["capability"], "--seeds", "1000000000"),
    (["capability"], "--duration-s", "1e300"),
    (["capability"], "--duration-s", "nan"),
    (["capability"], "--preroll-s", "nan"),
    (["capability"], "--preroll-s", "0"),
    (["capability"], "--workers", "-2"),
    (["plc"], "--speed", "nan"),
    (["plc"], "--speed", "1e-300"),
    (["plc"], "--cycle-ms", "0"),
    (["plc"], "--cycle-ms", "1000000000"),
    (["plc"], "--report-s", "nan"),
    (["plc"], "--report-s", "0"),
]


@pytest.mark.parametrize(("command", "option", "value"), BAD)
def test_a_number_out_of_range_is_refused_naming_the_option(command, option, value) -> None:
    line = refused(main, [*command, f"{option}={value}"])  # "=": a value may start with "-"
    assert line.startswith(f"error: {option} "), line
    assert "must be a" in line and (" in [" in line or " in (" in line), line
    shown = line.removeprefix(f"error: {option} ").split(":", 1)[0]
    assert float(shown) == pytest.approx(float(value), rel=1e-5) or shown == value.lower(), line


@pytest.mark.parametrize("value", ["nan", "0", "1e-300"])
def test_the_soft_plc_alone_refuses_the_same(value) -> None:
    """``python -m plc.softplc`` has the options of ``hil-bench plc``."""
    assert refused(softplc_main, ["--speed", value]).startswith(f"error: --speed {value}")


@pytest.mark.parametrize(
    ("argv", "dest", "value"),
    [
        (["run", CALM, "--speed", "0.01"], "speed", 0.01),
        (["run", CALM, "--speed", "1000"], "speed", 1000.0),
        (["run", CALM, "--duration-s", "604800"], "duration_s", 604800.0),
        (["suite", "x", "--workers", "1"], "workers", 1),
        (["capability", "--headings-step", "1"], "headings_step", 1.0),
        (["capability", "--power-reserve", "0"], "power_reserve", 0.0),
        (["capability", "--dynamic-allowance", "1"], "dynamic_allowance", 1.0),
        (["plc", "--cycle-ms", "1"], "cycle_ms", 1),
    ],
)
def test_the_ends_of_each_range_are_taken(argv, dest, value) -> None:
    got = getattr(build_parser().parse_args(argv), dest)
    assert got == value and type(got) is type(value)
