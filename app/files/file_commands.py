"""The File menu: file dialogs, the folders they remember, and what loading, exporting, saving and opening do."""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

from PySide6.QtCore import QSettings
from PySide6.QtWidgets import QFileDialog, QMessageBox, QWidget

from app.canvas.canvas import ArmCanvas
from app.files.animation.command import AnimationCommand
from app.files.folders import FileKind, FolderMemory
from app.files.frames_export import FramesExport
from app.files.picture_command import PictureCommand
from app.files.session_work import RerunCheck, SessionReplay
from app.model import WindowModel
from app.model import session_mapping as mapping
from app.model.jobs import Clock
from app.model.parameters import Parameters
from app.model.studies import StudyShelf
from app.plots.plots import TimePlots
from app.services.messages import MessageCenter
from app.services.progress import LongWork
from app.study.study_work import StudiesReplay
from core import Reference, SimulationError
from core.session import CHANGES_SINCE, Session, load_session, save_session
from core.study import StudyRecord


@dataclass(frozen=True)
class OpenedSession:
    """A session file read and checked, waiting for its runs to be replayed."""

    path: str
    session: Session
    parameters: Parameters
    loaded: tuple[Reference | None, str]


def plural(count: int, word: str) -> str:
    """``1 run``, ``2 runs``."""
    return f"{count} {word}{'' if count == 1 else 's'}"


class FileCommands:
    """Loads references, exports results, pictures and frames, saves and opens sessions, re-runs runs.

    Long work goes through ``long_work`` (progress and Cancel); everything the user is told
    goes through ``messages``.
    """

    def __init__(
        self,
        parent: QWidget,
        model: WindowModel,
        settings: QSettings,
        long_work: LongWork,
        messages: MessageCenter,
        canvas: ArmCanvas,
        time_plots: TimePlots,
        clock: Clock,
    ) -> None:
        self.parent = parent
        self.model = model
        self.settings = settings
        self.long_work = long_work
        self.messages = messages
        self.canvas = canvas
        self.time_plots = time_plots
        self.clock = clock
        self.last_export_ok = False
        self.last_open_ok = False
        # Quitting asked to export first and the export goes on from the event loop: close once it is written.
        self.close_after_export = False
        #: Where each kind of file dialog opens.
        self.folders = FolderMemory(settings)
        self.animation = AnimationCommand(parent, model, settings, self.folders, long_work, messages, clock)
        self.picture = PictureCommand(parent, settings, self.folders, messages, canvas, time_plots)
        #: The window's studies (Simulation → Study…): saved with the session, replayed when one opens.
        self.shelf = StudyShelf()

    # ------------------------------------------------------------ references
    def load_reference(self) -> None:
        """File → Load reference CSV…: use a file's samples as the given signal."""
        folder = str(self.folders.last(FileKind.REFERENCE))
        path, _ = QFileDialog.getOpenFileName(
            self.parent, "Load reference CSV", folder, "CSV files (*.csv);;All files (*)"
        )
        if not path:
            return
        self.folders.remember(FileKind.REFERENCE, Path(path).parent)
        try:
            reference = Reference.from_csv(path)
        except SimulationError as error:
            self.messages.error(error)
            return
        self.model.use_reference(reference, Path(path).name)
        self.messages.info(f"Loaded {Path(path).name}: {len(reference):,} samples, h = {reference.h:g} s")

    # ------------------------------------------------------------ exports
    def export_results(self) -> bool:
        """File → Export results CSV… (Ctrl+E): the selected runs, or all, under their numbers; True when written."""
        runs = self.model.runs_to_export()
        if not runs:
            self.messages.info("No runs to export yet: Run something first.")
            return False
        if self.model.refuse_while_busy("export again"):
            return False
        folder = self.folders.last(FileKind.RESULTS)
        path, _ = QFileDialog.getSaveFileName(
            self.parent, "Export results CSV", str(folder / "twolink-results.csv"), "CSV files (*.csv);;All files (*)"
        )
        if not path:
            return False
        self.folders.remember(FileKind.RESULTS, Path(path).parent)
        numbers = [run.number for run in runs]
        results = [run.result for run in runs]
        samples = sum(len(result) for result in results)

        def ended(written: Path | None, error: SimulationError | None) -> None:
            self.last_export_ok = written is not None
            # Quitting waits for this export only: one that failed or was cancelled returns to the window.
            quitting, self.close_after_export = self.close_after_export, False
            if error is not None:
                self.messages.error(error)
            elif written is None:
                self.messages.info("Export cancelled: no file was written (an earlier file is unchanged).")
            else:
                self.model.runs.mark_exported(numbers)
                self.messages.info(f"Exported {plural(len(runs), 'run')} ({samples:,} rows) to {written}")
                if quitting:
                    self.parent.close()

        try:
            # Written in slices from the event loop: a long export shows progress and can be cancelled.
            self.long_work.start_export(path, results, numbers, ended)
        except SimulationError as error:
            self.messages.error(error)
            return False
        return self.long_work.exporting or self.last_export_ok

    def export_before_quitting(self) -> bool:
        """The quit prompt's Export CSV…: every run; True when written, so the window may close now.

        A long export goes on from the event loop and closes the window once it is written.
        """
        self.model.select(())
        if not self.export_results():
            return False
        if self.long_work.exporting:
            self.close_after_export = True
            return False
        return True

    def export_picture(self) -> bool:
        """File → Export picture…: the canvas and/or the time plots as PNG or SVG at a chosen size; True when its
        dialog opened (:class:`app.files.picture_command.PictureCommand` writes the file)."""
        return self.picture.start()

    def export_frames(self) -> bool:
        """File → Export animation frames…: the run in focus (or the last) as numbered PNGs; True when started."""
        run = self.model.run_to_animate()
        if run is None:
            self.messages.info("No run to export as frames yet: Run something first.")
            return False
        if self.model.is_running or self.model.work is not None:
            self.messages.info("Wait for the run, export or replay going on to end (or Cancel it), then export frames.")
            return False
        chosen = QFileDialog.getExistingDirectory(
            self.parent, "Export animation frames into", str(self.folders.last(FileKind.FRAMES))
        )
        if not chosen:
            return False
        self.folders.remember(FileKind.FRAMES, chosen)
        export = FramesExport(
            chosen, run, self.canvas.size(), self.clock, self.long_work, extras=self.animation.frame_extras()
        )

        def ended(written: Path | None, error: SimulationError | None) -> None:
            if error is not None:
                self.messages.error(error)
            elif written is None:
                self.messages.info("Frame export cancelled: no frames were kept.")
            else:
                self.messages.info(export.summary(written))

        try:
            self.long_work.start_sliced(export, ended, "Exporting frames")
        except SimulationError as error:
            self.messages.error(error)
            return False
        return True

    def export_animation(self) -> bool:
        """File → Export animation…: the run in focus (or the last) as GIF or MP4, chosen in a dialog; True when it opened."""
        return self.animation.start()

    # ------------------------------------------------------------ sessions
    def save_session(self) -> bool:
        """File → Save session… (Ctrl+S): write the session as JSON (atomically); returns True when written."""
        if self.model.is_running or self.model.replaying:
            return False
        folder = self.folders.last(FileKind.SESSION)
        path, _ = QFileDialog.getSaveFileName(
            self.parent,
            "Save session",
            str(folder / "twolink-session.json"),
            "twolink sessions (*.json);;All files (*)",
        )
        if not path:
            return False
        if not Path(path).suffix:
            path += ".json"
        self.folders.remember(FileKind.SESSION, Path(path).parent)
        try:
            written = save_session(path, replace(self.model.session(), studies=tuple(self.shelf.studies)))
        except SimulationError as error:
            self.messages.error(error)
            return False
        # A saved session replays every run bit for bit: quitting need not ask about them.
        self.model.runs.mark_exported()
        studies = (
            f", {len(self.shelf.studies)} {'study' if len(self.shelf.studies) == 1 else 'studies'}"
            if self.shelf.studies
            else ""
        )
        self.messages.info(f"Saved the session ({plural(len(self.model.runs), 'run')}{studies}) to {written}")
        return True

    def open_session(self) -> bool:
        """File → Open session… (Ctrl+O): restore a saved session, replaying its runs; True when opened (or opening).

        The file is read and every run replayed before anything changes: a bad file is
        reported (FILE_FORMAT_ERROR) and the window stays exactly as it was. A long replay
        goes on from the event loop with progress, and Cancel leaves the window as it was.
        """
        if self.model.is_running or self.model.refuse_while_busy("open the session"):
            return False
        folder = str(self.folders.last(FileKind.SESSION))
        path, _ = QFileDialog.getOpenFileName(
            self.parent, "Open session", folder, "twolink sessions (*.json);;All files (*)"
        )
        if not path:
            return False
        self.folders.remember(FileKind.SESSION, Path(path).parent)
        name = Path(path).name
        self.messages.info(f"Opening {name}…")
        try:
            session = load_session(path)
            mapping.check_session_size(session, path)
            opened = OpenedSession(
                path, session, mapping.panel_parameters(session.parameters), mapping.loaded_reference_of(session)
            )
        except SimulationError as error:
            self.messages.error(error)
            return False

        def replayed(restored: list[mapping.RestoredRun] | None, _: SimulationError | None) -> None:
            if restored is None:
                self.messages.info(f"Opening {name} cancelled: the window is unchanged.")
                return
            self.last_open_ok = self._open_replayed(opened, restored)

        self.last_open_ok = False
        self.long_work.start_sliced(
            SessionReplay(session.runs, self.clock, self.long_work), replayed, "Opening session"
        )
        return self.long_work.replaying or self.last_open_ok

    def _open_replayed(self, opened: OpenedSession, restored: list[mapping.RestoredRun]) -> bool:
        """Put an opened session's replayed runs in the window, unless the user keeps unsaved runs; True when put."""
        unsaved = self.model.runs.unexported_count()
        if unsaved:
            answer = QMessageBox.question(
                self.parent,
                "Open session",
                f"{unsaved} run{'s were' if unsaved > 1 else ' was'} neither exported nor saved. "
                "Open the session anyway and discard them?",
                QMessageBox.StandardButton.Discard | QMessageBox.StandardButton.Cancel,
                QMessageBox.StandardButton.Cancel,
            )
            if answer != QMessageBox.StandardButton.Discard:
                self.messages.info("Open session cancelled: nothing changed.")
                return False
        session = opened.session
        self.model.apply_session(opened.parameters, opened.loaded, session.pending_strokes, restored)
        differing = [str(self.model.runs[row].number) for row, run in enumerate(restored) if not run.matches_summary]
        note = f"; run {', '.join(differing)} replayed differently from the saved summary" if differing else ""
        if differing and session.version in CHANGES_SINCE:
            note += f" ({CHANGES_SINCE[session.version]})"
        skipped = len(session.runs) - len(restored)
        note += f"; {plural(skipped, 'run')} replayed to nothing and left out" if skipped else ""
        self.messages.info(f"Opened {Path(opened.path).name}: {plural(len(restored), 'run')}{note}")
        self.shelf.replace_all(())
        if session.studies:
            self._replay_studies(session.studies, Path(opened.path).name)
        return True

    def _replay_studies(self, recorded: tuple[StudyRecord, ...], name: str) -> None:
        """Run an opened session's studies again, in slices, and say whether each reproduced its saved summaries."""

        def replayed(outcome: tuple[list[StudyRecord], list[list[int]]] | None, _: SimulationError | None) -> None:
            if outcome is None:
                # The saved summaries are still the study's; only the check was cut short.
                self.shelf.replace_all(recorded)
                self.messages.info(f"Replaying the studies of {name} cancelled: their saved summaries are shown.")
                return
            studies, differing = outcome
            self.shelf.replace_all(studies)
            changed = [
                f"study {number} run {', '.join(str(index + 1) for index in indices)}"
                for number, indices in enumerate(differing, start=1)
                if indices
            ]
            found = (
                f"{'; '.join(changed)} replayed differently from the saved summary"
                if changed
                else "each reproduced its saved summaries"
            )
            self.messages.info(
                f"Replayed {len(studies)} {'study' if len(studies) == 1 else 'studies'} of {name}: {found}"
            )

        self.long_work.start_sliced(StudiesReplay(recorded, self.clock, self.long_work), replayed, "Replaying studies")

    def rerun_all(self) -> None:
        """Simulation → Re-run all runs: replay each run from its record and say whether it is identical.

        A long re-run goes on from the event loop with progress; Cancel says how many were checked.
        """
        if self.model.is_running or self.model.refuse_while_busy("re-run"):
            return
        runs = [(run.number, run.record, run.result) for run in self.model.runs if run.record is not None]
        if not runs:
            self.messages.info("No runs to re-run yet: Run something first.")
            return
        check = RerunCheck(runs, self.clock, self.long_work)
        self.long_work.start_sliced(check, lambda *_: self.messages.info(check.report()), "Re-running")
