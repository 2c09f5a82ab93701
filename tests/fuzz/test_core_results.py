"""Fuzz RunResult, write_csv, CsvWriter, read_csv and read_numbered_csv with hostile arguments (not file contents)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from core import (
    COLUMNS,
    Arm,
    CsvWriter,
    Reference,
    RunResult,
    SampleBlock,
    read_csv,
    read_numbered_csv,
    simulate,
    write_csv,
)
from tests.fuzz.contract import assert_finite_run, assert_left_intact, folder_state, outcome, refused
from tests.fuzz.strategies import arguments, bad_paths, bad_values, bad_write_paths, fuzz_settings, numpy_arrays

FUZZ = fuzz_settings(40)
column_values = st.lists(st.floats(-2, 2), min_size=3, max_size=3)
RUN = simulate(Arm(1.0, 0.8), Reference.from_samples([1.0, 1.01, 1.02], [0.0, 0.01, 0.02], 0.01), vmax=5.0)


@pytest.fixture(scope="module")
def folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("results")


@FUZZ
@given(
    arguments({name: column_values for name in COLUMNS}, max_bad=1),
    arguments(
        {
            "mode": st.sampled_from(["OFFLINE_GIVEN", "ONLINE"]),
            "status": st.sampled_from(["ok", "stopped", "ARG_ERROR"]),
            "solver": st.sampled_from(["rk4", None]),
            "message": st.just(""),
        },
        max_bad=1,
    ),
)
def test_run_result(columns: dict[str, Any], metadata: dict[str, Any]) -> None:
    run = outcome(RunResult, **columns, **metadata)
    if refused(run):
        return
    assert len(run) == np.asarray(run.t).size
    outcome(run.with_status, "stopped", "by the user")
    assert run.columns().shape == (len(run), len(COLUMNS))


@FUZZ
@given(st.one_of(st.just([RUN]), st.just([RUN, RUN]), bad_values), st.one_of(st.none(), st.just([3, 7]), bad_values))
def test_write_csv_arguments(folder: Path, runs: Any, numbers: Any) -> None:
    path = folder / "runs.csv"
    before = folder_state(folder)
    written = outcome(write_csv, path, runs, numbers)
    if refused(written):
        assert_left_intact(before, folder)
    else:
        back = read_numbered_csv(written)
        assert sum(len(run) for _, run in back) == sum(len(run) for run in runs)
        for _, run in back:
            assert_finite_run(run)


@FUZZ
@given(bad_write_paths)
def test_write_csv_paths(path: Any) -> None:
    before = folder_state(Path.cwd())
    written = outcome(write_csv, path, [RUN])
    if refused(written):
        assert_left_intact(before, Path.cwd())
    else:
        # A text path may well be a usable file name (relative, in the scratch folder): it must read back.
        (back,) = read_csv(written)
        assert back.same_as(RUN)


@FUZZ
@given(
    st.one_of(st.integers(1, 5), bad_values),
    st.one_of(
        st.lists(st.lists(st.floats(-2, 2), min_size=7, max_size=7), max_size=4).map(np.array),
        numpy_arrays(),
        bad_values,
    ),
)
def test_csv_writer_rows(folder: Path, number: Any, table: Any) -> None:
    before = folder_state(folder)
    writer = outcome(CsvWriter, folder / "pieces.csv")
    assert not refused(writer)
    try:
        wrote = outcome(writer.write_rows, number, table)
        if refused(wrote):
            writer.abort()
            assert_left_intact(before, folder)  # the earlier pieces.csv, and no temporary file
            return
        path = writer.commit()
    finally:
        writer.abort()
    # What the writer accepted, the reader reads back, value for value.
    runs = outcome(read_numbered_csv, path)
    assert not refused(runs), runs
    rows = np.asarray(table, dtype=float).reshape(-1, len(COLUMNS))
    if len(rows):
        ((read_number, run),) = runs
        assert read_number == int(number)
        np.testing.assert_array_equal(run.columns(), rows)
    else:
        assert runs == []


@FUZZ
@given(bad_paths)
def test_read_csv_paths(path: Any) -> None:
    for read in (read_csv, read_numbered_csv):
        runs = outcome(read, path)
        if not refused(runs):
            # Only a file an earlier example wrote in the scratch folder reads.
            assert isinstance(path, str) and Path(path).is_file(), path
            for run in runs:
                assert_finite_run(run[1] if isinstance(run, tuple) else run)


@FUZZ
@given(
    st.one_of(bad_values, st.just(["ok", ""]), st.sampled_from(["ok", "stopped", "ARG_ERROR", "bogus", ""])),
    st.one_of(st.just(RUN), bad_values),
)
def test_run_result_methods(status: Any, other: Any) -> None:
    marked = outcome(RUN.with_status, status, "message")
    if not refused(marked):
        assert_finite_run(marked)
    same = outcome(RUN.same_as, other)
    if not refused(same):
        assert isinstance(same, bool)


@FUZZ
@given(st.one_of(st.lists(column_values, max_size=8), bad_values), st.one_of(st.just({}), st.just({"mode": "x"})))
def test_run_result_from_columns_and_empty(columns: Any, metadata: dict[str, Any]) -> None:
    run = outcome(RunResult.from_columns, columns, **metadata)
    if not refused(run):
        assert len(run.columns()) == len(run)
    empty = outcome(RunResult.empty, **metadata)
    if not refused(empty):
        assert len(empty) == 0


@FUZZ
@given(
    st.one_of(st.lists(st.lists(st.floats(-2, 2), min_size=7, max_size=7), max_size=3).map(np.array), numpy_arrays())
)
def test_sample_block_from_rows(rows: Any) -> None:
    block = outcome(SampleBlock.from_rows, rows)
    if not refused(block):
        assert len(block) == len(rows)
