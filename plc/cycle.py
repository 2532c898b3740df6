"""The PLC task's cycle and the regulator's ``GVL_PAR.rCycleS`` must agree.

Every filter of the regulator and ``FC_Scans`` integrate over ``GVL_PAR.rCycleS``
(``cycle_s`` of ``plc/params.yaml``); a task that runs at another interval makes them
wrong by the ratio, silently. So each start checks the two against each other.
"""

from __future__ import annotations

import math
from pathlib import Path

from dpkit.yamlfile import ParameterError
from plc.param_schema import PARAMS_FILE, SCHEMA

CYCLE_VARIABLE = "GVL_PAR.rCycleS"
SHIPPED_ST_DIR = Path(__file__).resolve().parent / "st"
"""The shipped ST, whose GVL_PAR.st is generated from ``plc/params.yaml``."""
REL_TOL = 1e-6
"""Relative agreement asked: a REAL holds 0.05 s as 0.0500000007 s."""


class CycleMismatchError(ParameterError):
    """The task's cycle is not the one the program integrates over."""


def check_cycle(
    cycle_ms: float, cycle_s: float, task: str = "cycle_ms", program: str = CYCLE_VARIABLE
) -> None:
    """Raise if the task cycle ``cycle_ms`` (ms) is not the program's ``cycle_s`` (s).

    Parameters
    ----------
    task, program : str
        Where each value came from, for the message.

    Raises
    ------
    CycleMismatchError
        Naming both values and where they came from.
    """
    if not math.isclose(cycle_ms / 1e3, cycle_s, rel_tol=REL_TOL):
        raise CycleMismatchError(
            f"the task cycle {task} is {cycle_ms:g} ms but {program} is {cycle_s:g} s "
            f"({1e3 * cycle_s:g} ms), which the regulator's filters integrate over; "
            "make them agree"
        )


def check_program_cycle(instance, cycle_ms: float, task: str = "cycle_ms") -> None:
    """:func:`check_cycle` against a compiled program's ``GVL_PAR.rCycleS``, if it has one.

    Parameters
    ----------
    instance : ProgramInstance
        The soft-PLC's program, as compiled from the ST it runs.
    """
    if CYCLE_VARIABLE.lower() in {name.lower() for name in instance.variables()}:
        check_cycle(cycle_ms, float(instance[CYCLE_VARIABLE]), task)


def shipped_cycle_s(st_path: str | Path) -> float | None:
    """The ``GVL_PAR.rCycleS`` of the ST at ``st_path`` as known without compiling it:
    ``cycle_s`` of ``plc/params.yaml`` for the shipped ST (a test keeps its GVL_PAR.st
    generated from that file), None for any other (checked when it is compiled)."""
    if Path(st_path).resolve() != SHIPPED_ST_DIR:
        return None
    return SCHEMA.read(PARAMS_FILE)["cycle_s"]
