"""Read a run folder (``docs/run-folder.md``) back into arrays, for grading and reports.

A run killed with SIGKILL is read from what it kept: a last line of ``log.csv`` or
``events.csv`` without its line end was being written when the run died and is
dropped, and ``summary.json`` may be missing. A damaged row of ``events.csv`` is
described and passed over; anything else that does not follow the format raises
:class:`~dpkit.yamlfile.ParameterError` naming the file and line.
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np

from dpkit.yamlfile import ParameterError

BLOCK_BYTES = 8 << 20
"""How much of ``log.csv`` :func:`iter_log` parses at a time (bytes)."""


@dataclass
class RunData:
    """One run folder, read.

    Attributes
    ----------
    path : Path
        The run folder.
    meta : dict
        ``run.json``.
    columns : dict of str to ndarray
        ``log.csv``, one float array per column (empty fields are NaN), in file order;
        empty if the run died before the header line was written.
    events : list of (float, str, str)
        ``events.csv``: simulated time (s), event kind and its arguments as text.
    summary : dict or None
        ``summary.json``, or None while the run has not been graded.
    damaged : list of str
        The rows of ``events.csv`` that could not be read and were passed over, each as
        file:line and why.
    """

    path: Path
    meta: dict[str, Any]
    columns: dict[str, np.ndarray]
    events: list[tuple[float, str, str]]
    summary: dict[str, Any] | None
    damaged: list[str] = field(default_factory=list)

    @property
    def name(self) -> str:
        """The run folder's name."""
        return self.path.name

    @property
    def complete(self) -> bool:
        """Whether the summary says the run reached its end (False while ungraded)."""
        return bool(self.summary is not None and self.summary.get("complete", False))


def read_run(run_dir: str | Path) -> RunData:
    """Read the run folder ``run_dir``.

    Raises
    ------
    ParameterError
        If ``run_dir`` has no ``run.json`` or ``log.csv``, or a file breaks the format;
        the message names the file and line.
    """
    run_dir = Path(run_dir)
    meta = read_meta(run_dir)
    names, blocks = iter_log(run_dir, block_bytes=None)
    values = np.concatenate([np.empty((0, len(names))), *blocks])
    damaged: list[str] = []
    return RunData(
        path=run_dir,
        meta=meta,
        columns={name: values[:, j].copy() for j, name in enumerate(names)},
        events=read_events(run_dir, damaged),
        summary=_read_summary(run_dir / "summary.json"),
        damaged=damaged,
    )


def read_meta(run_dir: str | Path) -> dict[str, Any]:
    """``run.json`` of the run folder ``run_dir``.

    Raises
    ------
    ParameterError
        If ``run_dir`` is not a folder, or its ``run.json`` is missing or not a JSON object.
    """
    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        raise ParameterError(f"{run_dir}: not a run folder (no such directory)")
    path = run_dir / "run.json"
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ParameterError(f"{path}: missing, {run_dir} is not a run folder") from None
    except OSError as exc:
        raise ParameterError(f"{path}: cannot read file ({exc.strerror})") from None
    try:
        meta = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ParameterError(f"{path}:{exc.lineno}: invalid JSON ({exc.msg})") from None
    if not isinstance(meta, dict):
        raise ParameterError(f"{path}:1: expected a JSON object")
    return meta


def iter_log(
    run_dir: str | Path, block_bytes: int | None = BLOCK_BYTES
) -> tuple[list[str], Iterator[np.ndarray]]:
    """The column names of ``log.csv`` in ``run_dir``, and its rows block by block.

    Parameters
    ----------
    run_dir : str or Path
        The run folder.
    block_bytes : int or None
        About how much of the file each block holds (bytes); None reads it whole.

    Returns
    -------
    names : list of str
        The header; empty if the run died before the header line was written.
    blocks : iterator of ndarray
        Float arrays of rows × columns, in file order; empty fields are NaN.

    Raises
    ------
    ParameterError
        If ``log.csv`` is missing, its header is bad, or a line does not hold one number
        (or an empty field) per column; raised while iterating for a bad data line.
    """
    path = Path(run_dir) / "log.csv"
    try:
        f = path.open("rb")
    except FileNotFoundError:
        raise ParameterError(f"{path}: missing, {path.parent} is not a run folder") from None
    except OSError as exc:
        raise ParameterError(f"{path}: cannot read file ({exc.strerror})") from None
    header = f.readline()
    if not header.endswith(b"\n"):
        f.close()
        return [], iter(())
    names = header.rstrip(b"\r\n").decode("utf-8", errors="replace").split(",")
    if len(set(names)) != len(names) or "" in names or "t_s" not in names:
        f.close()
        raise ParameterError(f"{path}:1: header needs t_s and no empty or repeated name")
    return names, _blocks(path, f, names, block_bytes or -1)


def _blocks(path: Path, f: BinaryIO, names: list[str], block_bytes: int) -> Iterator[np.ndarray]:
    """Parse ``f`` after its header in blocks of whole lines; a cut last line is left out."""
    with f:
        line_no, rest = 2, b""
        while chunk := f.read(block_bytes):
            data = rest + chunk
            cut = data.rfind(b"\n") + 1
            body, rest = data[:cut], data[cut:]
            if body:
                if b"\r" in body:
                    body = body.replace(b"\r\n", b"\n")
                yield _parse_rows(path, names, body, line_no)
                line_no += body.count(b"\n")


def _parse_rows(path: Path, names: list[str], body: bytes, line_no: int) -> np.ndarray:
    """``body`` (whole CSV lines, the first being line ``line_no``) as rows × columns."""
    values = None
    with contextlib.suppress(ValueError):
        values = np.loadtxt(
            io.BytesIO(_fill_empty(body)), delimiter=",", ndmin=2, comments=None, encoding="latin1"
        )
    if values is None or values.shape != (body.count(b"\n"), len(names)):
        raise _locate_bad_line(path, names, body, line_no)
    return values


def _fill_empty(body: bytes) -> bytes:
    """``body`` (CSV lines, each with its line end) with every empty field written ``nan``."""
    chars = np.frombuffer(b"\n" + body, np.uint8)
    ends = (chars == ord(",")) | (chars == ord("\n"))
    empty = np.flatnonzero(ends[1:] & ends[:-1]) + 1
    nan = np.tile(np.frombuffer(b"nan", np.uint8), len(empty))
    return np.insert(chars, np.repeat(empty, 3), nan)[1:].tobytes()


def _locate_bad_line(path: Path, names: list[str], body: bytes, line_no: int) -> ParameterError:
    """The error for the first line of ``body`` (line ``line_no`` on) that cannot be read."""
    lines = body.decode("utf-8", errors="replace").split("\n")[:-1]
    for k, line in enumerate(lines, start=line_no):
        fields = line.split(",")
        if len(fields) != len(names):
            return ParameterError(
                f"{path}:{k}: {len(fields)} fields, the header names {len(names)} columns"
            )
        for name, text in zip(names, fields, strict=True):
            try:
                float(text or "nan")
            except ValueError:
                return ParameterError(f"{path}:{k}: column {name}: not a number: {text!r}")
    return ParameterError(f"{path}:{line_no}: cannot be read as numbers")


def read_events(
    run_dir: str | Path, damaged: list[str] | None = None
) -> list[tuple[float, str, str]]:
    """``events.csv`` of ``run_dir`` as (time (s), kind, detail); empty if there is none.

    Parameters
    ----------
    damaged : list of str, optional
        Where to describe (file:line and why) each row that cannot be read, which is
        then passed over; without it such a row raises.

    Raises
    ------
    ParameterError
        If the header is not ``t_s,event,detail``, or (without ``damaged``) a line is
        bad; names file and line.
    """
    path = Path(run_dir) / "events.csv"
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        return []
    except OSError as exc:
        raise ParameterError(f"{path}: cannot read file ({exc.strerror})") from None
    text = data[: data.rfind(b"\n") + 1].decode("utf-8", errors="replace")
    rows = csv.reader(io.StringIO(text))
    header = next(rows, None)
    if header is None:
        return []
    if header != ["t_s", "event", "detail"]:
        raise ParameterError(f"{path}:1: header must be t_s,event,detail")
    events = []
    for row in rows:
        try:
            events.append(_event(row, f"{path}:{rows.line_num}"))
        except ParameterError as exc:
            if damaged is None:
                raise
            damaged.append(str(exc))
    return events


def _event(row: list[str], where: str) -> tuple[float, str, str]:
    """One row of ``events.csv``; raises ParameterError naming ``where``."""
    if len(row) != 3:
        raise ParameterError(f"{where}: {len(row)} fields, expected t_s,event,detail")
    try:
        t_s = float(row[0])
    except ValueError:
        raise ParameterError(f"{where}: time is not a number: {row[0]!r}") from None
    return t_s, row[1], row[2]


def _read_summary(path: Path) -> dict[str, Any] | None:
    """``summary.json``, or None if missing or cut short (``hil-bench report`` rewrites it)."""
    try:
        summary = json.loads(path.read_text(encoding="utf-8"))
    except (FileNotFoundError, json.JSONDecodeError):
        return None
    if not isinstance(summary, dict):
        raise ParameterError(f"{path}:1: expected a JSON object")
    return summary
