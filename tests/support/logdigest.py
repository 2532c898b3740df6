"""Digests of the DP-2 and paper-case logs without their wall-clock columns.

A case is a shipped scenario cut to :data:`SHORT_S` (every DP-2 fault is at 600 s, so the
cut keeps it and 100 s of the answer) and run on one target. Its digest is the SHA-256 of
``log.csv`` with the ``timing.*`` columns (wall-clock lateness, compute time and round
trip, ``docs/run-folder.md``) taken out of every line. ``tests/hil_bench/data/log_digests.json``
holds the digests the implementation before the array frames gave.

Regenerate them only on purpose, when a log is meant to change::

    python tests/support/logdigest.py --write
"""

from __future__ import annotations

import argparse
import hashlib
import json
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
DIGESTS = ROOT / "tests" / "hil_bench" / "data" / "log_digests.json"
SHORT_S = 700.0
"""Simulated length of each case (s)."""
WALL_CLOCK_PREFIX = "timing."


def cases() -> dict[str, tuple[Path, str]]:
    """Every case by name: (scenario file, target)."""
    paper = ROOT / "scenarios" / "paper_beam_sea.yaml"
    found = {f"{p.stem}.softplc": (p, "softplc") for p in sorted(ROOT.glob("scenarios/dp2/*.yaml"))}
    found["paper_beam_sea.sil"] = (paper, "sil")
    found["paper_beam_sea.softplc"] = (paper, "softplc")
    return found


def log_digest(log: Path) -> str:
    """SHA-256 (hex) of ``log`` with its wall-clock columns removed."""
    lines = log.read_text(encoding="utf-8").splitlines()
    keep = [
        i for i, name in enumerate(lines[0].split(",")) if not name.startswith(WALL_CLOCK_PREFIX)
    ]
    sha = hashlib.sha256()
    for line in lines:
        fields = line.split(",")
        sha.update((",".join(fields[i] for i in keep) + "\n").encode())
    return sha.hexdigest()


def run_case(name: str, folder: Path) -> str:
    """Run case ``name`` into ``folder`` (no report); the digest of its log."""
    from hil_bench.scenario import load_scenario
    from hil_bench.session import run_scenario

    path, target = cases()[name]
    folder.mkdir(parents=True, exist_ok=True)
    short = folder / f"{name}.yaml"
    short.write_text(f"extends: {path}\ntarget: {target}\nduration_s: {SHORT_S}\n", "utf-8")
    result = run_scenario(load_scenario(short), folder / "run", report=False)
    return log_digest(Path(result.folder) / "log.csv")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help=f"rewrite {DIGESTS.name}")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        digests = {name: run_case(name, Path(tmp) / name) for name in cases()}
    print(json.dumps(digests, indent=1))
    if args.write:
        DIGESTS.parent.mkdir(parents=True, exist_ok=True)
        DIGESTS.write_text(json.dumps(digests, indent=1, sort_keys=True) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
