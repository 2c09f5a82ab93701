"""Readouts of t, q1, q2, |δ| and |sin q2|; the singular bands on the canvas; File → Export picture… as PNG and SVG."""

from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ElementTree

from PySide6.QtCore import QPointF, Qt
from PySide6.QtGui import QImage
from PySide6.QtWidgets import QFileDialog

import pytest

from app.files.picture_export import PICTURE_FILTERS
from tests.app.helpers import DrivenClock, choose, drag_to, press, release, run_given_at_once

FRAME = 1 / 60
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def shown(window) -> dict[str, str]:
    return {key: label.text() for key, label in window.readouts.value_labels.items()}


def test_the_readout_shows_the_last_sample_of_the_selected_run(make_window):
    window = make_window(DrivenClock())
    panel = window.findChild(type(window.readouts), "readoutPanel")
    assert panel is window.readouts
    assert set(shown(window).values()) == {"—"}
    run_given_at_once(window)  # Example 1: the circle r = 0.6 up to t = 1 s
    result = window.runs_table.table_model.run(0).result
    values = window.readouts.values
    assert values["t"] == result.t[-1] == pytest.approx(1.0)
    assert values["q1"] == result.q1[-1] and values["q2"] == result.q2[-1]
    assert values["error"] == pytest.approx(math.hypot(result.dx[-1], result.dy[-1]))
    assert values["conditioning"] == pytest.approx(abs(math.sin(result.q2[-1])))
    text = shown(window)
    assert text["t"] == "1.000 s"
    assert text["q1"] == f"{result.q1[-1]:.3f} rad" and text["q2"] == f"{result.q2[-1]:.3f} rad"
    assert text["conditioning"] == f"{abs(math.sin(result.q2[-1])):.3f}"
    window.runs_table.clearSelection()
    assert set(shown(window).values()) == {"—"}


def test_the_readout_follows_a_live_run_frame_by_frame(make_window):
    clock = DrivenClock()
    window = make_window(clock)
    choose(window.controls.mode_combo, "ONLINE")
    press(window.canvas, 1.0, 0.0)
    for k in range(1, 20):
        clock.advance(FRAME)
        drag_to(window.canvas, 1.0, 0.005 * k)
        window.runner.tick()
        latest = window.runner.job.simulator.latest()
        assert window.readouts.values["t"] == pytest.approx(latest[0])
        assert window.readouts.values["q2"] == latest[2]
    release(window.canvas, 1.0, 0.095)


def test_poor_conditioning_is_shown_near_the_outer_edge(make_window):
    window = make_window(DrivenClock())
    arm = window.canvas.arm
    window.readouts.show_sample(arm, 0.0, 0.0, 0.05, 0.0, 0.0)
    assert "bold" in window.readouts.value_labels["conditioning"].styleSheet()
    window.readouts.show_sample(arm, 0.0, 0.0, 1.5, 0.0, 0.0)
    assert "bold" not in window.readouts.value_labels["conditioning"].styleSheet()


def test_the_canvas_shades_the_ring_near_its_singular_edges(make_window):
    window = make_window(DrivenClock())
    light, strong = (band.path() for band in window.canvas.singular_band_items)
    # l1 = 1, l2 = 0.8: |sin q2| < 0.2 beyond r = 1.791 and inside r = 0.269; < 0.5 beyond 1.739, inside 0.564.
    assert strong.contains(QPointF(1.795, 0.0)) and strong.contains(QPointF(0.0, -0.25))
    assert not strong.contains(QPointF(1.785, 0.0)) and not strong.contains(QPointF(0.3, 0.0))
    assert light.contains(QPointF(1.75, 0.0)) and light.contains(QPointF(-0.5, 0.0))
    assert not light.contains(QPointF(1.2, 0.0)) and not light.contains(QPointF(1.85, 0.0))
    assert not light.contains(QPointF(0.1, 0.0))  # the hole in the middle is outside the ring
    window.controls.l2_spin.setValue(0.5)
    light = window.canvas.singular_band_items[0].path()
    assert not light.contains(QPointF(1.74, 0.0)) and light.contains(QPointF(1.49, 0.0))


def export_through_the_dialog(window, qtbot) -> bool:
    """File → Export picture…, then the size dialog's Export… clicked; True when the picture was written."""
    window.commands.export_picture.trigger()
    dialog = window.files.picture.dialog
    qtbot.waitExposed(dialog)
    qtbot.mouseClick(dialog.export_button, Qt.MouseButton.LeftButton)
    return window.files.picture.last_ok


@pytest.fixture
def answer_save_dialog(monkeypatch):
    def answer(path, selected_filter):
        monkeypatch.setattr(
            QFileDialog, "getSaveFileName", staticmethod(lambda *args, **kwargs: (str(path), selected_filter))
        )

    return answer


def test_export_picture_writes_a_png_of_the_canvas(make_window, tmp_path, answer_save_dialog, qtbot):
    window = make_window(DrivenClock())
    run_given_at_once(window)
    action = window.findChild(type(window.commands.export_picture), "exportPictureAction")
    assert action is window.commands.export_picture
    path = tmp_path / "canvas.png"
    answer_save_dialog(path, "Canvas as PNG (*.png)")
    assert export_through_the_dialog(window, qtbot)
    assert path.read_bytes()[:8] == PNG_SIGNATURE
    image = QImage(str(path))
    assert image.width() == window.canvas.getPlotItem().boundingRect().width() // 1 or image.width() > 100
    assert str(path) in window.statusBar().currentMessage()
    assert [name for name in os.listdir(tmp_path) if name.endswith(".tmp")] == []


def test_export_picture_writes_the_plots_as_svg_and_both_as_png(make_window, tmp_path, answer_save_dialog, qtbot):
    """A name without a suffix takes the filter's format, and a suffix given wins over the filter."""
    window = make_window(DrivenClock())
    run_given_at_once(window)
    svg = tmp_path / "plots.svg"
    answer_save_dialog(svg, "Time plots as SVG (*.svg)")
    assert export_through_the_dialog(window, qtbot)
    root = ElementTree.parse(svg).getroot()
    assert root.tag.endswith("svg")
    assert len(list(root.iter())) > 20
    both = tmp_path / "both"  # no suffix: the filter's format is added
    answer_save_dialog(both, "Canvas and time plots as PNG (*.png)")
    assert export_through_the_dialog(window, qtbot)
    written = tmp_path / "both.png"
    assert written.read_bytes()[:8] == PNG_SIGNATURE
    canvas_height = window.canvas.getPlotItem().sceneBoundingRect().height()
    assert QImage(str(written)).height() > canvas_height
    canvas_svg = tmp_path / "canvas.svg"
    answer_save_dialog(canvas_svg, "Canvas as PNG (*.png)")  # the suffix wins over the filter
    assert export_through_the_dialog(window, qtbot)
    assert ElementTree.parse(canvas_svg).getroot().tag.endswith("svg")


def test_a_failed_picture_export_keeps_the_old_file(make_window, tmp_path, answer_save_dialog, monkeypatch, qtbot):
    """FILE_ERROR with no temporary left; a missing folder is FILE_ERROR too, never a traceback."""
    window = make_window(DrivenClock())
    path = tmp_path / "picture.png"
    path.write_bytes(b"an older picture")

    def refuse(source, target):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(os, "replace", refuse)
    answer_save_dialog(path, "Canvas as PNG (*.png)")
    with qtbot.waitSignal(window.messages.error_reported) as reported:
        assert not export_through_the_dialog(window, qtbot)
    assert reported.args[0] == "FILE_ERROR"
    assert "Nothing was overwritten" in reported.args[1]
    assert path.read_bytes() == b"an older picture"
    assert [name for name in os.listdir(tmp_path) if name.endswith(".tmp")] == []
    # A folder that does not exist: FILE_ERROR too, never a traceback.
    answer_save_dialog(tmp_path / "missing" / "picture.svg", "Canvas as SVG (*.svg)")
    with qtbot.waitSignal(window.messages.error_reported) as reported:
        assert not export_through_the_dialog(window, qtbot)
    assert reported.args[0] == "FILE_ERROR"


def test_every_picture_filter_is_offered(make_window, monkeypatch, qtbot):
    window = make_window(DrivenClock())
    offered = []

    def record(parent, title, folder, filters, *args, **kwargs):
        offered.append(filters)
        return "", ""

    monkeypatch.setattr(QFileDialog, "getSaveFileName", staticmethod(record))
    assert not export_through_the_dialog(window, qtbot)
    assert offered[0].split(";;") == list(PICTURE_FILTERS)
