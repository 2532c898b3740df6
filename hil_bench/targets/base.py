"""The interface of a kind of unit under test, and what the kinds share.

A :class:`Target` is one kind of regulator a run talks to (the Python reference, the ST on
the soft-PLC engine, the soft-PLC as a child process, a PLC on the network), made from the
scenario's ``target:``. It says, in one place, everything about itself that the runner,
the session, the command line, the suite, the live view and the campaigns ask: its mode,
its clock, how it opens and closes, what its provenance hashes, the PLC host it occupies
and whether its estimator can be switched. Nothing outside this package compares target
names.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING, ClassVar

from dpkit.options import SPEED_RANGE
from dpkit.yamlfile import ParameterError
from hil_bench.clock import FastClock
from hil_bench.links import PlcLink
from hil_bench.targets.options import LinkOption
from plc import ST_DIR
from plc.tags import Tag

if TYPE_CHECKING:
    from hil_bench.scenario import Scenario

SPEED_BOUNDS = SPEED_RANGE
"""The one bound of ``speed``, the ratio of simulated to wall time a run must hold, wherever
it is given (``--speed``, ``link.speed``, ``plc.speed``)."""
SPEED = LinkOption(
    "speed", "number", "the ratio of simulated to wall time the PLC runs at and the bench "
    "holds; its default is the kind's default_speed", min_value=SPEED_BOUNDS[0],
    max_value=SPEED_BOUNDS[1],
)  # fmt: skip
TAGS = LinkOption("tags", "path", "the tag file (default plc/tags.yaml)")


class BrokenRunError(RuntimeError):
    """The run could not start or go on: no PLC at the address, a child that died."""


class Target:
    """One kind of unit under test, for the scenario target ``name``.

    Class attributes say what the kind is; a subclass sets them and implements
    :meth:`open`.

    Attributes
    ----------
    kind : str
        The kind's name: the ``target:`` of a scenario, or a URL's scheme.
    mode : {"SIL", "SIL-ST", "HIL"}
        The paper's name of the test.
    wall_clock : bool
        It runs on its own clock, so the bench follows the wall clock at ``speed``
        (a PLC); otherwise it runs in the bench's process, in fast time.
    runs_st : bool
        It compiles and runs the scenario's ST (``plc.st``) itself.
    switches_estimator : bool
        ``plc.estimator`` can switch its regulator's estimator.
    by_url : bool
        A scenario names it by a URL of scheme ``kind`` (a PLC on the network), not by
        ``kind`` alone.
    link_options : tuple of LinkOption
        The keys its scenario's ``link:`` may hold (:mod:`.options`): every kind takes the
        tag file and ``speed``; a kind adds its own.
    bench_options : tuple of str
        Those of its keys that the target reads itself, not the link it opens.
    """

    kind: ClassVar[str]
    mode: ClassVar[str]
    wall_clock: ClassVar[bool] = False
    runs_st: ClassVar[bool] = False
    switches_estimator: ClassVar[bool] = False
    by_url: ClassVar[bool] = False
    link_options: ClassVar[tuple[LinkOption, ...]] = (TAGS, SPEED)
    bench_options: ClassVar[tuple[str, ...]] = ()

    def __init__(self, name: str) -> None:
        self.name = name

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.name!r})"

    @classmethod
    def form(cls) -> str:
        """How a scenario names a target of this kind: ``sil``, ``modbus://…``."""
        return f"{cls.kind}://…" if cls.by_url else cls.kind

    @classmethod
    def link_option(cls, key: str) -> LinkOption | None:
        """Its ``link:`` option ``key``, or None if it takes none of that name."""
        return next((o for o in cls.link_options if o.key == key), None)

    def default_speed(self, plc_speed: float) -> float:
        """``link.speed`` where the scenario gives none, from the ``plc`` section's
        ``speed`` (the soft-PLC the bench starts itself runs at it): 1, real time."""
        return 1.0

    def runs_params_file(self, scenario: Scenario) -> bool:
        """Its regulator runs on ``plc/params.yaml``: the reference's, and the shipped ST's
        GVL_PAR, which is made from it."""
        return self.runs_st and Path(scenario.st_path) == ST_DIR

    def plc_host(self) -> str | None:
        """The network PLC it occupies, by its host's address (two runs on one host wait
        for each other); None for a target of its own."""
        return None

    def describe(self, scenario: Scenario) -> str:
        """What runs the regulator, and on what clock, for the command line."""
        raise NotImplementedError

    def program(self, scenario: Scenario) -> tuple[Path, str, str]:
        """The program's folder, its file pattern there, and what runs it (provenance)."""
        folder, pattern = Path(scenario.st_path), "*.st"
        if folder.is_file():  # one ST file
            folder, pattern = folder.parent, folder.name
        return folder, pattern, self.runs_program

    runs_program: ClassVar[str] = ""
    """What runs the program, as provenance says it."""
    program_label: ClassVar[str] = "st"
    """The label of the program's files in provenance (``st/<file>``)."""
    hashes_engine: ClassVar[bool] = False
    """Its provenance hashes the soft-PLC engine too (it runs the ST on it)."""

    def check(self, scenario: Scenario) -> None:
        """Refuse, before the run, what the target would refuse at its start.

        Raises
        ------
        ParameterError
            With the file:line of the cause.
        """
        if self.runs_st:
            from plc.softplc import StError, compile_st

            try:  # on the backend that will run it: the compile the start then loads
                compile_st(scenario.st_path, scenario.plc.dialect, scenario.plc.backend)
            except StError as exc:
                raise ParameterError(str(exc)) from None

    def open(
        self, scenario: Scenario, tags: list[Tag], folder: Path, speed: float | None
    ) -> contextlib.AbstractContextManager[tuple[PlcLink, FastClock]]:
        """The link to the regulator and the run's clock, closed when the block ends.

        Parameters
        ----------
        folder : path
            The run folder (a child soft-PLC's configuration and log go there).
        speed : float, optional
            The pace of an in-process target (None: as fast as it can).

        Raises
        ------
        BrokenRunError
            If the regulator cannot be reached, or does not start.
        """
        raise NotImplementedError


@contextlib.contextmanager
def closing(link: PlcLink, clock: FastClock) -> Iterator[tuple[PlcLink, FastClock]]:
    """``(link, clock)``, the link closed when the block ends."""
    try:
        yield link, clock
    finally:
        link.close()
