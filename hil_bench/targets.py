"""Opening a scenario's target: the link to its regulator, and the clock it runs on.

In-process targets (``sil``, ``softplc``) run in fast time, or paced to ``speed``
if one is given. A network PLC runs on the wall clock at the link's speed
factor (agreed with a soft-PLC; 1 for a real AC500). The ``embedded`` target
starts the soft-PLC as a child process on loopback and talks OPC UA to it.
"""

from __future__ import annotations

import contextlib
import dataclasses
from collections.abc import Iterator
from pathlib import Path

import yaml

from dpkit.yamlfile import ParameterError
from hil_bench.clock import FastClock, WallClock
from hil_bench.links import LinkError, PlcLink, SilLink, SoftPlcLink, open_link
from hil_bench.local_plc import SoftPlcExitError, softplc
from hil_bench.scenario import Scenario
from plc.param_schema import ESTIMATORS
from plc.reference import Regulator
from plc.reference.params import load_parameters
from plc.softplc import StError, compile_st
from plc.tags import Tag

MODES = {"sil": "SIL", "softplc": "SIL-ST"}
"""Target to the paper's name of the test; any other target is HIL."""


class BrokenRunError(RuntimeError):
    """The run could not start or go on: no PLC at the address, a child that died."""


def mode_of(target: str) -> str:
    """``SIL``, ``SIL-ST`` or ``HIL``."""
    return MODES.get(target, "HIL")


ST_TARGETS = ("softplc", "embedded")
"""The targets that compile and run the scenario's ST (``plc.st``) themselves."""


def check_st(scenario: Scenario) -> None:
    """Compile the ST a soft-PLC target of ``scenario`` runs, on the Python backend (a
    check; cached for files, as the soft-PLC's own compile is); nothing for other targets.

    Raises
    ------
    ParameterError
        With the ST's file:line:column and the compiler's message: a configuration error
        found before the run (exit 2), on the in-process and the embedded target alike.
    """
    if scenario.target in ST_TARGETS:
        try:
            compile_st(scenario.st_path, scenario.plc.dialect, "python")
        except StError as exc:
            raise ParameterError(str(exc)) from None


ESTIMATOR_VAR = "GVL_PAR.iEstimator"
"""The regulator's estimator switch in the ST (0 low-pass, 1 observer)."""

EMBEDDED_TIMEOUT_S = 0.1
"""Exchange timeout of the embedded soft-PLC's link (wall s): a loopback peer sharing the
CPU with the bench answers late now and then, which is lateness, not a dead PLC."""


def _network_link(
    url: str, scenario: Scenario, tags: list[Tag], timeout_s: float | None = None
) -> PlcLink:
    opts = dict(scenario.link)
    # the PLC's heartbeat moves once a scan: exchanges that come oftener find it standing
    opts["period_s"] = max(scenario.dt_s, scenario.plc.cycle_ms / 1e3) / opts["speed"]
    if timeout_s is not None:
        opts.setdefault("timeout_s", timeout_s)
    return open_link(url, tags, opts)


def _plc_config(scenario: Scenario, folder: Path) -> Path:
    """The scenario's task timing and speed as a soft-PLC ``--config`` file in ``folder``."""
    task = {k: v for k, v in dataclasses.asdict(scenario.plc).items() if v is not None}
    task.pop("cpu", None)
    path = folder / "softplc.yaml"
    path.write_text(yaml.safe_dump({**task, "speed": scenario.link["speed"]}, sort_keys=False))
    return path


def _in_process_link(scenario: Scenario, tags: list[Tag]) -> PlcLink:
    """The ``sil`` or ``softplc`` link, its regulator on the scenario's ``plc.estimator``."""
    if scenario.target == "sil":
        if scenario.estimator is None:
            return SilLink()
        params = load_parameters()
        index = ESTIMATORS.index(scenario.estimator)
        return SilLink(Regulator(dataclasses.replace(params, estimator=index)))
    link = SoftPlcLink(tags, scenario.plc, scenario.st_path)
    if scenario.estimator is not None:
        link.task.program.instance[ESTIMATOR_VAR] = ESTIMATORS.index(scenario.estimator)
    return link


@contextlib.contextmanager
def open_target(
    scenario: Scenario, tags: list[Tag], folder: Path, speed: float | None = None
) -> Iterator[tuple[PlcLink, FastClock]]:
    """The link to the scenario's target and its clock, closed when the block ends.

    Parameters
    ----------
    folder : path
        The run folder (the embedded soft-PLC's configuration is written there).
    speed : float, optional
        Pace in-process targets to this real-time factor instead of running flat out.

    Raises
    ------
    ParameterError
        If the ST of a soft-PLC target does not compile (see :func:`check_st`).
    BrokenRunError
        If the PLC cannot be reached, or the soft-PLC does not start.
    """
    check_st(scenario)
    target = scenario.target
    fast = FastClock(speed)
    if target in MODES:
        link = _in_process_link(scenario, tags)
        try:
            yield link, fast
        finally:
            link.close()
        return
    with contextlib.ExitStack() as stack:
        url, timeout_s = target, None
        if target == "embedded":
            args = ["--config", str(_plc_config(scenario, folder)), "--st", str(scenario.st_path)]
            if "tags" in scenario.link:
                args += ["--tags", str(scenario.link["tags"])]
            try:
                log = folder / "softplc.log"  # its output; it ends with why it stopped
                plc = stack.enter_context(softplc(*args, modbus=False, log=log))
            except (SoftPlcExitError, TimeoutError) as exc:
                raise BrokenRunError(f"the embedded soft-PLC did not start: {exc}") from None
            url, timeout_s = f"opc.tcp://127.0.0.1:{plc['opcua']}/dp", EMBEDDED_TIMEOUT_S
        try:
            link = _network_link(url, scenario, tags, timeout_s)
        except (ConnectionError, OSError) as exc:
            raise BrokenRunError(f"no PLC at {url}: {exc}") from None
        except LinkError as exc:  # an answer that is not the tag file's, or no answer
            raise BrokenRunError(f"the PLC at {url}: {exc}") from None
        except ValueError as exc:  # a URL or link option no link takes: bad input
            raise ParameterError(f"target {url}: {exc}") from None
        stack.callback(link.close)
        yield link, WallClock(scenario.link["speed"])
