"""Cache of compiled projects under the user's cache folder, so a second run of the same ST
pays neither the parse nor the code generation.

An entry is keyed by the SHA-256 of the engine (the soft-PLC's own source files, so any
change to the compiler invalidates every entry), the Python version (the code object is
stored with ``marshal``), the backend, the dialect and every source's name, GVL and text.
A missing, stale or unreadable entry is compiled afresh and rewritten atomically; a
failure to write one only costs the next run its compile. A compiled backend's entry holds
its POUs without their statements: its scans run the generated code, and what else it is
asked (paths, types, constants) reads the declarations, so it loads in a fraction of the
time (the Python backend's entry keeps them: a compiled backend's module is generated from
it).
"""

from __future__ import annotations

import contextlib
import copyreg
import hashlib
import marshal
import os
import pickle
import sys
from collections.abc import Callable
from functools import cache
from pathlib import Path
from typing import TYPE_CHECKING

from .source import Source

if TYPE_CHECKING:
    from . import nodes as n
    from .compiled import CompiledModule
    from .compiler import CompiledCode
    from .symbols import Model

ENV_DIR = "DPHIL_CACHE_DIR"
"""Environment variable naming the cache folder (default: the user's cache folder)."""

_FORMAT = b"softplc-cache-1"
MAX_ENTRIES = 32
"""Entries kept; on a store beyond it the least recently used ones are removed (a fuzzer
compiling hundreds of mutated projects must not fill the disk)."""
MAX_PARSED = 512
"""Parsed source files kept (``parsed/``), as :data:`MAX_ENTRIES`."""


def cache_dir() -> Path:
    """The folder of compiled-project entries: ``$DPHIL_CACHE_DIR``, else
    ``$XDG_CACHE_HOME/dp-hil/softplc`` (``~/.cache`` when unset; ``%LOCALAPPDATA%`` on
    Windows)."""
    explicit = os.environ.get(ENV_DIR)
    if explicit:
        return Path(explicit)
    base = os.environ.get("XDG_CACHE_HOME") or (
        os.environ.get("LOCALAPPDATA") if sys.platform == "win32" else None
    )
    root = Path(base) if base else Path.home() / ".cache"
    return root / "dp-hil" / "softplc"


@cache
def engine_version() -> str:
    """SHA-256 over the soft-PLC's compiler files (``*.py``, ``*.lark``, ``*.st``, ``*.c``)."""
    digest = hashlib.sha256()
    here = Path(__file__).parent
    kinds = ("*.py", "*.lark", "*.st", "*.c")
    for path in sorted(p for kind in kinds for p in here.glob(kind)):
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()


def cache_key(sources: list[Source], dialect: str, backend: str) -> str:
    """The entry name of ``sources`` compiled with ``dialect`` by ``backend``."""
    digest = hashlib.sha256(_FORMAT)
    for part in (engine_version(), sys.version, backend, dialect):
        digest.update(part.encode() + b"\0")
    for src in sources:
        for part in (src.name, src.gvl, src.text):
            digest.update(part.encode() + b"\0")
    return digest.hexdigest()


def load(key: str) -> CompiledCode | None:
    """The cached compile under ``key``, or ``None`` if absent or unreadable."""
    from .compiler import CompiledCode, attach_evaluator

    path = cache_dir() / f"{key}.pickle"
    try:
        with path.open("rb") as f:
            model, faults, source, code = pickle.load(f)
        compiled = CompiledCode(model, faults, source, marshal.loads(code))
    except Exception:  # absent, truncated by a crash, or written by another format
        return None
    attach_evaluator(compiled.model, compiled.faults)
    with contextlib.suppress(OSError):
        os.utime(path)  # recently used: kept by the pruning
    return compiled


def holds(key: str) -> bool:
    """An entry is stored under ``key``; it is marked recently used, as a load marks it."""
    try:
        os.utime(cache_dir() / f"{key}.pickle")
    except OSError:  # absent, or a cache that is not ours to touch
        return False
    return True


def store(key: str, compiled: CompiledCode) -> None:
    """Write ``compiled`` under ``key`` (atomically; silently skipped if it cannot be)."""
    payload = (compiled.model, compiled.faults, compiled.source, marshal.dumps(compiled.code))
    _write(key, payload, compiled.model)


_last_module: dict[Path, tuple[tuple | None, CompiledModule]] = {}
"""The module :func:`load_module` loaded last, by its entry's path, with the entry's
:func:`_stamp`: a process that starts the same ST again (a suite's or a regression's worker,
one run after another) unpickles nothing (an entry rewritten since is loaded again)."""


def load_module(key: str) -> CompiledModule | None:
    """The compiled backend's module cached under ``key`` (its file still there), or None."""
    from .compiler import attach_evaluator

    path = cache_dir() / f"{key}.pickle"
    known = _last_module.get(path)
    if known is not None and known[0] == _stamp(path) and known[1].usable():
        module = known[1]
    else:
        try:
            with path.open("rb") as f:
                module = pickle.load(f)
            if not module.usable():
                return None
        except Exception:  # absent, truncated by a crash, or written by another format
            return None
        attach_evaluator(module.layout.model, module.faults)
    with contextlib.suppress(OSError):
        os.utime(path)  # recently used: kept by the pruning
    _last_module.clear()
    _last_module[path] = (_stamp(path), module)
    return module


def _stamp(path: Path) -> tuple | None:
    """What tells a rewritten file from the one read: its inode, size and mtime."""
    try:
        st = path.stat()
    except OSError:
        return None
    return st.st_ino, st.st_size, st.st_mtime_ns


def store_module(key: str, module: CompiledModule) -> None:
    """Write the compiled backend's ``module`` under ``key`` (as :func:`store`), its POUs
    without their statements."""
    from .nodes import Pou

    _write(key, module, module.layout.model, {Pou: _without_body})


def _without_body(pou: n.Pou) -> tuple:
    """How a POU is pickled without its statements (the POU itself is left as it is)."""
    return copyreg.__newobj__, (type(pou),), {**vars(pou), "body": []}


def _write(key: str, payload: object, model: Model, reducers: dict | None = None) -> None:
    evaluate, model.evaluate = model.evaluate, None  # a closure: re-attached on load
    try:
        _dump(cache_dir(), key, payload, MAX_ENTRIES, reducers)
    finally:
        model.evaluate = evaluate


def _dump(
    folder: Path, stem: str, payload: object, keep: int, reducers: dict | None = None
) -> None:
    """Pickle ``payload`` to ``folder/stem.pickle`` atomically, the types of ``reducers``
    by their reducer (:mod:`copyreg`), then keep the ``keep`` most recently used entries
    there; silently skipped if it cannot be written."""
    tmp = folder / f"{stem}.{os.getpid()}.tmp"
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tmp.open("wb") as f:
            pickler = pickle.Pickler(f, protocol=pickle.HIGHEST_PROTOCOL)
            pickler.dispatch_table = {**copyreg.dispatch_table, **(reducers or {})}
            pickler.dump(payload)
        os.replace(tmp, folder / f"{stem}.pickle")
        _prune(folder, keep)
    except Exception:  # a full disk, a read-only folder, a tree too deep to pickle
        with contextlib.suppress(OSError):
            tmp.unlink(missing_ok=True)


def parsed(src: Source, parse: Callable[[Source], list]) -> list:
    """``parse(src)``, kept under ``parsed/`` by the hash of the engine and the source's
    name, GVL and text: an edit to one file parses only that file again."""
    digest = hashlib.sha256(_FORMAT)
    for part in (engine_version(), sys.version, src.name, src.gvl, src.text):
        digest.update(part.encode() + b"\0")
    folder = cache_dir() / "parsed"
    path = folder / f"{digest.hexdigest()}.pickle"
    try:
        with path.open("rb") as f:
            items = pickle.load(f)
        os.utime(path)
        return items
    except Exception:  # absent, truncated by a crash, or written by another format
        pass
    items = parse(src)
    _dump(folder, path.stem, items, MAX_PARSED)
    return items


def _prune(folder: Path, keep: int) -> None:
    """Remove the least recently used entries beyond ``keep``."""
    entries = []
    for path in folder.glob("*.pickle"):
        with contextlib.suppress(OSError):  # removed meanwhile by another process
            entries.append((path.stat().st_mtime, path))
    entries.sort(reverse=True)
    for _, path in entries[keep:]:
        path.unlink(missing_ok=True)
        for suffix in (".py", ".c", ".so"):  # a compiled backend's module and its C build
            path.with_suffix(suffix).unlink(missing_ok=True)
