"""Shared test fixtures; failure reports that cannot take the runner down
(:mod:`failure_report`).

The suite runs on every core (pytest-xdist, ``-n auto --dist loadgroup`` in pyproject.toml's
addopts), in the groups :func:`pytest_collection_modifyitems` gives. Tests take free ports
(port 0), their own folders (``tmp_path``) and their own compile cache where they fill it,
so any two run side by side.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
from collections.abc import Iterator
from pathlib import Path

import pytest
from loopthread import LoopThread

from plc import ST_DIR

pytest_plugins = ["failure_report", "pytester"]


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Which tests run on one xdist worker, one after the other, and which come first.

    Each test module is a group, so that its module fixtures are built once. The modules that
    hold a ``wallclock`` test are one group together: two runs paced by the wall clock never
    share the two cores, each has one core beside the other worker's, as the bench is used.
    That group goes first, then the modules holding a ``slow`` test: the longest work starts
    first, and the short modules fill in at the end.
    """
    wallclock = {item.path for item in items if item.get_closest_marker("wallclock")}
    slow = {item.path for item in items if item.get_closest_marker("slow")}
    for item in items:
        group = "wallclock" if item.path in wallclock else item.nodeid.split("::", 1)[0]
        item.add_marker(pytest.mark.xdist_group(group))
    items.sort(key=lambda item: (item.path not in wallclock, item.path not in slow))


@pytest.fixture(scope="module")
def loop_thread():
    lt = LoopThread()
    yield lt
    lt.close()


@contextlib.contextmanager
def one_worker_at_a_time(factory: pytest.TempPathFactory, name: str) -> Iterator[None]:
    """Hold the lock ``name`` that every xdist worker of this session shares (a file in the
    folder of their temporary folders); a plain session holds it alone."""
    base = factory.getbasetemp()
    folder = base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base
    with open(folder / f"{name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        yield


@pytest.fixture(scope="session", autouse=True)
def shipped_st_compiled(tmp_path_factory: pytest.TempPathFactory) -> None:
    """The shipped regulator (``plc/st``) in the compile cache before any test runs, compiled
    by one worker while the others wait, so that no two processes compile it side by side:
    every test that runs it, in process or in a child (a soft-PLC, ``hil-bench run``), then
    loads it. An ST that does not compile is left to the tests that run it to report."""
    from plc.softplc import StError, compile_st

    with one_worker_at_a_time(tmp_path_factory, "shipped_st"), contextlib.suppress(StError):
        compile_st(ST_DIR)


@pytest.fixture(scope="session")
def regulator(shipped_st_compiled: None):
    """The shipped regulator's project on its default backend, one for the session: each
    test makes its own instances of it (``regulator.instance("DP_MAIN", cycle_ms=50)``)."""
    from plc.softplc import compile_st

    return compile_st(ST_DIR)


@pytest.fixture(scope="module")
def own_compile_cache(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Path]:
    """A compile cache of the module's own (``DPHIL_CACHE_DIR``), for tests that compile
    many throw-away ST projects: they do not push the regulator out of the shared cache
    (it keeps its most recently used entries only) while other workers need it."""
    folder = tmp_path_factory.mktemp("compile_cache")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("DPHIL_CACHE_DIR", str(folder))
        yield folder
