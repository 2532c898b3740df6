"""The compiled backend's C build: the numba module translated (:mod:`.native_codegen`),
compiled by the system's C compiler into a shared library beside it in the compile cache,
and its scans called through :mod:`ctypes`.

Where there is no C compiler (or ``DPHIL_NATIVE=0``), or the code holds something the
translation does not take, the numba module runs instead: :func:`build` says why.
"""

from __future__ import annotations

import contextlib
import ctypes
import hashlib
import os
import shutil
import subprocess
from collections.abc import Callable
from functools import cache
from pathlib import Path

import numpy as np

from .native_codegen import NotTranslatableError, Translator
from .watchdog import TICK_WORK, ScanWatchdogError

ENV_NATIVE = "DPHIL_NATIVE"
"""Set to ``0`` to run the numba code even where a C compiler exists."""
CFLAGS = ("-O1", "-fwrapv", "-ffp-contract=off", "-fno-strict-aliasing", "-fPIC")
"""``-fwrapv``: int64 arithmetic wraps as numba's does; ``-ffp-contract=off``: no fused
multiply-add, so every float operation rounds as numba's and Python's do."""
HELPERS = Path(__file__).with_name("native_helpers.c")
FRAMES = Path(__file__).with_name("native_frames.c")
MAX_OBJECTS = 2048
"""Object files kept in the compile cache's ``objects/`` (the least recently used go)."""

FAULTS: dict[int, tuple[type[Exception], str]] = {
    1: (ZeroDivisionError, "float division by zero"),
    2: (ZeroDivisionError, "division by zero"),
    3: (ZeroDivisionError, "integer division or modulo by zero"),
    4: (ZeroDivisionError, "integer modulo by zero"),
    5: (ValueError, "math domain error"),
    6: (OverflowError, "math range error"),
    7: (ValueError, "cannot convert float NaN to integer"),
    8: (OverflowError, "cannot convert float infinity to integer"),
    9: (ValueError, "negative shift count"),
    10: (ValueError, "range() arg 3 must not be zero"),
    11: (OverflowError, "FOR range beyond 64 bits"),
    12: (IndexError, "index out of bounds"),
    13: (ScanWatchdogError, ""),
}
"""The fault codes of ``native_helpers.c``: the exception the numba helper raises there."""

_P = ctypes.c_void_p
_I = ctypes.c_int64


def compiler() -> str | None:
    """The C compiler's path (``$CC``, else ``cc`` or ``gcc``), or None (also where
    ``DPHIL_NATIVE=0``)."""
    if os.environ.get(ENV_NATIVE, "1") == "0":
        return None
    return _find_compiler(os.environ.get("CC"))


@cache
def _find_compiler(cc: str | None) -> str | None:
    for name in (cc, "cc", "gcc"):
        if name and (path := shutil.which(name)):
            return path
    return None


def flavour() -> str:
    """What a new compile of the compiled backend builds: ``C`` or ``numba`` (part of its
    cache key)."""
    return "numba" if compiler() is None else "C"


def build(module_path: Path, programs: list[str]) -> tuple[Path | None, str]:
    """Translate and compile the numba module at ``module_path`` (its PROGRAM bodies
    ``programs`` exported) into ``<stem>.so`` beside it.

    Each translation unit's object is kept under ``objects/`` by the hash of its text, the
    helpers and the compiler's command, so an edit to one POU compiles only its unit (and
    the units are compiled side by side, one per core); then the objects are linked.

    Returns
    -------
    library, why
        The shared library, or None and why the numba code runs instead.
    """
    cc = compiler()
    if cc is None:
        return None, "no C compiler (or DPHIL_NATIVE=0)"
    try:
        units = Translator(module_path.read_text(encoding="utf-8")).units(TICK_WORK, programs)
    except NotTranslatableError as exc:
        return None, f"not translated to C: {exc}"
    library = module_path.with_suffix(".so")
    tmp = module_path.with_suffix(f".{os.getpid()}.so.tmp")
    try:
        objects = _objects(cc, units, module_path.parent / "objects")
        link = [cc, "-shared", "-o", str(tmp), *map(str, objects), "-lm"]
        _run(link)
        os.replace(tmp, library)
    except (OSError, CompileError) as exc:
        return None, f"C compile failed: {exc}"
    finally:
        with contextlib.suppress(OSError):
            tmp.unlink(missing_ok=True)
    return library, ""


class CompileError(Exception):
    """The C compiler refused a unit (its first line of complaint)."""


def _run(args: list[str]) -> None:
    done = subprocess.run(args, capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise CompileError((done.stderr.strip().splitlines() or ["no message"])[0])


@cache
def _helpers_digest() -> bytes:
    return b"".join(path.read_bytes() for path in (HELPERS, FRAMES))


def _objects(cc: str, units: list[str], folder: Path) -> list[Path]:
    """The object file of each unit: from ``folder`` where one of the same text, helpers
    and command is there, else compiled (at most one compiler per core at a time)."""
    folder.mkdir(parents=True, exist_ok=True)
    command = [cc, *CFLAGS, f"-I{HELPERS.parent}", "-c"]
    objects, todo = [], []
    for text in units:
        digest = hashlib.sha256(_helpers_digest() + "\0".join([*command, text]).encode())
        obj = folder / f"{digest.hexdigest()}.o"
        objects.append(obj)
        if obj.is_file():
            with contextlib.suppress(OSError):
                os.utime(obj)  # recently used: kept by the pruning
        else:
            todo.append((obj, text))
    running: list[tuple[subprocess.Popen, Path, Path]] = []
    try:
        for obj, text in todo:
            source = obj.with_suffix(f".{os.getpid()}.c")
            source.write_text(text, encoding="utf-8")
            out = obj.with_suffix(f".{os.getpid()}.tmp")
            args = [*command, "-o", str(out), str(source)]
            running.append((subprocess.Popen(args, stderr=subprocess.PIPE, text=True), out, obj))
            while len(running) >= (os.cpu_count() or 1):
                _finish(running.pop(0))
        while running:
            _finish(running.pop(0))
    finally:
        for proc, _, _ in running:
            proc.kill()
            proc.wait()
        for obj, _ in todo:
            for leftover in obj.parent.glob(f"{obj.stem}.{os.getpid()}.*"):
                with contextlib.suppress(OSError):
                    leftover.unlink()
    _prune_objects(folder)
    return objects


def _finish(job: tuple[subprocess.Popen, Path, Path]) -> None:
    proc, out, obj = job
    _, stderr = proc.communicate()
    if proc.returncode != 0:
        raise CompileError((stderr.strip().splitlines() or ["no message"])[0])
    os.replace(out, obj)


def _prune_objects(folder: Path) -> None:
    """Keep the :data:`MAX_OBJECTS` most recently used object files."""
    found = []
    for path in folder.glob("*.o"):
        with contextlib.suppress(OSError):
            found.append((path.stat().st_mtime, path))
    found.sort(reverse=True)
    for _, path in found[MAX_OBJECTS:]:
        with contextlib.suppress(OSError):
            path.unlink()


class _Index(ctypes.Structure):
    _fields_ = (("at", _P), ("slot", _P), ("n", _I))


class _Frames(ctypes.Structure):
    """``dphil_frames`` of ``native_frames.c``."""

    _fields_ = (
        *((name, _P) for name in ("frame_in", "frame_out", "F", "K", "B")),
        *((f"{way}_{kind}", _Index) for way in ("put", "get") for kind in "FBK"),
        ("lo", _P),
        ("hi", _P),
        ("scan", _P),
        ("base", _I),
        ("now", _I),
    )


@cache
def _library(path: Path) -> ctypes.CDLL:
    lib = ctypes.CDLL(str(path))
    lib.dphil_put_frame.argtypes = (ctypes.POINTER(_Frames),)
    lib.dphil_put_frame.restype = ctypes.c_int64
    lib.dphil_get_frame.argtypes = (ctypes.POINTER(_Frames),)
    lib.dphil_get_frame.restype = None
    lib.dphil_cycle.argtypes = (ctypes.POINTER(_Frames), ctypes.c_bool)
    lib.dphil_cycle.restype = ctypes.c_int64
    return lib


def _raise_fault(code: int) -> None:
    """Raise the exception of the helper that ended a scan with fault ``code``."""
    cls, message = FAULTS[code]
    raise cls(message) if message else cls()


def scanner(
    library: Path, program: str, F: np.ndarray, K: np.ndarray, B: np.ndarray, base: int
) -> Callable[[], None]:
    """A scan of PROGRAM body ``program`` over the state arrays (kept alive by their
    owner) from slot ``base``: raises the exception of the helper that faulted."""
    fn = getattr(_library(library), f"dphil_scan_{program}")
    fn.argtypes = (_P, _P, _P, _I)
    fn.restype = ctypes.c_int
    args = (F.ctypes.data, K.ctypes.data, B.ctypes.data, base)

    def scan() -> None:
        code = fn(*args)
        if code:
            _raise_fault(code)

    return scan


class NativeFrames:
    """Frame I/O (as :mod:`.frame_io`) by the library's ``dphil_put_frame`` and
    ``dphil_get_frame``, and a scan between the two by ``dphil_cycle``, through a frame
    buffer each way whose address is taken once (numpy makes a ctypes object at each
    ``.ctypes``).

    Parameters
    ----------
    library
        The project's shared library.
    state
        The instance's ``F``, ``K`` and ``B`` arrays.
    put_index, get_index
        ``"F"``, ``"B"`` and ``"K"`` → (slots, frame slots) int64 arrays; kept here as long
        as the pointers to them are used.
    bounds
        The float64 lower and upper bounds of ``put_index["K"]``'s integers.
    sizes
        The lengths of an input and an output frame.
    program, base
        The PROGRAM body :meth:`cycle` scans, and its instance's slot.
    """

    def __init__(
        self,
        library: Path,
        state: tuple[np.ndarray, np.ndarray, np.ndarray],
        put_index: dict[str, tuple[np.ndarray, np.ndarray]],
        get_index: dict[str, tuple[np.ndarray, np.ndarray]],
        bounds: tuple[np.ndarray, np.ndarray],
        sizes: tuple[int, int],
        program: str,
        base: int,
    ) -> None:
        lib = _library(library)
        self._in = np.zeros(sizes[0])
        self._out = np.full(sizes[1], np.nan)  # the slots get_index does not name stay NaN
        self._keep = (state, put_index, get_index, bounds)
        frames = _Frames()
        F, K, B = state
        pointers = {"frame_in": self._in, "frame_out": self._out, "F": F, "K": K, "B": B,
                    "lo": bounds[0], "hi": bounds[1]}  # fmt: skip
        for name, array in pointers.items():
            setattr(frames, name, array.ctypes.data)
        for way, index in (("put", put_index), ("get", get_index)):
            for kind in "FBK":
                at, slot = index[kind]
                setattr(frames, f"{way}_{kind}", _Index(at.ctypes.data, slot.ctypes.data, len(at)))
        frames.scan = ctypes.cast(getattr(lib, f"dphil_scan_{program}"), _P).value
        frames.base = base
        self._frames = frames
        self._ref = ctypes.byref(frames)
        self._put, self._get, self._cycle = (
            lib.dphil_put_frame,
            lib.dphil_get_frame,
            lib.dphil_cycle,
        )

    def put(self, frame: np.ndarray) -> int:
        """Store input frame ``frame`` into the state's slots; the position in the
        integers of the first not stored, or -1."""
        self._in[:] = frame
        return self._put(self._ref)

    def get(self) -> np.ndarray:
        """A new output frame of the state's output slots (NaN elsewhere)."""
        self._get(self._ref)
        return self._out.copy()

    def cycle(self, frame: np.ndarray | None, now: int) -> np.ndarray | int:
        """Store input frame ``frame`` (unless None), scan at PLC time ``now`` (ms, within
        32 bits) and read the outputs: as :meth:`put`, the instance's scan and :meth:`get`,
        in one call. Returns the new output frame, or the position in the integers of the
        first not stored (nothing scanned then); raises the exception of the helper that
        faulted."""
        self._frames.now = now
        if frame is not None:
            self._in[:] = frame
        code = self._cycle(self._ref, frame is not None)
        if code == 0:
            return self._out.copy()
        if code > 0:
            _raise_fault(code)
        return -1 - code
