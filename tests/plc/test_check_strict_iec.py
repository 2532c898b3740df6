"""``hil-bench plc check --dialect iec`` names what a strict IEC compiler refuses (issue 20).

MATIEC rejects four constructs that CODESYS (the AC500's compiler) accepts: an enumeration
with values and a base type; an enumeration value qualified ``E.V``, an ordering comparison
of enumerations and an enumeration converted to or from an integer; an argument of a named
array type given a variable of an unnamed array type (MATIEC types are nominal); and a
global used without ``VAR_EXTERNAL``. The snippets' line and column numbers are known by
construction (the numbered comments), and the shipped ST's lines are read back.
"""

from __future__ import annotations

import re
from pathlib import Path

from clirun import hil_bench

ROOT = Path(__file__).resolve().parents[2]

GLOBALS = """\
VAR_GLOBAL
    rK : REAL := REAL#2.0;
    arAnon : ARRAY[1..4] OF REAL;
END_VAR
"""

MODULE = """\
TYPE E_Mode : (IDLE := 0, RUN := 1) INT; END_TYPE
TYPE E_Plain : (OFF, ON); END_TYPE
TYPE T_Tab : ARRAY[1..4] OF REAL; END_TYPE
FUNCTION FC_Sum : REAL
VAR_IN_OUT
    arT : T_Tab;
END_VAR
    FC_Sum := arT[1] + arT[4];
END_FUNCTION
FUNCTION_BLOCK FB_Use
VAR_INPUT
    eIn : E_Mode;
END_VAR
VAR
    eM : E_Mode := E_Mode.RUN;
    eP : E_Plain := E_Plain#ON;
    iM : INT;
    arOk : T_Tab;
    x : BOOL;
    r : REAL;
END_VAR
    x := eIn > eM;
    iM := eM;
    iM := TO_INT(eIn);
    x := iM = E_Mode.IDLE;
    r := FC_Sum(arT := G.arAnon) + FC_Sum(arOk);
    r := G.rK + rK;
    r := G.rK;
    eM := E_Mode#IDLE;
    eP := E_Plain#OFF;
END_FUNCTION_BLOCK
"""
# lines:  1 E_Mode valued and typed; 15 E_Mode.RUN; 22 eIn > eM; 23 enum into INT;
#         24 TO_INT of an enum; 25 INT = enum and E_Mode.IDLE; 26 T_Tab given G.arAnon,
#         the first use of G.arAnon; 27 the first use of G.rK (rK there and line 28 again
#         are the same global in the same POU)

STRICT = "strict IEC (MATIEC)"


def _project(tmp_path: Path) -> Path:
    (tmp_path / "G.st").write_text(GLOBALS)
    (tmp_path / "M.st").write_text(MODULE)
    return tmp_path


def test_the_iec_dialect_names_each_construct_at_its_file_and_line(tmp_path):
    result = hil_bench("plc", "check", "--dialect", "iec", str(_project(tmp_path)))
    assert result.returncode == 1, result.stdout + result.stderr
    m = tmp_path / "M.st"
    assert result.stdout.strip().splitlines() == [
        f"{m}:1:6: warning: enumeration E_Mode gives values and the base type INT (CODESYS):"
        f" {STRICT} takes only (IDLE, RUN)",
        f"{m}:15:20: warning: qualified enumeration value E_Mode.RUN: {STRICT} writes E_Mode#RUN",
        f"{m}:22:14: warning: ordering comparison (operator >) of the enumeration E_Mode:"
        f" {STRICT} compares enumerations only with = and <>",
        f"{m}:23:11: warning: the assignment mixes the enumeration E_Mode and INT:"
        f" {STRICT} converts no enumeration",
        f"{m}:24:11: warning: TO_INT of the enumeration E_Mode: {STRICT} converts no enumeration",
        f"{m}:25:13: warning: operator = mixes the enumeration E_Mode and INT:"
        f" {STRICT} converts no enumeration",
        f"{m}:25:15: warning: qualified enumeration value E_Mode.IDLE: {STRICT} writes E_Mode#IDLE",
        f"{m}:26:24: warning: argument 'arT' of FC_Sum is of type T_Tab, given G.arAnon of an"
        f" unnamed array type: {STRICT} types are nominal (CODESYS compares shapes):"
        " declare both with one TYPE",
        f"{m}:26:24: warning: FUNCTION_BLOCK FB_Use uses the global G.arAnon without"
        " VAR_EXTERNAL: strict IEC needs it declared VAR_EXTERNAL in the POU",
        f"{m}:27:10: warning: FUNCTION_BLOCK FB_Use uses the global G.rK without"
        " VAR_EXTERNAL: strict IEC needs it declared VAR_EXTERNAL in the POU",
        f"{tmp_path}: 10 warning(s)",
    ]


def test_the_codesys_dialect_accepts_them_as_the_ac500_does(tmp_path):
    for dialect in ("codesys", None):
        option = ["--dialect", dialect] if dialect else []
        result = hil_bench("plc", "check", *option, str(_project(tmp_path)))
        assert result.returncode == 0, result.stdout + result.stderr
        assert result.stdout.strip().splitlines() == [f"{tmp_path}: 0 warning(s)"]


def test_the_plc_dialect_option_before_check_is_the_check_dialect(tmp_path):
    result = hil_bench("plc", "--dialect", "iec", "check", str(_project(tmp_path)))
    assert result.returncode == 1
    assert result.stdout.strip().splitlines()[-1] == f"{tmp_path}: 10 warning(s)"


PAIRS = """\
PROGRAM P_A
VAR
    r : REAL;
END_VAR
    r := rK;
    r := rK + G.rK;
    fbB();
END_PROGRAM
FUNCTION_BLOCK FB_B
VAR
    rK : REAL;
    r : REAL;
END_VAR
    r := rK;
    r := G.rK;
END_FUNCTION_BLOCK
"""
# P_A uses the global rK first at 5:10; FB_B's rK (line 14) is its own variable, G.rK at
# 15:10 is the global


def test_a_global_is_named_once_per_pou_at_its_first_use(tmp_path):
    (tmp_path / "G.st").write_text(GLOBALS)
    (tmp_path / "P.st").write_text(PAIRS)
    result = hil_bench("plc", "check", "--dialect", "iec", str(tmp_path))
    where = [line.split(": warning: ")[0] for line in result.stdout.splitlines()[:-1]]
    p = tmp_path / "P.st"
    assert where == [f"{p}:5:10", f"{p}:15:10"], result.stdout + result.stderr
    assert "PROGRAM P_A uses the global G.rK" in result.stdout
    assert "FUNCTION_BLOCK FB_B uses the global G.rK" in result.stdout


KINDS = {
    "enumeration with values and a base type": (
        r"enumeration (\w+) gives values",
        lambda m, text: re.search(rf"TYPE {m[1]} : \(", text),
    ),
    "qualified enumeration value": (
        r"qualified enumeration value (\w+\.\w+):",
        lambda m, text: m[1] in text,
    ),
    "ordering comparison of an enumeration": (
        r"ordering comparison \(operator ([<>]=?)\)",
        lambda m, text: f" {m[1]} " in text,
    ),
    "enumeration converted to or from an integer": (
        r"(the assignment|operator <?>?=?) mixes the enumeration",
        lambda m, text: (":=" if m[1] == "the assignment" else m[1].split()[1]) in text,
    ),
    "named array type given an unnamed one": (
        r"given (\w+\.\w+) of an unnamed array type",
        lambda m, text: m[1] in text,
    ),
    "global without VAR_EXTERNAL": (
        r"uses the global (\w+\.\w+) without VAR_EXTERNAL",
        lambda m, text: m[1] in text or m[1].split(".")[1] in text,
    ),
}


def test_the_shipped_st_keeps_each_kind_and_each_is_found_at_its_line():
    """The AC500 is the target, so ``plc/st`` keeps these; each kind is reported, and the
    line it names holds the construct."""
    result = hil_bench("plc", "check", "--dialect", "iec", "plc/st")
    assert result.returncode == 1, result.stdout + result.stderr
    lines = result.stdout.strip().splitlines()
    for kind, (pattern, holds) in KINDS.items():
        located = []
        for line in lines:
            found = re.search(pattern, line)
            if found:
                file, number = re.match(r"(plc/st/\w+\.st):(\d+):\d+: warning: ", line).groups()
                text = (ROOT / file).read_text().splitlines()[int(number) - 1]
                located.append(bool(holds(found, text)))
        assert located, f"no {kind} reported"
        assert all(located), f"{kind}: a reported line does not hold it"


def test_the_shipped_st_has_the_enum_qualifiers_where_grep_finds_them():
    """Every ``E_DpMode.`` or ``E_FalConfig.`` in ``plc/st`` (outside comments) is reported,
    and nothing else as a qualifier."""
    result = hil_bench("plc", "check", "--dialect", "iec", "plc/st")
    reported = {
        line.split(":")[0] + ":" + line.split(":")[1]
        for line in result.stdout.splitlines()
        if "qualified enumeration value" in line
    }
    expected = set()
    for path in sorted((ROOT / "plc" / "st").glob("*.st")):
        for number, text in enumerate(path.read_text().splitlines(), 1):
            code = re.sub(r"\(\*.*?\*\)", "", text)
            if re.search(r"\bE_(DpMode|FalConfig)\.", code):
                expected.add(f"plc/st/{path.name}:{number}")
    assert expected and reported == expected
