"""From ST sources to a compiled Python code object: parse, declare, generate, compile."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from types import CodeType

from . import nodes as n
from .codegen import Generator
from .dialects import DEFAULT_DIALECT, check_dialect
from .errors import StError
from .expressions import ExprCompiler
from .parser import parse_source
from .recursion import check_recursion
from .runtime import CODE_FILE, Faults
from .scope import Scope
from .source import Source
from .standard_names import check_declarations
from .symbols import Model, PouInfo, label


@dataclass(frozen=True)
class CompiledCode:
    """The result of compiling a project."""

    model: Model
    faults: Faults
    source: str
    code: CodeType


@cache
def _stdlib() -> tuple[n.Item, ...]:
    path = Path(__file__).with_name("stdlib.st")
    return tuple(parse_source(Source(str(path), "STDLIB", path.read_text(encoding="utf-8"))))


def attach_evaluator(model: Model, faults: Faults) -> None:
    """Give ``model`` its evaluator of constant expressions (array bounds, CONSTANTs)."""

    def evaluate(expr: n.Expr, pou: PouInfo | None) -> object:
        scope = Scope(model, pou, None)
        return ExprCompiler(scope, faults, label(pou), const_only=True).constant(expr).const

    model.evaluate = evaluate


def compile_sources(
    sources: list[Source],
    dialect: str = DEFAULT_DIALECT,
    parse: Callable[[Source], list[n.Item]] = parse_source,
) -> CompiledCode:
    """Parse (with ``parse``), check and compile ``sources`` (plus the standard function
    blocks), typing untyped real literals as ``dialect`` does (see :mod:`.dialects`)."""
    user: list[n.Item] = []
    for src in sources:
        user.extend(parse(src))
    check_declarations(user)
    model = Model([*_stdlib(), *user])
    model.dialect = check_dialect(dialect)
    faults = Faults()
    attach_evaluator(model, faults)
    generator = Generator(model, faults)
    source = generator.generate()
    check_recursion(model)
    for number, origin in enumerate(generator.out.origins, start=1):
        if origin is not None:
            faults.lines[number] = origin
    try:
        code = compile(source, CODE_FILE, "exec")
    except SyntaxError as exc:  # a Python limit: nesting of parentheses, blocks, indentation
        origin = faults.lines.get(exc.lineno or 0)
        where = (origin[0].file, origin[0].line, origin[0].column) if origin else ()
        raise StError(f"too complex for the soft-PLC: {exc.msg}", *where) from None
    return CompiledCode(model, faults, source, code)
