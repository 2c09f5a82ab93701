"""Opening a long session and re-running all runs go on from the event loop with progress, and Cancel changes nothing."""

from __future__ import annotations

import re

from PySide6.QtCore import QTimer
from PySide6.QtWidgets import QFileDialog, QProgressBar

import numpy as np
import pytest

from app.model import session_mapping
from core import COLUMNS
from core.session import RunRecord, Session, Stroke, replay_run, save_session
from tests.app.helpers import SteppingClock
from tests.core.helpers import live_cursor

SETTINGS = dict(l1=1.0, l2=0.8, vmax=1.0, h=0.001)


def recorded(record: RunRecord) -> RunRecord:
    return record.with_summary(replay_run(record))


def write_session(path, runs, **parameters) -> Session:
    session = Session(
        parameters=parameters,
        runs=tuple(recorded(record) for record in runs),
        pending_strokes=(Stroke([0.0, 0.2, 0.4], [-0.5, -0.6, -0.7], [0.6, 0.6, 0.6]),),
    )
    save_session(path, session)
    return session


@pytest.fixture
def long_session(tmp_path):
    """A given, a drawn and a live run, each a few replay pieces long."""
    path = tmp_path / "long.json"
    session = write_session(
        path,
        [
            RunRecord.given("0.6*cos(t)", "0.6*sin(t)", 0.0, 20.0, **SETTINGS),
            RunRecord.stroke([0.0, 1.0, 2.0, 3.5], [1.2, 1.0, 0.6, 0.0], [0.0, 0.5, 0.9, 1.1], **SETTINGS),
            RunRecord.live(live_cursor(12.0), **SETTINGS),
        ],
        l1=1.0,
        l2=0.8,
        gain=12.0,
        speed=None,
    )
    return path, session


@pytest.fixture
def small_session(tmp_path):
    path = tmp_path / "small.json"
    session = write_session(
        path, [RunRecord.given("0.5*cos(t)", "0.5*sin(t)", 0.0, 0.5, **SETTINGS)], l1=1.0, l2=0.8, gain=7.0
    )
    return path, session


def open_from(monkeypatch, path) -> None:
    monkeypatch.setattr(QFileDialog, "getOpenFileName", staticmethod(lambda *args, **kwargs: (str(path), "")))


def runs_of(window) -> list:
    return [window.runs_table.table_model.run(row).result for row in range(window.runs_table.table_model.rowCount())]


def active_timers(window) -> list[str]:
    return [timer.objectName() for timer in window.findChildren(QTimer) if timer.isActive()]


def step_until_done(window, label: str) -> bool:
    """Drive the sliced work by hand to its end; True if the bar showed ``label`` on the way."""
    work, shown = window.long_work, False
    for _ in range(1000):
        if not work.busy:
            return shown
        bar = window.findChild(QProgressBar, "progressBar")
        shown = shown or (bar.isVisible() and label in bar.format())
        work.work.step()
    raise AssertionError("the work never ended")


def assert_replayed(window, session) -> None:
    runs = runs_of(window)
    assert len(runs) == len(session.runs)
    for number, (run, record) in enumerate(zip(runs, session.runs, strict=True), start=1):
        expected = replay_run(record)
        assert (run.status, run.message) == (expected.status, expected.message), number
        for name in COLUMNS:
            assert np.array_equal(getattr(run, name), getattr(expected, name)), (number, name)


def test_a_small_session_still_opens_before_open_session_returns(make_window, small_session, monkeypatch):
    path, session = small_session
    window = make_window(SteppingClock(0.1))
    open_from(monkeypatch, path)
    assert window.files.open_session()
    assert not window.long_work.busy and not window.long_work.indicator.isVisible()
    assert_replayed(window, session)
    assert window.model.parameters.gain == 7.0
    assert "Opened small.json: 1 run" in window.statusBar().currentMessage()


def test_opening_a_long_session_shows_progress_and_restores_runs(make_window, long_session, monkeypatch):
    """Every run; nothing changes until it is done, and what would change runs or files waits meanwhile."""
    path, session = long_session
    window = make_window(SteppingClock(0.1))
    open_from(monkeypatch, path)
    assert window.files.open_session()
    assert window.long_work.replaying  # the rest comes from the event loop
    assert window.runs_table.table_model.rowCount() == 0 and window.model.parameters.gain != 12.0  # nothing changed yet
    for action in (
        window.commands.run,
        window.commands.open_session,
        window.commands.save_session,
        window.commands.rerun_all,
        window.commands.export_csv,
        window.commands.export_frames,
    ):
        assert not action.isEnabled(), action.objectName()
    assert not window.files.open_session()
    assert "Opening a session is going on" in window.statusBar().currentMessage()
    assert not window.files.save_session() and not window.files.export_results()
    assert step_until_done(window, "Opening session")
    assert not window.long_work.indicator.isVisible() and active_timers(window) == []
    assert_replayed(window, session)
    assert window.model.parameters == session_mapping.panel_parameters(session.parameters)
    assert [list(stroke.times) for stroke in window.model.pending.strokes] == [[0.0, 0.2, 0.4]]
    assert window.commands.open_session.isEnabled() and window.commands.rerun_all.isEnabled()
    assert "Opened long.json: 3 runs" in window.statusBar().currentMessage()


def test_cancelling_an_open_leaves_the_window_as_it_was(make_window, small_session, long_session, monkeypatch):
    window = make_window(SteppingClock(0.1))
    open_from(monkeypatch, small_session[0])
    assert window.files.open_session()
    window.controls.l1_spin.setValue(1.1)
    before_runs, before_parameters, before_strokes = (
        runs_of(window),
        window.model.parameters,
        window.model.pending.strokes,
    )
    open_from(monkeypatch, long_session[0])
    assert window.files.open_session() and window.long_work.replaying
    window.long_work.work.step()
    assert window.long_work.indicator.isVisible()
    window.long_work.indicator.cancel_button.click()
    assert not window.long_work.busy and not window.long_work.indicator.isVisible()
    assert active_timers(window) == []
    assert all(now is then for now, then in zip(runs_of(window), before_runs, strict=True))
    assert window.model.parameters == before_parameters and window.model.pending.strokes == before_strokes
    assert "Opening long.json cancelled: the window is unchanged" in window.statusBar().currentMessage()
    assert window.commands.open_session.isEnabled() and window.commands.run.isEnabled()


def test_closing_the_window_mid_open_cancels_it(make_window, long_session, monkeypatch):
    window = make_window(SteppingClock(0.1))
    open_from(monkeypatch, long_session[0])
    assert window.files.open_session() and window.long_work.replaying
    window.close()
    assert not window.isVisible() and not window.long_work.busy
    assert active_timers(window) == [] and window.runs_table.table_model.rowCount() == 0


def opened(make_window, long_session, monkeypatch):
    window = make_window(SteppingClock(0.1))
    open_from(monkeypatch, long_session[0])
    window.files.open_session()
    step_until_done(window, "Opening session")
    return window


def test_rerunning_a_long_session_shows_progress_and_the_outcome(make_window, long_session, monkeypatch):
    """The status bar says every run reproduced bit for bit."""
    window = opened(make_window, long_session, monkeypatch)
    window.commands.rerun_all.trigger()
    assert window.long_work.replaying and not window.commands.run.isEnabled()
    assert step_until_done(window, "Re-running")
    assert active_timers(window) == []
    assert window.statusBar().currentMessage() == "Re-ran 3 runs: every one reproduced bit for bit"
    assert window.commands.rerun_all.isEnabled()


def test_cancelling_a_rerun_says_how_many_were_checked(make_window, long_session, monkeypatch):
    window = opened(make_window, long_session, monkeypatch)
    before = runs_of(window)
    window.commands.rerun_all.trigger()
    check = window.long_work.work
    while check.replayed < 1:
        check.step()
    assert window.long_work.replaying and window.long_work.indicator.isVisible()
    window.long_work.indicator.cancel_button.click()
    assert not window.long_work.busy and active_timers(window) == []
    message = window.statusBar().currentMessage()
    checked = re.fullmatch(r"Re-run cancelled: checked (\d) of 3 runs: each reproduced bit for bit", message)
    assert checked is not None and 1 <= int(checked.group(1)) < 3, message
    assert all(now is then for now, then in zip(runs_of(window), before, strict=True))


def test_a_rerun_reports_a_run_that_came_out_different(make_window, small_session, monkeypatch):
    window = make_window(SteppingClock(0.1))
    open_from(monkeypatch, small_session[0])
    window.files.open_session()
    record = window.runs_table.table_model.run(0)
    # A record that no longer describes its run, as a changed core would make one.
    object.__setattr__(record, "record", RunRecord.given("0.5*cos(t)", "0.5*sin(t)", 0.0, 0.4, **SETTINGS))
    window.files.rerun_all()
    assert window.statusBar().currentMessage() == "Re-ran 1 run: run 1 came out different"


def test_the_event_loop_finishes_a_long_open_by_itself(make_window, long_session, monkeypatch, qtbot):
    path, session = long_session
    window = make_window(SteppingClock(0.1))
    open_from(monkeypatch, path)
    assert window.files.open_session() and window.long_work.replaying
    # The zero-interval timer replays the rest: real work, given a minute so a loaded machine cannot fail it.
    qtbot.waitUntil(lambda: not window.long_work.busy, timeout=60_000)
    assert_replayed(window, session)
