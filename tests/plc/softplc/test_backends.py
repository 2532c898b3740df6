"""The compiled (numba) ST backend against the Python one, the semantic reference: bit for
bit, in outputs, state, operation counts and error messages.

Three drives of the real regulator (``plc/st``): the 10,000-scan walk of the equivalence
harness, the recorded inputs of the paper's case (a SIL closed loop), and every DP-2
scenario through the bench (SIL-ST, its failure at 600 s and 100 s after), whose logs
must be the same column for column but for the wall-clock timing columns. The fuzzer's
well-typed programs run on both in ``tests/fuzz/test_fuzz_st.py``.
"""

from __future__ import annotations

import math
import struct
from pathlib import Path

import numpy as np
import pytest
from regulator_walk import input_walk

from hil_bench.links import SilLink
from hil_bench.runlog import read_run
from hil_bench.runner import run
from hil_bench.scenario import load_scenario
from hil_bench.suite import run_suite
from plc.frames import FrameLayout
from plc.softplc import StError, compile_st
from plc.softplc.tagged import TaggedProgram
from plc.tags import load_tags
from vessel_model import load_vessel

ROOT = Path(__file__).resolve().parents[3]
ST_DIR = ROOT / "plc" / "st"
DP2 = sorted((ROOT / "scenarios" / "dp2").glob("*.yaml"))


def same(a: object, b: object) -> bool:
    """Bit for bit (a NaN equals a NaN: its payload is the C library's either way)."""
    if isinstance(a, float) and isinstance(b, float):
        if math.isnan(a) and math.isnan(b):
            return True
        return struct.pack("<d", a) == struct.pack("<d", b)
    return type(a) is type(b) and a == b


@pytest.fixture(scope="module")
def projects():
    """The regulator on the compiled backend and on the Python one."""
    fast, slow = compile_st(ST_DIR), compile_st(ST_DIR, backend="python")
    assert (fast.backend, slow.backend) == ("compiled", "python"), fast.fallback
    return fast, slow


def drive(projects, frames, full_every: int) -> int:
    """Scan both backends through ``frames`` (tag → bench value per scan, written as the
    bench writes them); compare the counts and the GVL_IO variables every scan, every
    variable every ``full_every`` scans."""
    fast, slow = (p.instance("DP_MAIN", cycle_ms=50) for p in projects)
    paths = list(slow.variables())
    assert list(fast.variables()) == paths
    io = [p for p in paths if p.startswith("GVL_IO.")]
    tags = load_tags()
    writers = [TaggedProgram(fast, tags), TaggedProgram(slow, tags)]
    for k, inputs in enumerate(frames):
        for writer in writers:
            writer.write(inputs)
        fast.scan()
        slow.scan()
        assert fast.last_scan_counts == slow.last_scan_counts, f"scan {k}: operation counts"
        for path in paths if k % full_every == 0 else io:
            a, b = fast[path], slow[path]
            assert same(a, b), f"scan {k}: {path} compiled {a!r} python {b!r}"
    return k + 1


def test_compiled_is_the_default_for_files_and_python_for_text():
    assert compile_st(ST_DIR).backend == "compiled"
    assert compile_st("PROGRAM P VAR x : INT; END_VAR x := 1; END_PROGRAM").backend == "python"
    with pytest.raises(StError, match="unknown ST backend 'llvm'"):
        compile_st(ST_DIR, backend="llvm")


@pytest.mark.slow
def test_backends_agree_over_the_equivalence_walk(projects):
    assert drive(projects, (inputs for _, inputs in input_walk()), full_every=100) == 10_000


@pytest.mark.slow
def test_backends_agree_on_the_paper_case_recorded_inputs(projects):
    scenario = load_scenario(ROOT / "scenarios" / "paper_beam_sea.yaml")
    vessel = load_vessel("psv", seed=1)
    vessel.set_environment(scenario.environment)
    frames: list[dict] = []
    layout = FrameLayout(load_tags())
    run(vessel, SilLink(), load_tags(), 600.0, 0.05, (0.0, 0.0, 0.0),
        [lambda t, v, i, o: frames.append(layout.named_inputs(i))])  # fmt: skip
    assert drive(projects, frames, full_every=200) == 12_000


@pytest.fixture(scope="module")
def dp2_logs(tmp_path_factory):
    """Every DP-2 scenario in SIL-ST on each backend, cut at 700 s as ``test_dp2.py`` cuts
    them (every failure is at 600 s): {backend: [run folders]}."""
    folder = tmp_path_factory.mktemp("dp2_backends")
    scenarios = []
    for backend in ("compiled", "python"):
        for path in DP2:
            copy = folder / f"{path.stem}_{backend}.yaml"
            text = f"extends: {path}\nduration_s: 700\nplc:\n  backend: {backend}\n"
            copy.write_text(text, encoding="utf-8")
            scenarios.append(load_scenario(copy))
    results = run_suite(scenarios, folder / "runs", workers=2)
    folders = [Path(r.folder) for r in results]
    return {"compiled": folders[: len(DP2)], "python": folders[len(DP2) :]}


@pytest.mark.slow
@pytest.mark.parametrize("k", range(len(DP2)), ids=[p.stem for p in DP2])
def test_backends_agree_under_every_dp2_fault(dp2_logs, k):
    fast, slow = read_run(dp2_logs["compiled"][k]), read_run(dp2_logs["python"][k])
    assert fast.summary["verdict"] == slow.summary["verdict"]
    names = [c for c in slow.columns if not c.startswith("timing.")]
    assert sorted(fast.columns) == sorted(slow.columns)
    assert slow.columns["t_s"][-1] >= 699.0
    for name in names:
        a, b = fast.columns[name], slow.columns[name]
        assert np.array_equal(a, b, equal_nan=True), f"{name} differs"
    assert fast.events == slow.events


FAULTS = """PROGRAM Main
VAR
  pick : INT; i : INT; d : INT; r : REAL; z : REAL;
  a : ARRAY[1..3] OF INT; m : ARRAY[0..2, 1..2] OF REAL;
  k : INT := 5; j : INT := 1; b : BOOL;
END_VAR
CASE pick OF
1: i := 10 / d;
2: r := r / z;
3: i := a[k];
4: r := m[k, j + 3];
5: i := MUX(k, INT#1, INT#2, INT#3);
6: r := SQRT(-1.0 - r);
7: r := LN(z);
8: r := EXP(1000.0 + r);
9: i := REAL_TO_INT(SQRT(r) / z);
10: i := i MOD d;
11: r := REAL#1e30; i := REAL_TO_INT(r);
12: b := TRUE; WHILE b DO i := i + 1; END_WHILE;
END_CASE;
END_PROGRAM
"""
WHAT = {
    1: (8, "division by zero"),
    2: (9, "division by zero"),
    3: (10, "index [5] outside the bounds [1..3] of array 'a'"),
    4: (11, "index [5, 4] outside the bounds [0..2, 1..2] of array 'm'"),
    5: (12, "index [5] outside the bounds [0..2] of MUX"),
    6: (13, "arithmetic fault (math domain error)"),
    7: (14, "arithmetic fault (math domain error)"),
    8: (15, "arithmetic fault (math range error)"),
    9: (16, "division by zero"),
    10: (17, "division by zero"),
    12: (19, "scan ran past its watchdog budget of 30 ms (modelled) in a WHILE loop"),
}


@pytest.fixture(scope="module")
def fault_projects():
    fast = compile_st(FAULTS, backend="compiled")
    assert fast.backend == "compiled", fast.fallback
    return fast, compile_st(FAULTS, backend="python")


@pytest.mark.parametrize("pick", range(1, 13))
def test_errors_name_the_same_place_on_both_backends(fault_projects, pick):
    outcomes = []
    for project in fault_projects:
        prog = project.instance("Main")
        prog["pick"] = pick
        try:
            prog.scan()
            outcomes.append(("ran", prog["i"], prog["r"]))
        except StError as err:
            outcomes.append((type(err).__name__, err.file, err.line, err.column, err.message))
    assert outcomes[0] == outcomes[1]
    if pick in WHAT:  # and the place is the one written here
        line, what = WHAT[pick]
        assert outcomes[0][2] == line and outcomes[0][4].startswith(what), outcomes[0]
    else:  # 1e30 rounded to an integer, wrapped to INT: 1e30 mod 2**16 (exactly, as a float)
        assert outcomes[0][1] == ((int(np.float32(1e30)) + 2**15) % 2**16) - 2**15
