"""Compared runs labelled by what differs among them in the canvas legend, the plots' key and the rows' tooltips, and
each compared run's reference drawn in its colour, the run in focus over the others."""

from __future__ import annotations

import html
import math
import re

from PySide6.QtCore import QPointF, QRectF, QSizeF, Qt
from PySide6.QtGui import QFontMetrics
from PySide6.QtWidgets import QApplication, QFileDialog

import numpy as np

from app.canvas.run_overlays import REFERENCE_LIGHTENING
from app.model.colours import lighter, run_colour
from app.model.texts import tip_lines
from app.model.window import Selection
from core.session import RunRecord, Session, save_session
from tests.app.helpers import choose
from tests.app.plots.test_compare_runs import SIGNALS, click_row, colour_pixels, pen_rgb, run_given

GAINS = (3.0, 10.0, 30.0)
LABELS = ["run 1 · K = 3 1/s", "run 2 · K = 10 1/s", "run 3 · K = 30 1/s"]


def run_at_gains(window, qtbot) -> None:
    """Three runs of the panel's signal, the Gain K field changed between them."""
    choose(window.controls.speed_combo, math.inf)
    for gain in GAINS:
        window.controls.gain_spin.setValue(gain)
        with qtbot.waitSignal(window.runner.run_ended, timeout=10_000):
            window.commands.run.trigger()
    assert window.model.runs.numbers == [1, 2, 3]


def row_tip(window, row: int, column: int) -> str:
    model = window.runs_table.table_model
    return " ".join(tip_lines(model.data(model.index(row, column), Qt.ItemDataRole.ToolTipRole)))


def key_text(window) -> str:
    """The plots' key as plain words."""
    return html.unescape(re.sub("<[^>]+>", "", window.time_plots.run_legend.text))


def test_runs_at_three_gains_are_labelled_by_their_gain(make_window, qtbot):
    window = make_window()
    run_at_gains(window, qtbot)
    click_row(qtbot, window, 0)
    click_row(qtbot, window, 1, Qt.KeyboardModifier.ControlModifier)
    click_row(qtbot, window, 2, Qt.KeyboardModifier.ControlModifier)
    assert window.model.selection.numbers == (1, 2, 3)
    assert window.canvas.overlays.legend_texts() == LABELS
    assert all(label in key_text(window) for label in LABELS)
    for row, label in enumerate(LABELS):
        assert row_tip(window, row, 0).startswith(label), row
        assert row_tip(window, row, 2).startswith(f"{label}: rk4, h = 0.001 s"), row

    # Two of them: still told apart by their gain.
    click_row(qtbot, window, 1, Qt.KeyboardModifier.ControlModifier)
    assert window.canvas.overlays.legend_texts() == [LABELS[0], LABELS[2]]
    # A run alone is its number, as before.
    click_row(qtbot, window, 1)
    assert window.model.selection.numbers == (2,)
    assert not window.canvas.overlays.legend.isVisible()
    assert row_tip(window, 1, 0) == "Run 2 is drawn in orange"
    assert row_tip(window, 0, 0) == "Run 1 is drawn in blue"


def open_runs(window, qtbot, tmp_path, monkeypatch, runs: tuple[RunRecord, ...]) -> None:
    """Open a session of these runs, as File → Open session… does."""
    save_session(tmp_path / "runs.json", Session(runs=runs))
    monkeypatch.setattr(QFileDialog, "getOpenFileName", staticmethod(lambda *a, **k: (str(tmp_path / "runs.json"), "")))
    window.commands.open_session.trigger()
    qtbot.waitUntil(lambda: not window.long_work.busy and len(window.model.runs) == len(runs), timeout=10_000)


def test_runs_of_other_laws_are_labelled_by_law_and_parameter(make_window, qtbot, tmp_path, monkeypatch):
    window = make_window()
    runs = tuple(
        RunRecord.given("0.6*cos(t)", "0.6*sin(t)", 0.0, 0.5, l1=1.0, l2=0.8, vmax=1.0, h=0.001, law=law)
        for law in ("resolved-rate", "dls:0.05", "transpose:20")
    )
    open_runs(window, qtbot, tmp_path, monkeypatch, runs)
    click_row(qtbot, window, 0)
    click_row(qtbot, window, 1, Qt.KeyboardModifier.ShiftModifier)
    labels = ["run 1 · resolved rate", "run 2 · DLS λ = 0.05 m"]
    assert window.canvas.overlays.legend_texts() == labels
    assert all(label in key_text(window) for label in labels)
    assert row_tip(window, 1, 0).startswith(labels[1])
    click_row(qtbot, window, 2, Qt.KeyboardModifier.ControlModifier)
    assert window.canvas.overlays.legend_texts()[2] == "run 3 · transpose α = 20"


def test_long_labels_wrap_in_the_plots_key(make_window, qtbot, tmp_path, monkeypatch):
    window = make_window()
    window.resize(1024, 640)
    runs = tuple(
        RunRecord.given("0.6*cos(t)", "0.6*sin(t)", 0.0, 0.5, l1=1.0, l2=0.8, vmax=1.0, h=h, gain=gain, law=law)
        for law, gain, h in (("resolved-rate", 3, 0.001), ("dls:0.05", 10, 0.002), ("dls:0.1", 30, 0.0025))
    )
    open_runs(window, qtbot, tmp_path, monkeypatch, runs)
    window.runs_table.selectAll()
    labels = window.canvas.overlays.legend_texts()
    assert labels[2] == "run 3 · DLS λ = 0.1 m · K = 30 1/s · h = 0.0025 s"
    plots = window.time_plots
    QApplication.processEvents()
    assert all(label in key_text(window) for label in labels)
    # Wider than the plots on one line: wrapped, and every plot ends inside the view.
    key = plots.run_legend
    assert key.item.boundingRect().height() > 1.5 * QFontMetrics(key.item.font()).height()
    for panel in plots.visible_panels:
        plot = plots.panels[panel].plot
        assert plot.mapRectToScene(plot.boundingRect()).right() <= plots.viewport().width(), panel


def test_each_reference_in_its_runs_colour_the_focus_on_top(make_window, qtbot):
    window = make_window()
    for x_expr in SIGNALS:
        run_given(window, qtbot, x_expr)
    canvas = window.canvas
    overlays = canvas.overlays
    # One run alone: its reference in the canvas's red, as the original draws references.
    click_row(qtbot, window, 0)
    assert overlays.reference_of(1) is canvas.run_references and pen_rgb(canvas.run_references) == (220, 20, 20)

    click_row(qtbot, window, 1, Qt.KeyboardModifier.ControlModifier)
    click_row(qtbot, window, 2, Qt.KeyboardModifier.ControlModifier)
    assert window.model.selection.focus == 3
    bands = {number: lighter(run_colour(number), REFERENCE_LIGHTENING) for number in (1, 2, 3)}
    for number in (1, 2, 3):
        reference = overlays.reference_of(number)
        assert pen_rgb(reference) == bands[number]
        x, _ = reference.getData()
        np.testing.assert_array_equal(x, window.model.runs.by_number(number).path[0])
    # The run in focus draws with the canvas's own items, over the others' references and traces.
    drawn = {number: (trace, links) for number, trace, links in overlays.drawn()}
    assert overlays.reference_of(3) is canvas.run_references
    others = [item for number in (1, 2) for item in (overlays.reference_of(number), drawn[number][0])]
    assert canvas.run_references.zValue() > max(item.zValue() for item in others)
    assert canvas.trace.zValue() > canvas.run_references.zValue()
    # As painted: every band in its colour, the panel's red preview hidden under run 1's (the same signal's).
    image = canvas.viewport().grab().toImage()
    everywhere = QRectF(image.rect())
    for number, band in bands.items():
        assert colour_pixels(image, everywhere, band) >= 50, number
    # (The red dot marking the reference point at the scrubbed time aside.)
    (target_x,), (target_y,) = canvas.target.getData()
    dot = QRectF(QPointF(canvas.viewport_point(float(target_x), float(target_y))), QSizeF(0, 0)).adjusted(-8, -8, 8, 8)
    red = (220, 20, 20)
    assert colour_pixels(image, dot, red) > 0
    assert colour_pixels(image, everywhere, red) - colour_pixels(image, dot, red) < 5

    # Another run in focus comes on top, its reference in its colour.
    click_row(qtbot, window, 0, Qt.KeyboardModifier.ControlModifier)  # run 1 out
    click_row(qtbot, window, 0, Qt.KeyboardModifier.ControlModifier)  # and back in, in focus
    assert window.model.selection.focus == 1
    assert overlays.reference_of(1) is canvas.run_references and pen_rgb(canvas.run_references) == bands[1]
    assert pen_rgb(overlays.reference_of(3)) == bands[3]
    # Ctrl+↓ moves the focus through the selection, and the run it reaches comes on top.
    qtbot.keyClick(window.runs_table, Qt.Key.Key_Down, Qt.KeyboardModifier.ControlModifier)
    assert window.model.selection == Selection((1, 2, 3), 2)
    assert overlays.reference_of(2) is canvas.run_references and pen_rgb(canvas.run_references) == bands[2]


def test_on_one_path_the_focus_runs_reference_shows(make_window, qtbot):
    window = make_window()
    run_at_gains(window, qtbot)
    window.runs_table.selectAll()
    focus = window.model.selection.focus
    image = window.canvas.viewport().grab().toImage()
    everywhere = QRectF(image.rect())
    # The three follow one path: only the band of the run in focus shows along it.
    counts = {n: colour_pixels(image, everywhere, lighter(run_colour(n), REFERENCE_LIGHTENING)) for n in (1, 2, 3)}
    assert counts[focus] >= 50 and all(counts[n] < counts[focus] / 10 for n in counts if n != focus), counts
