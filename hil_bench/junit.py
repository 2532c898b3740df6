"""JUnit XML for CI systems: one test case per scenario run."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

INVALID = "INVALID"
"""The verdict of a scenario that could not be loaded, or whose ST could not be compiled."""
ERRORS = ("BROKEN", INVALID)
"""Verdicts written as a JUnit ``<error>``: the case could not be tested."""


@dataclass(frozen=True)
class CaseResult:
    """One scenario's outcome in a suite.

    Attributes
    ----------
    name : str
        Scenario name.
    source : str
        Scenario file.
    target : str
        What it ran against.
    verdict : str
        PASS, XFAIL, FAIL, XPASS, INCOMPLETE, BROKEN when the run could not go on, or
        INVALID when the scenario could not be loaded or its ST compiled (the name is
        then the file's stem, the target empty if it was not read).
    wall_s : float
        Wall time of the run (s).
    message : str
        The failed criteria, or what broke.
    folder : str
        The run folder (empty if none was made).
    start_unix_s, end_unix_s : float
        When the run started and ended (s since the epoch, wall clock; NaN: not
        recorded). A run against a network PLC held it from start to end.
    """

    name: str
    source: str
    target: str
    verdict: str
    wall_s: float
    message: str = ""
    folder: str = ""
    start_unix_s: float = math.nan
    end_unix_s: float = math.nan


def write_junit(cases: Sequence[CaseResult], path: str | Path, suite: str = "hil-bench") -> Path:
    """Write ``cases`` as a JUnit ``<testsuites>`` document.

    FAIL, XPASS and INCOMPLETE become ``<failure>``, BROKEN and INVALID an ``<error>``
    with the one-line message; XFAIL passes, with the prediction in its ``system-out``.
    """
    failures = sum(c.verdict in ("FAIL", "XPASS", "INCOMPLETE") for c in cases)
    errors = sum(c.verdict in ERRORS for c in cases)
    total = sum(c.wall_s for c in cases)
    counts = {
        "tests": str(len(cases)),
        "failures": str(failures),
        "errors": str(errors),
        "skipped": "0",
        "time": f"{total:.3f}",
    }
    root = ET.Element("testsuites", counts)
    node = ET.SubElement(root, "testsuite", {"name": suite, **counts})
    for c in cases:
        case = ET.SubElement(
            node,
            "testcase",
            {
                "classname": suite,
                "name": f"{c.name} [{c.target}]" if c.target else c.name,
                "file": c.source,
                "time": f"{c.wall_s:.3f}",
            },
        )
        if c.verdict in ("FAIL", "XPASS", "INCOMPLETE"):
            ET.SubElement(
                case, "failure", {"message": f"{c.verdict}: {c.message}", "type": c.verdict}
            ).text = c.message
        elif c.verdict in ERRORS:
            ET.SubElement(case, "error", {"message": c.message, "type": c.verdict}).text = c.message
        out = f"verdict {c.verdict}" + (f"; run folder {c.folder}" if c.folder else "")
        if c.verdict == "XFAIL":
            out += "; station keeping lost, as the scenario predicts"
        ET.SubElement(case, "system-out").text = out
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    ET.ElementTree(root).write(path, encoding="utf-8", xml_declaration=True)
    return path
