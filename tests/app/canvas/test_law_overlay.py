"""Show the law's terms: the toggle (button, menu, kept across launches) and the arrows and the ellipse it draws."""

from __future__ import annotations

import math

from PySide6.QtCore import Qt
from PySide6.QtWidgets import QComboBox

import numpy as np
import pytest

import core
from app.canvas.law_overlay import ARROW_SECONDS, ELLIPSE_RADIANS, SETTINGS_KEY, UNAVAILABLE
from app.model import Run
from core.law_terms import law_terms_at
from tests.app.helpers import DrivenClock, choose, curve_length, drag_to, press, release

FRAME = 1 / 60
GAIN = 10.0


def click_toggle(qtbot, window) -> None:
    """Click the tool button on the canvas, as a user would."""
    button = window.law_toggle.button
    assert button.isVisible() and window.canvas.rect().contains(button.geometry())
    qtbot.mouseClick(button, Qt.MouseButton.LeftButton)


def arrow(item) -> tuple[np.ndarray, np.ndarray]:
    """The start and the end of an arrow's shaft (its first two points)."""
    xs, ys = item.getData()
    assert xs is not None and len(xs) == 9  # shaft, then two strokes of the head, NaN-separated
    return np.array([xs[0], ys[0]]), np.array([xs[1], ys[1]])


def check_ellipse(item, arm: core.Arm, q1: float, q2: float, tip: np.ndarray) -> None:
    """The drawn ellipse is J Jᵀ's at (q1, q2) around the tip, scaled to ELLIPSE_RADIANS: computed here by eigenvalues."""
    xs, ys = item.getData()
    offsets = np.stack((xs - tip[0], ys - tip[1]))
    jacobian = arm.jacobian(q1, q2)
    form = jacobian @ jacobian.T
    np.testing.assert_allclose(
        np.einsum("in,ij,jn->n", offsets, np.linalg.inv(form), offsets), ELLIPSE_RADIANS**2, rtol=1e-9
    )
    semi_axes = np.sqrt(np.linalg.eigvalsh(form))[::-1]
    radius = np.hypot(*offsets)
    assert radius.max() == pytest.approx(ELLIPSE_RADIANS * semi_axes[0], rel=1e-3)
    assert radius.min() == pytest.approx(ELLIPSE_RADIANS * semi_axes[1], rel=1e-3)


def run_example(window, qtbot) -> Run:
    choose(window.controls.preset_combo, "example1")
    choose(window.controls.speed_combo, math.inf)
    with qtbot.waitSignal(window.runner.run_ended, timeout=10_000):
        qtbot.mouseClick(window.controls.run_button, Qt.MouseButton.LeftButton)
    return window.model.runs[len(window.model.runs) - 1]


def test_the_button_toggles_the_terms_at_a_finished_runs_end(window, qtbot, settings):
    """The arrows and the ellipse at the last sample, and the legend; the choice goes to the settings."""
    overlay = window.canvas.law_overlay
    action = window.commands.show_law
    assert not action.isChecked() and not overlay.enabled
    run = run_example(window, qtbot)
    assert not any(item.isVisible() for item in overlay.items) and not overlay.legend.isVisible()

    click_toggle(qtbot, window)
    assert action.isChecked() and window.law_toggle.button.isChecked() and overlay.enabled
    assert str(settings.value(SETTINGS_KEY)) == "true"
    result, arm = run.result, core.Arm(1.0, 0.8)
    tip = np.array([result.x[-1], result.y[-1]])
    # What the simulator fed forward at the end: the reference's backward difference there.
    reference = core.Reference.from_expression("0.6*cos(t)", "0.6*sin(t)", -0.1, 1.0, 0.001)
    feed = np.array([reference.vx[-1], reference.vy[-1]])
    start, end = arrow(overlay.feed_forward)
    assert start == pytest.approx(tip) and end - start == pytest.approx(ARROW_SECONDS * feed, abs=1e-9)
    assert math.hypot(*feed) == pytest.approx(0.6, rel=1e-3)  # the circle's speed, tangent to it
    assert np.dot(feed, tip) == pytest.approx(0.0, abs=1e-3)
    start, end = arrow(overlay.correction)
    assert end - start == pytest.approx(-GAIN * ARROW_SECONDS * np.array([result.dx[-1], result.dy[-1]]), rel=1e-9)
    check_ellipse(overlay.ellipse, arm, float(result.q1[-1]), float(result.q2[-1]), tip)
    assert overlay.legend.isVisible()
    assert overlay.label_text(overlay.feed_forward) == "ẋ* feed-forward: 0.6 m/s"

    click_toggle(qtbot, window)
    assert not action.isChecked() and not overlay.enabled
    assert not any(item.isVisible() for item in overlay.items) and not overlay.legend.isVisible()
    assert all(curve_length(item) == 0 for item in overlay.items)
    assert str(settings.value(SETTINGS_KEY)) == "false"


def test_the_terms_follow_every_frame_of_a_run_at_1x(make_window):
    clock = DrivenClock()
    window = make_window(clock)
    window.commands.show_law.trigger()  # View → Show the law's terms
    choose(window.controls.preset_combo, "line")
    choose(window.controls.speed_combo, 1.0)
    window.commands.run.trigger()
    overlay, simulator = window.canvas.law_overlay, window.runner.job.simulator
    arm = core.Arm(1.0, 0.8)
    for _ in range(5):
        clock.advance(FRAME)
        window.runner.tick()
        j = len(simulator) - 1
        assert j > 0
        row = simulator.rows(j, j + 1)[0]
        tip = row[3:5]
        start, end = arrow(overlay.feed_forward)
        # The straight line's speed, (0.25, -0.4) m/s: what the next step feeds forward.
        assert start == pytest.approx(tip) and end - start == pytest.approx(ARROW_SECONDS * np.array([0.25, -0.4]))
        start, end = arrow(overlay.correction)
        assert end - start == pytest.approx(-GAIN * ARROW_SECONDS * row[5:7], rel=1e-9)
        check_ellipse(overlay.ellipse, arm, row[1], row[2], tip)
    window.commands.stop.trigger()


def test_a_fast_live_drag_shows_the_feed_forward_clipped_to_vmax(make_window):
    """And a correction pulling back towards the cursor that left the tip behind."""
    clock = DrivenClock()
    window = make_window(clock)
    window.controls.mode_combo.setCurrentIndex(window.controls.mode_combo.findData("ONLINE"))
    window.controls.vmax_spin.setValue(1.0)
    window.commands.show_law.trigger()
    overlay, canvas = window.canvas.law_overlay, window.canvas
    press(canvas, 0.8, 0.0)
    assert overlay.feed_forward.getData()[0] is None or curve_length(overlay.feed_forward) == 0  # not moving yet
    for k in range(1, 13):
        clock.advance(FRAME)
        drag_to(canvas, 0.8 + 0.04 * k, 0.02 * k)  # 2.4 m/s right, 1.2 m/s up: both beyond vmax
        window.runner.tick()
    simulator = window.runner.job.simulator
    rows = simulator.rows(len(simulator) - 2, len(simulator))
    start, end = arrow(overlay.feed_forward)
    assert start == pytest.approx(rows[-1, 3:5])
    assert end - start == pytest.approx(ARROW_SECONDS * np.array([1.0, 1.0]))  # each axis clipped to vmax
    start, end = arrow(overlay.correction)
    error = rows[-1, 5:7]
    assert math.hypot(*error) > 0.01  # left behind by the cursor
    assert end - start == pytest.approx(-GAIN * ARROW_SECONDS * error, rel=1e-9)
    release(canvas, 0.8 + 0.04 * 12, 0.24)
    while window.runner.is_running:
        clock.advance(FRAME)
        window.runner.tick()
    # The finished live run in focus: its last sample, caught up (a correction of almost nothing).
    result = window.model.runs[len(window.model.runs) - 1].result
    start, end = arrow(overlay.correction)
    assert start == pytest.approx((result.x[-1], result.y[-1]))
    assert end - start == pytest.approx(-GAIN * ARROW_SECONDS * np.array([result.dx[-1], result.dy[-1]]), rel=1e-9)


def test_the_choice_is_kept_for_the_next_launch(make_window, settings, qtbot):
    first = make_window()
    click_toggle(qtbot, first)
    first.close()
    again = make_window(window_settings=settings)
    assert again.commands.show_law.isChecked() and again.law_toggle.button.isChecked()
    assert again.canvas.law_overlay.enabled
    run = run_example(again, qtbot)
    start, _ = arrow(again.canvas.law_overlay.feed_forward)
    assert start == pytest.approx((run.result.x[-1], run.result.y[-1]))
    # An unreadable stored value is "off".
    settings.setValue(SETTINGS_KEY, "perhaps")
    assert not make_window(window_settings=settings).canvas.law_overlay.enabled


def test_any_sample_can_be_shown_unless_the_run_lacks_parameters(window, qtbot):
    """A run without its parameters says so in the legend and draws nothing."""
    window.commands.show_law.trigger()
    run = run_example(window, qtbot)
    overlay, result = window.canvas.law_overlay, run.result
    window.display.show_law_at(run, 300)  # what a time scrubber calls
    start, end = arrow(overlay.feed_forward)
    expected = core.reference.forward_difference(result.x_ref, result.h)[300]
    assert start == pytest.approx((result.x[300], result.y[300]))
    assert (end - start)[0] == pytest.approx(ARROW_SECONDS * expected, rel=1e-12)
    bare = Run(99, core.RunResult.from_columns([getattr(result, name) for name in core.COLUMNS]))
    window.display.show_law_at(bare, -1)
    assert overlay.legend.isVisible() and overlay.label_text() == UNAVAILABLE
    assert not any(item.isVisible() for item in overlay.items)


def test_clicking_another_run_in_the_table_shows_its_last_sample(window, qtbot):
    window.commands.show_law.trigger()
    first = run_example(window, qtbot)
    choose(window.controls.preset_combo, "line")
    with qtbot.waitSignal(window.runner.run_ended, timeout=10_000):
        qtbot.mouseClick(window.controls.run_button, Qt.MouseButton.LeftButton)
    overlay = window.canvas.law_overlay
    table = window.runs_table
    rect = table.visualRect(table.table_model.index(0, 0))
    qtbot.mouseClick(table.viewport(), Qt.MouseButton.LeftButton, Qt.KeyboardModifier.NoModifier, rect.center())
    assert window.model.focus_run is first
    start, _ = arrow(overlay.feed_forward)
    assert start == pytest.approx((first.result.x[-1], first.result.y[-1]))
    # Clear empties the canvas: nothing of the law is left on it.
    window.commands.clear.trigger()
    assert not any(item.isVisible() for item in overlay.items) and not overlay.legend.isVisible()


def test_the_guide_says_what_the_arrows_and_the_ellipse_show():
    from app.model.help_text import guide_html

    text = guide_html([])
    assert "<h3>What the law is doing</h3>" in text
    assert f"{ARROW_SECONDS:g} s" in text and f"{ELLIPSE_RADIANS:g} rad" in text
    # The reference's star (x*, dx*/dt, ẋ*) is never taken for emphasis.
    assert "dx*/dt" in text and "the feed-forward ẋ* (green arrow)" in text and "<i>/dt" not in text


def test_clicking_the_legend_never_hides_an_arrow(window, qtbot):
    window.commands.show_law.trigger()
    run_example(window, qtbot)
    overlay, canvas = window.canvas.law_overlay, window.canvas
    sample, _ = overlay.legend.items[1]  # the feed-forward's row
    point = canvas.mapFromScene(sample.sceneBoundingRect().center())
    assert canvas.viewport().rect().contains(point)
    qtbot.mouseClick(canvas.viewport(), Qt.MouseButton.LeftButton, Qt.KeyboardModifier.NoModifier, point)
    assert overlay.feed_forward.isVisible() and curve_length(overlay.feed_forward) == 9
    assert sample.item.isVisible()  # the legend's key too: not drawn as a crossed eye


def test_the_arrows_move_every_frame_and_the_legend_less_often(make_window):
    """While a run goes the legend's numbers change a few times a second; after it, they are the shown sample's."""
    from app.canvas.law_overlay import LABEL_EVERY_FRAMES

    clock = DrivenClock()
    window = make_window(clock)
    window.commands.show_law.trigger()
    choose(window.controls.preset_combo, "benchmark")  # 7 m/s around a circle: the speed's digits barely move,
    choose(window.controls.speed_combo, 1.0)  # but its direction turns every frame
    window.commands.run.trigger()
    overlay = window.canvas.law_overlay
    ends, texts = [], []
    for _ in range(2 * LABEL_EVERY_FRAMES):
        clock.advance(FRAME)
        window.runner.tick()
        ends.append(tuple(arrow(overlay.correction)[1]) + tuple(arrow(overlay.feed_forward)[1]))
        texts.append(overlay.label_text(overlay.ellipse))
    assert len(set(ends)) == len(ends)  # the arrows every frame
    changes = sum(1 for before, after in zip(texts, texts[1:], strict=False) if after != before)
    assert 1 <= changes <= 2  # σ changes every frame, its text once every LABEL_EVERY_FRAMES
    window.commands.stop.trigger()
    # Once the run is over the legend gives the numbers of the sample shown.
    result = window.model.runs[len(window.model.runs) - 1].result
    speed = math.hypot(*law_terms_at(result, -1).feed_forward)
    assert overlay.label_text(overlay.feed_forward) == f"ẋ* feed-forward: {speed:.3g} m/s"


def test_the_legend_names_the_law_and_its_tip_velocity(window, qtbot):
    from app.canvas.law_overlay import LAW_ROW
    from core.law import DampedLeastSquares

    window.commands.show_law.trigger()
    first = run_example(window, qtbot)
    overlay = window.canvas.law_overlay
    assert overlay.label_text(LAW_ROW) == "Resolved rate: dq/dt = J⁻¹u, u = ẋ* − Kδ (every law's command)"
    start, end = arrow(overlay.tip_velocity)
    terms = law_terms_at(first.result, -1)
    assert end - start == pytest.approx(ARROW_SECONDS * np.array(terms.command), rel=1e-9)  # J J⁻¹ u = u
    combo = window.findChild(QComboBox, "lawCombo")
    qtbot.keyClick(combo, Qt.Key.Key_Down)  # damped least squares, λ = 0.05 m
    second = run_example(window, qtbot)
    assert second.result.law == DampedLeastSquares(0.05)
    assert overlay.label_text(LAW_ROW).startswith("DLS λ = 0.05 m: dq/dt = Jᵀ(JJᵀ + λ²I)⁻¹u")
    terms = law_terms_at(second.result, -1)
    start, end = arrow(overlay.tip_velocity)
    assert end - start == pytest.approx(ARROW_SECONDS * np.array(terms.tip_velocity), rel=1e-12)
    speed = math.hypot(*terms.tip_velocity)
    assert overlay.label_text(overlay.tip_velocity) == f"J dq/dt the law gives: {speed:.3g} m/s"
