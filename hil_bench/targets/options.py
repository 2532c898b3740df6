"""The options of a scenario's ``link:`` mapping, as each kind of target declares them.

A kind lists the :class:`LinkOption` it takes in :attr:`Target.link_options
<hil_bench.targets.base.Target.link_options>`; the scenario loader reads the mapping
against that list, so each key is checked for its own kind, at its file:line.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from dpkit.yamlfile import Section

KINDS = ("number", "integer", "text", "path", "file")
"""What a value may be: a finite number, a whole number, a string, a path (resolved against
the folder of the file that states it), or a path to a file that must exist."""


@dataclass(frozen=True)
class LinkOption:
    """One key of ``link:``: its name, type, bounds and default.

    Attributes
    ----------
    key : str
    kind : {"number", "integer", "text", "path", "file"}
        See :data:`KINDS`.
    doc : str
        What it sets, with its unit.
    default : object, optional
        Its value when the scenario gives none; None leaves it out (the link decides).
    min_value, max_value : float, optional
        Bounds of a number or whole number, both inside.
    positive : bool
        A number must be > 0.
    choices : tuple of str
        The strings a text may be (any, if empty).
    """

    key: str
    kind: str
    doc: str
    default: object = None
    min_value: float | None = None
    max_value: float | None = None
    positive: bool = False
    choices: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"link option {self.key}: kind {self.kind!r} is not one of {KINDS}")

    def read(self, s: Section, default: object = None) -> object:
        """Its value in the section ``s`` (``default``, else :attr:`default`, if absent).

        Raises
        ------
        ParameterError
            At the key's file:line, for a value of the wrong type, out of its bounds, or a
            file that is not there.
        """
        if not s.has(self.key):
            s.raw(self.key, None)
            return self.default if default is None else default
        if self.kind == "number":
            return s.number(self.key, min_value=self.min_value, max_value=self.max_value,
                            positive=self.positive)  # fmt: skip
        if self.kind == "integer":
            low = 0 if self.min_value is None else int(self.min_value)
            high = None if self.max_value is None else int(self.max_value)
            return s.integer(self.key, min_value=low, max_value=high)
        text = s.text(self.key, choices=self.choices)
        if self.kind == "text":
            return text
        path = Path(s.where_of(self.key)).parent / text
        if self.kind == "file" and not path.is_file():
            # read, never made: a scenario cannot make the bench write elsewhere
            raise s.error(self.key, f"no such file {path}; a scenario names a file here "
                          "that is there, the bench does not make it")  # fmt: skip
        return path
