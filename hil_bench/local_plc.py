"""A soft-PLC process on this machine, on free loopback ports: for CI runs, tests and
benchmarks that need a network PLC and have none."""

from __future__ import annotations

import contextlib
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path
from typing import IO

ROOT = Path(__file__).resolve().parents[1]


class SoftPlcExitError(RuntimeError):
    """The soft-PLC process ended before it opened its ports; the message ends with the
    last line it wrote (its own error, e.g. an ST compile error with file:line)."""


def free_port() -> int:
    """A TCP port free on 127.0.0.1 now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for_port(
    port: int, timeout_s: float = 30.0, process: subprocess.Popen | None = None
) -> None:
    """Return once something listens on 127.0.0.1:``port``; TimeoutError after ``timeout_s``.

    With ``process``, stop waiting as soon as it ends: :class:`SoftPlcExitError`.
    """
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        if process is not None and process.poll() is not None:
            raise SoftPlcExitError(f"soft-PLC exited with status {process.returncode}")
        with contextlib.suppress(OSError), socket.create_connection(("127.0.0.1", port), 0.2):
            return
        time.sleep(0.05)
    raise TimeoutError(f"soft-PLC did not open port {port}")


COMPILE_LIMIT_S = 900.0
"""The longest wait for a soft-PLC to compile its ST: the first run of an ST source pays
the compiled backend's numba compile (about 2 minutes of the regulator on a loaded 2-core
machine); later runs load it from the compile cache."""


def wait_for_banner(
    output: IO[bytes], process: subprocess.Popen, timeout_s: float = COMPILE_LIMIT_S
) -> None:
    """Return once the child has written its banner (``soft-PLC: ...``: its ST compiled);
    :class:`SoftPlcExitError` as soon as it ends, TimeoutError after ``timeout_s``."""
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        output.seek(0)
        if any(line.startswith(b"soft-PLC: ") for line in output.read().splitlines()):
            return
        if process.poll() is not None:
            raise SoftPlcExitError(f"soft-PLC exited with status {process.returncode}")
        time.sleep(0.05)
    raise TimeoutError(f"soft-PLC did not compile its ST in {timeout_s:g} s")


def last_line(output: IO[bytes]) -> str:
    """The last non-blank line written to ``output`` (a file the child writes), or ''."""
    output.seek(0)
    lines = output.read().decode("utf-8", "replace").splitlines()
    return next((ln.strip() for ln in reversed(lines) if ln.strip()), "")


@contextlib.contextmanager
def softplc(
    *args: str,
    modbus: bool = True,
    opcua: bool = True,
    ports: dict | None = None,
    log: Path | None = None,
) -> Iterator[dict]:
    """Run ``python -m plc.softplc`` with the given options until the block ends.

    Yields ``{"modbus": port, "opcua": port, "process": Popen}``; pass ``ports`` to
    reuse ports (a restart on the same addresses). The child's output goes to the file
    ``log`` (an anonymous temporary file without one): a file never blocks it.

    Raises
    ------
    SoftPlcExitError
        If the child ends before its ports open (at once, not after the port timeout),
        with its last output line; TimeoutError (with that line) if they never open.
    """
    ports = dict(ports or {})
    ports.setdefault("modbus", free_port() if modbus else None)
    ports.setdefault("opcua", free_port() if opcua else None)
    modbus_arg = f"127.0.0.1:{ports['modbus']}" if ports["modbus"] else "off"
    opcua_arg = f"opc.tcp://127.0.0.1:{ports['opcua']}/dp" if ports["opcua"] else "off"
    cmd = [sys.executable, "-u", "-m", "plc.softplc", "--report-s", "3600", *args,
           "--modbus", modbus_arg, "--opcua", opcua_arg]  # fmt: skip
    with open(log, "w+b") if log is not None else tempfile.TemporaryFile() as output:
        # its own process group: a terminal's Ctrl-C is for the bench, which then stops it
        proc = subprocess.Popen(
            cmd, cwd=ROOT, stdout=output, stderr=subprocess.STDOUT, process_group=0
        )
        try:
            try:
                wait_for_banner(output, proc)
                for key in ("modbus", "opcua"):
                    if ports[key] is not None:
                        wait_for_port(ports[key], process=proc)
            except (SoftPlcExitError, TimeoutError) as exc:
                said = last_line(output)
                raise type(exc)(f"{exc}: {said}" if said else str(exc)) from None
            yield {**ports, "process": proc}
        finally:
            proc.terminate()
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                proc.kill()
