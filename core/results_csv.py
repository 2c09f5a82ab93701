"""The results CSV: ``run,t,q1,q2,x,y,dx,dy`` at full precision, written atomically and read back."""

from __future__ import annotations

import csv
import io
import itertools
import math
import sys
from collections.abc import Iterable, Iterator, Sequence
from decimal import Decimal
from pathlib import Path

import numpy as np

from core.atomic import AtomicTextFile
from core.bounded import read_bounded
from core.checks import file_path, number_array, shown, whole_number
from core.errors import ArgError, ArgValueError, FileError, FileFormatError
from core.results import COLUMNS, RunResult

CSV_HEADER: tuple[str, ...] = ("run", *COLUMNS)
# Rows formatted by one %-operation: a few thousand keeps the text small and the call count low.
_CSV_BLOCK_ROWS = 2048
#: The largest results CSV read (bytes): one run of 10,000,000 samples, the most a run may hold, takes under
#: 1.8 GB at full precision. A larger file (or a device, an endless pipe) is refused before it is read whole.
MAX_RESULTS_CSV_BYTES = 2 << 30
_RESULTS_ADVICE = "export fewer or shorter runs per file."
# Why the writer refuses what the reader would: every file write_csv makes reads back.
_UNREADABLE = "a results CSV of it could not be read back, so nothing was written; rescale or drop these samples."
#: Run numbers a results CSV holds: what numpy's int64 (the reader's grouping) can.
_RUN_NUMBER_LIMIT = 2**63


def _run_number(value: object) -> int:
    """A run number: a whole number that fits an int64 (ARG_ERROR otherwise)."""
    number = whole_number("run number", value)
    if not -_RUN_NUMBER_LIMIT <= number < _RUN_NUMBER_LIMIT:
        raise ArgError(f"run number must fit 64 bits, found {shown(number)}.")
    return number


def _beyond_the_floats(t_first: float, t_last: float, dx: np.ndarray, dy: np.ndarray) -> str | None:
    """Why samples of one run are beyond any run (a span or a |δ| past the largest float), or ``None``.

    The figures are worked out without overflow (the span in decimal, |δ| halved first), so a message
    never says inf for numbers that are all finite.
    """
    with np.errstate(over="ignore"):
        span_overflows = not math.isfinite(t_last - t_first)
        norm_overflows = dx.size > 0 and not np.all(np.isfinite(np.hypot(dx, dy)))
    parts = []
    if span_overflows:
        parts.append(f"spans {Decimal(t_last) - Decimal(t_first):.6g} s")
    if norm_overflows:
        parts.append(f"reaches a |δ| of {2 * Decimal(float(np.max(np.hypot(0.5 * dx, 0.5 * dy)))):.6g} m")
    if not parts:
        return None
    return f"{' and '.join(parts)}, beyond the largest float ({sys.float_info.max:.6g})"


def write_csv(path: str | Path, runs: Iterable[RunResult], numbers: Sequence[int] | None = None) -> Path:
    """Write ``runs`` as CSV (``run,t,q1,q2,x,y,dx,dy``, full precision), atomically.

    The ``run`` column holds ``numbers`` (one per run: the window's run numbers), or
    1, 2, … when none are given. The data go to a temporary file beside ``path`` that
    is renamed over it only once complete, so a failure (permission, full disk) leaves
    any earlier file intact. Raises FILE_ERROR naming the path.
    """
    # Checked before the file is touched: a refused call leaves any earlier file as it was.
    try:
        runs = list(runs)
    except TypeError:
        raise ArgError(f"write_csv needs a list of runs, got {shown(runs)}.") from None
    for index, run in enumerate(runs):
        if not isinstance(run, RunResult):
            raise ArgError(f"write_csv needs runs (RunResult), got {shown(run)} at index {index}.")
    if numbers is None:
        run_numbers = list(range(1, len(runs) + 1))
    else:
        try:
            run_numbers = [_run_number(number) for number in numbers]
        except TypeError:
            raise ArgError(f"numbers must be a list of run numbers, got {shown(numbers)}.") from None
        if len(run_numbers) != len(runs):
            raise ArgValueError(f"write_csv got {len(runs)} runs but {len(run_numbers)} numbers")
    writer = CsvWriter(path)
    try:
        for number, run in zip(run_numbers, runs, strict=True):
            writer.write_rows(number, run.columns())
        return writer.commit()
    except BaseException:
        writer.abort()
        raise


class CsvWriter:
    """The results CSV written a piece at a time, for callers that show progress or may cancel.

    Opening writes the header to a temporary file beside ``path``; :meth:`write_rows`
    appends rows of one run; :meth:`commit` renames the file over ``path``, and
    :meth:`abort` (or any failure) removes it, so an earlier file at ``path`` is only
    ever replaced by a complete one. Raises FILE_ERROR naming the path.

    Example:
        >>> import tempfile, numpy as np
        >>> folder = tempfile.mkdtemp()
        >>> writer = CsvWriter(f"{folder}/runs.csv")
        >>> writer.write_rows(1, np.zeros((2, 7)))
        >>> writer.commit().read_text().splitlines()[1]
        '1,0.0,0.0,0.0,0.0,0.0,0.0,0.0'
    """

    def __init__(self, path: str | Path) -> None:
        self._file = AtomicTextFile(path)
        self.path = self._file.path
        self.rows_written = 0
        # The first and the last t of each run so far: commit refuses a span the reader would refuse.
        self._times: dict[int, tuple[float, float]] = {}
        self._file.write(",".join(CSV_HEADER) + "\n")

    @property
    def open(self) -> bool:
        """True until :meth:`commit` or :meth:`abort`."""
        return self._file.open

    @property
    def file(self) -> AtomicTextFile:
        """The file being written, to commit with others (:func:`core.atomic.commit_together`)."""
        return self._file

    def write_rows(self, run_number: int, table: np.ndarray) -> None:
        """Append ``table`` (an ``(n, 7)`` array in :data:`COLUMNS` order) as rows of run ``run_number``."""
        if not self._file.open:
            raise ArgValueError("This CSV writer is closed.")
        number = _run_number(run_number)
        table = number_array("table", table)
        if table.ndim != 2 or table.shape[1] != len(COLUMNS):
            raise ArgError(f"table must be an (n, {len(COLUMNS)}) array of samples, found shape {table.shape}.")
        if not np.all(np.isfinite(table)):  # the reader refuses them: never write a file it cannot read back
            raise ArgError("table must hold finite numbers only.")
        problem = _beyond_the_floats(0.0, 0.0, table[:, 5], table[:, 6])
        if problem is not None:
            raise ArgError(f"run {number} {problem}: {_UNREADABLE}")
        # %r is repr(): the shortest text that reads back to the identical float.
        row_format = f"{number}," + ",".join(["%r"] * len(COLUMNS)) + "\n"
        block_format = row_format * _CSV_BLOCK_ROWS
        try:
            # Block by block: memory stays bounded for long runs, and each block is one
            # formatting call instead of one per float.
            for start in range(0, len(table), _CSV_BLOCK_ROWS):
                values = table[start : start + _CSV_BLOCK_ROWS].ravel().tolist()
                rows = len(values) // len(COLUMNS)
                template = block_format if rows == _CSV_BLOCK_ROWS else row_format * rows
                self._file.write(template % tuple(values))
                self.rows_written += rows
        except BaseException:
            self._file.abort()
            raise
        if len(table):
            first, _ = self._times.get(number, (float(table[0, 0]), 0.0))
            self._times[number] = (first, float(table[-1, 0]))

    def commit(self) -> Path:
        """Finish the file and put it at ``path`` (keeping an old file's permissions); returns ``path``."""
        if not self._file.open:
            raise ArgValueError("This CSV writer is closed.")
        for number, (first, last) in self._times.items():  # a run's span is known once all its rows are
            problem = _beyond_the_floats(first, last, np.empty(0), np.empty(0))
            if problem is not None:
                self._file.abort()
                raise ArgError(f"run {number} {problem}: {_UNREADABLE}")
        return self._file.commit()

    def abort(self) -> None:
        """Drop what was written; any earlier file at ``path`` stays as it was. Safe to call twice."""
        self._file.abort()


def _numbered_rows(reader: Iterator[list[str]], path: Path) -> tuple[list[int], list[list[float]]]:
    header = next(reader, None)
    if header is None or [cell.strip() for cell in header] != list(CSV_HEADER):
        raise FileFormatError(f"{str(path)!r} line 1: expected the header {','.join(CSV_HEADER)}.")
    run_numbers: list[int] = []
    rows: list[list[float]] = []
    for line_number, row in enumerate(reader, start=2):
        if not row:
            continue
        where = f"{str(path)!r} line {line_number}"
        if len(row) != len(CSV_HEADER):
            raise FileFormatError(f"{where}: expected {len(CSV_HEADER)} values, found {len(row)}.")
        try:
            run_numbers.append(int(row[0]))
            values = [float(cell) for cell in row[1:]]
        except ValueError:
            raise FileFormatError(f"{where}: not numbers: {','.join(row)[:80]!r}.") from None
        if not -_RUN_NUMBER_LIMIT <= run_numbers[-1] < _RUN_NUMBER_LIMIT:
            raise FileFormatError(f"{where}: the run number {shown(run_numbers[-1])} does not fit 64 bits.")
        if not all(math.isfinite(value) for value in values):
            raise FileFormatError(f"{where}: every value must be a finite number, found {','.join(row)[:80]!r}.")
        rows.append(values)
    return run_numbers, rows


def _run_blocks(numbers: np.ndarray) -> tuple[np.ndarray | None, np.ndarray]:
    """How the rows group into runs: an order of the rows (``None``: as they are) and where each run starts in it.

    The runs come in the order their numbers first appear, each with its rows in file order. Work
    linear in the rows when each run's rows are consecutive, as :func:`write_csv` writes them; a
    number that comes back later (a file edited by hand) costs one stable sort.
    """
    starts = np.flatnonzero(np.diff(numbers)) + 1 if numbers.size else np.empty(0, dtype=np.int64)
    starts = np.concatenate(([0], starts)) if numbers.size else starts
    if np.unique(numbers[starts]).size == starts.size:
        return None, starts
    _, first, group = np.unique(numbers, return_index=True, return_inverse=True)
    rank = np.empty_like(first)
    rank[np.argsort(first, kind="stable")] = np.arange(first.size)  # each number's place by first appearance
    order = np.argsort(rank[group], kind="stable")
    ranked = rank[group][order]
    return order, np.concatenate(([0], np.flatnonzero(np.diff(ranked)) + 1))


def read_csv(path: str | Path) -> list[RunResult]:
    """Read a results CSV written by :func:`write_csv` back into runs, in file order (metadata is not stored there)."""
    return [run for _, run in read_numbered_csv(path)]


def read_numbered_csv(path: str | Path) -> list[tuple[int, RunResult]]:
    """Like :func:`read_csv`, with each run's number from the ``run`` column.

    FILE_ERROR when the file cannot be read, FILE_FORMAT_ERROR naming the line when it is
    not a results CSV (every value must be a finite number; a byte-order mark is fine).
    """
    path = file_path(path, "results CSV")
    try:
        raw = read_bounded(path, MAX_RESULTS_CSV_BYTES, "results CSV", _RESULTS_ADVICE)
        # utf-8-sig: spreadsheet programs often start "CSV UTF-8" files with a byte-order mark.
        reader = csv.reader(io.StringIO(raw.decode("utf-8-sig"), newline=""))
        try:
            run_numbers, rows = _numbered_rows(reader, path)
        except csv.Error as exc:  # a field over the csv module's limit, a NUL byte, ...
            line = reader.line_num
            raise FileFormatError(f"{str(path)!r} is not a results CSV: line {line}: {exc}.") from None
    except FileNotFoundError:
        raise FileError(f"Results file {str(path)!r} does not exist.") from None
    except UnicodeDecodeError:
        raise FileFormatError(f"{str(path)!r} is not a text CSV file.") from None
    except OSError as exc:
        raise FileError(f"Cannot read {str(path)!r}: {exc.strerror or exc}.") from None
    numbers = np.asarray(run_numbers, dtype=np.int64)
    table = np.asarray(rows, dtype=float).reshape(-1, len(COLUMNS))
    order, starts = _run_blocks(numbers)
    # Columns of every run at once, read-only: each run's columns are slices of them, shared and not copied.
    columns = np.ascontiguousarray(table[order].T if order is not None else table.T)
    columns.setflags(write=False)
    runs: list[tuple[int, RunResult]] = []
    for start, stop in itertools.pairwise([*starts.tolist(), len(numbers)]):
        number = run_numbers[int(order[start]) if order is not None else start]
        run = RunResult.from_columns(list(columns[:, start:stop]))
        # Finite values whose span or |δ| is beyond the floats (t from -1e308 to 1e308): no run made them.
        if not (math.isfinite(run.duration) and math.isfinite(run.max_error)):
            problem = _beyond_the_floats(float(run.t[0]), float(run.t[-1]), run.dx, run.dy)
            raise FileFormatError(
                f"{str(path)!r}: run {number} {problem}: values beyond any run (is the file corrupted?)."
            )
        runs.append((number, run))
    return runs
