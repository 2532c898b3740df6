"""A pytest plugin: a failure is reported as a failure even where pytest cannot draw it."""

from __future__ import annotations

import pytest


@pytest.hookimpl(wrapper=True)
def pytest_runtest_makereport(item: pytest.Item, call: pytest.CallInfo):
    """The report of a test, its failure drawn as Python's own traceback where pytest's
    drawing fails.

    pytest parses the source of every traceback entry with :mod:`ast` to draw it (the
    ``long`` and ``short`` styles alike). On CPython 3.11.7, from deep in a hypothesis
    test, that parse raises ``SystemError: AST constructor recursion depth mismatch``, and
    pytest ended the whole session with INTERNALERROR (exit 3), running no test after it.
    The ``native`` style draws without parsing: the test is reported as failed, with its
    traceback, and the session goes on.
    """
    try:
        return (yield)
    except SystemError:
        option = item.config.option
        style, option.tbstyle = option.tbstyle, "native"
        try:
            return pytest.TestReport.from_item_and_call(item, call)
        finally:
            option.tbstyle = style
