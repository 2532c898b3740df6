"""Timed scenario events, read from a scenario's ``timeline`` and applied by the runner.

Each event takes effect at the first step whose start time reaches its ``at_s``.
Events are manipulators in the runner's sense: they change the vessel (faults,
environment), the operator's panel (set-point, mode) or the link (comms loss),
and each one is written to the run's event log as it happens.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from dpkit.yamlfile import LineDict, Section, plain
from hil_bench.runner import Bench
from vessel_model import Environment
from vessel_model.params import VesselParameters
from vessel_model.sensors import channels_of

SENSOR_FAULTS = ("freeze", "drift", "jump", "dropout", "restore")
MODES = {"auto": 1.0, "standby": 0.0}
FAULT_KINDS = ("thruster_trip", "stuck_angle", "stuck_pitch", "generator_trip", "bus_tie_open",
               "comms_loss", *(f"sensor_{f}" for f in SENSOR_FAULTS if f != "restore"))  # fmt: skip
"""The events that are failures: expected alarms are looked for from the first of them."""
EVENT_KINDS = ("setpoint", "mode", "environment", *FAULT_KINDS, "sensor_restore")


@dataclass(frozen=True)
class Event:
    """One timed event.

    Attributes
    ----------
    at_s : float
        Simulated time it takes effect (s).
    kind : str
        One of :data:`EVENT_KINDS`.
    args : dict
        Its validated arguments (names as in the scenario file).
    line : int or None
        Line of the scenario file it came from.
    """

    at_s: float
    kind: str
    args: dict[str, Any] = field(default_factory=dict)
    line: int | None = None

    def describe(self) -> str:
        """The arguments as one line of text, for the event log."""
        if self.kind == "environment":
            return "; ".join(f"{k} {v}" for k, v in self.args["changes"].items())
        parts = []
        for value in self.args.values():
            if isinstance(value, dict):
                parts.extend(f"{k}={v:g}" for k, v in value.items())
            else:
                parts.append(f"{value:g}" if isinstance(value, float) else str(value))
        return " ".join(parts)


def read_timeline(
    root: Section, duration_s: float, vessel: VesselParameters, environment: dict
) -> tuple[Event, ...]:
    """The ``timeline`` list of a scenario, validated against the run and the vessel.

    Parameters
    ----------
    root : Section
        The scenario's top level.
    duration_s : float
        Events must fall inside the run (s).
    vessel : VesselParameters
        Names of thrusters, generators, ties and sensors are checked against it.
    environment : dict
        The scenario's ``environment`` mapping, which ``environment`` events change.

    Raises
    ------
    ParameterError
        Naming the file, line and key of the first bad event.
    """
    if not root.has("timeline") or root.raw("timeline") in (None, []):
        root.raw("timeline", None)
        return ()
    events = []
    env = plain(environment)
    for s in root.sections("timeline"):
        at = s.number("at_s", min_value=0.0)
        if at >= duration_s:
            raise s.error("at_s", f"at {at:g} s is outside the run ({duration_s:g} s)")
        kind = s.text("event", choices=EVENT_KINDS)
        if kind == "environment":
            args, env = _environment_change(s, env)
        else:
            args = _READERS[kind](s, vessel)
        s.done()
        events.append(Event(at, kind, args, s.data.lines.get("at_s")))
    return tuple(sorted(events, key=lambda e: e.at_s))


class Timeline:
    """The manipulator applying a scenario's events, and logging each.

    Parameters
    ----------
    events : sequence of Event
        Sorted by time.
    log : callable
        Called as ``log(t_s, kind, detail)`` when an event takes effect.
    """

    def __init__(self, events: tuple[Event, ...], log: Callable[[float, str, str], None]):
        self.events = events
        self.log = log
        self._next = 0
        self._restore_at_s = math.inf

    def __call__(self, t_s: float, bench: Bench) -> None:
        """Apply every event due by ``t_s``."""
        if t_s >= self._restore_at_s - 1e-9:
            self._restore_at_s = math.inf
            self.log(t_s, "comms_restored", "")
        events = self.events
        while self._next < len(events) and events[self._next].at_s <= t_s + 1e-9:
            event = events[self._next]
            self._next += 1
            _apply(event, bench)
            if event.kind == "comms_loss":
                self._restore_at_s = bench.link_down_until_s
            self.log(t_s, event.kind, event.describe())


def _apply(event: Event, bench: Bench) -> None:
    v, a, kind = bench.vessel, event.args, event.kind
    if kind == "setpoint":
        bench.operator.update(a)
    elif kind == "mode":
        bench.operator["mode"] = MODES[a["mode"]]
    elif kind == "environment":
        v.set_environment(a["environment"])
    elif kind in ("thruster_trip", "stuck_angle", "stuck_pitch"):
        v.set_thruster_fault(a["thruster"], kind.removeprefix("thruster_"))
    elif kind == "generator_trip":
        v.plant.trip_generator(a["generator"])
    elif kind == "bus_tie_open":
        v.plant.set_tie(a["tie"], False)
    elif kind == "comms_loss":
        bench.link_down_until_s = max(bench.link_down_until_s, event.at_s + a["duration_s"])
    else:
        mode = kind.removeprefix("sensor_")
        amount = a.get("rate") or a.get("size")
        v.fail_sensor(a["sensor"], "none" if mode == "restore" else mode, amount)


# ------------------------------------------------------------------ readers
def _setpoint(s: Section, vessel: VesselParameters) -> dict:
    out = {k: s.number(k) for k in ("north_m", "east_m") if s.has(k)}
    if s.has("heading_deg"):
        out["heading_deg"] = s.number("heading_deg", min_value=0.0, max_value=360.0)
    if not out:
        raise s.error("event", "a set-point change needs north_m, east_m or heading_deg")
    return out


def _mode(s: Section, vessel: VesselParameters) -> dict:
    return {"mode": s.text("mode", choices=tuple(MODES))}


def _thruster(kind: str | None) -> Callable[[Section, VesselParameters], dict]:
    def read(s: Section, vessel: VesselParameters) -> dict:
        names = {t.name: t.kind for t in vessel.thrusters}
        name = s.text("thruster", choices=tuple(names))
        if kind is not None and names[name] != kind:
            raise s.error(
                "thruster", f"{name} is {_a(names[name])} thruster; this fault needs {_a(kind)} one"
            )
        return {"thruster": name}

    return read


def _a(word: str) -> str:
    return f"an {word}" if word[0] in "aeiou" else f"a {word}"


def _generator(s: Section, vessel: VesselParameters) -> dict:
    names = tuple(g.name for g in vessel.power_plant.generators)
    return {"generator": s.text("generator", choices=names)}


def _tie(s: Section, vessel: VesselParameters) -> dict:
    names = tuple(t.name for t in vessel.power_plant.ties)
    if not names:
        raise s.error("event", f"vessel {vessel.name} has no bus tie")
    return {"tie": s.text("tie", names[0] if len(names) == 1 else None, choices=names)}


def _comms(s: Section, vessel: VesselParameters) -> dict:
    return {"duration_s": s.number("duration_s", positive=True)}


def _sensor(fault: str) -> Callable[[Section, VesselParameters], dict]:
    amount_key = {"drift": "rate", "jump": "size"}.get(fault)

    def read(s: Section, vessel: VesselParameters) -> dict:
        sensors = {p.name: p for p in vessel.sensors}
        name = s.text("sensor", choices=tuple(sensors))
        out: dict[str, Any] = {"sensor": name}
        if amount_key is not None:
            amounts = s.section(amount_key)
            channels = tuple(ch for ch, _, _ in channels_of(sensors[name]))
            out[amount_key] = {}
            for ch in amounts.data:
                if ch not in channels:
                    raise amounts.error(
                        str(ch),
                        f"sensor {name} has no channel {ch!r}; it has {', '.join(channels)}",
                    )
                out[amount_key][ch] = amounts.number(ch)
            if not out[amount_key]:
                raise s.error(amount_key, f"give a value for one of {', '.join(channels)}")
        return out

    return read


_READERS: dict[str, Callable[[Section, VesselParameters], dict]] = {
    "setpoint": _setpoint,
    "mode": _mode,
    "thruster_trip": _thruster(None),
    "stuck_angle": _thruster("azimuth"),
    "stuck_pitch": _thruster("tunnel"),
    "generator_trip": _generator,
    "bus_tie_open": _tie,
    "comms_loss": _comms,
    **{f"sensor_{f}": _sensor(f) for f in SENSOR_FAULTS},
}


def _environment_change(s: Section, env: dict) -> tuple[dict, dict]:
    """Merge the event's wind, current, waves or seed into the environment so far.

    The merged mapping keeps the event's line numbers, so a bad value is reported
    where the event wrote it.
    """
    changes = {k: v for k, v in s.data.items() if k not in ("at_s", "event")}
    if not changes:
        raise s.error("event", "an environment change needs wind, current or waves")
    merged = LineDict(env)
    merged.lines = {k: s.data.lines[k] for k in changes}
    for key, value in changes.items():
        s.raw(key)
        base = env.get(key)
        if isinstance(value, dict) and isinstance(base, dict):
            both = LineDict({**base, **value})
            both.lines = dict(getattr(value, "lines", {}))
            merged[key] = both
        else:
            merged[key] = value
    environment = Environment.from_dict(merged, s.where, s.path)
    return {"environment": environment, "changes": plain(changes)}, plain(merged)
