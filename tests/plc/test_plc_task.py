"""The soft-PLC cyclic task: scan schedule, input latch, output publish, jitter,
modelled execution time, watchdog, config validation, tagged I/O and the SIL-ST link.

Every expectation is a hand computation from the cycle, the delays and the AC500 PM59x
per-instruction times (REFERENCE.md: binary 0.002 µs, word 0.004 µs, float 0.004 µs); the
ST programs run on the real engine.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from hil_bench.links.softplc import SoftPlcLink
from plc.frames import FrameView
from plc.softplc import compile_st
from plc.softplc.tagged import TaggedProgram, to_iec
from plc.softplc.task import CPU_US_PER_OP, PlcTask, TaskConfig
from plc.tags import FROM_PLC, TO_PLC, Tag, load_tags

# AC500 PM59x processing time per instruction, µs (REFERENCE.md, "The PLC side")
US_BINARY, US_WORD, US_FLOAT = 0.002, 0.004, 0.004

# A scan counter, the scan's PLC time (logged per scan), an echo x -> y, the time the first
# non-zero x was seen, a TON, and a FOR loop whose length n is an input.
CLOCK_SRC = """
VAR_GLOBAL
    x : REAL;
    n : INT;
    y : REAL;
    cnt : UDINT;
    tNow : TIME;
    tSeen : TIME;
    tQ : TIME;
    aStart : ARRAY[1..64] OF TIME;
END_VAR
PROGRAM Main
VAR
    i : INT;
    acc : REAL;
    fbTon : TON;
END_VAR
cnt := cnt + 1;
tNow := TIME();
IF cnt <= 64 THEN
    aStart[cnt] := tNow;
END_IF;
y := x;
IF x <> 0.0 AND tSeen = T#0ms THEN
    tSeen := tNow;
END_IF;
fbTon(IN := TRUE, PT := T#200ms);
IF fbTon.Q AND tQ = T#0ms THEN
    tQ := tNow;
END_IF;
FOR i := 1 TO n DO
    acc := acc + 1.0;
END_FOR;
END_PROGRAM
"""

# Straight-line except the loop: the operation count depends on n only.
LOOP_SRC = """
VAR_GLOBAL
    n : INT;
    x : REAL;
    y : REAL;
    a : BOOL;
    b : BOOL;
    cnt : UDINT;
    aStart : ARRAY[1..64] OF TIME;
END_VAR
PROGRAM Main
VAR
    i : INT;
    acc : REAL;
END_VAR
cnt := cnt + 1;
aStart[cnt] := TIME();
y := x;
b := a AND NOT b;
FOR i := 1 TO n DO
    acc := acc + 1.0;
END_FOR;
END_PROGRAM
"""


def mk_tag(name: str, iec: str = "REAL", direction: str = TO_PLC) -> Tag:
    return Tag(
        tag=name,
        iec_type=iec,
        direction=direction,
        unit="",
        modbus=0,
        opcua="",
        bench=None,
        tolerance=None,
    )


CLOCK_TAGS = [
    mk_tag("GVL.x"),
    mk_tag("GVL.n", "INT"),
    mk_tag("GVL.y", "REAL", FROM_PLC),
    mk_tag("GVL.cnt", "UDINT", FROM_PLC),
]
LOOP_TAGS = [
    mk_tag("GVL.n", "INT"),
    mk_tag("GVL.x"),
    mk_tag("GVL.a", "BOOL"),
    mk_tag("GVL.y", "REAL", FROM_PLC),
    mk_tag("GVL.cnt", "UDINT", FROM_PLC),
]


@pytest.fixture(scope="module")
def clock_project():
    return compile_st(CLOCK_SRC)


@pytest.fixture(scope="module")
def loop_project():
    return compile_st(LOOP_SRC)


def make_task(project, tags, safe_outputs=None, **config) -> PlcTask:
    cfg = TaskConfig(**config)
    inst = project.instance("Main", cycle_ms=cfg.cycle_ms)
    return PlcTask(TaggedProgram(inst, tags), cfg, safe_outputs)


def hand_exec_ms(ops: dict[str, int], scale: float = 1.0) -> float:
    """Modelled execution time of a scan (ms) from its operation counts."""
    us = ops["binary"] * US_BINARY + ops["word"] * US_WORD + ops["float"] * US_FLOAT
    return us * 1e-3 * scale


def loop_exec_ms(project, n: int, scale: float) -> float:
    """Modelled time of one LOOP_SRC scan with loop length n, on a fresh instance."""
    inst = project.instance("Main")
    inst["GVL.n"] = n
    inst.scan()
    return hand_exec_ms(inst.last_scan_ops, scale)


def scan_starts(task: PlcTask) -> list[int]:
    """Start times (PLC ms) of the scans so far (the first 64), as logged by the ST program."""
    inst = task.program.instance
    return [inst[f"GVL.aStart[{k}]"] for k in range(1, min(inst["GVL.cnt"], 64) + 1)]


# ---------------------------------------------------------------------------------------
# Scan schedule: scan k is due at k * cycle
# ---------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("cycle_ms", "t_s", "expected"),
    [
        (50, 0.0, 0),
        (50, 0.049, 0),
        (50, 0.05, 1),
        (50, 0.15, 3),  # 3 * 0.05 is 0.15000000000000002 in floating point
        (50, 0.3, 6),
        (50, 0.999, 19),
        (50, 1.0, 20),
        (20, 0.07, 3),
        (7, 0.1, 14),
        (1, 0.25, 250),
    ],
)
def test_advance_runs_floor_t_over_cycle_scans(clock_project, cycle_ms, t_s, expected):
    task = make_task(clock_project, CLOCK_TAGS, cycle_ms=cycle_ms)
    task.advance(t_s)
    assert expected == math.floor(round(t_s * 1000, 6) / cycle_ms)  # the hand count itself
    inst = task.program.instance
    assert task.stats.scans == expected
    assert inst["GVL.cnt"] == expected
    assert scan_starts(task) == [k * cycle_ms for k in range(1, min(expected, 64) + 1)]
    assert inst["GVL.tNow"] == expected * cycle_ms


def test_advance_in_pieces_equals_one_advance(clock_project):
    a = make_task(clock_project, CLOCK_TAGS, cycle_ms=20)
    b = make_task(clock_project, CLOCK_TAGS, cycle_ms=20)
    for t in (0.005, 0.02, 0.02, 0.039, 0.061, 0.061, 0.1, 0.05):  # includes going back
        a.advance(t)
    b.advance(0.1)
    assert a.stats.scans == b.stats.scans == 5
    assert scan_starts(a) == scan_starts(b) == [20, 40, 60, 80, 100]


def test_plc_time_seen_by_the_program(clock_project):
    task = make_task(clock_project, CLOCK_TAGS, cycle_ms=50)
    task.advance(0.2)
    inst = task.program.instance
    assert inst["GVL.tNow"] == 200 and inst["GVL.tQ"] == 0
    task.advance(0.25)
    # TON: IN rises in the first scan (50 ms); Q in the first scan with time >= 50 + 200
    assert inst["GVL.tQ"] == 250
    task.advance(1.0)
    assert inst["GVL.tNow"] == 1000 and inst["GVL.cnt"] == 20 and inst["GVL.tQ"] == 250


# ---------------------------------------------------------------------------------------
# Input latch
# ---------------------------------------------------------------------------------------


def test_input_delay_70ms_first_seen_at_200ms(clock_project):
    # written at 0.1 s, arrives at 0.17 s: the scans at 0.1 and 0.15 miss it, 0.2 latches it
    task = make_task(clock_project, CLOCK_TAGS, cycle_ms=50, input_delay_ms=70)
    task.advance(0.1)
    task.write_inputs(0.1, {"GVL.x": 4.0})
    inst = task.program.instance
    task.advance(0.15)
    assert inst["GVL.x"] == 0.0 and inst["GVL.tSeen"] == 0
    task.advance(0.4)
    assert inst["GVL.tSeen"] == 200


def test_zero_delay_frame_at_a_scan_instant_is_latched_by_that_scan(clock_project):
    task = make_task(clock_project, CLOCK_TAGS, cycle_ms=50)
    task.advance(0.05)
    task.write_inputs(0.1, {"GVL.x": 1.5})
    task.advance(0.1)
    assert task.program.instance["GVL.tSeen"] == 100


def test_frame_arriving_exactly_at_scan_start_is_latched(clock_project):
    # 0.1 + 0.05 and 3 * 0.05 are the same instant; arrival "by the start" is inclusive
    task = make_task(clock_project, CLOCK_TAGS, cycle_ms=50, input_delay_ms=50)
    task.write_inputs(0.1, {"GVL.x": 2.0})
    task.advance(0.3)
    assert task.program.instance["GVL.tSeen"] == 150


def test_newest_arrived_frame_is_latched_and_frames_merge(clock_project):
    # delay 10 ms: frames written at 10, 20, 45 ms arrive at 20, 30, 55 ms
    task = make_task(clock_project, CLOCK_TAGS, cycle_ms=50, input_delay_ms=10)
    task.write_inputs(0.010, {"GVL.x": 1.0})
    task.write_inputs(0.020, {"GVL.x": 2.0, "GVL.n": 3})
    task.write_inputs(0.045, {"GVL.x": 3.0})
    inst = task.program.instance
    task.advance(0.05)
    assert (inst["GVL.x"], inst["GVL.y"], inst["GVL.n"]) == (2.0, 2.0, 3)
    task.advance(0.1)
    # the x-only frame leaves the latched n alone
    assert (inst["GVL.x"], inst["GVL.y"], inst["GVL.n"]) == (3.0, 3.0, 3)


def _arrival_windows(project, seed: int, frames: int = 30) -> list[tuple[float, float]]:
    """For each frame, the window (lo, hi] in which its input offset d (ms) must lie."""
    delay, jitter = 5.0, 10.0
    task = make_task(
        project, CLOCK_TAGS, cycle_ms=1, input_delay_ms=delay, input_jitter_ms=jitter, seed=seed
    )
    inst = task.program.instance
    windows = []
    now_ms = 0
    for i in range(frames):
        value = float(i + 1)
        t_write_ms = now_ms + 0.25  # between two scans
        task.write_inputs(t_write_ms / 1000.0, {"GVL.x": value})
        while inst["GVL.x"] != value:
            now_ms += 1
            task.advance(now_ms / 1000.0)
            assert now_ms < 100 * frames, "a frame never arrived"
        # first seen by the scan at now_ms: arrival in (now_ms - 1, now_ms]
        windows.append((now_ms - 1 - t_write_ms, now_ms - t_write_ms))
    return windows


def test_input_jitter_bounds_and_seed_reproducibility(clock_project):
    delay, jitter = 5.0, 10.0
    w0 = _arrival_windows(clock_project, seed=0)
    for lo, hi in w0:
        # the window (lo, hi] must meet [delay, delay + jitter]
        assert hi >= delay - 1e-6 and lo < delay + jitter + 1e-6
    highs = [hi for _, hi in w0]
    # uniform 0..10 ms jitter over 30 frames: the latencies must spread, not sit on one value
    assert len(set(highs)) >= 5 and max(highs) - min(highs) >= 5
    assert _arrival_windows(clock_project, seed=0) == w0
    assert _arrival_windows(clock_project, seed=1) != w0


def test_output_jitter_bounds(loop_project):
    # one scan at 50 ms, exec e; output delay 2 ms + jitter 0..4 ms:
    # the outputs become visible at some P in [50 + e + 2, 50 + e + 6] ms
    visible = []
    for seed in range(6):
        task = make_task(
            loop_project, LOOP_TAGS, cycle_ms=50, output_delay_ms=2, output_jitter_ms=4, seed=seed
        )
        task.advance(0.05)
        e_ms = hand_exec_ms(task.program.instance.last_scan_ops)
        step_us = 50
        t_us = 50_000
        while task.read_outputs(t_us * 1e-6)["GVL.cnt"] != 1:
            t_us += step_us
            assert t_us < 60_000
        visible.append(t_us / 1000.0)
        assert 50 + e_ms + 2 - 1e-9 <= t_us / 1000.0 <= 50 + e_ms + 6 + step_us / 1000.0
    assert len(set(visible)) > 1


# ---------------------------------------------------------------------------------------
# Output publish and modelled execution time
# ---------------------------------------------------------------------------------------


def test_cpu_table_matches_the_ac500_reference():
    assert CPU_US_PER_OP["PM591"] == {"binary": US_BINARY, "word": US_WORD, "float": US_FLOAT}


def test_outputs_visible_only_after_exec_plus_output_delay(loop_project):
    scale = 1000.0
    task = make_task(loop_project, LOOP_TAGS, cycle_ms=50, output_delay_ms=3, execution_scale=scale)
    task.write_inputs(0.0, {"GVL.x": 7.0, "GVL.n": 5})
    task.advance(0.05)
    ops = dict(task.program.instance.last_scan_ops)
    assert ops["float"] > 0 and ops["word"] > 0 and ops["binary"] > 0
    exec_ms = hand_exec_ms(ops, scale)
    publish_s = 0.05 + exec_ms / 1000.0 + 0.003
    initial = {"GVL.y": 0.0, "GVL.cnt": 0}
    assert task.read_outputs(0.05) == initial
    assert task.read_outputs(publish_s - 1e-7) == initial
    assert task.read_outputs(publish_s) == {"GVL.y": 7.0, "GVL.cnt": 1}
    # the next scan (at 100 ms) has not been run yet, so nothing newer appears
    assert task.read_outputs(0.2) == {"GVL.y": 7.0, "GVL.cnt": 1}


def test_exec_stats_equal_ops_times_costs(loop_project):
    task = make_task(loop_project, LOOP_TAGS, cycle_ms=50)
    expected = []
    for k, n in enumerate([0, 3, 1, 7, 2, 0], start=1):
        t = 0.05 * k
        task.write_inputs(t - 0.01, {"GVL.n": n, "GVL.a": float(k % 2)})
        task.advance(t)
        expected.append(hand_exec_ms(task.program.instance.last_scan_ops))
    st = task.stats
    assert st.scans == 6
    assert len(set(expected)) > 1  # the loop length changes the cost
    assert st.exec_min_ms == pytest.approx(min(expected), abs=1e-9)
    assert st.exec_max_ms == pytest.approx(max(expected), abs=1e-9)
    assert st.exec_avg_ms == pytest.approx(sum(expected) / 6, abs=1e-9)


def test_loop_cost_is_linear_in_the_iteration_count(loop_project):
    base = loop_exec_ms(loop_project, 0, 1.0)
    per = loop_exec_ms(loop_project, 1, 1.0) - base
    assert per > 0
    for n in (10, 40, 80):
        assert loop_exec_ms(loop_project, n, 1.0) == pytest.approx(base + n * per, abs=1e-12)


def test_bench_exchanging_at_scan_instants_sees_one_cycle_lag(clock_project):
    # write x = k at t_k = k * cycle, advance, read at t_k: the scan at t_k latched x = k, but
    # its outputs are published at t_k + exec > t_k, so the bench reads the previous scan's.
    task = make_task(clock_project, CLOCK_TAGS, cycle_ms=50)
    for k in range(1, 11):
        t = 0.05 * k
        task.write_inputs(t, {"GVL.x": float(k)})
        task.advance(t)
        assert task.program.instance["GVL.y"] == float(k)  # the scan itself saw x = k
        out = task.read_outputs(t)
        assert out == {"GVL.y": float(k - 1), "GVL.cnt": k - 1}
    assert task.stats.exec_min_ms > 0


def test_zero_execution_time_has_no_lag(clock_project):
    task = make_task(clock_project, CLOCK_TAGS, cycle_ms=50, execution_scale=0.0)
    for k in range(1, 6):
        t = 0.05 * k
        task.write_inputs(t, {"GVL.x": float(k)})
        task.advance(t)
        assert task.read_outputs(t) == {"GVL.y": float(k), "GVL.cnt": k}
    assert task.stats.exec_max_ms == 0.0


def test_execution_scale_multiplies_modelled_time_exactly(loop_project):
    stats = {}
    per_scan = {}
    for scale in (1.0, 1000.0):
        task = make_task(loop_project, LOOP_TAGS, cycle_ms=50, execution_scale=scale)
        per_scan[scale] = []
        for k, n in enumerate([4, 0, 9], start=1):
            task.write_inputs(0.05 * k - 0.01, {"GVL.n": n})
            task.advance(0.05 * k)
            per_scan[scale].append(hand_exec_ms(task.program.instance.last_scan_ops, scale))
        stats[scale] = task.stats
    one, thousand = stats[1.0], stats[1000.0]
    for name in ("exec_min_ms", "exec_max_ms", "exec_avg_ms"):
        assert getattr(thousand, name) == pytest.approx(1000.0 * getattr(one, name), rel=1e-12)
    assert thousand.exec_max_ms == pytest.approx(max(per_scan[1000.0]), abs=1e-9)
    assert thousand.exec_min_ms == pytest.approx(min(per_scan[1000.0]), abs=1e-9)
    assert one.overruns == thousand.overruns == 0


def test_measured_execution_is_positive(loop_project):
    task = make_task(loop_project, LOOP_TAGS, cycle_ms=10, execution="measured")
    task.write_inputs(0.0, {"GVL.n": 50})
    task.advance(0.1)
    st = task.stats
    assert st.scans == 10
    assert 0 < st.exec_min_ms <= st.exec_avg_ms <= st.exec_max_ms


# ---------------------------------------------------------------------------------------
# Watchdog
# ---------------------------------------------------------------------------------------

SCALE = 1e5  # one loop iteration (2 word + 2 float ops, 0.016 µs) becomes 1.6 ms
N_SHORT, N_MID, N_LONG, N_VLONG = 0, 20, 40, 80


@pytest.fixture(scope="module")
def wd_exec(loop_project):
    """Modelled time per loop length at SCALE, with the ranges the tests rely on."""
    e = {n: loop_exec_ms(loop_project, n, SCALE) for n in (N_SHORT, N_MID, N_LONG, N_VLONG)}
    assert e[N_SHORT] < 20  # well inside a 50 ms cycle and a 20 ms watchdog
    assert 20 < e[N_MID] < 50  # beyond a 20 ms watchdog, inside the cycle
    assert 50 < e[N_LONG] < 100  # ends inside the next cycle
    assert 100 < e[N_VLONG] < 150  # ends inside the cycle after next
    return e


def test_overruns_below_sensitivity_keep_running(loop_project, wd_exec):
    task = make_task(
        loop_project, LOOP_TAGS, cycle_ms=50, execution_scale=SCALE, watchdog_sensitivity=3
    )
    st = task.stats
    task.write_inputs(0.0, {"GVL.n": N_SHORT})
    task.advance(0.1)  # scans at 50, 100
    assert (st.scans, st.overruns) == (2, 0)
    task.write_inputs(0.12, {"GVL.n": N_LONG})
    task.advance(0.3)
    # 150 long (ends in 200..250) -> next at 250, long (ends in 300..350) -> next at 350
    assert (st.scans, st.overruns, st.stopped) == (4, 2, False)
    task.write_inputs(0.26, {"GVL.n": N_SHORT})
    task.advance(0.35)  # 350 good: the run of overruns restarts
    task.write_inputs(0.36, {"GVL.n": N_LONG})
    task.advance(0.5)  # 400 long -> 500 long
    task.write_inputs(0.52, {"GVL.n": N_SHORT})
    task.advance(0.7)  # 600 good, 650, 700
    assert (st.scans, st.overruns, st.stopped) == (10, 4, False)
    assert scan_starts(task) == [50, 100, 150, 250, 350, 400, 500, 600, 650, 700]
    assert st.exec_max_ms == pytest.approx(wd_exec[N_LONG], abs=1e-9)
    assert st.exec_min_ms == pytest.approx(wd_exec[N_SHORT], abs=1e-9)


def test_scan_after_an_overrun_starts_at_next_whole_cycle(loop_project, wd_exec):
    task = make_task(
        loop_project, LOOP_TAGS, cycle_ms=50, execution_scale=SCALE, watchdog_sensitivity=10
    )
    task.write_inputs(0.0, {"GVL.n": N_VLONG})
    task.advance(0.2)
    # 50 + exec(N_VLONG) lies in (150, 200): the next scan is at 200
    assert scan_starts(task) == [50, 200]
    task.write_inputs(0.21, {"GVL.n": N_LONG})
    task.advance(0.6)
    # 200 is still very long (its frame came too late) -> 350; 350 long -> ends in 400..450
    # -> 450; 450 long -> 550
    starts = [50, 200, 350, 450, 550]
    assert scan_starts(task) == starts
    for a, b, n in [(50, 200, N_VLONG), (200, 350, N_VLONG), (350, 450, N_LONG)]:
        end = a + wd_exec[n]
        assert b == (math.floor(end / 50) + 1) * 50
    assert task.stats.overruns == 5 and not task.stats.stopped


def test_explicit_watchdog_time_counts_scans_shorter_than_the_cycle(loop_project, wd_exec):
    task = make_task(
        loop_project,
        LOOP_TAGS,
        cycle_ms=50,
        execution_scale=SCALE,
        watchdog_ms=20,
        watchdog_sensitivity=2,
    )
    task.write_inputs(0.0, {"GVL.n": N_MID})
    task.advance(0.05)
    task.write_inputs(0.06, {"GVL.n": N_SHORT})
    task.advance(0.1)
    task.write_inputs(0.11, {"GVL.n": N_MID})
    task.advance(0.15)
    assert (task.stats.overruns, task.stats.stopped) == (2, False)
    # the exec < cycle: no cycle is lost
    assert scan_starts(task) == [50, 100, 150]
    task.advance(0.2)  # second overrun in a row
    assert (task.stats.overruns, task.stats.stopped, task.stats.scans) == (3, True, 4)


def test_sensitivity_overruns_in_a_row_stop_with_safe_outputs(loop_project, wd_exec):
    task = make_task(
        loop_project,
        LOOP_TAGS,
        safe_outputs={"GVL.y": -1.0},
        cycle_ms=50,
        execution_scale=SCALE,
        watchdog_sensitivity=3,
    )
    st = task.stats
    task.write_inputs(0.0, {"GVL.x": 5.0, "GVL.n": N_SHORT})
    task.advance(0.1)
    assert task.read_outputs(0.14) == {"GVL.y": 5.0, "GVL.cnt": 2}
    task.write_inputs(0.12, {"GVL.x": 6.0, "GVL.n": N_LONG})
    task.advance(0.3)  # 150 and 250 overrun: still running
    assert (st.scans, st.overruns, st.stopped) == (4, 2, False)
    # the 250 ms scan's outputs are published at 250 + exec, inside 300..350
    assert task.read_outputs(0.34) == {"GVL.y": 6.0, "GVL.cnt": 4}
    task.advance(1.0)  # 350: third in a row -> E2
    assert (st.scans, st.overruns, st.stopped) == (5, 3, True)
    assert scan_starts(task) == [50, 100, 150, 250, 350]
    assert st.fault.startswith("E2: 3 scans in a row over the 50 ms watchdog, the last of ")
    # the third overrun is known when the 350 ms scan passes its 50 ms watchdog: 400 ms
    assert [task.status(t)["SYS.xStopped"] for t in (0.399, 0.4)] == [False, True]
    safe = {"GVL.y": -1.0, "GVL.cnt": 0}
    assert task.read_outputs(1.0) == safe
    task.write_inputs(1.0, {"GVL.n": N_SHORT})
    task.advance(5.0)
    assert st.scans == 5 and task.program.instance["GVL.cnt"] == 5
    assert task.read_outputs(5.0) == safe


def test_sensitivity_one_stops_on_the_first_overrun(loop_project, wd_exec):
    task = make_task(
        loop_project, LOOP_TAGS, cycle_ms=50, execution_scale=SCALE, watchdog_sensitivity=1
    )
    task.write_inputs(0.0, {"GVL.x": 2.0, "GVL.n": N_SHORT})
    task.advance(0.1)
    assert task.read_outputs(0.12) == {"GVL.y": 2.0, "GVL.cnt": 2}
    task.write_inputs(0.11, {"GVL.n": N_LONG})
    task.advance(1.0)
    assert (task.stats.scans, task.stats.overruns, task.stats.stopped) == (3, 1, True)
    assert task.read_outputs(1.0) == {"GVL.y": 0.0, "GVL.cnt": 0.0}


def test_safe_outputs_not_visible_before_the_watchdog_trips(loop_project, wd_exec):
    task = make_task(
        loop_project,
        LOOP_TAGS,
        safe_outputs={"GVL.y": -1.0},
        cycle_ms=50,
        execution_scale=SCALE,
        watchdog_sensitivity=3,
    )
    task.write_inputs(0.0, {"GVL.x": 5.0, "GVL.n": N_LONG})
    # long scans at 50, 150, 250; the 250 ms one is the third overrun and cannot be
    # detected before 250 + 50 = 300 ms. At 260 ms the bench still holds the 150 ms scan's
    # outputs (published at 150 + exec, inside 200..250).
    task.advance(0.26)
    assert task.read_outputs(0.26) == {"GVL.y": 5.0, "GVL.cnt": 2}


def test_single_scan_longer_than_sensitivity_times_watchdog_stops(loop_project, wd_exec):
    # watchdog 20 ms, sensitivity 3: exec(N_VLONG) > 100 ms > 3 x 20 ms
    task = make_task(
        loop_project,
        LOOP_TAGS,
        cycle_ms=50,
        execution_scale=SCALE,
        watchdog_ms=20,
        watchdog_sensitivity=3,
    )
    task.write_inputs(0.0, {"GVL.n": N_VLONG})
    task.advance(0.05)
    assert task.stats.stopped
    assert task.stats.fault.startswith("E2: a scan of ")
    assert task.stats.fault.endswith(" ms, over 3 x the 20 ms watchdog")
    # the 50 ms scan is stopped where it passes 3 x 20 ms: at 110 ms
    assert [task.status(t)["SYS.xStopped"] for t in (0.109, 0.11)] == [False, True]


# ---------------------------------------------------------------------------------------
# TaskConfig validation
# ---------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"cycle_ms": 0}, "cycle_ms"),
        ({"cycle_ms": 2.5}, "cycle_ms"),
        ({"cycle_ms": -10}, "cycle_ms"),
        ({"execution": "fast"}, "execution"),
        ({"cpu": "PM573"}, "cpu"),
        ({"input_delay_ms": -1.0}, "input_delay_ms"),
        ({"input_jitter_ms": -0.5}, "input_jitter_ms"),
        ({"output_delay_ms": -1.0}, "output_delay_ms"),
        ({"output_jitter_ms": -0.1}, "output_jitter_ms"),
        ({"watchdog_sensitivity": 0}, "watchdog_sensitivity"),
    ],
)
def test_task_config_rejects_bad_fields(kwargs, field):
    with pytest.raises(ValueError, match=field):
        TaskConfig(**kwargs)


def test_task_config_accepts_valid_fields():
    cfg = TaskConfig(cycle_ms=1, execution="measured", input_delay_ms=0.0, watchdog_sensitivity=1)
    assert cfg.cycle_ms == 1 and TaskConfig().cycle_ms == 50 and TaskConfig().watchdog_ms is None


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [({"execution_scale": -1.0}, "execution_scale"), ({"watchdog_ms": -5.0}, "watchdog_ms")],
)
def test_task_config_rejects_negative_scale_and_watchdog(kwargs, field):
    with pytest.raises(ValueError, match=field):
        TaskConfig(**kwargs)


# ---------------------------------------------------------------------------------------
# TaggedProgram
# ---------------------------------------------------------------------------------------

TYPES_SRC = """
VAR_GLOBAL
    xIn : BOOL; iIn : INT; udIn : UDINT; rIn : REAL;
    xOut : BOOL; iOut : INT; udOut : UDINT; rOut : REAL;
END_VAR
PROGRAM Main
xOut := xIn;
iOut := iIn;
udOut := udIn;
rOut := rIn;
END_PROGRAM
"""
TYPES_TAGS = [
    mk_tag("GVL.xIn", "BOOL"),
    mk_tag("GVL.iIn", "INT"),
    mk_tag("GVL.udIn", "UDINT"),
    mk_tag("GVL.rIn", "REAL"),
    mk_tag("GVL.xOut", "BOOL", FROM_PLC),
    mk_tag("GVL.iOut", "INT", FROM_PLC),
    mk_tag("GVL.udOut", "UDINT", FROM_PLC),
    mk_tag("GVL.rOut", "REAL", FROM_PLC),
]


@pytest.fixture(scope="module")
def types_project():
    return compile_st(TYPES_SRC)


def test_to_iec_conversions():
    b, i, ud, r = TYPES_TAGS[:4]
    assert to_iec(b, 0.0) is False and to_iec(b, 1.0) is True
    assert to_iec(i, 2.4) == 2 and to_iec(i, 2.6) == 3 and to_iec(i, -1.6) == -2
    assert to_iec(i, 2.5) == 2 and to_iec(i, 3.5) == 4  # half to even, like REAL_TO_INT
    assert to_iec(ud, 4294967294.7) == 4294967295 and type(to_iec(ud, 7.0)) is int
    assert to_iec(r, 3) == 3.0 and type(to_iec(r, 3)) is float


@pytest.mark.parametrize(
    ("frame", "expected"),
    [
        (
            {"GVL.xIn": 1.0, "GVL.iIn": -123.6, "GVL.udIn": 70000.4, "GVL.rIn": 0.1},
            {"GVL.xOut": True, "GVL.iOut": -124, "GVL.udOut": 70000},
        ),
        (
            {"GVL.xIn": 0.0, "GVL.iIn": 32767.2, "GVL.udIn": 4294967295.0, "GVL.rIn": 1e-3},
            {"GVL.xOut": False, "GVL.iOut": 32767, "GVL.udOut": 4294967295},
        ),
    ],
)
def test_tagged_write_scan_read(types_project, frame, expected):
    prog = TaggedProgram(types_project.instance("Main"), TYPES_TAGS)
    assert list(prog.inputs) == ["GVL.xIn", "GVL.iIn", "GVL.udIn", "GVL.rIn"]
    assert prog.outputs == ["GVL.xOut", "GVL.iOut", "GVL.udOut", "GVL.rOut"]
    out = prog.step(frame)
    r_expected = float(np.float32(frame["GVL.rIn"]))
    assert out == {**expected, "GVL.rOut": r_expected}
    assert out["GVL.rOut"] != frame["GVL.rIn"]  # 0.1 and 1e-3 are not float32 numbers
    assert type(out["GVL.xOut"]) is bool and type(out["GVL.iOut"]) is int


def test_step_equals_write_scan_read(types_project):
    a = TaggedProgram(types_project.instance("Main", cycle_ms=20), TYPES_TAGS)
    b = TaggedProgram(types_project.instance("Main", cycle_ms=20), TYPES_TAGS)
    frames = [
        {"GVL.xIn": 1.0, "GVL.rIn": 2.7182818},
        {"GVL.iIn": 9.5, "GVL.udIn": 12.5},
        {"GVL.xIn": 0.0, "GVL.rIn": -1e30},
    ]
    for k, f in enumerate(frames, start=1):
        got = a.step(f)
        b.write(f)
        b.instance.scan()
        assert got == b.read()
        assert a.instance.time_ms == b.instance.time_ms == 20 * k
    r = float(np.float32(-1e30))
    assert got == {"GVL.xOut": False, "GVL.iOut": 10, "GVL.udOut": 12, "GVL.rOut": r}


def test_tagged_write_rejects_unknown_and_output_names(types_project):
    prog = TaggedProgram(types_project.instance("Main"), TYPES_TAGS)
    with pytest.raises(KeyError):
        prog.write({"GVL.nope": 1.0})
    with pytest.raises(KeyError):
        prog.write({"GVL.rOut": 1.0})


# ---------------------------------------------------------------------------------------
# SoftPlcLink with the real DP program
# ---------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def real_tags():
    return load_tags()


def _exchange(link: SoftPlcLink, t_s: float, heartbeat: int) -> FrameView:
    """An input frame of zeros but the bench heartbeat, exchanged at ``t_s``; the outputs."""
    layout = link.task.layout
    frame = layout.input_frame()
    frame[layout.input_slot["GVL_IO.udiBenchHeartbeat"]] = heartbeat
    return FrameView(layout, link.exchange_frame(t_s, frame, layout))


def test_softplc_link_heartbeat_counts_scans(real_tags):
    link = SoftPlcLink(real_tags, TaskConfig(cycle_ms=50))
    _exchange(link, 0.0, 0)  # the PLC switches on: its time 0
    # every output but the count the soft-PLC process's servers alone keep
    published = sorted(t.tag for t in real_tags if t.direction == FROM_PLC)
    published.remove("SYS.udiCommFaults")
    # off the scan grid: every scan due by t has published (exec is a few µs)
    for i, t in enumerate([0.02, 0.07, 0.12, 0.37, 0.99, 1.26]):
        out = _exchange(link, t, i)
        assert sorted(name for name, value in out.items() if not math.isnan(value)) == published
        n = math.floor(t / 0.05)
        assert link.task.stats.scans == n
        assert out["GVL_IO.udiPlcHeartbeat"] == n
        # the runtime's status rides along, as in the soft-PLC process's image
        assert out["SYS.udiScans"] == n and out["SYS.xStopped"] == 0.0
        assert out["SYS.rCycleMaxMs"] == link.task.stats.exec_max_ms
    link.close()


def test_softplc_link_on_the_scan_grid_lags_one_cycle(real_tags):
    link = SoftPlcLink(real_tags, TaskConfig(cycle_ms=50))
    _exchange(link, 0.0, 0)  # the PLC switches on: its time 0
    for k in range(1, 16):
        out = _exchange(link, 0.05 * k, k)
        assert link.task.stats.scans == k
        assert out["GVL_IO.udiPlcHeartbeat"] == k - 1
    assert 0 < link.task.stats.exec_min_ms < 50


def test_softplc_link_clock_counts_from_the_first_exchange(real_tags):
    # switched on at bench time 100 s (a settled start's pre-roll begins before t = 0):
    # its scans fall at 100.05, 100.10, ... s, so by 100.12 s two have run
    link = SoftPlcLink(real_tags, TaskConfig(cycle_ms=50))
    assert _exchange(link, 100.0, 0)["SYS.udiScans"] == 0
    out = _exchange(link, 100.12, 1)
    assert link.task.stats.scans == 2 and out["GVL_IO.udiPlcHeartbeat"] == 2


# ---------------------------------------------------------------------------------------
# A scan that never ends: the scan budget stops it, the task goes to E2
# ---------------------------------------------------------------------------------------

# y echoes x each scan; while go is set, a WHILE loop (line 12) never ends
RUNAWAY_SRC = """
VAR_GLOBAL
    x : REAL;
    go : BOOL;
    y : REAL;
    cnt : UDINT;
END_VAR
PROGRAM Main
VAR i : DINT; END_VAR
cnt := cnt + 1;
y := x;
WHILE go DO
    i := i + 1;
END_WHILE;
END_PROGRAM
"""
RUNAWAY_TAGS = [
    mk_tag("GVL.x"),
    mk_tag("GVL.go", "BOOL"),
    mk_tag("GVL.y", "REAL", FROM_PLC),
    mk_tag("GVL.cnt", "UDINT", FROM_PLC),
]


@pytest.mark.parametrize("execution", ["modelled", "measured"])
def test_a_scan_that_never_ends_stops_the_task_with_e2(execution):
    task = make_task(
        compile_st(RUNAWAY_SRC),
        RUNAWAY_TAGS,
        safe_outputs={"GVL.y": -1.0},
        cycle_ms=10,
        execution=execution,
    )
    task.write_inputs(0.0, {"GVL.x": 4.0, "GVL.go": False})
    task.advance(0.025)  # scans at 10 and 20 ms
    task.write_inputs(0.025, {"GVL.go": True})
    task.advance(0.2)  # the scan at 30 ms runs away; the watchdog fires at 30 + 3 x 10 ms
    st = task.stats
    assert (st.scans, st.overruns, st.stopped) == (2, 1, True)
    assert "PROGRAM Main" in st.fault and ":12:" in st.fault  # the WHILE loop's line
    assert task.status()["SYS.xStopped"] is True
    assert task.read_outputs(0.059) == {"GVL.y": 4.0, "GVL.cnt": 2}  # the 20 ms scan's
    assert task.read_outputs(0.06) == {"GVL.y": -1.0, "GVL.cnt": 0.0}  # safe from E2 on
    task.write_inputs(0.2, {"GVL.go": False})
    task.advance(1.0)  # stopped: no scan runs again
    assert task.program.instance["GVL.cnt"] == 3 and st.scans == 2
    assert task.read_outputs(1.0) == {"GVL.y": -1.0, "GVL.cnt": 0.0}


def test_a_long_for_within_the_watchdog_leaves_the_task_running(loop_project):
    # 30 000 iterations (INT n) of 2 word + 2 float operations: 0.48 ms of a 50 ms watchdog
    task = make_task(loop_project, LOOP_TAGS, cycle_ms=50)
    task.write_inputs(0.0, {"GVL.n": 30_000, "GVL.x": 1.5})
    task.advance(0.2)
    st = task.stats
    assert (st.scans, st.overruns, st.stopped, st.fault) == (4, 0, False, "")
    assert task.program.instance["acc"] == 4 * 30_000
    ops = task.program.instance.last_scan_ops
    assert ops["float"] == 2 * 30_000 + 1  # and the store y := x
    assert st.exec_max_ms == pytest.approx(hand_exec_ms(ops))
    assert task.read_outputs(0.21) == {"GVL.y": 1.5, "GVL.cnt": 4}  # the 200 ms scan's
