"""What the PLCopen XML export and import share: namespaces, the schema, and validation.

A project is written in the ``tc6_0200`` namespace, as CODESYS V3 and Automation Builder
write and read it, although its content follows the TC6 XML schema v2.01 (``tc6_0201``);
:func:`validate` checks it against ``tc6_xml_v201.xsd`` with the namespace mapped.
"""

from __future__ import annotations

import copy
from functools import cache
from pathlib import Path

from lxml import etree

TC6_0200 = "http://www.plcopen.org/xml/tc6_0200"
TC6_0201 = "http://www.plcopen.org/xml/tc6_0201"
XHTML = "http://www.w3.org/1999/xhtml"
CODESYS_GLOBALVARS = "http://www.3s-software.com/plcopenxml/globalvars"
CODESYS_ATTRIBUTES = "http://www.3s-software.com/plcopenxml/attributes"
SCHEMA_FILE = Path(__file__).with_name("schema") / "tc6_xml_v201.xsd"

VAR_LISTS = {
    "VAR_INPUT": "inputVars",
    "VAR_OUTPUT": "outputVars",
    "VAR_IN_OUT": "inOutVars",
    "VAR": "localVars",
    "VAR_TEMP": "tempVars",
    "VAR_GLOBAL": "globalVars",
    "VAR_EXTERNAL": "externalVars",
}
"""ST section keyword → PLCopen variable list element."""
POU_TYPES = {"PROGRAM": "program", "FUNCTION_BLOCK": "functionBlock", "FUNCTION": "function"}
"""ST POU keyword → PLCopen ``pouType``."""
ELEMENTARY = (
    "BOOL", "BYTE", "WORD", "DWORD", "LWORD", "SINT", "INT", "DINT", "LINT", "USINT", "UINT",
    "UDINT", "ULINT", "REAL", "LREAL", "TIME", "DATE", "DT", "TOD",
)  # fmt: skip
"""The elementary types the schema names by an element of their own (``<REAL/>``)."""


@cache
def _schema() -> etree.XMLSchema:
    return etree.XMLSchema(etree.parse(str(SCHEMA_FILE)))


def validate(root: etree._Element) -> list[str]:
    """Errors of ``root`` (a ``project`` element, tc6_0200 or tc6_0201) against the TC6 XML
    v2.01 schema, as ``line: message``; empty if it is valid."""
    mapped = copy.deepcopy(root)
    if etree.QName(mapped).namespace == TC6_0200:
        for el in mapped.iter():
            if isinstance(el.tag, str) and etree.QName(el).namespace == TC6_0200:
                el.tag = etree.QName(TC6_0201, etree.QName(el).localname).text
        etree.cleanup_namespaces(mapped)
    schema = _schema()
    if schema.validate(mapped):
        return []
    return [f"{e.line}: {e.message}" for e in schema.error_log]
