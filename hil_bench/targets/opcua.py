"""``opc.tcp://HOST:PORT/PATH``: a PLC serving its tags over OPC UA (an AC500 V3's
symbol configuration, or a soft-PLC process) (HIL)."""

from __future__ import annotations

from hil_bench.targets.network import NetworkTarget
from hil_bench.targets.options import LinkOption


class OpcUaTarget(NetworkTarget):
    kind = "opc.tcp"
    link_options = (
        *NetworkTarget.link_options,
        LinkOption("security", "text", "Policy,Mode (Basic256Sha256,SignAndEncrypt, …); "
                   "default none"),
        LinkOption("certificate", "file", "the bench's client certificate (DER or PEM)"),
        LinkOption("private_key", "file", "the key of that certificate (PEM)"),
        LinkOption("server_certificate", "file", "the server's certificate, pinned"),
        LinkOption("username", "text", "the user to log in as; default anonymous"),
        LinkOption("password", "text", "that user's password (never written to a run folder)"),
    )  # fmt: skip
