"""File → Export animation…: a run as a GIF or MP4 from the menu and its dialog, read back with Pillow and imageio."""

from __future__ import annotations

import doctest
import io
import os
import sys
import tempfile

from PySide6.QtCore import Qt
from PySide6.QtWidgets import QFileDialog

import imageio.v2 as imageio
import numpy as np
import pytest
from PIL import Image

from app.files.animation import command as command_module
from app.files.animation import settings as settings_module
from app.files.animation.command import target_path
from app.files.animation.gif import GifStream
from app.files.animation.settings import MAX_ANIMATION_FRAMES, AnimationFormat, AnimationSettings
from app.files.frames_export import plan_frames
from app.model.colours import link_colour, run_colour
from tests.app.helpers import DrivenClock, SteppingClock, choose, menu_bar_menus, run_given_at_once, tip_text

OLD_BYTES = b"an earlier animation"


@pytest.fixture
def save_as(monkeypatch):
    """Answer the Save dialog with a path, as a user typing it would; records what the dialog proposed."""
    proposed: list[tuple[str, str]] = []

    def answer(path):
        def dialog(parent, caption, start, filters, *args, **kwargs):
            proposed.append((start, filters))
            return str(path), ""

        monkeypatch.setattr(QFileDialog, "getSaveFileName", staticmethod(dialog))

    answer.proposed = proposed
    return answer


def file_menu_action(window, name: str):
    file_menu = menu_bar_menus(window)["&File"]
    return file_menu, next(action for action in file_menu.actions() if action.objectName() == name)


def open_dialog_from_the_menu(window, qtbot):
    """Choose File → Export animation… (the File menu's own action, as a click on it does); return the dialog shown.

    The menu is not popped up: the offscreen platform warns that it cannot raise it or grab the keyboard.
    """
    _, action = file_menu_action(window, "exportAnimationAction")
    assert action.isEnabled() and action.text() == "Export animation…"
    action.trigger()
    dialog = window.files.animation.dialog
    assert dialog is not None
    qtbot.waitExposed(dialog)
    return dialog


def type_into(qtbot, spin, text: str) -> None:
    """Replace a spin box's value by typing, as a user would."""
    spin.setFocus()
    spin.selectAll()
    qtbot.keyClicks(spin, text)


def arm_pixels(rgb: np.ndarray, number: int = 1) -> int:
    """Pixels near run ``number``'s colour or its links' lighter one (within what GIF's palette and MP4's
    chroma leave of them): the light background ring is nowhere near."""
    rgb = rgb.astype(int)
    near = np.zeros(rgb.shape[:2], dtype=bool)
    for colour in (run_colour(number), link_colour(number)):
        near |= np.all(np.abs(rgb - np.array(colour)) <= 30, axis=-1)
    return int(np.count_nonzero(near))


def gif_frames(path) -> tuple[list[np.ndarray], list[int], tuple[int, int]]:
    with Image.open(path) as image:
        frames, delays = [], []
        for k in range(image.n_frames):
            image.seek(k)
            frames.append(np.asarray(image.convert("RGB")))
            delays.append(image.info["duration"])
        return frames, delays, image.size


def leftovers(folder) -> list[str]:
    return sorted(os.listdir(folder))


# ----------------------------------------------------------------------------------------------- the GIF stream


def test_a_streamed_gif_reads_back_pixel_for_pixel_at_its_rate():
    """Delays that keep to the frame rate, an unchanged frame kept as a frame, and a frame of the wrong size refused."""
    buffer = io.BytesIO()
    stream = GifStream(buffer, 80, 60, 15)
    frames = []
    for k in range(20):
        frame = np.full((60, 80, 3), 255, np.uint8)
        frame[10:20, k : k + 10] = (40, 90, 255)
        frame[30:40, 2 * k : 2 * k + 5] = (200, 0, 0)
        if k == 5:
            frame = frames[-1].copy()  # an unchanged frame is still a frame, with its own time
        frames.append(frame)
        stream.append(frame)
    stream.close()
    read, delays, size = gif_frames(io.BytesIO(buffer.getvalue()))
    assert size == (80, 60) and len(read) == 20
    assert all(np.array_equal(a, b) for a, b in zip(read, frames, strict=True))
    assert delays[:3] == [70, 60, 70] and sum(delays) == 1330  # 20 frames at 15 fps: 1.33 s, not 20 × 60 ms
    with pytest.raises(ValueError, match="a frame of 10 × 60 px in a GIF of 80 × 60"):
        stream.append(np.zeros((60, 10, 3), np.uint8))


def test_settings_are_checked_with_a_message_naming_the_fix():
    assert AnimationSettings() == AnimationSettings.defaults(AnimationFormat.GIF)
    assert (AnimationSettings().fps, AnimationSettings().width, AnimationSettings().height) == (15, 480, 360)
    mp4 = AnimationSettings.defaults(AnimationFormat.MP4)
    assert (mp4.fps, mp4.width, mp4.height, mp4.problem()) == (30, 960, 720, "")
    assert "use 960 or 962 instead of 961" in AnimationSettings(AnimationFormat.MP4, 30, 961, 720).problem()
    assert AnimationSettings(AnimationFormat.GIF, 15, 481, 361).problem() == ""  # a GIF takes any size
    assert "1 to 50 frames per second for GIF, not 60" in AnimationSettings(AnimationFormat.GIF, 60).problem()
    assert "not 20 × 360" in AnimationSettings(AnimationFormat.GIF, 15, 20, 360).problem()
    assert "not 0.01×" in AnimationSettings(speed=0.01).problem()
    assert target_path("/x/arm", AnimationFormat.MP4)[0].name == "arm.mp4"
    assert target_path("/x/arm.GIF", AnimationFormat.MP4)[1] is AnimationFormat.GIF  # the typed suffix wins


@pytest.mark.parametrize("module", [settings_module, command_module])
def test_the_docstring_examples_give_what_they_say(module):
    failures, attempted = doctest.testmod(module)
    assert attempted > 0 and failures == 0


# ----------------------------------------------------------------------------------------------- in the window


def test_a_gif_from_the_menu_has_the_planned_frames_and_the_arm(make_window, out, save_as, qtbot):
    """The dialog's defaults and plan, the size chosen, the arm drawn, and the status bar's summary of the file."""
    window = make_window(DrivenClock())
    _, action = file_menu_action(window, "exportAnimationAction")
    assert not action.isEnabled()  # no run yet
    run_given_at_once(window)
    assert action.isEnabled()
    dialog = open_dialog_from_the_menu(window, qtbot)
    assert dialog.isModal() and dialog.windowTitle() == "Export run 1 as an animation"
    assert dialog.format_combo.currentData() == "gif"
    assert (dialog.fps_spin.value(), dialog.width_spin.value(), dialog.height_spin.value()) == (15, 480, 360)
    type_into(qtbot, dialog.fps_spin, "10")
    type_into(qtbot, dialog.width_spin, "200")
    type_into(qtbot, dialog.height_spin, "150")
    run = window.model.runs[0]
    planned = len(plan_frames(run.result.t, 10.0, MAX_ANIMATION_FRAMES))
    assert planned == 12  # Example 1 lasts 1.1 s
    assert dialog.plan_label.text() == "12 frames, 1.2 s at 1× speed"
    save_as(out / "arm")  # no suffix: the chosen format's is added
    qtbot.mouseClick(dialog.export_button, Qt.MouseButton.LeftButton)
    assert window.files.animation.dialog is None and save_as.proposed[0][0].endswith("twolink-run1.gif")
    assert not window.long_work.busy  # the driven clock stands still: all in the first slice
    assert leftovers(out) == ["arm.gif"]
    frames, delays, size = gif_frames(out / "arm.gif")
    assert size == (200, 150) and len(frames) == planned
    assert delays == [100] * planned
    assert arm_pixels(frames[0]) > 50 and not np.array_equal(frames[0], frames[-1])
    message = window.statusBar().currentMessage()
    assert message.startswith("Saved run 1 as GIF: 12 frames, 200 × 150 px, 10 fps, 1.2 s at 1× speed")
    assert str(out / "arm.gif") in message


def test_an_mp4_from_the_dialog_has_the_planned_frames_and_size(make_window, out, save_as, qtbot):
    """An odd width is refused, naming the even ones to use; the file has the frames planned at the speed chosen."""
    window = make_window(DrivenClock())
    run_given_at_once(window)
    dialog = open_dialog_from_the_menu(window, qtbot)
    choose(dialog.format_combo, "mp4")
    assert (dialog.fps_spin.value(), dialog.width_spin.value(), dialog.height_spin.value()) == (30, 960, 720)
    type_into(qtbot, dialog.width_spin, "321")
    assert not dialog.export_button.isEnabled() and "use 320 or 322 instead of 321" in dialog.plan_label.text()
    type_into(qtbot, dialog.width_spin, "320")
    type_into(qtbot, dialog.height_spin, "240")
    type_into(qtbot, dialog.speed_spin, "0.5")
    assert dialog.export_button.isEnabled()
    planned = len(plan_frames(window.model.runs[0].result.t, 60.0, MAX_ANIMATION_FRAMES))
    assert dialog.plan_label.text() == f"{planned} frames, {planned / 30:.3g} s at 0.5× speed"
    save_as(out / "arm.mp4")
    qtbot.mouseClick(dialog.export_button, Qt.MouseButton.LeftButton)
    assert leftovers(out) == ["arm.mp4"]
    reader = imageio.get_reader(str(out / "arm.mp4"))
    try:
        assert reader.count_frames() == planned == 67
        assert tuple(reader.get_meta_data()["size"]) == (320, 240)
        first = reader.get_data(0)
    finally:
        reader.close()
    assert first.shape == (240, 320, 3) and arm_pixels(first) > 50
    assert "as MP4 (H.264): 67 frames, 320 × 240 px, 30 fps" in window.statusBar().currentMessage()
    # The next dialog offers these choices again.
    dialog = open_dialog_from_the_menu(window, qtbot)
    assert dialog.settings() == AnimationSettings(AnimationFormat.MP4, 30, 320, 240, 0.5)
    dialog.reject()


def test_the_dialogs_cancel_writes_nothing(make_window, out, save_as, qtbot):
    window = make_window(DrivenClock())
    run_given_at_once(window)
    save_as(out / "arm.gif")
    dialog = open_dialog_from_the_menu(window, qtbot)
    qtbot.keyClick(dialog, Qt.Key.Key_Escape)
    assert window.files.animation.dialog is None and save_as.proposed == [] and leftovers(out) == []


def test_cancelling_mid_export_leaves_only_the_earlier_file(make_window, out, save_as, qtbot):
    window = make_window(SteppingClock(0.1))  # every frame looks slow
    run_given_at_once(window)
    (out / "arm.gif").write_bytes(OLD_BYTES)
    dialog = open_dialog_from_the_menu(window, qtbot)
    save_as(out / "arm.gif")
    qtbot.mouseClick(dialog.export_button, Qt.MouseButton.LeftButton)
    work = window.long_work
    assert work.exporting  # the rest comes from the event loop
    export = window.files.animation.export
    export.step()
    assert 0 < export.written < len(export.plan)
    assert work.indicator.isVisible() and "Exporting GIF" in work.indicator.bar.format()
    names = leftovers(out)
    assert len(names) == 2 and names[0].startswith(".arm.gif.") and names[0].endswith(".tmp.gif")
    qtbot.mouseClick(work.indicator.cancel_button, Qt.MouseButton.LeftButton)
    assert not work.exporting and not work.indicator.isVisible()
    assert leftovers(out) == ["arm.gif"] and (out / "arm.gif").read_bytes() == OLD_BYTES
    assert "Animation export cancelled" in window.statusBar().currentMessage()


def test_an_export_goes_on_by_itself_and_replaces_the_old_file(make_window, out, save_as, qtbot):
    """The event loop writes the rest and replaces the earlier file; a second export waits for the first to end."""
    window = make_window(SteppingClock(0.1))
    run_given_at_once(window)
    (out / "arm.gif").write_bytes(OLD_BYTES)
    dialog = open_dialog_from_the_menu(window, qtbot)
    save_as(out / "arm.gif")
    qtbot.mouseClick(dialog.export_button, Qt.MouseButton.LeftButton)
    assert window.long_work.exporting
    window.commands.export_animation.trigger()  # one export at a time: the second waits for the first
    assert window.files.animation.dialog is None
    assert "Wait for the run, export or replay going on to end" in window.statusBar().currentMessage()
    qtbot.waitUntil(lambda: not window.long_work.exporting)  # the zero-interval timer writes the rest
    assert leftovers(out) == ["arm.gif"]
    assert len(gif_frames(out / "arm.gif")[0]) == 18


def test_an_unwritable_folder_is_file_error_keeping_the_old_file(make_window, out, save_as, qtbot, monkeypatch):
    window = make_window(DrivenClock())
    run_given_at_once(window)
    (out / "arm.gif").write_bytes(OLD_BYTES)

    def refuse(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    # Root may write anywhere, so the folder's refusal is what the system would say to a user.
    monkeypatch.setattr(tempfile, "mkstemp", refuse)
    dialog = open_dialog_from_the_menu(window, qtbot)
    save_as(out / "arm.gif")
    with qtbot.waitSignal(window.messages.error_reported) as reported:
        qtbot.mouseClick(dialog.export_button, Qt.MouseButton.LeftButton)
    code, message = reported.args
    assert code == "FILE_ERROR" and "Permission denied" in message and "Choose a folder you can write to" in message
    assert window.banner.isVisible() and "FILE_ERROR" in window.statusBar().currentMessage()
    assert leftovers(out) == ["arm.gif"] and (out / "arm.gif").read_bytes() == OLD_BYTES
    assert not window.long_work.busy and window.commands.export_animation.isEnabled()


@pytest.mark.parametrize("fails", ["frame", "rename"])
def test_a_failed_write_is_file_error_leaving_only_the_old_file(make_window, out, save_as, qtbot, monkeypatch, fails):
    """A full disk mid-GIF or a refused rename: FILE_ERROR, the earlier file unchanged and no temporary left."""
    window = make_window(DrivenClock())
    run_given_at_once(window)
    (out / "arm.gif").write_bytes(OLD_BYTES)
    if fails == "frame":
        real_append = GifStream.append

        def full_after_three(stream, rgb):
            if stream.frames == 3:
                raise OSError(28, "No space left on device")
            real_append(stream, rgb)

        monkeypatch.setattr(GifStream, "append", full_after_three)
        expected = "No space left on device"
    else:

        def refuse(source, target):
            raise PermissionError(13, "Permission denied")

        monkeypatch.setattr(os, "replace", refuse)
        expected = "an earlier file is unchanged"
    dialog = open_dialog_from_the_menu(window, qtbot)
    save_as(out / "arm.gif")
    with qtbot.waitSignal(window.messages.error_reported) as reported:
        qtbot.mouseClick(dialog.export_button, Qt.MouseButton.LeftButton)
    assert reported.args[0] == "FILE_ERROR" and expected in reported.args[1]
    assert leftovers(out) == ["arm.gif"] and (out / "arm.gif").read_bytes() == OLD_BYTES


def test_a_folder_that_does_not_exist_says_file_error(make_window, out, save_as, qtbot):
    window = make_window(DrivenClock())
    run_given_at_once(window)
    dialog = open_dialog_from_the_menu(window, qtbot)
    save_as(out / "missing" / "arm.gif")
    with qtbot.waitSignal(window.messages.error_reported) as reported:
        qtbot.mouseClick(dialog.export_button, Qt.MouseButton.LeftButton)
    assert reported.args[0] == "FILE_ERROR" and "does not exist" in reported.args[1]


def test_closing_the_window_mid_export_leaves_nothing(make_window, out, save_as, qtbot):
    window = make_window(SteppingClock(0.1))
    run_given_at_once(window)
    window.model.runs.mark_exported()  # no quit question about the run itself
    dialog = open_dialog_from_the_menu(window, qtbot)
    save_as(out / "arm.gif")
    qtbot.mouseClick(dialog.export_button, Qt.MouseButton.LeftButton)
    assert window.long_work.exporting
    assert window.close()
    assert leftovers(out) == []


def test_the_selected_run_is_the_one_exported(make_window, out, save_as, qtbot):
    window = make_window(DrivenClock())
    run_given_at_once(window)
    run_given_at_once(window)
    window.model.select([1])
    dialog = open_dialog_from_the_menu(window, qtbot)
    assert dialog.windowTitle() == "Export run 1 as an animation"
    dialog.reject()
    window.runs_table.clearSelection()
    dialog = open_dialog_from_the_menu(window, qtbot)
    assert dialog.windowTitle() == "Export run 2 as an animation"
    dialog.reject()


def test_with_no_run_there_is_a_message_and_no_dialog(make_window):
    window = make_window(DrivenClock())
    assert not window.files.export_animation()
    assert window.files.animation.dialog is None
    assert "No run to export as an animation" in window.statusBar().currentMessage()


# ----------------------------------------------------------------------------------------------- missing libraries


def test_without_imageio_ffmpeg_the_menu_says_so_and_offers_gif(make_window, monkeypatch, qtbot):
    """The menu's tip gives the pip command for imageio-ffmpeg, and MP4 is disabled in the dialog."""
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)  # as if it were not installed
    window = make_window(DrivenClock())
    run_given_at_once(window)
    action = window.commands.export_animation
    assert action.isEnabled()
    tip = action.statusTip()
    assert (
        "MP4 (H.264) needs the package imageio-ffmpeg" in tip
        and "python -m pip install imageio imageio-ffmpeg" not in tip
    )
    assert "python -m pip install imageio-ffmpeg" in tip and "imageio-ffmpeg" in tip_text(action)
    dialog = open_dialog_from_the_menu(window, qtbot)
    item = dialog.format_combo.model().item(dialog.format_combo.findData("mp4"))
    assert not item.isEnabled() and "pip install imageio-ffmpeg" in item.toolTip()
    assert dialog.format_combo.currentData() == "gif" and dialog.export_button.isEnabled()
    dialog.reject()


def test_without_any_library_the_menu_item_names_the_packages(make_window, monkeypatch):
    """Without pillow, imageio and imageio-ffmpeg the item is disabled and its tip gives the pip commands."""
    for module in ("PIL", "imageio", "imageio_ffmpeg"):
        monkeypatch.setitem(sys.modules, module, None)
    window = make_window(DrivenClock())
    run_given_at_once(window)
    action = window.commands.export_animation
    assert not action.isEnabled()
    tip = action.statusTip()
    assert tip.startswith("Cannot export animations: GIF needs the package pillow")
    assert "python -m pip install pillow" in tip and "python -m pip install imageio imageio-ffmpeg" in tip
    assert not window.files.export_animation() and window.files.animation.dialog is None
    assert "Cannot export animations" in window.statusBar().currentMessage()


def test_a_library_gone_when_writing_says_the_pip_command(make_window, out, save_as, qtbot, monkeypatch):
    """A library that fails to import at export time is FILE_ERROR naming python -m pip install; nothing is written."""
    window = make_window(DrivenClock())
    run_given_at_once(window)
    dialog = open_dialog_from_the_menu(window, qtbot)
    for module in ("PIL", "PIL.Image"):
        monkeypatch.setitem(sys.modules, module, None)  # gone since the window started
    save_as(out / "arm.gif")
    with qtbot.waitSignal(window.messages.error_reported) as reported:
        qtbot.mouseClick(dialog.export_button, Qt.MouseButton.LeftButton)
    assert reported.args[0] == "FILE_ERROR" and "python -m pip install pillow" in reported.args[1]
    assert leftovers(out) == []


def test_an_ffmpeg_failing_mid_mp4_leaves_only_the_old_file(make_window, out, save_as, qtbot, monkeypatch):
    """FILE_ERROR naming the frame and ffmpeg's message; the earlier file is unchanged and no temporary is left."""
    from app.files.animation import export

    window = make_window(DrivenClock())
    run_given_at_once(window)
    (out / "arm.mp4").write_bytes(OLD_BYTES)

    def ffmpeg_fails(writer, rgb):
        raise RuntimeError("ffmpeg ended with code 1")

    monkeypatch.setattr(export._Mp4Writer, "append", ffmpeg_fails)
    dialog = open_dialog_from_the_menu(window, qtbot)
    choose(dialog.format_combo, "mp4")
    type_into(qtbot, dialog.width_spin, "320")
    type_into(qtbot, dialog.height_spin, "240")
    save_as(out / "arm.mp4")
    with qtbot.waitSignal(window.messages.error_reported) as reported:
        qtbot.mouseClick(dialog.export_button, Qt.MouseButton.LeftButton)
    assert reported.args[0] == "FILE_ERROR"
    assert "Cannot write frame 1" in reported.args[1] and "ffmpeg ended with code 1" in reported.args[1]
    assert leftovers(out) == ["arm.mp4"] and (out / "arm.mp4").read_bytes() == OLD_BYTES
    assert not window.long_work.busy


def test_an_image_becomes_unpadded_rgb_rows_at_the_chosen_size(qtbot):
    from PySide6.QtGui import QColor, QImage

    from app.files.animation.export import image_to_rgb

    image = QImage(201, 3, QImage.Format.Format_ARGB32)  # 603 bytes of RGB a row: Qt pads it to 604
    image.fill(QColor(255, 255, 255))
    image.setPixelColor(200, 2, QColor(*link_colour(1)))
    rgb = image_to_rgb(image, 201, 3)
    assert rgb.shape == (3, 201, 3) and rgb.dtype == np.uint8
    assert rgb[2, 200].tolist() == list(link_colour(1)) and rgb[2, 199].tolist() == [255, 255, 255]
    assert arm_pixels(rgb) == 1
    # A screen with two device pixels a point grabs twice the size: the frame is scaled to the one chosen.
    assert image_to_rgb(image.scaled(402, 6), 201, 3).shape == (3, 201, 3)


def test_a_canvas_without_a_run_has_no_arm_pixels(qtbot):
    from app.canvas.canvas import ArmCanvas
    from app.files.animation.export import image_to_rgb

    canvas = ArmCanvas(DrivenClock())
    qtbot.addWidget(canvas)
    canvas.resize(320, 240)
    assert arm_pixels(image_to_rgb(canvas.grab().toImage(), 320, 240)) == 0  # so the exports' count is the arm's
