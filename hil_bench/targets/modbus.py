"""``modbus://HOST:PORT``: a PLC serving its tags as holding registers over Modbus TCP (an
AC500's %MW area, or a soft-PLC process) (HIL)."""

from __future__ import annotations

from hil_bench.targets.network import NetworkTarget


class ModbusTarget(NetworkTarget):
    kind = "modbus"
