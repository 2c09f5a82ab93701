"""Scrubbing a finished run (slider, keys, play at a speed, the plots' cursor), the extra time plots, degrees, and
several runs overlaid in the time plots — driven with real mouse and key events."""

from __future__ import annotations

import math

from PySide6.QtCore import QEvent, QPoint, QPointF, Qt, QTimer
from PySide6.QtGui import QContextMenuEvent, QMouseEvent
from PySide6.QtWidgets import QApplication, QMenu

import numpy as np
import pytest

from app.model.colours import run_colour
from app.plots.plot_panels import Panel
from app.plots.scrubber import SLIDER_STEPS
from tests.app.helpers import DrivenClock, choose


def run_preset(window, qtbot, preset: str = "example1") -> None:
    choose(window.controls.speed_combo, math.inf)
    choose(window.controls.preset_combo, preset)
    with qtbot.waitSignal(window.runner.run_ended, timeout=20_000):
        window.commands.run.trigger()


@pytest.fixture
def clock() -> DrivenClock:
    return DrivenClock()


@pytest.fixture
def scrubbed(make_window, qtbot, clock):
    window = make_window(clock=clock)
    run_preset(window, qtbot)
    return window


def slider_click(window, qtbot, fraction: float) -> None:
    slider = window.scrub_bar.slider
    qtbot.mouseClick(
        slider, Qt.MouseButton.LeftButton, pos=QPoint(round(fraction * slider.width()), slider.height() // 2)
    )


def test_a_finished_run_is_shown_at_its_end_and_the_bar_is_ready(scrubbed):
    window = scrubbed
    run = window.model.focus_run
    playhead = window.model.playhead
    assert playhead.run is run and playhead.index == len(run.result) - 1
    bar = window.scrub_bar
    assert bar.slider.isEnabled() and bar.play_button.isEnabled()
    assert bar.slider.value() == SLIDER_STEPS
    assert bar.time_label.text() == f"t = {run.result.t[-1]:.3f} / {run.result.t[-1]:.3f} s  #{len(run.result)}"


def test_clicking_the_slider_shows_the_run_at_that_time(scrubbed, qtbot):
    """The arm, the target, the plots' cursors and the readouts, at the time where the click lands."""
    window = scrubbed
    result = window.model.focus_run.result
    slider_click(window, qtbot, 0.5)
    playhead = window.model.playhead
    start, end = float(result.t[0]), float(result.t[-1])
    # A click goes where it lands (not a page step): within a slider handle's width of the middle.
    assert abs(playhead.time - (start + end) / 2) < 0.05 * (end - start)
    index = playhead.index
    assert result.t[index] <= playhead.time < result.t[index + 1]
    arm = window.model.focus_run.arm
    x, y = window.canvas.links.getData()
    elbow = arm.elbow_position(float(result.q1[index]))
    tip = arm.forward(float(result.q1[index]), float(result.q2[index]))
    np.testing.assert_allclose(x, [0.0, elbow[0], tip[0]], atol=1e-12)
    np.testing.assert_allclose(y, [0.0, elbow[1], tip[1]], atol=1e-12)
    target_x, target_y = window.canvas.target.getData()
    assert target_x[0] == pytest.approx(float(result.x_ref[index])) and target_y[0] == pytest.approx(
        float(result.y_ref[index])
    )
    for panel in window.time_plots.visible_panels:
        cursor = window.time_plots.panels[panel].cursor
        assert cursor.isVisible() and cursor.value() == pytest.approx(playhead.time)
    assert window.readouts.values["t"] == float(result.t[index])
    assert window.readouts.values["q2"] == float(result.q2[index])
    # The bar names the sample shown, as the readouts and the CSV row do: its time and number (not the time asked
    # for, which may round to the next sample's).
    assert window.scrub_bar.time_label.text() == f"t = {result.t[index]:.3f} / {end:.3f} s  #{index + 1}"
    playhead.seek(float(result.t[index]) + 0.9 * (float(result.t[index + 1]) - float(result.t[index])))
    assert playhead.index == index
    assert window.scrub_bar.time_label.text() == f"t = {result.t[index]:.3f} / {end:.3f} s  #{index + 1}"


def test_keys_step_one_sample_a_hundredth_and_go_to_the_ends(scrubbed, qtbot):
    window = scrubbed
    slider = window.scrub_bar.slider
    n = len(window.model.focus_run.result)
    slider.setFocus()
    qtbot.keyClick(slider, Qt.Key.Key_Home)
    assert window.model.playhead.index == 0
    qtbot.keyClick(slider, Qt.Key.Key_Right)
    assert window.model.playhead.index == 1
    qtbot.keyClick(slider, Qt.Key.Key_Right, Qt.KeyboardModifier.ShiftModifier)
    assert window.model.playhead.index == 1 + round(0.01 * n)
    qtbot.keyClick(slider, Qt.Key.Key_Left)
    assert window.model.playhead.index == round(0.01 * n)
    qtbot.keyClick(slider, Qt.Key.Key_End)
    assert window.model.playhead.index == n - 1
    qtbot.mouseClick(window.scrub_bar.back_button, Qt.MouseButton.LeftButton)
    assert window.model.playhead.index == n - 2


def test_play_moves_at_the_chosen_speed_and_pauses_at_the_end(scrubbed, qtbot, clock):
    window = scrubbed
    bar = window.scrub_bar
    end = float(window.model.focus_run.result.t[-1])
    choose(bar.speed_box, 2.0)
    # From the end, Play starts over.
    qtbot.mouseClick(bar.play_button, Qt.MouseButton.LeftButton)
    start = float(window.model.focus_run.result.t[0])
    assert window.model.playhead.playing and window.model.playhead.time == start
    clock.advance(0.25)
    qtbot.waitUntil(lambda: window.model.playhead.time > start, timeout=2000)
    assert window.model.playhead.time == pytest.approx(start + 0.5)
    clock.advance(end)
    qtbot.waitUntil(lambda: not window.model.playhead.playing, timeout=2000)
    assert window.model.playhead.at_end and bar.play_button.toolTip() == "Play (K)"


def _send_mouse(widget, kind, point: QPoint, button, buttons) -> None:
    event = QMouseEvent(
        kind, QPointF(point), QPointF(widget.mapToGlobal(point)), button, buttons, Qt.KeyboardModifier.NoModifier
    )
    QApplication.sendEvent(widget, event)


def test_dragging_the_plot_cursor_scrubs_the_run(scrubbed, qtbot):
    window = scrubbed
    plots = window.time_plots
    result = window.model.focus_run.result
    start, end = float(result.t[0]), float(result.t[-1])
    at = [start + share * (end - start) for share in (0.2, 0.3, 0.4, 0.5, 0.7)]
    window.model.playhead.seek(at[0])
    qtbot.wait(50)  # painted: the line knows its pixel width, which picks it under the mouse
    plot = plots.error_plot
    y = float(np.mean(plot.viewRange()[1]))

    def pixel(t: float) -> QPoint:
        return plots.mapFromScene(plot.vb.mapViewToScene(QPointF(t, y)))

    viewport = plots.viewport()
    left, right = Qt.MouseButton.LeftButton, Qt.MouseButton.NoButton
    _send_mouse(viewport, QEvent.Type.MouseButtonPress, pixel(at[0]), left, left)
    for t in at[1:]:
        _send_mouse(viewport, QEvent.Type.MouseMove, pixel(t), right, left)
    _send_mouse(viewport, QEvent.Type.MouseButtonRelease, pixel(at[-1]), left, right)
    playhead = window.model.playhead
    width = plot.viewRange()[0][1] - plot.viewRange()[0][0]
    assert playhead.time == pytest.approx(at[-1], abs=3 * width / plot.vb.width())
    assert not plots.panels[Panel.ERROR].cursor.moving
    assert window.readouts.values["t"] == float(result.t[playhead.index])
    assert plots.panels[Panel.ANGLES].cursor.value() == pytest.approx(playhead.time)


def test_rates_singularity_and_speed_plots_show_what_the_run_did(scrubbed):
    """Joint rates, |sin q2| and the tip's speed against vmax, each computed afresh from the run."""
    window = scrubbed
    choice = window.plot_choice
    for panel in (Panel.RATES, Panel.SINGULARITY, Panel.SPEED):
        choice.panel_actions[panel].trigger()
    plots = window.time_plots
    assert plots.visible_panels == tuple(Panel)
    result = window.model.focus_run.result
    (t1, q1_rate), (_, q2_rate) = plots.panel_data(Panel.RATES)
    # Independently: each step's change over its length, at the step's end.
    np.testing.assert_array_equal(t1, result.t[1:])
    np.testing.assert_allclose(
        q1_rate, [(b - a) / 0.001 for a, b in zip(result.q1[:-1], result.q1[1:], strict=True)], rtol=1e-9
    )
    np.testing.assert_allclose(q2_rate, np.diff(result.q2) / np.diff(result.t))
    ((_, sine),) = plots.panel_data(Panel.SINGULARITY)
    np.testing.assert_allclose(sine, [abs(math.sin(q)) for q in result.q2])
    (_, vx), (_, vy) = plots.panel_data(Panel.SPEED)
    np.testing.assert_allclose(vx, np.abs(np.diff(result.x)) / np.diff(result.t))
    line = plots.panels[Panel.SPEED].vmax_lines[0]
    assert line.isVisible() and line.value() == result.vmax
    # The tip of example 1 moves at 0.6 m/s, under vmax = 1.
    assert float(np.max(np.hypot(vx, vy))) == pytest.approx(0.6, rel=1e-3)


def test_degrees_change_the_angle_plots_and_the_readouts(scrubbed):
    window = scrubbed
    window.plot_choice.panel_actions[Panel.RATES].trigger()
    result = window.model.focus_run.result
    window.plot_choice.degrees_action.trigger()
    (_, q1), _ = window.time_plots.panel_data(Panel.ANGLES)
    np.testing.assert_allclose(q1, np.degrees(result.q1))
    (_, q1_rate), _ = window.time_plots.panel_data(Panel.RATES)
    np.testing.assert_allclose(q1_rate, np.degrees(np.diff(result.q1) / np.diff(result.t)))
    assert window.time_plots.joint_plot.getAxis("left").labelText == "q (°)"
    assert window.readouts.value_labels["q1"].text() == f"{math.degrees(result.q1[-1]):.2f}°"
    window.plot_choice.degrees_action.trigger()
    assert window.readouts.value_labels["q1"].text() == f"{result.q1[-1]:.3f} rad"


def test_the_last_plot_cannot_be_unticked(scrubbed):
    window = scrubbed
    actions = window.plot_choice.panel_actions
    actions[Panel.ANGLES].trigger()
    assert window.time_plots.visible_panels == (Panel.ERROR,)
    actions[Panel.ERROR].trigger()
    assert actions[Panel.ERROR].isChecked() and window.time_plots.visible_panels == (Panel.ERROR,)


def test_the_plot_choice_is_kept_for_the_next_launch(make_window, settings):
    window = make_window()
    window.plot_choice.panel_actions[Panel.SPEED].trigger()
    window.plot_choice.panel_actions[Panel.ANGLES].trigger()
    window.plot_choice.degrees_action.trigger()
    window.close()
    again = make_window(window_settings=settings)
    assert again.time_plots.visible_panels == (Panel.ERROR, Panel.SPEED)
    assert again.time_plots.degrees and again.plot_choice.degrees_action.isChecked()


# A popup menu offscreen cannot raise itself or grab the keyboard, and says so; a real screen is silent.
@pytest.mark.qt_log_ignore(r"^This plugin does not support (raise\(\)|grabbing the keyboard|propagateSizeHints\(\))$")
def test_right_click_on_the_plots_offers_the_choice(window, qtbot):
    seen: list[list[str]] = []

    def look_and_close() -> None:
        menu = QApplication.activePopupWidget()
        assert isinstance(menu, QMenu)
        seen.append([action.text() for action in menu.actions() if action.text()])
        menu.close()

    QTimer.singleShot(50, look_and_close)
    viewport = window.time_plots.viewport()
    point = QPoint(viewport.width() // 2, viewport.height() // 2)
    event = QContextMenuEvent(QContextMenuEvent.Reason.Mouse, point, viewport.mapToGlobal(point))
    QApplication.sendEvent(viewport, event)
    qtbot.waitUntil(lambda: bool(seen), timeout=2000)
    assert "Joint rates dq1/dt, dq2/dt" in seen[0] and "Angles in degrees" in seen[0]


def test_several_selected_runs_are_overlaid_each_in_its_colour(make_window, qtbot):
    window = make_window()
    run_preset(window, qtbot, "example1")
    run_preset(window, qtbot, "line")
    table = window.runs_table
    table.selectAll()
    numbers = [run.number for run in window.model.selected_runs]
    assert numbers == [1, 2]
    plots = window.time_plots
    for index, run in enumerate(window.model.selected_runs):
        (t, dx), (_, dy) = plots.panel_data(Panel.ERROR, index)
        np.testing.assert_array_equal(dx, run.result.dx)
        pens = [curve.opts["pen"] for curve in plots.panels[Panel.ERROR].curve_pair(index)]
        assert [pen.color().getRgb()[:3] for pen in pens] == [run_colour(run.number)] * 2
        assert pens[1].style() == Qt.PenStyle.DashLine
    assert "run 1" in plots.run_legend.text and "run 2" in plots.run_legend.text
    assert plots.run_legend.scene() is not None
    # Back to one run: its two curves in the two series colours, no run legend.
    table.selectRow(1)
    assert plots.run_legend.scene() is None
    (_, dx), _ = plots.panel_data(Panel.ERROR, 0)
    np.testing.assert_array_equal(dx, window.model.focus_run.result.dx)
    assert plots.panel_data(Panel.ERROR, 1)[0][0] is None or len(plots.panel_data(Panel.ERROR, 1)[0][0]) == 0


def test_a_new_run_disables_the_bar_until_it_ends(make_window, qtbot):
    window = make_window()
    run_preset(window, qtbot)
    choose(window.controls.speed_combo, 1.0)
    window.commands.run.trigger()
    assert window.model.is_running
    assert not window.scrub_bar.slider.isEnabled()
    window.commands.stop.trigger()
    qtbot.waitUntil(lambda: not window.model.is_running, timeout=5000)
    assert window.scrub_bar.slider.isEnabled()


def test_the_law_terms_follow_the_scrubbed_sample(scrubbed, qtbot):
    from core.law_terms import ARROW_SECONDS, law_terms_at

    window = scrubbed
    window.commands.show_law.trigger()
    overlay = window.canvas.law_overlay
    result = window.model.focus_run.result
    slider_click(window, qtbot, 0.3)
    index = window.model.playhead.index
    assert 0 < index < len(result) - 1
    terms = law_terms_at(result, index)
    x, y = overlay.feed_forward.getData()
    # The arrow starts at the tip of that sample and shows the feed-forward over ARROW_SECONDS.
    assert (x[0], y[0]) == pytest.approx((float(result.x[index]), float(result.y[index])))
    assert (x[1] - x[0], y[1] - y[0]) == pytest.approx(tuple(ARROW_SECONDS * np.asarray(terms.feed_forward)), abs=1e-9)
    qtbot.keyClick(window.scrub_bar.slider, Qt.Key.Key_Right)
    x, _ = overlay.feed_forward.getData()
    assert x[0] == pytest.approx(float(result.x[index + 1]))
