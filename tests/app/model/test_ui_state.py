"""What the window offers, as a pure function of the model's state: every rule, without a window."""

from __future__ import annotations

import pytest

from app.model import Activity, WindowState, Work, WorkKind, ui_state
from app.model.ui_state import RUN_TIP, STOP_TIP, STOP_WHEN_IDLE_TIP
from core import Mode

EXPORT = Work(WorkKind.EXPORT, "An export")
REPLAY = Work(WorkKind.REPLAY, "Opening a session")


@pytest.mark.parametrize(
    ("state", "enabled", "tip"),
    [
        (WindowState(), True, RUN_TIP),
        (WindowState(fields_valid=False), False, "Fix the fields marked in red first"),
        (WindowState(mode=Mode.DRAWN), False, "Draw a stroke inside the ring first"),
        (WindowState(mode=Mode.DRAWN, pending_strokes=2), True, RUN_TIP),
        (WindowState(mode=Mode.LIVE), False, "In Live follow a run starts when you press inside the ring"),
        (WindowState(activity=Activity.PLAYBACK), False, RUN_TIP),
        (WindowState(work=REPLAY), False, "Opening a session is going on: wait for it to end (or Cancel it)"),
        (WindowState(work=EXPORT), True, RUN_TIP),
    ],
)
def test_run_is_offered_only_if_it_can_run_and_says_why_not(state, enabled, tip):
    shown = ui_state(state)
    assert (shown.run_enabled, shown.run_tip) == (enabled, tip)


def test_while_idle_with_runs_everything_about_runs_is_offered():
    shown = ui_state(WindowState(runs=2))
    assert shown.export_csv_enabled and shown.export_frames_enabled and shown.rerun_enabled and shown.delete_enabled
    assert shown.save_session_enabled and shown.open_session_enabled and shown.clear_enabled
    assert shown.export_animation_enabled
    assert not shown.stop_enabled and not shown.pause_enabled and not shown.panel_locked


def test_with_no_runs_nothing_about_runs_is_offered():
    shown = ui_state(WindowState())
    assert not (shown.export_csv_enabled or shown.export_frames_enabled or shown.rerun_enabled or shown.delete_enabled)
    assert not shown.export_animation_enabled


def test_a_playback_locks_the_panel_and_offers_pause_and_stop():
    """Export CSV stays offered, to write what was made before; what changes runs or files waits."""
    shown = ui_state(WindowState(runs=1, activity=Activity.PLAYBACK, paused=True))
    assert shown.panel_locked and shown.pause_enabled and shown.paused and shown.stop_enabled
    assert shown.export_csv_enabled  # what was made before can be written meanwhile
    assert not (shown.export_frames_enabled or shown.delete_enabled or shown.rerun_enabled or shown.clear_enabled)
    assert not shown.export_animation_enabled  # it draws the run on a canvas of its own, like the frames
    assert not (shown.save_session_enabled or shown.open_session_enabled or shown.open_reference_enabled)
    assert not shown.drawing_enabled


def test_a_live_run_cannot_pause_and_the_canvas_keeps_drawing():
    shown = ui_state(WindowState(mode=Mode.LIVE, activity=Activity.LIVE, paused=True))
    assert not shown.pause_enabled and not shown.paused
    assert shown.drawing_enabled and shown.stop_enabled


@pytest.mark.parametrize("mode", [Mode.DRAWN, Mode.LIVE])
def test_drawing_is_on_in_the_modes_that_draw(mode):
    assert ui_state(WindowState(mode=mode)).drawing_enabled
    assert not ui_state(WindowState(mode=Mode.GIVEN)).drawing_enabled


def test_opening_a_session_blocks_changes_to_runs_not_the_panel():
    shown = ui_state(WindowState(runs=3, work=REPLAY))
    assert not (shown.rerun_enabled or shown.delete_enabled or shown.export_csv_enabled or shown.export_frames_enabled)
    assert not (shown.save_session_enabled or shown.open_session_enabled or shown.export_animation_enabled)
    assert not shown.panel_locked


def test_the_scripting_windows_stop_stays_on_between_runs():
    assert ui_state(WindowState(), stop_when_idle=True).stop_enabled
    assert ui_state(WindowState(), stop_when_idle=True).stop_tip == STOP_WHEN_IDLE_TIP
    assert ui_state(WindowState()).stop_tip == STOP_TIP
