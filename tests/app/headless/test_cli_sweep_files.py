"""`twolink sweep` commits its two files together: both new, or both as they were; targets checked before any run."""

from __future__ import annotations

import errno
import os
from collections.abc import Callable
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

import app.headless.sweep
from app.headless.cli import main
from core.atomic import AtomicTextFile, commit_together
from tests.fuzz.strategies import fuzz_settings

SWEEP = ["sweep", "--x", "0.6*cos(t)", "--y", "0.6*sin(t)", "--tmax", "0.05", "--gain", "1:10:3"]


def folder_files(folder: Path) -> dict[str, bytes]:
    return {path.name: path.read_bytes() for path in folder.iterdir() if path.is_file()}


def no_run(*_args: object) -> None:
    raise AssertionError("a run started before the targets were checked")


def test_runs_naming_a_folder_is_refused_before_any_run(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """FILE_ERROR saying it is a folder; the file --out names is untouched and no temporary is left."""
    (tmp_path / "summary.csv").write_text("the old summary\n")
    (tmp_path / "runs").mkdir()
    monkeypatch.setattr(app.headless.sweep, "simulate_batch", no_run)
    code = main([*SWEEP, "--out", str(tmp_path / "summary.csv"), "--runs", str(tmp_path / "runs")])
    assert code == 3
    error = capsys.readouterr().err
    assert error.startswith("twolink: FILE_ERROR:") and "is a folder" in error, error
    assert folder_files(tmp_path) == {"summary.csv": b"the old summary\n"}  # and no temporary file


def test_out_naming_a_folder_is_refused_before_any_run(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "runs.csv").write_text("the old runs\n")
    monkeypatch.setattr(app.headless.sweep, "simulate_batch", no_run)
    assert main([*SWEEP, "--out", str(tmp_path), "--runs", str(tmp_path / "runs.csv")]) == 3
    assert "is a folder" in capsys.readouterr().err
    assert folder_files(tmp_path) == {"runs.csv": b"the old runs\n"}


def test_out_and_runs_naming_one_file_is_a_usage_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "both.csv").write_text("old\n")
    assert (
        main([*SWEEP, "--out", str(tmp_path / "both.csv"), "--runs", str(tmp_path / ".." / tmp_path.name / "both.csv")])
        == 2
    )
    assert "name the same file" in capsys.readouterr().err
    assert (tmp_path / "both.csv").read_text() == "old\n"


def failing_at(monkeypatch: pytest.MonkeyPatch, name: str, call: int) -> None:
    """``os.<name>`` fails (as a full disk or a lost permission would) at its ``call``-th call from here on."""
    real: Callable[..., object] = getattr(os, name)
    calls = iter(range(1, 1_000))

    def failing(*args: object) -> object:
        if next(calls) == call:
            raise OSError(errno.EIO, os.strerror(errno.EIO))
        return real(*args)

    monkeypatch.setattr(os, name, failing)


def test_a_failed_second_rename_puts_the_first_file_back(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    old = {"summary.csv": b"the old summary\n", "runs.csv": b"the old runs\n"}
    for name, data in old.items():
        (tmp_path / name).write_bytes(data)
    failing_at(monkeypatch, "replace", 2)  # the summary is in place, the runs' rename fails
    assert main([*SWEEP, "--out", str(tmp_path / "summary.csv"), "--runs", str(tmp_path / "runs.csv")]) == 3
    assert "Nothing was overwritten" in capsys.readouterr().err
    assert folder_files(tmp_path) == old


@fuzz_settings(30)
@given(
    failure=st.one_of(
        st.none(),
        st.tuples(st.sampled_from(["replace", "fsync", "link"]), st.integers(1, 3)),
    ),
    existing=st.sets(st.sampled_from(["summary.csv", "runs.csv"])),
)
def test_a_sweep_writes_both_files_or_neither(
    tmp_path_factory: pytest.TempPathFactory, failure: tuple[str, int] | None, existing: set[str]
) -> None:
    folder = tmp_path_factory.mktemp("sweep")
    for name in existing:
        (folder / name).write_text(f"the old {name}\n")
    before = folder_files(folder)
    with pytest.MonkeyPatch.context() as patch:
        if failure is not None:
            failing_at(patch, *failure)
        code = main([*SWEEP, "--out", str(folder / "summary.csv"), "--runs", str(folder / "runs.csv")])
    after = folder_files(folder)
    if code == 0:
        assert sorted(after) == ["runs.csv", "summary.csv"]
        assert all(after[name] != before.get(name) for name in after)
    else:
        assert code == 3 and after == before


def test_commit_together_puts_back_every_target_when_one_fails(tmp_path: Path) -> None:
    (tmp_path / "a").write_text("old a\n")
    files = [AtomicTextFile(tmp_path / name) for name in ("a", "b", "c")]
    for file in files:
        file.write("new\n")
    (tmp_path / "c").mkdir()  # made after the check: the third rename fails
    with pytest.raises(Exception, match="FILE_ERROR"):
        commit_together(files)
    assert folder_files(tmp_path) == {"a": b"old a\n"}
