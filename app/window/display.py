"""What the canvas, the time plots and the readouts show, drawn from the window model whenever it says what changed."""

from __future__ import annotations

import numpy as np

from app.canvas.canvas import ArmCanvas
from app.model import ActiveRun, Run, WindowModel, texts
from app.model.jobs import LiveJob, PlaybackJob
from app.model.run_labels import run_labels
from app.model.runs import Path
from app.model.stroke_check import StrokeCheck, segment_curve
from app.panel.controls import ControlsPanel
from app.plots.plots import TimePlots
from app.plots.readouts import CheckNote, ReadoutPanel
from app.services.messages import MessageCenter
from core import Mode, PlotMode, SampleBlock
from core.checks import shown
from core.law_terms import latest_law_terms, law_terms_at

#: What the status bar says while a released live run catches up with the clock (Esc ends it where it is).
CATCHING_UP = "catching up — Esc stops"


class RunDisplay:
    """Renders the model on the canvas, the time plots, the readouts and the check note; keeps no state of its own."""

    def __init__(
        self,
        model: WindowModel,
        canvas: ArmCanvas,
        time_plots: TimePlots,
        readouts: ReadoutPanel,
        check_note: CheckNote,
        controls: ControlsPanel,
        messages: MessageCenter,
    ) -> None:
        self.model = model
        self.canvas = canvas
        self.time_plots = time_plots
        self.readouts = readouts
        self.check_note = check_note
        self.controls = controls
        self.messages = messages
        model.parameters_changed.connect(self.show_parameters)
        model.pending_changed.connect(self.show_pending)
        model.queued.connect(self.show_queued)
        model.selection_changed.connect(self.show_selection)
        model.run_started.connect(self.begin_run)
        model.canvas_cleared.connect(self.clear)
        model.playhead.moved.connect(self.show_playhead)
        time_plots.cursor_dragged.connect(self._cursor_dragged)

    # ------------------------------------------------------------ before a run
    def show_parameters(self) -> None:
        """The fields' problems, the ring of the panel's arm, what Run would simulate."""
        model = self.model
        validation = model.validation
        self.controls.set_problems(validation.problems, validation.warnings)
        if validation.arm is not None and validation.arm != self.canvas.arm:
            self.canvas.set_arm(validation.arm)
        if not model.is_running:
            self.show_pending()
        if model.parameters.mode is Mode.GIVEN:
            self.controls.set_reference_info(texts.given_signal_note(validation))

    def show_pending(self) -> None:
        """The references waiting for Run: the given signal's preview, or the drawn strokes and their checks."""
        model = self.model
        canvas = self.canvas
        mode = model.parameters.mode
        # The stability warning leads the note in every mode: every run made now would diverge.
        lines = [f"⚠ {warning}" for warning in model.validation.warnings.values()]
        if mode is Mode.GIVEN:
            # The signal as given is previewed, its flagged parts coloured as a stroke's are.
            check = model.validation.given_check
            canvas.show_pending_references([] if check is None else [(check.drawn.x, check.drawn.y)])
            canvas.mark_violations(
                [] if check is None or check.violation is None else [(check.violation.x, check.violation.y)]
            )
            lines += self._show_checks([] if check is None else [check], [])
            if check is not None and check.note:
                lines.append(f"Given signal: {check.note}")
        elif mode is Mode.DRAWN:
            canvas.show_pending_references([(stroke.xs, stroke.ys) for stroke in model.pending.strokes])
            every = model.pending.checks
            checks = [check for check in every if check is not None]
            canvas.mark_violations([(c.violation.x, c.violation.y) for c in checks if c.violation is not None])
            lines += self._show_checks(checks, every)
        else:
            canvas.show_pending_references([])
            canvas.mark_violation(None)
        if mode is Mode.LIVE:
            canvas.show_check_segments()
        self.check_note.set_note("\n".join(lines))

    def _show_checks(self, checks: list[StrokeCheck], every: list[StrokeCheck | None]) -> list[str]:
        """Colour the flagged parts of the pending strokes; the lines of the check note that say what they are."""
        unreachable = [segment_curve(c.drawn, c.unreachable) for c in checks if c.unreachable.any()]
        # A start pose that cannot be used: the way from the stroke's first point to where the tip was asked to start.
        unreachable += [
            (np.array([c.drawn.x[0], c.refused_start[0]]), np.array([c.drawn.y[0], c.refused_start[1]]))
            for c in checks
            if c.refused_start is not None
        ]
        too_fast = [segment_curve(c.drawn, c.too_fast) for c in checks if c.too_fast.any() and not c.retimed]
        retimed = [segment_curve(c.drawn, c.too_fast) for c in checks if c.too_fast.any() and c.retimed]
        self.canvas.show_check_segments(unreachable, too_fast, retimed)
        return [f"Stroke {number}: {check.note}" for number, check in enumerate(every, start=1) if check and check.note]

    def show_queued(self, paths: list[Path]) -> None:
        """The strokes Run took, waiting for their turn."""
        self.canvas.show_pending_references(paths)

    # ------------------------------------------------------------ while a run goes
    def begin_run(self, active: ActiveRun) -> None:
        """Clear the previous drawing for a new run."""
        show_links = active.plot_mode is PlotMode.TRACE_AND_LINKS
        self.canvas.colour_run(active.number)
        self.canvas.begin_run(show_links=show_links)
        self.canvas.cache_still_items(False)
        if isinstance(active.job, LiveJob) and show_links:
            # The arm is at the pressed point from the press on, before the first frame.
            start = active.job.simulator.latest()
            self.canvas.show_pose(active.arm, float(start[1]), float(start[2]))
        self.readouts.show_law(active.job.simulator.law)
        self.time_plots.begin_run(*active.time_span, vmax=active.parameters.vmax)
        self.time_plots.envelope.begin(active.parameters.gain)
        job = active.job
        if isinstance(job, LiveJob) and active.plot_mode is not PlotMode.NONE:
            # The arm is at the pressed point already: so are the law's terms.
            self.canvas.law_overlay.follow(lambda: latest_law_terms(job.simulator))

    def show_frame(self, samples: SampleBlock) -> None:
        """The samples the running run computed since the last frame."""
        active = self.model.running
        if active is None or not len(samples):
            return
        if active.plot_mode is not PlotMode.NONE:
            self.canvas.append_run(samples, active.arm)
            self.time_plots.append(samples)
            simulator = active.job.simulator
            self.canvas.law_overlay.follow(lambda: latest_law_terms(simulator), every_frame=True)
        # One clock: the readouts and the status bar show the same sample's time, at every frame.
        t = float(samples.t[-1])
        self.readouts.show_sample(
            active.arm, t, float(samples.q1[-1]), float(samples.q2[-1]), float(samples.dx[-1]), float(samples.dy[-1])
        )
        # What the model said as the run started ("Run 3 running…") is this line's first version.
        self.messages.progress(running_status(active, t), replaces=(f"Run {active.number} ", f"Run {active.number}:"))

    # ------------------------------------------------------------ finished runs
    def show_selection(self) -> None:
        """The selected runs, each drawn with its own arm; the run in focus in the time plots and the readouts."""
        model = self.model
        if model.is_running:
            return
        runs = model.selected_runs
        labels = run_labels(runs)
        self.canvas.show_runs(runs, show_links=self._links_at_end, focus=model.selection.focus, labels=labels)
        self.canvas.cache_still_items(True)
        self.time_plots.show_runs([(run.number, run.result) for run in runs], labels)
        # The run in focus at the playhead's time follows: the playhead moves to it after this.

    @property
    def _links_at_end(self) -> bool:
        return self.model.parameters.plot_mode is not PlotMode.TRACE

    def show_law_at(self, run: Run, index: int) -> None:
        """The law's terms at sample ``index`` of the finished ``run`` (``-1``: its last) on the canvas, when shown."""
        result = run.result
        self.canvas.law_overlay.follow(lambda: law_terms_at(result, index))

    def show_playhead(self) -> None:
        """The run in focus at the playhead's time: its arm, the law's terms, the plots' cursor, the readouts."""
        model = self.model
        if model.is_running:
            return
        playhead = model.playhead
        run = playhead.run
        if run is None or run.arm is None:
            self.time_plots.set_cursor(None)
            self.readouts.clear()
            if run is not None:
                self.show_law_at(run, -1)  # says why there is nothing to show
            else:
                self.canvas.law_overlay.hide()
            return
        result, index = run.result, playhead.index
        q1, q2 = float(result.q1[index]), float(result.q2[index])
        if self._links_at_end or not playhead.at_end:
            # Scrubbed, the arm is the point even in Trace mode; at the end the plot mode decides, as before.
            self.canvas.show_pose(run.arm, q1, q2)
        else:
            self.canvas.hide_pose()
        # One sample's reference point: x* = x − δx (the x_ref columns would be computed whole).
        x_ref = float(result.x[index]) - float(result.dx[index])
        self.canvas.show_target(x_ref, float(result.y[index]) - float(result.dy[index]))
        self.time_plots.set_cursor(playhead.time)
        self.show_law_at(run, index)
        self.readouts.show_sample(
            run.arm, float(result.t[index]), q1, q2, float(result.dx[index]), float(result.dy[index])
        )
        self.readouts.show_law(result.law)

    def _cursor_dragged(self, time: float) -> None:
        playhead = self.model.playhead
        playhead.pause()
        playhead.seek(time)

    def clear(self) -> None:
        """Nothing drawn but the ring."""
        self.canvas.clear_content()
        self.time_plots.show_run(None)


def running_status(active: ActiveRun, t: float) -> str:
    """The status bar's line for the running run at its sample of time ``t`` (the readouts' ``t``), and what it is doing.

    A live run says whether it follows the cursor or catches up after the release; a playback
    whether computing falls behind its speed.
    """
    text = f"Run {active.number}: t = {shown(t, 3)} s"
    job = active.job
    if isinstance(job, LiveJob):
        if not job.released:
            return f"{text}, following the cursor — release to end"
        return f"{text}, {CATCHING_UP}" if job.simulator.catching_up else text
    if isinstance(job, PlaybackJob) and job.fell_behind:
        text += " (computing slower than the playback speed)"
    return text
