"""SIL-ST: the ST program on the soft-PLC engine, in-process, with its task timing."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from hil_bench.links.base import NULL_HEALTH
from plc.cycle import check_program_cycle
from plc.frames import FrameLayout
from plc.softplc import compile_st
from plc.softplc.tagged import TaggedProgram
from plc.softplc.task import PlcTask, TaskConfig
from plc.tags import Tag, check_against_program

ST_DIR = Path(__file__).resolve().parents[2] / "plc" / "st"


class SoftPlcLink:
    """Hands frames (:mod:`plc.frames`) to a :class:`PlcTask` running on simulation time.

    Parameters
    ----------
    tags : list of Tag
    config : TaskConfig, optional
        Task timing; the default is a 50 ms cycle with no delays.
    st_path : path, optional
        ST sources (default ``plc/st``).
    program : str
        The PROGRAM the task runs.

    Raises
    ------
    ParameterError
        If a tag names no variable of the program, or its type differs.
    """

    health = NULL_HEALTH
    """In process: always alive."""

    def __init__(
        self,
        tags: list[Tag],
        config: TaskConfig | None = None,
        st_path: str | Path = ST_DIR,
        program: str = "DP_MAIN",
    ) -> None:
        config = config or TaskConfig()
        project = compile_st(st_path, config.dialect, config.backend)
        self.backend = project.backend
        """The ST backend that runs the scans (``python`` if the compiled one refused)."""
        instance = project.instance(program, cycle_ms=config.cycle_ms)
        check_against_program(tags, instance.variables(), where=f"tags for {program}")
        check_program_cycle(instance, config.cycle_ms, "plc.cycle_ms")
        self.task = PlcTask(TaggedProgram(instance, tags), config)
        self._frame: np.ndarray | None = None
        self._t0_s: float | None = None

    def exchange_frame(self, t_s: float, inputs: np.ndarray, layout: FrameLayout) -> np.ndarray:
        """Send the input frame at ``t_s``, run the scans due by then, return the latest
        output frame (``layout`` must be the task's: the same tags).

        The PLC is switched on at the first exchange: its clock counts from there (a
        settled start's pre-roll begins before the run's t = 0). The outputs carry the
        runtime's ``SYS.*`` status as of the frame's arrival, as the soft-PLC process
        publishes them in its image.
        """
        task = self.task
        if self._t0_s is None:
            if (layout.inputs, layout.outputs) != (task.layout.inputs, task.layout.outputs):
                raise ValueError("the bench's frame layout is not the soft-PLC's tags'")
            self._t0_s = t_s
        t_s -= self._t0_s
        task.write_frame(t_s, inputs)
        task.advance(t_s)
        frame = task.read_frame(t_s)
        if frame is not self._frame:  # a newly published frame: stamp it once
            task.stamp(frame, t_s)
            self._frame = frame
        return frame

    @property
    def stop_reason(self) -> str | None:
        """Why the PLC's task stopped (E2: the POU and file:line, or the overruns), or None
        while it runs. A network PLC only says that it stopped (``status:stopped``)."""
        stats = self.task.stats
        return stats.fault if stats.stopped else None

    def close(self) -> None:
        """Nothing to release."""
