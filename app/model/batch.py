"""The runs one Run (or one live press) makes: their settings, the queue, the jobs, and the run being computed (no Qt)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

from app.model import session_mapping
from app.model.jobs import LiveJob, PlaybackJob
from app.model.law_choice import law_text
from app.model.loaded_files import LoadedReference
from app.model.parameters import Parameters, Validation
from app.model.runs import Path
from app.model.strokes import PendingStroke, PendingStrokes, QueuedRun
from core import Arm, LiveSimulator, RunResult, SimulationError, Simulator
from core.law import Law
from core.session import RunRecord
from core.vocabulary import PlotMode


@dataclass
class ActiveRun:
    """The run being computed: its number, the job the frame loop drives, and what the run is recorded with."""

    number: int
    job: PlaybackJob | LiveJob
    parameters: Parameters
    arm: Arm
    record: RunRecord | None = None
    reference_path: Path | None = None
    paused: bool = False

    @property
    def live(self) -> bool:
        """True for a live-follow run."""
        return isinstance(self.job, LiveJob)

    @property
    def plot_mode(self) -> PlotMode:
        """What is drawn while it goes."""
        return self.parameters.plot_mode

    @property
    def time_span(self) -> tuple[float, float | None]:
        """The time axis of the run: from the reference's start to its end (a live run's end is not known)."""
        if isinstance(self.job, PlaybackJob):
            reference = self.job.simulator.reference
            return reference.tmin, reference.tmax
        return 0.0, None


@dataclass
class Batch:
    """The offline runs started by one Run (or one live press): their settings and the numbers they got.

    A Run in Draw then simulate takes the pending strokes (``taken``, which Undo puts back); each becomes a run, and
    ``errors`` holds the error each run that did not reach its end stopped with, by its number. A Stop puts back
    the strokes not yet run (``left``).
    """

    parameters: Parameters
    arm: Arm
    queue: list[QueuedRun] = field(default_factory=list)
    numbers: list[int] = field(default_factory=list)
    taken: tuple[PendingStroke, ...] = ()
    left: tuple[PendingStroke, ...] = ()
    errors: dict[int, SimulationError] = field(default_factory=dict)
    laws: tuple[Law, ...] = ()
    """Compare the three laws: the law of each run, in order (empty for a Run)."""

    def take(self, pending: PendingStrokes) -> None:
        """Queue every pending stroke as a run of this batch, in the order drawn; none is pending any more."""
        self.taken = tuple(pending)
        self.queue = pending.queue(self.parameters)
        pending.replace(())

    def cut_short(self) -> None:
        """Stop: no more runs; the strokes of those not started are pending again, as they were."""
        self.left += tuple(queued.stroke for queued in self.queue if queued.stroke is not None)
        self.queue = []

    def made(self, number: int, error: SimulationError | None) -> None:
        """Run ``number`` of this batch is in the table, ended by ``error`` (``None``: it reached its end)."""
        self.numbers.append(number)
        if error is not None:
            self.errors[number] = error

    def report(self) -> SimulationError | None:
        """Every error of a Run of several strokes in one, for the message path to show (one error alone was shown
        as it happened): "2 of 3 strokes could not run to their end: stroke 1 (run 4) …; stroke 3 (run 6) …"."""
        if len(self.numbers) < 2 or not self.errors:
            return None
        # The k-th run of the batch is its k-th stroke (each stroke becomes a run, in the order drawn), or its k-th law.
        failed = [(k, n, self.errors[n]) for k, n in enumerate(self.numbers, start=1) if n in self.errors]
        what = (
            [law_text(law) for law in self.laws]
            if self.laws
            else [f"stroke {k}" for k in range(1, len(self.numbers) + 1)]
        )
        parts = "; ".join(
            f"{what[k - 1]} (run {n}) {error.code}: {error.message.rstrip('.')}" for k, n, error in failed
        )
        made = f"the {len(self.numbers)} laws" if self.laws else f"{len(self.numbers)} strokes"
        # The first error's class gives the banner its code; the text names each one's.
        return type(failed[0][2])(f"{len(failed)} of {made} could not run to the end: {parts}.")

    def playback(self, queued: QueuedRun) -> PlaybackJob:
        """The job of ``queued``'s run, played at the panel's speed (as fast as possible with no plot), under the law
        of its record (the panel's, or each of Compare the three laws').

        Raises the SimulationError found before the first step (FIRST_POINT_NOT_REACHABLE_ERROR, ...), or the one
        that kept the stroke from being a reference.
        """
        if queued.reference is None:
            assert queued.problem is not None
            raise queued.problem
        parameters = self.parameters
        simulator = Simulator(
            self.arm,
            queued.reference,
            parameters.vmax,
            parameters.gain,
            parameters.solver,
            parameters.elbow,
            parameters.mode,
            **parameters.start.keywords(),
            law=queued.record.parameters.law,
        )
        return PlaybackJob(simulator, math.inf if parameters.plot_mode is PlotMode.NONE else parameters.speed)

    def live(self, t: float, x: float, y: float) -> LiveJob:
        """The job of a live run pressed at ``(x, y)`` at time ``t``; raises FIRST_POINT_NOT_REACHABLE_ERROR."""
        parameters = self.parameters
        simulator = LiveSimulator(
            self.arm,
            parameters.vmax,
            parameters.h,
            parameters.gain,
            parameters.solver,
            parameters.elbow,
            edge=parameters.edge,
            **parameters.start.keywords(),
            law=parameters.law.law_of(parameters.law.kind),
        )
        job = LiveJob(simulator)
        job.begin(t, x, y)
        return job


def given_runs(
    parameters: Parameters, validation: Validation, loaded: LoadedReference | None, laws: Sequence[Law] = ()
) -> list[QueuedRun]:
    """The run of the given signal, or one under each of ``laws`` (none while there is no signal); ``loaded`` is the
    loaded CSV the panel has chosen."""
    reference = validation.reference
    if reference is None:
        return []
    # The record holds the signal as given; with Retime to vmax its replay retimes it again.
    check = validation.given_check
    given = reference if check is None else check.drawn
    name = loaded.name if loaded is not None and loaded.reference is given else None
    each = [session_mapping.with_law(parameters, law) for law in laws] or [parameters]
    return [QueuedRun(reference, session_mapping.given_record(chosen, given, name)) for chosen in each]


def failed_result(queued: QueuedRun, error: SimulationError) -> RunResult:
    """What the table keeps of a run that could not start: the samples it has (none, or its first pose), with the
    error as its status (a stroke that is no reference: none at all, with the settings of its record)."""
    partial: RunResult | None = error.partial
    if partial is not None:
        return partial
    return RunResult.empty(**queued.record.result_metadata(), status=error.code, message=error.message)
