"""Writing a run folder's finished files whole or not at all."""

from __future__ import annotations

import contextlib
from pathlib import Path


def write_text_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file renamed over it, so that a full
    disk leaves the old file (or none), never half of the new one.

    Raises
    ------
    OSError
        If the file could not be written; the temporary file is removed.
    """
    tmp = path.with_name(path.name + ".tmp")
    try:
        tmp.write_text(text, encoding="utf-8")
        tmp.replace(path)
    except OSError:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise
