"""Shared test fixtures; failure reports that cannot take the runner down
(:mod:`failure_report`)."""

from __future__ import annotations

import pytest
from loopthread import LoopThread

pytest_plugins = ["failure_report", "pytester"]


@pytest.fixture(scope="module")
def loop_thread():
    lt = LoopThread()
    yield lt
    lt.close()
