"""Fuzz the file readers with endless and huge inputs: pipes that never end, files past the bound (sparse)."""

from __future__ import annotations

import itertools
import os
import tempfile
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

import core.reference
import core.results_csv
import core.session
from core import Reference, read_numbered_csv
from core.session import load_session
from tests.fuzz.contract import outcome, refused
from tests.fuzz.strategies import fuzz_settings

FUZZ = fuzz_settings(30)
BOUND = 4 << 10
READERS = ((Reference.from_csv, core.reference), (read_numbered_csv, core.results_csv), (load_session, core.session))
BOUNDS = {
    core.reference: "MAX_REFERENCE_CSV_BYTES",
    core.results_csv: "MAX_RESULTS_CSV_BYTES",
    core.session: "MAX_SESSION_BYTES",
}
# The beginnings of valid files, and anything else.
starts = st.one_of(
    st.sampled_from([b"", b"t,x,y\n", b"\xef\xbb\xbft,x,y\r\n0,1,0\r\n", b"run,t,q1,q2,x,y,dx,dy\n", b'{"format": [']),
    st.binary(max_size=300),
)
_names = itertools.count()


@contextmanager
def endless_pipe(start: bytes, pattern: bytes) -> Iterator[Path]:
    """A named pipe holding ``start`` then ``pattern`` for ever, to each reader that opens it."""
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / f"endless-{next(_names)}"
        os.mkfifo(path)
        stop = threading.Event()

        def feed() -> None:
            block = pattern * max(1, 4096 // len(pattern))
            while not stop.is_set():
                try:
                    with path.open("wb") as pipe:
                        pipe.write(start)
                        while not stop.is_set():
                            pipe.write(block)
                except OSError:  # the reader stopped reading: a broken pipe
                    continue

        thread = threading.Thread(target=feed, daemon=True)
        thread.start()
        try:
            yield path
        finally:
            stop.set()
            while thread.is_alive():  # a writer waiting in open is released by a reader, then sees stop
                os.close(os.open(path, os.O_RDONLY | os.O_NONBLOCK))
                thread.join(0.01)


@contextmanager
def small_bounds() -> Iterator[None]:
    with pytest.MonkeyPatch.context() as patch:
        for _, module in READERS:
            patch.setattr(module, BOUNDS[module], BOUND)
        yield


@FUZZ
@given(starts, st.binary(min_size=1, max_size=40))
def test_an_endless_input_is_refused_at_the_bound(start: bytes, pattern: bytes) -> None:
    # A pipe of its own for each reader: on a shared one, the next reader could open it while the writer that
    # the last reader left was still closing its end, and read to that close, an end, not an endless input.
    with small_bounds():
        for reader, _ in READERS:
            with endless_pipe(start, pattern) as path:
                result = outcome(reader, path)
            assert refused(result) and result.code == "FILE_FORMAT_ERROR", result
            assert "holds more than 4 KiB (4,096 bytes)" in result.error.message, result.error


@FUZZ
@given(starts, st.integers(1, 1 << 40))
def test_a_file_past_the_bound_is_refused_unread(start: bytes, extra: int) -> None:
    with small_bounds(), tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "huge"
        with path.open("wb") as file:
            file.write(start)
            file.truncate(max(len(start), BOUND + extra))  # sparse: up to a terabyte, nothing written
        for reader, _ in READERS:
            result = outcome(reader, path)
            assert refused(result) and result.code == "FILE_FORMAT_ERROR", result
            assert "holds more than 4 KiB" in result.error.message, result.error
