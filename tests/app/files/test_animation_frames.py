"""File → Export animation frames…: numbered PNGs of a run, rendered off-screen; nothing left when cancelled or failed."""

from __future__ import annotations

import itertools
import os

from PySide6.QtGui import QImage, QPixmap
from PySide6.QtWidgets import QFileDialog

import numpy as np
import pytest

from app.files import frames_export
from app.files.frames_export import MAX_FRAMES, frame_name, plan_frames
from core import Arm
from tests.app.helpers import DrivenClock, SteppingClock, run_given_at_once, with_a_tool

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


@pytest.fixture
def answer_folder(monkeypatch):
    asked: list[str] = []

    def answer(folder):
        def dialog(parent, caption, start, *args, **kwargs):
            asked.append(caption)
            return str(folder)

        monkeypatch.setattr(QFileDialog, "getExistingDirectory", staticmethod(dialog))

    answer.asked = asked
    return answer


def canvas_state(canvas) -> tuple:
    """What the window's canvas shows: every item's data and visibility, and its pixels."""
    items = (
        canvas.run_references,
        canvas.pending_references,
        canvas.trace,
        canvas.links,
        canvas.target,
        canvas.stop_markers,
        canvas.violation_marker,
        canvas.outer_circle,
        canvas.inner_circle,
    )
    data = []
    for item in items:
        x, y = item.getData()
        data.append((item.isVisible(), None if x is None else x.tobytes(), None if y is None else y.tobytes()))
    return tuple(data), canvas.grab().toImage()


def leftovers(folder) -> list[str]:
    return sorted(os.listdir(folder))


def test_frames_are_planned_at_25_a_second_to_the_last_sample():
    """25 per simulated second, fewer for a run so long that it would pass MAX_FRAMES, and always the last sample."""
    t = -0.1 + np.arange(1101) * 0.001  # Example 1: -0.1 .. 1 s
    plan = plan_frames(t)
    assert plan.fps == 25.0 and len(plan) == 29
    assert plan.indices[:3].tolist() == [0, 40, 80]
    assert plan.times[-1] == t[-1] and plan.indices[-1] == 1100
    assert np.all(np.diff(plan.indices) > 0)
    long_plan = plan_frames(np.arange(100_001) * 0.001)  # 100 s would be 2501 frames
    assert len(long_plan) == MAX_FRAMES and long_plan.fps == pytest.approx((MAX_FRAMES - 1) / 100.0)
    assert long_plan.indices[-1] == 100_000
    assert len(plan_frames(np.array([0.5]))) == 1 and len(plan_frames(np.empty(0))) == 0
    assert frame_name(3, 1) == "run3_frame_0001.png"


def test_a_run_exports_as_numbered_pngs_leaving_the_canvas_alone(make_window, out, answer_folder):
    window = make_window(DrivenClock())
    run_given_at_once(window)  # Example 1, selected once finished
    action = window.findChild(type(window.commands.export_frames), "exportFramesAction")
    assert action is window.commands.export_frames and action.isEnabled()
    before = canvas_state(window.canvas)
    answer_folder(out)
    action.trigger()  # the driven clock stands still: every frame is written in the first slice
    assert not window.long_work.exporting
    folder = out / "run1_frames"
    assert leftovers(out) == ["run1_frames"]
    names = sorted(os.listdir(folder))
    assert names == [frame_name(1, k) for k in range(1, 30)]
    frames = [(folder / name).read_bytes() for name in names]
    assert all(frame[:8] == PNG_SIGNATURE for frame in frames)
    assert all(a != b for a, b in itertools.pairwise(frames))  # the arm moves between every two frames
    image = QImage(str(folder / names[0]))
    assert (image.width(), image.height()) == (window.canvas.width(), window.canvas.height())
    assert QImage(str(folder / names[0])) != QImage(str(folder / names[-1]))
    after = canvas_state(window.canvas)
    assert after[0] == before[0] and after[1] == before[1]
    message = window.statusBar().currentMessage()
    assert "29 frames of run 1" in message and "25 frames per simulated second" in message and str(folder) in message
    # A second export does not touch the first: it gets a folder of its own.
    action.trigger()
    assert leftovers(out) == ["run1_frames", "run1_frames_2"]


def test_a_long_run_gets_a_lower_rate_and_says_so(make_window, out, answer_folder, monkeypatch):
    monkeypatch.setattr(frames_export, "MAX_FRAMES", 10)
    window = make_window(DrivenClock())
    run_given_at_once(window)
    answer_folder(out)
    assert window.files.export_frames()
    assert len(os.listdir(out / "run1_frames")) == 10
    message = window.statusBar().currentMessage()
    assert "8.18 frames per simulated second (lowered from 25 to keep at most 10 frames)" in message


def test_the_selected_run_is_exported_not_the_last(make_window, out, answer_folder):
    window = make_window(DrivenClock())
    run_given_at_once(window)
    run_given_at_once(window)
    window.model.select([1])
    answer_folder(out)
    assert window.files.export_frames()
    assert leftovers(out) == ["run1_frames"]
    window.runs_table.clearSelection()
    assert window.files.export_frames()
    assert leftovers(out) == ["run1_frames", "run2_frames"]


def test_with_no_run_there_is_a_message_and_nothing_is_written(make_window, out, answer_folder):
    window = make_window(DrivenClock())
    answer_folder(out)
    assert not window.commands.export_frames.isEnabled()
    assert not window.files.export_frames()
    assert answer_folder.asked == []  # not even asked where
    assert "No run to export as frames" in window.statusBar().currentMessage()
    assert leftovers(out) == []


def test_cancelling_mid_export_leaves_nothing_behind(make_window, out, answer_folder):
    """No frames and no temporary folder, and the canvas as it was."""
    window = make_window(SteppingClock(0.1))  # every frame looks slow
    run_given_at_once(window)
    before = canvas_state(window.canvas)
    answer_folder(out)
    assert window.files.export_frames()
    work = window.long_work
    assert work.exporting  # the rest comes from the event loop
    export = work.export
    work.export.step()
    assert 0 < export.written < len(export.plan)
    assert work.indicator.isVisible() and "Exporting frames" in work.indicator.bar.format()
    assert len(os.listdir(out)) == 1 and os.listdir(out)[0].endswith(".tmp")
    work.indicator.cancel_button.click()
    assert not work.exporting and not work.indicator.isVisible()
    assert leftovers(out) == []
    assert "Frame export cancelled" in window.statusBar().currentMessage()
    after = canvas_state(window.canvas)
    assert after[0] == before[0] and after[1] == before[1]


def test_the_export_goes_on_from_the_event_loop_to_the_end(make_window, out, answer_folder, qtbot):
    window = make_window(SteppingClock(0.1))
    run_given_at_once(window)
    answer_folder(out)
    assert window.files.export_frames()
    assert window.long_work.exporting
    # The zero-interval timer writes the rest; 29 PNG frames on a busy 2-core machine can take longer than 5 s.
    qtbot.waitUntil(lambda: not window.long_work.exporting, timeout=30_000)
    assert len(os.listdir(out / "run1_frames")) == 29


def test_a_failing_frame_write_is_file_error_and_keeps_no_frames(make_window, out, answer_folder, monkeypatch, qtbot):
    """No partial folder is left."""
    window = make_window(DrivenClock())
    run_given_at_once(window)
    written = []
    real_save = QPixmap.save

    def save_three_then_fail(pixmap, path, *args):
        if len(written) == 3:
            return False
        written.append(path)
        return real_save(pixmap, path, *args)

    monkeypatch.setattr(QPixmap, "save", save_three_then_fail)
    answer_folder(out)
    with qtbot.waitSignal(window.messages.error_reported) as reported:
        window.files.export_frames()
    assert reported.args[0] == "FILE_ERROR" and "No frames were kept" in reported.args[1]
    assert len(written) == 3
    assert leftovers(out) == []
    assert not window.long_work.exporting and not window.long_work.indicator.isVisible()


def test_a_failing_rename_is_file_error_and_keeps_no_frames(make_window, out, answer_folder, monkeypatch, qtbot):
    """No partial folder is left."""
    window = make_window(DrivenClock())
    run_given_at_once(window)

    def refuse(source, target):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(os, "rename", refuse)
    answer_folder(out)
    with qtbot.waitSignal(window.messages.error_reported) as reported:
        window.files.export_frames()
    assert reported.args[0] == "FILE_ERROR" and "Permission denied" in reported.args[1]
    assert leftovers(out) == []


def test_a_folder_that_does_not_exist_says_file_error(make_window, out, answer_folder, qtbot):
    window = make_window(DrivenClock())
    run_given_at_once(window)
    answer_folder(out / "missing")
    with qtbot.waitSignal(window.messages.error_reported) as reported:
        assert not window.files.export_frames()
    assert reported.args[0] == "FILE_ERROR" and "does not exist" in reported.args[1]
    assert not window.long_work.exporting


def test_closing_the_window_mid_export_leaves_nothing(make_window, out, answer_folder):
    window = make_window(SteppingClock(0.1))
    run_given_at_once(window)
    window.model.runs.mark_exported()  # no quit question about the run itself
    answer_folder(out)
    assert window.files.export_frames() and window.long_work.exporting
    assert window.close()
    assert leftovers(out) == []


def test_each_frame_draws_the_arm_through_every_joint(make_window, out, answer_folder, monkeypatch):
    """Frames draw the run's arm as the polyline of its joint positions, here with a tool point past the tip."""
    monkeypatch.setattr(Arm, "joint_positions", with_a_tool)
    window = make_window(DrivenClock())
    run_given_at_once(window)
    drawn: list[np.ndarray] = []
    save = frames_export.FramesExport._save_frame

    def saved(export, canvas, frame):
        drawn.append(np.column_stack(canvas.links.getData()))
        save(export, canvas, frame)

    monkeypatch.setattr(frames_export.FramesExport, "_save_frame", saved)
    answer_folder(out)
    window.commands.export_frames.trigger()
    result = window.model.runs[-1].result
    indices = plan_frames(result.t).indices
    assert len(drawn) == len(indices) == 29
    for links, index in zip(drawn, indices, strict=True):
        np.testing.assert_array_equal(links, with_a_tool(window.model.runs[-1].arm, result.q1[index], result.q2[index]))
