"""The log's writer process: float64 row blocks in on stdin, CSV rows out to a file.

Formatting text costs the run more than gathering its numbers, so the recorder
hands raw blocks to this child, which turns them into text on another core. Each
block is a little-endian int64 row count followed by rows × columns float64
values; each is written through to the file as it comes. When stdin closes (the
run ended, or its process was killed), everything received is already written.

If the file cannot take a block (the disk is full, a quota or file size limit is
reached), the file is cut back to the last whole row it took, the reason goes to stderr
as one line, and the writer exits with :data:`WRITE_FAILED`; the recorder then
stops the run.

Run as ``python -m hil_bench.csv_writer FILE COLUMNS``; it appends to ``FILE``.
"""

from __future__ import annotations

import os
import struct
import sys

import numpy as np

FORMAT = "%.6g"
"""Six significant digits; a NaN is written as an empty field."""
WIDE_FORMAT = "%.10g"
"""For the leading ``t_s`` and ``step`` columns: exact to 0.1 ms over a day's run."""
WIDE_COLUMNS = 2
COUNT = struct.Struct("<q")
WRITE_FAILED = 3
"""Exit status when the file refused a block."""


def format_rows(block: np.ndarray) -> str:
    """``block`` (rows × columns) as CSV lines, NaN as empty fields."""
    rows, columns = block.shape
    wide = min(WIDE_COLUMNS, columns)
    line = ",".join([WIDE_FORMAT] * wide + [FORMAT] * (columns - wide)) + "\n"
    return ((line * rows) % tuple(block.ravel().tolist())).replace("nan", "")


def _read_exactly(stream, n: int) -> bytes:
    data = stream.read(n)
    while 0 < len(data) < n:
        more = stream.read(n - len(data))
        if not more:
            break
        data += more
    return data


def _write_rows(fd: int, text: bytes) -> None:
    """Write ``text`` (whole lines) at the end of ``fd``; if the file refuses part of it,
    cut the file back to the last whole line written and raise the error."""
    start = os.lseek(fd, 0, os.SEEK_END)
    view, done = memoryview(text), 0
    try:
        while done < len(text):
            done += os.write(fd, view[done:])
    except OSError:
        os.ftruncate(fd, start + text.rfind(b"\n", 0, done) + 1)  # a shorter file always fits
        raise


def main(argv: list[str]) -> int:
    """Copy blocks from stdin into the file until stdin closes."""
    path, columns = argv[0], int(argv[1])
    stdin = sys.stdin.buffer
    fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
    try:
        while len(head := _read_exactly(stdin, COUNT.size)) == COUNT.size:
            (rows,) = COUNT.unpack(head)
            data = _read_exactly(stdin, rows * columns * 8)
            rows = len(data) // (columns * 8)  # a block cut short: its whole rows
            block = np.frombuffer(data[: rows * columns * 8]).reshape(rows, columns)
            try:
                _write_rows(fd, format_rows(block).encode())
            except OSError as exc:
                print(f"{path}: cannot write the log: {exc.strerror or exc}", file=sys.stderr)
                return WRITE_FAILED
    finally:
        os.close(fd)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
