"""Simulation → Study…: the runs of a study, and the studies of an opened session, computed in slices from the event loop."""

from __future__ import annotations

from collections.abc import Sequence

from PySide6.QtCore import QObject

from app.model.jobs import Clock
from app.model.studies import StepSizer, runs_per_step
from app.model.study_ahead import StudyAhead
from app.services.progress import SLICE_SECONDS, SlicedWork
from core.batch import release_spare_memory
from core.study import Study, StudyRecord, StudyRun
from core.summary import RunSummary

#: How often a slice takes the summaries a study's worker thread has published (ms): points drawn soon after their
#: step, without a busy loop competing with the thread.
POLL_MILLISECONDS = 20


class SlicedStudy(SlicedWork):
    """The runs of one study: on a worker thread (:class:`app.model.study_ahead.StudyAhead`) whose summaries each
    slice takes, or, with ``in_thread`` False (a window on a test's clock), in steps of the slices themselves, sized
    by :class:`app.model.studies.StepSizer` to the pace measured.

    The outcome is the :class:`core.study.StudyRecord`; after a cancel (outcome ``None``)
    :meth:`record` still holds the runs done, which the window keeps (a thread finishes the
    step it is in, whose runs are dropped). Its first slice is short, so the first points are
    drawn soon.
    """

    what = "A study"
    first_slice_seconds = SLICE_SECONDS

    def __init__(self, study: Study, clock: Clock, parent: QObject | None = None, in_thread: bool = False) -> None:
        super().__init__(clock, "studyTimer", parent)
        self.run = StudyRun(study)
        self.sizer = StepSizer(self.run.samples_per_run(), self.run.stepped_together())
        #: The worker thread computing the runs (``None``: the slices compute them).
        self.ahead = StudyAhead(self.run, self.sizer.runs, self.sizer.most) if in_thread else None
        self._taken: list[RunSummary] = []
        if in_thread:
            self._timer.setInterval(POLL_MILLISECONDS)

    @property
    def summaries(self) -> list[RunSummary]:
        """The summaries of the runs done so far, in order."""
        return self._taken if self.ahead is not None else self.run.summaries

    @property
    def total(self) -> int:
        """How many runs the study has."""
        return self.run.total

    @property
    def fraction(self) -> float:
        """Share of the study's runs done."""
        return 1.0 if not self.total else len(self.summaries) / self.total

    def record(self) -> StudyRecord:
        """The study with the summaries of the runs done so far."""
        return StudyRecord(self.run.study, tuple(self.summaries))

    def _open(self) -> None:
        """Start the worker thread, if there is one; the runs' references are built as their steps come."""
        if self.ahead is not None:
            self.ahead.start()

    def _work_until(self, deadline: float) -> bool:
        if self.ahead is not None:
            return self._take(self.ahead)
        while True:
            runs = self.sizer.runs
            started = self._clock()
            if self.run.step(runs):
                return True
            self.sizer.took(self._clock() - started, runs)
            if self._clock() >= deadline:
                return False

    def _take(self, ahead: StudyAhead) -> bool:
        """The summaries the thread has published; True once it has finished (raising the error it ended with)."""
        self._taken, finished = ahead.take()
        if not finished:
            return False
        ahead.join()
        ahead.raise_crash()
        if ahead.error is not None:
            raise ahead.error
        return True

    def _commit(self) -> StudyRecord:
        return self.record()

    def _discard(self) -> None:
        """The summaries done stay; the table the slices shared goes (the thread lets it go as it ends)."""
        if self.ahead is not None:
            self.ahead.cancel()
        else:
            release_spare_memory()


class StudiesReplay(SlicedWork):
    """Opening a session: each of its studies run again (as many runs as it recorded) and compared with its summaries.

    The outcome is ``(replayed, differing)``: the replayed records and, for each, the
    indices of the runs whose summary came out different.
    """

    what = "Replaying the session's studies"

    def __init__(self, recorded: Sequence[StudyRecord], clock: Clock, parent: QObject | None = None) -> None:
        super().__init__(clock, "studiesReplayTimer", parent)
        self.recorded = list(recorded)
        self.replayed: list[StudyRecord] = []
        self.differing: list[list[int]] = []
        self._total = sum(len(record.summaries) for record in self.recorded)
        self._run: StudyRun | None = None

    @property
    def fraction(self) -> float:
        """Share of the recorded runs replayed."""
        done = sum(len(record.summaries) for record in self.replayed)
        current = 0 if self._run is None else len(self._run.summaries)
        return 1.0 if not self._total else (done + current) / self._total

    def _open(self) -> None:
        """Nothing to prepare."""

    def _work_until(self, deadline: float) -> bool:
        while len(self.replayed) < len(self.recorded):
            recorded = self.recorded[len(self.replayed)]
            if self._run is None:
                self._run = StudyRun(recorded.study, len(recorded.summaries))
            run = self._run
            if run.done or run.step(runs_per_step(run.samples_per_run())):
                self.replayed.append(run.record())
                self.differing.append(run.differing(recorded))
                self._run = None
            if len(self.replayed) < len(self.recorded) and self._clock() >= deadline:
                return False
        return True

    def _commit(self) -> tuple[list[StudyRecord], list[list[int]]]:
        return self.replayed, self.differing

    def _discard(self) -> None:
        self._run = None
        release_spare_memory()
