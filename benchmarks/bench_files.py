"""Reading files: a 1,000,000-row reference CSV against numpy.loadtxt of the same file, and results CSVs of many runs.

The reference is the report's benchmark signal on t = 0:1e-3:999.999 at full precision (the
rows ``repr`` writes). ``Reference.from_csv`` (the whole reader: the file read with its bound,
every check, the reference built) and ``numpy.loadtxt(path, delimiter=",", skiprows=1)``
take turns in one process; the medians of their wall times are compared. A malformed line
is timed near the start and near the end. Results CSVs of 5,000, 20,000 and 50,000
one-sample runs, read in turns, show how ``read_csv`` grows with the runs: the time per run should stay flat.
"""

from __future__ import annotations

import contextlib
import statistics
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import numpy as np  # noqa: E402

from core import FileFormatError, Reference, RunResult, read_csv, write_csv  # noqa: E402

ROWS = 1_000_000
ROUNDS = 7
#: Reading the reference may take at most this many times what numpy.loadtxt takes on the same file.
TARGET_RATIO = 1.5
#: From the fewest to the most runs, the time per run may grow by at most this much (it grew 6x when it was quadratic).
TARGET_PER_RUN_GROWTH = 1.5
RUN_COUNTS = (5_000, 20_000, 50_000)


def write_reference(path: Path, bad_line: int | None = None) -> None:
    t = np.arange(ROWS) * 1e-3
    x, y = 0.7 * np.cos(10 * t), 0.7 * np.sin(10 * t) + 0.01
    lines = [f"{a!r},{b!r},{c!r}\n" for a, b, c in zip(t.tolist(), x.tolist(), y.tolist(), strict=True)]
    if bad_line is not None:
        lines[bad_line - 2] = "0.5,oops,0.1\n"
    path.write_text("t,x,y\n" + "".join(lines), encoding="utf-8")


def seconds(call: Callable[[], object]) -> float:
    """Wall time of ``call()``; a refusal (FILE_FORMAT_ERROR) is what a malformed file is timed to."""
    started = time.perf_counter()
    with contextlib.suppress(FileFormatError):
        call()
    return time.perf_counter() - started


def reference_figures(folder: Path) -> bool:
    path = folder / "reference.csv"
    write_reference(path)
    ours: list[float] = []
    numpy: list[float] = []
    for _ in range(ROUNDS):  # interleaved: the machine's load falls on both alike
        numpy.append(seconds(lambda: np.loadtxt(path, delimiter=",", skiprows=1)))
        ours.append(seconds(lambda: Reference.from_csv(path)))
    ratio = statistics.median(ours) / statistics.median(numpy)
    size = path.stat().st_size / 1e6
    print(
        f"  reference CSV, {ROWS:,} rows ({size:.1f} MB): Reference.from_csv median {statistics.median(ours):.3f} s, "
        f"numpy.loadtxt {statistics.median(numpy):.3f} s, ratio {ratio:.2f} (target <= {TARGET_RATIO:g})  "
        f"{'ok' if ratio <= TARGET_RATIO else 'MISSED'}"
    )
    for line in (3, ROWS - 10):
        write_reference(path, bad_line=line)
        print(
            f"  a malformed line {line:,}: reported after {min(seconds(lambda: Reference.from_csv(path)) for _ in range(3)):.3f} s"
        )
    return ratio <= TARGET_RATIO


def results_figures(folder: Path) -> bool:
    paths = {count: folder / f"runs-{count}.csv" for count in RUN_COUNTS}
    for count, path in paths.items():
        write_csv(path, [RunResult.from_columns([np.array([float(k)])] * 7) for k in range(count)])
    times: dict[int, list[float]] = {count: [] for count in RUN_COUNTS}
    for _ in range(3):  # the sizes take turns: the machine's load falls on all alike
        for count, path in paths.items():
            times[count].append(seconds(lambda: read_csv(path)))  # noqa: B023  (called at once)
    per_run = [statistics.median(times[count]) / count for count in RUN_COUNTS]
    for count, each in zip(RUN_COUNTS, per_run, strict=True):
        print(f"  results CSV of {count:,} one-sample runs: read_csv {each * count:.3f} s, {each * 1e6:.1f} µs a run")
    growth = per_run[-1] / per_run[0]
    print(
        f"  time per run, {RUN_COUNTS[-1]:,} runs against {RUN_COUNTS[0]:,}: {growth:.2f}x "
        f"(target <= {TARGET_PER_RUN_GROWTH:g})  {'ok' if growth <= TARGET_PER_RUN_GROWTH else 'MISSED'}"
    )
    return growth <= TARGET_PER_RUN_GROWTH


def main() -> int:
    print(f"reading files — numpy {np.__version__}")
    with tempfile.TemporaryDirectory() as folder:
        reference_figures(Path(folder))
        results_figures(Path(folder))
    return 0


if __name__ == "__main__":
    sys.exit(main())
