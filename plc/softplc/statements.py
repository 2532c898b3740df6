"""Compilation of ST statements to Python lines, with per-block operation counts."""

from __future__ import annotations

from collections.abc import Callable

from . import iectypes as t
from . import nodes as n
from .builtins import compile_call
from .emitter import Emitter
from .errors import StNameError, StTypeError
from .expressions import ExprCompiler, Target, describe
from .forloops import ForCount, ForLoops
from .recursion import record_call
from .runtime import Site
from .symbols import PouInfo, error_at, key
from .values import WORD, Value, op_class

CHAIN = 64
"""Arms of an IF or CASE in one Python ``if``/``elif`` statement (see ``_chain``)."""


class StatementCompiler(ForLoops):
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
        self.lang = expr.lang
        self.out = out
        self.return_code = return_code
        self._loops = 0
        self._exits = False  # a jump (RETURN, EXIT, CONTINUE) so far in the current block
        self._counts: list[ForCount | None] = []  # the loops around, innermost last
        self._unpaid = 0  # the most iterations the loops in this body run without paying

    def block(self, stmts: list[n.Stmt], indent: int, extra: int = 0) -> None:
        """A straight-line block, counting its operations once per execution.

        ``extra`` adds operations executed with each run of the block (loop overhead).
        """
        self._settle(*self._open(stmts, indent, extra))

    def _open(self, stmts: list[n.Stmt], indent: int, extra: int = 0) -> tuple[int, int, bool]:
        """A block with its count line left open: (that line, operations, no other line)."""
        counter = self.out.reserve(indent)
        saved, self.expr.ops = self.expr.ops, extra
        exits, self._exits = self._exits, False
        for s in stmts:
            self.statement(s, indent)
        ops, self.expr.ops = self.expr.ops, saved
        self._exits = exits or self._exits
        return counter, ops, self.out.last == counter

    def _tick(self, s: n.Stmt, what: str, work: str) -> str:
        """The line paying ``work`` into the scan budget (see :mod:`~.watchdog`)."""
        site = self.expr.faults.add_site(Site(s.pos, self.expr.label, what, ()))
        return self.lang.tick(work, site)

    def _settle(self, counter: int, ops: int, empty: bool) -> None:
        if ops:
            self.out.fill(counter, self.lang.count(ops))
        elif empty:
            self.out.fill(counter, "pass")

    def _branches(self, blocks: list[tuple[int, int, bool]], hoist: bool) -> None:
        """Settle the branches of an IF or CASE. With ``hoist`` (an ELSE, and no jump before
        the statement in the current block) what every branch counts is counted once in
        the current block instead: the same total on every path, in fewer updates."""
        common = 0
        if hoist:
            for shift in (0, 32, 64):
                common += min((ops >> shift) & (WORD - 1) for _, ops, _ in blocks) << shift
        for counter, ops, empty in blocks:
            self._settle(counter, ops - common, empty)
        self.expr.ops += common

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
            self.out.line(indent, self.lang.copy(target.code, value.code, base))
            return
        code = self.expr.coerce(value, target.type, pos, f"'{target.name}'")
        self.out.line(indent, f"{target.code} = {code}")

    def _jump(self, s: n.Jump, indent: int) -> None:
        self._exits = True
        if s.kind == "RETURN":
            for loop in self._counts:  # every FOR around counts its iterations so far
                if loop is not None:
                    loop.partials.append(self.out.reserve(indent))
            self.out.line(indent, self.return_code)
            return
        if not self._loops:
            raise error_at(StTypeError, f"{s.kind} outside a loop", s.pos)
        if s.kind == "EXIT" and self._counts[-1] is not None:
            self._counts[-1].partials.append(self.out.reserve(indent))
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
                self._bind(self.lang.program(sym), sym, s, indent)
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
        record_call(self.expr.model, self.expr.scope.pou, pou, s.pos)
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
            code = self.lang.instance_member(inst, pou, var)
            member = Target(code, typ, f"{describe(s.target)}.{var.name}")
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
        self.out.line(indent, self.lang.call_body(pou, inst))
        for target, value, pos in after:
            self.store(target, value, pos, indent)

    # ---- control flow -------------------------------------------------------------
    def _if(self, s: n.If, indent: int) -> None:
        hoist = bool(s.orelse) and not self._exits
        arms = [
            (cond.pos, lambda cond=cond: self.expr.condition(cond, "IF condition"), body)
            for cond, body in s.branches
        ]
        self._branches(self._chain(arms, s.orelse, indent), hoist)

    def _case(self, s: n.Case, indent: int) -> None:
        hoist = bool(s.orelse) and not self._exits
        sel = self.expr.value(s.selector)
        if not t.is_kind(sel.type, "int"):
            raise error_at(StTypeError, f"CASE selector must be an integer, not {sel.type}", s.pos)
        self.lang.exact(sel, s.pos)
        var = sel.code
        if not var.replace(".", "_").isidentifier():
            var = self.expr.temp()
            self.out.line(indent, f"{var} = {sel.code}")
        arms = [(b.pos, lambda b=b: self._case_test(b, var), b.body) for b in s.branches]
        self._branches(self._chain(arms, s.orelse, indent), hoist)

    def _case_test(self, branch: n.CaseBranch, var: str) -> str:
        """The test of one CASE branch's labels on the selector ``var``."""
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
        return " or ".join(tests)

    def _chain(
        self,
        arms: list[tuple[n.Pos, Callable[[], str], list[n.Stmt]]],
        orelse: list[n.Stmt],
        indent: int,
    ) -> list[tuple[int, int, bool]]:
        """The arms (position, test, body) of an IF or CASE as ``if``/``elif``, then the
        ELSE; the blocks opened, for :meth:`_branches`.

        Python's compile recurses once per ``elif``: past ``CHAIN`` arms the chain goes on
        in further ``if`` statements, each entered by a flag its predecessor sets when
        none of its arms ran, so that no nesting grows with the number of arms.
        """
        flag = self.expr.temp() if len(arms) > CHAIN else None
        if flag is not None:
            self.out.line(indent, f"{flag} = False")
        blocks, inner = [], indent
        for i, (pos, test, body) in enumerate(arms):
            if i and not i % CHAIN:
                self.out.line(inner, "else:")
                self.out.line(inner + 1, f"{flag} = True")
                inner = indent + 1
                self.out.line(indent, f"if {flag}:")
                self.out.line(inner, f"{flag} = False")
            self.out.origin = pos
            self.out.line(inner, f"{'elif' if i % CHAIN else 'if'} {test()}:")
            blocks.append(self._open(body, inner + 1))
        if orelse:
            self.out.line(inner, "else:" if arms else "if True:")
            blocks.append(self._open(orelse, inner + 1))
        return blocks

    def _label(self, e: n.Expr) -> int:
        value = self.expr.constant(e).const
        if not isinstance(value, int) or isinstance(value, bool):
            raise error_at(StTypeError, "CASE label must be an integer constant", e.pos)
        return value

    def _while(self, s: n.While, indent: int) -> None:
        saved, self.expr.ops = self.expr.ops, 0
        cond = self.expr.condition(s.cond, "WHILE condition")
        cond_ops, self.expr.ops = self.expr.ops, saved + self.expr.ops
        self.out.line(indent, f"while {cond}:")
        self._loop_body(s, indent + 1, cond_ops, "WHILE loop")

    def _repeat(self, s: n.Repeat, indent: int) -> None:
        first = self.expr.temp()
        self.out.line(indent, f"{first} = True")
        saved, self.expr.ops = self.expr.ops, 0
        self.out.origin = s.cond.pos
        cond = self.expr.condition(s.cond, "UNTIL condition")
        cond_ops, self.expr.ops = self.expr.ops, saved
        self.out.line(indent, f"while {first} or not {cond}:")
        self.out.line(indent + 1, f"{first} = False")
        self._loop_body(s, indent + 1, cond_ops, "REPEAT loop")

    def _loop_body(self, s: n.While | n.Repeat, indent: int, cond_ops: int, what: str) -> None:
        """The body of a WHILE or REPEAT, counted and paid into the budget per iteration;
        an iteration counts its condition and one WORD operation, the jump back."""
        self.out.line(indent, self._tick(s, what, "1"))
        self._loops += 1
        self._counts.append(None)
        unpaid = self._unpaid  # this loop pays: what runs inside it is not the outer's
        self.block(s.body, indent, cond_ops + WORD)
        self._unpaid = unpaid
        self._counts.pop()
        self._loops -= 1
