"""The Study dialog while a study runs and after, with real events: points as each slice comes (never the previous
study's), Cancel answered at once, saying "Cancelling…", a log axis over decades only, the window's studies listed to choose from, and
the fields kept as they were last run (between launches too) or as the chosen study ran."""

from __future__ import annotations

import gc
import math

from PySide6.QtCore import Qt

from tests.app.helpers import SteppingClock
from tests.app.study.helpers import (
    PaintedTexts,
    open_study_dialog,
    pick,
    plotted_points,
    reopened,
    run_typed_study,
    type_into,
)


def fields_of(dialog) -> tuple[str, str, str, str]:
    return dialog.parameter, dialog.from_edit.text(), dialog.to_edit.text(), dialog.count_edit.text()


def test_points_appear_as_computed_never_the_last_studys(make_window, qtbot):
    window = make_window(SteppingClock(0.05))
    run_typed_study(window, qtbot, "l2", "0.5", "0.9", "3")
    dialog = window.studies.dialog
    earlier = window.files.shelf.latest
    assert len(plotted_points(dialog.plot)) == 3
    pick(qtbot, dialog.parameter_combo, "gain")
    type_into(qtbot, dialog.count_edit, "2000")
    qtbot.mouseClick(dialog.run_button, Qt.MouseButton.LeftButton)
    work = window.studies.work
    assert work is not None and not work.done
    # The first slice ran before the click returned: its points are drawn, the earlier study's are gone.
    assert dialog.plot.record.study is work.run.study and dialog.plot.record.study is not earlier.study
    drawn = [len(plotted_points(dialog.plot))]
    assert 0 < drawn[0] == len(work.summaries) < 2000
    assert not dialog.study_combo.isEnabled() and not dialog.run_button.isEnabled()
    for _ in range(3):
        work.step()
        drawn.append(len(plotted_points(dialog.plot)))
        assert drawn[-1] == len(work.summaries)
    assert drawn == sorted(drawn) and drawn[-1] > drawn[0]
    qtbot.mouseClick(dialog.cancel_button, Qt.MouseButton.LeftButton)
    qtbot.waitUntil(lambda: window.studies.work is None, timeout=5_000)
    assert len(plotted_points(dialog.plot)) == len(window.files.shelf.latest.summaries) == drawn[-1]


def test_cancel_says_so_and_keeps_the_runs_done(make_window, qtbot):
    window = make_window(SteppingClock(0.05))
    dialog = open_study_dialog(window, qtbot)
    type_into(qtbot, dialog.count_edit, "3000")
    qtbot.mouseClick(dialog.run_button, Qt.MouseButton.LeftButton)
    work = window.studies.work
    done = len(work.summaries)
    painted = PaintedTexts(dialog.note)
    qtbot.mouseClick(dialog.cancel_button, Qt.MouseButton.LeftButton)
    assert painted.texts[0] == "Cancelling… (the runs done are kept)"  # painted while the study stops
    assert window.studies.work is None and work.done and len(work.summaries) == done
    assert "(cancelled)" in dialog.note.text() and dialog.run_button.isEnabled()
    assert window.files.shelf.latest.summaries == tuple(work.summaries)


def test_the_value_axis_is_log_only_over_a_decade(make_window, qtbot):
    window = make_window()
    dialog = open_study_dialog(window, qtbot)
    type_into(qtbot, dialog.list_edit, "2, 5, 20")
    qtbot.mouseClick(dialog.run_button, Qt.MouseButton.LeftButton)
    qtbot.waitUntil(lambda: window.studies.work is None, timeout=20_000)
    assert not dialog.plot.getAxis("bottom").logMode
    assert sorted(x for x, _, _ in plotted_points(dialog.plot).values()) == [2.0, 5.0, 20.0]
    type_into(qtbot, dialog.list_edit, "2, 5, 21")
    qtbot.mouseClick(dialog.run_button, Qt.MouseButton.LeftButton)
    qtbot.waitUntil(lambda: window.studies.work is None, timeout=20_000)
    assert dialog.plot.getAxis("bottom").logMode
    assert max(x for x, _, _ in plotted_points(dialog.plot).values()) == math.log10(21.0)


def test_the_windows_studies_are_listed_to_choose_from(make_window, qtbot, monkeypatch, tmp_path):
    window = make_window()
    run_typed_study(window, qtbot, "gain", "2", "9", "7")
    run_typed_study(window, qtbot, "vmax", "0.5", "3", "4")
    dialog = window.studies.dialog
    combo = dialog.study_combo
    assert [combo.itemText(k) for k in range(combo.count())] == [
        "1: 7 runs of gain from 2 to 9",
        "2: 4 runs of vmax from 0.5 to 3",
    ]
    assert combo.currentIndex() == 1 and len(plotted_points(dialog.plot)) == 4
    # The first chosen with the keyboard: its plot, and its values in the fields.
    combo.setFocus()
    qtbot.keyClick(combo, Qt.Key.Key_Up)
    assert window.files.shelf.shown == 0 and dialog.plot.record is window.files.shelf.studies[0]
    assert len(plotted_points(dialog.plot)) == 7 and fields_of(dialog) == ("gain", "2", "9", "7")
    # A clicked point opens a run of the study shown.
    pixel = dialog.plot.point_pixel(6)
    qtbot.mouseClick(dialog.plot.viewport(), Qt.MouseButton.LeftButton, pos=pixel)
    assert window.model.runs[len(window.model.runs) - 1].record.parameters.gain == 9.0

    fresh = reopened(window, make_window, qtbot, monkeypatch, tmp_path / "two.json")
    again = open_study_dialog(fresh, qtbot)
    assert again.study_combo.count() == 2 and again.study_combo.currentIndex() == 1
    assert fields_of(again) == ("vmax", "0.5", "3", "4")  # the shown study's own values, not the defaults
    again.study_combo.setFocus()
    qtbot.keyClick(again.study_combo, Qt.Key.Key_Up)
    assert fields_of(again) == ("gain", "2", "9", "7") and len(plotted_points(again.plot)) == 7


def test_the_fields_keep_the_values_last_run_between_launches(make_window, qtbot, settings):
    window = make_window()
    dialog = open_study_dialog(window, qtbot)
    pick(qtbot, dialog.metric_combo, "rms_error")
    type_into(qtbot, dialog.tolerance_edit, "0.0005")
    run_typed_study(window, qtbot, "l1", "0.8", "1.2", "5")
    type_into(qtbot, dialog.count_edit, "99")  # typed, not run: not kept
    later = make_window(window_settings=settings)
    again = open_study_dialog(later, qtbot)
    assert fields_of(again) == ("l1", "0.8", "1.2", "5")
    assert again.chosen_metric == "rms_error" and again.tolerance_edit.text() == "0.0005"
    assert again.study_combo.count() == 0 and again.plot.record is None


def test_on_the_real_clock_a_study_runs_on_a_thread(make_window, qtbot):
    window = make_window()  # the real clock: runs are computed on worker threads
    dialog = open_study_dialog(window, qtbot)
    type_into(qtbot, dialog.count_edit, "10000")
    qtbot.mouseClick(dialog.run_button, Qt.MouseButton.LeftButton)
    work = window.studies.work
    assert work.ahead is not None and not gc.isenabled()  # no collection on the worker thread while it runs
    qtbot.waitUntil(lambda: len(plotted_points(dialog.plot)) > 0, timeout=10_000)
    painted = PaintedTexts(dialog.note)
    qtbot.mouseClick(dialog.cancel_button, Qt.MouseButton.LeftButton)
    assert painted.texts[0].startswith("Cancelling…") and window.studies.work is None  # answered at once
    assert work.ahead._thread.is_alive() or gc.isenabled()  # the thread may still be in its step
    kept = window.files.shelf.latest
    assert kept is not None and 0 < len(kept.summaries) < 10_000 and "(cancelled)" in dialog.note.text()
    assert len(plotted_points(dialog.plot)) == len(kept.summaries)
    # The thread finishes the step it was in (its runs dropped), then collection runs again.
    qtbot.waitUntil(lambda: gc.isenabled(), timeout=10_000)
    assert not work.ahead._thread.is_alive() and window.files.shelf.latest.summaries == kept.summaries
