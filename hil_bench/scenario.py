"""Scenario files: loading and validation into a :class:`Scenario`."""

from __future__ import annotations

import hashlib
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

from dpkit.yamlfile import LineDict, ParameterError, Section, load_yaml, plain
from hil_bench.criteria import Criteria, Defaults, read_criteria
from hil_bench.faults import Event, read_timeline
from hil_bench.limits import MAX_DURATION_S, MAX_PREROLL_S
from hil_bench.preroll import PREROLL_S, RAMP_S, STATES, Preroll
from hil_bench.targets import (
    DEFAULT_TARGET,
    SPEED_BOUNDS,
    TARGETS,
    Target,
    check_target,
    target_of,
)
from plc import ST_DIR
from plc.cycle import check_cycle, shipped_cycle_s
from plc.param_schema import ESTIMATORS
from plc.softplc.task import TaskConfig, read_task_config
from plc.tags import BENCH_HEARTBEAT, PLC_HEARTBEAT, TAGS_FILE, load_roles
from vessel_model import Environment
from vessel_model.params import VesselParameters, read_vessel_file

MIN_DT_S = 0.001
"""The shortest fixed step (s): a PLC task cycle is a whole number of milliseconds."""
MAX_NAME = 100
"""The longest scenario ``name`` (characters): it names the run folder."""
MAX_LOG_ROWS = 1_000_000
"""The most rows a run's log may have (``duration_s / log_interval_s``): the grader and the
report hold them in memory (a day at the default 0.1 s is 864,000)."""


def _name(s: Section) -> str:
    """The ``name``: it names the run folder, so one line of printable characters, with no
    path separator, no space at either end, at most :data:`MAX_NAME` long."""
    name = s.text("name")
    if not name.strip():
        raise s.error("name", "must not be empty")
    bad = next((c for c in name if not c.isprintable() or c in "/\\"), None)
    if bad is not None:
        raise s.error("name", f"must not hold {bad!r}: it names the run folder")
    if name != name.strip():
        raise s.error("name", "must not begin or end with a space")
    if len(name) > MAX_NAME:
        raise s.error("name", f"must be at most {MAX_NAME} characters, got {len(name)}")
    return name


def needed_roles(params: VesselParameters, criteria: dict) -> list[str]:
    """The tag roles a run of the vessel ``params`` relies on: both heartbeats, each
    thruster's thrust demand (drawn in the report) and, unless ``criteria`` turn
    ``no_watchdog_trip`` off, the watchdog alarm and the task's stopped status."""
    roles = [BENCH_HEARTBEAT, PLC_HEARTBEAT, *(f"demand:{t.name}" for t in params.thrusters)]
    if criteria.get("no_watchdog_trip", True) is not False:
        roles += ["alarm:watchdog", "status:stopped"]
    return roles


def _plc_timing(s: Section) -> TaskConfig:
    """The ``plc`` section: task cycle, execution-time model and delays (and ``st``, read
    by :func:`_st_path`, and ``speed``, by :func:`_embedded_speed`)."""
    config = read_task_config(s)
    s.raw("st", None)
    s.raw("estimator", None)
    _embedded_speed(s)
    s.done()
    return config


def _embedded_speed(s: Section) -> float:
    """The ``plc`` section's ``speed``: the wall-clock factor of the soft-PLC the bench starts
    itself (``embedded``), and so the default ``link.speed`` of that target (default 1)."""
    return s.number("speed", 1.0, min_value=SPEED_BOUNDS[0], max_value=SPEED_BOUNDS[1])


def _check_cycle(s: Section, task: TaskConfig, st_path: Path) -> None:
    """The task's ``cycle_ms`` against the ``GVL_PAR.rCycleS`` of the ST at ``st_path``
    where it is known before compiling (the shipped ST, also the SIL reference's); any
    other ST is checked when the soft-PLC compiles it."""
    cycle_s = shipped_cycle_s(st_path)
    if cycle_s is not None:
        try:
            check_cycle(task.cycle_ms, cycle_s, "plc.cycle_ms", "GVL_PAR.rCycleS (plc/params.yaml)")
        except ParameterError as exc:
            raise s.error("cycle_ms", str(exc)) from None


def _st_path(s: Section) -> Path:
    """The ``plc`` section's ``st``: the ST folder or file the soft-PLC runs, resolved
    against the scenario's folder (default ``plc/st``)."""
    if not s.has("st"):
        return ST_DIR
    path = Path(s.where_of("st")).parent / s.text("st")
    if not path.exists():
        raise s.error("st", f"no such ST folder or file {path}")
    return path


def _link_options(
    s: Section,
    kind: Target,
    default_speed: float,
    overrides: Mapping[str, object],
    target_file: str | None,
) -> tuple[dict, list[str]]:
    """The ``link`` section, read against the options ``kind`` declares: its values (paths
    resolved against the folder of the file that states them, ``speed`` by default
    ``default_speed``), and the keys dropped.

    A key only another kind takes is refused, naming the kinds that take it, unless the
    target was overridden (``overrides`` has ``target``) or is stated by another file than
    the key (``target_file``: a file that ``extends`` a base with a target of its own):
    then it was the base's target's, and it is dropped. A key the overrides set is never
    dropped.

    Raises
    ------
    ParameterError
        At the file:line of the first bad key.
    """
    out: dict = {}
    for option in kind.link_options:
        value = option.read(s, default_speed if option.key == "speed" else None)
        if value is not None:
            out[option.key] = value
    dropped = []
    for key in s.data:
        if kind.link_option(str(key)) is not None:
            continue
        takers = [k.form() for k in TARGETS.values() if k.link_option(str(key)) is not None]
        if not takers:
            raise s.error(str(key), "unknown key")
        inherited = target_file is not None and s.where_of(str(key)) != target_file
        if ("target" in overrides or inherited) and f"link.{key}" not in overrides:
            dropped.append(str(key))
            continue
        why = f"not an option of the target {kind.name}; {_taken_by(takers)}"
        if f"link.{key}" in overrides:  # no line of the file states it
            raise ParameterError(f"{s.where}: link.{key}, set on the command line: {why}")
        raise s.error(str(key), why)
    return out, dropped


def _taken_by(forms: list[str]) -> str:
    """Which kinds of target take an option, said in a message."""
    if len(forms) == 1:
        return f"only {forms[0]} targets take it"
    return f"only {', '.join(forms[:-1])} and {forms[-1]} targets take it"


@dataclass(frozen=True)
class Scenario:
    """One run, as its file describes it.

    Attributes
    ----------
    name, description : str
    vessel : str
        Bundled vessel name or path to a vessel file (resolved against the scenario's folder).
    duration_s, dt_s : float
        Simulated duration and fixed step.
    log_interval_s : float
        Simulated time between rows of the run's log.
    environment : Environment
    initial_eta : tuple of float
        Start position and heading (m, m, rad).
    preroll : Preroll or None
        A settled start (``initial: {state: settled}``): the closed loop runs this long
        before t = 0; None starts at rest at t = 0 (``state: rest``, the default).
    setpoint : tuple of float
        Operator set-point north (m), east (m), heading (deg); auto-position from the start.
    target : str
        A kind's name or a PLC's URL (:data:`hil_bench.targets.TARGETS`).
    plc : TaskConfig
        Task timing of the emulated PLC (``softplc`` and ``embedded``).
    link : dict
        The ``link:`` options, each as the kind of :attr:`target` declares it
        (:attr:`Target.link_options <hil_bench.targets.base.Target.link_options>`): every
        kind's ``tags`` (file) and ``speed`` (wall-clock factor agreed with a soft-PLC; 1
        for a real PLC), and the kind's own (``timeout_s``, ``word_order``, ``security``,
        ...). An option with a default is always there.
    timeline : tuple of Event
        Timed events, sorted.
    criteria : Criteria
    source, sha256 : str
        File the scenario came from, and the hash of its text and of the files it extends.
    sources : tuple of str
        That file, then each file it extends, in order.
    data : dict
        The scenario as run: its mapping with the ``extends`` chain merged and the
        overrides applied.
    st_path : path
        The ST program of the ``softplc`` and ``embedded`` targets (``plc.st``).
    estimator : str or None
        ``plc.estimator``: ``lowpass`` or ``observer``, set on the regulator of the
        in-process targets; None runs the one of ``plc/params.yaml``.
    overrides : dict
        What the command line changed, and what that changed in turn, by dotted key
        (``duration_s``, ``criteria.settle_s``, ``link.speed``, ...).
    """

    name: str
    description: str
    vessel: str
    duration_s: float
    dt_s: float
    log_interval_s: float
    environment: Environment
    initial_eta: tuple[float, float, float]
    setpoint: tuple[float, float, float]
    target: str
    plc: TaskConfig
    link: dict
    timeline: tuple[Event, ...]
    criteria: Criteria
    source: str
    sha256: str
    sources: tuple[str, ...]
    data: dict
    preroll: Preroll | None = None
    overrides: dict = field(default_factory=dict)
    st_path: Path = ST_DIR
    estimator: str | None = None

    @property
    def kind(self) -> Target:
        """The kind of unit under test :attr:`target` names."""
        target = target_of(self.target)
        assert target is not None, self.target  # checked as the file was read
        return target


def _estimator(s: Section, target: Target) -> str | None:
    """The ``plc`` section's ``estimator``; only some targets can be switched."""
    if not s.has("estimator"):
        return None
    name = s.text("estimator", choices=ESTIMATORS)
    if not target.switches_estimator:
        raise s.error("estimator", f"is set on an in-process regulator (target sil or "
                      f"softplc), not {target.name}")  # fmt: skip
    return name


def _resolve(path: Path, chain: tuple[Path, ...] = ()) -> tuple[LineDict, tuple[Path, ...]]:
    """The mapping of ``path`` over the files it ``extends``, and the files read.

    Mappings merge key by key, at every depth (:func:`_merge`): a file states only what it
    changes of the file it extends. Every other value (a number, a string, a list such as
    ``timeline``) replaces the one it extends whole. Every key keeps the file and line it
    came from, for messages and for the paths it gives.
    """
    data = load_yaml(path)
    if not isinstance(data, dict):
        raise ParameterError(f"{path}: expected a mapping of scenario keys")
    _set_origin(data, str(path))
    if "extends" not in data:
        return data, (*chain, path)
    root = Section(data, str(path))
    base = path.parent / root.text("extends")
    if base.resolve() in {p.resolve() for p in (*chain, path)}:
        raise root.error("extends", f"{base} extends itself (a cycle)")
    if not base.is_file():
        raise root.error("extends", f"no scenario file {base}")
    merged, files = _resolve(base, (*chain, path))
    return _merge(merged, {k: v for k, v in data.items() if k != "extends"}, data), files


def _set_origin(data: LineDict, origin: str) -> None:
    """Mark every key of ``data``, and of the mappings in it, as from the file ``origin``."""
    data.origins = dict.fromkeys(data, origin)
    for value in data.values():
        if isinstance(value, LineDict):
            _set_origin(value, origin)


def _merge(base: LineDict, top: dict, where: LineDict) -> LineDict:
    """``base`` with each key of ``top`` (read from the mapping ``where``) set: a mapping
    over a mapping is merged the same way, anything else replaces."""
    out = LineDict(base)
    out.lines, out.origins, out.line = dict(base.lines), dict(base.origins), base.line
    for key, value in top.items():
        if isinstance(value, LineDict) and isinstance(base.get(key), LineDict):
            value = _merge(base[key], value, value)
        out[key] = value
        out.lines[key] = where.lines[key]
        out.origins[key] = where.origins[key]
    return out


def load_scenario(path: str | Path, overrides: Mapping[str, object] | None = None) -> Scenario:
    """Read and validate a scenario file, with ``overrides`` (dotted keys) applied first.

    Raises
    ------
    ParameterError
        Naming the file, line and key of the first problem.
    """
    path = Path(path)
    where = str(path)
    data, files = _resolve(path)
    if overrides:
        data = _overridden(data, overrides)
    root = Section(data, where)
    vessel = root.text("vessel", "psv")
    local = Path(root.where_of("vessel")).parent / vessel
    if local.suffix in (".yaml", ".yml") and local.exists():
        vessel = str(local)
    try:
        params = read_vessel_file(vessel)
    except ParameterError as exc:
        raise root.error("vessel", str(exc)) from None
    dt = root.number("dt_s", 0.05, min_value=MIN_DT_S, max_value=1.0)
    duration = root.number("duration_s", positive=True, max_value=MAX_DURATION_S)
    if duration < dt:
        raise root.error("duration_s", f"shorter than one step ({dt:g} s)")
    log_interval = root.number("log_interval_s", max(dt, 0.1), positive=True, max_value=60.0)
    steps = log_interval / dt
    if round(steps) < 1 or abs(steps - round(steps)) > 1e-6:
        raise root.error("log_interval_s", f"must be a whole number of steps ({dt:g} s)")
    if (rows := duration / log_interval) > MAX_LOG_ROWS:
        raise root.error("log_interval_s", f"{log_interval:g} s gives {rows:.3g} log rows in "
                         f"{duration:g} s; at most {MAX_LOG_ROWS:,}")  # fmt: skip
    env_section = root.section("environment", {})
    environment = Environment.from_dict(env_section.data, env_section.where, "environment")
    init = root.section("initial", {})
    eta = (
        init.number("north_m", 0.0),
        init.number("east_m", 0.0),
        math.radians(init.number("heading_deg", 0.0, min_value=0.0, max_value=360.0)),
    )
    preroll = _preroll(init)
    init.done()
    sp = root.section("setpoint", {})
    setpoint = (
        sp.number("north_m", eta[0]),
        sp.number("east_m", eta[1]),
        sp.number("heading_deg", math.degrees(eta[2]), min_value=0.0, max_value=360.0),
    )
    sp.done()
    target = root.text("target", DEFAULT_TARGET)
    if (problem := check_target(target)) is not None:
        raise root.error("target", problem)
    kind = target_of(target)
    link_section = root.section("link", {})
    # a network PLC runs at 1 (an AC500) unless the link says otherwise; the soft-PLC the
    # bench starts itself runs at the plc section's speed
    link, dropped = _link_options(
        link_section,
        kind,
        kind.default_speed(_embedded_speed(root.section("plc", {}))),
        overrides or {},
        root.where_of("target") if "target" in root.data else None,
    )
    criteria_section = root.section("criteria", {})
    try:  # the roles the bench, the grader and the report rely on
        roles = load_roles(link.get("tags", TAGS_FILE))
        roles.require_all(needed_roles(params, criteria_section.data))
    except ParameterError as exc:
        if "tags" not in link:
            raise
        raise link_section.error("tags", str(exc)) from None
    plc = _plc_timing(root.section("plc", {}))
    st_path = _st_path(root.section("plc", {}))
    if not kind.by_url:  # a network PLC's GVL_PAR is its own
        _check_cycle(root.section("plc", {}), plc, st_path if kind.runs_st else ST_DIR)
    criteria = read_criteria(
        criteria_section,
        Defaults(duration, params.tables.lpp_m, roles.alarms, plc, preroll is not None),
    )
    scenario = Scenario(
        name=_name(root),
        description=str(root.raw("description", "")).strip(),
        vessel=vessel,
        duration_s=duration,
        dt_s=dt,
        log_interval_s=log_interval,
        environment=environment,
        initial_eta=eta,
        setpoint=setpoint,
        target=target,
        plc=plc,
        link=link,
        timeline=read_timeline(root, duration, params, env_section.data),
        criteria=criteria,
        source=where,
        sha256=hashlib.sha256(b"".join(f.read_bytes() for f in files)).hexdigest(),
        sources=tuple(str(f) for f in files),
        data=_without(plain({k: v for k, v in data.items() if k != "extends"}), dropped),
        preroll=preroll,
        overrides=dict(overrides or {}),
        st_path=st_path,
        estimator=_estimator(root.section("plc", {}), kind),
    )
    root.done()
    return scenario


def _without(data: dict, link_keys: list[str]) -> dict:
    """``data`` without the ``link_keys`` of its ``link`` mapping (and without the mapping,
    if that empties it)."""
    if not link_keys:
        return data
    link = {k: v for k, v in data["link"].items() if k not in link_keys}
    return {k: link if k == "link" else v for k, v in data.items() if k != "link" or link}


def _preroll(init: Section) -> Preroll | None:
    """The ``initial`` section's ``state`` (``rest`` or ``settled``) and its pre-roll."""
    state = init.text("state", "rest", choices=STATES)
    if state == "rest":
        for key in ("preroll_s", "ramp_s"):
            if init.has(key):
                raise init.error(key, "only for a settled start (state: settled)")
        return None
    preroll_s = init.number("preroll_s", PREROLL_S, positive=True, max_value=MAX_PREROLL_S)
    ramp_s = init.number("ramp_s", min(RAMP_S, preroll_s), min_value=0.0)
    if ramp_s > preroll_s:
        raise init.error("ramp_s", f"{ramp_s:g} s is longer than the pre-roll ({preroll_s:g} s)")
    return Preroll(preroll_s, ramp_s)


def _overridden(data: LineDict, overrides: Mapping[str, object]) -> LineDict:
    """``data`` with each dotted key of ``overrides`` set (``link.speed``: ``speed`` of
    ``link``); each key keeps the file it came from, against which paths resolve."""
    out = LineDict(data)
    out.lines, out.origins = dict(data.lines), dict(data.origins)
    for dotted, value in overrides.items():
        head, _, key = dotted.partition(".")
        if key:
            was = out.get(head)
            section = LineDict(was or {})
            section.lines = dict(getattr(was, "lines", {}))
            section.origins = dict(getattr(was, "origins", {}))
            section.line = getattr(was, "line", None)
            section[key] = value
            value = section
        out[head] = value
    return out
