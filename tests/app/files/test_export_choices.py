"""What the exports let a user choose: the folder each dialog starts in, the picture's size, and the caption and δ
plot of animation frames."""

from __future__ import annotations

import os
import shutil
import xml.etree.ElementTree as ElementTree

from PySide6.QtCore import Qt
from PySide6.QtGui import QImage
from PySide6.QtWidgets import QFileDialog

import numpy as np
import pytest
from PIL import Image

from app.files.animation import export as animation_export
from app.files.frame_view import frame_caption
from app.files.frames_export import plan_frames
from app.plots.plots import FIRST_COLOR, SECOND_COLOR
from core.session import RunRecord, replay_run
from tests.app.helpers import DrivenClock, menu_bar_menus, run_given_at_once, type_into


class Dialogs:
    """Every file dialog answered with the next path given for its kind; records the folder each one started in."""

    def __init__(self, monkeypatch) -> None:
        self.started: list[tuple[str, str]] = []
        self.answers: dict[str, str] = {}
        for name in ("getSaveFileName", "getOpenFileName"):
            monkeypatch.setattr(QFileDialog, name, staticmethod(self._file))
        monkeypatch.setattr(QFileDialog, "getExistingDirectory", staticmethod(self._folder))

    def _file(self, parent, title, start, *args, **kwargs):
        # A save dialog proposes a file name in its folder; an open dialog starts in the folder.
        folder = start if os.path.isdir(start) else os.path.dirname(start)
        self.started.append((title, folder))
        return self.answers.get(title, ""), ""

    def _folder(self, parent, title, start, *args, **kwargs):
        self.started.append((title, start))
        return self.answers.get(title, "")

    def last_start(self, title: str) -> str:
        return next(folder for asked, folder in reversed(self.started) if asked == title)


def test_each_dialog_starts_in_the_last_folder_used_for_its_kind(make_window, tmp_path, monkeypatch, qtbot, settings):
    """A kind never used starts where the user went last for any file; each kind then keeps its own folder,
    from one launch to the next."""
    folders = {name: tmp_path / name for name in ("references", "results", "pictures", "frames", "sessions")}
    for folder in folders.values():
        folder.mkdir()
    reference = folders["references"] / "circle.csv"
    reference.write_text("t,x,y\n" + "".join(f"{k * 0.01!r},{1.0 + 0.1 * k * 0.01!r},0.2\n" for k in range(101)))
    dialogs = Dialogs(monkeypatch)
    window = make_window(DrivenClock())
    dialogs.answers["Load reference CSV"] = str(reference)
    window.commands.open_reference.trigger()
    assert dialogs.last_start("Load reference CSV") == str(os.path.expanduser("~"))  # nothing used yet: home
    run_given_at_once(window)
    dialogs.answers["Export results CSV"] = str(folders["results"] / "run.csv")
    window.commands.export_csv.trigger()
    assert dialogs.last_start("Export results CSV") == str(folders["references"])  # where the user went last
    dialogs.answers["Export picture"] = str(folders["pictures"] / "canvas.png")
    window.commands.export_picture.trigger()
    qtbot.mouseClick(window.files.picture.dialog.export_button, Qt.MouseButton.LeftButton)
    assert dialogs.last_start("Export picture") == str(folders["results"])
    assert (folders["pictures"] / "canvas.png").exists()
    window.commands.export_csv.trigger()
    assert dialogs.last_start("Export results CSV") == str(folders["results"])  # its own, not the picture's
    dialogs.answers["Export animation frames into"] = str(folders["frames"])
    window.commands.export_frames.trigger()
    assert dialogs.last_start("Export animation frames into") == str(folders["results"])  # the CSV's, just used
    window.commands.export_animation.trigger()
    dialogs.answers["Export animation"] = str(folders["frames"] / "arm.gif")
    qtbot.mouseClick(window.files.animation.dialog.export_button, Qt.MouseButton.LeftButton)
    assert dialogs.last_start("Export animation") == str(folders["frames"])
    qtbot.waitUntil(lambda: not window.long_work.busy)
    dialogs.answers["Save session"] = str(folders["sessions"] / "kept.json")
    window.commands.save_session.trigger()
    assert dialogs.last_start("Save session") == str(folders["frames"])
    # Each kind again: its own folder.
    window.commands.open_reference.trigger()
    assert dialogs.last_start("Load reference CSV") == str(folders["references"])
    window.commands.export_picture.trigger()
    window.files.picture.dialog.reject()
    window.commands.export_picture.trigger()
    qtbot.mouseClick(window.files.picture.dialog.export_button, Qt.MouseButton.LeftButton)
    assert dialogs.last_start("Export picture") == str(folders["pictures"])
    dialogs.answers.pop("Open session", None)
    window.commands.open_session.trigger()
    assert dialogs.last_start("Open session") == str(folders["sessions"])
    # A folder since removed: its parent.
    shutil.rmtree(folders["pictures"])
    window.commands.export_picture.trigger()
    qtbot.mouseClick(window.files.picture.dialog.export_button, Qt.MouseButton.LeftButton)
    assert dialogs.last_start("Export picture") == str(tmp_path)
    # The next launch remembers them.
    settings.sync()
    again = make_window(DrivenClock())
    run_given_at_once(again)
    again.commands.export_csv.trigger()
    assert dialogs.last_start("Export results CSV") == str(folders["results"])


# ----------------------------------------------------------------------------------------------- picture size


@pytest.fixture
def save_picture_as(monkeypatch):
    def answer(path, selected_filter="Canvas as PNG (*.png)"):
        monkeypatch.setattr(
            QFileDialog, "getSaveFileName", staticmethod(lambda *args, **kwargs: (str(path), selected_filter))
        )

    return answer


def open_picture_dialog(window, qtbot):
    file_menu = menu_bar_menus(window)["&File"]
    action = next(action for action in file_menu.actions() if action.objectName() == "exportPictureAction")
    action.trigger()
    dialog = window.files.picture.dialog
    qtbot.waitExposed(dialog)
    return dialog


def test_a_picture_is_written_at_the_scale_or_the_width_chosen(make_window, tmp_path, save_picture_as, qtbot):
    window = make_window(DrivenClock())
    run_given_at_once(window)
    rect = window.canvas.getPlotItem().sceneBoundingRect()
    screen_width, screen_height = round(rect.width()), round(rect.height())
    dialog = open_picture_dialog(window, qtbot)
    assert dialog.scale_radio.isChecked() and dialog.scale_spin.value() == 1.0  # as on screen at first
    assert f"Canvas: {screen_width} × {screen_height} px" in dialog.size_label.text()
    type_into(qtbot, dialog.scale_spin, "2")
    assert f"Canvas: {2 * screen_width} × {2 * screen_height} px" in dialog.size_label.text()
    save_picture_as(tmp_path / "twice.png")
    qtbot.mouseClick(dialog.export_button, Qt.MouseButton.LeftButton)
    image = QImage(str(tmp_path / "twice.png"))
    assert (image.width(), image.height()) == (2 * screen_width, pytest.approx(2 * screen_height, abs=1))
    assert f"({2 * screen_width} × {2 * screen_height} px)" in window.statusBar().currentMessage()
    # By width: the height keeps the view's proportions.
    dialog = open_picture_dialog(window, qtbot)
    assert dialog.scale_spin.value() == 2.0  # the last choice again
    qtbot.mouseClick(dialog.width_radio, Qt.MouseButton.LeftButton)
    type_into(qtbot, dialog.width_spin, "1500")
    assert dialog.width_radio.isChecked()
    save_picture_as(tmp_path / "wide.png")
    qtbot.mouseClick(dialog.export_button, Qt.MouseButton.LeftButton)
    image = QImage(str(tmp_path / "wide.png"))
    assert image.width() == 1500
    assert image.height() == pytest.approx(1500 * rect.height() / rect.width(), abs=1)
    # SVG at that size too.
    dialog = open_picture_dialog(window, qtbot)
    assert dialog.width_radio.isChecked() and dialog.width_spin.value() == 1500
    save_picture_as(tmp_path / "wide.svg", "Canvas as SVG (*.svg)")
    qtbot.mouseClick(dialog.export_button, Qt.MouseButton.LeftButton)
    view_box = ElementTree.parse(tmp_path / "wide.svg").getroot().get("viewBox").split()
    assert float(view_box[2]) == pytest.approx(1500, abs=1)


def test_a_picture_too_big_is_refused_with_its_size(make_window, tmp_path, save_picture_as, qtbot):
    """Wide enough that the canvas and plots stacked would pass 10,000 px: said in the dialog, refused when chosen."""
    window = make_window(DrivenClock())
    dialog = open_picture_dialog(window, qtbot)
    qtbot.mouseClick(dialog.width_radio, Qt.MouseButton.LeftButton)
    type_into(qtbot, dialog.width_spin, "9800")
    assert "Both: The picture would be 9800 × " in dialog.size_label.text()
    assert "each side must be 16 to 10,000 px" in dialog.size_label.text()
    assert dialog.export_button.isEnabled()  # the canvas alone fits
    save_picture_as(tmp_path / "both.png", "Canvas and time plots as PNG (*.png)")
    qtbot.mouseClick(dialog.export_button, Qt.MouseButton.LeftButton)
    assert not (tmp_path / "both.png").exists()
    assert window.statusBar().currentMessage().startswith("Not exported: The picture would be 9800 × ")


# ----------------------------------------------------------------------------------------------- caption, δ plot


def near(rgb: np.ndarray, colour) -> np.ndarray:
    """Pixels within what GIF's palette leaves of ``colour`` (a QColor)."""
    wanted = np.array([colour.red(), colour.green(), colour.blue()])
    return np.all(np.abs(rgb.astype(int) - wanted) <= 30, axis=-1)


def gif_frames(path) -> list[np.ndarray]:
    with Image.open(path) as image:
        frames = []
        for k in range(image.n_frames):
            image.seek(k)
            frames.append(np.asarray(image.convert("RGB")))
        return frames


def test_animations_get_a_caption_and_a_delta_plot_when_ticked(make_window, tmp_path, monkeypatch, qtbot):
    """Each frame's caption names the run, its law, K and that frame's time; the δ plot beneath grows to it."""
    window = make_window(DrivenClock())
    run_given_at_once(window)
    run = window.model.runs[-1]
    drawn: list[tuple[str, float, float]] = []
    save = animation_export.AnimationExport._save_frame

    def saved(export, canvas, frame):
        view = export._view
        curve_t, _ = view.delta_plot.dx_curve.getData()
        drawn.append((view.caption.text(), float(curve_t[-1]), float(view.delta_plot.cursor.value())))
        save(export, canvas, frame)

    monkeypatch.setattr(animation_export.AnimationExport, "_save_frame", saved)
    window.commands.export_animation.trigger()
    dialog = window.files.animation.dialog
    qtbot.waitExposed(dialog)
    assert dialog.caption_check.isChecked() and not dialog.delta_plot_check.isChecked()  # the defaults
    qtbot.mouseClick(dialog.delta_plot_check, Qt.MouseButton.LeftButton)
    assert dialog.delta_plot_check.isChecked()
    monkeypatch.setattr(
        QFileDialog, "getSaveFileName", staticmethod(lambda *args, **kwargs: (str(tmp_path / "arm.gif"), ""))
    )
    qtbot.mouseClick(dialog.export_button, Qt.MouseButton.LeftButton)
    qtbot.waitUntil(lambda: not window.long_work.busy)
    indices = plan_frames(run.result.t, 15.0, 3000).indices
    times = run.result.t[indices]
    assert [caption for caption, _, _ in drawn] == [frame_caption(run, t) for t in times]
    assert drawn[0][0] == "Run 1  ·  resolved rate  ·  K = 10 s⁻¹  ·  t = -0.100 s"
    assert drawn[-1][0].endswith("t = 1.000 s")
    assert [(end, cursor) for _, end, cursor in drawn] == [(t, t) for t in times]
    frames = gif_frames(tmp_path / "arm.gif")
    height = frames[0].shape[0]
    caption_rows, plot_rows = slice(0, 16), slice(round(0.75 * height), height)
    # The caption's text is dark on white; the δ plot's two curves are in its two colours and grow frame by frame.
    assert all(np.count_nonzero(np.all(frame[caption_rows] < 90, axis=-1)) > 50 for frame in frames)
    curve_pixels = [
        np.count_nonzero(near(frame[plot_rows], FIRST_COLOR) | near(frame[plot_rows], SECOND_COLOR)) for frame in frames
    ]
    assert curve_pixels[-1] > curve_pixels[1] > 0
    # PNG frames follow the animation's last choices.
    monkeypatch.setattr(QFileDialog, "getExistingDirectory", staticmethod(lambda *args, **kwargs: str(tmp_path)))
    window.commands.export_frames.trigger()
    last = sorted(os.listdir(tmp_path / "run1_frames"))[-1]
    png = np.asarray(Image.open(tmp_path / "run1_frames" / last).convert("RGB"))
    rows = slice(round(0.75 * png.shape[0]), png.shape[0])
    assert np.count_nonzero(near(png[rows], FIRST_COLOR)) > 20
    assert (png.shape[1], png.shape[0]) == (window.canvas.width(), window.canvas.height())


def test_unticked_the_frames_show_the_canvas_alone(make_window, tmp_path, monkeypatch, qtbot):
    window = make_window(DrivenClock())
    run_given_at_once(window)
    window.commands.export_animation.trigger()
    dialog = window.files.animation.dialog
    qtbot.mouseClick(dialog.caption_check, Qt.MouseButton.LeftButton)
    assert not dialog.caption_check.isChecked() and not dialog.delta_plot_check.isChecked()
    monkeypatch.setattr(
        QFileDialog, "getSaveFileName", staticmethod(lambda *args, **kwargs: (str(tmp_path / "arm.gif"), ""))
    )
    views = []
    save = animation_export.AnimationExport._save_frame
    monkeypatch.setattr(
        animation_export.AnimationExport,
        "_save_frame",
        lambda export, canvas, frame: views.append(export._view) or save(export, canvas, frame),
    )
    qtbot.mouseClick(dialog.export_button, Qt.MouseButton.LeftButton)
    qtbot.waitUntil(lambda: not window.long_work.busy)
    assert views and views[0].caption is None and views[0].delta_plot is None
    assert views[0].canvas.geometry().height() == 360  # the whole frame
    # A δ plot in a frame too low for it is refused with what to do.
    window.commands.export_animation.trigger()
    dialog = window.files.animation.dialog
    assert not dialog.caption_check.isChecked()  # remembered
    qtbot.mouseClick(dialog.delta_plot_check, Qt.MouseButton.LeftButton)
    dialog.height_spin.setValue(150)
    assert not dialog.export_button.isEnabled() and "at least 200 px high" in dialog.plan_label.text()
    dialog.reject()


def test_the_caption_names_the_law_the_run_was_made_with(make_window):
    record = RunRecord.given(
        "0.6*cos(t)", "0.6*sin(t)", 0.0, 0.5, l1=1.0, l2=0.8, vmax=1.0, h=0.01, gain=25.0, law="dls:0.05"
    )
    window = make_window(DrivenClock())
    run = window.model.runs.add(replay_run(record), record)
    assert frame_caption(run, 0.25) == "Run 1  ·  DLS λ = 0.05 m  ·  K = 25 s⁻¹  ·  t = 0.250 s"
    no_record = window.model.runs.add(replay_run(record))
    assert "DLS λ = 0.05 m" in frame_caption(no_record, 0.0)  # from the result, which records its law too
