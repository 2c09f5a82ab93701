"""Ctrl-C in the command line: exit 130, one line on stderr, no traceback, every earlier file as it was."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given
from hypothesis import strategies as st

import app.headless.sweep
from app.headless.cli import main
from app.headless.interrupt import EXIT_INTERRUPTED, interrupted_line
from core.kernel_path import KERNEL_VARIABLE
from tests.common import ROOT
from tests.fuzz.strategies import fuzz_settings

CIRCLE = ["--x", "0.7*cos(t)", "--y", "0.7*sin(t)+0.01"]
OLD = {"summary.csv": b"the old summary\n", "runs.csv": b"the old runs\n"}


def folder_files(folder: Path) -> dict[str, bytes]:
    return {path.name: path.read_bytes() for path in folder.iterdir() if path.is_file()}


def with_old_files(folder: Path) -> None:
    for name, data in OLD.items():
        (folder / name).write_bytes(data)


def started(command: list[str], folder: Path) -> subprocess.Popen[str]:
    # SIGINT as a terminal's Ctrl-C delivers it: a test run in the background inherits it ignored.
    return subprocess.Popen(
        [sys.executable, "-m", "app", *command],
        cwd=folder,
        # The Python loops: the work must last seconds for Ctrl-C to come in the middle of it.
        env={**os.environ, "PYTHONPATH": str(ROOT), KERNEL_VARIABLE: "python"},
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )


def wait_for(ready: Callable[[], bool], process: subprocess.Popen[str]) -> None:
    deadline = time.monotonic() + 60
    while not ready():
        assert process.poll() is None, process.communicate()
        assert time.monotonic() < deadline, "the command never got to work"
        time.sleep(0.05)


def interrupted(process: subprocess.Popen[str]) -> str:
    """Ctrl-C: the process exits 130 with one line on stderr (returned), no traceback."""
    process.send_signal(signal.SIGINT)
    _out, error = process.communicate(timeout=60)
    assert process.returncode == EXIT_INTERRUPTED, error
    assert "Traceback" not in error and len(error.splitlines()) == 1, error
    return error


def test_ctrl_c_in_a_sweep_exits_130_and_keeps_the_earlier_files(tmp_path: Path) -> None:
    with_old_files(tmp_path)
    # 30 runs of 60,001 samples stepped together: seconds of work, in an 86 MB table.
    command = ["sweep", *CIRCLE, "--tmax", "60", "--gain", "1:100:30", "--out", "summary.csv", "--runs", "runs.csv"]
    process = started(command, tmp_path)
    # At work once the runs' temporary file is open (the targets checked, the runs under way).
    wait_for(lambda: any(tmp_path.glob(".runs.csv.*.tmp")), process)
    time.sleep(0.3)
    assert interrupted(process) == f"{interrupted_line()}\n"
    assert folder_files(tmp_path) == OLD  # and no temporary file left


def test_ctrl_c_in_simulate_exits_130_and_keeps_the_earlier_file(tmp_path: Path) -> None:
    with_old_files(tmp_path)
    # 3,000,001 samples with RK4, step by step in Python: seconds of work.
    process = started(["simulate", *CIRCLE, "--tmax", "3000", "--out", "summary.csv"], tmp_path)
    maps = Path(f"/proc/{process.pid}/maps")
    wait_for(lambda: "_multiarray_umath" in maps.read_text(), process)  # numpy loaded: the run comes next
    time.sleep(0.5)
    assert "nothing was written" in interrupted(process)
    assert folder_files(tmp_path) == OLD


def test_the_line_names_what_was_written_before_ctrl_c() -> None:
    assert (
        interrupted_line([Path("a.csv"), Path("b.csv")])
        == "twolink: interrupted; kept 'a.csv' and 'b.csv', written before."
    )


def raising_at(patch: pytest.MonkeyPatch, owner: object, name: str, call: int) -> None:
    """``owner.<name>`` raises KeyboardInterrupt, as Ctrl-C would, at its ``call``-th call."""
    real: Callable[..., object] = getattr(owner, name)
    calls = iter(range(1, 10_000))

    def interrupting(*args: object, **kwargs: object) -> object:
        if next(calls) == call:
            raise KeyboardInterrupt
        return real(*args, **kwargs)

    patch.setattr(owner, name, interrupting)


# capsys is read (and so emptied) by every example.
@fuzz_settings(30, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    where=st.sampled_from(
        [
            (app.headless.sweep, "simulate_batch"),
            (app.headless.sweep, "summarize"),
            (app.headless.sweep.CsvWriter, "write_rows"),
            (os, "fsync"),
            (os, "link"),
            (os, "replace"),
        ]
    ),
    call=st.integers(1, 4),
    existing=st.booleans(),
)
def test_ctrl_c_anywhere_in_a_sweep_leaves_every_file_as_it_was(
    tmp_path_factory: pytest.TempPathFactory,
    capsys: pytest.CaptureFixture[str],
    where: tuple[object, str],
    call: int,
    existing: bool,
) -> None:
    folder = tmp_path_factory.mktemp("sweep")
    if existing:
        with_old_files(folder)
    before = folder_files(folder)
    command = ["sweep", *CIRCLE, "--tmax", "0.05", "--gain", "1:10:4", "--out", str(folder / "summary.csv")]
    with pytest.MonkeyPatch.context() as patch:
        raising_at(patch, *where, call)
        patch.setattr(app.headless.sweep, "SLICE_BYTES", 48 * 51 * 2)  # two runs a slice: two batches
        try:
            code = main([*command, "--runs", str(folder / "runs.csv")])
        except KeyboardInterrupt:
            pytest.fail("Ctrl-C escaped the command line: a traceback")
    error = capsys.readouterr().err
    if code == 0:  # the call was never reached that often (os.link: no earlier file to keep)
        assert sorted(folder_files(folder)) == ["runs.csv", "summary.csv"]
        return
    assert code == EXIT_INTERRUPTED and error == f"{interrupted_line()}\n", error
    assert folder_files(folder) == before


def test_ctrl_c_while_numpy_loads_is_answered_too(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import builtins

    import app.__main__

    real_import = builtins.__import__

    def interrupted_import(name: str, *args: object, **kwargs: object) -> object:
        if name == "app.headless.cli":
            raise KeyboardInterrupt
        return real_import(name, *args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(builtins, "__import__", interrupted_import)
    assert app.__main__.main(["sweep", "--help"]) == EXIT_INTERRUPTED
    assert capsys.readouterr().err == f"{interrupted_line()}\n"
