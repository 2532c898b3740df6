"""The command line's overrides of a scenario: applied to its data and validated as a file
would be, so that every default that depends on them follows, and recorded.

``--target`` and ``--duration-s`` set the keys of the same names; ``--speed`` sets
``link.speed`` for a PLC on the wall clock (for an in-process target it is only a pace,
and no key); ``--tags`` and ``--word-order`` set ``link.tags`` (resolved against the
working folder, as a command-line path is) and ``link.word_order``. What they change in
turn (the default ``criteria.settle_s`` is half of a run shorter than 600 s) is set
explicitly too, so that the ``scenario.yaml`` as run reproduces the run.
:attr:`Scenario.overrides` has all of them by dotted key.
"""

from __future__ import annotations

from pathlib import Path

from dpkit.yamlfile import ParameterError
from hil_bench.scenario import Scenario, load_scenario
from hil_bench.targets import check_target, target_of


def option_keys(
    *, target: str | None = None, tags: Path | None = None, word_order: str | None = None
) -> dict[str, object]:
    """The scenario keys ``--target``, ``--tags`` and ``--word-order`` set, checked once for
    every scenario they apply to.

    Raises
    ------
    ParameterError
        Naming the option, for a target that is none or a tag file that is not there.
    """
    asked: dict[str, object] = {}
    if tags is not None:
        if not Path(tags).is_file():
            raise ParameterError(f"--tags: no such tag file {tags}")
        asked["link.tags"] = str(Path(tags).resolve())
    if word_order is not None:
        if word_order not in ("big", "little"):
            raise ParameterError(f"--word-order: expected big or little, got {word_order!r}")
        asked["link.word_order"] = word_order
    if target is not None:
        if (problem := check_target(target)) is not None:
            raise ParameterError(f"--target: {problem}")
        asked["target"] = target
    return asked


def override(
    scenario: Scenario,
    *,
    target: str | None = None,
    duration_s: float | None = None,
    speed: float | None = None,
    tags: Path | None = None,
    word_order: str | None = None,
) -> Scenario:
    """``scenario`` run against ``target``, for ``duration_s``, at ``speed``, with the tag
    file ``tags`` and the Modbus ``word_order`` (``big`` or ``little``).

    Raises
    ------
    ParameterError
        Naming the option, for a target that is none, a duration shorter than a step or
        one that leaves an event outside the run, or a tag file that is not there.
    """
    asked = option_keys(target=target, tags=tags, word_order=word_order)
    if duration_s is not None:
        if duration_s < scenario.dt_s:
            raise ParameterError(f"--duration-s must be at least one step ({scenario.dt_s:g} s)")
        late = [e for e in scenario.timeline if e.at_s >= duration_s]
        if late:
            raise ParameterError(
                f"--duration-s {duration_s:g}: the {late[0].kind} event "
                f"at {late[0].at_s:g} s would fall outside the run"
            )
        asked["duration_s"] = duration_s
        if scenario.criteria.settle_s >= duration_s:  # the file's own: half the run instead
            asked["criteria.settle_s"] = 0.5 * duration_s
    kind = target_of(str(asked.get("target", scenario.target)))
    if speed is not None and kind is not None and kind.wall_clock:
        asked["link.speed"] = speed
    if not asked:
        return scenario
    asked = {**scenario.overrides, **asked}
    new = load_scenario(scenario.source, asked)
    if new.criteria.settle_s != scenario.criteria.settle_s:  # a default that followed
        asked["criteria.settle_s"] = new.criteria.settle_s
        new = load_scenario(scenario.source, asked)
    return new
