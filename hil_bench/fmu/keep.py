"""A Python thread state kept in each host worker thread that calls the FMUs, for the
thread's life, and deleted in that thread when it ends.

pythonfmu brackets every FMI call with ``PyGILState_Ensure`` and ``PyGILState_Release``. In a
thread that Python did not start (libcosim's workers), each call so makes a thread state,
maps its frame stack, runs cold in it, and unmaps and deletes both again: that costs more
than the call.

:func:`keep` takes one more reference on the calling thread's state (``PyGILState_Ensure``,
from inside an FMI call), once in each such thread, so that pythonfmu's brackets find it and
leave it. A POSIX thread-specific value marks the thread; its destructor runs in the thread
when it ends and calls back into Python there (ctypes), which gives the reference back
(``PyGILState_Release``), or, where the thread's slot for its Python state was cleared
first, clears and deletes that state. So no thread state outlives its thread: one left to
the interpreter's exit corrupted the heap. Threads that Python started (the main thread,
``threading``'s) have their own, and are left alone.
"""

from __future__ import annotations

import atexit
import ctypes
import os
import threading

_api = ctypes.pythonapi
_ensure = _api.PyGILState_Ensure
_ensure.argtypes, _ensure.restype = [], ctypes.c_int
_release = _api.PyGILState_Release
_release.argtypes, _release.restype = [ctypes.c_int], None
_current = _api.PyThreadState_Get
_current.argtypes, _current.restype = [], ctypes.c_void_p
_clear = _api.PyThreadState_Clear
_clear.argtypes, _clear.restype = [ctypes.c_void_p], None
_delete = _api.PyThreadState_Delete
_delete.argtypes, _delete.restype = [ctypes.c_void_p], None
_id = _api.PyThreadState_GetID
_id.argtypes, _id.restype = [ctypes.c_void_p], ctypes.c_uint64
_interpreter = _api.PyInterpreterState_Get
_interpreter.argtypes, _interpreter.restype = [], ctypes.c_void_p
_head = _api.PyInterpreterState_ThreadHead
_head.argtypes, _head.restype = [ctypes.c_void_p], ctypes.c_void_p
_next = _api.PyThreadState_Next
_next.argtypes, _next.restype = [ctypes.c_void_p], ctypes.c_void_p

_kept: dict[int, tuple[int, int, int]] = {}
"""Thread ident to what ``PyGILState_Ensure`` returned there, and the address and id of the
thread state it keeps (an address may be reused, an id is not)."""
_python: set[int] = set()
"""Idents of threads that Python started (a worker that takes one after it ends is not kept)."""


def _at_thread_end(_marker: int | None) -> None:
    """In a kept thread as it ends: give its reference back, or delete its orphaned state."""
    kept = _kept.pop(threading.get_ident(), None)
    if kept is None:
        return
    state, tstate, ident = kept
    if _id(_current()) == ident:
        _release(state)
    elif _alive(tstate, ident):  # the thread's slot was cleared first: this call has its own
        _clear(tstate)
        _delete(tstate)


def _alive(tstate: int, ident: int) -> bool:
    """Whether the interpreter still has thread state ``tstate`` of id ``ident``."""
    here = _head(_interpreter())
    while here:
        if here == tstate and _id(here) == ident:
            return True
        here = _next(here)
    return False


_DESTRUCTOR = ctypes.CFUNCTYPE(None, ctypes.c_void_p)
_AT_THREAD_END = _DESTRUCTOR(_at_thread_end)
_key = ctypes.c_uint()
_posix = os.name == "posix"
if _posix:
    _libc = ctypes.CDLL(None)
    _libc.pthread_key_create.argtypes = [ctypes.POINTER(ctypes.c_uint), _DESTRUCTOR]
    _libc.pthread_setspecific.argtypes = [ctypes.c_uint, ctypes.c_void_p]
    _libc.pthread_key_delete.argtypes = [ctypes.c_uint]
    _posix = _libc.pthread_key_create(ctypes.byref(_key), _AT_THREAD_END) == 0
    os.register_at_fork(after_in_child=_kept.clear)
    if _posix:  # no call back into an interpreter that is shutting down
        atexit.register(_libc.pthread_key_delete, _key)


def keep() -> None:
    """Keep the calling thread's state until the thread ends, if Python did not start the
    thread (called inside an FMI call, with the thread state pythonfmu made current)."""
    ident = threading.get_ident()
    if ident in _kept or ident in _python or not _posix:
        return
    if any(t.ident == ident for t in threading.enumerate()):
        _python.add(ident)
        return
    state, tstate = _ensure(), _current()
    _kept[ident] = (state, tstate, _id(tstate))
    _libc.pthread_setspecific(_key, ctypes.c_void_p(1))
