"""Whether ST compiles, answered by the compile cache where it can: a command that only
checks a scenario (``hil-bench validate``) loads no compiler for ST compiled before."""

from __future__ import annotations

from pathlib import Path

from . import compile_cache
from .dialects import DEFAULT_DIALECT, check_dialect
from .errors import StError
from .source import is_source_text, load_sources


def check_compiles(spec: str | Path, dialect: str = DEFAULT_DIALECT) -> None:
    """Raise the StError that compiling ``spec`` (as :func:`~plc.softplc.compile_st` takes
    it) on the Python backend raises, if any.

    Only a compile that succeeded is stored in the compile cache, under the hash of the
    engine, the dialect and every source (:func:`.compile_cache.cache_key`): an entry for
    these sources answers without being loaded. Without one they are compiled (and the
    entry stored).
    """
    if not is_source_text(spec):
        try:
            key = compile_cache.cache_key(load_sources(spec), check_dialect(dialect), "python")
        except (OSError, UnicodeDecodeError, ValueError, StError):
            key = None  # the compile says what is wrong
        if key is not None and compile_cache.holds(key):
            return
    from .project import compile_st

    compile_st(spec, dialect, "python")
