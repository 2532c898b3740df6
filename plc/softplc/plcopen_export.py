"""ST sources → one PLCopen XML (TC6) project, the form CODESYS and Automation Builder import.

Each POU gets its interface as XML variable lists and its body as the ST text between its
last ``END_VAR`` and its ``END_...``, verbatim (comments included); the comment after its
header becomes its documentation, and the comments of a declaration (above it, and after
it on its line) the variable's. Data types go to ``dataTypes``; each GVL becomes a global
variable list in the project-level ``addData``, where CODESYS looks for it; a cyclic task
calls the program.
"""

from __future__ import annotations

import datetime as dt
import itertools
import re
from collections.abc import Iterator
from dataclasses import dataclass

from lxml import etree

from . import nodes as n
from .errors import StSyntaxError
from .parser import parse_source
from .plcopen_xml import (
    CODESYS_GLOBALVARS,
    ELEMENTARY,
    POU_TYPES,
    TC6_0200,
    VAR_LISTS,
    XHTML,
    validate,
)
from .source import Source, strip_comments

_SECTION = re.compile(r"\b(VAR_[A-Z_]+|VAR|END_VAR)\b", re.IGNORECASE)
_END_POU = re.compile(r"\bEND_(PROGRAM|FUNCTION_BLOCK|FUNCTION)\b", re.IGNORECASE)
_TYPE = re.compile(r"\bTYPE\b", re.IGNORECASE)
_COMMENT = re.compile(r"\(\*(.*?)\*\)|//([^\n]*)", re.DOTALL)
_ARRAY = re.compile(r"ARRAY\s*\[(.*?)\]\s*OF\s+(.*)", re.IGNORECASE | re.DOTALL)
_STRING = re.compile(r"(W?STRING)\s*(?:[(\[]\s*(.*?)\s*[)\]])?$", re.IGNORECASE | re.DOTALL)
_STRUCT_INIT = re.compile(r"\(\s*[A-Za-z_]\w*\s*:=")
_REPEAT = re.compile(r"(\d+)\s*\((.*)\)$", re.DOTALL)


def _q(tag: str) -> str:
    return f"{{{TC6_0200}}}{tag}"


def _sub(parent: etree._Element, tag: str, **attrs: str) -> etree._Element:
    return etree.SubElement(parent, _q(tag), {k: v for k, v in attrs.items() if v is not None})


def _xhtml(parent: etree._Element, tag: str, text: str) -> None:
    """``<tag><xhtml:xhtml>text</xhtml:xhtml></tag>`` (a body or a documentation)."""
    holder = _sub(parent, tag)
    etree.SubElement(holder, f"{{{XHTML}}}xhtml").text = text


@dataclass
class _Text:
    """One source: its text, the same with comments blanked, and line start offsets."""

    src: Source
    raw: str
    code: str
    lines: list[int]

    @classmethod
    def of(cls, src: Source) -> _Text:
        starts = [0] + [m.end() for m in re.finditer("\n", src.text)]
        return cls(src, src.text, strip_comments(src), starts)

    def offset(self, pos: n.Pos) -> int:
        return self.lines[pos.line - 1] + pos.column - 1

    def line_end(self, offset: int) -> int:
        end = self.raw.find("\n", offset)
        return len(self.raw) if end < 0 else end

    def statement_end(self, start: int) -> int:
        """Offset of the ``;`` ending the declaration that starts at ``start``."""
        return next(_top_level(self.code, ";", start), len(self.code))

    def line_start_if_blank(self, offset: int) -> int:
        """The start of ``offset``'s line if only blanks and comments precede it there."""
        line_start = self.raw.rfind("\n", 0, offset) + 1
        return line_start if not self.code[line_start:offset].strip() else offset

    def skip_semicolon(self, offset: int) -> int:
        """Past a ``;`` (and blanks before it) at ``offset``, if there is one."""
        m = re.compile(r"\s*;").match(self.code, offset)
        return m.end() if m else offset

    def skip_line_rest(self, offset: int) -> int:
        """Past the end of ``offset``'s line if only blanks and comments follow it there."""
        end = self.line_end(offset)
        return min(end + 1, len(self.raw)) if not self.code[offset:end].strip() else offset

    def comments_above(self, line: int) -> list[str]:
        """The comments on the lines right above ``line`` (1-based) that hold only comments."""
        first = line
        while first > 1:
            start, end = self.lines[first - 2], self.lines[first - 1] - 1
            if self.code[start:end].strip() or not self.raw[start:end].strip():
                break
            first -= 1
        return self.comments(self.lines[first - 1], self.lines[line - 1])

    def comments(self, start: int, end: int) -> list[str]:
        """The texts of the comments in ``raw[start:end]``, delimiters removed."""
        out = []
        for m in _COMMENT.finditer(self.raw, start, end):
            if self.code[m.start()] == " ":  # a comment, not a '//' or '(*' inside a string
                out.append(m.group(1) if m.group(1) is not None else m.group(2))
        return out


def export_project(sources: list[Source], program: str, cycle_ms: int) -> etree._Element:
    """The ``project`` element of ``sources``, with a task calling ``program`` every
    ``cycle_ms``.

    Raises
    ------
    StSyntaxError
        For ST the parser refuses, or a construct PLCopen XML cannot carry.
    """
    root = etree.Element(_q("project"), nsmap={None: TC6_0200, "xhtml": XHTML})
    now = dt.datetime.now(dt.UTC).replace(microsecond=0).isoformat()
    _sub(root, "fileHeader", companyName="DP-HIL bench", productName="DP-HIL soft-PLC",
         productVersion="1.0", creationDateTime=now)  # fmt: skip
    content = _sub(root, "contentHeader", name="DP regulator", modificationDateTime=now)
    info = _sub(content, "coordinateInfo")
    for lang in ("fbd", "ld", "sfc"):
        _sub(_sub(info, lang), "scaling", x="1", y="1")
    types = _sub(root, "types")
    data_types, pous = _sub(types, "dataTypes"), _sub(types, "pous")
    gvls: list[tuple[_Text, n.GlobalBlock]] = []
    for src in sources:
        text = _Text.of(src)
        for item in parse_source(src):
            if isinstance(item, n.Pou):
                _pou(pous, text, item)
            elif isinstance(item, n.GlobalBlock):
                gvls.append((text, item))
            else:
                _data_type(data_types, text, item)
    _task(_sub(root, "instances"), program, cycle_ms)
    if gvls:
        add_data = _sub(root, "addData")
        for text, block in gvls:
            data = _sub(add_data, "data", name=CODESYS_GLOBALVARS, handleUnknown="implementation")
            _gvl(data, text, block)
    errors = validate(root)
    if errors:  # a defect of this exporter, never of the ST
        raise StSyntaxError(f"the PLCopen XML export is not valid TC6 XML: {errors[0]}")
    return root


def write_project(root: etree._Element) -> bytes:
    """The XML document of ``root``, UTF-8 with a declaration."""
    return etree.tostring(root, xml_declaration=True, encoding="utf-8", pretty_print=True)


# ---- POUs -------------------------------------------------------------------------
def _pou(pous: etree._Element, text: _Text, pou: n.Pou) -> None:
    """Add ``pou``: its interface, its body verbatim and its documentation."""
    el = _sub(pous, "pou", name=pou.name, pouType=POU_TYPES[pou.kind])
    name_end = text.offset(pou.pos) + len(pou.name)
    end_match = _END_POU.search(text.code, name_end)
    end = end_match.start() if end_match else len(text.code)
    first = text.offset(pou.body[0].pos) if pou.body else end
    sections = list(_SECTION.finditer(text.code, name_end, first))
    interface = _sub(el, "interface")
    if pou.return_type is not None:
        _type(_sub(interface, "returnType"), _typeref_text(pou.return_type))
    _var_lists(interface, text, pou.decls)
    if sections:
        ends = [m for m in sections if m.group(1).upper() == "END_VAR"]
        body_start = text.skip_line_rest(text.skip_semicolon(ends[-1].end()))
    else:
        body_start = text.line_start_if_blank(first)
    body_end = text.line_start_if_blank(end)
    _xhtml(_sub(el, "body"), "ST", text.raw[body_start : max(body_start, body_end)])
    doc = text.comments(text.line_end(name_end), sections[0].start() if sections else first)
    if doc:
        _xhtml(el, "documentation", "\n".join(doc))


def _typeref_text(ref: n.TypeRef) -> str:
    """ST text of a type reference (a function's result type)."""
    if isinstance(ref, n.NamedType):
        return ref.name
    if isinstance(ref, n.StringType):
        return "STRING" if ref.length is None else f"STRING({_constant_text(ref.length)})"
    dims = ", ".join(f"{_constant_text(lo)}..{_constant_text(hi)}" for lo, hi in ref.dims)
    return f"ARRAY[{dims}] OF {_typeref_text(ref.element)}"


def _var_lists(parent: etree._Element, text: _Text, decls: list[n.VarDecl]) -> None:
    """One variable list per run of declarations of the same section kind and constancy."""
    current: etree._Element | None = None
    key: tuple[str, bool] | None = None
    for d in decls:
        if (d.kind, d.constant) != key:
            key = (d.kind, d.constant)
            tag = VAR_LISTS.get(d.kind)
            if tag is None:
                raise StSyntaxError(
                    f"{d.kind} has no PLCopen XML form", d.pos.file, d.pos.line, d.pos.column
                )
            current = _sub(parent, tag, constant="true" if d.constant else None)
        _variable(current, text, d)


def _variable(parent: etree._Element, text: _Text, d: n.VarDecl) -> None:
    """Add declaration ``d`` with its comments: the comment lines right above it and the
    comment after it on its line."""
    start = text.offset(d.pos)
    semi = text.statement_end(start)
    body = text.code[start:semi]
    colon = re.search(r":(?!=)", body)
    type_text, _, init_text = (body[colon.end() :] if colon else "").partition(":=")
    el = _sub(parent, "variable", name=d.name)
    _type(_sub(el, "type"), type_text.strip())
    if init_text.strip():
        _value(_sub(el, "initialValue"), init_text.strip())
    trailing_end = text.line_end(semi)
    if text.code[semi + 1 : trailing_end].strip():  # another declaration on the same line
        trailing_end = semi
    doc = text.comments_above(d.pos.line) + text.comments(semi, trailing_end)
    if doc:
        _xhtml(el, "documentation", "\n".join(doc))


# ---- types and values ---------------------------------------------------------------
def _type(parent: etree._Element, text: str) -> None:
    """The XML of ST type ``text`` under ``parent``."""
    array = _ARRAY.fullmatch(text)
    if array:
        el = _sub(parent, "array")
        for dim in _split(array.group(1)):
            lower, _, upper = dim.partition("..")
            _sub(el, "dimension", lower=lower.strip(), upper=upper.strip())
        _type(_sub(el, "baseType"), array.group(2).strip())
        return
    string = _STRING.fullmatch(text)
    if string:
        _sub(parent, string.group(1).lower(), length=string.group(2))
    elif text.upper() in ELEMENTARY:
        _sub(parent, text.upper())
    else:
        _sub(parent, "derived", name=text)


def _value(parent: etree._Element, text: str) -> None:
    """The XML of the initial value ``text`` (an array, a STRUCT or a simple value)."""
    if text.startswith("[") and text.endswith("]"):
        el = _sub(parent, "arrayValue")
        for item in _split(text[1:-1]):
            repeat = _REPEAT.fullmatch(item)
            value = _sub(el, "value", repetitionValue=repeat.group(1) if repeat else None)
            _value(value, (repeat.group(2) if repeat else item).strip())
    elif _STRUCT_INIT.match(text) and text.endswith(")"):
        el = _sub(parent, "structValue")
        for item in _split(text[1:-1]):
            member, _, value = item.partition(":=")
            _value(_sub(el, "value", member=member.strip()), value.strip())
    else:
        _sub(parent, "simpleValue", value=" ".join(text.split()))


def _top_level(text: str, mark: str, start: int = 0) -> Iterator[int]:
    """Offsets from ``start`` of each ``mark`` in ``text`` that is not inside brackets or
    quotes."""
    depth, quote = 0, ""
    for i in range(start, len(text)):
        ch = text[i]
        if quote:
            quote = "" if ch == quote else quote
        elif ch in "'\"":
            quote = ch
        elif ch in "([":
            depth += 1
        elif ch in ")]":
            depth -= 1
        elif ch == mark and depth == 0:
            yield i


def _split(text: str) -> list[str]:
    """``text`` split at its top-level commas (not inside brackets or quotes)."""
    cuts = [-1, *_top_level(text, ","), len(text)]
    parts = (text[a + 1 : b].strip() for a, b in itertools.pairwise(cuts))
    return [p for p in parts if p]


def _type_block_line(text: _Text, d: n.TypeDef) -> int:
    """The line of the ``TYPE`` keyword opening the block of ``d`` (1-based)."""
    opening = [m.start() for m in _TYPE.finditer(text.code, 0, text.offset(d.pos))]
    return text.code.count("\n", 0, opening[-1]) + 1 if opening else d.pos.line


def _data_type(parent: etree._Element, text: _Text, d: n.TypeDef) -> None:
    el = _sub(parent, "dataType", name=d.name)
    base = _sub(el, "baseType")
    start = text.offset(d.pos)
    if isinstance(d, n.EnumDef):
        enum = _sub(base, "enum")
        values = _sub(enum, "values")
        for name, expr in d.values:
            _sub(values, "value", name=name, value=_constant_text(expr) if expr else None)
        if d.base:
            _type(_sub(enum, "baseType"), d.base)
    elif isinstance(d, n.StructDef):
        struct = _sub(base, "struct")
        for f in d.fields:
            _variable(struct, text, f)
    else:
        body = text.code[start : text.statement_end(start)]
        type_text, _, init_text = body.split(":", 1)[1].partition(":=")
        _type(base, type_text.strip())
        if init_text.strip():
            _value(_sub(el, "initialValue"), init_text.strip())
    doc = text.comments_above(_type_block_line(text, d))
    if doc:
        _xhtml(el, "documentation", "\n".join(doc))


def _constant_text(expr: n.Expr) -> str:
    """ST text of an enumeration value: an integer literal, possibly negated."""
    if isinstance(expr, n.Unary) and expr.op == "-":
        return f"-{_constant_text(expr.operand)}"
    if isinstance(expr, n.Literal) and expr.kind == "int":
        return str(expr.value)
    raise StSyntaxError(
        "an enumeration value must be an integer literal in PLCopen XML",
        expr.pos.file,
        expr.pos.line,
        expr.pos.column,
    )


# ---- global variable lists and the task -------------------------------------------------
def _gvl(parent: etree._Element, text: _Text, block: n.GlobalBlock) -> None:
    constant = block.decls[0].constant if block.decls else False
    el = etree.SubElement(
        parent, _q("globalVars"), {"name": block.gvl, **({"constant": "true"} if constant else {})}
    )
    for d in block.decls:
        _variable(el, text, d)
    doc = text.comments_above(block.pos.line)
    if doc:
        _xhtml(el, "documentation", "\n".join(doc))


def _task(instances: etree._Element, program: str, cycle_ms: int) -> None:
    configs = _sub(instances, "configurations")
    resource = _sub(_sub(configs, "configuration", name="Config"), "resource", name="Resource")
    task = _sub(resource, "task", name="MainTask", interval=f"T#{cycle_ms}ms", priority="1")
    _sub(task, "pouInstance", name=program, typeName=program)
