"""One time-domain trial: a pure task from (scenario as run, seed) to a small summary.

The scenario is a plain mapping (what ``scenario.yaml`` holds); its seed is
``environment.seed``. The trial's folder under the campaign folder is named by a hash of
that mapping, so the same inputs always land in the same folder: a trial already done
(its ``trial.json`` is there) is read back, not run again, and a folder a killed worker
left half-written is cleared and run afresh.
"""

from __future__ import annotations

import hashlib
import json
import shutil
from pathlib import Path

import yaml

from hil_bench.atomic import write_text_atomic

TRIAL_FILE = "trial.json"
PASS_CRITERIA = ("position_max_m", "heading_max_deg")
"""The criteria a capability trial is judged on (the run's other criteria are reported)."""


def trial_id(scenario: dict) -> str:
    """The first 16 hex digits of the SHA-256 of the scenario's canonical JSON."""
    text = json.dumps(scenario, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def trial_folder(campaign: Path, scenario: dict) -> Path:
    """Where the trial of ``scenario`` runs: ``CAMPAIGN/trials/<id>``."""
    return Path(campaign) / "trials" / trial_id(scenario)


def done_trial(campaign: Path, scenario: dict) -> dict | None:
    """The summary of a trial already on disk, or None."""
    path = trial_folder(campaign, scenario) / TRIAL_FILE
    return json.loads(path.read_text()) if path.exists() else None


def run_trial(campaign: str, scenario: dict, tags: dict) -> dict:
    """Run (or read back) one trial; returns its summary.

    Parameters
    ----------
    campaign : str
        The campaign folder (shared by every worker).
    scenario : dict
        The scenario as run.
    tags : dict
        Labels copied into the summary (case, heading, level, seed): not inputs.
    """
    from hil_bench.scenario import load_scenario
    from hil_bench.session import run_scenario

    done = done_trial(Path(campaign), scenario)
    if done is not None:
        return done
    folder = trial_folder(Path(campaign), scenario)
    if folder.exists():  # a worker died in the middle of it
        shutil.rmtree(folder)
    folder.mkdir(parents=True)
    source = folder / "input.yaml"
    source.write_text(yaml.safe_dump(scenario, sort_keys=False))
    # no report: nobody reads most trials; the limiting ones are drawn after the campaign
    # (hil_bench.capability.td_run), any other on demand by ``hil-bench report``
    result = run_scenario(load_scenario(source), folder / "run", report=False)
    graded = {c["name"]: c for c in result.summary["criteria"]}
    summary = {
        "id": trial_id(scenario),
        **tags,
        "passed": bool(result.summary["complete"])
        and all(graded[k]["passed"] is True for k in PASS_CRITERIA),
        "position_max_m": graded["position_max_m"]["value"],
        "heading_max_deg": graded["heading_max_deg"]["value"],
        "verdict": result.summary["verdict"],
        "report": "run/report.html",
    }
    write_text_atomic(folder / TRIAL_FILE, json.dumps(summary, indent=1) + "\n")
    return summary
