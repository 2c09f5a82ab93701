"""What Simulation → Study… does: the dialog, a study's runs in slices with progress and Cancel, and a point opened as a run."""

from __future__ import annotations

import math

from PySide6.QtCore import QObject, QSettings, QTimer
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
from app.model.study_ahead import StudyAhead
from app.model.study_form import NO_SECOND, StudyForm
from app.services.messages import MessageCenter
from app.services.progress import LongWork
from app.study.study_dialog import StudyDialog
from app.study.study_work import SlicedStudy
from core import ResolvedRate, SimulationError
from core.session import replay_run
from core.study import Study, StudyRecord
from core.vocabulary import Mode

#: Where the fields of the last study run are kept between launches.
SETTINGS_GROUP = "study"
#: While a study runs its plot is redrawn at most this often (clock seconds), and after its first slice ...
REDRAW_SECONDS = 0.1
#: ... and never sooner than this many times the last redraw took.
REDRAW_SHARE = 5.0
#: The dialog's size when it first opens, if the screen has room (pixels).
DIALOG_SIZE = (860, 740)
#: How often a cancelled study's thread, finishing the step it was in, is looked at until it has ended (ms).
REAP_MILLISECONDS = 50


class StudyCommands(QObject):
    """Opens the Study dialog, runs its study of the panel's Given signal and keeps the result in ``shelf``.

    A new study is added to the shelf and shown, its points drawn as its slices come; the
    dialog lists the shelf's studies to choose from (a session saves them all); a cancelled
    one keeps the runs it did. Clicking a point simulates that run from its record and adds it
    to the runs table, selected. The fields of the last study run are kept in ``settings``.
    With ``in_thread`` a study's runs are computed on a worker thread.
    """

    def __init__(
        self,
        parent: QWidget,
        model: WindowModel,
        long_work: LongWork,
        messages: MessageCenter,
        clock: Clock,
        shelf: StudyShelf,
        settings: QSettings | None = None,
        in_thread: bool = False,
    ) -> None:
        super().__init__(parent)
        self._parent = parent
        self.model = model
        self.long_work = long_work
        self.messages = messages
        self.clock = clock
        self.shelf = shelf
        self.settings = settings
        self.in_thread = in_thread
        self.dialog: StudyDialog | None = None
        # Threads of cancelled studies still finishing their step: looked at until they have ended.
        self._finishing: list[StudyAhead] = []
        self._reaper = QTimer(self)
        self._reaper.setObjectName("studyThreadReaper")
        self._reaper.setInterval(REAP_MILLISECONDS)
        self._reaper.timeout.connect(self._reap)
        self.work: SlicedStudy | None = None
        self._drawn_at, self._redraw_every = -math.inf, REDRAW_SECONDS
        shelf.changed.connect(self._show_current)
        shelf.opened.connect(self._show_current_form)
        model.parameters_changed.connect(self._say_what_is_studied)

    def open_dialog(self) -> StudyDialog:
        """Simulation → Study…: show the dialog (made once), not modal."""
        if self.dialog is None:
            dialog = StudyDialog(self._parent)
            dialog.run_requested.connect(self.run_study)
            dialog.cancel_requested.connect(self.cancel)
            dialog.study_chosen.connect(self.choose_study)
            dialog.plot.point_clicked.connect(self.open_point)
            dialog.map.cell_clicked.connect(self.open_point)
            self.dialog = dialog
            self._say_what_is_studied()  # the parameters offered, before the kept fields choose one
            dialog.show_form(self._kept_form())
            self._show_current()
            self._show_current_form()
            # Room for the plot, within the screen (a small one is 1024 × 640).
            screen = dialog.screen().availableGeometry()
            dialog.resize(min(DIALOG_SIZE[0], screen.width()), min(DIALOG_SIZE[1], screen.height() - 40))
        self._say_what_is_studied()
        if self.dialog.isVisible():
            # Open already (perhaps behind the window): bring it to the front.
            self.dialog.raise_()
            self.dialog.activateWindow()
        else:
            self.dialog.show()
        return self.dialog

    def _kept_form(self) -> StudyForm:
        if self.settings is None:
            return StudyForm()
        self.settings.beginGroup(SETTINGS_GROUP)
        try:
            return StudyForm.from_settings({key: self.settings.value(key) for key in self.settings.childKeys()})
        finally:
            self.settings.endGroup()

    def _keep_form(self, form: StudyForm) -> None:
        if self.settings is None:
            return
        self.settings.beginGroup(SETTINGS_GROUP)
        for key, text in form.settings().items():
            self.settings.setValue(key, text)
        self.settings.endGroup()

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

    def _study_of(self, form: StudyForm) -> Study:
        """The study the fields ask for, of the panel's Given signal; ARG_ERROR naming the field to fix."""
        values = study_values(form.start, form.stop, form.count, form.listed)
        tolerance = study_tolerance(form.tolerance)
        if form.second_parameter == NO_SECOND:
            return make_study(self.model, form.parameter, values, tolerance)
        second = study_values(form.second_start, form.second_stop, form.second_count, field="Across ")
        return make_study(self.model, form.parameter, values, tolerance, form.second_parameter, second)

    def run_study(self) -> bool:
        """Run study: build the study from the dialog and the panel, and start its runs; True when started."""
        dialog = self.dialog
        assert dialog is not None
        if self.model.is_running or self.model.work is not None:
            dialog.say("Wait for the run, export or replay going on to end (or Cancel it), then run the study.", True)
            return False
        form = dialog.form()
        try:
            study = self._study_of(form)
        except SimulationError as error:
            dialog.say(error.message, problem=True)
            return False
        self._keep_form(form)
        work = SlicedStudy(study, self.clock, self.long_work, self.in_thread)
        self.work = work
        work.progressed.connect(lambda fraction: self._progressed(work, fraction))
        dialog.set_running(True)
        dialog.say(f"Running {study.describe()}…")
        # The new study's plot from the start, empty until its first slice: never the study shown before.
        dialog.show_study(StudyRecord(study))
        self._drawn_at, self._redraw_every = -math.inf, REDRAW_SECONDS
        self.long_work.start_sliced(work, self._ended, "Study")
        return True

    def _progressed(self, work: SlicedStudy, _fraction: float) -> None:
        dialog = self.dialog
        if dialog is None:
            return
        dialog.say(f"Ran {len(work.summaries):,} of {work.total:,} runs…")
        now = self.clock()
        if work.summaries and now - self._drawn_at >= self._redraw_every:
            self._drawn_at = now
            dialog.show_study(work.record())
            # Painted now: the study's next slice comes before the event loop's own repaint would.
            dialog.paint_now()
            # A redraw of thousands of points is slow (slower still beside the study's thread): never more than a
            # fifth of the window's time, so a click is answered soon.
            self._redraw_every = max(REDRAW_SECONDS, REDRAW_SHARE * (self.clock() - now))

    def cancel(self) -> None:
        """The dialog's Cancel: say "Cancelling…" (painted at once) and stop the study, keeping the runs done."""
        work = self.work
        if work is None or work.done:
            return
        if self.dialog is not None:
            self.dialog.set_cancelling()
        work.cancel()

    def _ended(self, outcome: StudyRecord | None, error: SimulationError | None) -> None:
        work = self.work
        assert work is not None
        self.work = None
        record = outcome if outcome is not None else work.record()
        if work.ahead is not None and not work.ahead.seen_ended():
            self._finishing.append(work.ahead)
            self._reaper.start()
        if self.dialog is not None:
            self.dialog.set_running(False)
        if error is not None:
            self.messages.error(error)
        if record.summaries:
            self.shelf.add(record)
        else:
            self._show_current()  # nothing was run: the study shown before comes back
        failed = sum(1 for line in record.summaries if line.status.failed)
        done = f"{len(record.summaries):,} of {len(record.study):,} runs" if not record.complete else "every run"
        studied = " × ".join(LABELS[parameter] for _, parameter, _ in record.study.axes_named())
        text = (
            f"Study of {studied}: {done}{' (cancelled)' if not record.complete else ''}; "
            f"{failed:,} failed. Click a {'cell' if record.study.is_grid else 'point'} to open its run."
        )
        if self.dialog is not None:
            self.dialog.say(text)
        self.messages.info(text)

    def _reap(self) -> None:
        self._finishing = [ahead for ahead in self._finishing if not ahead.seen_ended()]
        if not self._finishing:
            self._reaper.stop()

    def shutdown(self) -> None:
        """The window closes: wait for the threads of cancelled studies (a step each at most)."""
        for ahead in self._finishing:
            ahead.join()
        self._finishing = []
        self._reaper.stop()

    def choose_study(self, index: int) -> None:
        """A study picked from the dialog's list: show it, and its values in the fields."""
        if self.work is not None:
            return
        self.shelf.choose(index)
        self._show_current_form()

    def _show_current(self) -> None:
        dialog = self.dialog
        if dialog is None:
            return
        dialog.list_studies(self.shelf.names(), self.shelf.shown)
        if self.work is None:
            dialog.show_study(self.shelf.current)

    def _show_current_form(self) -> None:
        record = self.shelf.current
        if self.dialog is not None and record is not None and self.work is None:
            self.dialog.show_form(StudyForm.of_study(record.study, self.dialog.chosen_metric))

    def open_point(self, index: int) -> int | None:
        """A point was clicked: simulate that run from its record, add it to the runs table and select it."""
        record = self.dialog.shown_record if self.dialog is not None else None
        if record is None or self.model.is_running or self.model.refuse_while_busy("open a run of the study"):
            return None
        study = record.study
        run_record = study.record(index)
        result = replay_run(run_record)
        value = ", ".join(f"{parameter} = {number:g}" for parameter, number in study.settings(index))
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
