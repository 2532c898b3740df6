"""The PLC side: the Structured Text regulator, its tags, the soft-PLC and the Python reference."""

from pathlib import Path

ST_DIR = Path(__file__).resolve().parent / "st"
"""The regulator's ST, the one controller source."""
