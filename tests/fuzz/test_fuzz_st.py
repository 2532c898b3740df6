"""Bounded hypothesis fuzzers of the soft-PLC's Structured Text compiler and engine.

The rule: for any source text, ``compile_st`` either raises an :class:`StError` that
locates the problem (a file of the project, a line of that file, a column >= 1, no
"internal compiler error"), or returns a project whose programs then run scans, where a
fault is again a located :class:`StRuntimeError`. Never a Python exception from inside
the compiler (KeyError, RecursionError, MemoryError, a lark exception, ...), never a hang.

Four fuzzers:

* :func:`test_mutated_regulator` takes the real regulator (``plc/st/*.st``), applies one
  to three mutations to one file (delete, insert or replace a token by another of the ST
  vocabulary, delete, duplicate, copy or swap lines, insert printable characters,
  truncate), compiles the whole folder and runs 20 scans of DP_MAIN with representative
  inputs;
* :func:`test_generated_program` writes small random programs from grammar fragments
  (expressions with random operators, types and literals, nested IF/CASE/FOR/WHILE, FB
  and function calls right and wrong, constant declarations and array bounds), mostly
  ill-typed, for the type checker and the constant folding;
* :func:`test_typed_program` writes mostly well-typed ones (typed expression forms over
  INT/REAL/BOOL/TIME), which compile and run: division by zero, indices out of bounds,
  math domain errors, wrapping, FOR loops with unchecked indices;
* :func:`test_deep_nesting` nests one construct (parentheses, operators, IF, FOR, ...)
  up to a few hundred levels.

The regression tests of the bugs these found are in ``tests/plc/softplc/test_errors.py``.

Reproducible for CI: ``derandomize=True`` and ``database=None``, so every run on every
machine draws the same examples and no example database is read or written; ``deadline``
is off (a compile takes ~0.3 s). Bounded: a fixed number of examples, the file runs in
well under a minute on two cores. ``ST_FUZZ_SCALE=10`` multiplies the examples and
``ST_FUZZ_RANDOM=1`` draws fresh ones, for a deeper local run.

Guards: every compile and every run of scans is under a SIGALRM time limit. A compile
that does not finish is a failure (a hang). A mutated WHILE/REPEAT may loop forever, as
on a real PLC, where the task watchdog stops it (AC500 error E2): the soft-PLC's scan
budget stops it with an StWatchdogError located in the ST; scans that do not finish in
the time limit first are accepted only while the PLC program's own code is executing.
The address space is limited while an example runs, so that a huge allocation (an array
of 2**31 elements) fails as MemoryError instead of exhausting the machine; the rule makes
that a failure too.
"""

from __future__ import annotations

import contextlib
import os
import re
import resource
import shutil
import string
import struct
import tempfile
from collections.abc import Iterator
from pathlib import Path

import pytest
from hypothesis import HealthCheck, event, given, note, settings
from hypothesis import strategies as st

from plc.softplc import StError, StRuntimeError, StWatchdogError, compile_st
from plc.softplc.runtime import CODE_FILE
from plc.softplc.source import Source, strip_comments

from .guards import Hang, time_limit

pytestmark = pytest.mark.usefixtures("own_compile_cache")  # hundreds of throw-away projects

ROOT = Path(__file__).resolve().parents[2]
ST_DIR = ROOT / "plc" / "st"
ST_FILES = sorted(p.name for p in ST_DIR.glob("*.st"))
STDLIB = ROOT / "plc" / "softplc" / "stdlib.st"

SCALE = int(os.environ.get("ST_FUZZ_SCALE", "1"))


def fuzz(examples: int) -> settings:
    """The settings of a fuzzer drawing ``examples`` examples (times ST_FUZZ_SCALE)."""
    return settings(
        max_examples=examples * SCALE,
        derandomize=not os.environ.get("ST_FUZZ_RANDOM"),
        database=None,
        deadline=None,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    )


COMPILE_S = 30.0  # a compile takes ~0.3 s: beyond this it hangs
SCANS_S = 3.0  # 20 scans of DP_MAIN take ~1 ms
MEMORY = 3 << 30  # bytes of address space an example may add


# ---- guards ---------------------------------------------------------------------------


def _address_space() -> int:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[0]) * resource.getpagesize()


@contextlib.contextmanager
def memory_limit() -> Iterator[None]:
    """Cap the address space at its current size plus :data:`MEMORY` (Linux)."""
    try:
        soft, hard = resource.getrlimit(resource.RLIMIT_AS)
        cap = _address_space() + MEMORY
    except (OSError, ValueError):
        yield
        return
    if hard != resource.RLIM_INFINITY:
        cap = min(cap, hard)
    resource.setrlimit(resource.RLIMIT_AS, (cap, hard))
    try:
        yield
    finally:
        resource.setrlimit(resource.RLIMIT_AS, (soft, hard))


def in_st_code(exc: BaseException) -> bool:
    """Whether ``exc`` was raised while the compiled ST code was executing."""
    tb = exc.__traceback__
    while tb is not None:
        if tb.tb_frame.f_code.co_filename == CODE_FILE:
            return True
        tb = tb.tb_next
    return False


# ---- the rule ---------------------------------------------------------------------------


def check_located(err: StError, texts: dict[str, str]) -> None:
    """``err`` names a file of ``texts`` and a line and column of that file's text."""
    assert not err.message.startswith("internal"), err  # "internal compiler error", ...
    assert "internal fault" not in err.message, err  # a Python fault in a scan
    assert err.file is not None and err.line is not None and err.column is not None, (
        f"error without a location: {err!r}"
    )
    assert err.file in texts, f"error names an unknown file: {err}"
    lines = texts[err.file].split("\n")
    assert 1 <= err.line <= len(lines), f"line outside {err.file} ({len(lines)} lines): {err}"
    assert 1 <= err.column <= len(lines[err.line - 1]) + 1, f"column outside the line: {err}"


def compile_checked(spec: str | Path, texts: dict[str, str]):
    """The project compiled from ``spec``, or ``None`` after a located StError."""
    try:
        with time_limit(COMPILE_S):
            return compile_st(spec, backend="python")  # the front end and the reference
    except StError as err:
        check_located(err, texts)
        note(f"compile error: {err}")
        return None
    except Hang:
        pytest.fail(f"compiling did not finish in {COMPILE_S} s")


def run_checked(project, texts: dict[str, str], scans: int, inputs=None) -> str:
    """Instantiate every PROGRAM of ``project`` and run ``scans`` scans of each.

    ``inputs(k)`` gives the path → value inputs of scan ``k``; a path the mutated program
    lacks, or a value its type refuses, is skipped. Returns how the run ended.
    """
    outcome = "ran"
    for name in project.programs:
        try:
            with time_limit(SCANS_S):
                prog = project.instance(name, cycle_ms=50)
                for k in range(scans):
                    for path, value in (inputs(k) if inputs else {}).items():
                        with contextlib.suppress(StError):
                            prog[path] = value
                    prog.scan()
        except StWatchdogError as err:
            check_located(err, texts)
            note(f"stopped by the scan budget: {err}")
            outcome = "watchdog"
        except StRuntimeError as err:
            check_located(err, texts)
            note(f"runtime error: {err}")
            outcome = "fault"
        except Hang as exc:
            assert in_st_code(exc), "scans did not finish, outside the compiled ST code"
            note("scans did not finish: the ST program loops (a PLC watchdog, E2)")
            outcome = "watchdog"
    return outcome


def words(text: str) -> list[str]:
    return text.split()


# ---- mutations of the regulator -----------------------------------------------------------

TOKEN = re.compile(
    r"[A-Za-z_]\w*#[-+]?[\w.#]+"  # typed literal
    r"|\d[\w.#]*(?:(?<=[eE])[-+]\d+)?"  # number, based number
    r"|[A-Za-z_]\w*"
    r"|'(?:[^'$\n]|\$.)*'"
    r"|:=|=>|<=|>=|<>|\*\*|\.\."
    r"|\S"
)
KEYWORDS = words("""IF THEN ELSIF ELSE END_IF CASE OF END_CASE FOR TO BY DO END_FOR WHILE END_WHILE
REPEAT UNTIL END_REPEAT EXIT CONTINUE RETURN VAR VAR_INPUT VAR_OUTPUT VAR_IN_OUT VAR_GLOBAL
VAR_TEMP CONSTANT END_VAR PROGRAM END_PROGRAM FUNCTION_BLOCK END_FUNCTION_BLOCK FUNCTION
END_FUNCTION TYPE END_TYPE STRUCT END_STRUCT ARRAY STRING AND OR XOR NOT MOD TRUE FALSE BOOL
SINT INT DINT LINT UDINT WORD DWORD REAL LREAL TIME TON R_TRIG CTU SQRT ABS MIN MAX LIMIT
SEL MUX TRUNC SHL REAL_TO_INT INT_TO_REAL TIME_TO_REAL""")
PUNCTUATION = words(":= => ; : , . .. ( ) [ ] + - * / ** = <> < > <= >= & # $ ' ( * *) // { }")
LITERALS = words("""0 1 -1 2 3 0.0 1.5 -0.5 1e39 -1e39 1.0E-45 1e-50 16#FFFF 16#FFFFFFFF 16#7FFFFFFF
2#1010 8#777 2#2 16#_ -2147483649 2147483648 4294967296 65536 32768 -32769 600 0 T#5s T#0ms
TIME#1h2m3s T#-5s T#1e400s INT#5 INT#70000 REAL#1.5 DINT#-7 BOOL#1 BOOL#2 UDINT#-1 'str' ''
'$N' '$G' '$41'""")


ORIGINAL = {name: (ST_DIR / name).read_text(encoding="utf-8") for name in ST_FILES}
PROJECT_NAMES = sorted(
    {m.group(1) for text in ORIGINAL.values() for m in re.finditer(r"\b([A-Z][A-Za-z_]\w+)", text)}
)


def code_of(text: str) -> str:
    """``text`` with its comments blanked (as it is, if a mutation broke a comment)."""
    try:
        return strip_comments(Source("<fuzz>", "GVL", text))
    except StError:
        return text


def tokens(text: str) -> list[tuple[int, int]]:
    """Spans of the tokens of ``text`` outside comments."""
    return [m.span() for m in TOKEN.finditer(code_of(text))]


@st.composite
def mutated_file(draw) -> tuple[str, str, list[str]]:
    """(file name, mutated text, what was done) for one regulator file."""
    name = draw(st.sampled_from(ST_FILES))
    text = ORIGINAL[name]
    identifiers = sorted(set(re.findall(r"[A-Za-z_]\w*", code_of(text))))
    word = st.one_of(
        st.sampled_from(KEYWORDS),
        st.sampled_from(PUNCTUATION),
        st.sampled_from(LITERALS),
        st.sampled_from(identifiers),
        st.sampled_from(PROJECT_NAMES),
    )
    done = []
    for _ in range(draw(st.integers(1, 3))):
        spans = tokens(text)
        lines = text.split("\n")
        kinds = words("replace replace replace delete insert chars truncate")
        kinds += words("delete_line duplicate_line copy_lines swap_lines")
        kind = draw(st.sampled_from(kinds if spans else ["chars"]))
        if kind in ("delete", "replace", "insert") and spans:
            start, end = spans[draw(st.integers(0, len(spans) - 1))]
            new = "" if kind == "delete" else draw(word)
            if kind == "insert":
                new, end = f"{new} ", start
            done.append(f"{kind} {text[start:end]!r} at {start}: {new!r}")
            text = text[:start] + new + text[end:]
        elif kind in ("delete_line", "duplicate_line", "copy_lines", "swap_lines"):
            j = draw(st.integers(0, len(lines) - 1))
            if kind == "delete_line":
                del lines[j]
            elif kind == "duplicate_line":
                lines.insert(j, lines[j])
            elif kind == "copy_lines":  # a block copied nearby: into itself, a loop nested
                block = lines[j : j + draw(st.integers(1, 12))]
                at = min(max(0, j + draw(st.integers(-12, 12))), len(lines))
                lines[at:at] = block
                kind, j = f"copy lines {j + 1}..{j + len(block)} before", at
            else:
                i = draw(st.integers(0, len(lines) - 1))
                lines[i], lines[j] = lines[j], lines[i]
                kind = f"swap lines {i + 1} and"
            done.append(f"{kind} {j + 1}")
            text = "\n".join(lines)
        elif kind == "chars":
            pos = draw(st.integers(0, len(text)))
            chars = draw(st.text(alphabet=string.printable, min_size=1, max_size=6))
            done.append(f"insert {chars!r} at {pos}")
            text = text[:pos] + chars + text[pos:]
        else:
            pos = draw(st.integers(0, len(text)))
            done.append(f"truncate at {pos}")
            text = text[:pos]
    return name, text, done


THRUSTERS = ("AzPs", "AzSb", "Bt1", "Bt2")


def dp_inputs(k: int) -> dict[str, object]:
    """Representative DP_MAIN inputs of scan ``k``: two DGNSS, two gyros, wind, all four
    thrusters ready, standby for three scans, then auto; the bench heartbeat counts."""
    io = {
        "rPosRef1North": 10.0 + 0.1 * k, "rPosRef1East": -2.0, "iPosRef1Quality": 2,
        "rPosRef2North": 10.2 + 0.1 * k, "rPosRef2East": 2.0, "iPosRef2Quality": 2,
        "rGyro1Heading": 10.0, "xGyro1Valid": True, "rGyro2Heading": 10.5, "xGyro2Valid": True,
        "rWindSpeed": 8.0, "rWindDirRel": 90.0, "xWindValid": True,
        "iModeCmd": 0 if k < 3 else 1, "rSpNorth": 5.0, "rSpEast": -3.0, "rSpHeading": 350.0,
        "udiBenchHeartbeat": k, "rAzPsAngle": 90.0, "rAzSbAngle": 0.0,
        "rBt1Pitch": 0.0, "rBt2Pitch": 0.0,
    }  # fmt: skip
    for t in THRUSTERS:
        io |= {f"r{t}Rpm": 100.0, f"r{t}Power": 1000.0, f"x{t}Ready": True}
        io |= {f"x{t}Running": True, f"x{t}Valid": True}
    return {f"GVL_IO.{name}": value for name, value in io.items()}


@pytest.fixture(scope="module")
def project_copy() -> Iterator[Path]:
    """A private copy of ``plc/st`` that the mutation test rewrites, one file at a time."""
    with tempfile.TemporaryDirectory(prefix="st_fuzz_") as tmp:
        folder = Path(tmp) / "st"
        shutil.copytree(ST_DIR, folder)
        yield folder


def test_unmutated_regulator_runs(project_copy):
    """The baseline: the real regulator compiles and runs its 20 scans."""
    texts = {str(project_copy / n): t for n, t in ORIGINAL.items()}
    project = compile_checked(project_copy, texts)
    assert project is not None
    assert run_checked(project, texts, 20, dp_inputs) == "ran"


@pytest.mark.slow
@fuzz(90)
@given(mutation=mutated_file())
def test_mutated_regulator(project_copy, mutation):
    name, text, done = mutation
    note(f"{name}: {'; '.join(done)}")
    path = project_copy / name
    texts = {str(project_copy / n): t for n, t in ORIGINAL.items()}
    texts[str(path)] = text
    texts[str(STDLIB)] = STDLIB.read_text(encoding="utf-8")
    path.write_text(text, encoding="utf-8")
    try:
        with memory_limit():
            project = compile_checked(project_copy, texts)
            if project is not None:
                event(run_checked(project, texts, 20, dp_inputs))
            else:
                event("compile error")
    finally:
        path.write_text(ORIGINAL[name], encoding="utf-8")


# ---- small generated programs ---------------------------------------------------------------

PRELUDE = """TYPE
    Color : (Red, Green := 5, Blue);
    Pt : STRUCT x : REAL; y : INT; END_STRUCT
END_TYPE
VAR_GLOBAL
    gi : INT;
END_VAR
FUNCTION Twice : REAL
VAR_INPUT x : REAL; END_VAR
Twice := x * 2.0;
END_FUNCTION
FUNCTION_BLOCK FB_Acc
VAR_INPUT x : INT; END_VAR
VAR_OUTPUT sum : DINT; END_VAR
VAR hidden : INT; END_VAR
sum := sum + x;
END_FUNCTION_BLOCK
PROGRAM Main
VAR
    b : BOOL; i : INT; si : SINT; d : DINT; u : UDINT; w : WORD; li : LINT;
    r : REAL; l : LREAL; tm : TIME; s : STRING;
    a : ARRAY[1..5] OF INT; m : ARRAY[0..2, 1..2] OF REAL;
    p : Pt; c : Color; fb : FB_Acc; t : TON; k : INT;
    n0, n1, n2, n3, n4 : INT;
"""
VARIABLES = words("b i si d u w li r l tm s c gi K1 K2 k n0")
MEMBERS = words("p.x p.y fb.sum fb.x fb.hidden t.Q t.ET t.PT p.z GVL.gi Color.Blue Main.i")
TARGETS = words("b i si d u w li r l tm s c p.x p.y gi GVL.gi K1 fb.sum t.IN Red Twice")
TYPES = words("BOOL SINT INT DINT LINT USINT UINT UDINT BYTE WORD DWORD REAL LREAL TIME STRING")
FUNCTIONS = words("""ABS SQRT LN LOG EXP SIN COS TAN ASIN ACOS ATAN EXPT MIN MAX LIMIT SEL MUX TRUNC
MOVE SHL SHR TIME Twice FB_Acc fb Nope""")
BINARY = words("+ - * / MOD ** AND OR XOR & = <> < > <= >=")

edge_ints = st.sampled_from(
    [0, 1, -1, 2, 127, 128, -128, 255, 256, 32767, 32768, -32768, -32769, 65535, 65536,
     2**31 - 1, 2**31, -(2**31), -(2**31) - 1, 2**32 - 1, 2**32, 2**63 - 1, 2**63, 2**64]
)  # fmt: skip


@st.composite
def int_literal(draw) -> str:
    value = draw(st.one_of(edge_ints, st.integers(-1000, 1000)))
    form = draw(st.sampled_from(["dec", "dec", "hex", "bin", "oct", "typed"]))
    if form == "dec" or (value < 0 and form in ("hex", "bin", "oct")):
        return str(value)
    if form == "hex":
        return f"16#{value:X}"
    if form == "bin":
        return f"2#{value:b}"
    if form == "oct":
        return f"8#{value:o}"
    return f"{draw(st.sampled_from(TYPES))}#{value}"


literals = st.one_of(
    int_literal(),
    st.sampled_from(["0.0", "1.5", "-2.5", "1e39", "-1e39", "1e-50", "1.0E308", "3.4E38"]),
    st.floats(allow_nan=False, allow_infinity=False, width=32).map(repr),
    st.sampled_from(["TRUE", "FALSE", "BOOL#1", "BOOL#2", "REAL#1e39", "LREAL#1e300"]),
    st.sampled_from(["T#5s", "T#0ms", "T#1h2m3s4ms", "TIME#-1s", "T#49d", "T#1.5s", "T#5x"]),
    st.sampled_from(["'str'", "''", "'$N'", "'$27'", "'$$'"]),
    st.sampled_from(["Red", "Color#Green", "Color#Nope", "Pt#x", "INT#Red", "Green"]),
)


def expressions(leaves: st.SearchStrategy[str] | None = None) -> st.SearchStrategy[str]:
    """Random ST expressions over the PRELUDE's names (most of them ill-typed)."""
    leaf = (
        leaves
        if leaves is not None
        else st.one_of(
            literals,
            st.sampled_from(VARIABLES),
            st.sampled_from(MEMBERS),
            st.builds("a[{}]".format, st.integers(-1, 7).map(str)),
            st.builds("m[{}, {}]".format, st.integers(-1, 3).map(str), st.integers(0, 3).map(str)),
        )
    )

    def extend(inner: st.SearchStrategy[str]) -> st.SearchStrategy[str]:
        conversion = st.builds(
            "{}_TO_{}".format, st.sampled_from(TYPES), st.sampled_from(TYPES)
        ) | st.sampled_from(["TO_INT", "REAL_TO_NOPE", "INT_TO"])
        return st.one_of(
            st.builds("{} {} {}".format, inner, st.sampled_from(BINARY), inner),
            st.builds("({} {} {})".format, inner, st.sampled_from(BINARY), inner),
            st.builds("{} {}".format, st.sampled_from(["NOT", "-", "+"]), inner),
            st.builds(
                "{}({})".format,
                st.sampled_from(FUNCTIONS) | conversion,
                st.lists(inner, max_size=3).map(", ".join),
            ),
            st.builds("Twice(x := {})".format, inner),
            st.builds("LIMIT(MN := {}, IN := {}, MX := {})".format, inner, inner, inner),
            st.builds("a[{}]".format, inner),
            st.builds("m[{}, {}]".format, inner, inner),
        )

    return st.recursive(leaf, extend, max_leaves=6)


constant_expressions = expressions(
    st.one_of(literals, st.sampled_from(["K1", "K2", "Red", "Color#Blue", "i"]))
)


@st.composite
def statements(draw, depth: int = 0) -> str:
    """A few random statements; loops count with ``n<depth>`` so they end."""
    out = []
    for _ in range(draw(st.integers(1 if depth == 0 else 0, 3))):
        kinds = ["assign", "assign", "call", "jump"]
        if depth < 3:
            kinds += ["if", "case", "for", "while", "repeat"]
        kind = draw(st.sampled_from(kinds))
        e = expressions()
        body = statements(depth + 1)
        if kind == "assign":
            target = draw(st.sampled_from(TARGETS) | st.builds("a[{}]".format, e))
            out.append(f"{target} := {draw(e)};")
        elif kind == "call":
            call = draw(
                st.sampled_from(
                    ["fb(x := {0});", "fb(x := {0}, sum => d);", "fb({0});", "fb(y := {0});",
                     "fb(sum := {0});", "fb(x => i);", "t(IN := {0}, PT := T#1s);",
                     "t(IN := {0}, PT := {0}, Q => b, ET => tm);", "Twice({0});",
                     "FB_Acc(x := {0});", "i({0});", "Main();", "Nope({0});", "p(x := {0});"]
                )
            )  # fmt: skip
            out.append(call.format(draw(e)))
        elif kind == "jump":
            out.append(draw(st.sampled_from(["EXIT;", "CONTINUE;", "RETURN;", ";"])))
        elif kind == "if":
            text = f"IF {draw(e)} THEN {draw(body)}"
            for _ in range(draw(st.integers(0, 2))):
                text += f" ELSIF {draw(e)} THEN {draw(body)}"
            if draw(st.booleans()):
                text += f" ELSE {draw(body)}"
            out.append(text + " END_IF;")
        elif kind == "case":
            label = st.one_of(int_literal(), st.sampled_from(["Red", "Color#Blue", "K1", "i"]))
            text = f"CASE {draw(e)} OF"
            for _ in range(draw(st.integers(0, 3))):
                labels = [draw(label) for _ in range(draw(st.integers(1, 2)))]
                if draw(st.booleans()):
                    labels[0] += f"..{draw(label)}"
                text += f" {', '.join(labels)}: {draw(body)}"
            if draw(st.booleans()):
                text += f" ELSE {draw(body)}"
            out.append(text + " END_CASE;")
        elif kind == "for":
            bound = st.one_of(st.integers(-3, 6).map(str), e)
            step = f" BY {draw(bound)}" if draw(st.booleans()) else ""
            out.append(f"FOR k := {draw(bound)} TO {draw(bound)}{step} DO {draw(body)} END_FOR;")
        elif kind == "while":
            n = f"n{depth}"
            out.append(
                f"{n} := 0; WHILE {n} < 3 AND ({draw(e)}) DO {n} := {n} + 1; {draw(body)} "
                "END_WHILE;"
            )
        else:
            n = f"n{depth}"
            out.append(f"{n} := 0; REPEAT {n} := {n} + 1; {draw(body)} UNTIL {n} >= 2 END_REPEAT;")
    separator = "\n" if depth == 0 else " "
    return separator.join(out)


@st.composite
def programs(draw) -> str:
    """The PRELUDE with generated declarations, constants and a generated body."""
    decls = []
    for j in range(draw(st.integers(0, 2))):
        typ = draw(st.sampled_from([*TYPES, "Pt", "Color", "TON", "FB_Acc", "Nope"]))
        if draw(st.booleans()):
            lo, hi = draw(constant_expressions), draw(constant_expressions)
            typ = f"ARRAY[{lo}..{hi}] OF {typ}"
        init = f" := {draw(constant_expressions)}" if draw(st.booleans()) else ""
        decls.append(f"    x{j} : {typ}{init};")
    k1, k2 = draw(constant_expressions), draw(constant_expressions)
    k_type = draw(st.sampled_from(["INT", "DINT", "REAL", "BOOL", "TIME", "UINT"]))
    return (
        PRELUDE
        + "\n".join(decls)
        + f"\nEND_VAR\nVAR CONSTANT\n    K1 : {k_type} := {k1};\n    K2 : INT := {k2};\n"
        + "END_VAR\n"
        + draw(statements())
        + "\nEND_PROGRAM\n"
    )


def check_text(src: str, scans: int = 3) -> str:
    """Compile ``src`` (one text) and run it, checking the rule; returns the outcome."""
    texts = {"<string>": src}
    with memory_limit():
        project = compile_checked(src, texts)
        return "error" if project is None else run_checked(project, texts, scans)


@pytest.mark.slow
@fuzz(150)
@given(src=programs())
def test_generated_program(src):
    note(src)
    event(check_text(src))


def test_prelude_compiles():
    """The generated programs' declarations are valid on their own."""
    src = PRELUDE + "END_VAR\nVAR CONSTANT K1 : INT := 1; K2 : INT := 2; END_VAR\ni := K1;\n"
    assert check_text(src + "END_PROGRAM\n") == "ran"


# ---- well-typed generated programs ---------------------------------------------------------

LEAVES = {
    "int": words("i si d u w li k gi K2 fb.sum p.y c a[1] a[5] a[k] a[k+1] 0 1 2 -3 7 100")
    + words("32767 -32768 2147483647 16#FF 2#101 INT#5 DINT#-7 UINT#65535 Blue Color#Red"),
    "real": words("r l p.x m[0,1] m[2,2] 0.0 1.5 -2.5 0.1 1e39 -1e39 1.0e-45 3.4e38 1e-30")
    + words("REAL#1.5 LREAL#1e300 Twice(r)"),
    "bool": words("b t.Q TRUE FALSE BOOL#1"),
    "time": words("tm t.ET t.PT T#5s T#0ms T#1h2m TIME#-1s T#49d17h T#100ms"),
    "string": words("s 'abc' '$N' ''"),
}
FORMS = {
    "int": words("""({int}+{int}) ({int}-{int}) ({int}*{int}) ({int}/{int}) ({int}~MOD~{int})
        -{int} ABS({int}) MIN({int},{int}) MAX({int},{int}) LIMIT({int},{int},{int})
        SEL({bool},{int},{int}) MUX({int},{int},{int}) REAL_TO_DINT({real}) TRUNC({real})
        TIME_TO_DINT({time}) BOOL_TO_INT({bool}) SHL({int},{int}) SHR({int},{int}) a[{int}]
        DINT_TO_INT({int}) LINT_TO_UDINT({int}) ({int}~AND~{int}) ({int}~XOR~{int})
        NOT~{int} REAL_TO_INT({real}) LREAL_TO_LINT({real}) {int}"""),
    "real": words("""({real}+{real}) ({real}-{real}) ({real}*{real}) ({real}/{real})
        ({real}**{real}) EXPT({real},{int}) SQRT({real}) LN({real}) LOG({real}) EXP({real})
        SIN({real}) COS({real}) TAN({real}) ASIN({real}) ACOS({real}) ATAN({real})
        ABS({real}) MIN({real},{real}) MAX({real},{int}) LIMIT({real},{real},{real})
        INT_TO_REAL({int}) DINT_TO_LREAL({int}) LREAL_TO_REAL({real}) REAL_TO_LREAL({real})
        Twice({real}) Twice(x:={real}) m[{int},{int}] -{real} {int} SEL({bool},{real},{real})"""),
    "bool": words("""({int}<{int}) ({real}>={real}) ({time}={time}) ({int}<>{int})
        ({bool}~AND~{bool}) ({bool}~OR~{bool}) ({bool}~XOR~{bool}) NOT~{bool}
        ({real}={real}) ({bool}&{bool}) INT_TO_BOOL({int}) ({time}<{time})"""),
    "time": words("""({time}+{time}) ({time}-{time}) ({time}*{int}) ({time}/{int})
        DINT_TO_TIME({int}) MAX({time},{time}) LIMIT(T#0s,{time},T#1h) REAL_TO_TIME({real})"""),
    "string": words("s 'x'"),
}
TYPED_TARGETS = {
    "int": words("li li li d i a[{int}] p.y u w si a[k] a[k-1]"),
    "real": words("l l l r p.x m[{int},{int}] m[k,1]"),
    "bool": words("b"),
    "time": words("tm"),
    "string": words("s"),
}
KINDS = tuple(LEAVES)
_FIELD = re.compile(r"\{(\w+)\}")


@st.composite
def typed_expression(draw, kind: str, depth: int = 0) -> str:
    """An expression of ``kind`` (int, real, bool, time, string), now and then another."""
    if draw(st.integers(0, 59)) == 0:
        kind = draw(st.sampled_from(KINDS))
    if depth >= 3 or draw(st.integers(0, 2)) == 0:
        return draw(st.sampled_from(LEAVES[kind]))
    form = draw(st.sampled_from(FORMS[kind])).replace("~", " ")
    return _FIELD.sub(lambda m: draw(typed_expression(m.group(1), depth + 1)), form)


@st.composite
def typed_statements(draw, depth: int = 0) -> str:
    """Statements mostly right by type; loops count with ``n<depth>`` so they end."""
    out = []

    def expr(kind: str) -> str:
        return draw(typed_expression(kind))

    def body() -> str:
        return draw(typed_statements(depth + 1))

    for _ in range(draw(st.integers(1 if depth == 0 else 0, 3))):
        kinds = ["assign"] * 4 + ["call"]
        kinds += ["if", "case", "for", "for", "while", "repeat"] if depth < 3 else ["jump"]
        kind = draw(st.sampled_from(kinds))
        if kind == "assign":
            typ = draw(st.sampled_from(KINDS))
            target = draw(st.sampled_from(TYPED_TARGETS[typ]))
            target = _FIELD.sub(lambda m: expr(m.group(1)), target)
            out.append(f"{target} := {expr(typ)};")
        elif kind == "call":
            out.append(
                draw(
                    st.sampled_from(
                        [f"fb(x := {expr('int')}, sum => d);", f"fb(x := {expr('int')});",
                         f"t(IN := {expr('bool')}, PT := {expr('time')}, Q => b);"]
                    )
                )
            )  # fmt: skip
        elif kind == "jump":
            out.append(draw(st.sampled_from(["EXIT;", "CONTINUE;", "RETURN;"])))
        elif kind == "if":
            text = f"IF {expr('bool')} THEN {body()}"
            if draw(st.booleans()):
                text += f" ELSIF {expr('bool')} THEN {body()}"
            if draw(st.booleans()):
                text += f" ELSE {body()}"
            out.append(text + " END_IF;")
        elif kind == "case":
            labels = st.lists(st.integers(-3, 8), min_size=1, max_size=3, unique=True)
            text = f"CASE {expr('int')} OF"
            for values in draw(st.lists(labels, max_size=3)):
                text += f" {', '.join(map(str, values))}: {body()}"
            if draw(st.booleans()):
                text += f" ELSE {body()}"
            out.append(text + " END_CASE;")
        elif kind == "for":
            lo, hi = draw(st.integers(-2, 7)), draw(st.integers(-2, 7))
            step = draw(st.sampled_from(["", "", " BY 2", " BY -1", " BY i", " BY K2"]))
            top = draw(st.sampled_from([str(hi), str(hi), "i", "a[2]", "K2", "32767"]))
            out.append(f"FOR k := {lo} TO {top}{step} DO {body()} END_FOR;")
        elif kind == "while":
            n = f"n{depth}"
            out.append(
                f"{n} := 0; WHILE {n} < 3 AND {expr('bool')} DO {n} := {n} + 1; {body()} END_WHILE;"
            )
        else:
            n = f"n{depth}"
            out.append(f"{n} := 0; REPEAT {n} := {n} + 1; {body()} UNTIL {n} >= 2 END_REPEAT;")
    return ("\n" if depth == 0 else " ").join(out)


@fuzz(200)
@given(body=typed_statements())
def test_typed_program(body):
    src = PRELUDE + "END_VAR\nVAR CONSTANT K1 : INT := 1; K2 : INT := 2; END_VAR\n"
    src += body + "\nEND_PROGRAM\n"
    note(src)
    event(check_text(src, scans=5))


def outcome_trace(project, scans: int) -> list[tuple]:
    """Every variable after each of ``scans`` scans, the counts, and how the run ended."""
    trace: list[tuple] = []
    for name in project.programs:
        prog = project.instance(name, cycle_ms=50)
        paths = list(prog.variables())
        try:
            for _ in range(scans):
                prog.scan()
                values = tuple(_bits(prog[p]) for p in paths)
                trace.append((name, prog.last_scan_counts, values))
        except StError as err:
            trace.append((name, type(err).__name__, err.file, err.line, err.column, err.message))
    return trace


def _bits(value: object) -> object:
    """A value compared bit for bit (a float by its bytes, every NaN alike)."""
    if isinstance(value, float):
        return "nan" if value != value else struct.pack("<d", value)
    return (type(value).__name__, value)


@pytest.mark.slow
@fuzz(200)
@given(body=typed_statements())
def test_typed_program_on_both_backends(body):
    """A well-typed program the compiled backend takes runs on it bit for bit as on the
    Python backend: every variable after every scan, the operation counts, the faults."""
    src = PRELUDE + "END_VAR\nVAR CONSTANT K1 : INT := 1; K2 : INT := 2; END_VAR\n"
    src += body + "\nEND_PROGRAM\n"
    note(src)
    try:
        slow = compile_st(src, backend="python")
    except StError:
        event("compile error")
        return
    fast = compile_st(src, backend="compiled")
    if fast.backend != "compiled":
        event(f"the Python backend only: {re.sub(r'^.*?:[0-9]+:[0-9]+: ', '', fast.fallback)}")
        return
    event("compared")
    assert outcome_trace(fast, 5) == outcome_trace(slow, 5)


# ---- deep nesting ---------------------------------------------------------------------------

NESTING = {
    "parentheses": ("r := {};", "({})", "r"),
    "real sum": ("r := {};", "r + {}", "r"),
    "int sum": ("i := {};", "{} + i", "i"),
    "left int sum": ("i := {};", "({}) - i", "i"),
    "negation": ("r := {};", "-{}", "r"),
    "not": ("b := {};", "NOT {}", "b"),
    "index": ("i := {};", "a[{}]", "1"),
    "call": ("r := {};", "ABS({})", "r"),
    "function": ("r := {};", "Twice({})", "r"),
    "if": ("{}", "IF b THEN {} END_IF;", "i := 1;"),
    "if else": ("{}", "IF b THEN i := 2; ELSE {} END_IF;", "i := 1;"),
    "case": ("{}", "CASE i OF 1: {} END_CASE;", "i := 1;"),
    "for": ("{}", "FOR k := 1 TO 2 DO {} END_FOR;", "i := i + 1;"),
    "while": ("{}", "WHILE b DO {} END_WHILE;", "b := FALSE;"),
    "repeat": ("{}", "REPEAT {} UNTIL TRUE END_REPEAT;", "i := 1;"),
}


@fuzz(40)
@given(kind=st.sampled_from(sorted(NESTING)), depth=st.integers(1, 400))
def test_deep_nesting(kind, depth):
    statement, wrap, inner = NESTING[kind]
    for _ in range(depth):
        inner = wrap.format(inner)
    src = PRELUDE + "END_VAR\n" + statement.format(inner) + "\nEND_PROGRAM\n"
    event(f"{kind}: {check_text(src, scans=1)}")
