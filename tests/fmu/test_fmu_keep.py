"""The Python thread state kept in a host's worker thread (hil_bench.fmu.keep): once per
thread that Python did not start, until that thread ends, when it is given back there."""

from __future__ import annotations

import _thread
import ctypes
import threading
import time

from hil_bench.fmu import keep as keeping

_START = ctypes.CFUNCTYPE(ctypes.c_void_p, ctypes.c_void_p)


def _in_native_thread(body) -> None:
    """Run ``body`` in a thread that Python did not start (as libcosim's workers are)."""
    libc = ctypes.CDLL(None)
    start = _START(lambda _arg: body())
    thread = ctypes.c_ulong()
    assert libc.pthread_create(ctypes.byref(thread), None, start, None) == 0
    assert libc.pthread_join(thread, None) == 0  # ctypes lets the GIL go while it waits


def test_a_native_thread_keeps_its_state_once_until_it_ends():
    seen = []

    def body() -> None:
        keeping.keep()
        state = keeping._kept.get(threading.get_ident())
        keeping.keep()  # once: the same reference
        seen.append((threading.get_ident(), state, keeping._kept.get(threading.get_ident())))

    _in_native_thread(body)
    ((ident, first, second),) = seen
    assert first is not None and second == first
    assert ident not in keeping._kept  # given back in the thread as it ended


def test_threads_python_started_are_left_alone():
    keeping.keep()
    assert threading.get_ident() not in keeping._kept
    other = threading.Thread(target=keeping.keep)
    other.start()
    other.join()
    assert other.ident not in keeping._kept


def test_a_raw_python_thread_that_ends_with_its_own_state_deleted_is_left_alone():
    done = threading.Event()

    def body() -> None:  # not threading's: kept, and Python deletes its state as it ends
        keeping.keep()
        done.set()

    _thread.start_new_thread(body, ())
    assert done.wait(10.0)
    for _ in range(100):  # the thread's end, after the event, comes a moment later
        if not keeping._kept:
            break
        time.sleep(0.01)
    assert keeping._kept == {}
