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

_LAZY = {"ProgramInstance", "Project", "compile_st"}
"""Names of :mod:`.project`, imported on first use: the compiler (lark, numba) is not
loaded by a command that only reads its options or errors."""


def __getattr__(name: str) -> object:
    if name in _LAZY:
        from . import project

        return getattr(project, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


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
