"""``opc.tcp://HOST:PORT/PATH``: a PLC serving its tags over OPC UA (an AC500 V3's
symbol configuration, or a soft-PLC process) (HIL)."""

from __future__ import annotations

from hil_bench.targets.network import COMMON_LINK_OPTIONS, NetworkTarget


class OpcUaTarget(NetworkTarget):
    kind = "opc.tcp"
    link_options = (*COMMON_LINK_OPTIONS, "security", "certificate", "private_key",
                    "server_certificate", "username", "password")  # fmt: skip
