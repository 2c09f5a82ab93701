"""Loading references, exporting results (and failing to), quitting with unexported runs, unexpected errors."""

from __future__ import annotations

import math
import sys

from PySide6.QtWidgets import QFileDialog

import numpy as np
import pytest

import core
from app.files.quit_prompt import QuitChoice
from app.window import gui
from tests.app.helpers import choose, save_to


def run_once(window, qtbot, preset: str = "example1") -> None:
    choose(window.controls.preset_combo, preset)
    choose(window.controls.speed_combo, math.inf)
    with qtbot.waitSignal(window.runner.run_ended, timeout=10_000):
        window.commands.run.trigger()


def test_a_failed_export_is_shown_and_leaves_the_earlier_file(window, qtbot, tmp_path, monkeypatch, request):
    run_once(window, qtbot)
    target = tmp_path / "results.csv"
    target.write_text("earlier results\n")
    request.getfixturevalue("full_disk")
    save_to(monkeypatch, target)
    with qtbot.waitSignal(window.messages.error_reported) as reported:
        assert window.files.export_results() is False
    assert reported.args[0] == "FILE_ERROR"
    assert "No space left" in reported.args[1]
    assert target.read_text() == "earlier results\n"
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".results")] == []  # no temporary left
    assert window.model.runs.unexported_count() == 1
    # A folder that does not exist.
    save_to(monkeypatch, tmp_path / "missing" / "results.csv")
    with qtbot.waitSignal(window.messages.error_reported) as reported:
        window.commands.export_csv.trigger()
    assert reported.args[0] == "FILE_ERROR"


def test_export_writes_the_selected_runs_only(window, qtbot, tmp_path, monkeypatch):
    run_once(window, qtbot, "example1")
    run_once(window, qtbot, "line")
    window.runs_table.selectRow(1)
    target = tmp_path / "second.csv"
    save_to(monkeypatch, target)
    assert window.files.export_results()
    runs = core.read_csv(target)
    assert len(runs) == 1
    np.testing.assert_array_equal(runs[0].x, window.runs_table.table_model.run(1).result.x)
    assert window.model.runs.unexported_count() == 1


def test_a_reference_csv_is_loaded_and_simulated(window, qtbot, tmp_path, monkeypatch):
    path = tmp_path / "reference.csv"
    t = np.arange(0, 501) * 0.002
    path.write_text("t,x,y\n" + "".join(f"{a!r},{1.0 + 0.2 * a!r},{0.3 * a!r}\n" for a in t.tolist()))
    monkeypatch.setattr(QFileDialog, "getOpenFileName", staticmethod(lambda *args, **kwargs: (str(path), "")))
    choose(window.controls.mode_combo, "OFFLINE_MANUAL")
    window.commands.open_reference.trigger()
    assert window.model.parameters.mode == "OFFLINE_GIVEN"
    assert window.controls.preset_key == "file"
    assert not window.controls.x_edit.isEnabled()
    assert window.controls.h_spin.value() == pytest.approx(0.002)
    choose(window.controls.speed_combo, math.inf)
    with qtbot.waitSignal(window.runner.run_ended, timeout=10_000):
        window.commands.run.trigger()
    result = window.runs_table.table_model.run(0).result
    assert len(result) == 501 and result.ok
    np.testing.assert_allclose(result.x - result.dx, 1.0 + 0.2 * t, atol=1e-15)
    # Picking a preset goes back to formulas.
    choose(window.controls.preset_combo, "example1")
    assert window.controls.x_edit.isEnabled()


def test_a_malformed_reference_csv_is_a_format_error_at_its_line(window, qtbot, tmp_path, monkeypatch):
    path = tmp_path / "bad.csv"
    path.write_text("t,x,y\n0,1,0\n0.1,one,0\n")
    monkeypatch.setattr(QFileDialog, "getOpenFileName", staticmethod(lambda *args, **kwargs: (str(path), "")))
    with qtbot.waitSignal(window.messages.error_reported) as reported:
        window.commands.open_reference.trigger()
    assert reported.args[0] == "FILE_FORMAT_ERROR"
    assert "line 3" in reported.args[1]
    assert window.controls.preset_key != "file"


def test_quitting_with_unexported_runs_asks_first(window, qtbot, quit_questions, monkeypatch, tmp_path):
    run_once(window, qtbot)
    quit_questions.answer = QuitChoice.CANCEL
    window.commands.quit.trigger()
    assert window.isVisible()
    assert "Run 1 was never saved or exported" in quit_questions[-1]
    # Export CSV…: export, then quit.
    target = tmp_path / "on-quit.csv"
    save_to(monkeypatch, target)
    quit_questions.answer = QuitChoice.EXPORT_CSV
    window.commands.quit.trigger()
    assert not window.isVisible()
    assert len(core.read_csv(target)[0]) == 1101


def test_quitting_with_every_run_exported_does_not_ask(window, qtbot, quit_questions, tmp_path, monkeypatch):
    run_once(window, qtbot)
    save_to(monkeypatch, tmp_path / "all.csv")
    window.commands.export_csv.trigger()
    window.close()
    assert quit_questions == []


def test_quitting_during_a_run_keeps_it_and_asks(window, qtbot, quit_questions):
    choose(window.controls.preset_combo, "benchmark")
    choose(window.controls.speed_combo, 0.25)
    window.commands.run.trigger()
    assert window.runner.is_running
    window.close()
    assert not window.runner.timer.isActive()
    assert window.runs_table.table_model.run(0).result.status == "stopped"
    assert quit_questions


def test_an_unexpected_exception_is_a_message_not_a_traceback(qtbot, settings, monkeypatch, quit_questions):
    monkeypatch.setattr(sys, "excepthook", sys.excepthook)
    window = gui.create_main_window(settings=settings)
    qtbot.addWidget(window)
    with qtbot.waitSignal(window.messages.error_reported) as reported:
        try:
            raise RuntimeError("a bug")
        except RuntimeError:
            sys.excepthook(*sys.exc_info())
    assert reported.args[0] == "INTERNAL_ERROR"
    assert "a bug" in reported.args[1]
    assert window.banner.isVisibleTo(window)
