"""``hil-bench probe URL``: connect to a PLC, read every tag once, show values and round trip.

It only reads: nothing is written to the PLC, so it is safe on a live bench. It is the
first thing to run at a new bench, to see that addresses, node ids and word order agree.
The link is the one a run would use (:func:`hil_bench.links.open_link`), with the
heartbeat check off.
"""

from __future__ import annotations

from typing import Any

from hil_bench.links import LinkError, open_link
from plc.tags import Tag

PROBE_TIMEOUT_S = 2.0
"""Budget of the probe's read (s): a probe is not paced, so a slow answer is still one."""


def probe(url: str, tags: list[Tag], **options: Any) -> tuple[dict[str, float], float]:
    """Read every tag once: ({tag: value}, round trip of the whole read in s).

    ``options`` are a scenario's ``link:`` keys (``word_order`` for Modbus; security and
    login for OPC UA, which the URL's query may also carry: see
    :func:`hil_bench.links.opcua.from_url`). Every tag is checked against the PLC first,
    as at the start of a run.

    Raises
    ------
    ConnectionError
        If the PLC cannot be reached, refuses, or disagrees with the tag file.
    ValueError
        If no link speaks the URL's scheme.
    """
    opts = {"timeout_s": PROBE_TIMEOUT_S, **options, "heartbeat_tag": None}
    try:
        link = open_link(url, tags, opts)
    except LinkError as exc:
        raise ConnectionError(str(exc)) from None
    try:
        return link.read_all()
    except LinkError as exc:
        raise ConnectionError(str(exc)) from None
    finally:
        link.close()
