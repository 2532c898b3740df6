"""Shared test fixtures."""

from __future__ import annotations

import pytest
from loopthread import LoopThread


@pytest.fixture(scope="module")
def loop_thread():
    lt = LoopThread()
    yield lt
    lt.close()
