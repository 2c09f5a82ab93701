"""Simulation → Study…: the runs of a study, and the studies of an opened session, computed in slices from the event loop."""

from __future__ import annotations

from collections.abc import Sequence

from PySide6.QtCore import QObject

from app.model.jobs import Clock
from app.model.studies import runs_per_step
from app.services.progress import SlicedWork
from core.batch import release_spare_memory
from core.study import Study, StudyRecord, StudyRun


class SlicedStudy(SlicedWork):
    """The runs of one study, a step of :func:`app.model.studies.runs_per_step` runs at a time.

    The outcome is the :class:`core.study.StudyRecord`; after a cancel (outcome ``None``)
    ``run`` still holds the runs done, which the window keeps.
    """

    what = "A study"

    def __init__(self, study: Study, clock: Clock, parent: QObject | None = None) -> None:
        super().__init__(clock, "studyTimer", parent)
        self.run = StudyRun(study)
        self._runs_per_step = runs_per_step(self.run.samples_per_run())

    @property
    def fraction(self) -> float:
        """Share of the study's runs done."""
        return self.run.fraction

    def _open(self) -> None:
        """Nothing to prepare: the runs' references are built as their slices come."""

    def _work_until(self, deadline: float) -> bool:
        while not self.run.step(self._runs_per_step):
            if self._clock() >= deadline:
                return False
        return True

    def _commit(self) -> StudyRecord:
        return self.run.record()

    def _discard(self) -> None:
        """The summaries done stay in ``run``; the table the slices shared goes (a cancelled study too)."""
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
