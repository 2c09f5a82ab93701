"""Whatever write_csv writes, read_csv reads back: runs of any finite values, numbered in any order."""

from __future__ import annotations

import itertools
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from core import COLUMNS, RunResult, read_numbered_csv, write_csv
from tests.fuzz.contract import assert_left_intact, folder_state, outcome, refused
from tests.fuzz.strategies import fuzz_settings

FUZZ = fuzz_settings(60)
_names = itertools.count()
# Floats of every size, the ends of the float range and subnormals among them; times mostly small, some huge.
anywhere = st.floats(allow_nan=False, allow_infinity=False)
edges = st.sampled_from([1.7976931348623157e308, -1.7976931348623157e308, 1e308, -1e308, 5e-324, -0.0])
values = st.one_of(anywhere, edges, st.floats(-10, 10))


@st.composite
def runs(draw: st.DrawFn) -> RunResult:
    size = draw(st.integers(0, 4))
    columns = [np.array(draw(st.lists(values, min_size=size, max_size=size)), dtype=float) for _ in COLUMNS]
    return RunResult.from_columns(columns)


@pytest.fixture(scope="module")
def folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("round-trip")


@FUZZ
@given(st.lists(runs(), min_size=1, max_size=4), st.data())
def test_what_write_csv_writes_read_csv_reads_back(folder: Path, written: list[RunResult], data: st.DataObject) -> None:
    numbers = data.draw(st.lists(st.integers(-3, 3), min_size=len(written), max_size=len(written)))
    path = folder / f"runs-{next(_names)}.csv"
    path.write_text("an earlier file\n", encoding="utf-8")
    before = folder_state(folder)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # an overflow warning is a finding
        result = outcome(write_csv, path, written, numbers)
        if refused(result):
            assert result.code == "ARG_ERROR" and "inf" not in result.error.message, result.error
            assert_left_intact(before, folder)
            return
        read = read_numbered_csv(path)  # never refused: that was the finding
    # The reader groups the rows of each number, in the order numbers first appear.
    expected: dict[int, list[np.ndarray]] = {}
    for number, run in zip(numbers, written, strict=True):
        if len(run):
            expected.setdefault(number, []).append(run.columns())
    assert [number for number, _ in read] == list(expected)
    for number, run in read:
        np.testing.assert_array_equal(run.columns(), np.concatenate(expected[number]))
