"""app.window.gui.run_scripted and app.headless.api.start_simulation through the real window, driven from inside its event loop."""

from __future__ import annotations

from collections.abc import Callable

from PySide6.QtCore import QSettings, QTimer
from PySide6.QtWidgets import QApplication, QComboBox, QLineEdit

import numpy as np
import pytest

import app.window.scripted
from app.headless.api import prepare_simulation, run_simulation, start_simulation
from app.window import gui
from app.window.scripted import ScriptedWindow
from core import COLUMNS, Arm, simulate
from core.law import DampedLeastSquares, JacobianTranspose
from tests.app.headless.original_oracle import original_run
from tests.app.helpers import DrivenClock, drag_to, press, release

TMIN, TMAX, H_STEP = -0.1, 1.0, 0.001
T = TMIN + np.arange(1101) * H_STEP


def example_1(plot_mode: str):
    return prepare_simulation(
        "OFFLINE_GIVEN", plot_mode, 1, 1, 0.8, H_STEP, TMIN, TMAX, 0.6 * np.cos(T), 0.6 * np.sin(T)
    )


def scripted_windows() -> list[ScriptedWindow]:
    return [widget for widget in QApplication.topLevelWidgets() if isinstance(widget, ScriptedWindow)]


@pytest.fixture
def inside_the_window(qapp):
    """Schedule ``act(window)`` to run once the scripted window is open; a safety timer closes it after 20 s."""
    timers: list[QTimer] = []
    seen: list[ScriptedWindow] = []

    def schedule(act: Callable[[ScriptedWindow], None]) -> list[ScriptedWindow]:
        def when_open() -> None:
            windows = [window for window in scripted_windows() if window.isVisible()]
            if not windows:
                return
            opener.stop()
            seen.append(windows[0])
            act(windows[0])

        opener = QTimer()
        opener.setInterval(10)
        opener.timeout.connect(when_open)
        opener.start()
        safety = QTimer()
        safety.setSingleShot(True)
        safety.setInterval(20_000)
        safety.timeout.connect(lambda: [window.close() for window in scripted_windows()])
        safety.start()
        timers.extend((opener, safety))
        return seen

    yield schedule
    for timer in timers:
        timer.stop()
    # Each window was closed and deleted, its frame timer with it.
    assert scripted_windows() == []


@pytest.fixture
def user_settings(tmp_path, monkeypatch) -> QSettings:
    """The user's settings, in a file of the test's own, with a layout and a folder run_scripted may copy."""
    settings = QSettings(str(tmp_path / "user.ini"), QSettings.Format.IniFormat)
    settings.setValue("files/export_folder", str(tmp_path))
    settings.setValue("parameters/mode", "ONLINE")
    settings.setValue("parameters/vmax", 3.0)
    settings.sync()
    monkeypatch.setattr(app.window.scripted, "user_settings", lambda: settings)
    return settings


def close_when_idle_after_runs(count: int) -> Callable[[ScriptedWindow], None]:
    def act(window: ScriptedWindow) -> None:
        def ended(*_: object) -> None:
            if window.runs_table.table_model.rowCount() >= count and not window.runner.is_running:
                QTimer.singleShot(0, window, window.close)

        window.runner.run_ended.connect(ended)

    return act


def test_run_scripted_animates_example_1_as_core_simulates_it(inside_the_window, user_settings):
    """Given signal with links, over several frames, returning the run core.simulate gives."""
    seen = {}

    def watch(window: ScriptedWindow) -> None:
        seen.update(
            parameters=window.model.parameters,
            settings=window.settings,
            folder=window.settings.value("files/export_folder"),
        )
        seen["frames"] = 0
        window.runner.frame_ready.connect(lambda *_: seen.update(frames=seen["frames"] + 1))
        close_when_idle_after_runs(1)(window)

    inside_the_window(watch)
    description = example_1("PLOT_WITH_LINKS")
    runs = gui.run_scripted(description)
    assert seen["parameters"].plot_mode == "PLOT_WITH_LINKS" and seen["parameters"].mode == "OFFLINE_GIVEN"
    # Animated over several frames, not computed at once (one frame). Not "> 10": on a loaded
    # machine the 1.1 s run at 1x may get only a few timer ticks.
    assert seen["frames"] >= 2
    (run,) = runs
    assert description.solver == "euler"  # the original's ode1, as app.headless.api gives it
    expected = simulate(Arm(1.0, 0.8), description.references()[0], 1.0, solver=description.solver)
    assert run.ok and run.mode == "OFFLINE_GIVEN"
    for name in COLUMNS:
        assert np.array_equal(getattr(run, name), getattr(expected, name)), name
    # The user's settings were read (the folder) but never written: their next launch is as before.
    assert seen["settings"] is not user_settings and seen["folder"] == user_settings.value("files/export_folder")
    assert user_settings.value("parameters/mode") == "ONLINE" and float(user_settings.value("parameters/vmax")) == 3.0


def test_start_simulation_in_the_window_returns_headless_outputs(inside_the_window, user_settings):
    """Given signal without links: the original's seven columns of one run, equal to the headless run's."""
    inside_the_window(close_when_idle_after_runs(1))
    outputs = start_simulation(example_1("PLOT_NO_LINKS"))
    headless = start_simulation(example_1("NO_PLOT"))
    assert len(outputs) == 7
    for column, expected in zip(outputs, headless, strict=True):
        assert isinstance(column, list) and len(column) == 1
        assert column[0].shape == (1101,) and column[0].dtype == np.float64
        assert np.array_equal(column[0], expected[0])


def drag_up_by_8_cm(window: ScriptedWindow, clock: DrivenClock) -> None:
    """A live run: press at (1, 0), drag up 4 mm a frame for 20 frames, release."""
    press(window.canvas, 1.0, 0.0)
    for k in range(1, 21):
        clock.advance(1 / 60)
        drag_to(window.canvas, 1.0, 0.004 * k)
        window.runner.tick()
    release(window.canvas, 1.0, 0.08)


def test_stop_while_idle_returns_the_runs_made(inside_the_window, tmp_path):
    clock = DrivenClock()

    def live_then_stop(window: ScriptedWindow) -> None:
        assert window.model.parameters.mode == "ONLINE" and window.model.parameters.h == 1e-4
        assert window.commands.stop.isEnabled()  # Stop while idle is how the user says "done"
        drag_up_by_8_cm(window, clock)
        assert window.runs_table.table_model.rowCount() == 1 and not window.runner.is_running
        window.commands.stop.trigger()

    inside_the_window(live_then_stop)
    description = prepare_simulation("ONLINE", "PLOT_WITH_LINKS", 1, 1, 0.8, 1e-4)
    settings = QSettings(str(tmp_path / "scripted.ini"), QSettings.Format.IniFormat)
    (run,) = gui.run_scripted(description, settings=settings, clock=clock)
    assert run.mode == "ONLINE" and run.ok and run.h == 1e-4
    assert run.y[-1] == pytest.approx(0.08, abs=0.01)


def test_closing_mid_run_returns_the_stopped_partial_run(inside_the_window, tmp_path):
    def close_soon(window: ScriptedWindow) -> None:
        QTimer.singleShot(100, window, window.close)

    inside_the_window(close_soon)
    t = np.arange(0, 6001) * 0.001
    description = prepare_simulation(
        "OFFLINE_GIVEN",
        "PLOT_WITH_LINKS",
        100,
        1,
        0.8,
        0.001,
        0.0,
        6.0,
        0.7 * np.cos(10 * t),
        0.7 * np.sin(10 * t) + 0.01,
    )
    settings = QSettings(str(tmp_path / "scripted.ini"), QSettings.Format.IniFormat)
    (run,) = gui.run_scripted(description, settings=settings)
    assert run.status == "stopped" and 0 < len(run) < 6001


def test_a_scripted_run_shows_its_error_and_is_returned(inside_the_window, user_settings):
    """A too-fast signal sent to the window is shown there and comes back as its partial run."""
    reported = []

    def watch(window: ScriptedWindow) -> None:
        window.messages.error_reported.connect(lambda code, message: reported.append(code))
        close_when_idle_after_runs(1)(window)

    inside_the_window(watch)
    description = prepare_simulation(
        "OFFLINE_GIVEN",
        "NO_PLOT",
        5,
        1,
        0.8,
        0.001,
        0.0,
        1.0,
        0.7 * np.cos(10 * T[:1001]),
        0.7 * np.sin(10 * T[:1001]) + 0.01,
    )
    # NO_PLOT runs headless; a dict with a plot mode sends the same too-fast signal to the window.
    sim = {**description.to_dict(), "plot_mode_number": 1}
    (run,) = run_simulation(sim)
    assert run.status == "MAX_SPEED_EXCEEDED_ERROR" and 0 < len(run) < 1001
    assert reported == ["MAX_SPEED_EXCEEDED_ERROR"]


@pytest.mark.filterwarnings("ignore:h_step = .* is more than:UserWarning")
def test_a_clamped_step_runs_in_the_window_as_the_original(inside_the_window, user_settings):
    """h_step 0.02 clamped to 0.01: the window reads the signal between its samples as the original's model did."""
    inside_the_window(close_when_idle_after_runs(1))
    t = np.arange(51) * 0.02
    xs, ys = 0.6 * np.cos(t), 0.6 * np.sin(t)
    outputs = start_simulation(prepare_simulation("OFFLINE_GIVEN", "PLOT_NO_LINKS", 1, 1, 0.8, 0.02, 0.0, 1.0, xs, ys))
    original = original_run(t, xs, ys, 0.02)
    for column, name in zip(outputs, COLUMNS, strict=True):
        np.testing.assert_allclose(column[0], getattr(original, name), rtol=0, atol=1e-15, err_msg=name)


def test_a_scripted_given_signal_shows_its_law_in_the_panel(inside_the_window, user_settings):
    shown = {}

    def watch(window: ScriptedWindow) -> None:
        shown["law"] = window.findChild(QComboBox, "lawCombo").currentText()
        shown["damping"] = window.findChild(QLineEdit, "dampingEdit").text()
        close_when_idle_after_runs(1)(window)

    inside_the_window(watch)
    description = prepare_simulation(
        "OFFLINE_GIVEN",
        "PLOT_NO_LINKS",
        1,
        1,
        0.8,
        H_STEP,
        TMIN,
        TMAX,
        0.6 * np.cos(T),
        0.6 * np.sin(T),
        law="dls:0.05",
    )
    (run,) = run_simulation(description)
    assert shown == {"law": "Damped least squares", "damping": "0.05"}
    assert run.ok and run.law == DampedLeastSquares(0.05)
    expected = simulate(Arm(1.0, 0.8), description.references()[0], 1.0, solver="euler", law="dls:0.05")
    assert np.array_equal(run.q1, expected.q1) and np.array_equal(run.q2, expected.q2)


def test_a_scripted_live_run_follows_with_the_scripts_law(inside_the_window, tmp_path):
    clock = DrivenClock()

    def live_then_stop(window: ScriptedWindow) -> None:
        assert window.model.parameters.law.law() == JacobianTranspose(20.0)
        drag_up_by_8_cm(window, clock)
        while window.runner.is_running:
            clock.advance(1 / 60)
            window.runner.tick()
        window.commands.stop.trigger()

    inside_the_window(live_then_stop)
    description = prepare_simulation("ONLINE", "PLOT_WITH_LINKS", 1, 1, 0.8, 1e-3, law="transpose:20")
    settings = QSettings(str(tmp_path / "scripted.ini"), QSettings.Format.IniFormat)
    (run,) = gui.run_scripted(description, settings=settings, clock=clock)
    assert run.mode == "ONLINE" and run.ok and run.law == JacobianTranspose(20.0)
