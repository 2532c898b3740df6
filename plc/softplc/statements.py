"""Compilation of ST statements to Python lines, with per-block operation counts."""

from __future__ import annotations

from . import iectypes as t
from . import nodes as n
from .builtins import compile_call
from .emitter import Emitter
from .errors import StNameError, StTypeError
from .expressions import WORD, ExprCompiler, Target, Value, describe, op_class, wrap_code
from .symbols import PouInfo, error_at, key


class StatementCompiler:
    """Emits the statements of one POU body.

    Parameters
    ----------
    expr
        The expression compiler of the body (its ``ops`` counts the current block).
    out
        Where the lines go.
    return_code
        The Python ``return`` statement for RETURN.
    """

    def __init__(self, expr: ExprCompiler, out: Emitter, return_code: str) -> None:
        self.expr = expr
        self.out = out
        self.return_code = return_code
        self._loops = 0

    def block(self, stmts: list[n.Stmt], indent: int, extra: int = 0) -> None:
        """A straight-line block, counting its operations once per execution.

        ``extra`` adds operations executed with each run of the block (loop overhead).
        """
        counter = self.out.reserve(indent)
        saved, self.expr.ops = self.expr.ops, extra
        for s in stmts:
            self.statement(s, indent)
        ops, self.expr.ops = self.expr.ops, saved
        if ops:
            self.out.fill(counter, f"_OPS += {ops}")
        elif self.out.last == counter:
            self.out.fill(counter, "pass")

    def statement(self, s: n.Stmt, indent: int) -> None:
        self.out.origin = s.pos
        if isinstance(s, n.Assign):
            self._assign(s, indent)
        elif isinstance(s, n.CallStmt):
            self._call(s, indent)
        elif isinstance(s, n.If):
            self._if(s, indent)
        elif isinstance(s, n.Case):
            self._case(s, indent)
        elif isinstance(s, n.For):
            self._for(s, indent)
        elif isinstance(s, n.While):
            self._while(s, indent)
        elif isinstance(s, n.Repeat):
            self._repeat(s, indent)
        elif isinstance(s, n.Jump):
            self._jump(s, indent)

    # ---- simple statements ----------------------------------------------------
    def _assign(self, s: n.Assign, indent: int) -> None:
        target = self.expr.target(s.target)
        value = self.expr.value(s.value)
        self.store(target, value, s.value.pos, indent)

    def store(self, target: Target, value: Value, pos: n.Pos, indent: int) -> None:
        """``target := value`` with the IEC conversion rules."""
        base = t.base_of(target.type)
        if isinstance(base, t.PouType):
            raise error_at(StTypeError, f"cannot assign to the instance '{target.name}'", pos)
        self.expr.ops += op_class(base)
        if isinstance(base, (t.ArrayType, t.StructType)):
            if value.type != target.type:
                raise error_at(
                    StTypeError, f"cannot assign {value.type} to {target.type} '{target.name}'", pos
                )
            self.out.line(indent, f"_assign({target.code}, {value.code})")
            return
        code = self.expr.coerce(value, target.type, pos, f"'{target.name}'")
        self.out.line(indent, f"{target.code} = {code}")

    def _jump(self, s: n.Jump, indent: int) -> None:
        if s.kind == "RETURN":
            self.out.line(indent, self.return_code)
            return
        if not self._loops:
            raise error_at(StTypeError, f"{s.kind} outside a loop", s.pos)
        self.out.line(indent, "break" if s.kind == "EXIT" else "continue")

    def _call(self, s: n.CallStmt, indent: int) -> None:
        target = s.target
        if isinstance(target, n.Name):
            try:
                sym = self.expr.scope.lookup(target.name, target.pos)
            except StNameError:
                sym = None
            if sym is None or (isinstance(sym, PouInfo) and sym.kind == "FUNCTION"):
                call = n.Call(target.pos, target.name, s.args)
                self.out.line(indent, compile_call(self.expr, call).code)
                return
            if isinstance(sym, PouInfo) and sym.kind == "PROGRAM":
                self._bind(f"prg_{key(sym.name)}", sym, s, indent)
                return
        inst = self.expr.value(target)
        typ = t.base_of(inst.type)
        if not isinstance(typ, t.PouType):
            raise error_at(
                StTypeError, f"'{describe(target)}' of type {typ} cannot be called", s.pos
            )
        self._bind(inst.code, typ.pou, s, indent)

    def _bind(self, code: str, pou: PouInfo, s: n.CallStmt, indent: int) -> None:
        """An FB (or PROGRAM) call: inputs, the body, then outputs."""
        inst = code
        if not code.isidentifier():  # bind a computed instance (array element, member) once
            inst = self.expr.temp()
            self.out.line(indent, f"{inst} = {code}")
        after = []
        for arg in s.args:
            var = pou.vars.get(key(arg.name)) if arg.name else None
            if arg.name is None:
                raise error_at(StTypeError, f"call of {pou.name} needs named parameters", arg.pos)
            if var is None or var.kind not in ("VAR_INPUT", "VAR_OUTPUT", "VAR_IN_OUT"):
                raise error_at(StTypeError, f"{pou.name} has no parameter '{arg.name}'", arg.pos)
            typ = self.expr.model.var_type(var)
            member = Target(f"{inst}.{var.py}", typ, f"{describe(s.target)}.{var.name}")
            if arg.output != (var.kind == "VAR_OUTPUT"):
                arrow = "=>" if var.kind == "VAR_OUTPUT" else ":="
                raise error_at(StTypeError, f"parameter '{arg.name}' needs {arrow}", arg.pos)
            if var.kind == "VAR_OUTPUT":
                after.append((self.expr.target(arg.value), Value(member.code, typ), arg.pos))
            elif var.kind == "VAR_IN_OUT":
                ref = self.expr.target(arg.value)
                if ref.type != typ:
                    raise error_at(
                        StTypeError,
                        f"VAR_IN_OUT '{var.name}' needs a {typ}, not {ref.type}",
                        arg.pos,
                    )
                self.out.line(indent, f"{member.code} = {ref.code}")
                if isinstance(t.base_of(typ), t.Elementary):
                    after.append((ref, Value(member.code, typ), arg.pos))
            else:
                self.store(member, self.expr.value(arg.value), arg.value.pos, indent)
        passed = {key(a.name) for a in s.args}
        for var in pou.vars.values():
            if var.kind == "VAR_IN_OUT" and key(var.name) not in passed:
                raise error_at(
                    StTypeError, f"VAR_IN_OUT '{var.name}' of {pou.name} must be given", s.pos
                )
        self.expr.ops += WORD
        self.out.line(indent, f"{inst}.body()")
        for target, value, pos in after:
            self.store(target, value, pos, indent)

    # ---- control flow -------------------------------------------------------------
    def _if(self, s: n.If, indent: int) -> None:
        for i, (cond, body) in enumerate(s.branches):
            self.out.origin = cond.pos
            code = self.expr.condition(cond, "IF condition")
            self.out.line(indent, f"{'if' if i == 0 else 'elif'} {code}:")
            self.block(body, indent + 1)
        if s.orelse:
            self.out.line(indent, "else:")
            self.block(s.orelse, indent + 1)

    def _case(self, s: n.Case, indent: int) -> None:
        sel = self.expr.value(s.selector)
        if not t.is_kind(sel.type, "int"):
            raise error_at(StTypeError, f"CASE selector must be an integer, not {sel.type}", s.pos)
        var = sel.code
        if not var.replace(".", "_").isidentifier():
            var = self.expr.temp()
            self.out.line(indent, f"{var} = {sel.code}")
        for i, branch in enumerate(s.branches):
            tests, singles = [], []
            for lo, hi in branch.labels:
                low = self._label(lo)
                if hi is None:
                    singles.append(str(low))
                else:
                    tests.append(f"{low} <= {var} <= {self._label(hi)}")
            if len(singles) == 1:
                tests.insert(0, f"{var} == {singles[0]}")
            elif singles:
                tests.insert(0, f"{var} in ({', '.join(singles)})")
            self.expr.ops += WORD * len(branch.labels)
            self.out.origin = branch.pos
            self.out.line(indent, f"{'if' if i == 0 else 'elif'} {' or '.join(tests)}:")
            self.block(branch.body, indent + 1)
        if s.orelse:
            self.out.line(indent, "else:" if s.branches else "if True:")
            self.block(s.orelse, indent + 1)

    def _label(self, e: n.Expr) -> int:
        value = self.expr.constant(e).const
        if not isinstance(value, int) or isinstance(value, bool):
            raise error_at(StTypeError, "CASE label must be an integer constant", e.pos)
        return value

    def _for(self, s: n.For, indent: int) -> None:
        var = self.expr.target(s.var)
        typ = t.base_of(var.type)
        if not t.is_kind(typ, "int"):
            raise error_at(StTypeError, f"FOR variable must be an integer, not {typ}", s.var.pos)
        start, stop = (self._bound(e, typ) for e in (s.start, s.stop))
        rng = self.expr.temp()
        if s.step is None:
            self.out.line(indent, f"{rng} = range({start}, {stop} + 1)")
        else:
            step_value = self.expr.value(s.step)
            step = self.expr.coerce(step_value, typ, s.step.pos, "in FOR")
            if step_value.const == 0:
                raise error_at(StTypeError, "FOR step must not be 0", s.step.pos)
            if step_value.const is not None:
                end = f"{stop} {'+' if step_value.const > 0 else '-'} 1"
                self.out.line(indent, f"{rng} = range({start}, {end}, {step})")
            else:
                tmp = self.expr.temp()
                end = f"{stop} + (1 if ({tmp} := {step}) > 0 else -1)"
                self.out.line(indent, f"{rng} = range({start}, {end}, {tmp})")
        self.expr.ops += 2 * WORD
        self.out.line(indent, f"for {var.code} in {rng}:")
        self._loop_body(s.body, indent + 1, extra=2 * WORD)
        self.out.line(indent, "else:")
        final = wrap_code(f"{rng}.start + len({rng}) * {rng}.step", typ)
        self.out.line(indent + 1, f"{var.code} = {final}")

    def _bound(self, e: n.Expr, typ: t.Elementary) -> str:
        return self.expr.coerce(self.expr.value(e), typ, e.pos, "in FOR")

    def _while(self, s: n.While, indent: int) -> None:
        saved, self.expr.ops = self.expr.ops, 0
        cond = self.expr.condition(s.cond, "WHILE condition")
        cond_ops, self.expr.ops = self.expr.ops, saved + self.expr.ops
        self.out.line(indent, f"while {cond}:")
        self._loop_body(s.body, indent + 1, extra=cond_ops)

    def _repeat(self, s: n.Repeat, indent: int) -> None:
        first = self.expr.temp()
        self.out.line(indent, f"{first} = True")
        saved, self.expr.ops = self.expr.ops, 0
        self.out.origin = s.cond.pos
        cond = self.expr.condition(s.cond, "UNTIL condition")
        cond_ops, self.expr.ops = self.expr.ops, saved
        self.out.line(indent, f"while {first} or not {cond}:")
        self.out.line(indent + 1, f"{first} = False")
        self._loop_body(s.body, indent + 1, extra=cond_ops)

    def _loop_body(self, body: list[n.Stmt], indent: int, extra: int = 0) -> None:
        self._loops += 1
        self.block(body, indent, extra)
        self._loops -= 1
