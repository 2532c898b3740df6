"""A test whose failure pytest cannot draw is still reported failed, and the tests after it
run (issue 20: on CPython 3.11.7 a deep hypothesis traceback made pytest's drawing raise
SystemError, and the session ended with INTERNALERROR after 37 of 1500 tests)."""

from __future__ import annotations

from pathlib import Path

import pytest

SUPPORT = Path(__file__).resolve().parent / "support"
BROKEN_DRAWING = """
import ast


def test_fails_and_breaks_the_drawing():
    def broken(*args, **kwargs):
        raise SystemError("AST constructor recursion depth mismatch (before=117, after=171)")

    ast.parse = broken  # as CPython's bug does: every parse pytest makes to draw raises
    assert 6 * 7 == 43


def test_after_it():
    assert True
"""


@pytest.fixture
def pytester(pytester: pytest.Pytester, monkeypatch: pytest.MonkeyPatch) -> pytest.Pytester:
    """A pytest in a child process that can load the plugin."""
    monkeypatch.setenv("PYTHONPATH", str(SUPPORT))
    return pytester


@pytest.mark.parametrize("workers", [(), ("-n", "2")], ids=["one process", "two xdist workers"])
def test_a_failure_pytest_cannot_draw_is_a_failure_and_the_session_goes_on(
    pytester: pytest.Pytester, workers: tuple[str, ...]
):
    """In one process, and as the suite runs (under pytest-xdist, the failure is drawn in
    the worker and sent to the controller already drawn)."""
    pytester.makepyfile(BROKEN_DRAWING)
    result = pytester.runpytest_subprocess("-p", "failure_report", *workers)
    assert result.ret == pytest.ExitCode.TESTS_FAILED
    result.assert_outcomes(failed=1, passed=1)
    result.stdout.fnmatch_lines(["*assert 6 * 7 == 43*", "*AssertionError*"])
    result.stdout.no_fnmatch_line("*INTERNALERROR*")


def test_without_the_plugin_the_runner_dies(pytester: pytest.Pytester):
    """The independent check of the case above: it is the drawing that kills the runner."""
    pytester.makepyfile(BROKEN_DRAWING)
    result = pytester.runpytest_subprocess("-p", "no:failure_report")
    assert result.ret == pytest.ExitCode.INTERNAL_ERROR


def test_without_the_plugin_an_xdist_worker_loses_the_failure(pytester: pytest.Pytester):
    """Its check under pytest-xdist, worse: the worker dies drawing, and the failed test is
    counted nowhere (pytest-xdist 3.9 even exits 0, the other test passed)."""
    pytester.makepyfile(BROKEN_DRAWING)
    result = pytester.runpytest_subprocess("-p", "no:failure_report", "-n", "2")
    result.stdout.fnmatch_lines(["*INTERNALERROR*SystemError: AST constructor*"])
    assert result.parseoutcomes().get("failed", 0) == 0
