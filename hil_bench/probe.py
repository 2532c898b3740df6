"""``hil-bench probe URL``: connect to a PLC, read every tag, show values and round trip.

It only reads: nothing is written to the PLC, so it is safe on a live bench. It is the
first thing to run at a new bench, to see that addresses, node ids and word order agree.
The link is the one a run would use (:func:`hil_bench.links.open_link`), with the
heartbeat check off.

:func:`inspect` reads every tag twice, :data:`PROBE_INTERVAL_S` apart, and says what
looks wrong, since an idle PLC reads 0 in every REAL whatever the word order:

- the PLC heartbeat (its ``plc_heartbeat`` role) must count as a task of ``cycle_ms`` at
  wall-clock factor ``speed`` does, within :data:`RATE_TOLERANCE`. A heartbeat that counts
  in steps of 65536 is read with its two registers the wrong way round (it counts in its
  low word, read as the high one: 99352576 is 1516 × 65536);
- a REAL must be finite;
- a value must be within its tag's ``range`` (:attr:`plc.tags.Tag.plausible`), if the
  tag file declares one;
- the PLC's count of requests its servers failed to answer (its ``status:comm_faults``
  role) must be 0.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

from dpkit.yamlfile import ParameterError
from hil_bench.links import LinkError, PlcLink, open_link
from plc.tags import Tag, TagRoles

PROBE_TIMEOUT_S = 2.0
"""Budget of the probe's read (s): a probe is not paced, so a slow answer is still one."""
PROBE_INTERVAL_S = 1.0
"""Wall time between :func:`inspect`'s two reads (s): 20 scans of a 50 ms task."""
RATE_TOLERANCE = 0.5
"""Relative difference of the heartbeat's count between the reads from the count the
cycle predicts that is warned about (the count is right to a scan or two; a probe's reads
are not paced)."""
WORD = 1 << 16
"""A count in the low register read as the high one."""
UDINT = 1 << 32


@dataclass(frozen=True)
class Probed:
    """What :func:`inspect` read.

    Attributes
    ----------
    values : dict
        Each tag's value at the second read.
    rtt_s : float
        Round trip of the second read (s).
    interval_s : float
        Wall time between the two reads (s).
    where : dict
        Each tag's registers (``220..221``) or OPC UA node id.
    word_order : str or None
        The Modbus word order used (None over OPC UA).
    warnings : list of str
        What looks wrong, one line each.
    """

    values: dict[str, float]
    rtt_s: float
    interval_s: float
    where: dict[str, str]
    word_order: str | None
    warnings: list[str]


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
    ParameterError
        If no link speaks the URL's scheme, or takes its options.
    """
    link = _open(url, tags, options)
    try:
        return link.read_all()
    except LinkError as exc:
        raise ConnectionError(str(exc)) from None
    finally:
        link.close()


def _open(url: str, tags: list[Tag], options: dict[str, Any]) -> PlcLink:
    """The link a run would open, without its heartbeat check.

    Raises
    ------
    ConnectionError
        If the PLC cannot be reached, refuses, or disagrees with the tag file.
    ParameterError
        If the URL or an option is one no link takes.
    """
    opts = {"timeout_s": PROBE_TIMEOUT_S, **options, "heartbeat_tag": None}
    try:
        return open_link(url, tags, opts)
    except LinkError as exc:
        raise ConnectionError(str(exc)) from None
    except ValueError as exc:
        raise ParameterError(f"probe {url}: {exc}") from None


def inspect(
    url: str,
    tags: list[Tag],
    *,
    cycle_ms: float = 50.0,
    speed: float = 1.0,
    interval_s: float = PROBE_INTERVAL_S,
    **options: Any,
) -> Probed:
    """Read every tag twice, ``interval_s`` apart, and say what looks wrong.

    ``cycle_ms`` and ``speed`` are the PLC's task cycle (ms) and wall-clock factor, which
    predict its heartbeat's count; ``options`` as for :func:`probe`.

    Raises
    ------
    ConnectionError
        If the PLC cannot be reached, refuses, or disagrees with the tag file.
    ParameterError
        If the URL or an option is one no link takes.
    """
    link = _open(url, tags, options)
    try:
        t0 = time.perf_counter()
        first, rtt0 = link.read_all()
        time.sleep(interval_s)
        t1 = time.perf_counter()
        second, rtt1 = link.read_all()
    except LinkError as exc:
        raise ConnectionError(str(exc)) from None
    finally:
        link.close()
    order = getattr(link, "word_order", None)
    dt_s = (t1 + rtt1 / 2) - (t0 + rtt0 / 2)  # between the middles of the reads
    warnings = _heartbeat_warnings(tags, first, second, dt_s, cycle_ms, speed, order)
    warnings += value_warnings(tags, second, order)
    warnings += _comm_fault_warnings(tags, second)
    where = {t.tag: _where(t, order) for t in tags}
    return Probed(second, rtt1, dt_s, where, order, warnings)


def _where(t: Tag, word_order: str | None) -> str:
    """A tag's registers (Modbus, ``word_order`` given) or node id."""
    if word_order is None:
        return t.opcua
    return str(t.modbus) if t.registers == 1 else f"{t.modbus}..{t.modbus + t.registers - 1}"


def _comm_fault_warnings(tags: list[Tag], values: dict[str, float]) -> list[str]:
    """Requests the PLC's own protocol servers failed to answer (role
    ``status:comm_faults``): a server that fails inside answers some clients nothing."""
    tag = TagRoles.of(tags).status.get("comm_faults")
    failed = values.get(tag, 0.0) if tag is not None else 0.0
    if not failed:
        return []
    return [f"{tag}: the PLC's servers failed {failed:.0f} requests inside themselves "
            "(their log names the cause); a link to them may be dead"]  # fmt: skip


def _heartbeat_warnings(
    tags: list[Tag],
    first: dict[str, float],
    second: dict[str, float],
    dt_s: float,
    cycle_ms: float,
    speed: float,
    word_order: str | None,
) -> list[str]:
    """Whether the PLC heartbeat counted, between two reads ``dt_s`` apart, as a task of
    ``cycle_ms`` at ``speed`` predicts."""
    tag = TagRoles.of(tags).plc_heartbeat
    if tag is None:
        return []
    a, b = first[tag], second[tag]
    if not (math.isfinite(a) and math.isfinite(b)):
        return [f"{tag} (the PLC heartbeat) is unreadable"]
    counted = (b - a) % UDINT
    predicted = dt_s * speed * 1e3 / cycle_ms
    said = (f"{tag} (the PLC heartbeat) counted {counted:.0f} in {dt_s:.2f} s where a "
            f"{cycle_ms:g} ms cycle at ×{speed:g} predicts {predicted:.0f}")  # fmt: skip
    if counted == 0:
        return [f"{said}: the PLC is not scanning, or the tag is not its heartbeat"]
    if word_order is not None and counted % WORD == 0:
        other = "little" if word_order == "big" else "big"
        return [f"{said}, in steps of {WORD}: the word order is wrong (read {word_order}; "
                f"try --word-order {other})"]  # fmt: skip
    if abs(counted / predicted - 1.0) > RATE_TOLERANCE:
        return [f"{said}: another speed (--speed) or cycle (--cycle-ms), or not the "
                "heartbeat's register?"]  # fmt: skip
    return []


def value_warnings(tags: list[Tag], values: dict[str, float], word_order: str | None) -> list[str]:
    """A REAL that is not finite, and a value outside its tag's ``range``, one line each."""
    hint = f" (word order {word_order}?)" if word_order is not None else ""
    out = []
    for t in tags:
        v = values.get(t.tag, math.nan)
        if t.iec_type == "REAL" and not math.isfinite(v):
            out.append(f"{t.tag} reads {v}: not a finite REAL{hint}")
        elif (
            t.plausible is not None
            and math.isfinite(v)
            and not (t.plausible[0] <= v <= t.plausible[1])
        ):
            lo, hi = t.plausible
            out.append(f"{t.tag} reads {v:.6g} {t.unit}".rstrip()
                       + f", outside its range [{lo:g}, {hi:g}]{hint}")  # fmt: skip
    return out
