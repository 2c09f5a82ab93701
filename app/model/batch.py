"""The runs one Run (or one live press) makes: their settings, the queue, the jobs, and the run being computed (no Qt)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from app.jobs import LiveJob, PlaybackJob
from app.model.runs import Path
from app.model.strokes import QueuedRun
from app.parameters import Parameters
from core import Arm, LiveSimulator, Simulator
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
    """The offline runs started by one Run (or one live press): their settings and the numbers they got."""

    parameters: Parameters
    arm: Arm
    queue: list[QueuedRun] = field(default_factory=list)
    numbers: list[int] = field(default_factory=list)

    def playback(self, queued: QueuedRun) -> PlaybackJob:
        """The job of ``queued``'s run, played at the panel's speed (as fast as possible with no plot).

        Raises the SimulationError found before the first step (FIRST_POINT_NOT_REACHABLE_ERROR, ...).
        """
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
        )
        job = LiveJob(simulator)
        job.begin(t, x, y)
        return job
