"""The display-rate loop: a QTimer that advances the running job by the clock time elapsed and hands each frame's new samples on."""

from __future__ import annotations

import math
import time

from PySide6.QtCore import QObject, Qt, QTimer, Signal

from app.model.jobs import Clock, Job, PlaybackJob
from core import ERROR_CLASSES, RunResult, SimulationError

FRAME_INTERVAL_MS = 16
# Computing stops for the frame after this much clock time so drawing and input keep up.
FRAME_COMPUTE_BUDGET = 0.010
# With nothing to draw, a frame may compute longer: it only has to keep Stop responsive.
NO_PLOT_COMPUTE_BUDGET = 0.040
# With nothing to draw and the run computed on its worker thread, frames only show progress: this often.
PROGRESS_INTERVAL_MS = 100


class Runner(QObject):
    """Drives one job at a time from a QTimer at display rate; time always comes from ``clock``.

    Each tick advances the job to the clock (within a compute budget), emits
    ``frame_ready`` with the samples computed since the previous tick, and when the job
    is done emits ``run_ended`` with its result and the error that ended it (or ``None``).
    Tests call :meth:`tick` themselves with a clock they drive.
    """

    frame_ready = Signal(object)
    run_ended = Signal(object, object)

    def __init__(
        self,
        clock: Clock = time.perf_counter,
        parent: QObject | None = None,
        interval_ms: int = FRAME_INTERVAL_MS,
    ) -> None:
        super().__init__(parent)
        self.clock = clock
        self._timer = QTimer(self)
        self._timer.setObjectName("frameTimer")
        self._timer.setTimerType(Qt.TimerType.PreciseTimer)
        self._timer.setInterval(interval_ms)
        self._interval_ms = interval_ms
        self._timer.timeout.connect(self.tick)
        self._job: Job | None = None
        self._paused = False
        self.compute_budget = FRAME_COMPUTE_BUDGET
        self.started_at = math.nan
        """Clock reading when the running job started (for progress shown after a while)."""

    @property
    def timer(self) -> QTimer:
        """The display-rate timer (active only while a job runs and is not paused)."""
        return self._timer

    @property
    def job(self) -> Job | None:
        """The job being run, or ``None``."""
        return self._job

    @property
    def is_running(self) -> bool:
        """True while a job is being run (paused or not)."""
        return self._job is not None

    def start(self, job: Job, compute_budget: float = FRAME_COMPUTE_BUDGET) -> None:
        """Run ``job`` from now on; a job already running is stopped first."""
        if self._job is not None:
            self.stop()
        now = self.clock()
        self._job = job
        self._paused = False
        self.compute_budget = compute_budget
        self.started_at = now
        if isinstance(job, PlaybackJob):
            job.begin(now)
        self._timer.setInterval(self._interval_ms)  # a run that only shows progress may have slowed it
        self._timer.start()

    def pause(self) -> None:
        """Hold an offline playback (live runs follow the hand and cannot pause)."""
        if isinstance(self._job, PlaybackJob) and not self._paused:
            self._job.pause(self.clock())
            self._paused = True
            self._timer.stop()

    def resume(self) -> None:
        """Continue a paused playback."""
        if isinstance(self._job, PlaybackJob) and self._paused:
            self._job.resume(self.clock())
            self._paused = False
            self._timer.start()

    def tick(self) -> None:
        """One frame: advance the job to the clock, hand over the new samples, end the job when it is done."""
        job = self._job
        if job is None or self._paused:
            return
        now = self.clock()
        error: SimulationError | None = None
        try:
            job.advance(now, self.clock, self.compute_budget)
        except SimulationError as raised:
            error = raised
        samples = job.take_new_samples()
        if len(samples):
            self.frame_ready.emit(samples)
        if error is not None:
            self._end(error.partial if error.partial is not None else job.result(), error)
        elif job.finished:
            self._end(job.result(), None)

    def stop(self) -> None:
        """End the running job now, keeping what it computed; ``run_ended`` is emitted as usual."""
        job = self._job
        if job is None:
            return
        result = job.stop(self.clock())
        samples = job.take_new_samples()
        if len(samples):
            self.frame_ready.emit(samples)
        error = None
        if result.failed:
            error_class = ERROR_CLASSES.get(result.status)
            error = error_class(result.message, result) if error_class else None
        self._end(result, error)

    def shutdown(self) -> None:
        """Stop the timer and drop the job without emitting anything (the window is closing); its worker is joined."""
        self._timer.stop()
        if isinstance(self._job, PlaybackJob):
            self._job.cancel()
        self._job = None
        self._paused = False

    def _end(self, result: RunResult, error: SimulationError | None) -> None:
        self._timer.stop()
        self._job = None
        self._paused = False
        self.run_ended.emit(result, error)
