"""The dask.distributed cluster that campaigns and suites run on.

By default an embedded LocalCluster: one single-threaded worker process per core, no
dashboard. Given ``tcp://HOST:PORT``, the client joins an existing scheduler instead
(``dask scheduler``, then ``dask worker tcp://HOST:PORT --nthreads 1`` on each machine);
every worker must then see the output folder at the same path.
"""

from __future__ import annotations

import logging
import os

from dpkit.yamlfile import ParameterError

SERIAL = "serial"
"""The ``--scheduler`` value that runs everything in this process, one at a time."""
LOG_LEVEL_VARIABLE = "DASK_LOGGING__DISTRIBUTED"
"""dask's log level of its ``distributed`` loggers (``error`` unless set)."""


class Cluster:
    """A client of an embedded LocalCluster or of an existing scheduler.

    Parameters
    ----------
    scheduler : str or None
        ``tcp://HOST:PORT`` of a running scheduler; None starts a LocalCluster.
    workers : int or None
        LocalCluster worker processes (default: one per core).

    Raises
    ------
    ParameterError
        If ``scheduler`` is not an address; OSError if no scheduler answers there.
    """

    def __init__(self, scheduler: str | None, workers: int | None = None) -> None:
        # dask's own warnings (a task cancelled at Ctrl-C, a worker stopped) are not the
        # user's business; errors are. Set before the workers start, which inherit it.
        os.environ.setdefault(LOG_LEVEL_VARIABLE, "error")
        from distributed import Client, LocalCluster

        self._local = None
        if scheduler is None:
            self._local = LocalCluster(
                n_workers=workers or os.cpu_count() or 1,
                threads_per_worker=1,
                processes=True,
                dashboard_address=None,
                # its health routes still take a port: any free one, not 8787 and a warning
                # when another cluster has it
                scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},
                silence_logs=logging.ERROR,  # its default (WARNING) would override the above
            )
            self.client = Client(self._local)
        else:
            try:
                self.client = Client(scheduler, timeout="10s")
            except ValueError as exc:  # not an address dask reads
                raise ParameterError(
                    f"--scheduler {scheduler}: expected tcp://HOST:PORT or {SERIAL} ({exc})"
                ) from None

    def close(self) -> None:
        """Cancel what is pending and stop the client (and the embedded cluster)."""
        self.client.close()
        if self._local is not None:
            self._local.close()
