"""Start off the path in the window: the panel's start-pose choice, its checks, the δ plot's envelope, sessions, the preset."""

from __future__ import annotations

import math

from PySide6.QtCore import Qt
from PySide6.QtWidgets import QApplication, QComboBox

import numpy as np
import pytest

import core
from app.model.start_choice import StartChoice, StartKind
from core.envelope import CURVE_POINTS, ideal_envelope
from tests.app.helpers import (
    DrivenClock,
    assert_same_runs,
    choose,
    drag_to,
    edit,
    open_from,
    other_settings,
    press,
    release,
    runs_of,
    save_to,
    start_combo,
    tip_text,
    type_into,
)

FRAME = 1 / 60


def pick_with_the_keyboard(qtbot, combo: QComboBox, steps: int) -> None:
    """Tab-like focus on the combo, then the Down arrow ``steps`` times, as a user choosing with the keys."""
    combo.setFocus(Qt.FocusReason.TabFocusReason)
    for _ in range(steps):
        qtbot.keyClick(combo, Qt.Key.Key_Down)


def pick_with_the_mouse(qtbot, combo: QComboBox, data: str) -> None:
    """Click the combo open, then click the item whose data is ``data`` in its list."""
    qtbot.mouseClick(combo, Qt.MouseButton.LeftButton)
    view = combo.view()
    qtbot.waitUntil(view.isVisible)
    qtbot.wait(QApplication.doubleClickInterval() + 50)  # a combo ignores a release just after its popup opens
    row = combo.findData(data)
    rect = view.visualRect(combo.model().index(row, 0))
    qtbot.mouseClick(view.viewport(), Qt.MouseButton.LeftButton, Qt.KeyboardModifier.NoModifier, rect.center())
    qtbot.waitUntil(lambda: not view.isVisible())


def run_at_full_speed(qtbot, window) -> core.RunResult:
    choose(window.controls.speed_combo, math.inf)
    with qtbot.waitSignal(window.runner.run_ended, timeout=20_000):
        qtbot.mouseClick(window.controls.run_button, Qt.MouseButton.LeftButton)
    return window.model.runs[len(window.model.runs) - 1].result


def closed_form(run: core.RunResult, delta0: float, gain: float) -> np.ndarray:
    return delta0 * np.exp(-gain * (run.t - run.t[0]))


def drawn_envelope(window, run: core.RunResult, delta0: float, gain: float) -> np.ndarray:
    """The dashed curve's values, checked to span the run and to be the closed form at its own times."""
    t, values = window.time_plots.envelope.curve_data()["envelope"]
    assert (t[0], t[-1]) == (run.t[0], run.t[-1]) and len(t) == CURVE_POINTS
    np.testing.assert_allclose(values, delta0 * np.exp(-gain * (t - run.t[0])), rtol=1e-12)
    return values


def test_a_typed_offset_is_the_first_error_with_its_envelope(window, qtbot):
    """The run is core.simulate's with that start_offset, and the δ plot draws |δ0| e^(−K(t−t0)) dashed."""
    choose(window.controls.preset_combo, "example1")
    combo = start_combo(window)
    assert combo.currentData() == "path" and not edit(window, "startDxEdit").isVisible()
    pick_with_the_keyboard(qtbot, combo, 1)
    assert combo.currentText() == "Offset by (δx0, δy0)"
    assert edit(window, "startDxEdit").isVisible() and not edit(window, "startQ1Edit").isVisible()
    type_into(qtbot, edit(window, "startDxEdit"), "0.04")
    type_into(qtbot, edit(window, "startDyEdit"), "-0.02")
    assert window.model.parameters.start == StartChoice(StartKind.OFFSET, offset=("0.04", "-0.02"))

    run = run_at_full_speed(qtbot, window)
    assert run.ok and len(run) == 1101
    assert (run.dx[0], run.dy[0]) == pytest.approx((0.04, -0.02), abs=1e-14)
    reference = core.Reference.from_expression("0.6*cos(t)", "0.6*sin(t)", -0.1, 1.0, 0.001)
    wanted = core.simulate(core.Arm(1.0, 0.8), reference, vmax=1.0, start_offset=(0.04, -0.02))
    np.testing.assert_array_equal(run.columns(), wanted.columns())

    # The finished run, in focus: measured |δ| and the dashed envelope |δ0|·e^(-K(t-t0)), K = 10.
    drawn_envelope(window, run, math.hypot(0.04, 0.02), 10.0)
    t, norm = window.time_plots.envelope.curve_data()["norm"]
    np.testing.assert_array_equal(t, run.t)
    np.testing.assert_array_equal(norm, np.hypot(run.dx, run.dy))
    assert window.time_plots.envelope.envelope_curve.opts["pen"].style() == Qt.PenStyle.DashLine
    # RK4 integrates δ' = -Kδ: the measured |δ| lies on the envelope (core's, at every sample).
    np.testing.assert_allclose(ideal_envelope(run, 10.0), closed_form(run, math.hypot(0.04, 0.02), 10.0), rtol=1e-12)
    assert np.max(np.abs(norm - ideal_envelope(run, 10.0))) < 1e-9
    legend = [label.text for _, label in window.time_plots.error_plot.legend.items]
    assert legend == ["δx", "δy", "|δ|", "ideal"]


# A combo's popup asks the platform to raise it and grab the keyboard, which the offscreen one cannot (a screen can).
@pytest.mark.qt_log_ignore(r"^This plugin does not support (raise\(\)|grabbing the keyboard|propagateSizeHints\(\))$")
def test_joint_angles_chosen_with_the_mouse_start_the_run_there(window, qtbot):
    choose(window.controls.preset_combo, "example1")
    pick_with_the_mouse(qtbot, start_combo(window), "angles")
    assert start_combo(window).currentData() == "angles" and edit(window, "startQ1Edit").isVisible()
    type_into(qtbot, edit(window, "startQ1Edit"), "0.2")
    type_into(qtbot, edit(window, "startQ2Edit"), "-pi/3")
    run = run_at_full_speed(qtbot, window)
    assert (run.q1[0], run.q2[0]) == (0.2, -math.pi / 3)
    x0, y0 = core.Arm(1.0, 0.8).forward(0.2, -math.pi / 3)
    delta0 = math.hypot(x0 - 0.6 * math.cos(-0.1), y0 - 0.6 * math.sin(-0.1))
    assert math.hypot(run.dx[0], run.dy[0]) == pytest.approx(delta0, rel=1e-12)
    drawn_envelope(window, run, delta0, 10.0)


def test_a_run_on_the_path_draws_no_envelope(window, qtbot):
    choose(window.controls.preset_combo, "example1")
    run = run_at_full_speed(qtbot, window)
    assert run.max_error < 1e-9
    curves = window.time_plots.envelope.curve_data()
    assert all(xs is None or len(xs) == 0 for xs, _ in curves.values())
    assert [label.text for _, label in window.time_plots.error_plot.legend.items] == ["δx", "δy"]


@pytest.mark.parametrize(
    ("kind", "texts", "field", "words"),
    [
        ("offset", ("nan", "0"), "startDxEdit", "δx0 = 'nan' is not a finite number: type one in m"),
        ("offset", ("0.01", "abc"), "startDyEdit", "δy0 = 'abc' is not a finite number"),
        ("angles", ("0.3", "0"), "startQ2Edit", "SINGULAR_CONFIGURATION_ERROR: The start pose"),
        ("angles", ("inf", "-1"), "startQ1Edit", "q1 = 'inf' is not a finite number: type one in rad"),
        ("offset", ("1.5", "0"), "startDxEdit", "FIRST_POINT_NOT_REACHABLE_ERROR: The start point"),
    ],
)
def test_a_bad_start_is_marked_red_with_its_reason_and_run_waits(window, qtbot, kind, texts, field, words):
    choose(window.controls.preset_combo, "example1")
    choose(start_combo(window), kind)
    names = ("startDxEdit", "startDyEdit") if kind == "offset" else ("startQ1Edit", "startQ2Edit")
    for name, text in zip(names, texts, strict=True):
        type_into(qtbot, edit(window, name), text)
    marked = edit(window, field)
    assert marked.property("invalid") is True and "#d00000" in marked.styleSheet()
    assert words in tip_text(marked)
    assert not window.commands.run.isEnabled() and not window.controls.run_button.isEnabled()
    window.commands.run.trigger()
    assert len(window.model.runs) == 0
    # Back on the path, the numbers no longer matter.
    choose(start_combo(window), "path")
    assert marked.property("invalid") is False and window.commands.run.isEnabled()


def test_an_offset_start_outside_the_ring_fails_a_drawn_stroke(make_window, qtbot):
    """Not judged before there is a first point; at Run, FIRST_POINT_NOT_REACHABLE_ERROR advising a smaller offset."""
    clock = DrivenClock()
    window = make_window(clock)
    choose(window.controls.mode_combo, "OFFLINE_MANUAL")
    choose(start_combo(window), "offset")
    type_into(qtbot, edit(window, "startDxEdit"), "0.3")
    type_into(qtbot, edit(window, "startDyEdit"), "0")
    assert edit(window, "startDxEdit").property("invalid") is False  # no first point to judge it by yet
    press(window.canvas, 1.6, 0.0)
    for k in range(1, 6):
        clock.advance(0.05)
        drag_to(window.canvas, 1.6, 0.05 * k)
    release(window.canvas, 1.6, 0.25)
    assert window.commands.run.isEnabled()
    choose(window.controls.speed_combo, math.inf)
    window.commands.run.trigger()
    while window.runner.is_running:
        window.runner.tick()
    shown = window.statusBar().currentMessage() + " ".join(
        label.text() for label in window.findChildren(type(window.controls.reference_info)) if label.isVisible()
    )
    assert "FIRST_POINT_NOT_REACHABLE_ERROR" in shown and "choose a smaller offset" in shown


def test_the_start_is_locked_while_a_run_goes(make_window, qtbot):
    """The δ plot's envelope grows with the run, and Stop unlocks the start."""
    clock = DrivenClock()
    window = make_window(clock)
    choose(window.controls.preset_combo, "converge")
    choose(window.controls.speed_combo, 1.0)
    window.commands.run.trigger()
    assert not start_combo(window).isEnabled() and not edit(window, "startDxEdit").isEnabled()
    for _ in range(30):
        clock.advance(FRAME)
        window.runner.tick()
    job = window.runner.job
    so_far = job.result()
    assert len(window.time_plots.envelope.curve_data()["norm"][0]) == len(so_far) > 400
    drawn_envelope(window, so_far, math.hypot(0.05, 0.03), 5.0)
    window.commands.stop.trigger()
    assert start_combo(window).isEnabled()


def test_converge_preset_follows_its_envelope_to_rk4_accuracy(window, qtbot):
    """From the offset (0.05, −0.03) at K = 5, |δ| decays from 5.8 cm to under 0.4 mm along the drawn envelope."""
    choose(window.controls.preset_combo, "converge")
    parameters = window.model.parameters
    assert (parameters.gain, parameters.solver) == (5.0, "rk4")
    assert parameters.start.pose() == core.StartPose(offset=(0.05, -0.03))
    assert start_combo(window).currentText() == "Offset by (δx0, δy0)"
    assert edit(window, "startDxEdit").text() == "0.05" and edit(window, "startDyEdit").text() == "-0.03"
    run = run_at_full_speed(qtbot, window)
    assert run.ok and run.t[0] == 0.0 and run.t[-1] == pytest.approx(1.0)
    norm = np.hypot(run.dx, run.dy)
    envelope = closed_form(run, math.hypot(0.05, 0.03), 5.0)
    # Decays visibly: from 5.8 cm to under 0.4 mm, on the envelope to RK4's accuracy all the way.
    assert norm[0] == pytest.approx(0.0583, abs=1e-4) and norm[-1] < 4e-4
    assert np.max(np.abs(norm - envelope)) < 1e-9 * norm[0]
    drawn_envelope(window, run, math.hypot(0.05, 0.03), 5.0)


def test_a_live_run_starts_off_the_cursor_by_the_offset(make_window, qtbot):
    clock = DrivenClock()
    window = make_window(clock)
    choose(window.controls.mode_combo, "ONLINE")
    choose(start_combo(window), "offset")
    type_into(qtbot, edit(window, "startDxEdit"), "0.05")
    type_into(qtbot, edit(window, "startDyEdit"), "0")
    press(window.canvas, 1.0, 0.0)
    first = window.model.running.job.simulator.latest()
    cursor_x = float(window.model.running.job.simulator.cursor_samples[0, 1])
    assert first[5] == pytest.approx(0.05, abs=1e-12) and first[3] == pytest.approx(cursor_x + 0.05, abs=1e-12)
    for _ in range(20):
        clock.advance(FRAME)
        window.runner.tick()
    release(window.canvas, 1.0, 0.0)
    while window.runner.is_running:
        clock.advance(FRAME)
        window.runner.tick()
    run = window.model.runs[0].result
    assert window.model.runs[0].record.parameters.start == core.StartPose(offset=(0.05, 0.0))
    assert np.hypot(run.dx, run.dy)[-1] < 0.05 * math.exp(-10.0 * 0.3)


def test_starts_are_saved_in_sessions_and_replay_bit_for_bit(make_window, qtbot, tmp_path, monkeypatch):
    clock = DrivenClock()
    window = make_window(clock)
    choose(window.controls.preset_combo, "converge")
    run_at_full_speed(qtbot, window)
    choose(window.controls.mode_combo, "OFFLINE_MANUAL")
    choose(start_combo(window), "angles")
    type_into(qtbot, edit(window, "startQ1Edit"), "0.4")
    type_into(qtbot, edit(window, "startQ2Edit"), "-1.1")
    press(window.canvas, 1.0, 0.2)
    for k in range(1, 8):
        clock.advance(0.05)
        drag_to(window.canvas, 1.0, 0.2 + 0.03 * k)
    release(window.canvas, 1.0, 0.41)
    window.commands.run.trigger()
    while window.runner.is_running:
        window.runner.tick()
    original = runs_of(window)
    assert [run.status for run in original] == ["ok", "ok"] and (original[1].q1[0], original[1].q2[0]) == (0.4, -1.1)

    saved = tmp_path / "start.json"
    save_to(monkeypatch, saved)
    window.commands.save_session.trigger()
    assert '"offset": [0.05, -0.03]' in saved.read_text() and '"q": [0.4, -1.1]' in saved.read_text()

    fresh = make_window(DrivenClock(), other_settings(tmp_path, "fresh"))
    open_from(monkeypatch, saved)
    fresh.commands.open_session.trigger()
    assert "differently" not in fresh.statusBar().currentMessage()
    assert_same_runs(runs_of(fresh), original)
    # The panel's start pose comes back with the session.
    assert fresh.controls.parameters().start.pose() == core.StartPose(q=(0.4, -1.1))
    assert start_combo(fresh).currentData() == "angles" and edit(fresh, "startQ2Edit").text() == "-1.1"
    fresh.commands.rerun_all.trigger()
    assert "every one reproduced bit for bit" in fresh.statusBar().currentMessage()


def test_the_start_pose_persists_between_launches(make_window, settings, qtbot):
    first = make_window()
    choose(start_combo(first), "angles")
    type_into(qtbot, edit(first, "startQ1Edit"), "pi/4")
    type_into(qtbot, edit(first, "startQ2Edit"), "-0.9")
    choose(start_combo(first), "offset")  # the angles typed are kept with their choice
    type_into(qtbot, edit(first, "startDxEdit"), "0.02")
    first.close()

    second = make_window(window_settings=settings)
    start = second.controls.parameters().start
    assert start == StartChoice(StartKind.OFFSET, offset=("0.02", "-0.03"), q=("pi/4", "-0.9"))
    assert edit(second, "startDxEdit").isVisible() and not edit(second, "startQ1Edit").isVisible()
