"""PLCopen XML export and import (issue 16, part 3).

Every export is validated with lxml against the TC6 XML v2.01 schema (the tc6_0200
namespace CODESYS writes mapped to v2.01's); plc/st → XML → ST runs bit for bit as plc/st
over the equivalence walk; a hand-written file shaped like a CODESYS V3 export imports whole.
"""

from __future__ import annotations

import importlib.util
import re
import struct
from pathlib import Path

import pytest
import yaml
from clirun import hil_bench
from lxml import etree

from plc.softplc import compile_st
from plc.softplc.errors import StError
from plc.softplc.parser import parse_source
from plc.softplc.process import SoftPlc, SoftPlcConfig
from plc.softplc.source import Source
from plc.softplc.tagged import TaggedProgram
from plc.tags import load_tags

ROOT = Path(__file__).resolve().parents[2]
ST_DIR = ROOT / "plc" / "st"
FIXTURE = Path(__file__).with_name("data") / "codesys_export.xml"
XSD = ROOT / "plc" / "softplc" / "schema" / "tc6_xml_v201.xsd"
TC6_0200 = "http://www.plcopen.org/xml/tc6_0200"
TC6_0201 = "http://www.plcopen.org/xml/tc6_0201"
NS = {"p": TC6_0200, "x": "http://www.w3.org/1999/xhtml"}
GLOBALVARS = "http://www.3s-software.com/plcopenxml/globalvars"


def schema_errors(path: Path) -> list[str]:
    """The XSD's complaints about the XML file ``path``, tc6_0200 read as tc6_0201."""
    text = path.read_text(encoding="utf-8").replace(TC6_0200, TC6_0201)
    schema = etree.XMLSchema(etree.parse(str(XSD)))
    doc = etree.fromstring(text.encode("utf-8"))
    return [] if schema.validate(doc) else [str(e) for e in schema.error_log]


def export(tmp_path: Path, st: Path, name: str = "project.xml") -> Path:
    xml = tmp_path / name
    result = hil_bench("plc", "export", "--plcopen", str(xml), "--st", str(st))
    assert result.returncode == 0, result.stdout + result.stderr
    return xml


def import_(xml: Path, folder: Path) -> list[str]:
    result = hil_bench("plc", "import", str(xml), "--st", str(folder))
    assert result.returncode == 0, result.stdout + result.stderr
    return result.stdout.splitlines()


def _st_objects(folder: Path) -> dict[str, set[str]]:
    """POU, type and GVL names of an ST folder, by kind, read from the files' keywords."""
    kinds: dict[str, set[str]] = {"pou": set(), "type": set(), "gvl": set()}
    for f in folder.glob("*.st"):
        text = re.sub(r"\(\*.*?\*\)", "", f.read_text(), flags=re.S)
        if re.search(r"^\s*(PROGRAM|FUNCTION_BLOCK|FUNCTION)\s", text, re.M):
            kinds["pou"] |= set(re.findall(r"^\s*(?:PROGRAM|FUNCTION_BLOCK|FUNCTION)\s+(\w+)",
                                           text, re.M))  # fmt: skip
        elif re.search(r"^\s*TYPE\b", text, re.M):
            kinds["type"] |= set(re.findall(r"^\s*TYPE\s+(\w+)", text, re.M))
        else:
            kinds["gvl"].add(f.stem)
    return kinds


@pytest.fixture(scope="module")
def shipped_xml(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """plc/st exported by ``hil-bench plc export``, once for the module's tests (read only)."""
    return export(tmp_path_factory.mktemp("export"), ST_DIR)


def test_the_export_of_plc_st_is_valid_tc6_and_holds_the_whole_project(shipped_xml):
    xml = shipped_xml
    assert schema_errors(xml) == []
    root = etree.parse(str(xml)).getroot()
    assert root.tag == f"{{{TC6_0200}}}project"
    assert root.nsmap.get("xhtml") == NS["x"]  # declared on the root, as CODESYS needs
    objects = _st_objects(ST_DIR)
    assert {p.get("name") for p in root.iterfind(".//p:pous/p:pou", NS)} == objects["pou"]
    assert {d.get("name") for d in root.iterfind(".//p:dataTypes/p:dataType", NS)} == objects[
        "type"
    ]
    gvls = root.xpath("p:addData/p:data[@name=$n]/p:globalVars/@name", namespaces=NS, n=GLOBALVARS)
    assert sorted(gvls) == sorted(objects["gvl"]) == ["GVL_IO", "GVL_PAR"]
    cycle_s = yaml.safe_load((ROOT / "plc" / "params.yaml").read_text())["cycle_s"]
    (task,) = root.iterfind(".//p:configuration/p:resource/p:task", NS)
    assert task.get("interval") == f"T#{round(cycle_s * 1000)}ms" == "T#50ms"
    assert [i.get("typeName") for i in task.iterfind("p:pouInstance", NS)] == ["DP_MAIN"]
    # every ST body is in xhtml, and the interface lists each declaration
    fal = root.find(".//p:pou[@name='FB_FAL']", NS)
    body = fal.find("p:body/p:ST/x:xhtml", NS).text
    assert body.lstrip().startswith("IF xReset THEN") and "END_FUNCTION_BLOCK" not in body
    inputs = [v.get("name") for v in fal.iterfind("p:interface/p:inputVars/p:variable", NS)]
    assert inputs == ["arTau", "axReady", "arAngleFb", "xReset"]


@pytest.mark.slow
def test_plc_st_exported_and_imported_runs_bit_for_bit(regulator, shipped_xml, tmp_path):
    """plc/st, its XML and the ST imported from that XML: the same bits every scan of the
    equivalence walk; and the imported ST exports to the same XML again."""
    xml = shipped_xml
    folder = tmp_path / "st"
    import_(xml, folder)
    assert sorted(p.stem for p in folder.glob("*.st")) == sorted(
        p.stem for p in ST_DIR.glob("*.st")
    )
    again = export(tmp_path, folder, "again.xml")
    assert _without_dates(again) == _without_dates(xml)
    tags = load_tags()
    progs = [
        TaggedProgram(project.instance("DP_MAIN", cycle_ms=50), tags)
        for project in (regulator, compile_st(xml), compile_st(folder))
    ]
    scans = 0
    for _, inputs in _equivalence_walk():
        want, *others = ({k: _bits(v) for k, v in p.step(inputs).items()} for p in progs)
        assert all(other == want for other in others)
        scans += 1
    assert scans == 10_000


def _without_dates(xml: Path) -> str:
    return re.sub(r'(creation|modification)DateTime="[^"]*"', "", xml.read_text())


def _equivalence_walk():
    path = Path(__file__).with_name("test_equivalence.py")
    spec = importlib.util.spec_from_file_location("equivalence_walk", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.input_walk()


def _bits(v: object) -> object:
    return struct.pack("<d", v) if isinstance(v, float) else v


def test_the_soft_plc_runs_a_plcopen_file_as_its_st(regulator, shipped_xml):
    """``hil-bench plc --st FILE.xml``: the soft-PLC compiles the XML, with every tag."""
    plc = SoftPlc(SoftPlcConfig(st_path=shipped_xml, modbus=None, opcua=None))
    shipped = regulator.variables("DP_MAIN")
    assert plc.task.program.instance.variables() == shipped


# ---- a CODESYS export -----------------------------------------------------------------
def test_the_codesys_fixture_is_valid_tc6():
    assert schema_errors(FIXTURE) == []


def test_a_codesys_export_imports_whole(tmp_path):
    """Every POU, data type and GVL of the fixture becomes a file; each POU's ST body comes
    out verbatim and its interface declaration by declaration; attributes become pragmas."""
    folder = tmp_path / "st"
    lines = import_(FIXTURE, folder)
    assert lines == [f"wrote 6 ST files from {FIXTURE} into {folder}"]
    root = etree.parse(str(FIXTURE)).getroot()
    names = [e.get("name") for e in root.iterfind(".//p:dataType", NS)]
    names += [e.get("name") for e in root.iterfind(".//p:pou", NS)]
    names += root.xpath(
        "p:addData/p:data[@name=$n]/p:globalVars/@name", namespaces=NS, n=GLOBALVARS
    )
    assert sorted(p.stem for p in folder.glob("*.st")) == sorted(names)
    sections = {"inputVars": "VAR_INPUT", "outputVars": "VAR_OUTPUT", "localVars": "VAR",
                "tempVars": "VAR_TEMP"}  # fmt: skip
    for pou in root.iterfind(".//p:pou", NS):
        name = pou.get("name")
        text = (folder / f"{name}.st").read_text()
        assert pou.find("p:body/p:ST/x:xhtml", NS).text in text  # the body, verbatim
        (item,) = parse_source(Source(name, name, text))
        want = [
            (v.get("name"), sections[etree.QName(vl).localname], vl.get("constant") == "true")
            for vl in pou.find("p:interface", NS)
            if etree.QName(vl).localname in sections
            for v in vl.iterfind("p:variable", NS)
        ]
        assert [(d.name, d.kind, d.constant) for d in item.decls] == want
        for doc in pou.iterfind(".//p:variable/p:documentation/x:xhtml", NS):
            assert f"(* {doc.text} *)" in text
    assert (
        (folder / "E_State.st")
        .read_text()
        .startswith("{attribute 'qualified_only'}\n{attribute 'strict'}\nTYPE E_State : ")
    )
    assert (folder / "GVL_Demo.st").read_text().startswith("{attribute 'qualified_only'}\n")


def test_the_imported_codesys_project_runs_as_written(tmp_path):
    """Three scans of PLC_PRG, by hand: the ramp goes 4, 8, 10 (within 4 of 10: there),
    scaled by the GVL's gain 2.5; arV[iCount MOD 3 + 1] and arHist[iCount MOD 2] record."""
    folder = tmp_path / "st"
    import_(FIXTURE, folder)
    for spec in (folder, FIXTURE):
        prog = compile_st(spec).instance("PLC_PRG")
        seen = []
        for _ in range(3):
            prog.scan()
            seen.append((prog["rY"], prog["fbRamp.eState"], prog["fbRamp.diCalls"]))
        assert seen == [(10.0, 1, 1), (20.0, 1, 2), (25.0, 0, 3)]
        assert [prog[f"arV[{i}]"] for i in (1, 2, 3)] == [25.0, 10.0, 20.0]
        assert [prog["arHist[0]"], prog["arHist[1]"]] == [2, 3]


def test_the_import_re_exports_valid_tc6(tmp_path):
    folder = tmp_path / "st"
    import_(FIXTURE, folder)
    result = hil_bench("plc", "--program", "PLC_PRG", "export", "--plcopen",
                       str(tmp_path / "re.xml"), "--st", str(folder))  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert schema_errors(tmp_path / "re.xml") == []


# ---- what cannot be imported ---------------------------------------------------------------
def _line_of(text: str, needle: str) -> int:
    return text[: text.index(needle)].count("\n") + 1


def test_an_error_in_an_xml_body_names_the_xml_file_and_line(tmp_path):
    text = FIXTURE.read_text().replace("rGap := rTarget - rOut;", "rGap := rTarget - rOutt;")
    xml = tmp_path / "bad.xml"
    xml.write_text(text)
    with pytest.raises(StError) as err:
        compile_st(xml)
    line = _line_of(text, "rGap := rTarget - rOutt;")
    assert str(err.value) == f"{xml}:{line}:19: unknown variable 'rOutt'"


def test_a_standard_name_declared_in_xml_is_refused_at_its_line(tmp_path):
    text = FIXTURE.read_text().replace('<variable name="rY">', '<variable name="rS">')
    xml = tmp_path / "bad.xml"
    xml.write_text(text)
    line = _line_of(text, '<variable name="rS">')
    with pytest.raises(StError, match=rf"^{re.escape(str(xml))}:{line}:.*'rS' is the standard"):
        compile_st(xml)


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (("</project>", ""), "not well-formed XML"),
        (("<ST>\n            <xhtml", "<FBD>\n            <xhtml"), "a FBD body; only ST"),
        (('pouType="function"', 'pouType="method"'), "POU 'FC_Scale': unknown pouType 'method'"),
        (
            ('<pou name="FC_Scale"', '<pou name="../FC_Scale"'),
            "'../FC_Scale' is not an IEC identifier",
        ),
    ],
)
def test_what_cannot_be_imported_is_one_error_line(tmp_path, edit, message):
    text = FIXTURE.read_text().replace(*edit, 1)
    if edit[0] == "<ST>\n            <xhtml":
        text = text.replace("</xhtml>\n          </ST>", "</xhtml>\n          </FBD>", 1)
    xml = tmp_path / "bad.xml"
    xml.write_text(text)
    result = hil_bench("plc", "import", str(xml), "--st", str(tmp_path / "out"))
    assert result.returncode == 2
    (line,) = result.stderr.strip().splitlines()
    assert line.startswith(f"error: {xml}:") and message in line
    assert not (tmp_path / "out").exists()


def test_an_import_names_the_st_files_it_did_not_write(tmp_path):
    folder = tmp_path / "st"
    folder.mkdir()
    (folder / "OLD.st").write_text("FUNCTION OLD : INT OLD := 1; END_FUNCTION\n")
    lines = import_(FIXTURE, folder)
    old = folder / "OLD.st"
    assert (
        lines[-1] == f"warning: {old} is not in {FIXTURE}: left as it was (delete it if it is gone)"
    )
