"""Long work: a run computed at once and a long CSV export show progress, can be cancelled, and keep the window's data right."""

from __future__ import annotations

import os

from PySide6.QtWidgets import QFileDialog, QProgressBar

import numpy as np
import pytest

from app.files.quit_prompt import QuitChoice
from core import RunResult, read_csv, write_csv
from tests.app.helpers import SteppingClock, choose


def test_a_long_run_shows_progress_and_cancel_keeps_the_samples(make_window, qtbot):
    """A run computed at once: Cancel ends it and keeps what was computed as the run."""
    window = make_window(SteppingClock(0.005))
    controls = window.controls
    choose(controls.plot_mode_combo, "NO_PLOT")
    choose(controls.solver_combo, "euler")
    controls.tmin_spin.setValue(0.0)
    controls.tmax_spin.setValue(300.0)  # 300,001 samples
    bar = window.findChild(QProgressBar, "progressBar")
    assert bar is not None and not bar.isVisible()
    window.commands.run.trigger()
    assert window.runner.is_running
    for _ in range(200):
        window.runner.tick()
        if bar.isVisible():
            break
    assert bar.isVisible() and 0 < bar.value() < bar.maximum()
    assert "Computing" in bar.format()
    assert window.long_work.indicator.cancel_button.isVisible()
    computed = len(window.runner.job.simulator)
    window.long_work.indicator.cancel_button.click()
    assert not window.runner.is_running and not window.runner.timer.isActive()
    assert not bar.isVisible()
    result = window.runs_table.table_model.run(0).result
    assert result.status == "stopped"
    assert len(result) == computed and 0 < computed < 300_001
    assert "stopped" in window.statusBar().currentMessage()


def test_a_short_run_shows_no_progress(make_window):
    window = make_window(SteppingClock(1e-6))
    choose(window.controls.plot_mode_combo, "NO_PLOT")
    window.commands.run.trigger()
    while window.runner.is_running:
        window.runner.tick()
    assert not window.long_work.indicator.isVisible()
    assert window.runs_table.table_model.run(0).result.ok


def big_run(n: int) -> RunResult:
    t = np.arange(n) * 0.001
    return RunResult(t, np.sin(t), np.cos(t), t, -t, t * 1e-9, t * 2e-9, mode="OFFLINE_GIVEN", l1=1.0, l2=0.8)


@pytest.fixture
def export_window(make_window, tmp_path, monkeypatch):
    window = make_window(SteppingClock(0.1))
    window.model.runs.add(big_run(150_000))
    window.model.runs.add(big_run(30))
    path = tmp_path / "runs.csv"
    path.write_text("an older export\n", encoding="utf-8")
    monkeypatch.setattr(QFileDialog, "getSaveFileName", staticmethod(lambda *args, **kwargs: (str(path), "")))
    return window, path


def temporary_files(folder) -> list[str]:
    return [name for name in os.listdir(folder) if name.endswith(".tmp")]


def test_a_long_export_shows_progress_and_writes_the_same_file(export_window, tmp_path):
    """It goes on from the event loop, and the file is the one write_csv writes, with no temporary left."""
    window, path = export_window
    assert window.files.export_results()
    work = window.long_work
    assert work.exporting  # not done in the first slice: the rest comes from the event loop
    assert path.read_text(encoding="utf-8") == "an older export\n"
    steps = 0
    while work.exporting and steps < 100:
        work.export.step()
        steps += 1
        if work.exporting:
            assert work.indicator.bar.isVisible() and "Exporting" in work.indicator.bar.format()
    assert not work.exporting and not work.indicator.isVisible()
    expected = write_csv(tmp_path / "expected.csv", [run.result for run in window.model.runs])
    assert path.read_bytes() == expected.read_bytes()
    assert window.model.runs.unexported_count() == 0
    assert "Exported 2 runs" in window.statusBar().currentMessage()
    assert temporary_files(tmp_path) == []


def test_cancelling_an_export_leaves_the_earlier_file(export_window, tmp_path):
    window, path = export_window
    assert window.files.export_results()
    work = window.long_work
    work.export.step()
    assert work.exporting and work.indicator.isVisible()
    work.indicator.cancel_button.click()
    assert not work.exporting and not work.indicator.isVisible()
    assert path.read_text(encoding="utf-8") == "an older export\n"
    assert temporary_files(tmp_path) == []
    assert window.model.runs.unexported_count() == 2
    assert "Export cancelled" in window.statusBar().currentMessage()


def test_quitting_with_save_mid_export_closes_once_it_is_written(export_window, quit_questions, monkeypatch):
    window, path = export_window
    quit_questions.answer = QuitChoice.EXPORT_CSV
    assert not window.close()  # the export goes on; the window stays until it is written
    assert window.isVisible() and window.long_work.exporting
    while window.long_work.exporting:
        window.long_work.export.step()
    assert not window.isVisible()
    assert len(read_csv(path)) == 2


def test_a_second_export_waits_for_the_first(export_window, tmp_path):
    """One export at a time: the progress bar and its Cancel belong to a single export."""
    window, path = export_window
    assert window.files.export_results()
    first = window.long_work.export
    assert window.long_work.exporting
    assert not window.files.export_results()
    assert "An export is going on" in window.statusBar().currentMessage()
    assert window.long_work.export is first
    window.long_work.indicator.cancel_button.click()
    assert path.read_text(encoding="utf-8") == "an older export\n"
