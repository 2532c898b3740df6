"""``opc.tcp://HOST:PORT/PATH``: a PLC serving its tags over OPC UA (an AC500 V3's
symbol configuration, or a soft-PLC process) (HIL)."""

from __future__ import annotations

from hil_bench.targets.network import NetworkTarget


class OpcUaTarget(NetworkTarget):
    kind = "opc.tcp"
