"""Sessions in the window: save, open in a fresh window, identical runs; bad files change nothing; atomic saves."""

from __future__ import annotations

import json
import math

from PySide6.QtWidgets import QMessageBox

import numpy as np
import pytest

import core
import core.session
from app.model import session_mapping
from tests.app.helpers import (
    DrivenClock,
    assert_same_runs,
    choose,
    drag_to,
    menu_bar_menus,
    open_from,
    other_settings,
    press,
    release,
    run_to_end,
    runs_of,
    save_to,
)

FRAME = 1 / 60


def given_run(window) -> None:
    choose(window.controls.mode_combo, "OFFLINE_GIVEN")
    choose(window.controls.preset_combo, "example1")
    choose(window.controls.speed_combo, math.inf)
    run_to_end(window)


def stopped_given_run(window, clock) -> None:
    """The benchmark played at 1x and stopped after 30 frames: the replay must stop at the same sample."""
    choose(window.controls.mode_combo, "OFFLINE_GIVEN")
    choose(window.controls.preset_combo, "benchmark")
    choose(window.controls.speed_combo, 1.0)
    window.commands.run.trigger()
    for _ in range(30):
        clock.advance(FRAME)
        window.runner.tick()
    window.commands.stop.trigger()


def drawn_run(window, clock, retime: bool = False) -> None:
    choose(window.controls.mode_combo, "OFFLINE_MANUAL")
    choose(window.controls.speed_combo, math.inf)
    window.controls.vmax_spin.setValue(1.0)  # the stroke goes at 4 m/s: too fast unless retimed
    window.controls.retime_check.setChecked(retime)
    canvas = window.canvas
    angles = np.linspace(0.0, 1.2, 13)
    press(canvas, 1.2, 0.0)
    for angle in angles[1:]:
        clock.advance(0.03)
        drag_to(canvas, 1.2 * math.cos(angle), 1.2 * math.sin(angle))
    release(canvas, 1.2 * math.cos(angles[-1]), 1.2 * math.sin(angles[-1]))
    run_to_end(window)


def live_run(window, clock) -> None:
    choose(window.controls.mode_combo, "ONLINE")
    window.controls.vmax_spin.setValue(1.0)
    canvas = window.canvas
    press(canvas, 1.0, 0.0)
    for k in range(1, 31):
        clock.advance(FRAME)
        drag_to(canvas, 1.0, 0.005 * k)
        window.runner.tick()
    clock.advance(FRAME)
    drag_to(canvas, 1.0, 0.6)  # far faster than vmax: the arm falls behind and catches up
    window.runner.tick()
    for _ in range(40):
        clock.advance(FRAME)
        window.runner.tick()
    release(canvas, 1.0, 0.6)
    while window.runner.is_running:
        clock.advance(FRAME)
        window.runner.tick()


def draw_pending_stroke(window, clock) -> None:
    choose(window.controls.mode_combo, "OFFLINE_MANUAL")
    press(window.canvas, -0.5, 0.6)
    for k in range(1, 6):
        clock.advance(0.05)
        drag_to(window.canvas, -0.5 - 0.1 * k, 0.6)
    release(window.canvas, -1.0, 0.6)


def same_reference(left: core.Reference, right: core.Reference) -> bool:
    """True when two references have the same step and exactly the same samples."""
    return (
        left.h == right.h
        and np.array_equal(left.t, right.t)
        and np.array_equal(left.x, right.x)
        and np.array_equal(left.y, right.y)
    )


def test_save_then_open_in_a_new_window_restores_identical_runs(make_window, tmp_path, monkeypatch, quit_questions):
    clock = DrivenClock()
    window = make_window(clock)
    given_run(window)
    stopped_given_run(window, clock)
    drawn_run(window, clock)
    drawn_run(window, clock, retime=True)
    live_run(window, clock)
    draw_pending_stroke(window, clock)
    window.controls.gain_spin.setValue(12.5)
    original = runs_of(window)
    assert [run.mode for run in original] == [
        "OFFLINE_GIVEN",
        "OFFLINE_GIVEN",
        "OFFLINE_MANUAL",
        "OFFLINE_MANUAL",
        "ONLINE",
    ]
    assert [run.status for run in original] == ["ok", "stopped", "MAX_SPEED_EXCEEDED_ERROR", "ok", "ok"]
    assert original[3].duration > 2 * original[2].duration  # the retimed stroke was replayed slower
    assert len(original[4]) > 100 and original[4].max_error > 0.3  # the live run really fell behind
    assert window.model.runs.unexported_count() == 5

    target = tmp_path / "session"
    save_to(monkeypatch, target)
    window.commands.save_session.trigger()
    saved = tmp_path / "session.json"  # the default suffix is added
    assert saved.is_file()
    assert "Saved the session (5 runs)" in window.statusBar().currentMessage()
    assert window.model.runs.unexported_count() == 0  # saved runs count as kept: quitting does not ask

    fresh = make_window(DrivenClock(), other_settings(tmp_path, "fresh"))
    open_from(monkeypatch, saved)
    fresh.commands.open_session.trigger()
    assert "Opened session.json: 5 runs" in fresh.statusBar().currentMessage()
    assert "differently" not in fresh.statusBar().currentMessage()
    assert_same_runs(runs_of(fresh), original)
    # The panel, the strokes not yet run, and what each run followed come back too.
    assert session_mapping.session_parameters(fresh.model.parameters) == session_mapping.session_parameters(
        window.model.parameters
    )
    assert fresh.model.parameters.gain == 12.5 and fresh.model.parameters.mode == "OFFLINE_MANUAL"
    assert len(fresh.model.pending.strokes) == 1
    for axis in ("times", "xs", "ys"):
        assert np.array_equal(
            getattr(fresh.model.pending.strokes[0], axis), getattr(window.model.pending.strokes[0], axis)
        )
    for row in range(5):
        for axis in (0, 1):
            assert np.array_equal(
                fresh.runs_table.table_model.run(row).reference_path[axis],
                window.runs_table.table_model.run(row).reference_path[axis],
            )
    assert fresh.model.runs.unexported_count() == 0
    # Re-running every run from its record reproduces it bit for bit.
    fresh.commands.rerun_all.trigger()
    assert "Re-ran 5 runs: every one reproduced bit for bit" in fresh.statusBar().currentMessage()
    window.close()
    fresh.close()
    assert quit_questions == []


def test_a_loaded_reference_csv_is_saved_with_its_samples(make_window, tmp_path, monkeypatch):
    """The session holds the samples, so it opens and replays exactly once the CSV is gone."""
    path = tmp_path / "reference.csv"
    t = np.arange(0, 301) * 0.002
    path.write_text("t,x,y\n" + "".join(f"{a!r},{1.0 + 0.2 * a!r},{0.3 * math.sin(a)!r}\n" for a in t.tolist()))
    window = make_window(DrivenClock())
    open_from(monkeypatch, path)
    window.commands.open_reference.trigger()
    choose(window.controls.speed_combo, math.inf)
    run_to_end(window)
    original = runs_of(window)
    assert original[0].ok and len(original[0]) == 301
    record = window.runs_table.table_model.run(0).record
    assert isinstance(record.input, core.session.SamplesInput) and record.input.name == "reference.csv"
    path.unlink()  # the session holds the samples: the CSV is no longer needed

    save_to(monkeypatch, tmp_path / "with-csv.json")
    assert window.files.save_session()
    fresh = make_window(DrivenClock(), other_settings(tmp_path, "fresh"))
    open_from(monkeypatch, tmp_path / "with-csv.json")
    assert fresh.files.open_session()
    assert_same_runs(runs_of(fresh), original)
    assert fresh.controls.preset_key == "file"
    assert "reference.csv" in fresh.controls.preset_combo.currentText()
    run_to_end(fresh)  # the restored reference runs as the loaded one did
    assert_same_runs(runs_of(fresh)[1:], original)


def test_a_given_run_records_exactly_the_reference_it_followed(make_window):
    window = make_window(DrivenClock())
    given_run(window)
    record = window.runs_table.table_model.run(0).record
    assert isinstance(record.input, core.session.ExpressionInput)
    assert record.input.x_expr == "0.6*cos(t)" and record.parameters.h == 0.001
    assert same_reference(record.reference(), window.model.given_reference)
    assert record.summary == core.session.RecordedOutcome.of(window.runs_table.table_model.run(0).result)


# --------------------------------------------------------------------------- bad files
def valid_document(window, tmp_path, monkeypatch) -> dict:
    save_to(monkeypatch, tmp_path / "good.json")
    assert window.files.save_session()
    return json.loads((tmp_path / "good.json").read_text())


def corrupt(document: dict, name: str) -> str:
    text = json.dumps(document)
    if name == "truncated":
        return text[: len(text) // 2]
    if name == "not JSON":
        return "this is not a session, just words\n"
    if name == "empty":
        return ""
    document = json.loads(text)
    if name == "wrong type":
        document["parameters"]["l1"] = "one metre"
    elif name == "runs not a list":
        document["runs"] = {"0": document["runs"][0]}
    elif name == "unknown version":
        document["version"] = 5
    elif name == "huge number":
        return text.replace('"vmax": 1.0', '"vmax": 1e400', 1)
    elif name == "huge integer":
        return text.replace('"samples": 1101', '"samples": ' + "9" * 5000, 1)
    elif name == "NaN":
        document["runs"][0]["parameters"]["gain"] = math.nan
        return json.dumps(document)  # json writes the bare NaN token, which Python's reader accepts
    elif name == "absurdly long run":
        document["runs"][0]["input"]["tmax"] = 40_000.0  # 40 million samples at h = 1 ms
    elif name == "cursor time going back":
        document["runs"][1]["input"]["t"][3] = -5.0
    elif name == "not a twolink file":
        document["format"] = "something-else"
    return json.dumps(document)


CORRUPTIONS = (
    "truncated",
    "not JSON",
    "empty",
    "wrong type",
    "runs not a list",
    "unknown version",
    "huge number",
    "huge integer",
    "NaN",
    "absurdly long run",
    "cursor time going back",
    "not a twolink file",
)


@pytest.mark.parametrize("corruption", CORRUPTIONS)
def test_a_bad_session_file_changes_nothing(make_window, qtbot, tmp_path, monkeypatch, corruption):
    """FILE_FORMAT_ERROR, and the runs, parameters, strokes and unexported count stay as they were."""
    clock = DrivenClock()
    window = make_window(clock)
    given_run(window)
    live_run(window, clock)
    document = valid_document(window, tmp_path, monkeypatch)
    # The window then moves on: another run (unsaved), a stroke drawn, a parameter changed.
    given_run(window)
    draw_pending_stroke(window, clock)
    window.controls.vmax_spin.setValue(2.5)
    before_runs = runs_of(window)
    before_parameters = window.model.parameters
    before_strokes = window.model.pending.strokes
    before_unexported = window.model.runs.unexported_count()

    bad = tmp_path / "bad.json"
    bad.write_text(corrupt(document, corruption))
    open_from(monkeypatch, bad)
    with qtbot.waitSignal(window.messages.error_reported) as reported:
        window.commands.open_session.trigger()
    assert reported.args[0] == "FILE_FORMAT_ERROR"
    assert "bad.json" in reported.args[1]
    assert window.banner.isVisible() and "FILE_FORMAT_ERROR" in window.banner.text_label.text()
    assert_same_runs(runs_of(window), before_runs)
    assert window.model.parameters == before_parameters
    assert window.model.pending.strokes == before_strokes
    assert window.model.runs.unexported_count() == before_unexported


def test_a_missing_session_file_is_a_file_error(window, qtbot, tmp_path, monkeypatch):
    open_from(monkeypatch, tmp_path / "nowhere.json")
    with qtbot.waitSignal(window.messages.error_reported) as reported:
        assert not window.files.open_session()
    assert reported.args[0] == "FILE_ERROR"


def test_opening_over_unsaved_runs_asks_and_cancel_keeps_them(make_window, tmp_path, monkeypatch, quit_questions):
    window = make_window(DrivenClock())
    given_run(window)
    save_to(monkeypatch, tmp_path / "one.json")
    assert window.files.save_session()
    given_run(window)  # a second run, never saved
    asked = []
    monkeypatch.setattr(
        QMessageBox,
        "question",
        staticmethod(lambda *args, **kwargs: asked.append(args[2]) or QMessageBox.StandardButton.Cancel),
    )
    open_from(monkeypatch, tmp_path / "one.json")
    assert not window.files.open_session()
    assert "1 run was neither exported nor saved" in asked[0]
    assert window.runs_table.table_model.rowCount() == 2
    monkeypatch.setattr(
        QMessageBox, "question", staticmethod(lambda *args, **kwargs: QMessageBox.StandardButton.Discard)
    )
    assert window.files.open_session()
    assert window.runs_table.table_model.rowCount() == 1 and window.runs_table.table_model.run(0).number == 1


# --------------------------------------------------------------------------- saving
def test_a_failed_save_shows_file_error_and_keeps_the_old_file(make_window, qtbot, tmp_path, monkeypatch, request):
    window = make_window(DrivenClock())
    given_run(window)
    target = tmp_path / "session.json"
    target.write_text("the earlier session\n")
    request.getfixturevalue("full_disk")
    save_to(monkeypatch, target)
    with qtbot.waitSignal(window.messages.error_reported) as reported:
        window.commands.save_session.trigger()
    assert reported.args[0] == "FILE_ERROR"
    assert "No space left" in reported.args[1]
    assert target.read_text() == "the earlier session\n"
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".session")] == []
    assert window.model.runs.unexported_count() == 1  # not saved: quitting still asks
    save_to(monkeypatch, tmp_path / "missing" / "session.json")
    with qtbot.waitSignal(window.messages.error_reported) as reported:
        assert not window.files.save_session()
    assert reported.args[0] == "FILE_ERROR"


def test_session_actions_have_shortcuts_and_wait_for_runs_to_end(make_window):
    window = make_window(DrivenClock())
    assert window.commands.save_session.shortcut().toString() == "Ctrl+S"
    assert window.commands.open_session.shortcut().toString() == "Ctrl+O"
    file_menu = menu_bar_menus(window)["&File"]
    names = [action.objectName() for action in file_menu.actions()]
    assert names[:2] == ["openSessionAction", "saveSessionAction"]
    assert not window.commands.rerun_all.isEnabled()
    choose(window.controls.preset_combo, "benchmark")
    choose(window.controls.speed_combo, 1.0)
    window.commands.run.trigger()
    assert not window.commands.save_session.isEnabled() and not window.commands.open_session.isEnabled()
    window.commands.stop.trigger()
    assert window.commands.save_session.isEnabled() and window.commands.rerun_all.isEnabled()


def test_a_twolink_0_1_session_opens_and_says_why_runs_differ(window, monkeypatch):
    """The status bar names the run that replayed differently and why: MATLAB's colon, in twolink 0.1."""
    from tests.core.helpers import VERSION_1

    open_from(monkeypatch, VERSION_1)
    window.commands.open_session.trigger()
    message = window.statusBar().currentMessage()
    assert message.startswith("Opened twolink-0.1-session.json: 5 runs; run 1 replayed differently"), message
    assert "saved by twolink 0.1" in message and "MATLAB's colon" in message
    assert window.runs_table.table_model.rowCount() == 5
