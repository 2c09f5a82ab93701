"""gain × h beyond the solver's limit: warned at the field and in the note in every mode; the run ends UNSTABLE, never ok."""

from __future__ import annotations

import math

from PySide6.QtCore import Qt

import pytest

from tests.app.helpers import DrivenClock, choose, draw, run_to_end, set_mode, tip_text


def set_euler_gain(window, gain: float) -> None:
    choose(window.controls.solver_combo, "euler")
    window.controls.gain_spin.setValue(gain)


@pytest.mark.parametrize("mode", ["OFFLINE_GIVEN", "OFFLINE_MANUAL", "ONLINE"])
def test_an_unstable_gain_is_warned_in_every_mode_not_refused(window, mode):
    """At the gain field and in the note, naming the solver's limit; Run stays allowed and RK4 is suggested."""
    set_mode(window, mode)
    gain = window.controls.gain_spin
    set_euler_gain(window, 5000.0)  # K·h = 5 at h = 1 ms
    assert gain.property("warned") is True and gain.property("invalid") is False
    assert "Warning:" in tip_text(gain) and "stability limit 2" in tip_text(gain)
    note = window.check_note.text()
    assert note.startswith("⚠ Gain K × h = 5 is beyond Euler's stability limit 2"), note
    assert "UNSTABLE_INTEGRATION_ERROR" in note
    if mode == "OFFLINE_GIVEN":
        assert window.commands.run.isEnabled()  # a warning, not a problem

    # RK4 copes up to K·h = 2.785; K·h = 2.5 is fine with it.
    gain.setValue(2500.0)
    assert gain.property("warned") is True and "(or choose RK4)" in tip_text(gain)
    choose(window.controls.solver_combo, "rk4")
    assert gain.property("warned") is False
    assert "⚠" not in window.check_note.text()


def test_euler_just_under_two_is_not_warned(window):
    set_euler_gain(window, 1999.0)
    assert window.controls.gain_spin.property("warned") is False
    assert "⚠" not in window.check_note.text()


def test_the_warning_follows_h(window):
    set_euler_gain(window, 1500.0)
    assert window.controls.gain_spin.property("warned") is False
    window.controls.h_spin.setValue(0.002)  # K·h = 3
    assert window.controls.gain_spin.property("warned") is True


def test_a_diverging_given_signal_ends_unstable_keeping_samples(window, qtbot):
    choose(window.controls.preset_combo, "example1")
    choose(window.controls.speed_combo, math.inf)
    set_euler_gain(window, 5000.0)
    with qtbot.waitSignal(window.runner.run_ended, timeout=10_000):
        window.commands.run.trigger()
    model = window.runs_table.table_model
    # The Status column's short form, the whole code and message in its tooltip.
    status = model.index(0, 5)
    assert model.data(status) == "unstable"
    assert model.data(status, Qt.ItemDataRole.ToolTipRole).startswith("UNSTABLE_INTEGRATION_ERROR: ")
    run = model.run(0).result
    assert 1 < len(run) < 1101
    assert window.banner.isVisible() and window.banner.code == "UNSTABLE_INTEGRATION_ERROR"


def test_a_drawn_stroke_with_an_unstable_gain_ends_unstable(make_window):
    clock = DrivenClock()
    window = make_window(clock)
    set_mode(window, "OFFLINE_MANUAL")
    choose(window.controls.speed_combo, math.inf)
    set_euler_gain(window, 5000.0)
    draw(window, clock, [(1.0, 0.002 * k) for k in range(60)], seconds_per_point=0.01)
    run_to_end(window)
    model = window.runs_table.table_model
    assert model.data(model.index(0, 5)) == "unstable"
    assert model.run(0).result.status == "UNSTABLE_INTEGRATION_ERROR"
