"""What Simulation → Study… does: the dialog, a study's runs in slices with progress and Cancel, and a point opened as a run."""

from __future__ import annotations

from PySide6.QtCore import QObject
from PySide6.QtWidgets import QWidget

from app.model import WindowModel, session_mapping
from app.model.jobs import Clock
from app.model.studies import (
    LABELS,
    StudyShelf,
    make_study,
    study_base,
    study_choices,
    study_tolerance,
    study_values,
)
from app.services.messages import MessageCenter
from app.services.progress import LongWork
from app.study.study_dialog import StudyDialog
from app.study.study_work import SlicedStudy
from core import ResolvedRate, SimulationError
from core.session import replay_run
from core.study import StudyRecord
from core.vocabulary import Mode


class StudyCommands(QObject):
    """Opens the Study dialog, runs its study of the panel's Given signal and keeps the result in ``shelf``.

    A new study is added to the shelf (the dialog plots the latest; a session saves them
    all); a cancelled one keeps the runs it did. Clicking a point simulates that run from
    its record and adds it to the runs table, selected.
    """

    def __init__(
        self,
        parent: QWidget,
        model: WindowModel,
        long_work: LongWork,
        messages: MessageCenter,
        clock: Clock,
        shelf: StudyShelf,
    ) -> None:
        super().__init__(parent)
        self._parent = parent
        self.model = model
        self.long_work = long_work
        self.messages = messages
        self.clock = clock
        self.shelf = shelf
        self.dialog: StudyDialog | None = None
        self.work: SlicedStudy | None = None
        shelf.changed.connect(self._show_latest)
        model.parameters_changed.connect(self._say_what_is_studied)

    def open_dialog(self) -> StudyDialog:
        """Simulation → Study…: show the dialog (made once), not modal."""
        if self.dialog is None:
            dialog = StudyDialog(self._parent)
            dialog.run_requested.connect(self.run_study)
            dialog.cancel_requested.connect(self.cancel)
            dialog.plot.point_clicked.connect(self.open_point)
            self.dialog = dialog
            self._show_latest()
        self._say_what_is_studied()
        if self.dialog.isVisible():
            # Open already (perhaps behind the window): bring it to the front.
            self.dialog.raise_()
            self.dialog.activateWindow()
        else:
            self.dialog.show()
        return self.dialog

    def _say_what_is_studied(self) -> None:
        dialog = self.dialog
        if dialog is None or self.work is not None:
            return
        try:
            law = study_base(self.model).parameters.law
        except SimulationError:
            law = ResolvedRate()  # the note below says what to fix; until then λ and α are not offered
        dialog.offer(study_choices(law))
        if self.model.parameters.mode is not Mode.GIVEN:
            dialog.say("A study varies the Given-signal run: switch the mode to Given signal.", problem=True)
        elif not self.model.validation.ok:
            dialog.say(f"Fix the panel first: {self.model.state().problem}", problem=True)
        else:
            dialog.say("Studies the panel's Given signal with the panel's parameters, one run per value.")

    def run_study(self) -> bool:
        """Run study: build the study from the dialog and the panel, and start its runs; True when started."""
        dialog = self.dialog
        assert dialog is not None
        if self.model.is_running or self.model.work is not None:
            dialog.say("Wait for the run, export or replay going on to end (or Cancel it), then run the study.", True)
            return False
        try:
            values = study_values(dialog.from_edit.text(), dialog.to_edit.text(), dialog.count_edit.text(),
                                  dialog.list_edit.text())  # fmt: skip
            study = make_study(self.model, dialog.parameter, values, study_tolerance(dialog.tolerance_edit.text()))
        except SimulationError as error:
            dialog.say(error.message, problem=True)
            return False
        work = SlicedStudy(study, self.clock, self.long_work)
        self.work = work
        work.progressed.connect(lambda fraction: self._progressed(work, fraction))
        dialog.set_running(True)
        dialog.say(f"Running {study.describe()}…")
        self.long_work.start_sliced(work, self._ended, "Study")
        return True

    def _progressed(self, work: SlicedStudy, _fraction: float) -> None:
        if self.dialog is not None:
            self.dialog.say(f"Ran {len(work.run.summaries):,} of {work.run.total:,} runs…")

    def cancel(self) -> None:
        """Cancel (in the dialog, or the status bar's): stop the study, keeping the runs done."""
        if self.work is not None and not self.work.done:
            self.long_work.cancel()

    def _ended(self, outcome: StudyRecord | None, error: SimulationError | None) -> None:
        work = self.work
        assert work is not None
        self.work = None
        record = outcome if outcome is not None else work.run.record()
        if self.dialog is not None:
            self.dialog.set_running(False)
        if error is not None:
            self.messages.error(error)
        if record.summaries:
            self.shelf.add(record)
        failed = sum(1 for line in record.summaries if line.status.failed)
        done = f"{len(record.summaries):,} of {len(record.study):,} runs" if not record.complete else "every run"
        text = (
            f"Study of {LABELS[record.study.parameter]}: {done}{' (cancelled)' if not record.complete else ''}; "
            f"{failed:,} failed. Click a point to open its run."
        )
        if self.dialog is not None:
            self.dialog.say(text)
        self.messages.info(text)

    def _show_latest(self) -> None:
        if self.dialog is not None:
            self.dialog.plot.show_study(self.shelf.latest, self.dialog.chosen_metric)

    def open_point(self, index: int) -> int | None:
        """A point was clicked: simulate that run from its record, add it to the runs table and select it."""
        record = self.shelf.latest
        if record is None or self.model.is_running or self.model.refuse_while_busy("open a run of the study"):
            return None
        study = record.study
        run_record = study.record(index)
        result = replay_run(run_record)
        value = f"{study.parameter} = {study.values[index]:g}"
        if not len(result):
            self.messages.info(f"The run with {value} has no samples ({result.status}): nothing to open.")
            return None
        try:
            path = session_mapping.reference_path(run_record)
        except SimulationError:
            path = (result.x_ref, result.y_ref)
        run = self.model.runs.add(result, run_record.with_summary(result), path)
        self.model.select([run.number])
        self.messages.info(f"Run {run.number}: the study's run with {value} ({result.status})")
        return run.number
