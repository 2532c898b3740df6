"""ST that every IEC compiler reads the same (issue 16, part 2).

The emulator types an untyped real literal as its dialect says (``codesys``: LREAL in a
calculation; ``iec``: the other operand's type); the shipped ST has no such literal, so the
two dialects give the same bits on it. The compiler refuses names of standard functions and
function blocks, and ``hil-bench plc check`` lists the constructs dialects read differently.
"""

from __future__ import annotations

import importlib.util
import struct
from pathlib import Path

import numpy as np
import pytest
from clirun import hil_bench
from rich.console import Console

from dpkit.yamlfile import ParameterError, Section, load_yaml
from hil_bench.cli import build_parser
from plc.softplc import compile_st
from plc.softplc.cli import config_from_args
from plc.softplc.errors import StError, StNameError
from plc.softplc.tagged import TaggedProgram
from plc.softplc.task import read_task_config
from plc.tags import load_tags

ROOT = Path(__file__).resolve().parents[2]
ST_DIR = ROOT / "plc" / "st"
F32 = np.float32


def _run(body: str, decls: str, dialect: str, out: str = "r") -> float:
    src = f"PROGRAM P\nVAR {decls} END_VAR\n{body}\nEND_PROGRAM\n"
    prog = compile_st(src, dialect).instance("P")
    prog.scan()
    return prog[out]


def test_the_dialects_differ_on_an_untyped_literal_times_a_real():
    """``rDeg * 0.0174532925199433``: CODESYS multiplies in LREAL and rounds once; IEC
    rounds the literal to REAL first and multiplies in REAL."""
    deg = 57.0
    codesys = float(F32(float(F32(deg)) * 0.0174532925199433))
    iec = float(F32(F32(deg) * F32(0.0174532925199433)))
    assert codesys != iec  # the two readings of this line really differ
    decls = "rDeg : REAL := 57.0; r : REAL;"
    assert _run("r := rDeg * 0.0174532925199433;", decls, "codesys") == codesys
    assert _run("r := rDeg * 0.0174532925199433;", decls, "iec") == iec
    # a typed literal is REAL in both
    for dialect in ("codesys", "iec"):
        assert _run("r := rDeg * REAL#0.0174532925199433;", decls, dialect) == iec


def test_under_codesys_the_rest_of_the_chain_follows_in_lreal():
    """``0.5 * rRho * rV * rV / 1000.0``: every step in double under codesys, rounded at
    the store; every step rounded to REAL under iec."""
    rho, v = float(F32(1.224)), float(F32(1.3))
    codesys = float(F32(0.5 * rho * v * v / 1000.0))
    step = F32(F32(F32(F32(0.5) * F32(rho)) * F32(v)) * F32(v))
    iec = float(F32(step / F32(1000.0)))
    decls = "rRho : REAL := 1.224; rV : REAL := 1.3; r : REAL;"
    body = "r := 0.5 * rRho * rV * rV / 1000.0;"
    assert _run(body, decls, "codesys") == codesys
    assert _run(body, decls, "iec") == iec
    assert codesys != iec


def test_a_comparison_with_an_untyped_literal_is_in_lreal_under_codesys():
    """REAL 0.1 (0.100000001...) is above the LREAL literal 0.1 but equal to REAL#0.1."""
    decls = "r : REAL := 0.1; x : BOOL;"
    assert _run("x := r > 0.1;", decls, "codesys", "x") is True
    assert _run("x := r > 0.1;", decls, "iec", "x") is False
    assert _run("x := r > REAL#0.1;", decls, "codesys", "x") is False


def test_an_unknown_dialect_is_refused():
    with pytest.raises(StError, match=r"unknown dialect 'matiec'.*codesys, iec"):
        compile_st("PROGRAM P VAR r : REAL; END_VAR r := 1.0; END_PROGRAM", "matiec")


def test_the_dialects_agree_bit_for_bit_on_the_shipped_st():
    """Every output of every scan of the equivalence walk, compared as bits."""
    tags = load_tags()
    progs = [
        TaggedProgram(compile_st(ST_DIR, d).instance("DP_MAIN", cycle_ms=50), tags)
        for d in ("codesys", "iec")
    ]
    scans = 0
    for _, inputs in equivalence_walk():
        a, b = (p.step(inputs) for p in progs)
        assert {k: _bits(v) for k, v in a.items()} == {k: _bits(v) for k, v in b.items()}
        scans += 1
    assert scans == 10_000


def equivalence_walk():
    """The scripted inputs of ``test_equivalence.py`` (loaded by path: tests are not a package)."""
    spec = importlib.util.spec_from_file_location(
        "equivalence", Path(__file__).with_name("test_equivalence.py")
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.input_walk()


def _bits(v: object) -> object:
    return struct.pack("<d", v) if isinstance(v, float) else v


@pytest.mark.parametrize(
    ("decl", "name", "standard"),
    [
        ("rS : REAL;", "rS", "function block RS"),
        ("Limit : REAL;", "Limit", "function LIMIT"),
        ("ton : BOOL;", "ton", "function block TON"),
        ("int_to_real : REAL;", "int_to_real", "function INT_TO_REAL"),
    ],
)
def test_a_declaration_named_after_a_standard_function_or_fb_is_refused(
    tmp_path, decl, name, standard
):
    path = tmp_path / "P.st"
    path.write_text(
        f"PROGRAM P\nVAR\n    x : INT;\n    {decl}\nEND_VAR\n    x := 1;\nEND_PROGRAM\n"
    )
    with pytest.raises(StNameError) as err:
        compile_st(path)
    assert str(err.value).startswith(f"{path}:4:5: '{name}' is the standard {standard}")


def test_a_pou_or_type_named_after_a_standard_one_is_refused():
    with pytest.raises(StNameError, match="'Sel' is the standard function SEL"):
        compile_st("FUNCTION Sel : INT VAR_INPUT a : INT; END_VAR Sel := a; END_FUNCTION")
    with pytest.raises(StNameError, match="'Ctu' is the standard function block CTU"):
        compile_st("TYPE Ctu : (A, B); END_TYPE PROGRAM P VAR x : INT; END_VAR x := 1; END_PROGRAM")


def test_the_shipped_st_passes_the_check_with_no_warning():
    result = hil_bench("plc", "check", "plc/st")
    assert result.returncode == 0, result.stdout + result.stderr
    assert result.stdout.strip().splitlines() == ["plc/st: 0 warning(s)"]


CHECKED = """\
TYPE T_Pair : ARRAY[1..2] OF REAL; END_TYPE
FUNCTION FC_F : REAL
VAR_INPUT
    rX : REAL;
    arIn : ARRAY[1..2] OF REAL;
    arOk : T_Pair;
END_VAR
    FC_F := rX * G.rK + arIn[1] + arOk[1];
END_FUNCTION
FUNCTION_BLOCK FB_B
VAR_OUTPUT
    arOut : ARRAY[1..3] OF REAL;
END_VAR
VAR
    afbT : ARRAY[1..2] OF TON;
    r : REAL := 1.0;
END_VAR
    arOut[1] := r * 0.5 + REAL#0.25;
    arOut[2] := MAX(-1.0, r);
    IF r > 1.0E-6 THEN
        arOut[3] := 2.0;
    END_IF;
END_FUNCTION_BLOCK
"""


def test_the_check_lists_each_construct_with_file_and_line(tmp_path):
    (tmp_path / "G.st").write_text("VAR_GLOBAL\n    rK : REAL := 2.0;\nEND_VAR\n")
    (tmp_path / "M.st").write_text(CHECKED)
    result = hil_bench("plc", "check", str(tmp_path))
    assert result.returncode == 1, result.stdout + result.stderr
    lines = result.stdout.strip().splitlines()
    m = f"{tmp_path / 'M.st'}"
    assert lines == [
        f"{m}:5:5: warning: VAR_INPUT 'arIn' of FC_F has an unnamed array type:"
        " declare it with TYPE ... END_TYPE",
        f"{m}:8:18: warning: FUNCTION FC_F uses the global 'G': pass it as an input",
        f"{m}:12:5: warning: VAR_OUTPUT 'arOut' of FB_B has an unnamed array type:"
        " declare it with TYPE ... END_TYPE",
        f"{m}:15:5: warning: 'afbT' is an array of TON instances: declare one instance each",
        f"{m}:18:21: warning: untyped real literal 0.5 in a REAL expression (operator *):"
        " write REAL#0.5 or a named REAL constant",
        f"{m}:19:22: warning: untyped real literal 1.0 in a REAL expression (MAX):"
        " write REAL#1.0 or a named REAL constant",
        f"{m}:20:12: warning: untyped real literal 1e-06 in a REAL expression (operator >):"
        " write REAL#1e-06 or a named REAL constant",
        f"{tmp_path}: 7 warning(s)",
    ]


def test_the_check_of_a_missing_folder_is_one_error_line():
    result = hil_bench("plc", "check", "no/such/folder")
    assert result.returncode == 2
    assert result.stderr.strip() == "error: no such ST file or folder 'no/such/folder'"
    assert "Traceback" not in result.stderr


def test_the_dialect_is_a_plc_setting(tmp_path):
    """``plc: {dialect: ...}``: codesys by default (the AC500's), iec on request, anything
    else refused naming the key."""
    path = tmp_path / "plc.yaml"
    for text, want in (("cycle_ms: 50\n", "codesys"), ("dialect: iec\n", "iec")):
        path.write_text(text)
        assert read_task_config(Section(load_yaml(path), str(path))).dialect == want
    path.write_text("cycle_ms: 50\ndialect: matiec\n")
    with pytest.raises(ParameterError, match="dialect"):
        read_task_config(Section(load_yaml(path), str(path)))


def test_hil_bench_plc_dialect_sets_the_task_dialect():
    for argv, want in ((["plc"], "codesys"), (["plc", "--dialect", "iec"], "iec")):
        args = build_parser().parse_args([*argv, "--modbus", "off", "--opcua", "off"])
        assert config_from_args(args, Console(quiet=True)).task.dialect == want
