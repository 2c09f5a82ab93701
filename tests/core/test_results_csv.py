"""RunResult and the results CSV: exact round trip, atomic writes that leave old files intact, FILE_ERROR paths."""

from __future__ import annotations

import os
import stat
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from core import (
    COLUMNS,
    ArgError,
    FileError,
    FileFormatError,
    PointNotReachableError,
    Reference,
    RunResult,
    SampleBlock,
    read_csv,
    read_numbered_csv,
    simulate,
    write_csv,
)
from core.results_csv import CSV_HEADER
from tests.common import ARM

OLD_CONTENT = "run,t,q1,q2,x,y,dx,dy\n1,0.0,0.0,0.0,1.8,0.0,0.0,0.0\n"


def example_run() -> RunResult:
    return simulate(ARM, Reference.from_expression("0.6*cos(t)", "0.6*sin(t)", -0.1, 1, 0.001), vmax=1.0)


def partial_run() -> RunResult:
    reference = Reference.from_expression("1.205 + t", "0.1*t", 0.0, 1.0, 0.01)
    with pytest.raises(PointNotReachableError) as caught:
        simulate(ARM, reference, vmax=10.0, solver="euler")
    assert caught.value.partial is not None
    return caught.value.partial


def awkward_run() -> RunResult:
    values = np.array([0.1, -0.0, 5e-324, 1e300, -2.2250738585072014e-308, 1 / 3, 123456789.12345678])
    return RunResult(*(np.roll(values, shift) for shift in range(7)))


def bits(array: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(array, dtype=np.float64).view(np.int64)


def test_round_trip_is_exact_bit_for_bit(tmp_path: Path) -> None:
    runs = [example_run(), partial_run(), awkward_run()]
    path = write_csv(tmp_path / "runs.csv", runs)
    assert path == tmp_path / "runs.csv"
    back = read_csv(path)
    assert len(back) == 3
    for original, copy in zip(runs, back, strict=True):
        assert len(copy) == len(original)
        for name in COLUMNS:
            np.testing.assert_array_equal(bits(getattr(copy, name)), bits(getattr(original, name)), err_msg=name)


def test_file_layout(tmp_path: Path) -> None:
    path = write_csv(tmp_path / "runs.csv", [example_run(), partial_run()])
    lines = path.read_text(encoding="utf-8").splitlines()
    assert lines[0] == "run,t,q1,q2,x,y,dx,dy" == ",".join(CSV_HEADER)
    assert len(lines) == 1 + 1101 + 60
    assert lines[1].startswith("1,-0.1,") and lines[-1].startswith("2,0.59")
    assert all(len(line.split(",")) == 8 for line in lines)


def test_empty_run_writes_only_the_header(tmp_path: Path) -> None:
    path = write_csv(tmp_path / "empty.csv", [RunResult.empty()])
    assert path.read_text(encoding="utf-8") == "run,t,q1,q2,x,y,dx,dy\n"
    assert read_csv(path) == []


class ExplodingRun(RunResult):
    """A run whose data cannot be produced: the write fails after the first run was written."""

    def columns(self) -> np.ndarray:
        raise RuntimeError("disk on fire")


def temporary_files(folder: Path) -> list[str]:
    return sorted(name for name in os.listdir(folder) if name.endswith(".tmp"))


def test_failure_mid_write_leaves_the_old_file(tmp_path: Path) -> None:
    path = tmp_path / "runs.csv"
    path.write_text(OLD_CONTENT, encoding="utf-8")
    broken = ExplodingRun(*(np.zeros(3) for _ in COLUMNS))
    with pytest.raises(RuntimeError, match="disk on fire"):
        write_csv(path, [example_run(), broken])
    assert path.read_text(encoding="utf-8") == OLD_CONTENT
    assert temporary_files(tmp_path) == []


def test_failed_rename_is_file_error_and_leaves_the_old_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = tmp_path / "runs.csv"
    path.write_text(OLD_CONTENT, encoding="utf-8")

    def refuse(source: str, target: str) -> None:
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(os, "replace", refuse)
    with pytest.raises(FileError) as caught:
        write_csv(path, [example_run()])
    assert str(path) in caught.value.message and "Nothing was overwritten" in caught.value.message
    assert path.read_text(encoding="utf-8") == OLD_CONTENT
    assert temporary_files(tmp_path) == []


def test_interrupted_generator_leaves_the_old_file(tmp_path: Path) -> None:
    path = tmp_path / "runs.csv"
    path.write_text(OLD_CONTENT, encoding="utf-8")

    def runs() -> Iterator[RunResult]:
        yield example_run()
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        write_csv(path, runs())
    assert path.read_text(encoding="utf-8") == OLD_CONTENT
    assert temporary_files(tmp_path) == []


def test_overwrite_keeps_the_file_mode(tmp_path: Path) -> None:
    path = tmp_path / "runs.csv"
    path.write_text(OLD_CONTENT, encoding="utf-8")
    path.chmod(0o640)
    write_csv(path, [awkward_run()])
    assert stat.S_IMODE(path.stat().st_mode) == 0o640
    assert len(read_csv(path)[0]) == 7


def test_missing_folder_is_file_error(tmp_path: Path) -> None:
    target = tmp_path / "missing" / "runs.csv"
    with pytest.raises(FileError) as caught:
        write_csv(target, [awkward_run()])
    assert str(target) in caught.value.message
    assert not (tmp_path / "missing").exists()


def test_parent_that_is_a_file_is_file_error(tmp_path: Path) -> None:
    (tmp_path / "plain").write_text("not a folder", encoding="utf-8")
    with pytest.raises(FileError):
        write_csv(tmp_path / "plain" / "runs.csv", [awkward_run()])


def test_target_that_is_a_folder_is_file_error(tmp_path: Path) -> None:
    (tmp_path / "runs.csv").mkdir()
    with pytest.raises(FileError, match="Nothing was overwritten"):
        write_csv(tmp_path / "runs.csv", [awkward_run()])
    assert temporary_files(tmp_path) == []
    assert (tmp_path / "runs.csv").is_dir()


def test_read_errors(tmp_path: Path) -> None:
    with pytest.raises(FileError, match="does not exist"):
        read_csv(tmp_path / "nothing.csv")
    bad_header = tmp_path / "header.csv"
    bad_header.write_text("t,x,y\n0,1,0\n", encoding="utf-8")
    with pytest.raises(FileFormatError, match="line 1"):
        read_csv(bad_header)
    short_row = tmp_path / "short.csv"
    short_row.write_text(OLD_CONTENT + "1,0.1,0.0\n", encoding="utf-8")
    with pytest.raises(FileFormatError, match="line 3: expected 8 values, found 3"):
        read_csv(short_row)
    not_numbers = tmp_path / "words.csv"
    not_numbers.write_text(OLD_CONTENT + "\n1,a,b,c,d,e,f,g\n", encoding="utf-8")
    with pytest.raises(FileFormatError, match="line 4"):
        read_csv(not_numbers)


def test_run_result_basics() -> None:
    run = partial_run()
    assert not run.ok and run.status == "POINT_NOT_REACHABLE_ERROR"
    assert run.duration == pytest.approx(0.59)
    np.testing.assert_allclose(run.error_norm, np.hypot(run.dx, run.dy))
    assert run.max_error == pytest.approx(float(np.max(np.hypot(run.dx, run.dy))))
    assert run.columns().shape == (60, 7)
    assert run.with_status("ok", "").ok
    with pytest.raises(ValueError):
        run.q1[0] = 1.0
    with pytest.raises(ValueError):
        RunResult(np.zeros(2), np.zeros(3), *(np.zeros(2) for _ in range(5)))
    empty = RunResult.empty(mode="ONLINE")
    assert len(empty) == 0 and empty.max_error == 0.0 and empty.duration == 0.0


def test_runs_are_written_and_read_back_under_their_own_numbers(tmp_path: Path) -> None:
    """Without numbers runs are numbered from 1 as before; numbers that do not match the runs are refused."""
    run = partial_run()
    path = write_csv(tmp_path / "numbered.csv", [run, run], numbers=[3, 7])
    lines = path.read_text(encoding="utf-8").splitlines()
    assert lines[1].startswith("3,") and lines[-1].startswith("7,")
    numbered = read_numbered_csv(path)
    assert [number for number, _ in numbered] == [3, 7]
    assert all(np.array_equal(result.columns(), run.columns()) for _, result in numbered)
    # Without numbers, runs are numbered from 1 as before.
    assert [number for number, _ in read_numbered_csv(write_csv(tmp_path / "plain.csv", [run, run]))] == [1, 2]
    with pytest.raises(ValueError):
        write_csv(tmp_path / "wrong.csv", [run], numbers=[1, 2])


def test_a_run_result_knows_its_reference_and_compares_exactly() -> None:
    """same_as is bit for bit: one ulp or another status makes a different run."""
    run = partial_run()
    np.testing.assert_allclose(run.x_ref, run.x - run.dx)
    np.testing.assert_allclose(run.y_ref, run.y - run.dy)
    copy = RunResult.from_columns([np.array(getattr(run, name)) for name in COLUMNS], status=run.status)
    assert run.same_as(copy) and copy.same_as(run)
    nudged = [np.array(getattr(run, name)) for name in COLUMNS]
    nudged[1][-1] = np.nextafter(nudged[1][-1], 10.0)
    assert not run.same_as(RunResult.from_columns(nudged, status=run.status))
    assert not run.same_as(run.with_status("ok", ""))


def test_read_csv_accepts_a_byte_order_mark_like_from_csv(tmp_path: Path) -> None:
    plain = tmp_path / "plain.csv"
    write_csv(plain, [example_run()])
    marked = tmp_path / "marked.csv"
    marked.write_bytes(b"\xef\xbb\xbf" + plain.read_bytes())  # as Excel saves "CSV UTF-8"
    (run,) = read_csv(marked)
    (expected,) = read_csv(plain)
    for name in COLUMNS:
        assert np.array_equal(getattr(run, name), getattr(expected, name)), name


def test_a_field_over_the_csv_limit_is_a_file_format_error(tmp_path: Path) -> None:
    """Longer than the csv module's limit; the message names the line without quoting the field in full."""
    path = tmp_path / "long.csv"
    path.write_text(OLD_CONTENT + "1," + "9" * 131_073 + ",0,0,0,0,0,0\n", encoding="utf-8")
    with pytest.raises(FileFormatError) as caught:
        read_csv(path)
    assert "line 3" in caught.value.message
    assert len(caught.value.message) < 400  # the field is not quoted in full


@pytest.mark.parametrize("cell", ["nan", "inf", "-inf", "1e400"])
def test_a_cell_not_a_finite_number_is_a_file_format_error(tmp_path: Path, cell: str) -> None:
    path = tmp_path / "cells.csv"
    path.write_text(OLD_CONTENT + f"1,0.1,{cell},0,0,0,0,0\n", encoding="utf-8")
    with pytest.raises(FileFormatError, match="line 3"):
        read_csv(path)


@pytest.mark.parametrize("writer", ["write_csv", "read_csv", "read_numbered_csv", "from_csv"])
def test_a_path_with_a_nul_byte_is_file_error_not_value_error(tmp_path: Path, writer: str) -> None:
    path = str(tmp_path / "bad\x00name.csv")
    call = {
        "write_csv": lambda: write_csv(path, [example_run()]),
        "read_csv": lambda: read_csv(path),
        "read_numbered_csv": lambda: read_numbered_csv(path),
        "from_csv": lambda: Reference.from_csv(path),
    }[writer]
    with pytest.raises(FileError, match="NUL"):
        call()
    assert list(tmp_path.iterdir()) == []


# Regressions found by the fuzz tests (tests/fuzz): each was a traceback, not a documented error.
def test_run_results_refuse_what_is_not_a_run_as_arg_error() -> None:
    with pytest.raises(ArgError):
        RunResult(*[[10**400]] * len(COLUMNS))  # OverflowError
    with pytest.raises(ArgError):
        RunResult.empty().with_status("bogus", "")  # ValueError from the enum
    with pytest.raises(ArgError):
        RunResult.from_columns([])  # "not enough values to unpack"
    with pytest.raises(ArgError):
        SampleBlock.from_rows(np.array([]))  # IndexError
    with pytest.raises(ArgError):
        RunResult.empty().same_as(None)  # type: ignore[arg-type]  # AttributeError
    # Columns of different lengths stay a ValueError for callers that catch one, and are ARG_ERROR now.
    with pytest.raises(ArgError):
        RunResult(np.zeros(2), np.zeros(3), *(np.zeros(2) for _ in range(5)))


def test_write_csv_refuses_bad_arguments_leaving_the_file_alone(tmp_path: Path) -> None:
    path = tmp_path / "runs.csv"
    path.write_text(OLD_CONTENT, encoding="utf-8")
    for runs, numbers in (([1, 2], None), ([partial_run()], ["1"]), ([partial_run()], [2.5]), (5, None)):
        with pytest.raises(ArgError):
            write_csv(path, runs, numbers)  # type: ignore[arg-type]
    assert path.read_text(encoding="utf-8") == OLD_CONTENT
    assert sorted(item.name for item in tmp_path.iterdir()) == ["runs.csv"]


def test_a_run_number_beyond_64_bits_is_a_file_format_error(tmp_path: Path) -> None:
    path = tmp_path / "runs.csv"
    path.write_text(",".join(CSV_HEADER) + "\n" + "9" * 30 + ",0,0,0,0,0,0,0\n", encoding="utf-8")
    with pytest.raises(FileFormatError, match="does not fit 64 bits"):  # OverflowError in numpy
        read_numbered_csv(path)


def test_a_span_or_error_past_the_floats_is_a_file_format_error(tmp_path: Path) -> None:
    """A run whose duration or |δ| overflows to inf is FILE_FORMAT_ERROR, with its figures given finite."""
    huge = "1.7976931348623157e+308"
    path = tmp_path / "runs.csv"
    for rows in ([f"3,{huge},0,0,1,0,0,0", f"3,-{huge},0,0,1,0,0,0"], [f"3,0,0,0,1,0,{huge},{huge}"]):
        path.write_text(",".join(CSV_HEADER) + "\n" + "\n".join(rows) + "\n", encoding="utf-8")
        # The run read, with a duration of -inf or a |δ| of inf (and a RuntimeWarning from numpy).
        with pytest.raises(FileFormatError, match="run 3 (spans|reaches)") as caught:
            read_csv(path)
        assert "inf" not in caught.value.message  # the figures are finite: 3.59539e+308 s, 2.54232e+308 m


def test_write_csv_refuses_what_read_csv_would_refuse(tmp_path: Path) -> None:
    """So every file written reads back: a span or |δ| beyond the floats is an ArgError and nothing is written."""
    huge = 1.7976931348623157e308
    path = tmp_path / "runs.csv"
    path.write_text(OLD_CONTENT, encoding="utf-8")
    zeros = np.zeros(2)
    spanning = RunResult.from_columns([np.array([-huge, huge]), zeros, zeros, zeros + 1, zeros, zeros, zeros])
    far = RunResult.from_columns([np.array([0.0, 1.0]), zeros, zeros, zeros, zeros, zeros + huge, zeros + huge])
    # Both were written, and read_csv refused the file: "values beyond any run (is the file corrupted?)".
    for run, figure in ((spanning, "spans 3.59539e+308 s"), (far, "reaches a |δ| of 2.54232e+308 m")):
        with pytest.raises(ArgError) as caught:
            write_csv(path, [run])
        assert figure in caught.value.message and "inf" not in caught.value.message
        assert "could not be read back, so nothing was written" in caught.value.message
    # One run in two numbers' worth of rows: the span is the number's, as the reader groups it.
    first, last = (RunResult.from_columns([np.array([t]), *[np.zeros(1)] * 6]) for t in (-huge, huge))
    with pytest.raises(ArgError, match="run 4 spans 3.59539e"):
        write_csv(path, [first, last], [4, 4])
    assert path.read_text(encoding="utf-8") == OLD_CONTENT
    assert sorted(item.name for item in tmp_path.iterdir()) == ["runs.csv"]


def test_rows_group_into_runs_in_the_order_numbers_first_appear(tmp_path: Path) -> None:
    # Rows of one number need not be consecutive (a file edited by hand): each run keeps its rows in file order.
    numbers = [5, 5, 2, 5, 2, 9, -1, 9]
    lines = [f"{number},{row},0,0,1,0,0,0" for row, number in enumerate(numbers)]
    path = tmp_path / "runs.csv"
    path.write_text(",".join(CSV_HEADER) + "\n" + "\n".join(lines) + "\n", encoding="utf-8")
    read = read_numbered_csv(path)
    assert [(number, run.t.tolist()) for number, run in read] == [
        (5, [0.0, 1.0, 3.0]),
        (2, [2.0, 4.0]),
        (9, [5.0, 7.0]),
        (-1, [6.0]),
    ]
    assert all(not run.t.flags.writeable for _, run in read)


class _Counted(np.ndarray):
    """The run numbers the reader groups, counting every element a numpy operation visits."""

    visited = 0

    def __array_ufunc__(self, ufunc: np.ufunc, method: str, *inputs: object, **kwargs: object) -> object:
        _Counted.visited += sum(item.size for item in inputs if isinstance(item, _Counted))
        plain = [np.asarray(item) if isinstance(item, _Counted) else item for item in inputs]
        return getattr(ufunc, method)(*plain, **kwargs)


class _CountingNumpy:
    """numpy, but the integer arrays the reader makes (its run numbers) count the work done on them."""

    def __getattr__(self, name: str) -> object:
        return getattr(np, name)

    @staticmethod
    def asarray(values: object, dtype: object = None) -> np.ndarray:
        array = np.asarray(values, dtype=dtype)
        return array.view(_Counted) if array.dtype.kind == "i" else array


def test_grouping_the_rows_into_runs_visits_each_row_a_few_times(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # Each run scanned every row (table[numbers == number]): 50,000 runs took 16.2 s. Timings: bench_files.py.
    import core.results_csv

    monkeypatch.setattr(core.results_csv, "np", _CountingNumpy())
    for runs in (500, 1000):
        path = tmp_path / f"many-{runs}.csv"
        write_csv(path, [RunResult.from_columns([np.array([float(k)])] * 7) for k in range(runs)])
        _Counted.visited = 0
        read = read_csv(path)
        assert len(read) == runs and all(run.t[0] == k for k, run in enumerate(read))
        assert _Counted.visited <= 4 * runs, (runs, _Counted.visited)  # was runs * runs
