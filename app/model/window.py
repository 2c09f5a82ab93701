"""The window's state in one place: parameters, the given reference, pending strokes, the run queue, runs, selection (no Qt).

Commands come in as method calls (from widgets, menus, the frame loop); what changed goes
out through :class:`Event` s the window subscribes to. Nothing here knows about Qt, so
every behaviour is tested headless.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, replace

from app.model import loaded_files, session_mapping, texts
from app.model.batch import ActiveRun, Batch, failed_result, given_runs
from app.model.events import Event
from app.model.jobs import LiveJob
from app.model.loaded_files import LoadedReference as LoadedReference  # also known here, as before
from app.model.loaded_files import with_loaded_values
from app.model.parameters import FILE_PRESET, Parameters, Validation, validate
from app.model.playhead import Playhead
from app.model.runs import Path, Run, RunList
from app.model.strokes import PendingStrokes
from app.model.ui_state import Activity, WindowState, Work, WorkKind
from core import Arm, Reference, RunResult, RunStatus, SimulationError
from core.inputs import Stroke
from core.law import Law
from core.reference import first_point_violation
from core.session import RunRecord, Session
from core.vocabulary import Mode


@dataclass(frozen=True)
class Selection:
    """The runs selected in the table, by number, and the one in focus (shown in the time plots)."""

    numbers: tuple[int, ...] = ()
    focus: int | None = None


class WindowModel:
    """Owns what the window shows and does; widgets send commands and render what the events say changed."""

    def __init__(self, parameters: Parameters | None = None, preset: str = "example1") -> None:
        self.parameters = parameters if parameters is not None else Parameters()
        self.preset = preset
        self.loaded: LoadedReference | None = None
        self.validation: Validation = Validation()
        self.pending = PendingStrokes()
        self.runs = RunList()
        self.selection = Selection()
        self.playhead = Playhead()
        self.running: ActiveRun | None = None
        self.work: Work | None = None
        self._batch: Batch | None = None
        # What changed, for the window to render.
        self.parameters_changed: Event[()] = Event()
        self.parameters_replaced: Event[()] = Event()
        self.pending_changed: Event[()] = Event()
        self.queued: Event[list[Path]] = Event()
        self.selection_changed: Event[()] = Event()
        self.run_started: Event[ActiveRun] = Event()
        #: A Run (or a live run) ended: the batch says which strokes it took and which runs it made of them.
        self.batch_finished: Event[Batch] = Event()
        self.canvas_cleared: Event[()] = Event()
        self.state_changed: Event[()] = Event()
        #: The user changed what the next run would use (parameters, strokes): messages about the old may go.
        self.inputs_changed: Event[()] = Event()
        # What the user is told (the window routes these to its one message path).
        self.info: Event[str] = Event()
        self.error: Event[SimulationError] = Event()
        self.dismissed: Event[()] = Event()
        for event in (self.runs.added, self.runs.removed, self.runs.reset):
            event.connect(lambda *_: self.state_changed.emit())
        self._revalidate()

    # ------------------------------------------------------------ state
    def state(self) -> WindowState:
        """The state that decides what the user may do (see :func:`app.model.ui_state.ui_state`)."""
        running = self.running
        activity = Activity.IDLE if running is None else Activity.LIVE if running.live else Activity.PLAYBACK
        return WindowState(
            mode=self.parameters.mode,
            fields_valid=self.validation.ok,
            pending_strokes=len(self.pending),
            runs=len(self.runs),
            activity=activity,
            paused=running is not None and running.paused,
            work=self.work,
            problem=next(iter(self.validation.problems.values()), ""),
        )

    @property
    def is_running(self) -> bool:
        """True while a run is being computed (or played back, or followed live)."""
        return self.running is not None

    @property
    def replaying(self) -> bool:
        """True while a session is being opened or the runs re-run: nothing may add or change runs."""
        return self.work is not None and self.work.kind is WorkKind.REPLAY

    @property
    def given_reference(self) -> Reference | None:
        """The reference Run would simulate in Given signal mode (``None`` while fields are invalid)."""
        return self.validation.reference

    def mode_hint(self) -> str:
        """What to do next in the current mode, for the status bar."""
        return texts.mode_hint(self.parameters.mode, len(self.pending))

    # ------------------------------------------------------------ parameters
    def set_parameters(self, parameters: Parameters, preset: str | None = None) -> None:
        """The panel's values changed (``preset``: the preset selector's key, when it changed too)."""
        preset = self.preset if preset is None else preset
        if parameters == self.parameters and preset == self.preset:
            return
        mode_changed = parameters.mode is not self.parameters.mode
        file_chosen = preset == FILE_PRESET and (mode_changed or preset != self.preset)
        self.parameters = with_loaded_values(parameters, self.loaded) if file_chosen else parameters
        self.preset = preset
        self._revalidate()
        if self.parameters != parameters:
            self.parameters_replaced.emit()
        if mode_changed:
            self.info.emit(self.mode_hint())

    def use_reference(self, reference: Reference, name: str, label: str | None = None) -> None:
        """Make ``reference`` the given signal, as a loaded file named ``name`` (``label`` in the preset list)."""
        self.loaded = LoadedReference(reference, name, label or f"File: {name}")
        mode_changed = self.parameters.mode is not Mode.GIVEN
        self.parameters = with_loaded_values(replace(self.parameters, mode=Mode.GIVEN), self.loaded)
        self.preset = FILE_PRESET
        self._revalidate()
        self.parameters_replaced.emit()
        if mode_changed:
            self.info.emit(self.mode_hint())

    @property
    def file_in_use(self) -> LoadedReference | None:
        """The loaded reference, while the preset selector has it chosen (else Run does not use it)."""
        return self.loaded if self.preset == FILE_PRESET else None

    def _revalidate(self) -> None:
        loaded = self.file_in_use
        self.validation = validate(self.parameters, None if loaded is None else loaded.reference)
        self.pending.check(self.validation.arm if self.validation.ok else None, self.parameters)
        self.inputs_changed.emit()
        self.parameters_changed.emit()
        self.state_changed.emit()

    # ------------------------------------------------------------ running offline
    def run(self, *, laws: Sequence[Law] = ()) -> None:
        """Run (F5): the given signal (once under each of ``laws``: Compare the three laws), or each drawn stroke."""
        if self.running is not None or self.replaying:
            return
        if not self.validation.ok or self.validation.arm is None:
            self.info.emit("Fix the fields marked in red, then Run.")
            return
        parameters = self.parameters
        if parameters.mode is Mode.LIVE:
            self.info.emit(self.mode_hint())
            return
        self.dismissed.emit()
        self.select(())
        batch = Batch(parameters, self.validation.arm, laws=tuple(laws) if parameters.mode is Mode.GIVEN else ())
        if parameters.mode is Mode.GIVEN:
            batch.queue = given_runs(parameters, self.validation, self.file_in_use, laws)
            if not batch.queue:
                return
        else:
            # Each stroke becomes a run, one that cannot run too (a row with its error); Undo puts the strokes back.
            batch.take(self.pending)
            self.pending_changed.emit()
            self.queued.emit([queued.path for queued in batch.queue])
        self._batch = batch
        self._start_next()

    def _start_next(self) -> None:
        batch = self._batch
        while batch is not None and batch.queue:
            queued = batch.queue.pop(0)
            try:
                job = batch.playback(queued)
            except SimulationError as error:
                self.error.emit(error)
                self._record(failed_result(queued, error), queued.record, queued.path, error)
                continue
            active = ActiveRun(self.runs.next_number, job, batch.parameters, batch.arm, queued.record, queued.path)
            self._start(active)
            self.info.emit(f"Run {active.number} running…")
            return
        self._finish_batch()

    def _start(self, active: ActiveRun) -> None:
        # Handed to the frame loop before it is the running run: a live run whose catch-up a press
        # cut short may still be in the loop, which ends it first; nothing of it may reach this run.
        self.run_started.emit(active)
        self.running = active
        self.state_changed.emit()

    def _finish_batch(self) -> None:
        batch, self._batch = self._batch, None
        self.running = None
        if batch is not None:  # the strokes a Stop left are pending again, the very objects, with their checks
            self.pending.restore((*batch.left, *self.pending))
        self.state_changed.emit()
        self.pending_changed.emit()
        if batch is not None:  # in focus: the last run with samples to show (a stroke that could not start has none)
            shown = [n for n in batch.numbers if (run := self.runs.by_number(n)) is not None and len(run.result)]
            self.select(batch.numbers, shown[-1] if shown else None)
            self.batch_finished.emit(batch)
            if (report := batch.report()) is not None:
                self.error.emit(report)

    def run_ended(self, result: RunResult, error: SimulationError | None) -> None:
        """The frame loop ended the running run with ``result`` (and the error that ended it, if one did)."""
        active = self.running
        if active is None:
            return
        if active.live and len(result) < 2 and error is None:
            self.info.emit("Live follow: press and drag inside the ring (a click alone records nothing)")
        elif len(result):
            record = active.record
            path = active.reference_path
            if isinstance(active.job, LiveJob):
                record, path = session_mapping.live_record(active.job.simulator, result)
            number = self._record(result, record, path, error)
            if error is not None:
                self.error.emit(error)
            else:
                ended = "stopped" if result.status is RunStatus.STOPPED else "finished"
                kept = " kept" if result.status is RunStatus.STOPPED else ""
                self.info.emit(f"Run {number} {ended}: {len(result):,} samples{kept}, max |δ| {result.max_error:.2g} m")
        elif error is not None:
            self.error.emit(error)
        if result.status is RunStatus.STOPPED and self._batch is not None:
            self._batch.cut_short()
        self.running = None
        self._start_next()

    def _record(
        self, result: RunResult, record: RunRecord | None, path: Path | None, error: SimulationError | None = None
    ) -> int:
        if record is not None and record.summary is None:
            record = record.with_summary(result)
        run = self.runs.add(result, record, path)
        if self._batch is not None:
            self._batch.made(run.number, error)
        return run.number

    def stop(self) -> bool:
        """Stop (Esc): the running run should end now, keeping its samples; strokes still queued are not run.

        Returns True when there is a run for the frame loop to stop.
        """
        if self.running is None:
            return False
        if self._batch is not None:
            self._batch.cut_short()
        return True

    def set_paused(self, paused: bool) -> None:
        """The playback was paused or resumed."""
        if self.running is None or self.running.live:
            return
        self.running.paused = paused
        self.info.emit("Paused — Space resumes" if paused else "Resumed")
        self.state_changed.emit()

    def clear(self) -> None:
        """Clear: forget drawn strokes and clear the canvas and the time plots (runs stay in the table)."""
        if self.running is not None:
            return
        self.pending.replace(())
        self.select(())
        self.canvas_cleared.emit()
        self.dismissed.emit()
        self.pending_changed.emit()
        self.state_changed.emit()
        self.info.emit(self.mode_hint())

    # ------------------------------------------------------------ the mouse
    def press(self, t: float, x: float, y: float) -> bool:
        """The left button went down at ``(x, y)`` at time ``t``; True when a stroke (or a live run) may start."""
        arm = self.validation.arm
        if arm is None or not self.validation.ok:
            self.info.emit("Fix the fields marked in red before drawing.")
            return False
        mode = self.parameters.mode
        if mode is Mode.LIVE:
            return self._start_live(t, x, y, arm)
        if mode is not Mode.DRAWN:
            return False
        violation = first_point_violation(arm, x, y)
        if violation is not None:
            self.error.emit(violation.to_error())
            return False
        # New strokes are drawn on a clean canvas, not over the runs being looked at.
        self.select(())
        return True

    def _start_live(self, t: float, x: float, y: float, arm: Arm) -> bool:
        if self.replaying and self.refuse_while_busy("press again"):
            return False
        if self.running is not None and not self._complete_catch_up():
            self.info.emit("Live follow: the previous run is still catching up — press again in a moment")
            return False
        batch = Batch(self.parameters, arm)
        try:
            job = batch.live(t, x, y)
        except SimulationError as error:
            self.error.emit(error)
            return False
        self.dismissed.emit()
        self.select(())
        self._batch = batch
        active = ActiveRun(self.runs.next_number, job, batch.parameters, arm)
        self._start(active)
        self.info.emit(f"Run {active.number}: following the cursor — release to end")
        return True

    def _complete_catch_up(self) -> bool:
        """A press while the previous live run catches up: that run is computed to its end at once and recorded."""
        active = self.running
        if active is None or not isinstance(active.job, LiveJob) or not active.job.released:
            return False
        self.run_ended(*active.job.complete())
        return self.running is None

    def cursor_moved(self, t: float, x: float, y: float) -> None:
        """The held cursor moved (a live run follows it)."""
        if self.running is not None and isinstance(self.running.job, LiveJob):
            self.running.job.cursor_moved(t, x, y)

    def released(self, stroke: Stroke) -> bool:
        """The button was released, ending ``stroke``; True when a live run should be advanced at once."""
        if self.running is not None and isinstance(self.running.job, LiveJob):
            self.running.job.release(float(stroke.times[-1]), float(stroke.xs[-1]), float(stroke.ys[-1]))
            return True
        if self.parameters.mode is not Mode.DRAWN:
            return False
        if len(stroke) < 2 or stroke.duration <= 0.0:
            self.info.emit("A click is not a stroke: press and drag inside the ring.")
            return False
        added = self.pending.add(stroke)
        self.pending.check(self.validation.arm if self.validation.ok else None, self.parameters)
        self.inputs_changed.emit()
        self.pending_changed.emit()
        self.state_changed.emit()
        check = added.check
        if check is None or not check.note:
            self.info.emit(self.mode_hint())
        else:
            # Said before Run, as a note: the run itself is still allowed and will report the error.
            self.info.emit(f"Stroke {len(self.pending)}: {check.note}")
        return False

    # ------------------------------------------------------------ runs and selection
    def select(self, numbers: Iterable[int], focus: int | None = None) -> None:
        """Select the runs with these numbers (unknown ones are ignored); ``focus`` is shown in the time plots."""
        wanted = set(numbers)
        chosen = tuple(number for number in self.runs.numbers if number in wanted)
        if focus not in chosen:
            focus = chosen[-1] if chosen else None
        selection = Selection(chosen, focus)
        if selection != self.selection:
            kept = not self.playhead.at_end and any(n in chosen for n in self.selection.numbers)  # edited: time stays
            self.selection = selection
            self.selection_changed.emit()
            # After the runs are drawn: the playhead's move draws the run in focus at its time on them.
            self.playhead.show(self.focus_run, self.playhead.time if kept else None)
            self.state_changed.emit()

    @property
    def selected_runs(self) -> list[Run]:
        """The selected runs, in table order."""
        return self.runs.chosen(self.selection.numbers)

    @property
    def focus_run(self) -> Run | None:
        """The run in focus: the current one of the selection, or ``None``."""
        return None if self.selection.focus is None else self.runs.by_number(self.selection.focus)

    def runs_to_export(self) -> list[Run]:
        """What Export results CSV writes: the selected runs, or all."""
        return self.selected_runs or list(self.runs)

    def run_to_animate(self) -> Run | None:
        """What Export animation frames renders: the run in focus, else the last run."""
        return self.focus_run or (self.runs[len(self.runs) - 1] if len(self.runs) else None)

    def delete_selected(self) -> None:
        """Remove the selected runs from the table."""
        if self.running is not None or self.replaying:
            return
        numbers = self.selection.numbers
        self.select(())
        self.runs.remove(numbers)

    # ------------------------------------------------------------ long work
    def set_work(self, work: Work | None) -> None:
        """Long work started (``work``) or ended (``None``)."""
        if work != self.work:
            self.work = work
            self.state_changed.emit()

    def refuse_while_busy(self, then: str) -> bool:
        """True, saying why, while long work is going on: one at a time, as the progress bar follows one."""
        if self.work is None:
            return False
        self.info.emit(f"{self.work.what} is going on: wait for it to end (or Cancel it), then {then}.")
        return True

    # ------------------------------------------------------------ sessions
    def session(self) -> Session:
        """The window as a session: parameters, the selected loaded CSV, strokes not yet run, and every run's record."""
        return loaded_files.window_session(self.parameters, self.runs, self.file_in_use, self.pending.strokes)

    def apply_session(
        self,
        parameters: Parameters,
        loaded: tuple[Reference | None, str],
        strokes: Sequence[Stroke],
        restored: Sequence[session_mapping.RestoredRun],
    ) -> None:
        """Put an opened session in the window: its panel, loaded CSV, strokes, and replayed runs with their numbers."""
        self.select(())
        self.dismissed.emit()
        self.canvas_cleared.emit()
        runs = session_mapping.restored_runs(restored)
        self.runs.replace_all(runs)
        self.pending.replace(strokes)
        self.loaded, self.parameters, self.preset = loaded_files.opened(parameters, loaded)
        self._revalidate()
        self.parameters_replaced.emit()
        self.pending_changed.emit()
        if runs:
            self.select([runs[-1].number])
