"""The run's streaming log: an observer writing ``log.csv`` and ``events.csv``.

Rows are gathered into a preallocated block and handed at least every
``flush_s`` of wall time to the writer process (:mod:`hil_bench.csv_writer`),
which turns them into text on another core and writes them through. A run
killed outright loses at most the rows of its last ``flush_s``. Column names and
units are described in ``docs/run-folder.md``.
"""

from __future__ import annotations

import contextlib
import csv
import math
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import TextIO

import numpy as np

from hil_bench.csv_writer import COUNT, WRITE_FAILED
from hil_bench.grading import Grader
from hil_bench.log_row import fill_row
from hil_bench.runner import Bench
from plc.frames import FrameLayout
from plc.tags import FROM_PLC, Tag, TagRoles
from vessel_model import Vessel

VESSEL_FIELDS = ("north_m", "east_m", "heading_deg", "total_north_m", "total_east_m",
                 "total_heading_deg", "u_m_s", "v_m_s", "r_deg_s")  # fmt: skip
LOADS = ("wind", "waves", "thrust")
THRUSTER_FIELDS = ("rpm", "angle_deg", "pitch_pct", "thrust_kn", "power_kw")
_BLOCK_ROWS = 1024


class LogWriteError(OSError):
    """The log could not be written (the disk is full, a quota is reached); the log keeps
    every whole row written before."""


def setpoint_errors(eta, operator: dict[str, float]) -> tuple[float, float]:
    """Position error (m) and heading error (deg, in [-180, 180)) of the low-frequency pose
    ``eta`` (m, m, rad) against the operator's set-point."""
    position = math.hypot(eta[0] - operator["north_m"], eta[1] - operator["east_m"])
    heading = (math.degrees(eta[2]) - operator["heading_deg"] + 180.0) % 360.0 - 180.0
    return position, heading


def log_columns(vessel: Vessel, tags: list[Tag]) -> list[str]:
    """The log's column names for ``vessel`` and the PLC outputs among ``tags``, in order."""
    v = vessel
    cols = ["t_s", "step", "sp.north_m", "sp.east_m", "sp.heading_deg", "sp.mode"]
    cols += [f"vessel.{n}" for n in VESSEL_FIELDS]
    cols += ["error.position_m", "error.heading_deg"]
    cols += [f"load.{src}_{ax}" for src in LOADS for ax in ("x_kn", "y_kn", "n_knm")]
    cols += [f"thr.{name}.{f}" for name in v.thrusters.names for f in THRUSTER_FIELDS]
    cols += [f"cmd.{name}" for name in v.commands.names]
    cols += [f"sensor.{name}" for name in v.sensors.frame.names]
    buses = v.plant.params.buses
    cols += [f"power.bus_{b}_load_kw" for b in buses]
    cols += [f"power.bus_{b}_available_kw" for b in buses]
    cols += [f"power.{g}_load_kw" for g in v.plant.gen_names]
    cols += [f"plc.{t.tag}" for t in tags if t.direction == FROM_PLC]
    cols += ["timing.lateness_ms", "timing.compute_ms", "timing.rtt_ms", "link.up",
             "link.invalid_outputs", "link.alive", "link.missed"]  # fmt: skip
    return cols


class Recorder:
    """Observer writing one row every ``every_steps`` steps, and the events as they come.

    Parameters
    ----------
    folder : path
        The run folder; ``log.csv`` and ``events.csv`` are created in it.
    vessel : Vessel
    tags : list of Tag
        Every output tag of the PLC gets a ``plc.{tag}`` column, in the order of the output
        frame (:class:`plc.frames.FrameLayout`).
    bench : Bench
        Source of the set-point, link state and step timing.
    every_steps : int
        Steps per row.
    flush_s : float
        Longest wall time between writes (s).
    grader : Grader, optional
        Also given each block of rows as it is written, and every event.
    echo : callable, optional
        Also told of every event, those the recorder raises itself (``plc_lost``,
        ``plc_back``, ...) included, as ``echo(t_s, kind, detail)``: the live view.
    """

    def __init__(
        self,
        folder: str | Path,
        vessel: Vessel,
        tags: list[Tag],
        bench: Bench,
        every_steps: int = 1,
        flush_s: float = 0.5,
        grader: Grader | None = None,
        echo: Callable[[float, str, str], None] | None = None,
    ) -> None:
        self.folder = Path(folder)
        self.echo = echo
        self.vessel = vessel
        self.bench = bench
        self.every_steps = max(1, int(every_steps))
        self.flush_s = flush_s
        self.grader = grader
        layout = FrameLayout(tags)
        self.columns = log_columns(vessel, tags)
        self._plc_at = self.columns.index("timing.lateness_ms") - len(layout.outputs)
        n = len(self.columns)
        self._block = np.zeros((_BLOCK_ROWS, n))
        pl = vessel.plant
        self._vessel_arrays = (
            vessel.hull.state, vessel.eta_total, vessel.loads["wind"], vessel.loads["waves"],
            vessel.thrusters.force, vessel.thrusters.s, vessel.commands.values,
            vessel.sensors.frame.values, pl.bus_load_w, pl.bus_available_w, pl.gen_load_w,
        )  # fmt: skip
        self._rows = 0
        self._step = 0
        self._late_max_s = 0.0
        self._compute_sum_s = 0.0
        self._invalid_seen = 0
        self._invalid_last_step = False
        self._alive = True
        self._stopped_tag = TagRoles.of(tags).status.get("stopped")
        self._stopped_slot = (
            None if self._stopped_tag is None else layout.output_slot[self._stopped_tag]
        )
        self._plc_stopped = False
        self._warm(layout)
        log = self.folder / "log.csv"
        log.write_text(",".join(self.columns) + "\n", encoding="utf-8")
        self._writer = subprocess.Popen(
            [sys.executable, "-m", "hil_bench.csv_writer", str(log), str(n)],
            stdin=subprocess.PIPE,
            stderr=subprocess.PIPE,
            process_group=0,  # a terminal's Ctrl-C is for the bench, which ends the writer
        )
        self.failure: str | None = None
        """Why the log stopped taking rows, if it did."""
        self._ended = False
        self._events: TextIO = open(self.folder / "events.csv", "w", encoding="utf-8", newline="")  # noqa: SIM115
        self._event_rows = csv.writer(self._events, lineterminator="\n")
        self._event_rows.writerow(("t_s", "event", "detail"))
        self._events.flush()
        self._last_write = time.perf_counter()
        self.rows_written = 0

    # ------------------------------------------------------------ observer
    def __call__(self, t_s: float, vessel: Vessel, inputs: np.ndarray, outputs: np.ndarray) -> None:
        """Account the step's timing; every ``every_steps`` steps, add a row."""
        bench = self.bench
        late = bench.lateness_s
        if late > self._late_max_s:
            self._late_max_s = late
        self._compute_sum_s += bench.compute_s
        if bench.invalid_outputs != self._invalid_seen:  # a PLC sent NaN or infinity
            if not self._invalid_last_step:  # once at the start of each burst
                self.event(t_s, "plc_output_invalid", f"{bench.invalid_tag} not applied; "
                           "the last good set-point stands")  # fmt: skip
            self._invalid_seen = bench.invalid_outputs
            self._invalid_last_step = True
        elif self._invalid_last_step:
            self._invalid_last_step = False
        slot = self._stopped_slot
        if slot is not None and (outputs[slot] > 0.5) != self._plc_stopped:
            self._plc_stopped = not self._plc_stopped  # the PLC's task stopped (E2), or runs again
            if self._plc_stopped:
                self.event(t_s, "plc_stopped", self._stop_detail())
        if bench.health.alive != self._alive:  # a network PLC stopped answering, or came back
            self._alive = not self._alive
            if self._alive:
                self.event(t_s, "plc_back", "fresh outputs again")
            else:
                self.event(t_s, "plc_lost", f"{bench.health.last_error or 'no answer'}; "
                           "commands not applied")  # fmt: skip
        self._step = step = self._step + 1
        if step % self.every_steps:
            return
        if self._rows == _BLOCK_ROWS:
            self._write()
        self._fill(t_s, outputs)
        self._rows += 1
        if time.perf_counter() - self._last_write >= self.flush_s:
            self._write()

    def _warm(self, layout: FrameLayout) -> None:
        """Compile the row kernel (or load it from numba's cache) now, with the types of a
        step's call, into a scratch row: on a fresh install its first compile takes seconds,
        which at a paced run's first row would lose real time."""
        scratch = np.zeros((1, self._block.shape[1]))
        fill_row(scratch, 0, 0.0, 0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, self.every_steps,
                 0.0, True, 0, True, 0, layout.output_frame(), self._plc_at,
                 *self._vessel_arrays)  # fmt: skip

    def _stop_detail(self) -> str:
        """Why the PLC stopped, as far as its link knows: the in-process soft-PLC names the
        POU and file:line (or the overruns); a network PLC only sets its stopped tag."""
        reason = getattr(self.bench.link, "stop_reason", None)
        return (f"{reason or f'{self._stopped_tag} set: its task stopped (E2)'}; "
                "outputs at their safe values")  # fmt: skip

    def _fill(self, t_s: float, outputs: np.ndarray) -> None:
        """Row :attr:`_rows` of the block, from the vessel as it stands and ``outputs``."""
        bench = self.bench
        op = bench.operator
        health = bench.health
        position, heading = setpoint_errors(self._vessel_arrays[0], op)  # the state: η first
        fill_row(
            self._block, self._rows, t_s, self._step, op["north_m"], op["east_m"],
            op["heading_deg"], op["mode"], position, heading, self._late_max_s,
            self._compute_sum_s, self.every_steps, health.rtt_s, bench.link_was_up,
            bench.invalid_outputs, self._alive, health.missed, outputs, self._plc_at,
            *self._vessel_arrays,
        )  # fmt: skip
        self._late_max_s = 0.0
        self._compute_sum_s = 0.0

    # --------------------------------------------------------------- files
    def event(self, t_s: float, kind: str, detail: str) -> None:
        """Log an event now (written through at once).

        Raises
        ------
        LogWriteError
            If the events file cannot take it (a full disk).
        """
        if self.echo is not None:  # shown even if the disk then refuses it
            self.echo(t_s, kind, detail)
        if self.grader is not None:  # graded even if the disk then refuses it
            self.grader.event(t_s, kind, detail)
        try:
            self._event_rows.writerow((f"{t_s:.6g}", kind, detail))
            self._events.flush()
        except OSError as exc:
            path = self.folder / "events.csv"
            raise LogWriteError(f"{path}: cannot write the event: {exc.strerror or exc}") from None

    def _write(self) -> None:
        n = self._rows
        if n:
            block = self._block[:n]
            if self.grader is not None:
                self.grader.feed(block)
            pipe = self._writer.stdin
            try:
                pipe.write(COUNT.pack(n))
                pipe.write(block.data)
                pipe.flush()
            except OSError:  # the writer is gone: it says why on its stderr
                raise LogWriteError(self._writer_failure()) from None
            self.rows_written += n
            self._rows = 0
        self._last_write = time.perf_counter()

    def _writer_failure(self) -> str:
        """The writer's reason for stopping (it has exited, or is about to)."""
        if self.failure is None:
            try:
                self._writer.wait(5.0)
                said = self._writer.stderr.read().decode(errors="replace").strip()
            except (subprocess.TimeoutExpired, OSError):
                said = ""
            status = self._writer.returncode
            # its own one-line reason, never a traceback of whatever else ended it
            reason = said.splitlines()[-1] if status == WRITE_FAILED and said else ""
            self.failure = reason or f"{self.folder / 'log.csv'}: the log writer failed ({status})"
        return self.failure

    def end_log(self) -> None:
        """Hand over what is pending and wait for the writer to finish (once).

        Raises
        ------
        LogWriteError
            If the writer could not write everything and this was not yet reported (the
            log keeps its whole rows).
        """
        if self._ended:
            return
        self._ended = True
        known = self.failure is not None
        try:
            if not known:
                self._write()
        finally:
            with contextlib.suppress(OSError):
                self._writer.stdin.close()
            status = self._writer.wait()
        if status != 0 and not known:
            raise LogWriteError(self._writer_failure())

    def close(self) -> None:
        """End the log, if not yet done, and close the events file."""
        try:
            self.end_log()
        finally:
            self._events.close()
