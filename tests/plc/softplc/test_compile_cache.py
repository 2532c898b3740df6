"""The compile cache: a second compile of the same files neither parses nor generates, and
the cached project behaves as a fresh compile (outputs, state, error places, op counts)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from plc.softplc import StError, StRuntimeError, compile_cache, compile_st
from plc.softplc import project as project_module
from plc.softplc.compile_cache import ENV_DIR
from plc.softplc.compile_check import check_compiles

SRC = """PROGRAM Main
VAR
  x : REAL;
  n : INT;
  acc : ARRAY[1..4] OF REAL;
  tmr : TON;
  d : INT := 1;
END_VAR
x := x * REAL#1.0001 + REAL#0.1;
n := n + 7;
acc[(n MOD 4) + 1] := acc[(n MOD 4) + 1] + x;
tmr(IN := TRUE, PT := T#120MS);
n := n / d;
END_PROGRAM
"""


@pytest.fixture
def st_file(tmp_path, monkeypatch) -> Path:
    monkeypatch.setenv(ENV_DIR, str(tmp_path / "cache"))
    path = tmp_path / "Main.st"
    path.write_text(SRC)
    return path


def _parses(monkeypatch) -> list[str]:
    """Records every user source the compiler parses (the standard library is parsed once
    per process, whichever compile comes first)."""
    seen: list[str] = []
    real = project_module.parse_source

    def spy(src):
        seen.append(src.name)
        return real(src)

    monkeypatch.setattr(project_module, "parse_source", spy)
    return seen


def _trace(project, scans: int) -> list[tuple]:
    prog = project.instance("Main", cycle_ms=10)
    rows = []
    for _ in range(scans):
        prog.scan()
        rows.append((prog["x"], prog["n"], *(prog[f"acc[{i}]"] for i in range(1, 5)),
                     prog["tmr.Q"], prog["tmr.ET"], tuple(prog.last_scan_ops.items())))  # fmt: skip
    return rows


def _generates(monkeypatch) -> list[str]:
    """Records every generation of a compiled backend's module."""
    made: list[str] = []
    real = project_module.generate

    def spy(compiled, folder, name):
        made.append(name)
        return real(compiled, folder, name)

    monkeypatch.setattr(project_module, "generate", spy)
    return made


@pytest.mark.parametrize("backend", ["python", "compiled"])
def test_second_compile_is_loaded_not_parsed(st_file, monkeypatch, backend):
    seen, made = _parses(monkeypatch), _generates(monkeypatch)
    fresh = compile_st(st_file, backend=backend)
    assert seen == [str(st_file)]
    cached = compile_st(st_file, backend=backend)
    assert seen == [str(st_file)]  # nothing parsed the second time
    assert len(made) == (backend == "compiled")  # nor generated
    assert cached.backend == fresh.backend == backend
    assert cached.python_source == fresh.python_source
    assert cached.variables("Main") == fresh.variables("Main")
    trace = _trace(cached, 40)
    assert trace == _trace(fresh, 40)
    assert [row[1] for row in trace] == [7 * k for k in range(1, 41)]


def test_a_compiled_entry_holds_the_declarations_not_the_statements(st_file, monkeypatch):
    """The compiled backend's entry leaves its POUs' statements out, not those of the
    compile that wrote it; its module, made again from the Python backend's entry (which
    keeps them) once its own entry is gone, runs as the first did."""
    fresh = compile_st(st_file)
    assert all(pou.node.body for pou in fresh.model.pous.values())
    cached = compile_st(st_file)
    assert cached.backend == "compiled"
    assert not any(pou.node.body for pou in cached.model.pous.values())
    trace = _trace(fresh, 40)
    assert _trace(cached, 40) == trace
    for module in (st_file.parent / "cache").glob("*.py"):
        for suffix in (".pickle", ".py", ".so"):
            module.with_suffix(suffix).unlink(missing_ok=True)
    seen, made = _parses(monkeypatch), _generates(monkeypatch)
    again = compile_st(st_file)
    assert (seen, len(made), again.backend) == ([], 1, "compiled")
    assert _trace(again, 40) == trace


def test_a_check_of_st_compiled_before_loads_nothing(st_file, monkeypatch):
    """``check_compiles`` answers from the entry of the compile that succeeded, without
    loading it; ST edited to an error is compiled, and the error names its place."""
    compile_st(st_file, backend="python")
    loaded: list[str] = []
    monkeypatch.setattr(compile_cache, "load", lambda key: loaded.append(key))
    seen = _parses(monkeypatch)
    check_compiles(st_file)
    assert (seen, loaded) == ([], [])
    st_file.write_text(SRC.replace("n := n / d;", "n := m;"))
    with pytest.raises(StError) as info:
        check_compiles(st_file)
    assert (info.value.file, info.value.line, seen) == (str(st_file), 13, [str(st_file)])
    assert "unknown variable 'm'" in info.value.message


def test_changed_source_is_compiled_again(st_file, monkeypatch):
    seen = _parses(monkeypatch)
    compile_st(st_file)
    st_file.write_text(SRC.replace("n + 7", "n + 5"))
    project = compile_st(st_file)
    assert seen == [str(st_file), str(st_file)]
    prog = project.instance("Main")
    prog.scan()
    assert prog["n"] == 5


def test_corrupt_entry_is_compiled_again(st_file, monkeypatch):
    compile_st(st_file, backend="python")
    entries = list((st_file.parent / "cache").rglob("*.pickle"))
    assert len(entries) == 2  # the project's, and its one file's parse
    for entry in entries:
        entry.write_bytes(b"\x80\x05truncated")
    seen = _parses(monkeypatch)
    project = compile_st(st_file, backend="python")
    assert seen == [str(st_file)]
    assert project.instance("Main") is not None
    seen.clear()
    compile_st(st_file, backend="python")  # rewritten by the recompile
    assert seen == []


def test_an_edit_to_one_file_parses_only_that_file(tmp_path, monkeypatch):
    monkeypatch.setenv(ENV_DIR, str(tmp_path / "cache"))
    folder = tmp_path / "st"
    folder.mkdir()
    (folder / "Main.st").write_text(SRC)
    (folder / "FC_Twice.st").write_text(
        "FUNCTION FC_Twice : INT\nVAR_INPUT i : INT; END_VAR\nFC_Twice := i * 2;\nEND_FUNCTION\n"
    )
    compile_st(folder, backend="python")
    seen = _parses(monkeypatch)
    (folder / "FC_Twice.st").write_text(
        "FUNCTION FC_Twice : INT\nVAR_INPUT i : INT; END_VAR\nFC_Twice := i * 3;\nEND_FUNCTION\n"
    )
    project = compile_st(folder, backend="python")
    assert seen == [str(folder / "FC_Twice.st")]
    assert "i * 3" in project.python_source.replace("v_i", "i")  # the edit, not the cache


def test_source_text_is_not_cached(tmp_path, monkeypatch):
    monkeypatch.setenv(ENV_DIR, str(tmp_path / "cache"))
    compile_st(SRC)
    assert not (tmp_path / "cache").exists()


@pytest.mark.parametrize("backend", ["python", "compiled"])
def test_cached_runtime_error_names_the_place(st_file, backend):
    compile_st(st_file, backend=backend)
    prog = compile_st(st_file, backend=backend).instance("Main")
    prog["d"] = 0
    with pytest.raises(StRuntimeError) as info:
        prog.scan()
    err = info.value
    assert (err.file, err.line) == (str(st_file), 13)
    assert "division by zero in PROGRAM Main" in err.message


def test_cache_keeps_the_most_recently_used_entries(tmp_path, monkeypatch):
    monkeypatch.setenv(ENV_DIR, str(tmp_path / "cache"))
    monkeypatch.setattr(compile_cache, "MAX_ENTRIES", 3)
    monkeypatch.setattr(compile_cache, "MAX_PARSED", 0)  # each compile parses its file
    paths = []
    for k in range(5):
        path = tmp_path / f"P{k}.st"
        path.write_text(SRC.replace("n + 7", f"n + {k}"))
        paths.append(path)
    for path in paths[:3]:
        compile_st(path, backend="python")
    entries = sorted((tmp_path / "cache").glob("*.pickle"), key=lambda p: p.stat().st_mtime)
    for age, entry in enumerate(entries):  # distinct ages without waiting for the clock
        os.utime(entry, (1000.0 + age, 1000.0 + age))
    compile_st(paths[0], backend="python")  # used again: now the newest
    compile_st(paths[3], backend="python")  # a fourth entry: the least recently used one (P1) goes
    seen = _parses(monkeypatch)
    for path in (paths[0], paths[2], paths[3], paths[1]):
        compile_st(path, backend="python")
    assert seen == [str(paths[1])]
    assert len(list((tmp_path / "cache").glob("*.pickle"))) == 3


def test_unwritable_cache_still_compiles(tmp_path, monkeypatch):
    blocker = tmp_path / "not_a_folder"
    blocker.write_text("")
    monkeypatch.setenv(ENV_DIR, str(blocker / "cache"))
    path = tmp_path / "Main.st"
    path.write_text(SRC)
    seen = _parses(monkeypatch)
    for _ in range(2):
        project = compile_st(path)
        prog = project.instance("Main")
        prog.scan()
        assert prog["n"] == 7
    assert seen == [str(path), str(path)]  # nothing cached: compiled each time
    assert project.backend == "python"  # no folder for the compiled module
    assert "cache" in project.fallback
