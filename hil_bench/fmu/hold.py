"""One Python thread state for each group of the FMUs' calls in a host's worker thread.

pythonfmu brackets every FMI call with ``PyGILState_Ensure`` and ``PyGILState_Release``. In a
thread that Python did not start (libcosim's workers), each call so makes a thread state,
maps its frame stack, runs cold in it, and unmaps and deletes both again: that costs more
than the call.

A host calls an FMU in groups: its inputs set, the step, its outputs got. :class:`GroupHold`
takes one more reference on the thread state (``PyGILState_Ensure``, from inside the call)
at the first call of a group and gives it back (``PyGILState_Release``) at the end of its
last, in the same thread. The last call of a group is the last output call after the step
before (the step itself where there was none); a call that fails ends the group and gives
the reference back. A group is taken at an input call or the step, from the first step on
(a host's initialisation may move between its threads).

Where the host steps every FMU in one worker thread (libcosim on two cores), the groups of
one communication point follow each other there: a group that ends while another of these
FMUs is due to step at the same time leaves the reference to that FMU's group, which gives
it back at its end. So between communication points the thread holds none, as pythonfmu
leaves it, and nothing is left for a thread that ends. Once a second thread has held a
group, the references are given back at each group's end.
"""

from __future__ import annotations

import ctypes
import functools
import threading
import weakref
from collections.abc import Callable
from typing import Any

STEP = "do_step"
"""The call that steps the FMU; other calls are named by pythonfmu's methods (``get_real``)."""
SETTLED_GROUPS = 32
"""Groups held in one thread, and in no other, before a group leaves its reference to the
next FMU's (a host with more workers shows a second thread well before)."""
TIME_TOLERANCE = 1e-9
"""Relative slack on two FMUs' communication times being the same."""

_ensure = ctypes.pythonapi.PyGILState_Ensure
_ensure.argtypes, _ensure.restype = [], ctypes.c_int
_release = ctypes.pythonapi.PyGILState_Release
_release.argtypes, _release.restype = [ctypes.c_int], None
_tstate = ctypes.pythonapi.PyThreadState_Get
_tstate.argtypes, _tstate.restype = [], ctypes.c_void_p


class Workers:
    """The threads the FMUs of a process are called in, and when each FMU steps next.

    Attributes
    ----------
    held : dict
        Thread ident to what ``PyGILState_Ensure`` returned there and the thread state it
        holds (a thread that ended may leave its ident to a new one, with its own state).
    groups : dict
        Thread ident to the groups held there.
    next_s : dict
        Each FMU not terminated (by its hold's id) to the time it steps from next (s).
    """

    def __init__(self) -> None:
        self.held: dict[int, tuple[int, int]] = {}
        self.groups: dict[int, int] = {}
        self.next_s: dict[int, float] = {}


WORKERS = Workers()
"""This process's."""
OTHER, SET, GET, STEP_KIND = range(4)
"""Kinds of call: any other, an input (``set_*``) or output (``get_*``) call, the step."""


def kind_of(call: str) -> int:
    """The kind of the call named ``call``."""
    if call == STEP:
        return STEP_KIND
    return {"set_": SET, "get_": GET}.get(call[:4], OTHER)


class GroupHold:
    """Holds the calling thread's thread state from a group's first call to its last."""

    def __init__(self, workers: Workers = WORKERS) -> None:
        self._workers = workers
        self._key = id(self)
        self._thread: int | None = None
        self._stepped = False
        self._outputs = False
        self._gets: list[str] = []
        self._last = STEP
        self._time_s = 0.0
        weakref.finalize(self, workers.next_s.pop, self._key, None)

    @property
    def held(self) -> bool:
        """Whether a group of this FMU's holds its thread's state now."""
        return self._thread is not None

    def begin(self, call: str, kind: int, args: tuple[Any, ...]) -> None:
        """At the start of FMI call ``call`` of ``kind`` with ``args``: learn the group's
        shape, and hold the thread state at a group's first input call or step."""
        if kind == STEP_KIND:
            gets = self._gets
            self._last = gets[-1] if gets else STEP
            self._gets = []
            self._outputs = True
            self._time_s = args[0]
        elif kind == GET:
            if self._outputs:
                self._gets.append(call)
        else:
            self._outputs = False
        thread = self._thread
        if thread is not None:
            if thread == threading.get_ident():
                return
            self._thread = None  # the group moved threads: its hold is left to that thread
        if kind == STEP_KIND or (kind == SET and self._stepped):
            self._take()

    def end(self, call: str, kind: int, args: tuple[Any, ...], ok: bool) -> None:
        """At the end of ``call`` (``ok`` False if it failed): end the group if it ends here."""
        if kind == STEP_KIND and ok:
            self._stepped = True
            self._workers.next_s[self._key] = args[0] + args[1]
        if self._thread is None or (ok and not (self._outputs and call == self._last)):
            return
        ident, self._thread = self._thread, None
        if not (ok and self._leaves_to_next(ident)):
            self._give_back(ident)

    def terminate(self) -> None:
        """The FMU is done: give back what this thread holds."""
        self._workers.next_s.pop(self._key, None)
        if self._thread is not None:
            self._thread = None
            self._give_back(threading.get_ident())

    def _take(self) -> None:
        """Hold this thread's state (or join the hold another FMU's group left it)."""
        ident, here = threading.get_ident(), _tstate()
        held, groups = self._workers.held, self._workers.groups
        if held.get(ident, (0, None))[1] != here:
            held[ident] = (_ensure(), here)
        groups[ident] = groups.get(ident, 0) + 1
        self._thread = ident

    def _leaves_to_next(self, ident: int) -> bool:
        """Whether thread ``ident`` is the only one, settled, and another FMU is due to step
        at this group's time."""
        groups = self._workers.groups
        if len(groups) != 1 or groups[ident] < SETTLED_GROUPS:
            return False
        t_s, slack = self._time_s, TIME_TOLERANCE * max(1.0, abs(self._time_s))
        for key, next_s in list(self._workers.next_s.items()):  # another thread may add one
            if key != self._key and abs(next_s - t_s) <= slack:
                return True
        return False

    def _give_back(self, ident: int) -> None:
        """Give back the reference thread ``ident`` holds, if it is this thread's."""
        state, tstate = self._workers.held.get(ident, (0, None))
        if ident == threading.get_ident() and tstate == _tstate():
            del self._workers.held[ident]
            _release(state)


def held(method: Callable[..., Any]) -> Callable[..., Any]:
    """An FMI call of the FMU's (its name pythonfmu's) in its :class:`GroupHold`
    ``self.hold``; a result of False (a refused step) or an exception fails it."""
    call = method.__name__
    kind = kind_of(call)

    @functools.wraps(method)
    def run(self: Any, *args: Any) -> Any:
        hold: GroupHold = self.hold
        hold.begin(call, kind, args)
        ok = False
        try:
            result = method(self, *args)
            ok = result is not False
            return result
        finally:
            hold.end(call, kind, args, ok)

    return run
