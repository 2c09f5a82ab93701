"""Law in the panel, driven with real keys and clicks: its number field for the law that has one, checked, kept."""

from __future__ import annotations

from PySide6.QtCore import Qt
from PySide6.QtWidgets import QComboBox

import pytest

from app.model.law_choice import LawChoice, LawKind
from core.law import DampedLeastSquares, JacobianTranspose, ResolvedRate
from tests.app.helpers import edit, tip_text, type_into


def law_combo(window) -> QComboBox:
    return window.findChild(QComboBox, "lawCombo")


def press_down(qtbot, combo: QComboBox, times: int = 1) -> None:
    """The ↓ key on the combo, as a user stepping to the next law."""
    for _ in range(times):
        qtbot.keyClick(combo, Qt.Key.Key_Down)


def test_the_law_combo_shows_the_chosen_laws_number(window, qtbot):
    combo = law_combo(window)
    assert [combo.itemText(k) for k in range(combo.count())] == [
        "Resolved rate (J⁻¹)",
        "Damped least squares",
        "Jacobian transpose",
    ]
    damping, alpha = edit(window, "dampingEdit"), edit(window, "alphaEdit")
    assert window.model.parameters.law.law() == ResolvedRate()
    assert not damping.isVisible() and not alpha.isVisible()
    press_down(qtbot, combo)
    assert combo.currentText() == "Damped least squares"
    assert damping.isVisible() and not alpha.isVisible() and damping.text() == "0.05"
    assert window.model.parameters.law.law() == DampedLeastSquares(0.05)
    press_down(qtbot, combo)
    assert alpha.isVisible() and not damping.isVisible() and alpha.text() == "20"
    assert window.model.parameters.law.law() == JacobianTranspose(20.0)


def test_a_bad_damping_is_marked_and_run_refused(window, qtbot):
    press_down(qtbot, law_combo(window))
    damping = edit(window, "dampingEdit")
    type_into(qtbot, damping, "-0.2")
    said = "The damping λ must be at least 0 m, found -0.2."
    assert window.model.validation.problems == {"dampingEdit": said}
    assert damping.property("invalid") is True and tip_text(damping).startswith(f"Invalid: {said}")
    assert not window.commands.run.isEnabled() and said in window.controls.hint_label.text()
    type_into(qtbot, damping, "0.1")
    assert window.model.validation.ok and window.commands.run.isEnabled()
    assert damping.property("invalid") is False
    assert window.model.parameters.law.law() == DampedLeastSquares(0.1)


def test_each_law_keeps_its_own_number_when_another_is_chosen(window, qtbot):
    combo = law_combo(window)
    press_down(qtbot, combo)
    type_into(qtbot, edit(window, "dampingEdit"), "0.02")
    press_down(qtbot, combo)
    type_into(qtbot, edit(window, "alphaEdit"), "5")
    qtbot.keyClick(combo, Qt.Key.Key_Up)
    assert edit(window, "dampingEdit").text() == "0.02"
    assert window.model.parameters.law == LawChoice(LawKind.DAMPED, "0.02", "5")


def test_an_unstable_transpose_gain_is_warned_at_its_field(window, qtbot):
    combo = law_combo(window)
    press_down(qtbot, combo, 2)
    alpha = edit(window, "alphaEdit")
    type_into(qtbot, alpha, "100")
    assert alpha.property("warned") is True and window.commands.run.isEnabled()
    assert "⚠ The transpose law's α K |J|² × h = 3.88 is beyond RK4's stability limit" in window.check_note.text()
    type_into(qtbot, alpha, "20")
    assert alpha.property("warned") is False and "⚠" not in window.check_note.text()


@pytest.mark.parametrize("presses", [1, 2])
def test_the_law_and_both_numbers_are_kept_for_the_next_launch(make_window, settings, qtbot, presses):
    first = make_window()
    combo = law_combo(first)
    press_down(qtbot, combo)
    type_into(qtbot, edit(first, "dampingEdit"), "0.03")
    if presses == 2:
        press_down(qtbot, combo)
        type_into(qtbot, edit(first, "alphaEdit"), "7.5")
    chosen = first.model.parameters.law
    first.close()
    again = make_window(window_settings=settings)
    assert again.model.parameters.law == chosen
    assert law_combo(again).currentIndex() == presses
    assert edit(again, "dampingEdit").text() == "0.03"
