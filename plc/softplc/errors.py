"""Errors raised by the soft-PLC, each carrying the ST location it refers to."""

from __future__ import annotations


class StError(Exception):
    """Base class of all soft-PLC errors.

    Parameters
    ----------
    message
        Text for a PLC programmer, without the location.
    file, line, column
        Where in the ST source the problem is (``None`` when unknown).
    """

    def __init__(
        self,
        message: str,
        file: str | None = None,
        line: int | None = None,
        column: int | None = None,
    ) -> None:
        self.message = message
        self.file = file
        self.line = line
        self.column = column
        super().__init__(self._format())

    def _format(self) -> str:
        where = [str(p) for p in (self.file, self.line, self.column) if p is not None]
        return ":".join([*where, " " + self.message]) if where else self.message


class StSyntaxError(StError):
    """The source text does not follow the ST grammar."""


class StTypeError(StError):
    """A declaration or expression breaks the IEC typing rules."""


class StNameError(StTypeError):
    """An unknown variable, type, POU, member or access path."""


class StRuntimeError(StError):
    """A fault during a scan: division by zero, index out of bounds, ..."""


class StWatchdogError(StRuntimeError):
    """A scan ran past its watchdog budget (an AC500 stops with E2); located at the loop
    where the budget ran out, ``pou`` naming its POU."""

    def __init__(self, message: str, pou: str, *where: str | int | None) -> None:
        self.pou = pou
        super().__init__(message, *where)


class NotCompilableError(StError):
    """A construct the compiled backend does not take (the Python backend runs it)."""
