"""A PLCopen XML (TC6) project → ST sources: one per POU, data type and global variable list.

Reads what CODESYS V3 and Automation Builder export (the ``tc6_0200`` namespace, ST bodies
in xhtml, global variable lists in the project-level ``addData``, attributes in ``addData``)
and what :mod:`.plcopen_export` writes. Each object becomes ST text in our layout; for the
compiler the text is padded so that its lines are those of the XML file, and an error names
the XML file and line.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from lxml import etree

from .errors import StSyntaxError
from .plcopen_xml import CODESYS_ATTRIBUTES, CODESYS_GLOBALVARS, ELEMENTARY, POU_TYPES, VAR_LISTS
from .source import Source

_SECTIONS = {tag: keyword for keyword, tag in VAR_LISTS.items()}
_POU_KEYWORDS = {tag: keyword for keyword, tag in POU_TYPES.items()}
_QUALIFIERS = ("constant", "retain", "nonretain", "persistent")
_UNSUPPORTED_ADDDATA = ("method", "property", "action", "transition")
_INDENT = "    "
_IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_PARSER = etree.XMLParser(
    remove_comments=True, resolve_entities=False, load_dtd=False, no_network=True
)  # a file from elsewhere: no entity expansion, no DTD or network fetched


@dataclass(frozen=True)
class StObject:
    """One object of the project: its name (the file stem), the GVL name its VAR_GLOBAL
    block gets, and its ST text."""

    name: str
    gvl: str
    text: str


def read_objects(path: str | Path, padded: bool = False) -> list[StObject]:
    """The POUs, data types and global variable lists of the PLCopen XML file ``path``.

    With ``padded``, each text is padded with blank lines so that its declarations and body
    sit on the lines of the XML file that hold them.

    Raises
    ------
    StSyntaxError
        Naming the file and line of XML that is no PLCopen project or holds what the
        soft-PLC cannot run (actions, methods, graphical bodies, inline types).
    """
    path = Path(path)
    try:
        root = etree.parse(str(path), _PARSER).getroot()
    except OSError:
        raise StSyntaxError(f"no such PLCopen XML file '{path}'") from None
    except etree.XMLSyntaxError as exc:
        raise StSyntaxError(f"not well-formed XML: {exc.msg}", str(path), exc.lineno) from None
    reader = _Reader(str(path), padded)
    if _local(root) != "project":
        raise reader.error(root, f"the root element is <{_local(root)}>, not a PLCopen <project>")
    types = _child(root, "types")
    objects: list[StObject] = []
    for data_type in _path(types, "dataTypes", "dataType"):
        objects.append(reader.data_type(data_type))
    for pou in _path(types, "pous", "pou"):
        objects.append(reader.pou(pou))
    for var_list in _global_lists(root):
        objects.append(reader.gvl(var_list))
    return objects


def read_sources(path: str | Path) -> list[Source]:
    """The ST sources of a PLCopen XML file, located at its lines (for the compiler)."""
    return [Source(str(path), o.gvl, o.text) for o in read_objects(path, padded=True)]


def _global_lists(root: etree._Element) -> list[etree._Element]:
    """CODESYS's project-level ``addData`` lists, then any IEC configuration or resource
    ``globalVars``."""
    lists = []
    for data in _path(root, "addData", "data"):
        if data.get("name") == CODESYS_GLOBALVARS:
            lists += [c for c in data if _local(c) == "globalVars"]
    for config in _path(_child(root, "instances"), "configurations", "configuration"):
        lists += _path(config, "globalVars")
        for resource in _path(config, "resource"):
            lists += _path(resource, "globalVars")
    return lists


class _Reader:
    """Turns elements into ST text; ``padded`` places lines at their XML lines."""

    def __init__(self, file: str, padded: bool) -> None:
        self.file = file
        self.padded = padded

    def error(self, el: etree._Element, message: str) -> StSyntaxError:
        return StSyntaxError(message, self.file, el.sourceline)

    # ---- objects ------------------------------------------------------------------
    def pou(self, el: etree._Element) -> StObject:
        name = self._name(el)
        keyword = _POU_KEYWORDS.get(el.get("pouType", ""))
        if keyword is None:
            raise self.error(el, f"POU '{name}': unknown pouType '{el.get('pouType')}'")
        self._refuse_extras(el, name)
        out = _Lines(self.padded)
        self._attributes(out, el)
        interface = _child(el, "interface")
        result = _child(interface, "returnType") if interface is not None else None
        header = f"{keyword} {name}" + (
            f" : {self.type_text(result)}" if result is not None else ""
        )
        out.put(header, el.sourceline)
        self._documentation(out, el)
        if interface is not None:
            for var_list in interface:
                if _local(var_list) in _SECTIONS:
                    self._var_list(out, var_list, _SECTIONS[_local(var_list)])
        out.put_block(self._body(el, name), self._body_line(el))
        out.put(f"END_{keyword}")
        return StObject(name, name, out.text())

    def data_type(self, el: etree._Element) -> StObject:
        name = self._name(el)
        out = _Lines(self.padded)
        self._documentation(out, el)
        self._attributes(out, el)
        base = _child(el, "baseType")
        kind = _first(base)
        if kind is None:
            raise self.error(el, f"data type '{name}' has no base type")
        if _local(kind) == "enum":
            out.put(self._enum(name, kind), el.sourceline)
        elif _local(kind) == "struct":
            out.put(f"TYPE {name} :", el.sourceline)
            out.put("STRUCT")
            for var in _path(kind, "variable"):
                self._variable(out, var)
            out.put("END_STRUCT")
            out.put("END_TYPE")
        else:
            init = _child(el, "initialValue")
            value = f" := {self.value_text(_first(init))}" if init is not None else ""
            out.put(f"TYPE {name} : {self.type_text(base)}{value}; END_TYPE", el.sourceline)
        return StObject(name, name, out.text())

    def gvl(self, el: etree._Element) -> StObject:
        name = self._name(el) if el.get("name") else "GVL"
        out = _Lines(self.padded)
        self._documentation(out, el)
        self._attributes(out, el)
        self._var_list(out, el, "VAR_GLOBAL")
        return StObject(name, name, out.text())

    # ---- parts ----------------------------------------------------------------------
    def _name(self, el: etree._Element) -> str:
        """The ``name`` of ``el``, an IEC identifier (it also names a file of the import)."""
        name = el.get("name")
        if not name:
            raise self.error(el, f"<{_local(el)}> without a name")
        if not _IDENTIFIER.fullmatch(name):
            raise self.error(el, f"<{_local(el)}> name {name!r} is not an IEC identifier")
        return name

    def _refuse_extras(self, el: etree._Element, name: str) -> None:
        for tag in ("actions", "transitions"):
            holder = _child(el, tag)
            if holder is not None and len(holder):
                raise self.error(holder, f"POU '{name}': {tag} are not supported by the soft-PLC")
        for data in _path(el, "addData", "data"):
            if any(data.get("name", "").endswith(f"/{kind}") for kind in _UNSUPPORTED_ADDDATA):
                kind = data.get("name").rsplit("/", 1)[-1]
                raise self.error(data, f"POU '{name}': a {kind} is not supported by the soft-PLC")

    def _body(self, el: etree._Element, name: str) -> str:
        bodies = _path(el, "body")
        if not bodies:
            return ""
        language = _first(bodies[0])
        if language is None or _local(language) != "ST":
            what = _local(language) if language is not None else "empty"
            raise self.error(bodies[0], f"POU '{name}': a {what} body; only ST is supported")
        return _formatted(language)

    def _body_line(self, el: etree._Element) -> int | None:
        bodies = _path(el, "body")
        language = _first(bodies[0]) if bodies else None
        xhtml = _first(language) if language is not None else None
        return xhtml.sourceline if xhtml is not None else None

    def _var_list(self, out: _Lines, el: etree._Element, keyword: str) -> None:
        qualifiers = [q.upper() for q in _QUALIFIERS if el.get(q) in ("true", "1")]
        out.put(" ".join([keyword, *qualifiers]).replace("NONRETAIN", "NON_RETAIN"), el.sourceline)
        for var in _path(el, "variable"):
            self._variable(out, var)
        out.put("END_VAR")

    def _variable(self, out: _Lines, el: etree._Element) -> None:
        name = self._name(el)
        decl = f"{_INDENT}{name} : {self.type_text(_child(el, 'type'), el)}"
        init = _child(el, "initialValue")
        if init is not None:
            decl += f" := {self.value_text(_first(init))}"
        address = el.get("address")
        if address:
            decl = f"{_INDENT}{name} AT {address} : {decl.split(' : ', 1)[1]}"
        doc = _documentation_text(el)
        *above, trailing = doc.split("\n") if doc is not None else [None]
        for line in above:  # the comments above it, as the exporter joined them
            out.put(f"{_INDENT}{_comment(line)}", el.sourceline)
        out.put(f"{decl};" + (f" {_comment(trailing)}" if trailing else ""), el.sourceline)

    def _documentation(self, out: _Lines, el: etree._Element) -> None:
        doc = _documentation_text(el)
        if doc is not None:
            out.put(_comment(doc))

    def _attributes(self, out: _Lines, el: etree._Element) -> None:
        """CODESYS attributes (``qualified_only``, ...) as ``{attribute ...}`` pragmas."""
        for data in _path(el, "addData", "data"):
            if data.get("name") != CODESYS_ATTRIBUTES:
                continue
            for holder in data:
                for attribute in holder:
                    name, value = attribute.get("Name"), attribute.get("Value") or ""
                    out.put(f"{{attribute '{name}'" + (f" := '{value}'}}" if value else "}"))

    def _enum(self, name: str, el: etree._Element) -> str:
        values = []
        for value in _path(el, "values", "value"):
            text = value.get("value")
            values.append(self._name(value) + (f" := {text}" if text is not None else ""))
        base = _child(el, "baseType")
        suffix = f" {self.type_text(base)}" if base is not None else ""
        if len(values) <= 3:
            return f"TYPE {name} : ({', '.join(values)}){suffix}; END_TYPE"
        listed = ",\n".join(f"{_INDENT}{v}" for v in values)
        return f"TYPE {name} : (\n{listed}\n){suffix}; END_TYPE"

    # ---- types and values -------------------------------------------------------------
    def type_text(self, holder: etree._Element | None, owner: etree._Element | None = None) -> str:
        """ST text of the type held by a ``type``, ``baseType`` or ``returnType`` element."""
        el = _first(holder) if holder is not None else None
        if el is None:
            raise self.error(owner if owner is not None else holder, "a declaration without a type")
        tag = _local(el)
        if tag in ELEMENTARY:
            return tag
        if tag in ("string", "wstring"):
            length = el.get("length")
            return tag.upper() + (f"({length})" if length else "")
        if tag == "derived":
            return self._name(el)
        if tag == "array":
            dims = ", ".join(f"{d.get('lower')}..{d.get('upper')}" for d in _path(el, "dimension"))
            return f"ARRAY[{dims}] OF {self.type_text(_child(el, 'baseType'), el)}"
        raise self.error(el, f"a <{tag}> type inside a declaration is not supported: name it")

    def value_text(self, el: etree._Element | None) -> str:
        """ST text of a ``simpleValue``, ``arrayValue`` or ``structValue``."""
        if el is None:
            return ""
        tag = _local(el)
        if tag == "simpleValue":
            return el.get("value", "")
        if tag == "arrayValue":
            items = []
            for value in _path(el, "value"):
                inner = self.value_text(_first(value))
                repeat = value.get("repetitionValue", "1")
                items.append(inner if repeat == "1" else f"{repeat}({inner})")
            return f"[{', '.join(items)}]"
        if tag == "structValue":
            members = [
                f"{v.get('member')} := {self.value_text(_first(v))}" for v in _path(el, "value")
            ]
            return f"({', '.join(members)})"
        raise self.error(el, f"unknown initial value <{tag}>")


class _Lines:
    """ST lines, optionally placed at given (1-based) line numbers by padding."""

    def __init__(self, padded: bool) -> None:
        self.padded = padded
        self.lines: list[str] = []

    def put(self, text: str, line: int | None = None) -> None:
        if self.padded and line is not None:
            self.lines.extend([""] * (line - 1 - len(self.lines)))
        self.lines.extend(text.split("\n"))

    def put_block(self, text: str, line: int | None) -> None:
        """A body: its first line at ``line``; an empty body adds nothing."""
        if text:
            self.put(text[:-1] if text.endswith("\n") else text, line)

    def text(self) -> str:
        return "\n".join(self.lines) + "\n"


def _comment(doc: str) -> str:
    body = doc.replace("*)", "* )")
    return f"(*{body}*)" if body[:1].isspace() else f"(* {body} *)"


def _documentation_text(el: etree._Element) -> str | None:
    doc = _child(el, "documentation")
    return _formatted(doc) if doc is not None else None


def _formatted(el: etree._Element) -> str:
    """The text of a ``formattedText`` (its xhtml child, or plain text)."""
    xhtml = _first(el)
    return "".join((xhtml if xhtml is not None else el).itertext())


def _local(el: etree._Element) -> str:
    return etree.QName(el).localname if isinstance(el.tag, str) else ""


def _first(el: etree._Element | None) -> etree._Element | None:
    if el is None:
        return None
    return next((c for c in el if isinstance(c.tag, str)), None)


def _child(el: etree._Element | None, tag: str) -> etree._Element | None:
    if el is None:
        return None
    return next((c for c in el if _local(c) == tag), None)


def _path(el: etree._Element | None, *tags: str) -> list[etree._Element]:
    """The descendants of ``el`` along ``tags`` (each a child of the one before)."""
    found = [el] if el is not None else []
    for tag in tags:
        found = [c for f in found for c in f if _local(c) == tag]
    return found
