"""Bounded hypothesis fuzzer of the PLCopen XML import (``compile_st`` and ``plc import``).

The rule: for any file, reading it either gives ST objects, or raises one :class:`StError`
naming the file; compiling it either gives a project or raises an :class:`StError` naming
the file (never an "internal compiler error", never another exception, never a hang).
Mutations: the textual ones of the other fuzzers (truncation, junk characters and bytes,
duplicated, deleted and re-indented lines, snippets) and XML-aware ones (an element
deleted, duplicated or renamed, an attribute set to junk), one to three, applied to the
CODESYS-shaped fixture and to the export of the shipped ST. Reproducible as the others.
The compile is the front end's and the Python backend's, as in ``test_fuzz_st.py`` (the
compiled backend is fuzzed against it there), in a compile cache of the module's own: most
mutated exports of the shipped ST still compile, and each is a project of its own.
"""

from __future__ import annotations

from functools import partial
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from lxml import etree

from plc.softplc import StError, compile_st
from plc.softplc.plcopen_export import export_project, write_project
from plc.softplc.plcopen_import import read_objects
from plc.softplc.source import load_sources

from .guards import time_limit
from .mutations import text_mutations

pytestmark = pytest.mark.usefixtures("own_compile_cache")

ROOT = Path(__file__).resolve().parents[2]
FIXTURE = ROOT / "tests" / "plc" / "data" / "codesys_export.xml"
SHIPPED = write_project(export_project(load_sources(ROOT / "plc" / "st"), "DP_MAIN", 50))
FUZZ = settings(
    derandomize=True,
    database=None,
    deadline=None,
    max_examples=120,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)


@st.composite
def xml_mutations(draw: st.DrawFn, data: bytes) -> bytes:
    """``data`` with one element deleted, duplicated or renamed, or an attribute changed;
    textual mutations once it no longer parses."""
    try:
        root = etree.fromstring(data)
    except etree.XMLSyntaxError:
        return draw(text_mutations(data))
    elements = [e for e in root.iter() if isinstance(e.tag, str) and e is not root]
    if not elements:
        return draw(text_mutations(data))
    el = draw(st.sampled_from(elements))
    op = draw(st.sampled_from(["delete", "duplicate", "rename", "attribute"]))
    parent = el.getparent()
    if op == "delete":
        parent.remove(el)
    elif op == "duplicate":
        parent.insert(parent.index(el), etree.fromstring(etree.tostring(el)))
    elif op == "rename":
        name = draw(st.sampled_from(["pou", "variable", "type", "body", "ST", "derived",
                                     "array", "enum", "globalVars", "data", "junk"]))  # fmt: skip
        el.tag = etree.QName(etree.QName(el).namespace, name).text
    else:
        key = draw(st.sampled_from(sorted(el.attrib) or ["name"]))
        el.set(key, draw(st.text(alphabet=st.characters(codec="ascii", exclude_categories=["Cc"]),
                                 max_size=12)))  # fmt: skip
    return etree.tostring(root)


@st.composite
def mutated_project(draw: st.DrawFn) -> bytes:
    data = draw(st.sampled_from([FIXTURE.read_bytes(), SHIPPED]))
    for _ in range(draw(st.integers(1, 3))):
        data = draw(st.one_of(xml_mutations(data), text_mutations(data)))
    return data


@pytest.mark.slow
@FUZZ
@given(data=mutated_project())
def test_a_mutated_plcopen_file_imports_or_gets_one_located_error(tmp_path_factory, data):
    path = tmp_path_factory.mktemp("xml") / "project.xml"
    path.write_bytes(data)
    with time_limit(60):
        for read in (read_objects, partial(compile_st, backend="python")):
            try:
                read(path)
            except StError as exc:
                assert str(path) in str(exc), exc
                assert "internal compiler error" not in str(exc), exc
