"""Offline runs computed on a worker thread in the real window: same samples as core.simulate, Stop, Pause, Cancel, close."""

from __future__ import annotations

import threading

from PySide6.QtCore import QEvent, QObject
from PySide6.QtWidgets import QProgressBar

import numpy as np
import pytest

import core
from app.model.jobs import PlaybackJob
from app.model.worker import ComputeAhead
from app.services.runner import Runner
from core import COLUMNS, Arm, Reference, Simulator, simulate
from core.kernel_path import KERNEL_VARIABLE
from tests.app.helpers import DrivenClock, choose

WAIT_MS = 60_000


@pytest.fixture(autouse=True)
def python_loops(monkeypatch: pytest.MonkeyPatch) -> None:
    # These runs must compute for seconds while the window is watched, paused, stopped or closed: the Python
    # loops' speed (the compiled kernels would end 2,000,001 samples before a frame). Both run the same worker.
    monkeypatch.setenv(KERNEL_VARIABLE, "python")


@pytest.fixture
def compute_threads(monkeypatch) -> list[str]:
    """The name of the thread of every Simulator.advance call."""
    names: list[str] = []
    advance = Simulator.advance

    def recording(self, samples=None):
        names.append(threading.current_thread().name)
        return advance(self, samples)

    monkeypatch.setattr(Simulator, "advance", recording)
    return names


def worker_threads() -> list[threading.Thread]:
    return [thread for thread in threading.enumerate() if thread.name == "twolink-compute"]


class PaintCounter(QObject):
    def __init__(self, widget) -> None:
        super().__init__()
        self.count = 0
        widget.installEventFilter(self)

    def eventFilter(self, watched, event) -> bool:
        if event.type() == QEvent.Type.Paint:
            self.count += 1
        return False


def set_circle(window, tmax: float, solver: str = "euler", plot: str = "NO_PLOT") -> Reference:
    """The panel's circle (example 1) from 0 to ``tmax``; the reference Run will simulate, built by the core."""
    controls = window.controls
    choose(controls.plot_mode_combo, plot)
    choose(controls.solver_combo, solver)
    controls.tmin_spin.setValue(0.0)
    controls.tmax_spin.setValue(tmax)
    return Reference.from_expression("0.6*cos(t)", "0.6*sin(t)", 0.0, tmax, 0.001)


def assert_same_samples(result, expected) -> None:
    for name in COLUMNS:
        np.testing.assert_array_equal(getattr(result, name), getattr(expected, name))


def test_a_no_plot_run_computed_on_a_worker_equals_simulate(window, qtbot, compute_threads):
    reference = set_circle(window, 30.0, solver="rk4")
    window.commands.run.trigger()
    job = window.runner.job
    assert isinstance(job, PlaybackJob) and job.threaded
    qtbot.waitUntil(lambda: not window.runner.is_running, timeout=WAIT_MS)
    result = window.model.runs[0].result
    assert result.ok and len(result) == 30_001
    assert compute_threads and set(compute_threads) == {"twolink-compute"}
    assert_same_samples(result, simulate(Arm(1.0, 0.8), reference, vmax=1.0, solver="rk4"))
    assert not worker_threads()


def test_the_window_keeps_painting_and_cancel_keeps_the_samples(window, qtbot):
    """Cancel returns once the worker's chunk ends, keeping what was computed as a stopped run."""
    reference = set_circle(window, 2000.0)  # 2,000,001 samples: seconds of computing
    bar = window.findChild(QProgressBar, "progressBar")
    painted = PaintCounter(bar)
    window.commands.run.trigger()
    qtbot.waitUntil(lambda: bar.isVisible() and bar.value() > 0, timeout=WAIT_MS)
    before = painted.count
    qtbot.waitUntil(lambda: painted.count > before + 2, timeout=WAIT_MS)  # the bar repaints as the run goes
    assert window.runner.is_running
    job = window.runner.job
    window.long_work.indicator.cancel_button.click()
    # Cancel waits for the worker's chunk: the run has ended and its thread is gone when the click returns.
    assert not window.runner.is_running and not worker_threads()
    result = window.model.runs[0].result
    assert result.status == "stopped" and 0 < len(result) < 2_000_001
    assert len(result) == job.computed
    assert_same_samples(result, first_samples(reference, len(result), "euler"))


def first_samples(reference: Reference, count: int, solver: str) -> core.RunResult:
    """The first ``count`` samples of the run, computed by the core in one call."""
    simulator = Simulator(Arm(1.0, 0.8), reference, 1.0, solver=solver)
    simulator.advance(count - 1)
    return simulator.result()


def test_playback_at_a_speed_is_computed_in_the_frame_loop(window, qtbot):
    set_circle(window, 3.0, solver="rk4", plot="PLOT_WITH_LINKS")
    choose(window.controls.speed_combo, 1.0)
    window.commands.run.trigger()
    assert not window.runner.job.threaded and not worker_threads()
    window.commands.stop.trigger()
    assert window.model.runs[0].result.status == "stopped"


def test_a_job_computed_ahead_still_plays_at_its_speed(qtbot):
    """Pause and resume keep to the clock, and Stop keeps the samples played, as without a worker."""
    clock = DrivenClock()
    runner = Runner(clock)
    reference = Reference.from_expression("0.6*cos(t)", "0.6*sin(t)", 0.0, 30.0, 0.001)
    job = PlaybackJob(Simulator(Arm(1.0, 0.8), reference, vmax=1.0), speed=2.0)
    frames = []
    runner.frame_ready.connect(frames.append)
    runner.start(job)
    job.compute_ahead(chunk=997)
    assert job.threaded
    qtbot.waitUntil(lambda: job.computed == len(reference), timeout=WAIT_MS)  # far ahead of the clock
    runner.tick()
    assert job.simulated_time == 0.0 and sum(len(f) for f in frames) == 1
    clock.advance(0.25)
    runner.tick()
    assert job.simulated_time == pytest.approx(0.5, abs=1e-9)  # 2x speed, as without a worker
    runner.pause()
    clock.advance(5.0)
    runner.resume()
    clock.advance(0.25)
    runner.tick()
    assert job.simulated_time == pytest.approx(1.0, abs=1e-9) and not job.fell_behind
    with qtbot.waitSignal(runner.run_ended) as ended:
        runner.stop()
    result, error = ended.args
    assert error is None and result.status == "stopped" and len(result) == 1001
    handed = np.concatenate([np.column_stack([getattr(f, name) for name in COLUMNS]) for f in frames])
    np.testing.assert_array_equal(handed, result.columns())
    assert_same_samples(result, first_samples(reference, 1001, "rk4"))
    assert not worker_threads()


def test_a_run_leaving_the_ring_reports_the_same_partial_run(window, qtbot):
    """POINT_NOT_REACHABLE_ERROR, with the very samples core.simulate's error carries as its partial run."""
    choose(window.controls.plot_mode_combo, "NO_PLOT")
    window.controls.tmin_spin.setValue(0.0)
    window.controls.tmax_spin.setValue(40.0)
    window.controls.x_edit.setText("0.5 + 0.05*t")  # leaves the ring (reach 1.8 m) at t = 26 s
    window.controls.y_edit.setText("0.1 + 0*t")
    with qtbot.waitSignal(window.messages.error_reported, timeout=WAIT_MS) as reported:
        window.commands.run.trigger()
    assert reported.args[0] == "POINT_NOT_REACHABLE_ERROR"
    result = window.model.runs[0].result
    reference = Reference.from_expression("0.5 + 0.05*t", "0.1 + 0*t", 0.0, 40.0, 0.001)
    with pytest.raises(core.SimulationError) as raised:
        simulate(Arm(1.0, 0.8), reference, vmax=1.0)
    expected = raised.value.partial
    assert result.status == expected.status and 20_000 < len(result) < 40_001
    assert_same_samples(result, expected)


def test_closing_the_window_mid_run_joins_the_worker(window, qtbot, quit_questions):
    set_circle(window, 2000.0)
    window.commands.run.trigger()
    job = window.runner.job
    qtbot.waitUntil(lambda: job.computed > 1, timeout=WAIT_MS)
    assert worker_threads()
    window.close()
    assert not worker_threads()
    assert window.model.runs[0].result.status == "stopped"


def test_the_worker_hands_out_rows_in_order_and_cancel_ends_it():
    reference = Reference.from_expression("0.6*cos(t)", "0.6*sin(t)", 0.0, 5.0, 0.001)
    worker = ComputeAhead(Simulator(Arm(1.0, 0.8), reference, 1.0), chunk=700)
    assert worker.computed == 1 and not worker.done  # the start pose, before the thread starts
    worker.start()
    assert worker.join(timeout=WAIT_MS / 1000)
    assert worker.done and worker.error is None and worker.computed == len(reference)
    pieces = [worker.take(start, start + 1234) for start in range(0, len(reference), 1234)]
    rows = np.concatenate([np.column_stack([getattr(p, name) for name in COLUMNS]) for p in pieces])
    np.testing.assert_array_equal(rows, simulate(Arm(1.0, 0.8), reference, vmax=1.0).columns())
    long = Reference.from_expression("0.6*cos(t)", "0.6*sin(t)", 0.0, 2000.0, 0.001)
    busy = ComputeAhead(Simulator(Arm(1.0, 0.8), long, 1.0), chunk=1000)
    busy.start()
    busy.cancel()
    assert busy.done and 1 <= busy.computed < len(long)
    with pytest.raises(ValueError, match="chunk must be at least 1"):
        ComputeAhead(Simulator(Arm(1.0, 0.8), reference, 1.0), chunk=0)


def test_a_worker_with_nothing_drawn_hands_out_chunk_ends_only():
    """The start pose and each chunk's last sample are handed out; the run itself is whole."""
    reference = Reference.from_expression("0.6*cos(t)", "0.6*sin(t)", 0.0, 5.0, 0.001)
    expected = simulate(Arm(1.0, 0.8), reference, vmax=1.0).columns()
    simulator = Simulator(Arm(1.0, 0.8), reference, 1.0)
    worker = ComputeAhead(simulator, chunk=700, latest_only=True)
    worker.start()
    assert worker.join(timeout=WAIT_MS / 1000) and worker.computed == len(reference)
    taken = worker.take(0, 2000)  # the start pose and the last sample of each chunk before sample 2000
    indices = [0, *range(700, 2000, 700)]
    np.testing.assert_array_equal(np.column_stack([getattr(taken, name) for name in COLUMNS]), expected[indices])
    last = worker.take(2000, len(reference))
    np.testing.assert_array_equal(np.column_stack([getattr(last, name) for name in COLUMNS])[-1], expected[-1])
    assert len(last) == len(range(2100, len(reference), 700)) + 1  # 2100, 2800, ... and the run's last sample
    np.testing.assert_array_equal(simulator.result().columns(), expected)  # the run itself is whole


def test_a_no_plot_run_in_the_window_reads_out_its_last_sample(window, qtbot):
    """Its worker publishes the latest sample only, and the readouts show the run's last one."""
    set_circle(window, 30.0, solver="euler")  # No plot
    window.commands.run.trigger()
    job = window.runner.job
    assert isinstance(job, PlaybackJob) and job.threaded and job._worker.latest_only
    qtbot.waitUntil(lambda: not window.runner.is_running, timeout=WAIT_MS)
    result = window.model.runs[0].result
    assert window.readouts.values["t"] == float(result.t[-1]) and window.readouts.values["q2"] == float(result.q2[-1])


def test_pause_holds_the_worker_and_resume_lets_it_go_on(window, qtbot):
    reference = set_circle(window, 2000.0)
    window.commands.run.trigger()
    job = window.runner.job
    qtbot.waitUntil(lambda: job.computed > 1, timeout=WAIT_MS)
    window.commands.pause.trigger()
    assert window.model.running.paused
    readings = [job.computed]

    def settled() -> bool:
        qtbot.wait(300)  # longer than a chunk: a worker still computing moves on meanwhile
        readings.append(job.computed)
        return readings[-1] == readings[-2]

    qtbot.waitUntil(settled, timeout=WAIT_MS)
    held_at = readings[-1]
    qtbot.wait(300)
    assert job.computed == held_at < len(reference)
    window.commands.pause.trigger()
    qtbot.waitUntil(lambda: job.computed > held_at, timeout=WAIT_MS)
    window.commands.stop.trigger()
    result = window.model.runs[0].result
    assert result.status == "stopped" and len(result) > held_at
    assert_same_samples(result, first_samples(reference, len(result), "euler"))


def test_no_automatic_garbage_collection_while_a_worker_runs():
    """A cycle holding a Qt object must never be collected on the worker thread: collection pauses while any
    worker runs and comes back once the GUI thread has seen the last one end."""
    import gc

    assert gc.isenabled()
    long = Reference.from_expression("0.6*cos(t)", "0.6*sin(t)", 0.0, 2000.0, 0.001)
    first = ComputeAhead(Simulator(Arm(1.0, 0.8), long, 1.0), chunk=1000)
    second = ComputeAhead(Simulator(Arm(1.0, 0.8), long, 1.0), chunk=1000)
    first.hold()
    first.start()
    assert not gc.isenabled()
    second.start()
    second.cancel()
    assert not gc.isenabled()  # the first is still running
    first.cancel()
    assert gc.isenabled()
    first.cancel()  # seen ended twice: counted once
    assert gc.isenabled()
