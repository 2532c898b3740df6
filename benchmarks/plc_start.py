"""A soft-PLC process from its start to serving, with a warm compile cache: the time from
``python -m plc.softplc`` to the first Modbus read of its heartbeat that answers, as a bench
sees it (imports, the ST loaded from the cache, the servers open).

One start first fills the caches (the ST's compile, the grammar's tables); the median of
the next ``--repeat`` starts is ``start_s``. The last line printed is JSON.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from pymodbus.client import ModbusTcpClient

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from hil_bench.local_plc import free_port  # noqa: E402
from plc.tags import load_tags  # noqa: E402

TARGET_S = 3.0


def heartbeat_register() -> int:
    """The Modbus holding register of the PLC's heartbeat status tag."""
    return next(t.modbus for t in load_tags() if t.role == "plc_heartbeat")


def one_start(register: int, timeout_s: float = 300.0) -> float:
    """Seconds from the soft-PLC's start to the first answered read of ``register``."""
    port = free_port()
    cmd = [sys.executable, "-m", "plc.softplc", "--modbus", f"127.0.0.1:{port}",
           "--opcua", "off", "--report-s", "3600"]  # fmt: skip
    with tempfile.TemporaryFile() as out:
        start = time.perf_counter()
        proc = subprocess.Popen(cmd, cwd=ROOT, stdout=out, stderr=subprocess.STDOUT)
        try:
            client = ModbusTcpClient("127.0.0.1", port=port, timeout=0.5)
            while time.perf_counter() - start < timeout_s:
                if proc.poll() is not None:
                    out.seek(0)
                    raise SystemExit(f"soft-PLC exited: {out.read().decode()[-400:]}")
                if client.connect():
                    reply = client.read_holding_registers(register, count=2)
                    if not reply.isError():
                        client.close()
                        return time.perf_counter() - start
                time.sleep(0.01)
            raise SystemExit(f"soft-PLC did not serve within {timeout_s:g} s")
        finally:
            proc.terminate()
            proc.wait(timeout=10)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeat", type=int, default=5, help="timed starts after the first")
    args = parser.parse_args()
    register = heartbeat_register()
    first_s = one_start(register)
    times = [one_start(register) for _ in range(args.repeat)]
    start_s = statistics.median(times)
    print(f"soft-PLC start to serving: first {first_s:.2f} s, then "
          f"{', '.join(f'{t:.2f}' for t in times)} s")  # fmt: skip
    print(json.dumps({"start_s": round(start_s, 3), "first_start_s": round(first_s, 3),
                      "starts": [round(t, 3) for t in times], "target_s": TARGET_S,
                      "met": start_s <= TARGET_S}))  # fmt: skip


if __name__ == "__main__":
    main()
