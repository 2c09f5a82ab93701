"""At the edge of the ring: "Follow the edge" keeps a live run going along the edge (damped least squares) and records the error."""

from __future__ import annotations

import numpy as np
import pytest

from tests.app.helpers import DrivenClock, drag_right_until_the_run_ends, drag_to, press, release

FRAME = 1 / 60


@pytest.fixture
def live_window(make_window):
    clock = DrivenClock()
    window = make_window(clock)
    controls = window.controls
    controls.mode_combo.setCurrentIndex(controls.mode_combo.findData("ONLINE"))
    controls.vmax_spin.setValue(1.0)
    return window, clock


def choose_edge(window, data: str) -> None:
    combo = window.controls.edge_combo
    combo.setCurrentIndex(combo.findData(data))


def test_stop_is_the_default_and_the_combo_offers_follow(live_window):
    window, _ = live_window
    combo = window.controls.edge_combo
    assert combo.objectName() == "edgeCombo"
    assert combo.currentData() == "stop" and window.model.parameters.edge == "stop"
    assert [combo.itemData(i) for i in range(combo.count())] == ["stop", "follow"]
    assert combo.isEnabled() and combo.toolTip()


def test_a_drag_outside_follows_the_edge_and_records_the_error(live_window):
    window, clock = live_window
    choose_edge(window, "follow")
    canvas = window.canvas
    press(canvas, 1.0, 0.5)
    # Out through the outer circle (r = 1.8) to r ~ 2.3 at 0.6 m/s, then along outside it, then back in.
    path = [(1.0 + 0.01 * k, 0.5) for k in range(1, 121)]
    path += [(2.2, 0.5 + 0.01 * k) for k in range(1, 41)]
    path += [(2.2 - 0.01 * k, 0.9) for k in range(1, 101)]
    for point in path:
        clock.advance(FRAME)
        drag_to(canvas, *point)
        window.runner.tick()
        assert window.runner.is_running, window.statusBar().currentMessage()
    rows = window.runner.job.simulator.rows(0)
    assert np.all(np.isfinite(rows))
    tip_r = np.hypot(rows[:, 3], rows[:, 4])
    assert tip_r.max() < 1.8
    # It reached the edge and went along it while the cursor was outside.
    assert tip_r.max() > 1.79
    release(canvas, *path[-1])
    assert not window.runner.is_running and not window.runner.timer.isActive()
    result = window.runs_table.table_model.run(0).result
    assert result.status == "ok" and result.edge == "follow"
    # Honest error: the cursor was up to about 0.6 m outside the ring.
    assert result.max_error > 0.4
    assert result.error_norm[-1] < 1e-3  # back inside, the arm caught up again
    assert window.banner.isHidden()


def test_with_stop_the_same_drag_ends_the_run(live_window, qtbot):
    window, clock = live_window
    canvas = window.canvas
    press(canvas, 1.0, 0.5)
    with qtbot.waitSignal(window.messages.error_reported) as reported:
        drag_right_until_the_run_ends(window, clock, 1.0, 0.5, frames=120)
    assert reported.args[0] == "POINT_NOT_REACHABLE_ERROR"


def test_the_edge_setting_and_retime_persist_with_the_parameters(make_window, settings):
    window = make_window(DrivenClock())
    choose_edge(window, "follow")
    window.controls.retime_check.setChecked(True)
    parameters = window.model.parameters
    assert parameters.edge == "follow" and parameters.retime is True
    window.close()
    again = make_window(DrivenClock(), settings)
    assert again.controls.edge_combo.currentData() == "follow"
    assert again.controls.retime_check.isChecked()
    assert again.model.parameters.edge == "follow" and again.model.parameters.retime is True


def test_unreadable_stored_edge_falls_back_to_stop(make_window, settings):
    window = make_window(DrivenClock())
    window.close()
    settings.setValue("parameters/edge", "sideways")
    settings.setValue("parameters/retime", 17)
    again = make_window(DrivenClock(), settings)
    assert again.model.parameters.edge == "stop" and again.model.parameters.retime is False


def test_a_preset_keeps_the_edge_and_retime_choices(make_window):
    window = make_window(DrivenClock())
    choose_edge(window, "follow")
    window.controls.retime_check.setChecked(True)
    window.controls.apply_preset("figure8")
    assert window.model.parameters.edge == "follow" and window.model.parameters.retime
