"""The log's writer process: float64 row blocks in on stdin, CSV rows out to a file.

Formatting text costs the run more than gathering its numbers, so the recorder
hands raw blocks to this child, which turns them into text on another core. Each
block is a little-endian int64 row count followed by rows × columns float64
values; each is written through to the file as it comes. When stdin closes (the
run ended, or its process was killed), everything received is already written.

Run as ``python -m hil_bench.csv_writer FILE COLUMNS``; it appends to ``FILE``.
"""

from __future__ import annotations

import struct
import sys

import numpy as np

FORMAT = "%.6g"
"""Six significant digits; a NaN is written as an empty field."""
COUNT = struct.Struct("<q")


def format_rows(block: np.ndarray) -> str:
    """``block`` (rows × columns) as CSV lines, NaN as empty fields."""
    rows, columns = block.shape
    line = ",".join([FORMAT] * columns) + "\n"
    return ((line * rows) % tuple(block.ravel().tolist())).replace("nan", "")


def _read_exactly(stream, n: int) -> bytes:
    data = stream.read(n)
    while 0 < len(data) < n:
        more = stream.read(n - len(data))
        if not more:
            break
        data += more
    return data


def main(argv: list[str]) -> int:
    """Copy blocks from stdin into the file until stdin closes."""
    path, columns = argv[0], int(argv[1])
    stdin = sys.stdin.buffer
    with open(path, "a", encoding="utf-8", newline="") as out:
        while len(head := _read_exactly(stdin, COUNT.size)) == COUNT.size:
            (rows,) = COUNT.unpack(head)
            data = _read_exactly(stdin, rows * columns * 8)
            rows = len(data) // (columns * 8)  # a block cut short: its whole rows
            block = np.frombuffer(data[: rows * columns * 8]).reshape(rows, columns)
            out.write(format_rows(block))
            out.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
