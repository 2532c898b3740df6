"""The change itself: which POUs (ST files, one object each) and which parameters differ.

Line counts are those of a line diff (:mod:`difflib`), as ``git diff --numstat`` counts
them: lines added and lines removed. A parameter is a leaf of ``params.yaml`` by its dotted
key (``controller.kp``); a table or list is one value.
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass

import yaml

from hil_bench.regress.versions import Version


@dataclass(frozen=True)
class FileChange:
    """One file that differs: ``added``, ``removed`` or ``changed``, with line counts."""

    name: str
    status: str
    lines_added: int
    lines_removed: int


@dataclass(frozen=True)
class ParamChange:
    """One parameter whose value differs (None: not in that version)."""

    key: str
    base: object
    new: object


def line_counts(old: str, new: str) -> tuple[int, int]:
    """(lines added, lines removed) from ``old`` to ``new``."""
    added = removed = 0
    for line in difflib.unified_diff(old.splitlines(), new.splitlines(), lineterm="", n=0):
        if line.startswith(("+++", "---")):
            continue
        added += line.startswith("+")
        removed += line.startswith("-")
    return added, removed


def file_changes(base: dict[str, str], new: dict[str, str]) -> list[FileChange]:
    """Every file of ``base`` or ``new`` (name to text) that differs, by name."""
    out = []
    for name in sorted(set(base) | set(new), key=str.lower):
        old, now = base.get(name), new.get(name)
        if old == now:
            continue
        status = "added" if old is None else "removed" if now is None else "changed"
        out.append(FileChange(name, status, *line_counts(old or "", now or "")))
    return out


def _leaves(data: object, prefix: str = "") -> dict[str, object]:
    if isinstance(data, dict):
        out: dict[str, object] = {}
        for k, v in data.items():
            out.update(_leaves(v, f"{prefix}{k}."))
        return out
    return {prefix[:-1]: data}


def param_changes(base_text: str, new_text: str) -> list[ParamChange]:
    """Every parameter (dotted key) whose value differs between two ``params.yaml`` texts."""
    old, now = _leaves(yaml.safe_load(base_text) or {}), _leaves(yaml.safe_load(new_text) or {})
    return [
        ParamChange(k, old.get(k), now.get(k))
        for k in sorted(set(old) | set(now))
        if old.get(k) != now.get(k)
    ]


@dataclass(frozen=True)
class Change:
    """What differs between two versions."""

    pous: list[FileChange]
    params: list[ParamChange]
    tags: FileChange | None

    @property
    def none(self) -> bool:
        return not self.pous and not self.params and self.tags is None

    def to_dict(self) -> dict:
        return {
            "pous": [vars(c) for c in self.pous],
            "params": [vars(c) for c in self.params],
            "tags": None if self.tags is None else vars(self.tags),
        }


def change_between(base: Version, new: Version) -> Change:
    """The POUs, parameters and tag file that differ from ``base`` to ``new``."""
    tags = file_changes({"tags.yaml": base.tags_text}, {"tags.yaml": new.tags_text})
    return Change(
        file_changes(base.st, new.st),
        param_changes(base.params_text, new.params_text),
        tags[0] if tags else None,
    )
