"""The first seconds of a HIL run: the PLC answers, and its clock runs at the bench's speed.

Before the PLC is brought to ready (:mod:`hil_bench.readiness`) the bench exchanges with
it for :data:`CHECK_WALL_S` of the wall clock at the least, commanding standby, the sensors
reading a spare vessel held at the scenario's initial state (the run's vessel is
untouched), and checks two things the rest of the run takes for granted:

- **the exchanges work.** A wrong protocol at the port, a register map the PLC refuses
  or a PLC that never counts gives no fresh outputs; the run ends there, with status 3
  and the link's last error, before any vessel drifts. (Later in a run the same error is
  a lost PLC, graded so.)
- **the PLC runs at the bench's speed.** The PLC heartbeat counts once a scan, so a PLC
  whose task cycle is ``cycle_ms`` at wall-clock factor ``speed`` counts
  ``speed / cycle`` per wall second. The bench measures the count against the wall clock
  it is paced on, from the first fresh heartbeat it reads to the last (each change came
  between its read and the read before: a late bench widens that, and only a rate off
  by more than :data:`SPEED_TOLERANCE` however the changes fell is a mismatch): such a
  PLC is at another speed (a soft-PLC started with another
  ``--speed``, or a bench told to run a real AC500 faster than real time), and the run
  ends naming both speeds. The count is a PLC's own: a soft-PLC that falls behind the
  wall clock catches up its scans, so load does not change it.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from hil_bench.clock import FastClock
from hil_bench.links import PlcLink
from hil_bench.plc_state import STANDBY
from hil_bench.runner import Bench, run
from hil_bench.scenario import Scenario
from hil_bench.targets import BrokenRunError
from plc.frames import FrameLayout
from plc.tags import Tag, TagRoles
from vessel_model import Vessel, load_vessel

CHECK_WALL_S = 2.0
"""How long the check exchanges at the least (wall s): 40 scans of a 50 ms task at ×1, 400
at ×10. The rate is read from change to change of the heartbeat, each seen up to one
exchange late (50 ms at ×1, more on a loaded machine): over 2 s, a few per cent."""
MIN_BEATS = 20
"""Heartbeat counts the rate is measured over, at the least: a PLC slower than the bench
is measured for longer, up to :data:`MAX_CHECK_S`."""
MAX_CHECK_S = 30.0
"""How long the check exchanges at the most (s of the bench's schedule)."""
DEAD_AFTER_S = 1.0
"""Wall seconds without a fresh heartbeat, the link lost, that are exchanges that do not
work: any PLC scans within it (a PLC slower than the bench may be lost on a standing
heartbeat sooner, while it has not scanned yet)."""
SPEED_TOLERANCE = 0.15
"""Relative difference of the measured heartbeat rate from the predicted one that is a
speed mismatch: above the few per cent the measurement may be off by, below the 20 %
between the closest speeds one confuses (4, the paper's, and 5)."""
UDINT = 1 << 32


class SpeedMismatchError(BrokenRunError):
    """The PLC's clock runs at another speed than the bench's."""


@dataclass
class _Watch:
    """Manipulator, observer and stop test of the check: holds the spare vessel and notes
    each fresh heartbeat with the wall time it was read."""

    hold: Vessel
    eta: tuple[float, float, float]
    heartbeat: int  # its slot in the output frame
    link: PlcLink
    least_wall_s: float
    # (perf_counter s of the read that saw it, of the read before, count) of the first
    # change of the heartbeat and of the latest: the change came between the two reads
    first: tuple[float, float, float] | None = None
    last: tuple[float, float, float] | None = None
    seen: float | None = None  # the heartbeat last read
    seen_at: float = math.nan  # perf_counter s of that read
    start: float | None = None  # perf_counter s of the first step

    def __call__(self, t_s: float, bench: Bench) -> None:
        if self.start is None:
            self.start = time.perf_counter()
        self.hold.t = 0.0
        self.hold.set_state(list(self.eta))
        bench.operator["mode"] = float(STANDBY)  # the PLC is checked, not yet in charge

    def observe(self, t_s: float, vessel: Vessel, inputs: np.ndarray, outputs: np.ndarray) -> None:
        beat = float(outputs[self.heartbeat])
        now = time.perf_counter()
        if self.seen is not None and beat != self.seen and math.isfinite(beat):
            change = (now, self.seen_at, beat)
            if self.first is None:
                self.first = change
            self.last = change
        self.seen, self.seen_at = beat, now

    def until(self, outputs: dict[str, float]) -> bool:
        assert self.start is not None
        elapsed_s = time.perf_counter() - self.start
        if self.first is None:  # lost with no fresh heartbeat yet: exchanges that do not work
            return not self.link.health.alive and elapsed_s >= DEAD_AFTER_S
        return elapsed_s >= self.least_wall_s and self.beats() >= MIN_BEATS

    def beats(self) -> float:
        """Heartbeat counts between the first change and the last (UDINT wraps)."""
        if self.first is None or self.last is None:
            return 0.0
        return (self.last[2] - self.first[2]) % UDINT

    def between_s(self) -> tuple[float, float]:
        """The wall time between the first change and the last (s), and how far it may be
        off either way: each change came between its read and the read before."""
        assert self.first is not None and self.last is not None
        shortest = self.last[1] - self.first[0]
        longest = self.last[0] - self.first[1]
        return (shortest + longest) / 2, (longest - shortest) / 2


def speed_mismatch(
    beats: float, wall_s: float, cycle_ms: float, bench_speed: float, spread_s: float = 0.0
) -> str | None:
    """Why ``beats`` heartbeat counts in ``wall_s`` (± ``spread_s``) wall seconds are not a
    PLC with a ``cycle_ms`` task at ``bench_speed``, or None if they are, or may be: a
    mismatch is one for every duration within the spread."""
    predicted = 1e3 / cycle_ms
    ratios = [beats / d / bench_speed / predicted for d in (wall_s - spread_s, wall_s + spread_s)]
    if min(ratios) <= 1.0 + SPEED_TOLERANCE and max(ratios) >= 1.0 - SPEED_TOLERANCE:
        return None
    per_sim_s = beats / wall_s / bench_speed  # counts per simulated second of the bench
    plc_speed = bench_speed * per_sim_s / predicted
    return (
        f"speed mismatch: the PLC counts {per_sim_s:.3g} scans per simulated second where "
        f"its {cycle_ms:g} ms cycle predicts {predicted:.3g}: it runs at ×{plc_speed:.2g}, "
        f"the bench at ×{bench_speed:g} (start the PLC with --speed {bench_speed:g}, or run "
        f"with --speed {plc_speed:.2g})"
    )


def check_start(
    scenario: Scenario, link: PlcLink, tags: list[Tag], clock: FastClock | None = None
) -> str:
    """Exchange with the PLC for :data:`CHECK_WALL_S` at the least; the detail of the
    ``plc_clock`` event.

    Raises
    ------
    BrokenRunError
        If the first exchanges bring no fresh outputs (naming the link's last error).
    SpeedMismatchError
        If the PLC heartbeat does not count as the PLC's cycle at the bench's speed
        predicts (naming both speeds).
    """
    heartbeat = TagRoles.of(tags).plc_heartbeat
    if heartbeat is None:
        return "not checked: no tag of the tag file has the role plc_heartbeat"
    speed = float(scenario.link["speed"])
    cycle_ms = float(scenario.plc.cycle_ms)
    hold = load_vessel(scenario.vessel, seed=scenario.environment.seed)
    hold.set_environment(scenario.environment)
    slot = FrameLayout(tags).output_slot[heartbeat]
    watch = _Watch(hold, scenario.initial_eta, slot, link, CHECK_WALL_S)
    run(hold, link, tags, MAX_CHECK_S, scenario.dt_s, scenario.setpoint, [watch.observe],
        clock=clock, manipulators=[watch], until=watch.until)  # fmt: skip
    if watch.first is None or watch.last is None:
        why = link.health.last_error or "its heartbeat never counted"
        raise BrokenRunError(f"the first exchanges with the PLC brought no fresh outputs: {why}")
    beats = watch.beats()
    wall_s, spread_s = watch.between_s()
    if beats < 2 or wall_s - spread_s <= 0.0:
        return f"speed not checked: the heartbeat counted {beats:.0f} in {MAX_CHECK_S:g} s"
    if (why := speed_mismatch(beats, wall_s, cycle_ms, speed, spread_s)) is not None:
        raise SpeedMismatchError(why)
    return (f"the PLC counts {beats / wall_s / speed:.3g} scans per simulated second, as its "
            f"{cycle_ms:g} ms cycle at ×{speed:g} predicts")  # fmt: skip
