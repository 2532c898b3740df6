"""A soft-PLC process on this machine, on free loopback ports: for CI runs, tests and
benchmarks that need a network PLC and have none."""

from __future__ import annotations

import contextlib
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def free_port() -> int:
    """A TCP port free on 127.0.0.1 now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for_port(port: int, timeout_s: float = 30.0) -> None:
    """Return once something listens on 127.0.0.1:``port``; TimeoutError after ``timeout_s``."""
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        with contextlib.suppress(OSError), socket.create_connection(("127.0.0.1", port), 0.2):
            return
        time.sleep(0.05)
    raise TimeoutError(f"soft-PLC did not open port {port}")


@contextlib.contextmanager
def softplc(
    *args: str, modbus: bool = True, opcua: bool = True, ports: dict | None = None
) -> Iterator[dict]:
    """Run ``python -m plc.softplc`` with the given options until the block ends.

    Yields ``{"modbus": port, "opcua": port, "process": Popen}``; pass ``ports`` to
    reuse ports (a restart on the same addresses).
    """
    ports = dict(ports or {})
    ports.setdefault("modbus", free_port() if modbus else None)
    ports.setdefault("opcua", free_port() if opcua else None)
    modbus_arg = f"127.0.0.1:{ports['modbus']}" if ports["modbus"] else "off"
    opcua_arg = f"opc.tcp://127.0.0.1:{ports['opcua']}/dp" if ports["opcua"] else "off"
    cmd = [sys.executable, "-m", "plc.softplc", "--report-s", "3600", *args,
           "--modbus", modbus_arg, "--opcua", opcua_arg]  # fmt: skip
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        for key in ("modbus", "opcua"):
            if ports[key] is not None:
                wait_for_port(ports[key])
        yield {**ports, "process": proc}
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
