"""FOR loops: array indices unchecked where the range allows, operation counts hoisted out.

A FOR body's operations (P per iteration) are counted outside the loop: P x iterations
once, before it, or folded into the enclosing block when the bounds are constant. If an
EXIT or RETURN can leave the loop, it counts P x iterations so far at the jump, and the
loop's normal end P x all of them; that needs a plain loop variable the body never
assigns, else the body counts per iteration. Every path counts what it did before.

A loop pays its iterations into the scan budget (:mod:`~plc.softplc.watchdog`) on entry,
after its count, or per iteration if a jump can leave it early. A loop nest that cannot
run more than ``TICK_WORK`` iterations in all (constant bounds, or the bounds its unchecked
indices allow) pays nothing.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from . import iectypes as t
from . import nodes as n
from .errors import StTypeError
from .expressions import LoopRange, Target
from .runtime import for_check
from .scope import VarRef
from .symbols import Var, error_at
from .values import WORD
from .watchdog import TICK_WORK

Bounds = tuple[int | None, int | None]  # the constant start and stop, if constant


@dataclass
class ForCount:
    """A FOR loop being compiled: the lines where a jump out of it counts its iterations."""

    partials: list[int] = field(default_factory=list)


class ForLoops:
    """The FOR statement of :class:`~plc.softplc.statements.StatementCompiler`.

    A mixin: it uses the compiler's ``expr``, ``out``, blocks and jump bookkeeping.
    """

    def _for(self, s: n.For, indent: int) -> None:
        var = self.expr.target(s.var)
        typ = t.base_of(var.type)
        if not t.is_kind(typ, "int"):
            raise error_at(StTypeError, f"FOR variable must be an integer, not {typ}", s.var.pos)
        bounds = []
        for e in (s.start, s.stop):
            v = self.expr.value(e)
            bounds.append((self.expr.coerce(v, typ, e.pos, "in FOR"), v.const))
        (start, first), (stop, last) = bounds
        rng = self.expr.temp()
        step, sign, step_const = None, 0, 1
        if s.step is not None:
            step_value = self.expr.value(s.step)
            step = self.expr.coerce(step_value, typ, s.step.pos, "in FOR")
            step_const = step_value.const
            if step_const == 0:
                raise error_at(StTypeError, "FOR step must not be 0", s.step.pos)
            if step_const is not None:
                sign = 1 if step_const > 0 else -1
        if typ.bits == 64 and not _countable(first, last, step_const):
            start, stop, step = self._checked_range(start, stop, step, indent)
        for line in self.lang.for_range(rng, (start, stop, step), sign, self.expr.temp):
            self.out.line(indent, line)
        self.expr.ops += 2 * WORD
        plain = self._plain(s.var)
        exits, folded = self._exits, None
        if s.step is None and plain is not None and plain not in self.expr.loops:
            folded = self._unchecked(s, var, rng, (first, last), plain, indent)
        if folded is None:
            self._exits = exits
            folded = self._loop(s, var, rng, (first, last), plain, indent)
        self.expr.ops += folded

    def _checked_range(
        self, start: str, stop: str, step: str | None, indent: int
    ) -> tuple[str, str, str | None]:
        """Bind a 64-bit FOR's bounds once, in order, and check they can be counted (see
        :func:`~plc.softplc.runtime.for_check`); the codes of the bound values."""
        codes = []
        for code in (start, stop, step):
            if code is not None and not code.lstrip("-").isdigit():
                tmp = self.expr.temp()
                self.out.line(indent, f"{tmp} = {code}")
                code = tmp
            codes.append(code)
        self.out.line(indent, self.lang.for_check(codes[0], codes[1], codes[2] or "1"))
        return codes[0], codes[1], codes[2]

    def _plain(self, name: n.Name) -> Var | None:
        """The loop variable if only this body can assign it (an own VAR or VAR_TEMP)."""
        ref = self.expr.scope.lookup(name.name, name.pos)
        if not (isinstance(ref, VarRef) and ref.var.kind in ("VAR", "VAR_TEMP")):
            return None
        if ref.var.gvl is not None or ref.var.owner is not self.expr.scope.pou:
            return None
        return ref.var

    def _loop(
        self, s: n.For, var: Target, rng: str, bounds: Bounds, plain: Var | None, indent: int
    ) -> int:
        """The Python loop over ``rng``, leaving the variable at its final value.

        Returns what the enclosing block counts for it (constant bounds, no jump earlier in
        the block), else 0.
        """
        out, loops = self.out, self.expr.loops
        out.origin = s.pos
        exits = self._exits
        before = out.reserve(indent)
        entry = out.reserve(indent)
        watch = plain is not None and plain not in loops
        if watch:
            loops[plain] = LoopRange(unchecked=False)
        record = ForCount()
        head, bind = self.lang.for_head(var.code, rng, self.expr.temp)
        out.line(indent, head)
        if bind is not None:
            out.line(indent + 1, bind)
        each = out.reserve(indent + 1)
        self._loops += 1
        self._counts.append(record)
        unpaid, self._unpaid = self._unpaid, 0
        counter, ops, empty = self._open(s.body, indent + 1, extra=2 * WORD)
        self._counts.pop()
        self._loops -= 1
        inner, self._unpaid = self._unpaid, unpaid
        first, last = bounds
        count = None
        if s.step is None and first is not None and last is not None:
            count = max(0, last - first + 1)
        unchecked = loops.get(plain) if plain is not None else None
        most = count
        if most is None and unchecked is not None and unchecked.unchecked:
            most = max(0, unchecked.hi - unchecked.lo + 1)  # what its guard lets it run
        self._pay(s, rng, (count, most, inner), (entry, each), bool(record.partials))
        fixed = plain is not None and not loops[plain].modified and s.step is None
        if watch:
            del loops[plain]
        out.line(indent, "else:")
        final = self.lang.wrap(f"{rng}.start + len({rng}) * {rng}.step", t.base_of(var.type))
        out.line(indent + 1, f"{var.code} = {final}")
        if record.partials and not fixed:
            self._settle(counter, ops, empty)
            return 0
        self._settle(counter, 0, empty)
        if record.partials:
            for line in record.partials:
                out.fill(line, self.lang.count(ops, f"({var.code} - {rng}.start + 1)"))
            out.line(indent + 1, self.lang.count(ops, f"len({rng})"))
            return 0
        if count is not None and not exits:
            return ops * count
        out.fill(before, self.lang.count(ops, f"len({rng})"))
        return 0

    def _pay(self, s: n.For, rng: str, sizes: tuple, lines: tuple[int, int], jumps: bool) -> None:
        """Fill the line paying the loop's work into the scan budget.

        ``sizes``: its constant iteration count (or None), the most it can run (or None),
        and the most the unpaid loops inside it run in one iteration. Per iteration (the
        second of ``lines``) if ``jumps`` can leave it early, else on entry (the first);
        nothing if the whole nest runs at most ``TICK_WORK`` iterations, which then count
        as unpaid in the loop around.
        """
        count, most, inner = sizes
        entry, each = lines
        if most is not None and most * (1 + inner) <= TICK_WORK:
            self._unpaid += most * (1 + inner)
        elif jumps:
            self.out.fill(each, self._tick(s, "FOR loop", "1"))
        else:
            work = f"len({rng})" if count is None else str(count)
            self.out.fill(entry, self._tick(s, "FOR loop", work))

    def _unchecked(
        self, s: n.For, var: Target, rng: str, bounds: Bounds, plain: Var, indent: int
    ) -> int | None:
        """The loop with its indices ``k``, ``k + c`` unchecked, if they can be.

        The unchecked version runs if every value of ``k`` in the range keeps those
        indices in bounds (constant bounds decide it here), the checked one otherwise.
        Returns what :meth:`_loop` returns (both versions count alike), or None, emitting
        nothing, if the body assigns ``k``, no index uses it, or the bounds never allow it.
        """
        out = self.out
        mark, exits = len(out.lines), self._exits
        guard = out.reserve(indent)
        self.expr.loops[plain] = loop = LoopRange()
        folded = self._loop(s, var, rng, bounds, plain, indent + 1)
        del self.expr.loops[plain]
        first, last = bounds
        tests = []
        if first is None:
            tests.append(f"{loop.lo} <= {rng}.start")
        if last is None:
            tests.append(f"{rng}.stop <= {loop.hi + 1}")
        known = (first is None or loop.lo <= first) and (last is None or last <= loop.hi)
        if loop.modified or not loop.used or not known:
            out.truncate(mark)
            return None
        if not tests:
            out.dedent(guard + 1)
            return folded
        out.fill(guard, f"if {' and '.join(tests)}:")
        out.line(indent, "else:")
        self._exits = exits
        self._loop(s, var, rng, bounds, plain, indent + 1)
        return folded


def _countable(first: int | None, last: int | None, step: int | None) -> bool:
    """Whether constant bounds are known to pass :func:`~plc.softplc.runtime.for_check`."""
    if first is None or last is None or step is None:
        return False
    try:
        for_check(first, last, step)
    except OverflowError:
        return False
    return True
