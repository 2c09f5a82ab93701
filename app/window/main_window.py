"""The main window: builds the widgets and wires them to the window model, which owns what they show."""

from __future__ import annotations

import math
import time

from PySide6.QtCore import QByteArray, QSettings, Qt
from PySide6.QtGui import QCloseEvent
from PySide6.QtWidgets import QDockWidget, QMainWindow, QMessageBox, QSplitter, QVBoxLayout, QWidget

import core
from app.canvas.canvas import ArmCanvas
from app.canvas.law_overlay import LawToggle
from app.files.file_commands import FileCommands
from app.files.quit_prompt import may_quit
from app.model import ActiveRun, WindowModel, ui_state
from app.model.jobs import Clock, PlaybackJob
from app.panel.controls import ControlsPanel
from app.panel.runs_table import RunsTable
from app.plots.plot_choice import PlotChoice
from app.plots.plot_panels import Panel
from app.plots.plots import TimePlots
from app.plots.readouts import CheckNote, ReadoutPanel
from app.plots.scrubber import ScrubBar
from app.services.messages import ElidingStatusBar, ErrorBanner, MessageCenter
from app.services.progress import LongWork
from app.services.runner import NO_PLOT_COMPUTE_BUDGET, PROGRESS_INTERVAL_MS, Runner
from app.study.study_commands import StudyCommands
from app.window.actions import WindowActions
from app.window.display import RunDisplay
from app.window.help import GuideDock, kernels_line
from app.window.undo import UndoHistory
from core import PlotMode, RunResult, SimulationError, Stroke

WINDOW_TITLE = "twolink — planar two-link arm"
ABOUT_TEXT = """
<h3>twolink {version}</h3>
<p>A simulator of a planar robot arm with two links under resolved-rate control,
after the 2019 MATLAB/Simulink package "Planar 2-links robot simulator".</p>
<p><b>Control law</b>: dq/dt = J(q)<sup>−1</sup> (dx*/dt − K (x(q) − x*(t))), K = gain · I (the original's
resolved rate; Law in the panel offers damped least squares and the Jacobian transpose law too).
By default the arm starts at the inverse kinematics of the first reference point, so the error starts
at zero; started off the path (Start in the panel) it decays like e<sup>−K t</sup>.</p>
<p><b>Given signal</b>: x*(t), y*(t) typed as formulas (or loaded from a CSV file) are sampled on
tmin:h:tmax and simulated. <b>Draw, then simulate</b>: each stroke drawn inside the ring is replayed at
the speed it was drawn. <b>Live follow</b>: press inside the ring and the arm follows the cursor in real
time, at most vmax on each axis, until you release.</p>
<p>Offline runs stop with an error when the reference leaves the ring or moves faster than vmax;
every run, finished or not, can be exported as CSV.</p>
<p><b>Kernels</b>: {kernels}. TWOLINK_KERNEL=python runs the laws' Python loops instead, to the same bits.</p>
"""


class MainWindow(QMainWindow):
    """The twolink window. ``settings`` and ``clock`` are injectable so tests neither touch the user's
    settings nor depend on real time.

    ``model`` (a :class:`app.model.WindowModel`) owns the state; this class only builds
    widgets, forwards their events to the model and the frame loop, and renders what the
    model says changed.
    """

    #: The scripting API's window keeps Stop available between runs (Stop while idle closes it).
    stop_when_idle = False

    def __init__(
        self,
        settings: QSettings | None = None,
        clock: Clock = time.perf_counter,
        parent: QWidget | None = None,
        compute_in_thread: bool | None = None,
    ) -> None:
        super().__init__(parent)
        self.setObjectName("mainWindow")
        self.setWindowTitle(WINDOW_TITLE)
        self.settings = settings if settings is not None else QSettings()
        self.clock = clock
        # Offline runs are computed on a worker thread on the real clock. A test's own clock cannot see a
        # thread's progress, so a window driven by one computes in its frame loop, deterministically.
        self.compute_in_thread = clock is time.perf_counter if compute_in_thread is None else compute_in_thread
        self._showing_parameters = False
        self.model = WindowModel()
        self._build_widgets()
        self._build_layout()
        self.commands.build_menus()
        self.plot_choice.populate(self.commands.view_menu.addMenu("Time plots"))
        self._connect()
        self.resize(1360, 880)
        self._restore_settings()
        self._take_panel_parameters()
        # Drawn once from the model as it is now; from here on its events say what to redraw.
        self.display.show_parameters()
        self._apply_ui_state()
        self.messages.info(self.model.mode_hint())

    # ================================================================ building
    def _build_widgets(self) -> None:
        model = self.model
        self.setStatusBar(ElidingStatusBar())
        self.runner = Runner(self.clock, self)
        self.canvas = ArmCanvas(self.clock)
        self.time_plots = TimePlots()
        self.banner = ErrorBanner()
        self.messages = MessageCenter(self.statusBar(), self.banner, self, self.clock)
        self.controls = ControlsPanel()
        self.runs_table = RunsTable(model)
        self.readouts = ReadoutPanel()
        self.scrub_bar = ScrubBar(model.playhead, self.clock)
        self.plot_choice = PlotChoice(self.time_plots, self.readouts, self)
        self.check_note = CheckNote(self.canvas)
        self.check_note.space_changed.connect(self.canvas.set_top_margin)
        self.long_work = LongWork(self.runner, self.statusBar(), self.stop, self.clock, model, self)
        self.display = RunDisplay(
            model, self.canvas, self.time_plots, self.readouts, self.check_note, self.controls, self.messages
        )
        self.files = FileCommands(
            self, model, self.settings, self.long_work, self.messages, self.canvas, self.time_plots, self.clock
        )
        self.studies = StudyCommands(
            self, model, self.long_work, self.messages, self.clock, self.files.shelf, self.settings,
            self.compute_in_thread,
        )  # fmt: skip
        self.commands = WindowActions(self)
        self.law_toggle = LawToggle(self.canvas, self.canvas.law_overlay, self.commands.show_law, self.settings)
        self.history = UndoHistory(model, self.commands.undo, self.commands.redo, self.messages, self)

    def _build_layout(self) -> None:
        central = QWidget()
        layout = QVBoxLayout(central)
        layout.setContentsMargins(4, 4, 4, 0)
        layout.addWidget(self.banner)
        layout.addWidget(self.readouts)
        self.splitter = QSplitter(Qt.Orientation.Vertical)
        self.splitter.setObjectName("canvasSplitter")
        self.splitter.addWidget(self.canvas)
        # The scrub bar goes with the plots whose cursor it moves; the canvas keeps its size.
        plots_area = QWidget()
        plots_layout = QVBoxLayout(plots_area)
        plots_layout.setContentsMargins(0, 0, 0, 0)
        plots_layout.setSpacing(0)
        plots_layout.addWidget(self.time_plots, 1)
        plots_layout.addWidget(self.scrub_bar)
        self.splitter.addWidget(plots_area)
        self.splitter.setStretchFactor(0, 3)
        self.splitter.setStretchFactor(1, 1)
        self.splitter.setSizes([600, 260])
        layout.addWidget(self.splitter, 1)
        self.setCentralWidget(central)
        self.parameters_dock = self._dock("Parameters", "parametersDock", self.controls)
        self.runs_dock = self._dock("Runs", "runsDock", self.runs_table)
        self.splitDockWidget(self.parameters_dock, self.runs_dock, Qt.Orientation.Vertical)
        self.resizeDocks([self.parameters_dock], [460], Qt.Orientation.Horizontal)
        self.resizeDocks([self.parameters_dock, self.runs_dock], [640, 200], Qt.Orientation.Vertical)
        self.guide = GuideDock(self.commands.shortcut_rows, self)
        # A tab over the panel, as wide as it: beside the canvas it would squeeze the window past 1024 px.
        self.addDockWidget(Qt.DockWidgetArea.RightDockWidgetArea, self.guide)
        self.tabifyDockWidget(self.parameters_dock, self.guide)
        commands, controls = self.commands, self.controls
        self.runs_table.addAction(commands.export_csv)
        self.runs_table.addAction(commands.delete_runs)
        controls.load_reference_button.clicked.connect(commands.open_reference.trigger)
        for button, action in (
            (controls.run_button, commands.run),
            (controls.pause_button, commands.pause),
            (controls.stop_button, commands.stop),
            (controls.clear_button, commands.clear),
        ):
            WindowActions.bind_button(button, action)

    def _dock(self, title: str, name: str, widget: QWidget) -> QDockWidget:
        dock = QDockWidget(title, self)
        dock.setObjectName(name)
        dock.setWidget(widget)
        dock.setFeatures(
            QDockWidget.DockWidgetFeature.DockWidgetMovable | QDockWidget.DockWidgetFeature.DockWidgetFloatable
        )
        self.addDockWidget(Qt.DockWidgetArea.RightDockWidgetArea, dock)
        return dock

    def _connect(self) -> None:
        model, actions = self.model, self.commands
        triggered = (
            (actions.open_reference, self.files.load_reference),
            (actions.export_csv, self.files.export_results),
            (actions.export_picture, self.files.export_picture),
            (actions.export_frames, self.files.export_frames),
            (actions.export_animation, self.files.export_animation),
            (actions.save_session, self.files.save_session),
            (actions.open_session, self.files.open_session),
            (actions.rerun_all, self.files.rerun_all),
            (actions.study, self.studies.open_dialog),
            (actions.quit, self.close),
            (actions.run, model.run),
            (actions.compare_laws, self.compare_laws),
            (actions.pause, self._pause_toggled),
            (actions.stop, self.stop),
            (actions.clear, self.history.edits.clear),
            (actions.delete_runs, self.history.edits.delete_selected),
            (actions.about, self.show_about),
            (actions.guide, self.guide.show_guide),
        )
        for action, slot in triggered:
            action.triggered.connect(slot)
        self.controls.parameters_changed.connect(self._take_panel_parameters)
        self.runner.frame_ready.connect(self.display.show_frame)
        self.runner.run_ended.connect(self._run_ended)
        self.canvas.held.connect(self.banner.hold)
        self.canvas.stroke_started.connect(self._stroke_started)
        self.canvas.stroke_extended.connect(model.cursor_moved)
        self.canvas.stroke_finished.connect(self._stroke_finished)
        self.readouts.follow_pointer(self.canvas)
        self.statusBar().addPermanentWidget(self.readouts.pointer_strip)
        model.parameters_replaced.connect(self._show_model_parameters)
        model.run_started.connect(self._start_job)
        model.state_changed.connect(self._apply_ui_state)
        model.info.connect(self.messages.info)
        model.error.connect(self.messages.error)
        model.dismissed.connect(self.messages.dismiss)
        # A message about the inputs goes once they change: it would describe what is gone.
        model.inputs_changed.connect(self._inputs_changed)
        model.runs.removed.connect(lambda _numbers: self._inputs_changed())

    # ============================================================== settings
    def _restore_settings(self) -> None:
        self.controls.restore(self.settings)
        self.runs_table.restore(self.settings)
        self.plot_choice.restore(self.settings)
        geometry = self.settings.value("window/geometry")
        if isinstance(geometry, QByteArray) and not geometry.isEmpty():
            self.restoreGeometry(geometry)
        state = self.settings.value("window/state")
        if isinstance(state, QByteArray) and not state.isEmpty():
            self.restoreState(state)
        splitter = self.settings.value("window/splitter")
        if isinstance(splitter, QByteArray) and not splitter.isEmpty():
            self.splitter.restoreState(splitter)

    def save_settings(self) -> None:
        """Store the parameters and the window layout for the next launch."""
        self.controls.save(self.settings)
        self.runs_table.save(self.settings)
        self.plot_choice.save(self.settings)
        self.settings.setValue("window/geometry", self.saveGeometry())
        self.settings.setValue("window/state", self.saveState())
        self.settings.setValue("window/splitter", self.splitter.saveState())
        self.settings.sync()

    # ============================================================ the model
    def _take_panel_parameters(self) -> None:
        if not self._showing_parameters:
            self.model.set_parameters(self.controls.parameters(), self.controls.preset_key)

    def _inputs_changed(self) -> None:
        if not self.model.is_running:
            self.messages.inputs_changed(self.model.mode_hint())

    def _show_model_parameters(self) -> None:
        """Show parameters the model was given (a loaded file, an opened session) in the panel."""
        model = self.model
        self._showing_parameters = True
        try:
            self.controls.show_loaded_reference(None if model.loaded is None else model.loaded.label)
            self.controls.set_parameters(model.parameters, preset=model.preset)
        finally:
            self._showing_parameters = False
        # The panel may round what it shows (a spin box's decimals): it holds what runs.
        self._take_panel_parameters()

    def _apply_ui_state(self) -> None:
        state = ui_state(self.model.state(), stop_when_idle=self.stop_when_idle)
        self.commands.apply(state)
        self.history.set_allowed(state.undo_enabled)
        self.controls.hint_label.setText(state.hint)
        self.controls.set_locked(state.panel_locked)
        self.canvas.set_drawing_enabled(state.drawing_enabled)
        self.scrub_bar.set_allowed(not self.model.is_running)

    # ================================================================ running
    def _start_job(self, active: ActiveRun) -> None:
        if active.plot_mode is PlotMode.NONE:
            self.runner.start(active.job, compute_budget=NO_PLOT_COMPUTE_BUDGET)
        else:
            self.runner.start(active.job)
        job = active.job
        # A run played as fast as possible is computed ahead of what is shown: on the worker thread. One played
        # at a speed needs a few samples a frame, which the frame loop computes; a worker would hold the GIL
        # for milliseconds at a time while frames wait for it (bench_gui.py measures the frame work).
        if self.compute_in_thread and isinstance(job, PlaybackJob) and math.isinf(job.speed):
            job.compute_ahead(latest_only=active.plot_mode is PlotMode.NONE)
            if active.plot_mode is PlotMode.NONE:
                # Nothing to draw: progress a few times a second leaves the CPU (and the GIL) to the worker.
                self.runner.timer.setInterval(PROGRESS_INTERVAL_MS)

    def _run_ended(self, result: RunResult, error: SimulationError | None) -> None:
        active = self.model.running
        if active is not None and active.live:
            # A run that ended while the button is still held must not grow from later moves.
            self.canvas.cancel_stroke()
        self.model.run_ended(result, error)

    def compare_laws(self) -> None:
        """Simulation → Compare the three laws: the given signal under each law, the three runs selected, the joint
        rates shown (where resolved rate's grow without bound and damped least squares' stay bounded)."""
        try:
            laws = self.model.parameters.law.every_law()
        except SimulationError as error:
            self.messages.error(error)
            return
        self.plot_choice.show_panel(Panel.RATES)
        self.model.run(laws=laws)

    def stop(self) -> None:
        """Stop (Esc): end the run now, keeping its samples; strokes still queued are not simulated."""
        if self.model.stop():
            self.runner.stop()

    def _pause_toggled(self, checked: bool) -> None:
        if checked:
            self.runner.pause()
        else:
            self.runner.resume()
        self.model.set_paused(checked)

    def _stroke_started(self, t: float, x: float, y: float) -> None:
        if not self.model.press(t, x, y):
            self.canvas.cancel_stroke()

    def _stroke_finished(self, stroke: Stroke) -> None:
        if self.history.edits.draw(stroke):
            # End at once when the arm has caught up; otherwise the timer finishes it.
            self.runner.tick()

    # ================================================================= misc
    def show_about(self) -> None:
        """Help → About."""
        QMessageBox.about(self, "About twolink", ABOUT_TEXT.format(version=core.__version__, kernels=kernels_line()))

    def closeEvent(self, event: QCloseEvent) -> None:
        if self.runner.is_running:
            self.stop()
        if self.long_work.busy and not self.files.close_after_export:
            # Closed by hand mid-export or mid-replay: drop the half-done work, then ask as usual.
            self.long_work.cancel()
        elif self.long_work.exporting:
            event.ignore()
            return
        if not self._may_close():
            event.ignore()
            return
        self.save_settings()
        self.runner.shutdown()
        self.studies.shutdown()
        event.accept()

    def _may_close(self) -> bool:
        """Ask about runs never saved (:func:`app.files.quit_prompt.may_quit`); False keeps the window open."""
        return may_quit(self.files)
