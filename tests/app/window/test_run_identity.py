"""Every run is drawn, exported and reopened with its own arm and its own number; the table shows the model's selection."""

from __future__ import annotations

import json
import math

from PySide6.QtCore import QSettings
from PySide6.QtWidgets import QFileDialog

import pytest

from core import read_numbered_csv
from tests.app.helpers import DrivenClock, choose, press, release, save_to


def run_at_once(window) -> None:
    choose(window.controls.plot_mode_combo, "NO_PLOT")
    window.commands.run.trigger()
    while window.runner.is_running:
        window.runner.tick()


def table_numbers(window) -> list[str]:
    model = window.runs_table.table_model
    return [model.data(model.index(row, 0)) for row in range(model.rowCount())]


def selected_rows(window) -> list[int]:
    return sorted(index.row() for index in window.runs_table.selectionModel().selectedRows())


def test_an_old_run_is_drawn_with_the_arm_it_ran_with(make_window):
    """Not the panel's arm, which draws only the ring: where the next stroke may go."""
    window = make_window(DrivenClock())
    run_at_once(window)  # Example 1: l1 = 1, l2 = 0.8
    result = window.runs_table.table_model.run(0).result
    window.controls.l1_spin.setValue(1.5)
    window.runs_table.clearSelection()
    window.runs_table.selectRow(0)
    assert window.model.selection.numbers == (1,)
    x, y = window.canvas.links.getData()
    # The tip of the drawn links is where the run's own trace ends (with l1 = 1.5 it would be near (0.15, 0.97)).
    assert (x[-1], y[-1]) == pytest.approx((result.x[-1], result.y[-1]), abs=1e-12)
    # The elbow is at l1 = 1 m of the run, not the 1.5 m of the panel.
    q1, q2 = float(result.q1[-1]), float(result.q2[-1])
    assert (x[1], y[1]) == pytest.approx((math.cos(q1), math.sin(q1)), abs=1e-12)
    # The ring is the panel's arm: where the next stroke may go.
    assert window.canvas.arm.l1 == 1.5
    assert window.readouts.values["conditioning"] == pytest.approx(abs(math.sin(q2)))


def test_exporting_run_3_alone_writes_run_3_as_the_table_says(make_window, tmp_path, monkeypatch):
    window = make_window(DrivenClock())
    for _ in range(3):
        run_at_once(window)
    window.runs_table.selectRow(2)
    assert table_numbers(window)[2] == "3"
    save_to(monkeypatch, tmp_path / "three.csv")
    assert window.files.export_results()
    assert [number for number, _ in read_numbered_csv(tmp_path / "three.csv")] == [3]
    lines = (tmp_path / "three.csv").read_text(encoding="utf-8").splitlines()
    assert all(line.startswith("3,") for line in lines[1:]) and len(lines) == 1 + 1101
    # Two runs selected: each under its own number, in table order.
    window.runs_table.selectRow(1)
    window.runs_table.selectionModel().select(
        window.runs_table.table_model.index(2, 0),
        window.runs_table.selectionModel().SelectionFlag.Select | window.runs_table.selectionModel().SelectionFlag.Rows,
    )
    assert window.model.selection.numbers == (2, 3)
    assert window.files.export_results()
    assert [number for number, _ in read_numbered_csv(tmp_path / "three.csv")] == [2, 3]


def test_a_session_keeps_the_run_numbers_and_numbering_goes_on(make_window, tmp_path, monkeypatch):
    window = make_window(DrivenClock())
    for _ in range(3):
        run_at_once(window)
    window.runs_table.selectRow(0)
    window.commands.delete_runs.trigger()
    assert table_numbers(window) == ["2", "3"]
    save_to(monkeypatch, tmp_path / "numbered.json")
    assert window.files.save_session()
    document = json.loads((tmp_path / "numbered.json").read_text(encoding="utf-8"))
    assert [run["number"] for run in document["runs"]] == [2, 3]

    fresh = make_window(DrivenClock(), QSettings(str(tmp_path / "fresh.ini"), QSettings.Format.IniFormat))
    monkeypatch.setattr(
        QFileDialog, "getOpenFileName", staticmethod(lambda *args, **kwargs: (str(tmp_path / "numbered.json"), ""))
    )
    assert fresh.files.open_session()
    assert table_numbers(fresh) == ["2", "3"]
    assert fresh.model.selection.numbers == (3,)
    run_at_once(fresh)
    assert table_numbers(fresh) == ["2", "3", "4"]
    fresh.runs_table.clearSelection()
    save_to(monkeypatch, tmp_path / "all.csv")
    assert fresh.files.export_results()
    assert [number for number, _ in read_numbered_csv(tmp_path / "all.csv")] == [2, 3, 4]


def watch_deselections(window) -> list[list[int]]:
    """The rows each selectionChanged of the table deselected, as the view hears of them (to repaint them)."""
    told: list[list[int]] = []
    window.runs_table.selectionModel().selectionChanged.connect(
        lambda selected, deselected: told.append(sorted({index.row() for index in deselected.indexes()}))
    )
    return told


def test_clear_deselects_the_rows_and_the_view_hears_of_it(make_window, tmp_path, monkeypatch):
    window = make_window(DrivenClock())
    run_at_once(window)
    assert selected_rows(window) == [0]
    told = watch_deselections(window)
    window.commands.clear.trigger()
    assert selected_rows(window) == [] and window.model.selection.numbers == ()
    assert told and 0 in told[-1]  # not done behind the view's back: it repaints the row as not selected
    # Nothing selected: Ctrl+E writes every run.
    run_at_once(window)
    window.commands.clear.trigger()
    save_to(monkeypatch, tmp_path / "all.csv")
    assert window.files.export_results()
    assert [number for number, _ in read_numbered_csv(tmp_path / "all.csv")] == [1, 2]


def test_run_deselects_the_rows_shown_and_the_view_hears_of_it(make_window):
    window = make_window(DrivenClock())
    run_at_once(window)
    told = watch_deselections(window)
    window.commands.run.trigger()
    assert selected_rows(window) == [] and told and 0 in told[0]
    while window.runner.is_running:
        window.runner.tick()
    assert selected_rows(window) == [1]


def test_a_live_press_deselects_rows_and_the_view_hears_of_it(make_window):
    clock = DrivenClock()
    window = make_window(clock)
    run_at_once(window)
    choose(window.controls.mode_combo, "ONLINE")
    told = watch_deselections(window)
    press(window.canvas, 1.0, 0.3)
    assert window.runner.is_running
    assert selected_rows(window) == [] and told and 0 in told[0]
    clock.advance(0.1)
    release(window.canvas, 1.0, 0.3)
    while window.runner.is_running:
        clock.advance(0.02)
        window.runner.tick()
