"""The bounded drawing buffers, and the frame loop on a driven clock without a window."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from app.canvas.decimation import DecimatedSeries, GrowingColumns
from app.model.jobs import LiveJob, PlaybackJob
from app.services.runner import Runner
from core import Arm, LiveSimulator, Reference, Simulator
from tests.app.helpers import DrivenClock


@settings(max_examples=60, deadline=None)
@given(
    blocks=st.lists(st.integers(min_value=0, max_value=700), min_size=1, max_size=30),
    capacity=st.integers(min_value=2, max_value=300),
)
def test_decimation_keeps_a_uniform_stride_and_the_latest_sample(blocks, capacity):
    series = DecimatedSeries(2, capacity)
    total = 0
    for size in blocks:
        index = np.arange(total, total + size, dtype=float)
        series.append(index, -index)
        total += size
    if total == 0:
        assert len(series) == 0
        return
    kept = series.column(0)
    assert len(kept) <= capacity + 1
    stride = series.stride
    body = kept[:-1] if (total - 1) % stride else kept
    np.testing.assert_array_equal(body, np.arange(0, total, stride, dtype=float))
    assert kept[-1] == total - 1
    np.testing.assert_array_equal(series.column(1), -kept)


def test_growing_columns_keep_every_sample():
    columns = GrowingColumns(3, initial_capacity=2)
    for k in range(1000):
        columns.append(k, 2 * k, 3 * k)
    t, x, y = columns.copy_columns()
    np.testing.assert_array_equal(t, np.arange(1000))
    np.testing.assert_array_equal(y, 3 * np.arange(1000))


def test_the_runner_takes_time_from_its_clock_not_timer_ticks(qtbot):
    clock = DrivenClock()
    runner = Runner(clock)
    reference = Reference.from_expression("0.6*cos(t)", "0.6*sin(t)", 0.0, 2.0, 0.001)
    job = PlaybackJob(Simulator(Arm(1.0, 0.8), reference, vmax=1.0), speed=2.0)
    frames = []
    runner.frame_ready.connect(frames.append)
    runner.start(job)
    for _ in range(3):
        runner.tick()  # the clock did not move: nothing new to compute
    assert len(job.simulator) == 1
    clock.advance(0.25)
    runner.tick()
    assert job.simulated_time == pytest.approx(0.5, abs=1e-9)  # 2x speed
    assert sum(len(f) for f in frames) == 501
    with qtbot.waitSignal(runner.run_ended) as ended:
        clock.advance(10.0)
        runner.tick()
    result, error = ended.args
    assert error is None and len(result) == 2001
    assert not runner.timer.isActive() and not runner.is_running


def test_a_compute_budget_slows_playback_instead_of_jumping():
    """Each frame computes a few chunks at most, never the whole run, and the job says it fell behind."""
    readings = itertools.count()

    def slow_clock() -> float:
        return 0.004 * next(readings)  # every reading finds 4 ms more gone

    runner = Runner(slow_clock)
    reference = Reference.from_expression("0.6*cos(t)", "0.6*sin(t)", 0.0, 100.0, 0.001)
    job = PlaybackJob(Simulator(Arm(1.0, 0.8), reference, vmax=1.0), speed=1000.0)
    runner.start(job, compute_budget=0.010)
    runner.tick()
    # The budget allows a few chunks, never the whole run at once.
    assert 1 < len(job.simulator) <= 4 * 1000 + 1
    assert job.fell_behind
    runner.shutdown()


def test_a_live_job_pushes_the_resting_cursor_every_frame():
    clock = DrivenClock(50.0)
    job = LiveJob(LiveSimulator(Arm(1.0, 0.8), vmax=1.0, h=0.001))
    job.begin(clock(), 1.0, 0.0)
    clock.advance(0.01)
    job.cursor_moved(clock(), 1.0, 0.5)  # far too fast: the arm falls behind
    for _ in range(100):
        clock.advance(0.02)
        job.advance(clock(), clock, budget=1.0)
    latest = job.simulator.latest()
    assert latest[0] == pytest.approx(2.01, abs=1e-9)  # kept stepping while the cursor rested
    assert abs(latest[4] - 0.5) < 1e-6
    job.release(clock(), 1.0, 0.5)
    job.advance(clock(), clock, budget=1.0)
    assert job.finished and job.result().ok


@pytest.mark.parametrize("shortfall", [4.5e-13, 2e-12, 5e-10])
def test_a_release_a_hair_before_a_grid_time_still_ends_the_run(shortfall):
    # Seen in the window: released at 0.49999999999954525 s (h = 1 ms), the job kept waiting
    # for a step at 0.5 s that the core would only take on finish, and the run never ended.
    clock = DrivenClock(0.0)
    job = LiveJob(LiveSimulator(Arm(1.0, 0.8), vmax=1.0, h=0.001))
    job.begin(clock(), 1.0, 0.0)
    for k in range(1, 30):
        clock.advance(1 / 60)
        job.cursor_moved(clock(), 1.0 + 0.01 * k, 0.0)
        job.advance(clock(), clock, budget=1.0)
    job.release(0.5 - shortfall, 1.3, 0.0)
    for _ in range(3):
        clock.advance(1 / 60)
        job.advance(clock(), clock, budget=1.0)
    assert job.finished
    result = job.result()
    assert result.ok
    # The core's grid tolerance is 1e-9 steps: within it the release counts as 0.5 s.
    assert result.t[-1] == pytest.approx(0.5 if shortfall < 1e-12 else 0.499, abs=1e-12)
