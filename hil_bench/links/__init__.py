"""Links between the bench and a PLC: one interface, chosen by URL.

A network protocol is one module of this package with an ``open_link(url, tags, options)``
function, and one line of :data:`SCHEMES`. Its module is imported only when a URL names
it, so an in-process run never loads a protocol stack; the in-process links
(:class:`SilLink`, :class:`SoftPlcLink`) are imported when first named, so that checking a
scenario loads no regulator and no ST engine.
"""

from __future__ import annotations

import importlib
from collections.abc import Mapping
from typing import Any

from hil_bench.links.base import NULL_HEALTH, LinkError, LinkHealth, PlcLink
from plc.tags import Tag

IN_PROCESS = {"SilLink": "hil_bench.links.sil", "SoftPlcLink": "hil_bench.links.softplc"}
"""The in-process links by name, and their modules (imported on first use)."""

SCHEMES = {
    "modbus": "hil_bench.links.modbus",
    "opc.tcp": "hil_bench.links.opcua",
}
"""URL scheme to the module of its link."""
URL_FORMS = "modbus://HOST:PORT or opc.tcp://HOST:PORT/PATH"
"""How the URLs of :data:`SCHEMES` look, for error messages."""


def scheme_of(url: str) -> str | None:
    """The scheme of ``url`` if a link speaks it, else None."""
    scheme, sep, _ = url.partition("://")
    return scheme if sep and scheme in SCHEMES else None


def open_link(url: str, tags: list[Tag], options: Mapping[str, Any]) -> PlcLink:
    """The network link ``url`` names, made with the options it takes from ``options``.

    ``options`` holds a scenario's ``link:`` keys (the module takes those it knows) and
    :data:`~hil_bench.links.base.COMMON_OPTIONS`.

    Raises
    ------
    ValueError
        If no link speaks the URL's scheme, or the URL is malformed.
    LinkError, ConnectionError, OSError
        If the PLC cannot be reached or disagrees with the tag file.
    """
    scheme = scheme_of(url)
    if scheme is None:
        raise ValueError(f"expected {URL_FORMS}, got {url!r}")
    module = importlib.import_module(SCHEMES[scheme])
    from plc.softplc.cli import quiet_protocol_libraries

    quiet_protocol_libraries()  # the link counts and reports what the library would log
    return module.open_link(url, tags, options)


def __getattr__(name: str) -> Any:
    """An in-process link class, imported on first use (:data:`IN_PROCESS`)."""
    if name in IN_PROCESS:
        return getattr(importlib.import_module(IN_PROCESS[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = [
    "NULL_HEALTH",
    "SCHEMES",
    "URL_FORMS",
    "LinkError",
    "LinkHealth",
    "PlcLink",
    "SilLink",
    "SoftPlcLink",
    "open_link",
    "scheme_of",
]
