"""The call graph of a project, refused where it has a cycle (IEC 61131-3 forbids
recursion, direct or through other POUs)."""

from __future__ import annotations

from . import nodes as n
from .errors import StTypeError
from .symbols import Model, PouInfo, error_at, key


def record_call(model: Model, caller: PouInfo | None, callee: PouInfo, pos: n.Pos) -> None:
    """Note that the body of ``caller`` calls ``callee`` at ``pos`` (the first such call)."""
    if caller is not None:
        model.calls.setdefault(key(caller.name), {}).setdefault(key(callee.name), pos)


def check_recursion(model: Model) -> None:
    """Raise StTypeError at the first call (in declaration order) that closes a cycle.

    A depth-first search with an explicit stack: no recursion grows with the program.
    """
    done: set[str] = set()
    for root in model.pous:
        if root in done:
            continue
        path, on_path = [root], {root}
        todo = [iter(model.calls.get(root, {}).items())]
        while todo:
            step = next(todo[-1], None)
            if step is None:
                todo.pop()
                finished = path.pop()
                on_path.discard(finished)
                done.add(finished)
                continue
            callee, pos = step
            if callee in on_path:
                cycle = [*path[path.index(callee) :], callee]
                names = " -> ".join(model.pous[k].name for k in cycle)
                first = model.pous[callee].name
                raise error_at(
                    StTypeError, f"recursive call of {first} ({names}): IEC forbids recursion", pos
                )
            if callee not in done:
                path.append(callee)
                on_path.add(callee)
                todo.append(iter(model.calls.get(callee, {}).items()))
