"""A real dask cluster on loopback for the tests: ``dask scheduler`` and ``dask worker``
processes, each in its own process group (so that a test can kill one with SIGKILL)."""

from __future__ import annotations

import contextlib
import os
import signal
import socket
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

from clirun import ROOT

DASK = Path(sys.executable).parent / "dask"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def start(*args: str, log: Path) -> subprocess.Popen:
    """``dask ARGS`` with its output in ``log``."""
    return subprocess.Popen(
        [str(DASK), *args], cwd=ROOT, stdout=log.open("w"), stderr=subprocess.STDOUT,
        start_new_session=True,
    )  # fmt: skip


@contextlib.contextmanager
def dask_cluster(logs: Path, n_workers: int) -> Iterator[tuple[str, list[subprocess.Popen]]]:
    """A scheduler and ``n_workers`` single-threaded workers (no nanny) on 127.0.0.1.

    Yields the scheduler's address and the processes: the scheduler first, then the
    workers. Every one still running is stopped when the block ends.
    """
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    worker = ("worker", address, "--nthreads", "1", "--no-nanny", "--no-dashboard",
              "--host", "127.0.0.1")  # fmt: skip
    procs = [start("scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard",
                   log=logs / "scheduler.log")]  # fmt: skip
    procs += [start(*worker, log=logs / f"worker{k}.log") for k in range(n_workers)]
    try:
        yield address, procs
    finally:
        for p in procs:
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGTERM)
                p.wait(timeout=30)
