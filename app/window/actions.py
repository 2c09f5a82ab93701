"""The window's commands as QActions with their shortcuts, tooltips and menus, enabled from one UiState."""

from __future__ import annotations

from PySide6.QtCore import Qt
from PySide6.QtGui import QAction, QKeySequence
from PySide6.QtWidgets import QMainWindow, QPushButton

from app.files.animation.settings import AnimationFormat, missing_by_format, missing_note
from app.files.frames_export import FRAMES_PER_SECOND
from app.model import UiState
from app.model.texts import wrap_tip

#: What Clear does (WindowModel.clear), for the action and the Clear button.
CLEAR_TIP = (
    "Forget the strokes drawn and not yet run, and clear the canvas and the time plots "
    "(the runs stay in the table); Ctrl+Z brings them back"
)
#: What Simulation → Study… does.
STUDY_TIP = "Run the Given signal once for each of many values of one parameter and plot max |δ| against it"
#: What Simulation → Compare the three laws does.
COMPARE_LAWS_TIP = (
    "Run the given signal once under each control law (resolved rate, damped least squares with the panel's λ, "
    "the transpose law with its α), select the three runs and show the joint rates"
)
#: Redo's first keys on every platform (Windows' own are Ctrl+Y first); the platform's own follow.
REDO_KEYS = "Ctrl+Shift+Z"
COMMAND_NAME = "commandName"


class WindowActions:
    """Every command of the main window, built once; :meth:`apply` sets what is enabled from a :class:`UiState`."""

    def __init__(self, window: QMainWindow) -> None:
        self._window = window
        make = self._action
        self._make_file_actions()
        self.quit = make("quitAction", "Quit", "Close twolink", "Ctrl+Q")
        self.run = make("runAction", "Run", "Simulate the reference", "F5")
        self.compare_laws = make("compareLawsAction", "Compare the three laws", COMPARE_LAWS_TIP, "Shift+F5")
        self.pause = make("pauseAction", "Pause", "Pause or resume the playback", "Space")
        self.pause.setCheckable(True)
        self.stop = make("stopAction", "Stop", "End the run now, keeping what was computed", "Esc")
        self.clear = make("clearAction", "Clear", CLEAR_TIP)
        self.undo = make("undoAction", "Undo", "Take back the last drawn stroke, deletion of runs, or Clear")
        self._standard_keys(self.undo, QKeySequence.StandardKey.Undo)
        self.redo = make("redoAction", "Redo", "Make the last undone edit again")
        self._standard_keys(self.redo, QKeySequence.StandardKey.Redo, first=REDO_KEYS)
        self.show_law = make(
            "showLawAction",
            "Show the law's terms",
            "Draw at the tip what the control law adds up: the feed-forward ẋ* and the correction −Kδ as arrows, "
            "and the manipulability ellipse of J Jᵀ (the tip velocities 1 rad/s of joint speed gives)",
        )
        self.show_law.setCheckable(True)
        self.show_law.setIconText("Law: ẋ*, −Kδ")  # the canvas's tool button
        self.rerun_all = make(
            "rerunAllAction",
            "Re-run all runs",
            "Run every run again from its recorded inputs and check that it reproduces bit for bit",
        )
        self.study = make("studyAction", "Study…", STUDY_TIP)
        self.delete_runs = QAction("Delete selected runs", window)
        self.delete_runs.setObjectName("deleteRunsAction")
        self.delete_runs.setShortcut(QKeySequence(QKeySequence.StandardKey.Delete))
        # Del acts in the runs table only: elsewhere it edits text.
        self.delete_runs.setShortcutContext(Qt.ShortcutContext.WidgetShortcut)
        self.about = make("aboutAction", "About twolink", "Version, modes and the control law")
        self.guide = make(
            "guideAction", "twolink guide", "The modes, the control law, the error codes and the shortcuts"
        )
        self._standard_keys(self.guide, QKeySequence.StandardKey.HelpContents)

    def _make_file_actions(self) -> None:
        """The File menu's commands but Quit."""
        make = self._action
        self.open_reference = make(
            "openReferenceAction", "Load reference CSV…", "Use a reference from a CSV file with header t,x,y"
        )
        self.export_csv = make(
            "exportCsvAction", "Export results CSV…", "Write the selected runs (or all) as CSV", "Ctrl+E"
        )
        self.save_session = make(
            "saveSessionAction",
            "Save session…",
            "Save the parameters and every run's inputs, to replay them exactly",
            "Ctrl+S",
        )
        self.open_session = make(
            "openSessionAction", "Open session…", "Open a saved session: its parameters, strokes and runs", "Ctrl+O"
        )
        self.export_picture = make(
            "exportPictureAction", "Export picture…", "Save the canvas and/or the time plots as PNG or SVG"
        )
        self.export_frames = make(
            "exportFramesAction",
            "Export animation frames…",
            "Save the selected run (or the last) as numbered PNG frames of the canvas, "
            f"{FRAMES_PER_SECOND:g} per simulated second",
        )
        self.export_animation = make(
            "exportAnimationAction",
            "Export animation…",
            "Save the selected run (or the last) as a GIF or an MP4 video, at the frame rate and size you choose",
        )
        self._animation_blocked = self._note_missing_libraries()

    def _note_missing_libraries(self) -> bool:
        """Say in Export animation's tips which libraries are missing (checked once); True when no format can be written."""
        missing = missing_by_format()
        if not missing:
            return False
        blocked = len(missing) == len(AnimationFormat)
        notes = "; ".join(missing_note(*entry) for entry in missing.items())
        tip = f"Cannot export animations: {notes}" if blocked else f"{self.export_animation.statusTip()}. {notes}"
        self.export_animation.setToolTip(wrap_tip(tip))
        self.export_animation.setStatusTip(tip)
        return blocked

    def _action(self, name: str, text: str, tip: str, shortcut: str | None = None) -> QAction:
        action = QAction(text, self._window)
        action.setObjectName(name)
        action.setProperty(COMMAND_NAME, text)  # the text may change (Undo Clear, Resume): the guide uses this
        if shortcut is not None:
            action.setShortcut(QKeySequence(shortcut))
            tip = f"{tip} ({QKeySequence(shortcut).toString(QKeySequence.SequenceFormat.NativeText)})"
        action.setToolTip(wrap_tip(tip))
        action.setStatusTip(tip)
        self._window.addAction(action)
        return action

    def _standard_keys(self, action: QAction, key: QKeySequence.StandardKey, first: str | None = None) -> None:
        """Give ``action`` the platform's keys for ``key`` (``first`` ahead of them), and say the first in its tip."""
        keys = QKeySequence.keyBindings(key)
        if first is not None:
            keys = [QKeySequence(first)] + [sequence for sequence in keys if sequence != QKeySequence(first)]
        action.setShortcuts(keys)
        if keys:
            # From the status tip: the tooltip is wrapped already.
            tip = f"{action.statusTip()} ({keys[0].toString(QKeySequence.SequenceFormat.NativeText)})"
            action.setToolTip(wrap_tip(tip))
            action.setStatusTip(tip)

    def shortcut_rows(self) -> list[tuple[str, str]]:
        """``(command, keys)`` for every action with keys, read from the actions (for the guide)."""
        rows = []
        for action in vars(self).values():
            if isinstance(action, QAction) and action.shortcuts():
                keys = ", ".join(key.toString(QKeySequence.SequenceFormat.NativeText) for key in action.shortcuts())
                where = " (in the runs table)" if action.shortcutContext() == Qt.ShortcutContext.WidgetShortcut else ""
                rows.append((str(action.property(COMMAND_NAME) or action.text()) + where, keys))
        return rows

    def build_menus(self) -> None:
        """File, Edit, Simulation, View and Help."""
        menu_bar = self._window.menuBar()
        file_menu = menu_bar.addMenu("&File")
        for action in (
            self.open_session,
            self.save_session,
            None,
            self.open_reference,
            self.export_csv,
            self.export_picture,
            self.export_frames,
            self.export_animation,
            None,
            self.quit,
        ):
            if action is None:
                file_menu.addSeparator()
            else:
                file_menu.addAction(action)
        edit_menu = menu_bar.addMenu("&Edit")
        edit_menu.addAction(self.undo)
        edit_menu.addAction(self.redo)
        simulation_menu = menu_bar.addMenu("&Simulation")
        for action in (self.run, self.compare_laws, self.pause, self.stop, self.clear):
            simulation_menu.addAction(action)
        simulation_menu.addSeparator()
        simulation_menu.addAction(self.rerun_all)
        simulation_menu.addAction(self.study)
        simulation_menu.addAction(self.delete_runs)
        self.view_menu = menu_bar.addMenu("&View")
        self.view_menu.addAction(self.show_law)
        help_menu = menu_bar.addMenu("&Help")
        help_menu.addAction(self.guide)
        help_menu.addAction(self.about)

    @staticmethod
    def bind_button(button: QPushButton, action: QAction) -> None:
        """Make ``button`` trigger ``action`` and follow its enabled, checked and text state."""
        button.setToolTip(wrap_tip(action.toolTip()))
        button.clicked.connect(action.trigger)

        def mirror() -> None:
            button.setEnabled(action.isEnabled())
            button.setToolTip(wrap_tip(action.toolTip()))
            if action.isCheckable():
                button.setChecked(action.isChecked())
                button.setText(action.text())

        action.changed.connect(mirror)
        mirror()

    def apply(self, state: UiState) -> None:
        """Enable, check and explain every action as ``state`` says."""
        self.run.setEnabled(state.run_enabled)
        self.run.setToolTip(wrap_tip(state.run_tip))
        self.compare_laws.setEnabled(state.compare_laws_enabled)
        self.pause.setEnabled(state.pause_enabled)
        if self.pause.isChecked() != state.paused:
            self.pause.setChecked(state.paused)
        self.pause.setText("Resume" if state.paused else "Pause")
        self.stop.setEnabled(state.stop_enabled)
        self.stop.setToolTip(wrap_tip(state.stop_tip))
        self.clear.setEnabled(state.clear_enabled)
        self.open_reference.setEnabled(state.open_reference_enabled)
        self.save_session.setEnabled(state.save_session_enabled)
        self.open_session.setEnabled(state.open_session_enabled)
        self.rerun_all.setEnabled(state.rerun_enabled)
        self.export_csv.setEnabled(state.export_csv_enabled)
        self.export_frames.setEnabled(state.export_frames_enabled)
        self.export_animation.setEnabled(state.export_animation_enabled and not self._animation_blocked)
        self.delete_runs.setEnabled(state.delete_enabled)
