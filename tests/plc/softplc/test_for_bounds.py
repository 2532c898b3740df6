"""FOR loops whose range cannot be counted in 64 bits: the same fault, at the same place,
on both backends (the compiled one ran them zero times, or wrapped, without an error).

The value after a FOR's last one (``end``: ``stop + 1``, ``stop - 1`` for a negative step)
must be a LINT, and ``|end - start| + |step|`` less than 2**63 (a 64-bit range's length
is computed with it); a loop that breaks either rule faults at the FOR.
"""

from __future__ import annotations

import pytest

from plc.softplc import StError, compile_st

MAX, MIN = 2**63 - 1, -(2**63)
SRC = """PROGRAM Main
VAR i : LINT; a : LINT; b : LINT; c : LINT := 1; n : LINT; END_VAR
n := 0;
FOR i := a TO b BY c DO
  n := n + 1;
  EXIT;
END_FOR;
END_PROGRAM
"""


@pytest.fixture(scope="module")
def projects():
    fast = compile_st(SRC, backend="compiled")
    assert fast.backend == "compiled", fast.fallback
    return fast, compile_st(SRC, backend="python")


CASES = [  # (start, stop, step, faults); end: stop plus the step's sign
    (0, MAX, 1, True),  # end beyond LINT
    (1, MAX, 1, True),
    (0, MIN, -1, True),
    (MIN, 0, 1, True),  # |end - start| + |step| = 2**63 + 2
    (MIN + 2, 0, 1, True),  # 2**63
    (MIN + 3, 0, 1, False),  # 2**63 - 1
    (MIN, MAX - 1, 2, True),
    (0, MAX - 3, 2, False),
    (MAX, 1, -1, True),  # |end - start| + 1 = 2**63
    (MAX, 2, -1, False),
    (MAX, MIN + 1, -2, True),
    (5, 0, 1, False),
    (MAX, MIN, 1, True),  # an empty range whose distance wraps in 64 bits
]


@pytest.mark.parametrize(("a", "b", "c", "faults"), CASES)
def test_both_backends_fault_alike_at_the_for(projects, a, b, c, faults):
    outcomes = []
    for project in projects:
        prog = project.instance("Main")
        prog["a"], prog["b"], prog["c"] = a, b, c
        try:
            prog.scan()
            outcomes.append(("ran", prog["n"], prog["i"]))
        except StError as err:
            outcomes.append((type(err).__name__, err.line, err.column, err.message))
    assert outcomes[0] == outcomes[1]
    if faults:
        assert outcomes[1] == (
            "StRuntimeError",
            4,
            1,
            "arithmetic fault (FOR range beyond 64 bits) in PROGRAM Main",
        )
    else:
        assert outcomes[1][:2] == ("ran", int(b >= a if c > 0 else b <= a))
