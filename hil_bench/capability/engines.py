"""Where a campaign's trials run: in this process, or on dask.distributed.

:class:`DaskEngine` runs them on a :class:`~hil_bench.cluster.Cluster` (an embedded
LocalCluster, or an existing scheduler; every worker must see the campaign folder at the
same path). A worker that dies takes its trials with it; the scheduler runs them again
elsewhere, and since a trial is a pure function of its inputs into a folder named by
their hash, the numbers are the same.
"""

from __future__ import annotations

import itertools
from collections import deque
from pathlib import Path

from hil_bench.capability.trial import run_trial, trial_id
from hil_bench.cluster import Cluster


class SerialEngine:
    """Runs each trial in this process, in the order submitted."""

    def __init__(self, campaign: Path) -> None:
        self.campaign = str(campaign)
        self._queue: deque = deque()
        self._count = itertools.count()

    def submit(self, scenario: dict, tags: dict) -> object:
        handle = next(self._count)
        self._queue.append((handle, scenario, tags))
        return handle

    def next_done(self) -> tuple[object, dict]:
        handle, scenario, tags = self._queue.popleft()
        return handle, run_trial(self.campaign, scenario, tags)

    def close(self) -> None:
        """Nothing to stop."""


class DaskEngine:
    """Runs trials as dask.distributed tasks (``retries=1`` for a trial that raised).

    Parameters
    ----------
    scheduler : str or None
        ``tcp://HOST:PORT`` of an existing scheduler; None starts a LocalCluster.
    workers : int or None
        LocalCluster worker processes (default: one per core).
    """

    def __init__(self, campaign: Path, scheduler: str | None, workers: int | None = None):
        from distributed import as_completed

        self.campaign = str(Path(campaign).resolve())
        self._cluster = Cluster(scheduler, workers)
        self.client = self._cluster.client
        self._done = as_completed()

    def submit(self, scenario: dict, tags: dict) -> object:
        future = self.client.submit(
            run_trial, self.campaign, scenario, tags,
            key=f"trial-{trial_id(scenario)}", pure=False, retries=1,
        )  # fmt: skip
        self._done.add(future)
        return future.key

    def next_done(self) -> tuple[object, dict]:
        future = next(self._done)
        return future.key, future.result()

    def close(self) -> None:
        """Cancel what is pending and stop the client (and the embedded cluster)."""
        self._cluster.close()
