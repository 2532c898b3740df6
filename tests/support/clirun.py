"""``hil-bench`` run as a user runs it: a real subprocess from the repository's root."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def hil_bench(*args: str, timeout: float = 300) -> subprocess.CompletedProcess:
    """Run ``python -m hil_bench.cli ARGS`` and capture its output as text.

    The terminal is wide, so that a message stays on one line however long the paths in it.
    """
    return subprocess.run(
        [sys.executable, "-m", "hil_bench.cli", *args],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=timeout,
        env={**os.environ, "COLUMNS": "1000"},
    )
