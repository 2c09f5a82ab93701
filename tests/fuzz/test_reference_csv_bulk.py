"""Fuzz the reference CSV reader's bulk parse: it reads every text as the csv module and float() read it, line by line."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import core.reference_csv
from core import FileFormatError
from core.reference_csv import reference_rows
from tests.fuzz.strategies import fuzz_settings

FUZZ = fuzz_settings(150)
# What a cell may hold: numbers as repr, str and spreadsheets write them, and what float() and numpy disagree on.
numbers = st.floats(allow_nan=False, allow_infinity=False).map(repr)
odd = st.sampled_from(
    [
        "1_0",
        " 1",
        "1 ",
        "nan",
        "inf",
        "-inf",
        "+1",
        "1e500",
        "infinity",
        ".5",
        "5.",
        "\u00a01",
        "1\x0b",
        "١",
        "0x10",
        "nan(1)",
        "1e",
        "",
        " ",
        "1 2",
        "٣.5",
        "1e-400",
        "-0",
        "1d5",
        "\t2\t",
        "\x1c3",
    ]
)
cells = st.one_of(numbers, st.floats(-5, 5).map(lambda value: f"{value:.3f}"), odd)
rows = st.one_of(
    st.lists(cells, min_size=3, max_size=3).map(",".join),
    st.lists(cells, min_size=0, max_size=4).map(",".join),
    st.sampled_from(["", "   ", " , , ", ","]),
)
headers = st.sampled_from(["t,x,y", " T , X , Y ", "t,x", "time,x,y", ""])


def line_by_line(text: str) -> object:
    """What the reader gave before parsing in bulk: every line through the csv module and float()."""
    try:
        values, lines = core.reference_csv._whole_file(text, "'r.csv'")
    except FileFormatError as error:
        return error.message
    return values.tolist(), lines.tolist()


@contextmanager
def small_parts() -> Iterator[None]:
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(core.reference_csv, "_PART_CHARACTERS", 40)  # several parts in a few lines
        yield


@FUZZ
@given(headers, st.lists(rows, max_size=12), st.sampled_from(["\n", "\r\n"]), st.booleans())
def test_the_bulk_parse_reads_as_line_by_line(header: str, body: list[str], end: str, last_end: bool) -> None:
    text = end.join([header, *body]) + (end if last_end else "")
    expected = line_by_line(text.replace("\r\n", "\n"))
    for parts in (contextmanager(lambda: iter([None]))(), small_parts()):
        with parts:
            try:
                values, lines = reference_rows(text, "'r.csv'")
            except FileFormatError as error:
                assert error.message == expected
                continue
        assert (values.tolist(), lines.tolist()) == expected
        assert values.dtype == np.float64 and values.shape[1:] == (3,)
