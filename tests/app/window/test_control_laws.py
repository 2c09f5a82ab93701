"""The panel's law in every mode, Compare the three laws on the folded-pose preset, and the law kept in sessions."""

from __future__ import annotations

import math

from PySide6.QtCore import Qt
from PySide6.QtWidgets import QComboBox

import numpy as np
import pytest

from app.plots.plot_panels import Panel
from core import RunStatus
from core.law import DampedLeastSquares, JacobianTranspose, ResolvedRate
from tests.app import helpers
from tests.app.helpers import SHIFT, DrivenClock, choose, drag_to, draw, edit, keys, press, release, type_into

FRAME = 1 / 60


@pytest.fixture
def active_window(make_window, qtbot):
    """A window on a driven clock, active, so its shortcuts take keys."""
    window = make_window(DrivenClock())
    with qtbot.waitActive(window):
        window.activateWindow()
    return window


def choose_law(qtbot, window, index: int, number: str | None = None) -> None:
    """Step the Law combo to its ``index``-th law with the arrow keys, and type its number if given."""
    combo = window.findChild(QComboBox, "lawCombo")
    while combo.currentIndex() != index:
        qtbot.keyClick(combo, Qt.Key.Key_Down if combo.currentIndex() < index else Qt.Key.Key_Up)
    if number is not None:
        type_into(qtbot, edit(window, "dampingEdit" if index == 1 else "alphaEdit"), number)


@pytest.mark.parametrize(("index", "number", "law"), [(1, "0.08", DampedLeastSquares(0.08)), (2, "15", None)])
def test_a_given_signal_runs_the_panels_law(make_window, qtbot, index, number, law):
    window = make_window(DrivenClock())
    choose_law(qtbot, window, index, number)
    expected = law or JacobianTranspose(15.0)
    assert window.model.parameters.law.law() == expected
    choose(window.controls.speed_combo, math.inf)
    qtbot.mouseClick(window.controls.run_button, Qt.MouseButton.LeftButton)
    while window.runner.is_running:
        window.runner.tick()
    (run,) = list(window.model.runs)
    assert run.result.status is RunStatus.OK and run.result.law == expected
    assert run.record is not None and run.record.parameters.law == expected
    assert window.readouts.law_label.full_text in ("law: DLS λ = 0.08 m", "law: transpose α = 15")
    assert window.readouts.law_label.text() == window.readouts.law_label.full_text  # room for it all at 1200 px


def test_a_drawn_stroke_runs_the_panels_law(make_window, qtbot):
    clock = DrivenClock()
    window = make_window(clock)
    helpers.set_mode(window, "OFFLINE_MANUAL")
    choose_law(qtbot, window, 2, "12")
    choose(window.controls.speed_combo, math.inf)
    draw(window, clock, [(1.0, 0.02 * k) for k in range(20)], seconds_per_point=0.05)
    helpers.run_to_end(window)
    (run,) = list(window.model.runs)
    assert run.result.status is RunStatus.OK and run.result.law == JacobianTranspose(12.0)
    assert run.record is not None and run.record.parameters.law == JacobianTranspose(12.0)


def test_a_live_run_follows_the_cursor_with_the_panels_law(make_window, qtbot):
    clock = DrivenClock()
    window = make_window(clock)
    helpers.set_mode(window, "ONLINE")
    choose_law(qtbot, window, 1, "0.04")
    canvas = window.canvas
    press(canvas, 1.0, 0.0)
    assert window.readouts.law_label.full_text == "law: DLS λ = 0.04 m"
    for k in range(1, 21):
        clock.advance(FRAME)
        drag_to(canvas, 1.0, 0.01 * k)
        window.runner.tick()
    release(canvas, 1.0, 0.2)
    while window.runner.is_running:
        clock.advance(FRAME)
        window.runner.tick()
    (run,) = list(window.model.runs)
    assert run.result.status is RunStatus.OK and run.result.law == DampedLeastSquares(0.04)
    assert run.record is not None and run.record.parameters.law == DampedLeastSquares(0.04)


def compare_on_the_preset(qtbot, window) -> None:
    """Choose the folded-pose preset, then Shift+F5 (Compare the three laws), and let the three runs end."""
    choose(window.controls.preset_combo, "folded")
    choose(window.controls.speed_combo, math.inf)
    keys(qtbot, window, Qt.Key.Key_F5, SHIFT)
    while window.runner.is_running:
        window.runner.tick()


def test_compare_the_three_laws_runs_and_selects_three(active_window, qtbot):
    window = active_window
    action = window.commands.compare_laws
    assert (
        action.objectName() == "compareLawsAction" and action in helpers.menu_bar_menus(window)["&Simulation"].actions()
    )
    assert Panel.RATES not in window.plot_choice.panels
    compare_on_the_preset(qtbot, window)
    runs = list(window.model.runs)
    assert [run.result.law for run in runs] == [ResolvedRate(), DampedLeastSquares(0.05), JacobianTranspose(20.0)]
    assert [run.record.parameters.law for run in runs] == [run.result.law for run in runs]
    assert [run.result.status for run in runs] == [RunStatus.SINGULAR_CONFIGURATION_ERROR, RunStatus.OK, RunStatus.OK]
    assert window.model.selection.numbers == (1, 2, 3)
    assert Panel.RATES in window.plot_choice.panels  # the joint rates, where the difference is seen at once
    banner = window.banner.text_label.text()
    assert "1 of the 3 laws could not run to the end: resolved rate (run 1) SINGULAR_CONFIGURATION_ERROR" in banner
    damped = runs[1].result
    rates = np.hypot(np.diff(damped.q1), np.diff(damped.q2)) / damped.h
    assert 5.0 < rates.max() < 13.0 and 0.05 < damped.max_error < 0.15
    # The panel's law is unchanged: the comparison ran each law without choosing it.
    assert window.model.parameters.law.law() == ResolvedRate()


def test_compare_needs_a_given_signal_and_valid_numbers(active_window, qtbot):
    window = active_window
    choose_law(qtbot, window, 2, "-1")  # the transpose law chosen with a bad α: Run is refused, and Compare too
    assert not window.commands.compare_laws.isEnabled() and not window.commands.run.isEnabled()
    choose_law(qtbot, window, 1)  # damped least squares, its λ fine: Run may go, while α is still -1
    assert window.commands.compare_laws.isEnabled()
    keys(qtbot, window, Qt.Key.Key_F5, SHIFT)
    assert len(window.model.runs) == 0 and not window.runner.is_running
    assert "Compare the three laws runs jacobian transpose with the panel's number" in window.banner.text_label.text()
    helpers.set_mode(window, "OFFLINE_MANUAL")
    assert not window.commands.compare_laws.isEnabled()


def test_a_session_brings_back_the_panels_and_runs_laws(make_window, active_window, qtbot, tmp_path, monkeypatch):
    window = active_window
    compare_on_the_preset(qtbot, window)
    choose_law(qtbot, window, 1, "0.07")
    original = helpers.runs_of(window)
    helpers.save_to(monkeypatch, tmp_path / "laws.json")
    assert window.files.save_session()
    assert '"law": "dls:0.07"' in (tmp_path / "laws.json").read_text()
    fresh = make_window(DrivenClock(), helpers.other_settings(tmp_path, "fresh"))
    helpers.open_from(monkeypatch, tmp_path / "laws.json")
    assert fresh.files.open_session()
    assert fresh.model.parameters.law.law() == DampedLeastSquares(0.07)
    assert fresh.findChild(QComboBox, "lawCombo").currentText() == "Damped least squares"
    assert edit(fresh, "dampingEdit").text() == "0.07" and edit(fresh, "dampingEdit").isVisible()
    restored = helpers.runs_of(fresh)
    assert [run.law for run in restored] == [run.law for run in original]
    assert [run.status for run in restored] == [run.status for run in original]
    for again, first in zip(restored, original, strict=True):
        assert np.array_equal(again.q1, first.q1) and np.array_equal(again.q2, first.q2)


def test_f1_explains_each_law_and_the_lesson(active_window, qtbot):
    window = active_window
    qtbot.keyClick(window, Qt.Key.Key_F1)
    text = window.guide.browser.toPlainText()
    assert "Three laws" in text
    for formula in ("dq/dt = J(q)⁻¹ u", "dq/dt = Jᵀ (J Jᵀ + λ² I)⁻¹ u", "dq/dt = α Jᵀ u"):
        assert formula in text
    assert "not with the arm stretched out (q2 = 0" in text and "at every pose: no inverse at all" in text
    assert "|dq/dt| ≤ |u| / (2λ)" in text and "it lags a moving path" in text
    assert "Through the folded pose: compare the laws" in text and "Compare the three laws (Shift+F5)" in text
    assert ("Compare the three laws", "Shift+F5") in window.commands.shortcut_rows()
