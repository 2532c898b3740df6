"""Headless Chromium for the tests of the bench's HTML pages: a page loaded as a browser
loads it, its DOM after the scripts ran and what it wrote to its console."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
"""The browser's path, or None where it is not installed (Debian: apt-get install chromium)."""
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--no-first-run"]  # fmt: skip
"""Headless, and none of the connections this machine's closed network refuses."""


def load_page(page: Path, profile: Path) -> tuple[str, list[str]]:
    """The DOM of ``page`` after 5 s of its virtual time, and its console lines; the browser's
    profile in the new folder ``profile``. Asserts that the browser exited cleanly."""
    run = subprocess.run(
        [CHROMIUM, *FLAGS, f"--user-data-dir={profile}", "--enable-logging=stderr", "--v=0",
         "--virtual-time-budget=5000", "--dump-dom", page.as_uri()],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert run.returncode == 0, run.stderr
    return run.stdout, [line for line in run.stderr.splitlines() if "CONSOLE" in line]
