"""The values of a reference CSV (``t,x,y``): parsed in bulk by numpy, a part with a problem line by line to name it."""

from __future__ import annotations

import csv
import io
import math
import warnings
from collections.abc import Iterable

import numpy as np

from core.errors import FileFormatError
from core.vocabulary import FloatArray

#: Characters parsed by one numpy call: large enough that the calls cost nothing, small enough that a part with
#: a bad line, parsed again line by line to name it, is quick.
_PART_CHARACTERS = 1 << 21
HEADER = ["t", "x", "y"]
IntArray = np.ndarray


def _is_blank(row: list[str]) -> bool:
    """A line with nothing but commas and spaces: skipped, as spreadsheets leave them."""
    return not row or all(not cell.strip() for cell in row)


def _checked_rows(
    rows: Iterable[list[str]], first_line: int, where: str, values: list[list[float]], lines: list[int]
) -> None:
    """Appends each row's three finite numbers to ``values`` and its line to ``lines``; FILE_FORMAT_ERROR naming the line."""
    for line_number, row in enumerate(rows, start=first_line):
        if _is_blank(row):
            continue
        if len(row) != 3:
            raise FileFormatError(f"{where} line {line_number}: expected 3 values t,x,y, found {len(row)}.")
        try:
            numbers = [float(cell) for cell in row]
        except ValueError:
            raise FileFormatError(f"{where} line {line_number}: {','.join(row)[:80]!r} is not three numbers.") from None
        if not all(math.isfinite(number) for number in numbers):
            raise FileFormatError(f"{where} line {line_number}: values must be finite, found {','.join(row)[:80]!r}.")
        values.append(numbers)
        lines.append(line_number)


def _line_by_line(text: str, first_line: int, where: str) -> tuple[FloatArray, IntArray]:
    """The values of ``text`` (whole lines, the first one line ``first_line`` of the file) read as the csv module reads them."""
    reader = csv.reader(io.StringIO(text, newline=""))
    values: list[list[float]] = []
    lines: list[int] = []
    try:
        _checked_rows(reader, first_line, where, values, lines)
    except csv.Error as exc:  # a field over the csv module's limit, a NUL byte, ...
        raise FileFormatError(f"{where} line {first_line - 1 + reader.line_num}: not valid CSV: {exc}.") from None
    return np.array(values, dtype=np.float64).reshape(-1, 3), np.array(lines, dtype=np.int64)


def _in_bulk(part: str) -> FloatArray | None:
    """The values of ``part`` parsed by numpy, or ``None`` when it holds anything but lines of three finite numbers."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # numpy warns of a part of blank lines only: read line by line then
            values = np.loadtxt(io.StringIO(part), delimiter=",", comments=None, dtype=np.float64, ndmin=2)
    except ValueError:  # not a number, a line of more or fewer values, ...: line by line names it
        return None
    if values.shape[1:] != (3,) or not np.all(np.isfinite(values)):
        return None
    return values


def _parts(body: str) -> Iterable[str]:
    """``body`` in whole lines of about :data:`_PART_CHARACTERS` each."""
    start = 0
    while start < len(body):
        end = body.find("\n", start + _PART_CHARACTERS)
        end = len(body) if end < 0 else end + 1
        yield body[start:end]
        start = end


def _header_problem(cells: list[str], where: str) -> FileFormatError | None:
    if [cell.strip().lower() for cell in cells] != HEADER:
        return FileFormatError(f"{where} line 1: expected the header t,x,y, found {','.join(cells)[:80]!r}.")
    return None


def _whole_file(text: str, where: str) -> tuple[FloatArray, IntArray]:
    """A file the csv module must read whole: quoted fields (which may span lines) or lone carriage returns."""
    reader = csv.reader(io.StringIO(text, newline=""))
    try:
        rows = list(reader)
    except csv.Error as exc:
        raise FileFormatError(f"{where} line {reader.line_num}: not valid CSV: {exc}.") from None
    if not rows:
        raise FileFormatError(f"{where} is empty: expected a header line t,x,y.")
    problem = _header_problem(rows[0], where)
    if problem is not None:
        raise problem
    values: list[list[float]] = []
    lines: list[int] = []
    _checked_rows(rows[1:], 2, where, values, lines)  # rows, not lines: a quoted field may hold a newline
    return np.array(values, dtype=np.float64).reshape(-1, 3), np.array(lines, dtype=np.int64)


def reference_rows(text: str, where: str) -> tuple[FloatArray, IntArray]:
    """The ``(n, 3)`` values of a reference CSV's text and the file line of each; FILE_FORMAT_ERROR naming a bad line.

    Blank lines are skipped. Parts of the file are parsed by ``numpy.loadtxt``; a part it
    refuses, or that holds a value that is not finite, is read again line by line with the csv
    module and ``float``, as the reader always read, which names the first bad line (or, where
    numpy was only stricter than ``float``, gives the values). ``where`` names the file.

    Example:
        >>> values, lines = reference_rows("t,x,y\\n0,1,0\\n\\n0.1,1,0.1\\n", "'r.csv'")
        >>> values.tolist(), lines.tolist()
        ([[0.0, 1.0, 0.0], [0.1, 1.0, 0.1]], [2, 4])
    """
    if "\r" in text:
        text = text.replace("\r\n", "\n")  # the line ends spreadsheets write; the lines stay the same
    if '"' in text or "\r" in text or "\0" in text:
        return _whole_file(text, where)
    newline = text.find("\n")
    header = text if newline < 0 else text[:newline]
    if not text:
        raise FileFormatError(f"{where} is empty: expected a header line t,x,y.")
    problem = _header_problem(header.split(","), where)
    if problem is not None:
        raise problem
    pieces: list[FloatArray] = []
    line_pieces: list[IntArray] = []
    first_line = 2
    for part in _parts("" if newline < 0 else text[newline + 1 :]):
        values = _in_bulk(part)
        if values is not None and not part.startswith("\n") and "\n\n" not in part:
            count = len(values)  # no blank line (numpy skips empty ones): a line a row, from the part's first
            lines = np.arange(first_line, first_line + count, dtype=np.int64)
        else:
            count = part.count("\n") + (0 if part.endswith("\n") else 1)
            values, lines = _line_by_line(part, first_line, where)
        pieces.append(values)
        line_pieces.append(lines)
        first_line += count
    if not pieces:
        return np.empty((0, 3)), np.empty(0, dtype=np.int64)
    return np.concatenate(pieces), np.concatenate(line_pieces)
