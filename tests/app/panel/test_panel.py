"""The side panel, menus and settings: names, units, field validation, the ring, persistence."""

from __future__ import annotations

import math

from PySide6.QtCore import Qt
from PySide6.QtGui import QKeySequence
from PySide6.QtWidgets import QComboBox, QDoubleSpinBox, QLineEdit, QMainWindow, QPushButton, QScrollArea

import numpy as np
import pytest

from app.model.parameters import PRESETS_BY_KEY
from app.window.main_window import MainWindow
from tests.app.helpers import choose, tip_text

FIELDS = {
    "l1Spin": " m",
    "l2Spin": " m",
    "vmaxSpin": " m/s",
    "hStepSpin": " s",
    "gainSpin": " 1/s",
    "tminSpin": " s",
    "tmaxSpin": " s",
}


def test_widgets_have_the_issues_names_units_tips_and_item_data(window):
    assert isinstance(window, QMainWindow) and window.objectName() == "mainWindow"
    assert window.findChild(object, "armCanvas") is window.canvas
    assert window.findChild(object, "timePlots") is window.time_plots
    assert window.findChild(object, "runsTable") is window.runs_table
    for name, unit in FIELDS.items():
        spin = window.findChild(QDoubleSpinBox, name)
        assert spin is not None, name
        assert spin.suffix() == unit
        assert spin.toolTip()
    assert window.findChild(QDoubleSpinBox, "hStepSpin").minimum() == pytest.approx(1e-5)
    for name in ("xExprEdit", "yExprEdit"):
        assert window.findChild(QLineEdit, name).toolTip()
    combos = {
        "modeCombo": ["OFFLINE_GIVEN", "OFFLINE_MANUAL", "ONLINE"],
        "plotModeCombo": ["NO_PLOT", "PLOT_NO_LINKS", "PLOT_WITH_LINKS"],
        "solverCombo": ["rk4", "euler"],
        "elbowCombo": ["up", "down"],
    }
    for name, data in combos.items():
        combo = window.findChild(QComboBox, name)
        assert [combo.itemData(i) for i in range(combo.count())] == data
        assert combo.toolTip()
    mode_combo = window.findChild(QComboBox, "modeCombo")
    assert [mode_combo.itemText(i) for i in range(3)] == ["Given signal", "Draw, then simulate", "Live follow"]
    plot_combo = window.findChild(QComboBox, "plotModeCombo")
    assert [plot_combo.itemText(i) for i in range(3)] == ["No plot", "Trace only", "Trace and links"]
    speed_combo = window.findChild(QComboBox, "speedCombo")
    assert [speed_combo.itemText(i) for i in range(5)] == ["0.25×", "1×", "2×", "5×", "As fast as possible"]
    preset_combo = window.findChild(QComboBox, "presetCombo")
    assert preset_combo.count() >= 5  # Custom and the four presets
    for name in ("runButton", "stopButton", "clearButton", "pauseButton"):
        assert window.findChild(QPushButton, name).toolTip()
    shortcuts = {
        "runAction": "F5",
        "stopAction": "Esc",
        "pauseAction": "Space",
        "exportCsvAction": "Ctrl+E",
        "quitAction": "Ctrl+Q",
    }
    for name, keys in shortcuts.items():
        assert window.findChild(object, name).shortcut() == QKeySequence(keys), name
    assert window.findChild(object, "openReferenceAction") is window.commands.open_reference
    menus = [action.text() for action in window.menuBar().actions()]
    assert menus == ["&File", "&Edit", "&Simulation", "&View", "&Help"]


def test_no_plot_is_disabled_in_live_follow(window):
    plot_combo = window.controls.plot_mode_combo
    choose(plot_combo, "NO_PLOT")
    choose(window.controls.mode_combo, "ONLINE")
    no_plot = plot_combo.model().item(plot_combo.findData("NO_PLOT"))
    assert not no_plot.isEnabled()
    assert plot_combo.currentData() != "NO_PLOT"
    choose(window.controls.mode_combo, "OFFLINE_GIVEN")
    assert no_plot.isEnabled()


def test_changing_l1_redraws_the_ring_at_once(window):
    canvas = window.canvas

    def radius(item) -> float:
        x, y = item.getData()
        return float(np.max(np.hypot(x, y)))

    assert radius(canvas.outer_circle) == pytest.approx(1.8)
    assert radius(canvas.inner_circle) == pytest.approx(0.2)
    window.controls.l1_spin.setValue(1.5)
    assert radius(canvas.outer_circle) == pytest.approx(2.3)
    assert radius(canvas.inner_circle) == pytest.approx(0.7)
    x_range, y_range = canvas.getPlotItem().getViewBox().viewRange()
    assert min(x_range[1], y_range[1]) > 2.3
    # Equal links: one circle only.
    window.controls.l1_spin.setValue(0.8)
    assert not canvas.inner_circle.isVisible()
    assert radius(canvas.outer_circle) == pytest.approx(1.6)


def test_invalid_fields_are_marked_and_disable_run_until_fixed(window):
    controls = window.controls
    assert window.commands.run.isEnabled() and controls.run_button.isEnabled()
    controls.x_edit.setText("0.6*cos(t")
    assert not window.commands.run.isEnabled() and not controls.run_button.isEnabled()
    assert controls.x_edit.property("invalid") is True
    assert "EXPRESSION" not in tip_text(controls.x_edit)  # the reason, in words
    assert "not a valid formula" in tip_text(controls.x_edit)
    assert "#d00000" in controls.x_edit.styleSheet()  # the red frame
    controls.y_edit.setText("__import__('os').system('touch pwned')")
    assert controls.y_edit.property("invalid") is True
    assert "not an allowed function" in tip_text(controls.y_edit)
    controls.x_edit.setText("0.6*cos(t)")
    controls.y_edit.setText("0.6*sin(t)")
    assert window.commands.run.isEnabled()
    assert controls.x_edit.property("invalid") is False and controls.x_edit.styleSheet() == ""

    controls.tmax_spin.setValue(-1.0)
    assert controls.tmax_spin.property("invalid") is True
    assert "tmax" in tip_text(controls.tmax_spin)
    assert not window.commands.run.isEnabled()
    controls.tmax_spin.setValue(1.0)
    assert window.commands.run.isEnabled()

    controls.y_edit.setText("log(t)")  # log of negative times: not finite
    assert controls.y_edit.property("invalid") is True
    assert "not finite" in tip_text(controls.y_edit)
    assert not window.commands.run.isEnabled()
    window.model.run()  # Run through the menu path is refused too
    assert window.runs_table.table_model.rowCount() == 0 and not window.runner.is_running


def test_presets_fill_the_signal_and_the_reports_parameters(window):
    controls = window.controls
    choose(controls.preset_combo, "benchmark")
    parameters = controls.parameters()
    preset = PRESETS_BY_KEY["benchmark"]
    assert (parameters.x_expr, parameters.y_expr) == (preset.x_expr, preset.y_expr)
    assert (parameters.tmin, parameters.tmax, parameters.h, parameters.vmax) == (0.0, 6.0, 0.001, 100.0)
    x, _ = window.canvas.pending_references.getData()
    assert len(x) == 6001
    # Editing a formula turns the preset into a custom signal.
    controls.x_edit.setText("0.7*cos(10*t) + 0.01")
    assert controls.preset_key == "custom"
    for key in ("example1", "figure8", "line"):
        choose(controls.preset_combo, key)
        assert window.commands.run.isEnabled(), key
        assert "⚠" not in controls.reference_info.text(), key


def test_parameters_and_layout_persist_between_launches(make_window, settings):
    first = make_window()
    controls = first.controls
    choose(controls.preset_combo, "figure8")
    controls.l2_spin.setValue(0.7)
    controls.gain_spin.setValue(25.0)
    choose(controls.solver_combo, "euler")
    choose(controls.elbow_combo, "down")
    choose(controls.speed_combo, math.inf)
    choose(controls.mode_combo, "OFFLINE_MANUAL")
    first.resize(1100, 800)
    first.close()

    second = make_window(window_settings=settings)
    parameters = second.controls.parameters()
    assert parameters.l2 == 0.7 and parameters.gain == 25.0
    assert (parameters.solver, parameters.elbow, parameters.mode) == ("euler", "down", "OFFLINE_MANUAL")
    assert parameters.speed == math.inf
    assert parameters.x_expr == PRESETS_BY_KEY["figure8"].x_expr
    assert second.controls.preset_key == "figure8"
    assert second.canvas.arm.l2 == 0.7
    assert settings.contains("window/state") and settings.contains("window/geometry")


def test_a_window_without_saved_settings_starts_with_example_1(make_window, tmp_path):
    from PySide6.QtCore import QSettings

    fresh = QSettings(str(tmp_path / "fresh.ini"), QSettings.Format.IniFormat)
    window = make_window(window_settings=fresh)
    parameters = window.controls.parameters()
    assert (parameters.x_expr, parameters.tmin, parameters.tmax, parameters.vmax) == ("0.6*cos(t)", -0.1, 1.0, 1.0)
    assert isinstance(window, MainWindow)


def wheel(widget, notches: int = -1) -> bool:
    """One turn of the mouse wheel over the middle of ``widget`` (negative: towards the user); True if it took it.

    Qt passes an ignored wheel event from a real device on to the parent (the panel's scroll
    area); one sent from a test stops at the widget, so the tests look at whether it was taken.
    """
    from PySide6.QtCore import QPoint, QPointF
    from PySide6.QtGui import QWheelEvent
    from PySide6.QtWidgets import QApplication

    centre = QPointF(widget.rect().center())
    event = QWheelEvent(
        centre,
        QPointF(widget.mapToGlobal(centre.toPoint())),
        QPoint(0, 0),
        QPoint(0, 120 * notches),
        Qt.MouseButton.NoButton,
        Qt.KeyboardModifier.NoModifier,
        Qt.ScrollPhase.NoScrollPhase,
        False,
    )
    QApplication.sendEvent(widget, event)
    return event.isAccepted()


def test_the_wheel_scrolls_the_panel_past_unfocused_fields(window, qtbot):
    """Seen: scrolling the panel over Preset switched Example 1 to Straight line; over gain K, 10 became 7."""
    window.resize(1024, 640)
    controls = window.controls
    scroll = controls.findChild(QScrollArea)
    assert scroll.verticalScrollBar().maximum() > 0  # the panel does scroll at this size
    before = controls.parameters()
    fields = [controls.preset_combo, controls.gain_spin, controls.solver_combo, controls.h_spin, controls.mode_combo]
    for field in fields:
        assert not field.hasFocus()
        assert wheel(field) is False, field.objectName()  # not taken: Qt hands it to the scroll area
        assert wheel(field, notches=1) is False, field.objectName()
    assert controls.parameters() == before and controls.preset_combo.currentData() == "example1"
    # What the scroll area does with it: it scrolls.
    assert wheel(scroll.viewport()) is True and scroll.verticalScrollBar().value() > 0

    # Clicked into (it has focus), the field takes the wheel as before.
    qtbot.mouseClick(controls.gain_spin, Qt.MouseButton.LeftButton)
    controls.gain_spin.setFocus()
    assert wheel(controls.gain_spin, notches=1) is True
    assert controls.gain_spin.value() == before.gain + 1.0
