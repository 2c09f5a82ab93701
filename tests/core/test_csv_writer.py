"""core.CsvWriter: the results CSV written in pieces, committed atomically or aborted leaving the old file."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from core import COLUMNS, ArgError, CsvWriter, FileError, RunResult, read_csv, write_csv

OLD_CONTENT = "an older export\n"


def run_of(n: int, offset: float = 0.0) -> RunResult:
    t = np.arange(n) * 0.001 + offset
    return RunResult(t, np.sin(t), np.cos(t), t / 3.0, -t, t * 1e-9, np.full(n, 0.1))


def temporary_files(folder: Path) -> list[str]:
    return sorted(name for name in os.listdir(folder) if name.endswith(".tmp"))


def test_pieces_give_the_same_text_as_write_csv(tmp_path: Path) -> None:
    runs = [run_of(5000), run_of(3, offset=2.0)]
    whole = write_csv(tmp_path / "whole.csv", runs)
    writer = CsvWriter(tmp_path / "pieces.csv")
    for number, run in enumerate(runs, start=1):
        table = run.columns()
        for start in range(0, len(table), 777):
            writer.write_rows(number, table[start : start + 777])
    assert writer.rows_written == 5003
    pieces = writer.commit()
    assert not writer.open
    assert pieces.read_bytes() == whole.read_bytes()
    back = read_csv(pieces)
    np.testing.assert_array_equal(back[0].columns(), runs[0].columns())
    assert temporary_files(tmp_path) == []


def test_nothing_reaches_the_target_before_commit(tmp_path: Path) -> None:
    path = tmp_path / "runs.csv"
    path.write_text(OLD_CONTENT, encoding="utf-8")
    writer = CsvWriter(path)
    writer.write_rows(1, run_of(10).columns())
    assert path.read_text(encoding="utf-8") == OLD_CONTENT
    assert len(temporary_files(tmp_path)) == 1
    writer.commit()
    assert path.read_text(encoding="utf-8").startswith(",".join(("run",) + COLUMNS))


def test_abort_leaves_the_old_file_and_no_temporary(tmp_path: Path) -> None:
    path = tmp_path / "runs.csv"
    path.write_text(OLD_CONTENT, encoding="utf-8")
    writer = CsvWriter(path)
    writer.write_rows(1, run_of(100).columns())
    writer.abort()
    writer.abort()  # twice is harmless
    assert path.read_text(encoding="utf-8") == OLD_CONTENT
    assert temporary_files(tmp_path) == []
    with pytest.raises(ValueError):
        writer.write_rows(2, run_of(1).columns())
    with pytest.raises(ValueError):
        writer.commit()


def test_failed_rename_is_file_error_and_leaves_the_old_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = tmp_path / "runs.csv"
    path.write_text(OLD_CONTENT, encoding="utf-8")
    writer = CsvWriter(path)
    writer.write_rows(1, run_of(10).columns())

    def refuse(source: str, target: str) -> None:
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(os, "replace", refuse)
    with pytest.raises(FileError, match="Nothing was overwritten"):
        writer.commit()
    assert path.read_text(encoding="utf-8") == OLD_CONTENT
    assert temporary_files(tmp_path) == []


def test_a_missing_folder_is_file_error_at_once(tmp_path: Path) -> None:
    with pytest.raises(FileError) as caught:
        CsvWriter(tmp_path / "missing" / "runs.csv")
    assert "does not exist" in caught.value.message


# Regressions found by the fuzz tests (tests/fuzz).
def test_rows_the_reader_could_not_read_back_are_refused(tmp_path: Path) -> None:
    writer = CsvWriter(tmp_path / "runs.csv")
    try:
        for number, table in ((2.5, np.zeros((1, 7))), (True, np.zeros((1, 7))), (1, "abc"), (1, np.zeros(7))):
            with pytest.raises(ArgError):  # 2.5 was written as run 2; "abc" was an AttributeError
                writer.write_rows(number, table)  # type: ignore[arg-type]
        with pytest.raises(ArgError):  # written, then refused by read_csv
            writer.write_rows(1, np.full((1, 7), np.nan))
        writer.write_rows(3, np.ones((2, 7)))
        (run,) = read_csv(writer.commit())
    finally:
        writer.abort()
    assert run.columns().tolist() == np.ones((2, 7)).tolist()
