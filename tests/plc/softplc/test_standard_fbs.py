"""Standard FBs on the PLC clock: the exact scan at which each output changes.

Scans run at t = 50, 100, 150, ... ms (cycle 50 ms); ``sched`` gives IN per scan.
"""

import pytest

from .conftest import program

CYCLE = 50


def trace(fb: str, inputs: str, outputs: list[str], sched: dict[str, list], scans: int) -> list:
    prog = program(
        f"f : {fb}; {inputs}", f"f({', '.join(f'{k} := {k}' for k in sched)});", cycle_ms=CYCLE
    )
    rows = []
    for i in range(scans):
        for name, values in sched.items():
            prog[name] = values[i] if i < len(values) else values[-1]
        prog.scan()
        rows.append(tuple(prog[f"f.{o}"] for o in outputs))
    return rows


def test_ton_turns_on_at_the_20th_scan_after_in_rose():
    rows = trace(
        "TON",
        "IN : BOOL; PT : TIME := T#1s;",
        ["Q", "ET"],
        {"IN": [False, False] + [True] * 30, "PT": [1000]},
        32,
    )
    rise = 2  # IN is TRUE from scan index 2 (t = 150 ms)
    assert all(not q for q, _ in rows[: rise + 20])
    assert rows[rise + 20] == (True, 1000)
    assert rows[rise + 19] == (False, 950)
    assert rows[rise + 1][1] == CYCLE


def test_ton_resets_when_in_falls():
    rows = trace(
        "TON",
        "IN : BOOL; PT : TIME;",
        ["Q", "ET"],
        {"IN": [True] * 5 + [False] + [True] * 3, "PT": [200]},
        9,
    )
    assert [q for q, _ in rows] == [False, False, False, False, True, False, False, False, False]
    assert rows[5] == (False, 0) and rows[8] == (False, 100)


def test_tof_holds_q_for_pt_after_in_falls():
    rows = trace(
        "TOF", "IN : BOOL; PT : TIME;", ["Q", "ET"], {"IN": [True, True, False], "PT": [200]}, 8
    )
    # IN falls at scan 2 (t=150): Q stays on until t >= 350, i.e. scan 6
    assert [q for q, _ in rows] == [True, True, True, True, True, True, False, False]
    assert rows[6][1] == 200 and rows[3][1] == 50


def test_tp_pulse_is_not_retriggerable():
    rows = trace(
        "TP",
        "IN : BOOL; PT : TIME;",
        ["Q", "ET"],
        {"IN": [True, False, True, False, False, False, False, False], "PT": [150]},
        8,
    )
    # rising at scan 0 (t=50): Q on until t >= 200 (scan 3); rising at scan 2 ignored
    assert [q for q, _ in rows] == [True, True, True, False, False, False, False, False]
    assert rows[3][1] == 150 and rows[4][1] == 0  # ET returns to 0 the scan after the pulse


def test_tp_et_holds_while_in_stays_true():
    rows = trace("TP", "IN : BOOL; PT : TIME;", ["Q", "ET"], {"IN": [True] * 6, "PT": [100]}, 6)
    assert rows == [(True, 0), (True, 50), (False, 100), (False, 100), (False, 100), (False, 100)]


def test_r_trig_and_f_trig():
    clk = [False, True, True, False, False, True, False]
    r = trace("R_TRIG", "CLK : BOOL;", ["Q"], {"CLK": clk}, 7)
    f = trace("F_TRIG", "CLK : BOOL;", ["Q"], {"CLK": clk}, 7)
    assert [q for (q,) in r] == [False, True, False, False, False, True, False]
    assert [q for (q,) in f] == [False, False, False, True, False, False, True]


def test_r_trig_fires_if_clk_is_true_at_the_first_scan():
    assert trace("R_TRIG", "CLK : BOOL;", ["Q"], {"CLK": [True, True]}, 2) == [(True,), (False,)]


def test_ctu_counts_rising_edges_and_resets():
    cu = [True, True, False, True, False, True, True, False, True]
    r = [False] * 7 + [True, False]
    rows = trace(
        "CTU", "CU, R : BOOL; PV : INT := 3;", ["Q", "CV"], {"CU": cu, "R": r, "PV": [3]}, 9
    )
    assert [cv for _, cv in rows] == [1, 1, 1, 2, 2, 3, 3, 0, 1]
    assert [q for q, _ in rows] == [False] * 5 + [True, True, False, False]


def test_ctd_counts_down_from_pv():
    cd = [False, True, False, True, False, True, False, True]
    ld = [True] + [False] * 7
    rows = trace("CTD", "CD, LD : BOOL; PV : INT;", ["Q", "CV"], {"CD": cd, "LD": ld, "PV": [2]}, 8)
    assert [cv for _, cv in rows] == [2, 1, 1, 0, 0, -1, -1, -2]
    assert [q for q, _ in rows] == [False, False, False, True, True, True, True, True]


@pytest.mark.parametrize(
    ("fb", "set_name", "reset_name", "both"),
    [("RS", "SET", "RESET1", False), ("SR", "SET1", "RESET", True)],
)
def test_bistables(fb, set_name, reset_name, both):
    sets = [False, True, False, True, False, False]
    resets = [False, False, False, True, True, False]
    rows = trace(
        fb, f"{set_name}, {reset_name} : BOOL;", ["Q1"], {set_name: sets, reset_name: resets}, 6
    )
    assert [q for (q,) in rows] == [False, True, True, both, False, False]


def test_explicit_scan_time():
    prog = program("t : TON; q : BOOL; e : TIME;", "t(IN := TRUE, PT := T#1s, Q => q, ET => e);")
    prog.scan(now_ms=1000)
    prog.scan(now_ms=1999)
    assert (prog["q"], prog["e"], prog.time_ms) == (False, 999, 1999)
    prog.scan(now_ms=2000)
    assert prog["q"] and prog.time_ms == 2000
    prog.scan()
    assert prog.time_ms == 2010


def test_time_function_and_time_arithmetic():
    prog = program(
        "a, b, c : TIME; d : DINT; ok : BOOL;",
        "a := TIME(); b := a + T#1m30s - T#500ms; c := b * 2; d := TIME_TO_DINT(c / 4);"
        " ok := b > T#1.5s;",
        cycle_ms=50,
    )
    prog.scan()
    assert (prog["a"], prog["b"], prog["c"], prog["d"], prog["ok"]) == (
        50,
        89550,
        179100,
        44775,
        True,
    )
