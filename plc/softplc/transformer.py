"""Turns the lark parse tree into the AST of ``nodes.py``."""

from __future__ import annotations

from collections.abc import Callable

from lark import Token, Transformer, v_args

from . import nodes as n
from .errors import StSyntaxError
from .literals import parse_duration, parse_int, parse_real, parse_string


@v_args(meta=True)
class AstBuilder(Transformer):
    """Transformer for one source file.

    Parameters
    ----------
    file
        Name reported in positions.
    gvl
        Name given to the file's VAR_GLOBAL blocks.
    """

    def __init__(self, file: str, gvl: str) -> None:
        super().__init__()
        self.file = file
        self.gvl = gvl

    def _pos(self, meta) -> n.Pos:
        return n.Pos(self.file, getattr(meta, "line", 0), getattr(meta, "column", 0))

    def _tok(self, tok: Token) -> n.Pos:
        return n.Pos(self.file, tok.line, tok.column)

    # ---- POUs and declarations ------------------------------------------
    def start(self, meta, items):
        return items

    def _pou(self, kind, name, ret, sections, body, end):
        """A POU; refused at its name if its ``END_`` keyword is missing (the grammar lets
        a POU end where the next begins, so that this says which keyword)."""
        if end is None:
            raise StSyntaxError(f"{kind} {name} without END_{kind}", *_where(self._tok(name)))
        decls = [d for section in sections for d in section]
        return n.Pou(self._tok(name), kind, str(name), ret, decls, body)

    def program(self, meta, c):
        return self._pou("PROGRAM", c[0], None, c[1:-2], c[-2], c[-1])

    def function_block(self, meta, c):
        return self._pou("FUNCTION_BLOCK", c[0], None, c[1:-2], c[-2], c[-1])

    def function(self, meta, c):
        return self._pou("FUNCTION", c[0], c[1], c[2:-2], c[-2], c[-1])

    def global_block(self, meta, c):
        decls = c[0]
        for d in decls:
            if d.kind != "VAR_GLOBAL":
                raise StSyntaxError(
                    f"{d.kind} outside a POU (only VAR_GLOBAL)",
                    d.pos.file,
                    d.pos.line,
                    d.pos.column,
                )
        return n.GlobalBlock(self._pos(meta), self.gvl, decls)

    def var_section(self, meta, c):
        kind, qualifiers, decls = c[0], set(), []
        for item in c[1:]:
            if isinstance(item, str):
                qualifiers.add(item)
            else:
                decls.extend(item)
        for d in decls:
            d.kind, d.constant = kind, "CONSTANT" in qualifiers
        return decls

    def var_kind(self, meta, c):
        return str(c[0]).upper()

    def var_qualifier(self, meta, c):
        return str(c[0]).upper()

    def var_decl(self, meta, c):
        names = [t for t in c if isinstance(t, Token) and t.type == "IDENT"]
        rest = c[len(names) :]
        type_ref, init = rest[0], rest[1] if len(rest) > 1 else None
        return [n.VarDecl(self._tok(t), str(t), type_ref, init) for t in names]

    def named_type(self, meta, c):
        return n.NamedType(self._tok(c[0]), str(c[0]))

    def string_type(self, meta, c):
        return n.StringType(self._pos(meta), c[0] if c else None)

    def array_type(self, meta, c):
        return n.ArrayType(self._pos(meta), c[:-1], c[-1])

    def subrange(self, meta, c):
        return (c[0], c[1])

    def array_init(self, meta, c):
        items = [item if isinstance(item, tuple) else (1, item) for item in c]
        return n.ArrayInit(self._pos(meta), items)

    def repeat_item(self, meta, c):
        return (_decode(parse_int, c[0], self._tok(c[0])), c[1] if len(c) > 1 else None)

    def struct_init(self, meta, c):
        return n.StructInit(self._pos(meta), c)

    def field_init(self, meta, c):
        return (str(c[0]), c[1])

    def type_block(self, meta, c):
        return c

    def struct_def(self, meta, c):
        return n.StructDef(self._tok(c[0]), str(c[0]), [d for ds in c[1:] for d in ds])

    def enum_def(self, meta, c):
        values = [v for v in c[1:] if isinstance(v, tuple)]
        base = [str(t) for t in c[1:] if isinstance(t, Token)]
        return n.EnumDef(self._tok(c[0]), str(c[0]), values, base[0] if base else None)

    def enum_value(self, meta, c):
        return (str(c[0]), c[1] if len(c) > 1 else None)

    def alias_def(self, meta, c):
        return n.AliasDef(self._tok(c[0]), str(c[0]), c[1])

    # ---- statements -----------------------------------------------------
    def body(self, meta, c):
        return list(c)

    def assign_stmt(self, meta, c):
        return n.Assign(self._pos(meta), c[0], c[1])

    def call_stmt(self, meta, c):
        return n.CallStmt(self._pos(meta), c[0], [a for a in c[1:] if a is not None])

    def exit_stmt(self, meta, c):
        return n.Jump(self._pos(meta), "EXIT")

    def continue_stmt(self, meta, c):
        return n.Jump(self._pos(meta), "CONTINUE")

    def return_stmt(self, meta, c):
        return n.Jump(self._pos(meta), "RETURN")

    def empty_stmt(self, meta, c):
        return n.Empty(self._pos(meta))

    def if_stmt(self, meta, c):
        branches = [(c[0], c[1])]
        orelse: list = []
        for part in c[2:]:
            if part[0] == "ELSIF":
                branches.append((part[1], part[2]))
            else:
                orelse = part[1]
        return n.If(self._pos(meta), branches, orelse)

    def elsif_part(self, meta, c):
        return ("ELSIF", c[0], c[1])

    def else_part(self, meta, c):
        return ("ELSE", c[0])

    def case_stmt(self, meta, c):
        branches: list[n.CaseBranch] = []
        orelse: list = []
        for item in c[1:]:
            if isinstance(item, n.CaseBranch):
                branches.append(item)
            elif isinstance(item, tuple):
                orelse = item[1]
            elif not branches:
                raise StSyntaxError("statement before the first CASE label", *_where(item.pos))
            else:
                branches[-1].body.append(item)
        return n.Case(self._pos(meta), c[0], branches, orelse)

    def case_labels(self, meta, c):
        return n.CaseBranch(self._pos(meta), list(c))

    def case_label(self, meta, c):
        return (c[0], c[1] if len(c) > 1 else None)

    def signed_lit(self, meta, c):
        value = _decode(parse_int, c[-1], self._tok(c[-1]))
        return n.Literal(self._tok(c[0]), "int", -value if len(c) > 1 else value)

    def for_stmt(self, meta, c):
        var = n.Name(self._tok(c[0]), str(c[0]))
        step = c[3] if len(c) == 5 else None
        return n.For(self._pos(meta), var, c[1], c[2], step, c[-1])

    def while_stmt(self, meta, c):
        return n.While(self._pos(meta), c[0], c[1])

    def repeat_stmt(self, meta, c):
        return n.Repeat(self._pos(meta), c[0], c[1])

    # ---- expressions ----------------------------------------------------
    def binary(self, meta, c):
        op = str(c[1]).upper()
        return n.Binary(self._tok(c[1]), "AND" if op == "&" else op, c[0], c[2])

    def unary(self, meta, c):
        op = str(c[0]).upper()
        return c[1] if op == "+" else n.Unary(self._tok(c[0]), op, c[1])

    def call(self, meta, c):
        return n.Call(self._tok(c[0]), str(c[0]), [a for a in c[1:] if a is not None])

    def positional_arg(self, meta, c):
        return n.Arg(self._pos(meta), None, c[0])

    def input_arg(self, meta, c):
        return n.Arg(self._tok(c[0]), str(c[0]), c[1])

    def output_arg(self, meta, c):
        return n.Arg(self._tok(c[0]), str(c[0]), c[1], output=True)

    def name(self, meta, c):
        return n.Name(self._tok(c[0]), str(c[0]))

    def member(self, meta, c):
        return n.Member(self._tok(c[1]), c[0], str(c[1]))

    def index(self, meta, c):
        return n.Index(self._pos(meta), c[0], list(c[1:]))

    def literal(self, meta, c):
        tok = c[0]
        pos, text = self._tok(tok), str(tok)
        kind = tok.type
        if kind in ("INT_LIT", "BASED_LIT"):
            return n.Literal(pos, "int", _decode(parse_int, text, pos))
        if kind == "REAL_LIT":
            return n.Literal(pos, "real", parse_real(text))
        if kind in ("TRUE", "FALSE"):
            return n.Literal(pos, "bool", kind == "TRUE")
        if kind == "STRING_LIT":
            return n.Literal(pos, "string", _decode(parse_string, text, pos))
        return typed_literal(pos, text)


def typed_literal(pos: n.Pos, text: str) -> n.Literal:
    """A ``TYPE#value`` literal: a duration for ``T#``/``TIME#``, else a typed number."""
    prefix, body = text.split("#", 1)
    prefix = prefix.upper()
    try:
        if prefix in ("T", "TIME"):
            return n.Literal(pos, "time", parse_duration(body), "TIME")
        if body.isidentifier() and body.upper() not in ("TRUE", "FALSE"):
            return n.Literal(pos, "enum", body, prefix)
        if body.upper() in ("TRUE", "FALSE"):
            return n.Literal(pos, "bool", body.upper() == "TRUE", prefix)
        sign = -1 if body.startswith("-") else 1
        digits = body.lstrip("+-")
        if "#" not in digits and ("." in digits or "e" in digits.lower()):
            return n.Literal(pos, "real", sign * parse_real(digits), prefix)
        return n.Literal(pos, "int", sign * parse_int(digits), prefix)
    except ValueError:
        raise StSyntaxError(f"malformed literal '{text}'", *_where(pos)) from None


def _decode(parse: Callable[[str], object], text: str, pos: n.Pos) -> object:
    """``parse(text)``; a ValueError (``2#9``, ``16#_``, ``'$G'``) becomes an StSyntaxError."""
    try:
        return parse(str(text))
    except ValueError:
        raise StSyntaxError(f"malformed literal '{text}'", *_where(pos)) from None


def _where(pos: n.Pos) -> tuple[str, int, int]:
    return (pos.file, pos.line, pos.column)
