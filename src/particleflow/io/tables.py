"""The run's tables (probes.csv, steps.csv): written in whole lines, cut back on resume."""

from __future__ import annotations

import csv
import io
from pathlib import Path

from .atomic import write_atomic


def header_of(path: Path, default: tuple[str, ...]) -> tuple[str, ...]:
    """The column names of an existing CSV (``default`` if it has none)."""
    try:
        with open(path, newline="", encoding="utf-8") as handle:
            first = next(csv.reader(handle), None)
    except OSError:
        first = None
    return tuple(first) if first else default


class Table:
    """A CSV written in whole lines: rows gather in memory and reach the file in one write
    per flush, so a run killed at any moment leaves a file that is valid up to its last line."""

    def __init__(self, path: Path, header, append: bool):
        self.path = path
        self.file = open(path, "a" if append else "w", newline="")
        self.pending = io.StringIO()
        # one line ending for every row, whether written now or kept by a resume
        self.writer = csv.writer(self.pending, lineterminator="\n")
        if not append:
            self.writer.writerow(header)
            self.flush()

    def row(self, values) -> None:
        self.writer.writerow(values)

    def flush(self) -> None:
        text = self.pending.getvalue()
        if text:
            self.file.write(text)
            self.pending.seek(0)
            self.pending.truncate()
        self.file.flush()

    def close(self) -> None:
        try:
            self.flush()
        finally:
            self.file.close()


def keep_rows_up_to(path: Path, step: int) -> None:
    """Cut a step-indexed CSV back to the rows of steps <= ``step`` (for a resume); a last
    line cut short by a kill is dropped with the rest. Lines are kept byte for byte (read
    without newline translation) and split by the csv module, as they were written."""
    if not path.exists():
        return
    with open(path, newline="", encoding="utf-8") as handle:
        lines = handle.read().splitlines(keepends=True)
    if not lines:
        return
    width = len(next(csv.reader([lines[0]])))
    kept = [lines[0]]
    for line in lines[1:]:
        fields = next(csv.reader([line]), [])
        if not line.endswith("\n") or len(fields) != width:
            break
        try:
            if int(fields[0]) > step:
                break
        except ValueError:
            break
        kept.append(line)
    write_atomic(path, "".join(kept).encode("utf-8"))
