"""Studies: one or two parameters of a Given-signal run over many values, run a slice at a time, one summary per run.

A :class:`Study` is a base :class:`core.session.RunRecord` (a Given-signal run), the name
of the parameter it varies and the values (or two parameters and a grid of their values);
:meth:`Study.record` is the record of one run. ``Study`` and :class:`StudyRecord` (a study
with its summaries) live in :mod:`core.study_record`, and are named here too.
:class:`StudyRun` runs them through :func:`core.simulate_batch` a slice at a time and keeps
only each run's :class:`core.summary.RunSummary`, never its samples, so a study of
thousands of runs needs the memory of one slice.
"""

from __future__ import annotations

import math

import numpy as np

from core.batch import STEPPED_TOGETHER_FROM, release_spare_memory, simulate_batch
from core.checks import number_problem, shown
from core.errors import ArgError, SimulationError
from core.inputs import ExpressionInput, SamplesInput
from core.law import ResolvedRate
from core.records import RunRecord
from core.reference import Reference
from core.results import RunResult
from core.simulator import simulate
from core.study_record import MAX_STUDY_RUNS as MAX_STUDY_RUNS
from core.study_record import STUDIED as STUDIED
from core.study_record import Study as Study
from core.study_record import StudyRecord as StudyRecord
from core.summary import RunSummary, summarize
from core.summary import same_summary as same_summary
from core.vocabulary import RunStatus


def linear_values(start: float, stop: float, count: int) -> tuple[float, ...]:
    """``count`` values evenly spaced from ``start`` to ``stop`` (both included), as ``numpy.linspace`` spaces them.

    Example:
        >>> linear_values(1, 2, 3)
        (1.0, 1.5, 2.0)
    """
    ends = []
    for name, value in (("start", start), ("stop", stop)):
        problem = number_problem(value)  # an integer too large for a float included
        if problem is not None:
            raise ArgError(f"The study's {name} {problem}")
        ends.append(float(value))  # number_problem made sure it is a real number
    if isinstance(count, bool) or not isinstance(count, int) or not 1 <= count <= MAX_STUDY_RUNS:
        raise ArgError(f"The study's count must be a whole number from 1 to {MAX_STUDY_RUNS:,}, found {shown(count)}.")
    first, last = ends
    try:
        with np.errstate(over="raise", invalid="raise"):
            return tuple(float(value) for value in np.linspace(first, last, count))
    except FloatingPointError:
        # Ends near the float range: their difference (or a multiple of the step) overflows, so each end is
        # weighted instead, which stays between them.
        share = np.arange(count) / max(count - 1, 1)
        return tuple(float(value) for value in first * (1.0 - share) + last * share)


def failed_summary(status: RunStatus) -> RunSummary:
    """The summary of a run that failed before its first sample (its reference could not be built)."""
    return RunSummary(status, 0, math.nan, math.nan, math.nan, math.nan, math.nan, math.nan)


class StudyRun:
    """Runs a :class:`Study` a slice at a time: :meth:`step` runs the next runs, ``summaries`` holds one per run done.

    Runs that share a reference (same h and retime) share one :class:`Reference`, built once;
    a slice goes through :func:`core.simulate_batch` as one batch, except a base that starts
    at joint angles (which the batch does not take): its runs go through :func:`core.simulate`
    one by one. A run whose reference cannot be built gets a summary with its error's code.
    """

    def __init__(self, study: Study, runs: int | None = None) -> None:
        if not isinstance(study, Study):
            raise ArgError(f"StudyRun needs a Study, got {shown(study)}.")
        if runs is not None and (isinstance(runs, bool) or not isinstance(runs, int) or not 0 <= runs <= len(study)):
            raise ArgError(f"StudyRun runs the first 0 to {len(study)} runs of this study, not {shown(runs)}.")
        self.study = study
        #: How many runs (the first ones) this runs: all, or as many as a cancelled study had done.
        self.total = len(study) if runs is None else runs
        self.summaries: list[RunSummary] = []
        self._references: dict[tuple[float, float | None], Reference | SimulationError] = {}

    @property
    def done(self) -> bool:
        """True once every run has its summary."""
        return len(self.summaries) >= self.total

    @property
    def fraction(self) -> float:
        """Share of the runs done (0..1)."""
        return 1.0 if not self.total else len(self.summaries) / self.total

    def samples_per_run(self) -> int:
        """About how many samples each run computes (the base's), for sizing slices."""
        run_input = self.study.base.input
        if isinstance(run_input, SamplesInput):
            return int(run_input.t.size)
        assert isinstance(run_input, ExpressionInput)
        steps = [values for _, parameter, values in self.study.axes_named() if parameter == "h"]
        shortest = min(steps[0]) if steps else self.study.base.parameters.h
        return int((run_input.tmax - run_input.tmin) / shortest) + 1

    def stepped_together(self) -> int:
        """The fewest runs :func:`core.simulate_batch` steps together for this study (fewer go one by one, slower
        a run); 1 when its runs go one by one however many there are (another law, or a start at joint angles)."""
        parameters = self.study.base.parameters
        one_by_one = (
            not isinstance(parameters.law, ResolvedRate)
            or (parameters.start is not None and parameters.start.q is not None)
            or any(parameter in ("damping", "alpha") for _, parameter, _ in self.study.axes_named())
        )
        return 1 if one_by_one else STEPPED_TOGETHER_FROM[parameters.solver]

    def step(self, runs: int) -> bool:
        """Run the next ``runs`` runs (fewer at the end); True once the study is done."""
        if isinstance(runs, bool) or not isinstance(runs, int) or runs < 1:
            raise ArgError(f"StudyRun.step needs a whole number of runs of at least 1, got {shown(runs)}.")
        first = len(self.summaries)
        indices = range(first, min(self.total, first + runs))
        records = [self.study.record(index) for index in indices]
        references = [self._reference(record) for record in records]
        summaries: list[RunSummary | None] = [
            failed_summary(RunStatus(reference.code)) if isinstance(reference, SimulationError) else None
            for reference in references
        ]
        todo = [k for k, summary in enumerate(summaries) if summary is None]
        for k, result in zip(
            todo, self._results([records[k] for k in todo], [references[k] for k in todo]), strict=True
        ):
            summaries[k] = summarize(result, self.study.tolerance)
        self.summaries.extend(summary for summary in summaries if summary is not None)
        if self.done:
            release_spare_memory()  # the slices' shared table: nothing of the study stays but its summaries
        return self.done

    def record(self) -> StudyRecord:
        """The study with the summaries of the runs done so far."""
        return StudyRecord(self.study, tuple(self.summaries))

    def differing(self, recorded: StudyRecord) -> list[int]:
        """The indices of the runs done whose summary is not ``recorded``'s (a replay that came out different)."""
        return [
            index
            for index, (mine, theirs) in enumerate(zip(self.summaries, recorded.summaries, strict=False))
            if not same_summary(mine, theirs)
        ]

    def _reference(self, record: RunRecord) -> Reference | SimulationError:
        parameters = record.parameters
        key = (parameters.h, parameters.retime_vmax)
        if key not in self._references:
            try:
                self._references[key] = record.reference()
            except SimulationError as error:
                self._references[key] = error
        return self._references[key]

    def _results(self, records: list[RunRecord], references: list[object]) -> list[RunResult]:
        if not records:
            return []
        built = [reference for reference in references if isinstance(reference, Reference)]
        start = self.study.base.parameters.start
        if start is not None and start.q is not None:
            return [_simulated(record, reference) for record, reference in zip(records, built, strict=True)]
        # simulate_batch takes one law: a study of λ or α goes in runs of one law each.
        results: list[RunResult] = []
        first = 0
        for k in range(1, len(records) + 1):
            if k == len(records) or records[k].parameters.law != records[first].parameters.law:
                results += self._batch(records[first:k], built[first:k])
                first = k
        return results

    def _batch(self, records: list[RunRecord], built: list[Reference]) -> list[RunResult]:
        """Runs of one law through one :func:`core.simulate_batch` (run by run if the batch refuses a value)."""
        settings = [record.parameters for record in records]
        try:
            return simulate_batch(
                [parameters.arm() for parameters in settings],
                built,
                [parameters.vmax for parameters in settings],
                [parameters.gain for parameters in settings],
                settings[0].solver,
                settings[0].elbow,
                [None if parameters.start is None else parameters.start.offset for parameters in settings],
                law=settings[0].law,
            )
        except SimulationError:
            # A value the batch refuses outright: run by run, each run gets its own code instead.
            return [_simulated(record, reference) for record, reference in zip(records, built, strict=True)]


def _simulated(record: RunRecord, reference: Reference) -> RunResult:
    """``core.simulate`` of one record's run: its result, or the partial run its error carries."""
    parameters = record.parameters
    try:
        return simulate(
            parameters.arm(),
            reference,
            parameters.vmax,
            parameters.gain,
            parameters.solver,
            parameters.elbow,
            record.mode,
            **parameters.start_keywords(),
            law=parameters.law,
        )
    except SimulationError as error:
        if isinstance(error.partial, RunResult):
            return error.partial
        return RunResult.empty(**record.result_metadata(), status=error.code, message=error.message)


def replay_study(recorded: StudyRecord, runs_per_slice: int = 100) -> tuple[StudyRecord, list[int]]:
    """Run ``recorded``'s study again (as many runs as it has summaries): the new record and the runs that differ.

    Example:
        >>> from core.session import RunRecord
        >>> base = RunRecord.given("0.6*cos(t)", "0.6*sin(t)", 0, 0.5, l1=1, l2=0.8, vmax=1, h=0.01)
        >>> run = StudyRun(Study(base, "gain", (1.0, 10.0)))
        >>> run.step(2)
        True
        >>> replay_study(run.record())[1]
        []
    """
    if not isinstance(recorded, StudyRecord):
        raise ArgError(f"replay_study needs a StudyRecord, got {shown(recorded)}.")
    run = StudyRun(recorded.study, len(recorded.summaries))
    while not run.done:
        run.step(runs_per_slice)
    return run.record(), run.differing(recorded)
