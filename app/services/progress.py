"""Long work with a progress bar and Cancel: offline runs computed at once, and exports or replays done in slices from the event loop."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from PySide6.QtCore import QObject, QTimer, Signal
from PySide6.QtWidgets import QHBoxLayout, QProgressBar, QStatusBar, QToolButton, QWidget

from app.model import WindowModel, Work, WorkKind
from app.model.jobs import Clock, PlaybackJob
from app.model.texts import wrap_tip
from app.services.runner import Runner
from core import CsvWriter, RunResult, SampleBlock, SimulationError

# Work that has gone on this long (clock seconds) gets a progress bar; shorter work just happens.
SHOW_AFTER = 0.5
# Each slice of an export writes this many rows, then checks the budget.
EXPORT_ROWS_PER_CHUNK = 20_000
# Sliced work (exports, replays) runs for at most this long per event-loop turn, so the window keeps painting and Cancel works.
SLICE_SECONDS = 0.030
# Sliced work runs this long synchronously first: small exports and replays are done before the call returns.
FIRST_SLICE_SECONDS = 0.25
PROGRESS_STEPS = 1000


class ProgressIndicator(QWidget):
    """A status-bar progress bar with a Cancel button; hidden when nothing long is going on."""

    cancel_requested = Signal()

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.setObjectName("progressIndicator")
        layout = QHBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        self.bar = QProgressBar()
        self.bar.setObjectName("progressBar")
        self.bar.setRange(0, PROGRESS_STEPS)
        self.bar.setFixedWidth(220)
        self.bar.setTextVisible(True)
        self.cancel_button = QToolButton()
        self.cancel_button.setObjectName("progressCancelButton")
        self.cancel_button.setText("Cancel")
        self.cancel_button.setToolTip(
            wrap_tip(
                "Stop this work: a run keeps what was computed, an export writes nothing, opening a session changes nothing"
            )
        )
        self.cancel_button.clicked.connect(self.cancel_requested)
        layout.addWidget(self.bar)
        layout.addWidget(self.cancel_button)
        self.hide()

    def show_progress(self, label: str, fraction: float) -> None:
        """Show ``fraction`` (0..1) done, with ``label`` on the bar."""
        value = int(round(PROGRESS_STEPS * min(max(fraction, 0.0), 1.0)))
        if self.bar.value() != value:
            self.bar.setValue(value)
        self.bar.setFormat(f"{label} %p%")
        if not self.isVisible():
            self.show()


class SlicedWork(QObject):
    """Long work done a slice at a time from a zero-interval QTimer, so the window keeps painting and Cancel works.

    ``start`` opens the work and does a first slice (small work is done before it
    returns); the timer does the rest. ``progressed`` carries the share done (0..1);
    ``ended`` carries ``(outcome, error)`` once: what the work made, or ``None`` when
    cancelled or failed (``error`` is the SimulationError, or ``None`` for a cancel).
    Subclasses say how to open, work until a deadline, commit and discard, and name
    themselves in :attr:`what` for messages.
    """

    progressed = Signal(float)
    ended = Signal(object, object)
    #: The work in a sentence: "<what> is going on".
    what = "Long work"
    #: How long the first slice, done before :meth:`start` returns, may take (work that shows its progress as it
    #: goes, as a study's points do, takes a short one).
    first_slice_seconds = FIRST_SLICE_SECONDS

    def __init__(self, clock: Clock, timer_name: str, parent: QObject | None = None) -> None:
        super().__init__(parent)
        self._clock = clock
        self.started_at = math.nan
        self.done = False
        self._timer = QTimer(self)
        self._timer.setObjectName(timer_name)
        self._timer.setInterval(0)
        self._timer.timeout.connect(self.step)

    @property
    def fraction(self) -> float:
        """Share of the work done so far (0..1)."""
        raise NotImplementedError

    def start(self) -> None:
        """Open and do a first slice; raises FILE_ERROR at once. Continues from the event loop if not done."""
        self.started_at = self._clock()
        self._open()
        self._run_slice(self.first_slice_seconds)
        if not self.done:
            self._timer.start()

    def step(self) -> None:
        """One slice of the work (the timer calls this; tests may too)."""
        if not self.done:
            self._run_slice(SLICE_SECONDS)

    def cancel(self) -> None:
        """Stop and drop what was done (an export leaves any earlier file at its target as it was)."""
        if not self.done:
            self._finish(None, None)

    def _run_slice(self, seconds: float) -> None:
        try:
            if not self._work_until(self._clock() + seconds):
                self.progressed.emit(self.fraction)
                return
            outcome = self._commit()
        except SimulationError as error:
            self._finish(None, error)
            return
        self._finish(outcome, None)

    def _finish(self, outcome: object, error: SimulationError | None) -> None:
        self.done = True
        self._timer.stop()
        self._discard()
        self.ended.emit(outcome, error)

    # What each kind of work does.
    def _open(self) -> None:
        """Get ready (an export creates its temporary target); raise FILE_ERROR if that is not possible."""
        raise NotImplementedError

    def _work_until(self, deadline: float) -> bool:
        """Work until the clock reaches ``deadline`` (at least one piece); True when everything is done."""
        raise NotImplementedError

    def _commit(self) -> object:
        """Put the complete work in place and return the outcome; FILE_ERROR on failure."""
        raise NotImplementedError

    def _discard(self) -> None:
        """Remove whatever is temporary (nothing after a commit). Called once, at the end."""
        raise NotImplementedError


class SlicedExport(SlicedWork):
    """An export written in slices: the outcome ``ended`` carries is the written path; nothing half-written is kept."""

    what = "An export"

    def _commit(self) -> Path:
        """Put the complete file(s) in place and return the path; FILE_ERROR on failure."""
        raise NotImplementedError


class CsvExport(SlicedExport):
    """Writes runs with :class:`core.CsvWriter` a slice at a time; an earlier file is replaced only by a complete one."""

    def __init__(
        self,
        path: str | Path,
        runs: Sequence[RunResult],
        numbers: Sequence[int],
        clock: Clock,
        parent: QObject | None = None,
    ) -> None:
        super().__init__(clock, "exportTimer", parent)
        self.path = Path(path)
        self._runs = list(runs)
        # The runs' own numbers go in the run column, as the table shows them.
        self._numbers = list(numbers)
        self.total_rows = sum(len(run) for run in self._runs)
        self._writer: CsvWriter | None = None
        self._run_index = 0
        self._row_index = 0

    @property
    def fraction(self) -> float:
        """Share of the rows written so far."""
        if self._writer is None or not self.total_rows:
            return 1.0 if self.done else 0.0
        return self._writer.rows_written / self.total_rows

    def _open(self) -> None:
        self._writer = CsvWriter(self.path)

    def _work_until(self, deadline: float) -> bool:
        writer = self._writer
        assert writer is not None
        while self._run_index < len(self._runs):
            table = self._runs[self._run_index].columns()
            if self._row_index < len(table):
                stop = self._row_index + EXPORT_ROWS_PER_CHUNK
                writer.write_rows(self._numbers[self._run_index], table[self._row_index : stop])
                self._row_index = stop
            if self._row_index >= len(table):
                self._run_index += 1
                self._row_index = 0
            if self._clock() >= deadline and self._run_index < len(self._runs):
                return False
        return True

    def _commit(self) -> Path:
        assert self._writer is not None
        return self._writer.commit()

    def _discard(self) -> None:
        if self._writer is not None:
            self._writer.abort()  # does nothing after a commit


class LongWork(QObject):
    """Shows progress for offline runs computed as fast as possible and for sliced work (exports, replays), and cancels them.

    ``stop_run`` is the window's Stop (a cancelled run keeps its samples, status
    "stopped"); progress appears once work has gone on for :data:`SHOW_AFTER` seconds.
    What is going on is the window model's :attr:`app.model.WindowModel.work`: this
    object sets it when sliced work starts and ends.
    """

    def __init__(
        self,
        runner: Runner,
        status_bar: QStatusBar,
        stop_run: Callable[[], None],
        clock: Clock,
        model: WindowModel,
        parent: QObject | None = None,
    ) -> None:
        super().__init__(parent)
        self._model = model
        self._runner = runner
        self._stop_run = stop_run
        self._clock = clock
        self.indicator = ProgressIndicator()
        status_bar.addPermanentWidget(self.indicator)
        self.indicator.cancel_requested.connect(self.cancel)
        # One piece of sliced work at a time: the bar and its Cancel follow a single one.
        self.work: SlicedWork | None = None
        self._work_label = "Exporting"
        runner.frame_ready.connect(self._on_frame)
        runner.run_ended.connect(self._on_run_ended)

    @property
    def busy(self) -> bool:
        """True while sliced work (an export, opening a session, re-running) is going on."""
        return self._model.work is not None

    @property
    def export(self) -> SlicedExport | None:
        """The latest sliced work if it is an export."""
        return self.work if isinstance(self.work, SlicedExport) else None

    @property
    def exporting(self) -> bool:
        """True while an export is being written."""
        work = self._model.work
        return work is not None and work.kind is WorkKind.EXPORT

    @property
    def what(self) -> str:
        """The sliced work going on, in words ("An export"), or "" when none is."""
        work = self._model.work
        return "" if work is None else work.what

    @property
    def replaying(self) -> bool:
        """True while sliced work other than an export (opening a session, re-running) is going on."""
        return self._model.replaying

    def _on_frame(self, samples: SampleBlock) -> None:
        job = self._runner.job
        if not isinstance(job, PlaybackJob) or not math.isinf(job.speed) or self.busy:
            return
        if self._clock() - self._runner.started_at < SHOW_AFTER:
            return
        self.indicator.show_progress("Computing", job.computed / max(1, len(job.simulator.reference)))

    def _on_run_ended(self, *_: object) -> None:
        if not self.busy:
            self.indicator.hide()

    def start_export(
        self,
        path: str | Path,
        runs: Sequence[RunResult],
        numbers: Sequence[int],
        on_end: Callable[[Path | None, SimulationError | None], None],
    ) -> CsvExport:
        """Write ``runs`` (numbered ``numbers``) to ``path`` in slices; ``on_end(path or None, error or None)`` is
        called once. Raises FILE_ERROR at once."""
        export = CsvExport(path, runs, numbers, self._clock, self)
        self.start_sliced(export, on_end)
        return export

    def start_sliced(
        self, work: SlicedWork, on_end: Callable[[Any, SimulationError | None], None], label: str = "Exporting"
    ) -> None:
        """Start ``work`` (a child of this object) with ``label`` on the bar; ``on_end(outcome, error)`` is called once.

        Raises FILE_ERROR at once.
        """
        self.work = work
        self._work_label = label
        work.progressed.connect(self._work_progressed)

        def ended(outcome: Any, error: SimulationError | None) -> None:
            self.indicator.hide()
            work.deleteLater()
            self._model.set_work(None)
            on_end(outcome, error)

        work.ended.connect(ended)
        kind = WorkKind.EXPORT if isinstance(work, SlicedExport) else WorkKind.REPLAY
        self._model.set_work(Work(kind, work.what))
        try:
            work.start()
        except SimulationError:
            self.work = None
            self._model.set_work(None)
            work.deleteLater()
            raise

    def _work_progressed(self, fraction: float) -> None:
        work = self.work
        if work is not None and self._clock() - work.started_at >= SHOW_AFTER:
            self.indicator.show_progress(self._work_label, fraction)

    def cancel(self) -> None:
        """Cancel: the sliced work (an export leaves any earlier file), or the run computed at once (keeping its samples)."""
        if self.busy:
            assert self.work is not None
            self.work.cancel()
        elif self._runner.is_running:
            self._stop_run()
        self.indicator.hide()
