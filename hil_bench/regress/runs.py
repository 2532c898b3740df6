"""The runs of a regression: every scenario, seed and version, each in a folder named by
the hash of its inputs, run as ``hil-bench suite`` runs its cases.

A run's inputs are what :func:`hil_bench.provenance.run_inputs` hashes for it (the
scenario files, the bench's parameter and tag files, the vessel and its tables, each ST
file and the soft-PLC engine), the command line's overrides other than the paths of the
version's files (hashed by content instead) and the version's ``params.yaml``. The run
folder is ``OUT/runs/<name>-<first 16 hex of their SHA-256>``; a run there whose
``summary.json`` says it is complete is read back, not run again, and a folder a killed run
left without one is cleared and run afresh.
"""

from __future__ import annotations

import hashlib
import json
import shutil
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from dpkit.yamlfile import ParameterError
from hil_bench.capability.td_run import trial_seeds
from hil_bench.junit import CaseResult
from hil_bench.overrides import option_keys
from hil_bench.provenance import run_inputs
from hil_bench.regress.versions import Version
from hil_bench.scenario import Scenario, load_scenario
from hil_bench.suite import run_suite

ID_HEX = 16
PATH_KEYS = ("plc.st", "link.tags")
"""Overrides that name the version's files, whose contents the inputs hash instead."""


def seeds_of(n: int) -> list[int | None]:
    """The seeds of ``--seeds n``: the scenario's own (None), then ``n - 1`` from
    ``SeedSequence(2026)``, as the capability campaign draws them."""
    if n < 1:
        raise ParameterError(f"--seeds {n}: must be at least 1")
    return [None, *trial_seeds(n - 1)]


@dataclass(frozen=True)
class PlannedRun:
    """One run: ``side`` (``base`` or ``new``), its scenario file and seed, the scenario
    as loaded with the overrides, and its folder."""

    side: str
    source: Path
    seed: int | None
    scenario: Scenario
    folder: Path

    @property
    def summary_file(self) -> Path:
        return self.folder / "summary.json"

    def done(self) -> dict | None:
        """Its summary when it is on disk and complete, else None."""
        try:
            summary = json.loads(self.summary_file.read_text())
        except (OSError, ValueError):
            return None
        return summary if summary.get("complete") is True else None


def run_id(scenario: Scenario, overrides: dict[str, object], version: Version) -> str:
    """The SHA-256 (hex) of a run's inputs (see the module's description)."""
    _, inputs = run_inputs(scenario)
    doc = {
        "inputs": {label: entry["sha256"] for label, entry in sorted(inputs.items())},
        "overrides": {k: v for k, v in sorted(overrides.items()) if k not in PATH_KEYS},
        "version_params": hashlib.sha256(version.params_text.encode()).hexdigest(),
    }
    return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()


def plan(
    files: Sequence[Path], versions: dict[str, Version], target: str, seeds: list[int | None],
    out: Path,
) -> list[PlannedRun]:  # fmt: skip
    """Every (scenario file, seed, version) as a run, in that order.

    Raises
    ------
    ParameterError
        Naming the file, line and key of a scenario that cannot be loaded with the
        version's ST and tag file on ``target``.
    """
    option_keys(target=target)
    runs = []
    for source in files:
        for seed in seeds:
            for side, version in versions.items():
                overrides: dict[str, object] = {
                    "target": target,
                    "plc.st": str(version.st_dir.resolve()),
                    "link.tags": str(version.tags.resolve()),
                }
                if seed is not None:
                    overrides["environment.seed"] = seed
                scenario = load_scenario(source, overrides)
                digest = run_id(scenario, overrides, version)[:ID_HEX]
                folder = Path(out) / "runs" / f"{scenario.name}-{digest}"
                runs.append(PlannedRun(side, Path(source), seed, scenario, folder))
    return runs


def execute(
    runs: Sequence[PlannedRun],
    scheduler: str | None,
    workers: int | None,
    on_done: Callable[[CaseResult], None] | None = None,
) -> dict[Path, CaseResult | None]:
    """Run every run not done yet (on the suite's engine, no reports drawn); each folder's
    case (None: read back from disk, not run)."""
    todo: dict[Path, PlannedRun] = {}
    for r in runs:
        if r.done() is None and r.folder not in todo:
            if r.folder.exists():  # a run killed in the middle: run it afresh
                shutil.rmtree(r.folder)
            todo[r.folder] = r
    results: dict[Path, CaseResult | None] = {r.folder: None for r in runs}
    pending = list(todo.values())
    if pending:
        cases = run_suite(
            [r.scenario for r in pending], Path("."), None, workers, on_done, scheduler,
            folders=[r.folder for r in pending], report=False,
        )  # fmt: skip
        for r, case in zip(pending, cases, strict=True):
            results[r.folder] = case
    return results
