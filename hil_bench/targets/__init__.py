"""The units under test: one :class:`~hil_bench.targets.base.Target` per kind, in one table.

A scenario's ``target:`` names a kind by name (``sil``, ``softplc``, ``embedded``) or a PLC
by URL, whose scheme names the kind (``opc.tcp://…``, ``modbus://…``). Each kind declares
the ``link:`` options it takes (:attr:`Target.link_options`, :mod:`.options`), against which
the scenario loader reads that mapping. A new kind is one module of this package and one
row of :data:`TARGETS` (docs/architecture.md).
"""

from __future__ import annotations

import contextlib
from pathlib import Path
from typing import TYPE_CHECKING

from hil_bench.clock import FastClock
from hil_bench.links import URL_FORMS, PlcLink
from hil_bench.targets.base import SPEED_BOUNDS, BrokenRunError, Target
from hil_bench.targets.embedded import EmbeddedTarget
from hil_bench.targets.modbus import ModbusTarget
from hil_bench.targets.opcua import OpcUaTarget
from hil_bench.targets.sil import SilTarget
from hil_bench.targets.softplc import SoftPlcTarget
from plc.tags import Tag

if TYPE_CHECKING:
    from hil_bench.scenario import Scenario

TARGETS: dict[str, type[Target]] = {
    "embedded": EmbeddedTarget,
    "sil": SilTarget,
    "softplc": SoftPlcTarget,
    "opc.tcp": OpcUaTarget,
    "modbus": ModbusTarget,
}
"""A target's name, or a URL's scheme, to its kind."""
DEFAULT_TARGET = "embedded"
"""The target of a scenario that names none: the soft-PLC as a child process, over OPC UA."""


def named_targets() -> list[str]:
    """The kinds a scenario names by name (not by URL)."""
    return [k for k, kind in TARGETS.items() if not kind.by_url]


def target_of(name: str) -> Target | None:
    """The target ``name`` (a kind's name or a PLC's URL) names, or None."""
    scheme, sep, rest = name.partition("://")
    kind = TARGETS.get(scheme) if sep and rest else TARGETS.get(name)
    if kind is None or kind.by_url != bool(sep):
        return None
    return kind(name)


def check_target(name: str) -> str | None:
    """Why ``name`` names no target, or None if it does."""
    if target_of(name) is not None:
        return None
    return f"expected {', '.join(sorted(named_targets()))}, {URL_FORMS}; got {name!r}"


def open_target(
    scenario: Scenario, tags: list[Tag], folder: Path, speed: float | None = None
) -> contextlib.AbstractContextManager[tuple[PlcLink, FastClock]]:
    """The link to the scenario's target and its clock, closed when the block ends; the
    target's :meth:`~Target.check` first.

    Raises
    ------
    ParameterError
        If the ST of a soft-PLC target does not compile.
    BrokenRunError
        If the PLC cannot be reached, or the soft-PLC does not start.
    """
    target = scenario.kind
    target.check(scenario)
    return target.open(scenario, tags, folder, speed)


__all__ = [
    "SPEED_BOUNDS",
    "TARGETS",
    "URL_FORMS",
    "BrokenRunError",
    "Target",
    "check_target",
    "open_target",
    "target_of",
]
