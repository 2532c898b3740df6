"""Timed scenario events, read from a scenario's ``timeline`` and applied by the runner.

Each event takes effect at the first step whose start time reaches its ``at_s``.
Events are manipulators in the runner's sense: they change the vessel (faults,
environment), the operator's panel (set-point, mode) or the link (comms loss),
and each one is written to the run's event log as it happens.

Each kind of event is one entry of :data:`EVENTS`: how it is read from the scenario
file, how it is applied to the bench, how it is described in the event log, and
whether it is a failure. A new kind is one entry there.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from dpkit.yamlfile import LineDict, Section, plain
from vessel_model import Environment
from vessel_model.params import VesselParameters
from vessel_model.sensor_params import channels_of, value_channels

if TYPE_CHECKING:  # the runner loads the simulator's kernels: reading a timeline needs none
    from hil_bench.runner import Bench

MODES = {"auto": 1.0, "standby": 0.0}


@dataclass
class ReadContext:
    """What an event's reader checks it against.

    Attributes
    ----------
    vessel : VesselParameters
        Names of thrusters, generators, ties and sensors.
    environment : dict
        The scenario's environment as changed by the events read so far.
    """

    vessel: VesselParameters
    environment: dict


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
        return EVENTS[self.kind].describe(self.args)


def describe_args(args: dict) -> str:
    """Each argument's value, a mapping's as ``key=value``, space separated."""
    parts = []
    for value in args.values():
        if isinstance(value, dict):
            parts.extend(f"{k}={v:g}" for k, v in value.items())
        else:
            parts.append(f"{value:g}" if isinstance(value, float) else str(value))
    return " ".join(parts)


@dataclass(frozen=True)
class EventKind:
    """How one kind of event is read, applied and described.

    Attributes
    ----------
    read : callable
        ``read(section, context) -> args``: the event's validated arguments; raises
        ``ParameterError`` (via ``section.error``) naming the file, line and key.
    apply : callable
        ``apply(event, bench)``: make it happen, at the first step due.
    describe : callable
        ``describe(args) -> str``: one line for the event log.
    fault : bool
        A failure: expected alarms are looked for from the first one.
    """

    read: Callable[[Section, ReadContext], dict]
    apply: Callable[[Event, Bench], None]
    describe: Callable[[dict], str] = describe_args
    fault: bool = False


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
    context = ReadContext(vessel, plain(environment))
    for s in root.sections("timeline"):
        at = s.number("at_s", min_value=0.0)
        if at >= duration_s:
            raise s.error("at_s", f"at {at:g} s is outside the run ({duration_s:g} s)")
        kind = s.text("event", choices=EVENT_KINDS)
        args = EVENTS[kind].read(s, context)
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
        Called as ``log(t_s, kind, detail)`` when an event takes effect, and as
        ``log(t_s, "comms_restored", "")`` when a comms loss ends.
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
            EVENTS[event.kind].apply(event, bench)
            if bench.link_down_until_s > t_s + 1e-9:  # a comms loss began or goes on
                self._restore_at_s = bench.link_down_until_s
            self.log(t_s, event.kind, event.describe())


# ------------------------------------------------------------------ kinds
def _setpoint(s: Section, context: ReadContext) -> dict:
    out = {k: s.number(k) for k in ("north_m", "east_m") if s.has(k)}
    if s.has("heading_deg"):
        out["heading_deg"] = s.number("heading_deg", min_value=0.0, max_value=360.0)
    if not out:
        raise s.error("event", "a set-point change needs north_m, east_m or heading_deg")
    return out


def _apply_setpoint(event: Event, bench: Bench) -> None:
    bench.operator.update(event.args)


def _mode(s: Section, context: ReadContext) -> dict:
    return {"mode": s.text("mode", choices=tuple(MODES))}


def _apply_mode(event: Event, bench: Bench) -> None:
    bench.operator["mode"] = MODES[event.args["mode"]]


def _environment(s: Section, context: ReadContext) -> dict:
    """Merge the event's wind, current, waves or seed into the environment so far.

    The merged mapping keeps the event's line numbers, so a bad value is reported
    where the event wrote it.
    """
    env = context.environment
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
    context.environment = plain(merged)
    return {"environment": environment, "changes": plain(changes)}


def _apply_environment(event: Event, bench: Bench) -> None:
    bench.vessel.set_environment(event.args["environment"])


def _describe_environment(args: dict) -> str:
    return "; ".join(f"{k} {v}" for k, v in args["changes"].items())


def _thruster_fault(fault: str, kind: str | None = None) -> EventKind:
    """A thruster fails as ``fault`` (``trip``, ``stuck_angle``, ...); only one of ``kind``."""

    def read(s: Section, context: ReadContext) -> dict:
        names = {t.name: t.kind for t in context.vessel.thrusters}
        name = s.text("thruster", choices=tuple(names))
        if kind is not None and names[name] != kind:
            raise s.error(
                "thruster", f"{name} is {_a(names[name])} thruster; this fault needs {_a(kind)} one"
            )
        return {"thruster": name}

    def apply(event: Event, bench: Bench) -> None:
        bench.vessel.set_thruster_fault(event.args["thruster"], fault)

    return EventKind(read, apply, fault=True)


def _a(word: str) -> str:
    return f"an {word}" if word[0] in "aeiou" else f"a {word}"


def _generator(s: Section, context: ReadContext) -> dict:
    names = tuple(g.name for g in context.vessel.power_plant.generators)
    return {"generator": s.text("generator", choices=names)}


def _apply_generator_trip(event: Event, bench: Bench) -> None:
    bench.vessel.plant.trip_generator(event.args["generator"])


def _tie(s: Section, context: ReadContext) -> dict:
    vessel = context.vessel
    names = tuple(t.name for t in vessel.power_plant.ties)
    if not names:
        raise s.error("event", f"vessel {vessel.name} has no bus tie")
    return {"tie": s.text("tie", names[0] if len(names) == 1 else None, choices=names)}


def _apply_tie_open(event: Event, bench: Bench) -> None:
    bench.vessel.plant.set_tie(event.args["tie"], False)


def _comms(s: Section, context: ReadContext) -> dict:
    return {"duration_s": s.number("duration_s", positive=True)}


def _apply_comms_loss(event: Event, bench: Bench) -> None:
    until_s = event.at_s + event.args["duration_s"]
    bench.link_down_until_s = max(bench.link_down_until_s, until_s)


def _sensor_fault(mode: str, amount_key: str | None = None) -> EventKind:
    """A sensor fails as ``mode`` (``freeze``, ``drift``, ...; ``none`` restores it), by an
    amount per channel named ``amount_key`` in the scenario (``rate``, ``size``) if any."""

    def read(s: Section, context: ReadContext) -> dict:
        sensors = {p.name: p for p in context.vessel.sensors}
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

    def apply(event: Event, bench: Bench) -> None:
        amount = event.args.get(amount_key) if amount_key is not None else None
        bench.vessel.fail_sensor(event.args["sensor"], mode, amount)

    return EventKind(read, apply, fault=mode != "none")


NONFINITE = {"nan": math.nan, "inf": math.inf, "-inf": -math.inf}
"""What a ``sensor_nan`` event's channels can read, by the name its ``value`` key gives."""


def _sensor_nan(s: Section, context: ReadContext) -> dict:
    """Sensor name, ``value`` (``nan``, ``inf`` or ``-inf``) and an optional ``duration_s``."""
    names = tuple(p.name for p in context.vessel.sensors)
    out: dict[str, Any] = {"sensor": s.text("sensor", choices=names)}
    out["value"] = s.text("value", "nan", choices=tuple(NONFINITE))
    if s.has("duration_s"):
        out["duration_s"] = s.number("duration_s", positive=True)
    return out


def _apply_sensor_nan(event: Event, bench: Bench) -> None:
    a = event.args
    p = next(p for p in bench.vessel.sensors.params if p.name == a["sensor"])
    bad = NONFINITE[a["value"]]
    amount = dict.fromkeys(value_channels(p), bad)
    bench.vessel.fail_sensor(a["sensor"], "nan", amount, a.get("duration_s", math.inf))


EVENTS: dict[str, EventKind] = {
    "setpoint": EventKind(_setpoint, _apply_setpoint),
    "mode": EventKind(_mode, _apply_mode),
    "environment": EventKind(_environment, _apply_environment, _describe_environment),
    "thruster_trip": _thruster_fault("trip"),
    "stuck_angle": _thruster_fault("stuck_angle", "azimuth"),
    "stuck_pitch": _thruster_fault("stuck_pitch", "tunnel"),
    "generator_trip": EventKind(_generator, _apply_generator_trip, fault=True),
    "bus_tie_open": EventKind(_tie, _apply_tie_open, fault=True),
    "comms_loss": EventKind(_comms, _apply_comms_loss, fault=True),
    "sensor_freeze": _sensor_fault("freeze"),
    "sensor_drift": _sensor_fault("drift", "rate"),
    "sensor_jump": _sensor_fault("jump", "size"),
    "sensor_dropout": _sensor_fault("dropout"),
    "sensor_nan": EventKind(_sensor_nan, _apply_sensor_nan, fault=True),
    "sensor_restore": _sensor_fault("none"),
}
"""Every kind of timeline event, by the name a scenario's ``event`` key gives it."""
EVENT_KINDS = tuple(EVENTS)
FAULT_KINDS = tuple(kind for kind, e in EVENTS.items() if e.fault)
"""The events that are failures: expected alarms are looked for from the first of them."""
