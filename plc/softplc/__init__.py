"""Soft-PLC: IEC 61131-3 Structured Text (CODESYS V3 / AC500 dialect) compiled to Python.

>>> project = compile_st("plc/st")                      # doctest: +SKIP
>>> prog = project.instance("DP_MAIN", cycle_ms=50)     # doctest: +SKIP
>>> prog["GVL_IO.rPosRef1North"] = 1.5                  # doctest: +SKIP
>>> prog.scan()                                         # doctest: +SKIP
"""

from .errors import (
    StError,
    StNameError,
    StRuntimeError,
    StSyntaxError,
    StTypeError,
    StWatchdogError,
)
from .project import ProgramInstance, Project, compile_st

__all__ = [
    "ProgramInstance",
    "Project",
    "StError",
    "StNameError",
    "StRuntimeError",
    "StSyntaxError",
    "StTypeError",
    "StWatchdogError",
    "compile_st",
]
