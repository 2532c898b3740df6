"""One scenario run end to end: the run folder, the target, the recorded run, the grade and
the report.

The folder's ``scenario.yaml`` and ``run.json`` are written before the first step
and the log streams while the run goes, so whatever stops the run, what was
recorded stays. Grading and the report are drawn from the folder alone
(:func:`finish`), the same way for a finished run and for one that was killed.
"""

from __future__ import annotations

import contextlib
import dataclasses
import gc
import json
import math
import platform
import re
import time
from collections.abc import Callable
from contextlib import nullcontext
from dataclasses import dataclass
from datetime import UTC, datetime
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from dpkit.yamlfile import ParameterError
from hil_bench.atomic import write_text_atomic
from hil_bench.criteria import Criteria, alarm_tags, number
from hil_bench.faults import Timeline
from hil_bench.grading import PASSING, Grader, first_fault_s, wallclock_speed
from hil_bench.live import LiveView
from hil_bench.overrides import override
from hil_bench.plc_cycle import status_tags
from hil_bench.plc_state import PlcStateEvents
from hil_bench.preroll import run_preroll
from hil_bench.provenance import run_inputs
from hil_bench.readiness import wait_ready
from hil_bench.recorder import LogWriteError, Recorder, log_columns
from hil_bench.runlog import iter_log, read_events, read_meta, read_run
from hil_bench.runner import Bench, Observer, RunStats, SimulationDivergedError, run
from hil_bench.scenario import Scenario
from hil_bench.start_check import check_start
from hil_bench.targets import BrokenRunError, open_target
from plc.param_schema import ESTIMATORS
from plc.reference.params import load_parameters
from plc.tags import TAGS_FILE, Tag, TagRoles, load_tags
from vessel_model import Vessel, load_vessel

RUNS_DIR = Path("runs")
PACKAGES = ("dp-hil-bench", "numpy", "scipy", "numba", "lark", "asyncua", "pymodbus", "matplotlib")


class RunInterrupted(KeyboardInterrupt):
    """The run was stopped (Ctrl-C, SIGTERM); ``result`` is graded from what was recorded."""

    def __init__(self, result: RunResult) -> None:
        super().__init__("run stopped")
        self.result = result


class RunStoppedError(BrokenRunError):
    """The run could not go on (its log could not be written); ``result`` is graded from
    what was recorded, or None if the folder could take no summary either."""

    def __init__(self, reason: str, result: RunResult | None) -> None:
        super().__init__(reason)
        self.result = result


@dataclass(frozen=True)
class RunResult:
    """A graded run: its folder, its summary (``summary.json``) and where the report is."""

    folder: Path
    summary: dict
    report: Path
    report_error: str | None = None
    """Why the report could not be written (a full disk), if it could not."""

    @property
    def verdict(self) -> str:
        """PASS, FAIL, XFAIL or XPASS."""
        return self.summary["verdict"]

    @property
    def passed(self) -> bool:
        """The run is complete and met its criteria, or failed them as the scenario predicts."""
        return self.summary["passed"]


def new_run_folder(scenario: Scenario, out: Path | None = None) -> Path:
    """A fresh folder for a run: ``out`` itself if given, else ``runs/<name>-<UTC time>``."""
    if out is None:
        stamp = datetime.now(UTC).strftime("%Y%m%d-%H%M%S")
        out = RUNS_DIR / f"{re.sub(r'[^A-Za-z0-9_.-]', '_', scenario.name)}-{stamp}"
        k = 1
        base = out
        while out.exists():
            k += 1
            out = base.with_name(f"{base.name}-{k}")
    out.mkdir(parents=True, exist_ok=True)
    return out


def _versions() -> dict[str, str]:
    out = {"python": platform.python_version()}
    for name in PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def _estimator_of(scenario: Scenario) -> str | None:
    """``lowpass`` or ``observer``: the scenario's ``plc.estimator``, else, for the shipped
    ST and the reference, that of ``plc/params.yaml``; None for a PLC's own GVL_PAR."""
    if scenario.estimator is not None:
        return scenario.estimator
    if scenario.kind.runs_params_file(scenario):
        return ESTIMATORS[load_parameters().estimator]
    return None


def _waves(scenario: Scenario) -> dict | None:
    """The sea of the scenario (``hs_m``, ``tp_s``, ``from_deg``), for the report's wave
    peak; None in calm water."""
    waves = scenario.environment.waves
    if waves is None:
        return None
    return {"hs_m": waves.hs_m, "tp_s": waves.tp_s, "from_deg": waves.from_deg}


def _meta(scenario: Scenario, vessel: Vessel, tags: list[Tag], overrides: dict) -> dict:
    p = vessel.params
    program, inputs = run_inputs(scenario)
    return {
        "scenario": scenario.name,
        "description": scenario.description,
        "source": scenario.source,
        "sources": list(scenario.sources),
        "sha256": scenario.sha256,
        "target": scenario.target,
        "mode": scenario.kind.mode,
        "estimator": _estimator_of(scenario),
        "overrides": overrides,
        "started_utc": datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "duration_s": scenario.duration_s,
        "dt_s": scenario.dt_s,
        "log_interval_s": scenario.log_interval_s,
        "link_speed": scenario.link["speed"],
        "plc": dataclasses.asdict(scenario.plc),
        "versions": _versions(),
        "program": program,
        "inputs": inputs,
        "initial": {"state": "rest"}
        if scenario.preroll is None
        else {"state": "settled", **dataclasses.asdict(scenario.preroll)},
        "vessel": {
            "name": p.name,
            "lpp_m": float(p.tables.lpp_m),
            "thrusters": [
                {
                    "name": t.name,
                    "kind": t.kind,
                    "bus": t.bus,
                    "max_rpm": 60.0 * t.max_speed_rps,
                    "max_thrust_kn": t.bollard_thrust_n(p.tables.rho_kg_m3) / 1e3,
                    "rated_power_kw": t.rated_power_w / 1e3,
                }
                for t in p.thrusters
            ],
            "buses": list(p.power_plant.buses),
            "antennas_m": {s.name: list(s.antenna_m) for s in p.sensors if s.kind == "dgnss"},
            "generators": [
                {"name": g.name, "bus": g.bus, "rated_kw": g.rated_kw}
                for g in p.power_plant.generators
            ],
        },
        "waves": _waves(scenario),
        "criteria": scenario.criteria.to_dict(),
        "alarms": alarm_tags(tags),
        "roles": TagRoles.of(tags).to_dict(),
        "timeline": [
            {"at_s": e.at_s, "event": e.kind, "detail": e.describe()} for e in scenario.timeline
        ],
    }


def _warm_up(scenario: Scenario) -> None:
    """Step a throwaway vessel once, so that the compiled kernels are ready (and cached)
    before a wall-clock run starts its clock."""
    spare = load_vessel(scenario.vessel, seed=scenario.environment.seed)
    spare.set_environment(scenario.environment)
    spare.step(scenario.dt_s)


SECRETS = ("password",)
"""Link options that are not written into the run folder."""
PATHS = ("tags", "certificate", "private_key", "server_certificate")
"""Link options that are files, written resolved so that the run folder's copy finds them."""


def _write_scenario(path: Path, scenario: Scenario, overrides: dict) -> None:
    """The scenario as run: its files merged, the overrides applied (and what they changed
    in turn), paths resolved and the link's password left out (a run folder is handed
    around). Run again, it gives the same run."""
    data = dict(scenario.data)
    data["vessel"] = str(scenario.vessel)
    if isinstance(data.get("plc"), dict) and "st" in data["plc"]:
        data["plc"] = {**data["plc"], "st": str(scenario.st_path)}
    link = data.get("link")
    if isinstance(link, dict):
        data["link"] = {
            k: "<not recorded>" if k in SECRETS else str(scenario.link[k]) if k in PATHS else v
            for k, v in link.items()
        }
    head = (
        f"# {scenario.name} as run, from {', '.join(scenario.sources)} (sha256 {scenario.sha256})"
    )
    if overrides:
        said = ", ".join(f"{k} {v}" for k, v in overrides.items())
        head += f"\n# overridden on the command line (applied below): {said}"
    text = yaml.safe_dump(data, sort_keys=False, allow_unicode=True)
    path.write_text(head + "\n" + text, encoding="utf-8")


def _write_json(path: Path, data: dict) -> None:
    write_text_atomic(path, json.dumps(data, indent=2, allow_nan=False) + "\n")


def run_scenario(
    scenario: Scenario,
    out: Path | None = None,
    *,
    speed: float | None = None,
    overrides: dict | None = None,
    view: Callable[[Bench], LiveView] | None = None,
    report: bool = True,
) -> RunResult:
    """Run ``scenario`` into a run folder, grade it and draw its report.

    Parameters
    ----------
    out : path, optional
        The run folder (made if missing); a fresh one under ``runs/`` by default.
    speed : float, optional
        Real-time factor: the wall-clock factor of a network target, or a pace for an
        in-process one (which otherwise runs as fast as it can).
    overrides : dict, optional
        What else the command line changed, recorded in ``run.json`` beside the
        scenario's own :attr:`~hil_bench.scenario.Scenario.overrides`.
    view : callable, optional
        Makes the live view from the run's bench; it observes every step and is told
        of each event.
    report : bool
        Draw ``report.html`` (``summary.json`` is always written).

    Raises
    ------
    BrokenRunError
        If the target cannot be reached at the start.
    """
    if speed is not None and scenario.kind.wall_clock:
        if scenario.link["speed"] != speed:
            scenario = override(scenario, speed=speed)
        speed = None
    overrides = {**scenario.overrides, **(overrides or {})}
    if speed is not None:  # a pace of an in-process target: no key of the scenario
        overrides["speed"] = speed
    folder = new_run_folder(scenario, out)
    _write_scenario(folder / "scenario.yaml", scenario, overrides)
    tags = load_tags(scenario.link.get("tags", TAGS_FILE))
    if scenario.kind.wall_clock:
        _warm_up(scenario)
    vessel = load_vessel(scenario.vessel, seed=scenario.environment.seed)
    vessel.set_state(list(scenario.initial_eta))
    vessel.set_environment(scenario.environment)
    meta = _meta(scenario, vessel, tags, overrides)
    _write_json(folder / "run.json", meta)
    faults = [(e.at_s, e.kind, "") for e in scenario.timeline]
    grader = Grader(log_columns(vessel, tags), scenario.criteria, meta["vessel"], meta["alarms"],
                    first_fault_s(faults), wallclock_speed(meta), status_tags(meta))  # fmt: skip
    bench = Bench(vessel, {})
    every = max(1, round(scenario.log_interval_s / scenario.dt_s))
    start = time.perf_counter()
    stats: RunStats | None = None
    interrupted = False
    stopped: str | None = None
    live = view(bench) if view is not None else None
    with open_target(scenario, tags, folder, speed) as (link, clock), live or nullcontext():
        recorder = Recorder(folder, vessel, tags, bench, every, grader=grader,
                            echo=None if live is None else live.event)  # fmt: skip
        observers: list[Observer] = [recorder] if live is None else [recorder, live]
        log = recorder.event  # the events file and, through its echo, the live view

        log(0.0, "run_start", f"target {scenario.target}")
        observers.append(PlcStateEvents(tags, log, watched_alarms(scenario.criteria)))
        if clock.target_rtf is not None:  # paced: no collection may stall a step; the
            gc.collect()  # phases below run as one (see hil_bench.runner.run)
        gc.freeze()  # in fast time without a collection first: what exists stays out of it
        try:
            if scenario.kind.wall_clock:  # a PLC that was running before the bench
                log(0.0, "plc_clock", check_start(scenario, link, tags, clock))
                log(0.0, "plc_ready", wait_ready(scenario, link, tags, clock))
                start = time.perf_counter()
            if scenario.preroll is not None:  # the same loop, seen by the live view only
                paced = clock if scenario.kind.wall_clock else None  # a PLC's own
                run_preroll(scenario.preroll, bench, link, tags, scenario.dt_s,
                            scenario.setpoint, scenario.environment,
                            [] if live is None else [live], paced)  # fmt: skip
                log(0.0, "preroll_end", scenario.preroll.describe())
                start = time.perf_counter()  # the run's wall time is the graded part's
            stats = run(
                vessel,
                link,
                tags,
                scenario.duration_s,
                scenario.dt_s,
                scenario.setpoint,
                observers,
                clock=clock,
                manipulators=[Timeline(scenario.timeline, log)],
                bench=bench,
            )
            recorder.end_log()
            log(vessel.t, "run_end", "")
        except KeyboardInterrupt:
            interrupted = True
            log(vessel.t, "run_stopped", "interrupted")
        except (LogWriteError, SimulationDivergedError) as exc:
            stopped = str(exc)
        finally:
            gc.unfreeze()
            try:
                recorder.end_log()
            except LogWriteError as exc:
                stopped = str(exc)
            if stopped is not None:
                with contextlib.suppress(OSError):  # the disk may take no event either
                    log(vessel.t, "run_stopped", stopped)
            recorder.close()
    wall = time.perf_counter() - start
    if stopped is not None:  # graded from the log as written, not from what it refused
        try:
            result = finish(folder, wall_s=wall, stats=stats, report=report)
        except (OSError, ParameterError) as exc:
            why = f"{stopped}; no summary either: {getattr(exc, 'strerror', None) or exc}"
            raise RunStoppedError(why, None) from None
        if result.report_error is not None:
            stopped += f"; {result.report_error}"
        raise RunStoppedError(stopped, result)
    result = finish(folder, grader=grader, wall_s=wall, stats=stats, report=report)
    if interrupted:
        raise RunInterrupted(result)
    return result


def watched_alarms(criteria: Criteria) -> tuple[str, ...]:
    """The alarms whose every rise and clear the run logs as events: those its criteria
    watch (the watchdog, the expected alarms)."""
    watchdog = ("watchdog",) if "no_watchdog_trip" in criteria else ()
    return watchdog + criteria.expected_alarms


def meta_field(meta: dict, path: Path, key: str) -> Any:
    """The dotted ``key`` of ``run.json`` (read from ``path``).

    Raises
    ------
    ParameterError
        Naming the file and the key, if it is missing.
    """
    node: Any = meta
    for part in key.split("."):
        if not isinstance(node, dict) or part not in node:
            raise ParameterError(f"{path}: {key}: missing")
        node = node[part]
    return node


def criteria_of(meta: dict, path: Path) -> Criteria:
    """The criteria a run's ``run.json`` (read from ``path``) recorded.

    Raises
    ------
    ParameterError
        Naming the file and key of a missing or bad value.
    """
    try:
        return Criteria.from_dict(meta_field(meta, path, "criteria"))
    except ParameterError as exc:
        raise ParameterError(f"{path}: {exc}") from None


def log_gap(meta: dict, path: Path, events: list[tuple[float, str, str]], grader: Grader
            ) -> str | None:  # fmt: skip
    """Why a run is incomplete, or None if it is not: it has no ``run_end`` event, or its
    log does not reach the end that ``run_end`` names with the rows its ``log_interval_s``
    gives (one every ``round(log_interval_s / dt_s)`` steps of ``dt_s``)."""
    last = f"t = {grader.last_t_s:g} s" if grader.rows else "no row"
    end = next((t for t, kind, _ in events if kind == "run_end"), None)
    if end is None:
        planned = meta.get("duration_s")
        of = f" of the {planned:g} s planned" if isinstance(planned, int | float) else ""
        return f"no run_end event: the run stopped before its end; the log ends at {last}{of}"
    dt_s = number(meta_field(meta, path, "dt_s"))
    every = max(1, round(number(meta_field(meta, path, "log_interval_s")) / dt_s))
    rows = round(end / dt_s) // every
    if grader.rows == rows and abs(grader.last_t_s - rows * every * dt_s) <= 1e-6 * max(1.0, end):
        return None
    return (f"the log ends at {last} with {grader.rows} of {rows} rows, but run_end says the "
            f"run reached {end:g} s")  # fmt: skip


def finish(
    folder: Path,
    *,
    grader: Grader | None = None,
    wall_s: float | None = None,
    stats: RunStats | None = None,
    report: bool = True,
) -> RunResult:
    """Write ``summary.json`` and the report of the run in ``folder``.

    Parameters
    ----------
    grader : Grader, optional
        The one that saw the rows as they were recorded; without it the log is read
        back from the folder, block by block.

    A run without a ``run_end`` event (killed, or stopped), or whose log does not reach
    it (:func:`log_gap`), is graded as far as it got and marked incomplete.

    Raises
    ------
    ParameterError
        If ``run.json`` lacks a key grading needs or has a bad value (naming the file and
        the key), or, without ``grader``, ``log.csv`` has no row to grade.
    """
    meta = read_meta(folder)
    where = folder / "run.json"
    for key in ("scenario", "target", "mode", "alarms", "vessel.thrusters",
                "vessel.generators"):  # fmt: skip
        meta_field(meta, where, key)
    damaged: list[str] = []
    events = read_events(folder, damaged)
    if grader is None:
        names, blocks = iter_log(folder)
        if not names:
            raise ParameterError(f"{folder / 'log.csv'}: no rows to grade (no header line)")
        grader = Grader(names, criteria_of(meta, where), meta["vessel"], meta["alarms"],
                        first_fault_s(events), wallclock_speed(meta),
                        status_tags(meta))  # fmt: skip
        for event in events:
            grader.event(*event)
        for block in blocks:
            grader.feed(block)
        if not grader.rows:
            raise ParameterError(f"{folder / 'log.csv'}: no rows to grade (only its header)")
    verdict, rows = grader.result() if grader.rows else ("FAIL", [])
    gap = log_gap(meta, where, events, grader)
    complete = gap is None
    stopped = next((detail for _, kind, detail in events if kind == "run_stopped"), None)
    warnings = [
        f"alarm {detail} was already high at the first step (t = {t:g} s): its rise came "
        "before the run, and counts for no expected alarm"
        for t, kind, detail in events
        if kind == "alarm_standing"
    ]
    simulated = grader.last_t_s if grader.rows else 0.0
    summary = {
        "scenario": meta["scenario"],
        "target": meta["target"],
        "mode": meta["mode"],
        "estimator": meta.get("estimator"),
        "complete": complete,
        "incomplete": gap,
        "stopped": stopped,
        "verdict": verdict if complete else "INCOMPLETE",
        "graded_verdict": verdict,
        "passed": complete and verdict in PASSING,
        "expect": grader.criteria.expect,
        "simulated_s": simulated,
        "wall_s": wall_s,
        "rtf": simulated / wall_s if wall_s else None,
        "criteria": rows,
        "timing": grader.timing(),
        "link": grader.link(),
        "warnings": warnings,
        "events": [{"t_s": t, "event": kind, "detail": detail} for t, kind, detail in events],
        "damaged_rows": damaged,
    }
    if stats is not None:
        summary["timing"]["overruns"] = stats.overruns
        if stats.steps:  # per step, where the log has the mean of each interval
            summary["timing"]["compute_step_p99_ms"] = 1e3 * float(
                np.percentile(stats.compute_s, 99)
            )
    _write_json(folder / "summary.json", _finite(summary))
    path = folder / "report.html"
    if report:
        from hil_bench.report import write_report  # matplotlib, only when drawing

        data = read_run(folder)
        data.summary = summary
        try:
            write_report(data, path)
        except OSError as exc:
            return RunResult(folder, summary, path, f"{path}: not written: {exc.strerror or exc}")
    return RunResult(folder, summary, path)


def _finite(x):
    """``x`` with NaN and infinities as None, for strict JSON."""
    if isinstance(x, dict):
        return {k: _finite(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_finite(v) for v in x]
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x
