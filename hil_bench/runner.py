"""The fixed-step execution loop: vessel, link, clock, manipulators and observers, nothing
about files or plots.

One step: manipulators apply what is due (faults, set-point changes), sensors
are sampled (the vessel keeps its frame current), the PLC link exchanges
inputs for the latest outputs, the outputs become thruster set-points (or,
while the link is down, the thrusters do what the vessel file says on command
loss), the vessel integrates one step, observers see the result, and the
clock waits for the next step: at once in fast time, or until its absolute
deadline on the wall clock. The runner measures each step's lateness and
compute time, and the real-time factor it achieved. A vessel whose state stops being
finite (the simulation diverged) ends the run at that step, after the observers saw it
(:class:`SimulationDivergedError`).

During a comms loss the control path is cut both ways: the PLC's inputs stand
at their last values (its bench heartbeat too, so its watchdog trips) and its
commands no longer reach the thrusters, which act as on any command loss. The
bench goes on reading the PLC's outputs for the log, as a FAT engineer's HMI
would, so the alarms the PLC raises during the loss are on record.
"""

from __future__ import annotations

import gc
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from hil_bench.bench_io import BenchIO
from hil_bench.clock import FastClock
from hil_bench.links.base import NULL_HEALTH, LinkHealth, NullHealth, PlcLink
from plc.frames import FrameLayout, FrameView
from plc.tags import Tag, TagRoles
from vessel_model import Vessel


class SimulationDivergedError(RuntimeError):
    """The vessel's state (pose or velocity) is no longer finite at ``t_s`` (s): the
    simulation diverged, and the run cannot go on."""

    def __init__(self, t_s: float) -> None:
        super().__init__(f"the simulation diverged: the vessel's state is not finite at "
                         f"t = {t_s:g} s")  # fmt: skip
        self.t_s = t_s


Observer = Callable[[float, Vessel, np.ndarray, np.ndarray], None]
"""Called after each step with (t_s, vessel, PLC input frame, PLC output frame), the frames
in the layout of the run's tags (:class:`plc.frames.FrameLayout`); an observer keeps no
reference to them past the call."""


@dataclass
class Bench:
    """What manipulators change and observers read besides the vessel.

    Attributes
    ----------
    vessel : Vessel
    operator : dict
        The operator's panel: ``mode`` (1 auto, 0 standby), ``north_m``, ``east_m``,
        ``heading_deg``.
    link : PlcLink or None
        The run's link, set by the runner.
    link_down_until_s : float
        Simulated time until which the control path is cut (s).
    link_was_up : bool
        Whether the step just taken ran with the control path up.
    invalid_outputs : int
        PLC set-points so far that were NaN or infinite and were not applied.
    invalid_tag : str
        The tag of the last of them.
    lateness_s, compute_s : float
        Lateness and compute time of the step before the current one (s).
    """

    vessel: Vessel
    operator: dict[str, float]
    link: PlcLink | None = None
    link_down_until_s: float = -math.inf
    link_was_up: bool = True
    invalid_outputs: int = 0
    invalid_tag: str = ""
    lateness_s: float = 0.0
    compute_s: float = 0.0

    @property
    def health(self) -> LinkHealth | NullHealth:
        """The link's health (always alive before the runner sets the link)."""
        return NULL_HEALTH if self.link is None else self.link.health

    @property
    def rtt_s(self) -> float:
        """The link's last exchange round trip (s); NaN in process or before one."""
        return self.health.rtt_s

    @property
    def peer_alive(self) -> bool:
        """Whether a network link's PLC answers with a moving heartbeat (always, in process)."""
        return self.health.alive

    @property
    def missed(self) -> int:
        """Exchanges so far that brought no fresh outputs (none, in process)."""
        return self.health.missed

    def link_up(self, t_s: float) -> bool:
        """Whether the bench exchanges with the PLC at ``t_s``."""
        return t_s >= self.link_down_until_s - 1e-9


Manipulator = Callable[[float, Bench], None]
"""Called before each step with (t_s, bench); applies what is due by ``t_s``."""


@dataclass(frozen=True)
class RunStats:
    """Timing of a run (s): per-step lateness and compute time (of the last
    :data:`KEEP_STEPS` steps, in order: memory stays flat however long the run), exchange
    round trips, the PLC's own cycle statistics (its ``status:`` role tags, last read), and
    the factor achieved."""

    steps: int
    lateness_s: np.ndarray
    compute_s: np.ndarray
    wall_s: float
    simulated_s: float
    overruns: int
    rtt_s: np.ndarray
    plc_status: dict[str, float]

    @property
    def rtf(self) -> float:
        """Simulated seconds per wall second."""
        return self.simulated_s / self.wall_s if self.wall_s > 0 else math.inf


KEEP_STEPS = 1 << 16
"""Steps whose lateness and compute time a run keeps (the last ones)."""


def _in_order(ring: np.ndarray, done: int) -> np.ndarray:
    """The values of the last ``done`` steps kept in ``ring`` (at ``k % len``), oldest first."""
    if done <= len(ring):
        return ring[:done]
    return np.roll(ring, -(done % len(ring)))


def run(
    vessel: Vessel,
    link: PlcLink,
    tags: list[Tag],
    duration_s: float,
    dt_s: float,
    setpoint: tuple[float, float, float],
    observers: Sequence[Observer] = (),
    clock: FastClock | None = None,
    manipulators: Sequence[Manipulator] = (),
    bench: Bench | None = None,
    until: Callable[[FrameView], bool] | None = None,
) -> RunStats:
    """Run the closed loop for ``duration_s`` simulated seconds, or until ``until``.

    Parameters
    ----------
    setpoint : tuple of float
        Operator set-point north (m), east (m), heading (deg); the operator
        selects auto-position at the start.
    clock : FastClock or WallClock, optional
        Fast time, as fast as possible, by default.
    manipulators : sequence of Manipulator
        Applied in order before each step.
    bench : Bench, optional
        Shared with the manipulators and observers; made here if not given.
    until : callable, optional
        Asked after each step with the PLC's outputs by name; the run ends when it says
        True.

    Raises
    ------
    SimulationDivergedError
        At the first step after which the vessel's state is not finite.
    """
    layout = FrameLayout(tags)
    io = BenchIO(tags, vessel, layout)
    status = [(tag, layout.output_slot[tag]) for tag in TagRoles.of(tags).status.values()]
    io.operator.update(mode=1.0, north_m=setpoint[0], east_m=setpoint[1], heading_deg=setpoint[2])
    if bench is None:
        bench = Bench(vessel, io.operator)
    else:
        bench.operator = io.operator  # one panel: what manipulators set is what the PLC reads
    bench.link = link
    clock = clock or FastClock()
    steps = max(1, math.ceil(duration_s / dt_s - 1e-9))
    lateness = np.zeros(min(steps, KEEP_STEPS))  # rings: the last KEEP_STEPS steps
    compute = np.zeros(len(lateness))
    ring = len(lateness)
    health = link.health
    # what exists now lives through the run: keep it out of the collector, so that a full
    # collection (100 ms and more over a loaded process) cannot stall a paced step; a run in
    # phases (a PLC's wait, a pre-roll, the run) is frozen once by its caller, so that no
    # collection stalls the hand-over either (a PLC's watchdog would see the bench stop)
    own_freeze = gc.get_freeze_count() == 0
    if own_freeze:
        gc.collect()
    gc.freeze()  # (without a collection, cheap: what the earlier phases made joins the frozen)
    now = time.perf_counter
    exchange, read_inputs, apply_outputs = link.exchange_frame, io.read_inputs, io.apply_outputs
    start = now()
    clock.start(dt_s)
    done = 0
    outputs = layout.output_frame()
    inputs = io.inputs
    held: np.ndarray | None = None
    try:
        for k in range(steps):
            t_work = now()
            t = vessel.t
            for manipulate in manipulators:
                manipulate(t, bench)
            bench.link_was_up = up = bench.link_up(t)
            if up:
                held = None
                inputs = read_inputs()
                outputs = exchange(t, inputs, layout)
                vessel.set_command_loss(not health.alive)
                apply_outputs(outputs)
                bench.invalid_outputs, bench.invalid_tag = io.invalid_outputs, io.invalid_tag
            else:
                if held is None:  # the PLC keeps the last inputs it got, heartbeat included
                    held = inputs.copy()
                inputs = held
                outputs = exchange(t, held, layout)  # read for the log only
                vessel.set_command_loss(True)
            vessel.step(dt_s)
            t = vessel.t
            for obs in observers:
                obs(t, vessel, inputs, outputs)
            if not vessel.finite:  # the pose and velocities
                raise SimulationDivergedError(t)
            compute[k % ring] = bench.compute_s = now() - t_work
            done = k + 1
            lateness[k % ring] = bench.lateness_s = clock.wait()
            if until is not None and until(FrameView(layout, outputs)):
                break
    finally:
        wall = now() - start
        if own_freeze:
            gc.unfreeze()
    pacer = clock.pacer
    return RunStats(
        steps=done,
        lateness_s=_in_order(lateness, done),
        compute_s=_in_order(compute, done),
        wall_s=wall,
        simulated_s=done * dt_s,
        overruns=pacer.overruns if pacer is not None else 0,
        rtt_s=link.health.round_trips(),
        plc_status={tag: float(outputs[k]) for tag, k in status if not math.isnan(outputs[k])},
    )
