"""Files read with a size bound: endless input (a device, a pipe) and huge files are FILE_FORMAT_ERROR, not MemoryError."""

from __future__ import annotations

import os
import threading
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

import core.reference
import core.results_csv
import core.session
from app.headless.cli import main
from core import FileFormatError, Reference, read_csv
from core.session import load_session

SMALL = 64 << 10
#: Each reader, the module holding its bound, the bound's name and a word of its message.
READERS: list[tuple[Callable[[Path], object], object, str, str]] = [
    (Reference.from_csv, core.reference, "MAX_REFERENCE_CSV_BYTES", "reference CSV"),
    (read_csv, core.results_csv, "MAX_RESULTS_CSV_BYTES", "results CSV"),
    (load_session, core.session, "MAX_SESSION_BYTES", "session file"),
]


@pytest.fixture
def small_bounds(monkeypatch: pytest.MonkeyPatch) -> None:
    """Every reader bounded at 64 KiB, so an endless input is refused after 64 KiB, not 1 GiB."""
    for _, module, name, _ in READERS:
        monkeypatch.setattr(module, name, SMALL)


@pytest.fixture
def endless_text(tmp_path: Path) -> Iterator[Path]:
    """A named pipe that never ends: a valid reference's first lines, then sample lines for ever."""
    path = tmp_path / "endless.csv"
    os.mkfifo(path)
    stop = threading.Event()

    def feed() -> None:
        while not stop.is_set():
            try:
                with path.open("w") as pipe:
                    pipe.write("t,x,y\n")
                    while True:
                        pipe.write("0.5,0.5,0.1\n" * 1000)
            except (BrokenPipeError, OSError):
                continue

    thread = threading.Thread(target=feed, daemon=True)
    thread.start()
    yield path
    stop.set()
    while thread.is_alive():  # a writer waiting in open is released by a reader, then sees stop
        os.close(os.open(path, os.O_RDONLY | os.O_NONBLOCK))
        thread.join(0.01)


@pytest.mark.parametrize(("reader", "module", "name", "what"), READERS)
def test_dev_zero_and_urandom_are_refused_at_the_bound(small_bounds: None, reader, module, name, what) -> None:
    for device in ("/dev/zero", "/dev/urandom"):
        with pytest.raises(FileFormatError) as caught:
            reader(Path(device))  # was MemoryError
        assert f"holds more than 64 KiB (65,536 bytes), the most a {what} may hold" in caught.value.message


@pytest.mark.parametrize(("reader", "module", "name", "what"), READERS)
def test_an_endless_pipe_of_text_is_refused_at_the_bound(
    small_bounds: None, endless_text: Path, reader, module, name, what
) -> None:
    with pytest.raises(FileFormatError, match="holds more than 64 KiB"):
        reader(endless_text)


@pytest.mark.parametrize(("reader", "module", "name", "what"), READERS)
def test_a_file_over_the_bound_is_refused_before_it_is_read(tmp_path: Path, reader, module, name, what) -> None:
    path = tmp_path / "huge"
    with path.open("wb") as file:  # sparse: one byte over the real bound, nothing written but a header
        file.write(b"t,x,y\n")
        file.truncate(getattr(module, name) + 1)
    with pytest.raises(FileFormatError, match=f"the most a {what} may hold"):
        reader(path)
    from core.bounded import read_bounded

    exactly = tmp_path / "small"
    exactly.write_bytes(b"t" * 10)
    assert read_bounded(exactly, 10, what, "") == b"t" * 10  # the bound itself is allowed
    with pytest.raises(FileFormatError, match=r"holds more than 9 bytes"):
        read_bounded(exactly, 9, what, "")


def test_the_command_line_says_so_in_one_line_exit_3(
    small_bounds: None, tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    out = str(tmp_path / "out.csv")
    for arguments in (  # each was exit 4, INTERNAL_ERROR: MemoryError
        ["simulate", "--reference", "/dev/zero", "--out", out],
        ["sweep", "--reference", "/dev/urandom", "--gain", "1,2", "--out", out],
        ["replay", "/dev/zero", "--out", out],
    ):
        assert main(arguments) == 3, arguments
        err = capsys.readouterr().err
        assert err.startswith("twolink: FILE_FORMAT_ERROR: '/dev/"), err
        assert "holds more than 64 KiB" in err and err.count("\n") == 1 and "Traceback" not in err
    assert not Path(out).exists()


def test_the_real_bound_of_a_reference_is_one_gib() -> None:
    with pytest.raises(FileFormatError, match=r"'/dev/zero' holds more than 1 GiB \(1,073,741,824 bytes\)"):
        Reference.from_csv("/dev/zero")
