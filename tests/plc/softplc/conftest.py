"""Helpers for the soft-PLC tests: compile a program around a body and run it."""

from __future__ import annotations

import pytest

from plc.softplc import ProgramInstance, compile_st


def program(decls: str, body: str, extra: str = "", cycle_ms: int = 10) -> ProgramInstance:
    """An instance of ``PROGRAM Main`` with the given VAR block contents and body."""
    src = f"{extra}\nPROGRAM Main\nVAR\n{decls}\nEND_VAR\n{body}\nEND_PROGRAM\n"
    return compile_st(src).instance("Main", cycle_ms=cycle_ms)


def run(decls: str, body: str, extra: str = "", scans: int = 1) -> ProgramInstance:
    """Like ``program``, after ``scans`` scans."""
    prog = program(decls, body, extra)
    for _ in range(scans):
        prog.scan()
    return prog


@pytest.fixture
def st_run():
    return run
