"""One Python thread state for each group of an FMU's calls in a host's worker thread.

pythonfmu brackets every FMI call with ``PyGILState_Ensure`` and ``PyGILState_Release``. In a
thread that Python did not start (libcosim's workers), each call so makes a thread state,
maps its frame stack, and unmaps and deletes both again: that costs more than the call.

A host calls an FMU in groups: its inputs set, the step, its outputs got. :class:`GroupHold`
takes one more reference on the thread state (``PyGILState_Ensure``, from inside the call)
at the first call of a group and gives it back (``PyGILState_Release``) at the end of its
last, in the same thread. The group then makes one thread state, and between groups the
thread holds none, as pythonfmu leaves it: nothing is left for a thread that ends. The last
call of a group is the last output call after the step before (the step itself where
there was none), and a call that fails ends the group. A group is taken at an input call or
the step, from the first step on (a host's initialisation may move between its threads).
The one hold left behind is a group that moves threads before its end: that thread keeps
its thread state, as every worker would without the groups' ends.
"""

from __future__ import annotations

import ctypes
import functools
import threading
from collections.abc import Callable
from typing import Any

STEP = "do_step"
"""The call that steps the FMU; other calls are named by pythonfmu's methods (``get_real``)."""

_ensure = ctypes.pythonapi.PyGILState_Ensure
_ensure.argtypes, _ensure.restype = [], ctypes.c_int
_release = ctypes.pythonapi.PyGILState_Release
_release.argtypes, _release.restype = [ctypes.c_int], None


class GroupHold:
    """Holds the calling thread's thread state from a group's first call to its last."""

    def __init__(self) -> None:
        self._holder: int | None = None
        self._state = 0
        self._stepped = False
        self._outputs = False
        self._gets: list[str] = []
        self._last = STEP

    @property
    def held(self) -> bool:
        """Whether a thread state is held now."""
        return self._holder is not None

    def begin(self, call: str) -> None:
        """At the start of FMI call ``call``: learn the group's shape, and hold the thread
        state at a group's first input call or step."""
        if call == STEP:
            self._last = self._gets[-1] if self._gets else STEP
            self._gets = []
            self._outputs = True
        elif self._outputs and call.startswith("get_"):
            self._gets.append(call)
        else:
            self._outputs = False
        ident = threading.get_ident()
        if self._holder not in (None, ident):  # the group moved threads: that hold is lost
            self._holder = None
        if self._holder is None and (call == STEP or (self._stepped and call.startswith("set_"))):
            self._state = _ensure()
            self._holder = ident

    def end(self, call: str, ok: bool) -> None:
        """At the end of ``call`` (``ok`` False if it failed): give the thread state back
        if the group ends here."""
        self._stepped = self._stepped or (call == STEP and ok)
        if self._holder is not None and (not ok or (self._outputs and call == self._last)):
            self.give_back()

    def give_back(self) -> None:
        """Give the held thread state back, if this thread holds it."""
        if self._holder == threading.get_ident():
            _release(self._state)
        self._holder = None


def held(method: Callable[..., Any]) -> Callable[..., Any]:
    """An FMI call of the FMU's (its name pythonfmu's) in its :class:`GroupHold`
    ``self.hold``; a result of False (a refused step) or an exception fails it."""
    call = method.__name__

    @functools.wraps(method)
    def run(self: Any, *args: Any) -> Any:
        hold: GroupHold = self.hold
        hold.begin(call)
        ok = False
        try:
            result = method(self, *args)
            ok = result is not False
            return result
        finally:
            hold.end(call, ok)

    return run
