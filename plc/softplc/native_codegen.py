"""Translation of the compiled backend's numba module into C, statement for statement.

The numba module (:mod:`.numba_codegen`) is already code over the flat state: int64, float64
and bool scalars, the slot arrays ``F``, ``K`` and ``B``, and the helpers of
:mod:`.numba_helpers`, whose twins are in ``native_helpers.c``. This module reads that
code with :mod:`ast` and writes the same operations in C, with the types numba infers:

- a name's type is the unification of every value it is given (bool < int64 < float64, as
  numba unifies them); a FUNCTION's parameters unify over its call sites;
- C's operands and arguments are unordered, Python's run left to right: where two of them
  could touch the state and one could change it (a call), they are bound to locals in
  Python's order first (a GCC statement expression);
- ``for x in range(...)`` counts its length as Python's range does, and its ``else`` runs
  unless the loop broke.

Anything else (a construct the generator does not emit today) raises
:class:`NotTranslatableError`, and the numba code runs instead.
"""

from __future__ import annotations

import ast
from dataclasses import dataclass, field

BOOL, INT, FLOAT, RANGE = "b", "i", "f", "r"
_RANK = {BOOL: 0, INT: 1, FLOAT: 2}
CTYPE = {BOOL: "bool", INT: "int64_t", FLOAT: "double", RANGE: "dphil_range"}
_STATE = {"F": FLOAT, "K": INT, "B": BOOL}
_INT64_MAX = (1 << 63) - 1
_UNSEEN = object()

_HELPERS: dict[str, tuple[str | None, str]] = {
    "_r32": (FLOAT, "f"),
    "_fdiv": (FLOAT, "Kiff"),
    "_pow": (FLOAT, "Kiff"),
    "_math": (FLOAT, "Kiif"),
    "_idivs": (INT, "Kiii"),
    "_idiv": (INT, "Kiii"),
    "_imod": (INT, "Kiii"),
    "_round": (INT, "Kif"),
    "_trunc": (INT, "Kif"),
    "_shl": (INT, "Kiii"),
    "_shr": (INT, "Kiii"),
    "_step": (INT, "Kii"),
    "_ix1": (INT, "Kiiiii"),
    "_ix2": (INT, "Kiiiiiiiii"),
    "_ix3": (INT, "Kiiiiiiiiiiiii"),
    "_forck": (None, "Kiiii"),
    "_copy": (None, "FKBiii"),
    "_tick": (None, "FKii"),
}
"""The helpers of ``native_helpers.c`` by name: their result type (None: a statement) and
their parameters (``F``, ``K``, ``B``: a state array; ``i`` int64, ``f`` float64)."""
_PURE = {"_r32", "abs", "len", "_pmin", "_pmax", "range"}
"""Calls that neither fault nor touch the state."""
_ARITH = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*"}
_BITS = {ast.BitAnd: "&", ast.BitOr: "|", ast.BitXor: "^"}
_COMPARE = {ast.Eq: "==", ast.NotEq: "!=", ast.Lt: "<", ast.LtE: "<=", ast.Gt: ">", ast.GtE: ">="}


class NotTranslatableError(Exception):
    """Generated code the C translation does not take (the numba code runs instead)."""


def unify(a: str | None, b: str | None) -> str | None:
    """numba's unification of two scalar types (None: not known yet)."""
    if a is None or b is None:
        return a or b
    if RANGE in (a, b):
        if a != b:
            raise NotTranslatableError("a range and a number in one name")
        return a
    return a if _RANK[a] >= _RANK[b] else b


@dataclass
class Expr:
    """A C expression: its code, its type, whether it may fault or change the state
    (``effects``) and whether it reads the state (``stable`` False)."""

    code: str
    type: str | None
    effects: bool = False
    stable: bool = True


@dataclass
class Function:
    """What is known of a generated function: its parameters' and locals' types."""

    node: ast.FunctionDef
    params: list[str]
    types: dict[str, str | None] = field(default_factory=dict)
    result: str | None = None

    @property
    def is_body(self) -> bool:
        """An FB or PROGRAM body (``F, K, B, s``), which returns nothing."""
        return not self.node.name.startswith("F_")


class Translator:
    """The C of one generated numba module.

    Parameters
    ----------
    source
        The module's Python source.
    """

    def __init__(self, source: str) -> None:
        tree = ast.parse(source)
        self.constants: dict[str, tuple[str, str]] = {}
        self.functions: dict[str, Function] = {}
        for node in tree.body:
            if isinstance(node, ast.FunctionDef):
                params = [a.arg for a in node.args.args]
                fn = Function(node, params)
                for p in params[:3]:
                    fn.types[p] = "state"
                self.functions[node.name] = fn
            elif isinstance(node, ast.Assign) and isinstance(node.value, ast.Constant):
                (target,) = node.targets
                value = node.value.value
                if not isinstance(value, int) or isinstance(value, bool):
                    raise NotTranslatableError(f"module constant {ast.unparse(node)}")
                self.constants[target.id] = (INT, str(value))
            elif not isinstance(node, ast.ImportFrom):
                raise NotTranslatableError(f"module statement {ast.unparse(node)[:60]}")
        self.module_constants = dict(self.constants)
        self.constants["_INF"] = (FLOAT, "INFINITY")
        self.constants["_NAN"] = (FLOAT, "NAN")
        self._memo: dict[ast.expr, str | None] | None = None
        self._infer()
        self._memo = {}

    # ---- types ----------------------------------------------------------------
    def _infer(self) -> None:
        """Types to a fixed point: a function's locals from its values, its parameters
        from its call sites, its result from its returns."""
        for fn in self.functions.values():
            if fn.is_body:
                fn.types["s"] = INT
        for _ in range(64):
            before = self._snapshot()
            for fn in self.functions.values():
                self._fn = fn
                for stmt in ast.walk(fn.node):
                    self._infer_stmt(fn, stmt)
            if self._snapshot() == before:
                break
        else:
            raise NotTranslatableError("types did not settle")

    def _reachable(self, exports: list[str]) -> list[Function]:
        """The functions the PROGRAM bodies ``exports`` call, in the module's order (numba
        compiles only those; an unused FUNCTION's parameters have no type)."""
        seen: set[str] = set()
        todo = list(exports)
        while todo:
            name = todo.pop()
            if name in seen:
                continue
            seen.add(name)
            for node in ast.walk(self.functions[name].node):
                call = isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
                if call and node.func.id in self.functions:
                    todo.append(node.func.id)
        return [fn for name, fn in self.functions.items() if name in seen]

    def _snapshot(self) -> tuple:
        return tuple((tuple(f.types.items()), f.result) for f in self.functions.values())

    def _set(self, fn: Function, name: str, typ: str | None) -> None:
        fn.types[name] = unify(fn.types.get(name), typ)

    def _infer_stmt(self, fn: Function, stmt: ast.AST) -> None:
        if isinstance(stmt, ast.Assign):
            (target,) = stmt.targets
            if isinstance(target, ast.Name):
                self._set(fn, target.id, self.type_of(stmt.value))
        elif isinstance(stmt, ast.AugAssign) and isinstance(stmt.target, ast.Name):
            self._set(fn, stmt.target.id, self.type_of(stmt.value))
        elif isinstance(stmt, ast.For) and isinstance(stmt.target, ast.Name):
            self._set(fn, stmt.target.id, INT)
        elif isinstance(stmt, ast.Return) and stmt.value is not None:
            fn.result = unify(fn.result, self.type_of(stmt.value))
        elif isinstance(stmt, ast.Call) and isinstance(stmt.func, ast.Name):
            callee = self.functions.get(stmt.func.id)
            if callee is not None and not callee.is_body:
                for param, arg in zip(callee.params[3:], stmt.args[3:], strict=True):
                    typ = self.type_of(arg)
                    have = callee.types.get(param)
                    if None not in (typ, have) and typ != have:
                        # numba would compile the FUNCTION once per argument type
                        raise NotTranslatableError(
                            f"{stmt.func.id} called with a {typ} and a {have} {param}"
                        )
                    self._set(callee, param, typ)

    def type_of(self, node: ast.expr) -> str | None:
        """The numba type of an expression (None: not known yet); once the types have
        settled, each node's is kept."""
        memo = self._memo
        if memo is None:
            return self._type_of(node)
        found = memo.get(node, _UNSEEN)
        if found is _UNSEEN:
            found = memo[node] = self._type_of(node)
        return found

    def _type_of(self, node: ast.expr) -> str | None:
        fn = self._fn
        if isinstance(node, ast.Constant):
            return _constant(node.value)[0]
        if isinstance(node, ast.Name):
            if node.id in self.constants:
                return self.constants[node.id][0]
            return fn.types.get(node.id)
        if isinstance(node, ast.Subscript):
            if isinstance(node.value, ast.Tuple):
                return _fold(unify, (self.type_of(e) for e in node.value.elts))
            return _STATE[_state_name(node.value)]
        if isinstance(node, ast.Attribute):
            return INT
        if isinstance(node, ast.BinOp):
            a, b = self.type_of(node.left), self.type_of(node.right)
            if a is None or b is None:
                return None
            if type(node.op) in _BITS:
                return BOOL if a == b == BOOL else INT
            if isinstance(node.op, ast.Div):
                return FLOAT
            return unify(unify(a, b), INT)
        if isinstance(node, ast.UnaryOp):
            if isinstance(node.op, ast.Not):
                return BOOL
            if _smallest_int64(node):
                return INT
            return unify(self.type_of(node.operand), INT)
        if isinstance(node, ast.BoolOp):
            return BOOL
        if isinstance(node, ast.Compare):
            return BOOL
        if isinstance(node, ast.IfExp):
            return unify(self.type_of(node.body), self.type_of(node.orelse))
        if isinstance(node, ast.Call):
            name = _callee(node)
            if name in self.functions:
                return self.functions[name].result
            if name in ("_pmin", "_pmax"):
                return _fold(unify, (self.type_of(a) for a in node.args))
            if name == "abs":
                return unify(self.type_of(node.args[0]), INT)
            if name == "len":
                return INT
            if name == "range":
                return RANGE
            if name in _HELPERS:
                return _HELPERS[name][0]
        raise NotTranslatableError(f"expression {ast.unparse(node)[:60]}")

    # ---- code ----------------------------------------------------------------------
    def units(self, tick_work: int, exports: list[str]) -> list[str]:
        """The C library as translation units: first the scans' unit, with
        ``int dphil_scan_<P>(F, K, B, s)`` for each PROGRAM body ``P`` of ``exports`` (0, or
        the code of the fault that ended the scan) and the frame I/O, then one unit per
        function. Each unit starts with the helpers, the constants and every function's
        prototype, so a unit's text changes only with its function or a signature: an edit
        to one POU compiles one unit again."""
        for name in exports:
            if name not in self.functions or not self.functions[name].is_body:
                raise NotTranslatableError(f"no PROGRAM body {name}")
        used = self._reachable(exports)
        for fn in used:
            for name, typ in fn.types.items():
                if typ is None:
                    raise NotTranslatableError(f"the type of {name} in {fn.node.name}")
        header = [f"#define DPHIL_TICK_WORK {tick_work}", '#include "native_helpers.c"']
        for name, (typ, code) in self.module_constants.items():
            header.append(f"static const {CTYPE[typ]} {name} = {code};")
        header += [self._prototype(fn) + ";" for fn in used]
        scans = [*header, '#include "native_frames.c"', "__thread jmp_buf dphil_unwind;"]
        for name in exports:
            scans += [
                f"int dphil_scan_{name}(double *F, int64_t *K, bool *B, int64_t s) {{",
                "    int code = setjmp(dphil_unwind);",
                "    if (code) return code;",
                f"    {name}(F, K, B, s);",
                "    return 0;",
                "}",
            ]
        units = [scans] + [[*header, *FunctionWriter(self, fn).lines()] for fn in used]
        return ["\n".join(unit) + "\n" for unit in units]

    def _prototype(self, fn: Function) -> str:
        params = ["double *F", "int64_t *K", "bool *B"]
        params += [f"{CTYPE[fn.types[p]]} {p}" for p in fn.params[3:]]
        result = "void" if fn.is_body or fn.result is None else CTYPE[fn.result]
        return f"{result} {fn.node.name}({', '.join(params)})"


class FunctionWriter:
    """The C definition of one generated function."""

    def __init__(self, translator: Translator, fn: Function) -> None:
        self.tr = translator
        self.fn = fn
        self.out: list[str] = []
        self._temps = 0
        self._loops: list[str | None] = []  # the break label of each enclosing loop

    def lines(self) -> list[str]:
        fn = self.fn
        self.tr._fn = fn
        self.out.append(self.tr._prototype(fn) + " {")
        for name, typ in fn.types.items():
            if name not in fn.params:
                zero = "{0, 0, 0, 0}" if typ == RANGE else "0"
                self.out.append(f"    {CTYPE[typ]} {name} = {zero};")
        self.block(fn.node.body, 1)
        self.out.append("}")
        return self.out

    def temp(self) -> str:
        self._temps += 1
        return f"_c{self._temps}"

    # ---- statements --------------------------------------------------------------
    def block(self, body: list[ast.stmt], depth: int) -> None:
        for stmt in body:
            self.stmt(stmt, depth)

    def emit(self, depth: int, text: str) -> None:
        self.out.append("    " * depth + text)

    def stmt(self, s: ast.stmt, depth: int) -> None:
        if isinstance(s, ast.Assign):
            (target,) = s.targets
            self.assign(target, s.value, depth)
        elif isinstance(s, ast.AugAssign):
            self.augassign(s, depth)
        elif isinstance(s, ast.Expr):
            self.emit(depth, self.expr(s.value).code + ";")
        elif isinstance(s, ast.If):
            self.emit(depth, f"if ({self.expr(s.test).code}) {{")
            self.block(s.body, depth + 1)
            if s.orelse:
                self.emit(depth, "} else {")
                self.block(s.orelse, depth + 1)
            self.emit(depth, "}")
        elif isinstance(s, ast.While):
            self.loop(s, depth, f"while ({self.expr(s.test).code}) {{", None)
        elif isinstance(s, ast.For):
            self.for_loop(s, depth)
        elif isinstance(s, ast.Break):
            label = self._loops[-1]
            self.emit(depth, "break;" if label is None else f"goto {label};")
        elif isinstance(s, ast.Continue):
            self.emit(depth, "continue;")
        elif isinstance(s, ast.Pass):
            pass
        elif isinstance(s, ast.Return):
            if s.value is None:
                self.emit(depth, "return;")
            else:
                self.emit(depth, f"return {self.expr(s.value).code};")
        else:
            raise NotTranslatableError(f"statement {ast.unparse(s)[:60]}")

    def assign(self, target: ast.expr, value: ast.expr, depth: int) -> None:
        v = self.expr(value)
        if isinstance(target, ast.Name):
            self.emit(depth, f"{target.id} = {v.code};")
            return
        if not isinstance(target, ast.Subscript):
            raise NotTranslatableError(f"assignment to {ast.unparse(target)}")
        array = _state_name(target.value)
        index = self.expr(target.slice)
        if index.stable or v.stable:
            self.emit(depth, f"{array}[{index.code}] = {v.code};")
        else:  # Python evaluates the value before the index
            t = self.temp()
            self.emit(depth, f"{{ {CTYPE[v.type]} {t} = {v.code}; {array}[{index.code}] = {t}; }}")

    def augassign(self, s: ast.AugAssign, depth: int) -> None:
        op = _ARITH.get(type(s.op)) or _BITS.get(type(s.op))
        if op is None:
            raise NotTranslatableError(f"statement {ast.unparse(s)[:60]}")
        v = self.expr(s.value)
        if isinstance(s.target, ast.Name):
            self.emit(depth, f"{s.target.id} = {s.target.id} {op} ({v.code});")
            return
        array = _state_name(s.target.value)
        index = self.expr(s.target.slice)
        if v.stable and index.stable:
            self.emit(depth, f"{array}[{index.code}] {op}= {v.code};")
            return
        i, old, t = self.temp(), self.temp(), self.temp()
        typ = CTYPE[_STATE[array]]
        self.emit(
            depth,
            f"{{ int64_t {i} = {index.code}; {typ} {old} = {array}[{i}]; "
            f"{CTYPE[v.type]} {t} = {v.code}; {array}[{i}] = {old} {op} {t}; }}",
        )

    def loop(self, s: ast.While | ast.For, depth: int, head: str, index_line: str | None) -> None:
        label = self.temp() + "_broke" if s.orelse else None
        self._loops.append(label)
        self.emit(depth, head)
        if index_line is not None:
            self.emit(depth + 1, index_line)
        self.block(s.body, depth + 1)
        self.emit(depth, "}")
        self._loops.pop()
        if s.orelse:
            self.block(s.orelse, depth)
            self.emit(depth, f"{label}: ;")

    def for_loop(self, s: ast.For, depth: int) -> None:
        if not isinstance(s.target, ast.Name):
            raise NotTranslatableError(f"loop {ast.unparse(s.target)}")
        rng = self.expr(s.iter)
        if rng.type != RANGE:
            raise NotTranslatableError(f"loop over {ast.unparse(s.iter)}")
        r, i = self.temp(), self.temp()
        self.emit(depth, f"{{ dphil_range {r} = {rng.code};")
        head = f"for (int64_t {i} = 0; {i} < {r}.len; {i}++) {{"
        self.loop(s, depth, head, f"{s.target.id} = {r}.start + {i} * {r}.step;")
        self.emit(depth, "}")

    # ---- expressions -------------------------------------------------------------
    def expr(self, node: ast.expr) -> Expr:
        typ = self.tr.type_of(node)
        if isinstance(node, ast.Constant):
            return Expr(_constant(node.value)[1], typ)
        if isinstance(node, ast.Name):
            if node.id in self.tr.constants:
                return Expr(self.tr.constants[node.id][1], typ)
            return Expr(node.id, typ)
        if isinstance(node, ast.Subscript):
            if isinstance(node.value, ast.Tuple):
                return self.mux(node, typ)
            index = self.expr(node.slice)
            code = f"{_state_name(node.value)}[{index.code}]"
            return Expr(code, typ, index.effects, stable=False)
        if isinstance(node, ast.Attribute):
            if node.attr not in ("start", "stop", "step"):
                raise NotTranslatableError(f"attribute {node.attr}")
            return Expr(f"{self.expr(node.value).code}.{node.attr}", INT)
        if isinstance(node, ast.BinOp):
            return self.binop(node, typ)
        if isinstance(node, ast.UnaryOp):
            if _smallest_int64(node):
                return Expr("INT64_MIN", INT)
            operand = self.expr(node.operand)
            if isinstance(node.op, ast.Not):
                return Expr(f"(!{operand.code})", BOOL, operand.effects, operand.stable)
            if isinstance(node.op, ast.USub):
                return Expr(f"(-{_widen(operand, typ)})", typ, operand.effects, operand.stable)
            if isinstance(node.op, ast.Invert) and operand.type == INT:
                return Expr(f"(~{operand.code})", INT, operand.effects, operand.stable)
            raise NotTranslatableError(f"operator {ast.unparse(node)[:60]}")
        if isinstance(node, ast.BoolOp):
            values = [self.expr(v) for v in node.values]
            if any(v.type != BOOL for v in values):
                raise NotTranslatableError(f"and/or of non-BOOL {ast.unparse(node)[:60]}")
            op = " && " if isinstance(node.op, ast.And) else " || "
            return _joined(f"({op.join(v.code for v in values)})", BOOL, values)
        if isinstance(node, ast.Compare):
            return self.compare(node)
        if isinstance(node, ast.IfExp):
            test, a, b = self.expr(node.test), self.expr(node.body), self.expr(node.orelse)
            code = f"({test.code} ? {_widen(a, typ)} : {_widen(b, typ)})"
            return _joined(code, typ, [test, a, b])
        if isinstance(node, ast.Call):
            return self.call(node, typ)
        raise NotTranslatableError(f"expression {ast.unparse(node)[:60]}")

    def ordered(self, parts: list[Expr]) -> tuple[list[str], str]:
        """The codes of ``parts`` to use in one C expression, and the bindings (a
        statement-expression prefix) that evaluate them in Python's order first where C's
        order could change the result."""
        unstable = sum(not p.stable for p in parts)
        if unstable < 2 or not any(p.effects for p in parts):
            return [p.code for p in parts], ""
        codes, binds = [], []
        for p in parts:
            if p.stable and not p.effects:
                codes.append(p.code)
            else:
                t = self.temp()
                binds.append(f"{CTYPE[p.type]} {t} = {p.code};")
                codes.append(t)
        return codes, " ".join(binds)

    def binop(self, node: ast.BinOp, typ: str) -> Expr:
        a, b = self.expr(node.left), self.expr(node.right)
        (ca, cb), binds = self.ordered([a, b])
        op = type(node.op)
        if op in _ARITH:
            code = f"({_cast(ca, a.type, typ)} {_ARITH[op]} {_cast(cb, b.type, typ)})"
        elif op in _BITS and FLOAT not in (a.type, b.type):
            code = f"({ca} {_BITS[op]} {cb})"
        elif op in (ast.FloorDiv, ast.Mod) and a.type != FLOAT and b.type != FLOAT:
            raise NotTranslatableError(f"an unchecked integer division {ast.unparse(node)}")
        else:
            raise NotTranslatableError(f"operator {ast.unparse(node)[:60]}")
        return _wrapped(code, binds, typ, [a, b])

    def compare(self, node: ast.Compare) -> Expr:
        parts = [self.expr(node.left), *(self.expr(c) for c in node.comparators)]
        if len(node.ops) == 1:
            (ca, cb), binds = self.ordered(parts)
            code = f"({ca} {_COMPARE[type(node.ops[0])]} {cb})"
            return _wrapped(code, binds, BOOL, parts)
        # a < b < c: b once, c only where a < b (Python's chain)
        if any(p.effects for p in parts):
            raise NotTranslatableError(f"a chained comparison with calls {ast.unparse(node)}")
        terms = []
        for op, left, right in zip(node.ops, parts, parts[1:], strict=False):
            terms.append(f"({left.code} {_COMPARE[type(op)]} {right.code})")
        return _joined(f"({' && '.join(terms)})", BOOL, parts)

    def mux(self, node: ast.Subscript, typ: str) -> Expr:
        """``(a, b, c,)[k]``: every element, then the selector, in order."""
        parts = [self.expr(e) for e in node.value.elts]
        k = self.expr(node.slice)
        names = [self.temp() for _ in parts]
        sel = self.temp()
        binds = [f"{CTYPE[typ]} {n} = {_widen(p, typ)};" for n, p in zip(names, parts, strict=True)]
        binds.append(f"int64_t {sel} = {k.code};")
        pick = names[-1]
        for i in range(len(names) - 2, -1, -1):
            pick = f"({sel} == {i} ? {names[i]} : {pick})"
        return Expr(f"({{ {' '.join(binds)} {pick}; }})", typ, True, stable=False)

    def call(self, node: ast.Call, typ: str | None) -> Expr:
        name = _callee(node)
        args = [self.expr(a) for a in node.args]
        if name == "range":
            codes, binds = self.ordered(args)
            if len(codes) == 2:
                codes.append("1")
            code = f"_range({', '.join(codes)})"
            return _wrapped(code, binds, RANGE, args)
        if name == "len":
            return Expr(f"{args[0].code}.len", INT, args[0].effects, args[0].stable)
        if name == "abs":
            (a,) = args
            fn = "fabs" if a.type == FLOAT else "_iabs"
            return Expr(f"{fn}({a.code})", typ, a.effects, a.stable)
        codes, binds = self.ordered(args)
        if name == "_r32":
            fn = "_r32" if args[0].type == FLOAT else "_r32i"
            return _wrapped(f"{fn}({codes[0]})", binds, FLOAT, args)
        if name in ("_pmin", "_pmax"):
            if typ == BOOL:
                raise NotTranslatableError(f"{name} of BOOLs")
            suffix = "_d" if typ == FLOAT else "_i"
            widened = [_cast(c, a.type, typ) for c, a in zip(codes, args, strict=True)]
            return _wrapped(f"{name}{suffix}({', '.join(widened)})", binds, typ, args)
        callee = self.tr.functions.get(name)
        if callee is not None:
            if not callee.is_body:
                params = callee.params[3:]
                codes[3:] = [
                    _cast(c, a.type, callee.types[p])
                    for c, a, p in zip(codes[3:], args[3:], params, strict=True)
                ]
        elif name in _HELPERS:
            kinds = _HELPERS[name][1]
            if len(kinds) != len(args):
                raise NotTranslatableError(f"{name} with {len(args)} arguments")
            for kind, a in zip(kinds, args, strict=True):
                if kind == "i" and a.type not in (INT, BOOL):
                    raise NotTranslatableError(f"a {a.type} argument of {name}")
        else:
            raise NotTranslatableError(f"a call of {name}")
        code = f"{name}({', '.join(codes)})"
        return Expr(f"({{ {binds} {code}; }})" if binds else code, typ, True, stable=False)


def _callee(node: ast.Call) -> str:
    if not isinstance(node.func, ast.Name):
        raise NotTranslatableError(f"a call of {ast.unparse(node.func)}")
    return node.func.id


def _state_name(node: ast.expr) -> str:
    if not isinstance(node, ast.Name) or node.id not in _STATE:
        raise NotTranslatableError(f"a subscript of {ast.unparse(node)}")
    return node.id


def _constant(value: object) -> tuple[str, str]:
    if isinstance(value, bool):
        return BOOL, "1" if value else "0"
    if isinstance(value, int):
        if not -_INT64_MAX <= value <= _INT64_MAX:
            raise NotTranslatableError(f"integer constant {value}")
        return INT, f"INT64_C({value})"
    if isinstance(value, float):
        text = repr(value)
        if text in ("inf", "-inf", "nan"):
            raise NotTranslatableError(f"float constant {text}")
        return FLOAT, text if ("." in text or "e" in text) else text + ".0"
    raise NotTranslatableError(f"constant {value!r}")


def _smallest_int64(node: ast.UnaryOp) -> bool:
    """``-9223372036854775808``: the Python backend's LINT#-9223372036854775808."""
    operand = node.operand
    return (
        isinstance(node.op, ast.USub)
        and isinstance(operand, ast.Constant)
        and type(operand.value) is int
        and operand.value == _INT64_MAX + 1
    )


def _cast(code: str, have: str | None, want: str | None) -> str:
    """``code`` converted from ``have`` to ``want`` where C would not do it alike."""
    if want == FLOAT and have != FLOAT:
        return f"(double)({code})"
    if want == INT and have == BOOL:
        return f"(int64_t)({code})"
    return code


def _widen(e: Expr, typ: str | None) -> str:
    return _cast(e.code, e.type, typ)


def _fold(fn, values):
    result = None
    for v in values:
        result = fn(result, v)
    return result


def _joined(code: str, typ: str | None, parts: list[Expr]) -> Expr:
    return Expr(code, typ, any(p.effects for p in parts), all(p.stable for p in parts))


def _wrapped(code: str, binds: str, typ: str | None, parts: list[Expr]) -> Expr:
    """``code`` after ``binds`` (if any), with its parts' effects."""
    if binds:
        code = f"({{ {binds} {code}; }})"
    return _joined(code, typ, parts)
